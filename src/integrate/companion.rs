//! The step loop of the companion-form track (the paper's realisation, eq. 3): the track's
//! states are stepped by RK4 with the wheel and small-mass states, one fused stage pass over
//! them per RK4 stage ([`FusedStages`]).

use crate::error::{Error, Result};
use crate::integrate::{RunOptions, Workspace};
use crate::model::{Model, Sample, MECH_STATES};
use crate::observe::Observer;
use crate::simd::F4;
use crate::step::{dispatch, rk4_step, Rk4, Stages, StepLoop, WheelPart};
use crate::track::FusedStages;
use crate::wheel::WheelStep;

impl Model {
    /// [`Model::run`] on the companion-form track `t`, compiled for the CPU's SIMD
    /// ([`dispatch`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn run_companion<T: FusedStages, O: Observer>(
        &self,
        t: &T,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        ws: &mut Workspace,
        obs: &mut O,
        wheel: Option<&WheelStep>,
    ) -> Result<()> {
        let run = CompanionRun {
            model: self,
            t,
            roughness,
            dt,
            opts,
            ws,
            obs,
        };
        dispatch(run, wheel, opts.portable_simd)
    }
}

/// The arguments of a companion-form run, for [`dispatch`].
struct CompanionRun<'a, T, O> {
    model: &'a Model,
    t: &'a T,
    roughness: &'a [f64],
    dt: f64,
    opts: &'a RunOptions,
    ws: &'a mut Workspace,
    obs: &'a mut O,
}

impl<T: FusedStages, O: Observer> StepLoop for CompanionRun<'_, T, O> {
    type Output = Result<()>;

    /// The step loop, monomorphised for the track dynamics, the observer, the SIMD width and the
    /// wheel.
    #[inline(always)]
    fn run<S: F4, W: WheelPart<S>>(self, mut w: W) -> Result<()> {
        let CompanionRun {
            model,
            t,
            roughness,
            dt,
            opts,
            ws,
            obs,
        } = self;
        ws.x.copy_from_slice(&model.static_state());
        let limit = opts.runaway_factor * model.load;
        let steps = roughness.len() - 1;
        let h = Rk4::new(dt);
        let Workspace { x, za, zb, acc } = ws;
        let (xt, xm) = x.split_at_mut(model.mech);
        // The wheel and small-mass states, and the wheel modes' (none for a rigid wheel).
        let Some((xm, xq)) = xm.split_first_chunk_mut::<MECH_STATES>() else {
            unreachable!("the state holds the wheel and small-mass states")
        };
        w.begin(xq);
        let (za, zb, acc) = (&mut za[..], &mut zb[..], &mut acc[..]);
        let mut out = t.outputs_simd::<S>(xt);
        for i in 0..steps {
            let (r0, r1) = (roughness[i], roughness[i + 1]);
            let rh = 0.5 * (r0 + r1);
            let mut c = CompanionStages {
                model,
                t,
                obs: &mut *obs,
                w: &mut w,
                xt: &mut *xt,
                za: &mut *za,
                zb: &mut *zb,
                acc: &mut *acc,
                xq: &mut *xq,
                out,
                last: (0.0, 0.0),
                r: [r0, rh, rh, r1],
                i,
                h,
                limit,
                _s: std::marker::PhantomData,
            };
            rk4_step(&mut c, xm, &h)?;
            out = c.out;
        }
        if steps > 0 {
            w.end_run(xq);
        }
        let s = w.sample(model, 0, out.0, out.1, out.2, xm, roughness[steps]);
        model.guard(&s, steps, dt, limit)?;
        if let Some(j) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::Diverged {
                time: steps as f64 * dt,
                step: steps,
                reason: format!("state {j} is not finite"),
            });
        }
        obs.observe(steps, &s);
        Ok(())
    }
}

/// The companion-form loop's work in [`rk4_step`] (step `i`): the contact at the track's stage
/// outputs, and after each stage argument the fused pass giving the next stage's track argument.
struct CompanionStages<'a, T, O, S, W> {
    model: &'a Model,
    t: &'a T,
    obs: &'a mut O,
    w: &'a mut W,
    /// The track state, its two stage arguments (ping-pong) and stage accumulator.
    xt: &'a mut [f64],
    za: &'a mut [f64],
    zb: &'a mut [f64],
    acc: &'a mut [f64],
    /// The wheel modes' state.
    xq: &'a mut [f64],
    /// The contact-point outputs (x_r, y_r, theta_r) of the next stage (theta_r: stage 1 only).
    out: (f64, f64, f64),
    /// (f_v, f_l) of the last stage.
    last: (f64, f64),
    /// The roughness at the four stages.
    r: [f64; 4],
    i: usize,
    h: Rk4<f64>,
    limit: f64,
    _s: std::marker::PhantomData<S>,
}

impl<T: FusedStages, O: Observer, S: F4, W: WheelPart<S>> Stages
    for CompanionStages<'_, T, O, S, W>
{
    type Mech = [f64; MECH_STATES];
    type Contact = Sample;
    type Stop = Error;

    #[inline(always)]
    fn contact(&mut self, k: usize, z: &Self::Mech) -> Sample {
        let (xr, yr, theta) = self.out;
        self.w.sample(self.model, k, xr, yr, theta, z, self.r[k])
    }

    #[inline(always)]
    fn observe(&mut self, _x: &Self::Mech, s: &Sample) -> Result<()> {
        self.model.guard(s, self.i, self.h.dt, self.limit)?;
        self.obs.observe(self.i, s);
        Ok(())
    }

    #[inline(always)]
    fn keep(&mut self, k: usize, s: &Sample) {
        self.w.record(k, s);
        self.last = (s.fv, s.fl);
    }

    #[inline(always)]
    fn derivative(&self, z: &Self::Mech, s: &Sample) -> Self::Mech {
        self.model.mech_derivative(z, s, self.model.load)
    }

    #[inline(always)]
    fn after(&mut self, k: usize) {
        let pass = self.i > 0;
        let (fv, fl) = self.last;
        let Rk4 { h2, dt, h6, .. } = self.h;
        let t = self.t;
        match k {
            0 => {
                if pass {
                    self.w.advance(self.xq, 0);
                }
                let o = t.stage::<S>(self.xt, self.xt, self.za, self.acc, fv, fl, h2, 1.0, true);
                self.out = (o.0, o.1, 0.0);
            }
            1 => {
                let o = t.stage::<S>(self.xt, self.za, self.zb, self.acc, fv, fl, h2, 2.0, false);
                self.out = (o.0, o.1, 0.0);
            }
            2 => {
                if pass {
                    self.w.advance(self.xq, 1);
                }
                let o = t.stage::<S>(self.xt, self.zb, self.za, self.acc, fv, fl, dt, 2.0, false);
                self.out = (o.0, o.1, 0.0);
            }
            _ => {
                self.w.end_step(pass);
                self.out = t.finish::<S>(self.xt, self.za, self.acc, fv, fl, h6);
            }
        }
    }
}
