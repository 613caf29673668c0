//! The step loop of the companion-form track (the paper's realisation, eq. 3): the track's
//! states are stepped by RK4 with the wheel and small-mass states, one fused stage pass over
//! them per RK4 stage ([`FusedStages`]).

use crate::error::{Error, Result};
use crate::integrate::{RunOptions, Workspace};
use crate::model::{Model, MECH_STATES};
use crate::observe::Observer;
use crate::simd::F4;
use crate::step::{rk4_chain, simd_dispatch, Rk4, WheelPart};
use crate::track::FusedStages;
use crate::wheel::WheelStep;

impl Model {
    /// [`Model::run`] on the companion-form track `t`.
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
        let portable = opts.portable_simd;
        companion_dispatch(self, t, roughness, dt, opts, ws, obs, wheel, portable)
    }
}

simd_dispatch! {
    /// The companion-form loop compiled for the CPU's SIMD ([`simd_dispatch!`]).
    fn companion_dispatch<T: FusedStages, O: Observer>(
        model: &Model,
        t: &T,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        ws: &mut Workspace,
        obs: &mut O,
    ) -> Result<()> => companion_loop;
}

/// The companion-form loop, compiled into [`companion_dispatch`]'s instantiations.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn companion_loop<T: FusedStages, O: Observer, S: F4, W: WheelPart<S>>(
    model: &Model,
    t: &T,
    roughness: &[f64],
    dt: f64,
    opts: &RunOptions,
    ws: &mut Workspace,
    obs: &mut O,
    mut w: W,
) -> Result<()> {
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
        let pass = i > 0;
        let r = [r0, rh, rh, r1];
        let Rk4 { h2, dt, h6, .. } = h;
        // (f_v, f_l) of the last stage, for the track's fused stage.
        let mut last: (f64, f64);
        rk4_chain! {
            x: &mut *xm,
            h: &h,
            contact(k, z) => w.sample(model, k, out.0, out.1, out.2, z, r[k]),
            observe(_x, s) => {
                model.guard(s, i, dt, limit)?;
                obs.observe(i, s);
            },
            keep(k, s) => {
                w.record(k, s);
                last = (s.fv, s.fl);
            },
            derivative(z, s) => model.mech_derivative(z, s, model.load),
            // The track's stage arguments, fused with its derivative (ping-pong between za and
            // zb), and the pass over the wheel's modes in two pieces.
            after(k) => {
                let (fv, fl) = last;
                match k {
                    0 => {
                        if pass {
                            w.advance(xq, 0);
                        }
                        let o = t.stage::<S>(xt, xt, za, acc, fv, fl, h2, 1.0, true);
                        out = (o.0, o.1, 0.0);
                    }
                    1 => {
                        let o = t.stage::<S>(xt, za, zb, acc, fv, fl, h2, 2.0, false);
                        out = (o.0, o.1, 0.0);
                    }
                    2 => {
                        if pass {
                            w.advance(xq, 1);
                        }
                        let o = t.stage::<S>(xt, zb, za, acc, fv, fl, dt, 2.0, false);
                        out = (o.0, o.1, 0.0);
                    }
                    _ => {
                        w.end_step(pass);
                        out = t.finish::<S>(xt, za, acc, fv, fl, h6);
                    }
                }
            },
        }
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
