//! The step loop of the modal track (`docs/model.md`, "Time stepping"): the same RK4 as the
//! companion loop, with the track's stage outputs taken from [`ModalStep`]'s closed form. The
//! stage outputs of step i are known at its start (Y(z_i), from the previous step's pass and
//! forces), the four stages are scalar work, and the pass over the modes that advances z_(i-1) to
//! z_i runs one step behind, a quarter of the chunks in each stage, where it overlaps the contact
//! evaluations (nothing in step i waits for it).
//!
//! The same loop runs the moving contact ([`crate::moving`]): the vertical rail under the contact
//! is a [`Rail`], the modal track's own vertical block ([`TrackRail`]) or the rail modes of a
//! finite track under a moving wheel.

use crate::error::{Error, Result};
use crate::integrate::{RunOptions, Workspace};
use crate::model::{Model, Sample, MECH_STATES};
use crate::observe::Observer;
use crate::simd::F4;
use crate::step::{dispatch, rk4_step, Rk4, Stages, StepLoop, WheelPart};
use crate::track::{ChunkSums, ModalStep, ModalTrack, StageForces, StageOutputs};
use crate::wheel::WheelStep;

/// The vertical rail under the contact, as the modal loop sees it.
pub(crate) trait Rail {
    /// The sample of stage `k` (0-based) at the track's contact-point outputs `xr`, `yr`, `theta`
    /// (x_r without the rail's own part), the wheel and small-mass states `m` and the roughness
    /// `r`; `f` holds the step's stage forces before stage `k`, `fp` is the previous stage's f_v.
    #[allow(clippy::too_many_arguments)]
    fn sample<S: F4, W: WheelPart<S>>(
        &self,
        w: &W,
        model: &Model,
        k: usize,
        xr: f64,
        yr: f64,
        theta: f64,
        m: &[f64],
        r: f64,
        f: &StageForces,
        fp: f64,
    ) -> Sample;
    /// After step `i` under the stage forces `f`: the rail to the next step.
    fn end_step<S: F4>(&mut self, i: usize, f: &StageForces);
    /// The rail's own states (after the model's in the final finiteness check).
    fn states(&self) -> &[f64];
}

/// The modal track's own vertical block: nothing to add.
pub(crate) struct TrackRail;

impl Rail for TrackRail {
    #[inline(always)]
    fn sample<S: F4, W: WheelPart<S>>(
        &self,
        w: &W,
        model: &Model,
        k: usize,
        xr: f64,
        yr: f64,
        theta: f64,
        m: &[f64],
        r: f64,
        _f: &StageForces,
        _fp: f64,
    ) -> Sample {
        w.sample(model, k, xr, yr, theta, m, r)
    }
    #[inline(always)]
    fn end_step<S: F4>(&mut self, _i: usize, _f: &StageForces) {}
    #[inline(always)]
    fn states(&self) -> &[f64] {
        &[]
    }
}

impl Model {
    /// [`Model::run`] on the modal track `t`, stepped in closed form ([`ModalStep`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn run_modal<O: Observer>(
        &self,
        t: &ModalTrack,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        ws: &mut Workspace,
        obs: &mut O,
        wheel: Option<&WheelStep>,
    ) -> Result<()> {
        let step = t.step(dt);
        ws.x.copy_from_slice(&self.static_state());
        let x = &mut ws.x[..];
        run_modal_loop(self, &step, roughness, dt, opts, x, obs, TrackRail, wheel)
    }
}

/// The modal loop of `model` from the state `x` (track, wheel and small mass, wheel modes) with
/// the vertical rail `rail`, compiled for the CPU's SIMD ([`dispatch`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_modal_loop<O: Observer, R: Rail>(
    model: &Model,
    step: &ModalStep,
    roughness: &[f64],
    dt: f64,
    opts: &RunOptions,
    x: &mut [f64],
    obs: &mut O,
    rail: R,
    wheel: Option<&WheelStep>,
) -> Result<()> {
    let run = ModalRun {
        model,
        step,
        roughness,
        dt,
        opts,
        x,
        obs,
        rail,
    };
    dispatch(run, wheel, opts.portable_simd)
}

/// The arguments of a modal run, for [`dispatch`].
struct ModalRun<'a, O, R> {
    model: &'a Model,
    step: &'a ModalStep,
    roughness: &'a [f64],
    dt: f64,
    opts: &'a RunOptions,
    x: &'a mut [f64],
    obs: &'a mut O,
    rail: R,
}

impl<O: Observer, R: Rail> StepLoop for ModalRun<'_, O, R> {
    type Output = Result<()>;

    #[inline(always)]
    fn run<S: F4, W: WheelPart<S>>(self, mut w: W) -> Result<()> {
        let ModalRun {
            model,
            step,
            roughness,
            dt,
            opts,
            x,
            obs,
            mut rail,
        } = self;
        let limit = opts.runaway_factor * model.load;
        let steps = roughness.len() - 1;
        let h = Rk4::new(dt);
        let (xt, xm) = x.split_at_mut(model.mech);
        // The wheel and small-mass states, and the wheel modes' (none for a rigid wheel).
        let Some((xm, xq)) = xm.split_first_chunk_mut::<MECH_STATES>() else {
            unreachable!("the state holds the wheel and small-mass states")
        };
        w.begin(xq);
        let nc = step.chunks();
        let cut = [0, nc / 4, nc / 2, (3 * nc) / 4, nc];
        // y: the stage outputs of the current step; d: D(z) of the state the pending pass
        // produces; prev: the forces that pass applies.
        let (mut y, mut d) = step.start(xt);
        let mut prev = StageForces::default();
        for i in 0..steps {
            let mut sums = step.sums::<S>();
            let e = step.inputs(&prev);
            let mut f = StageForces::default();
            let (r0, r1) = (roughness[i], roughness[i + 1]);
            let rh = 0.5 * (r0 + r1);
            let mut c = ModalStages {
                model,
                step,
                obs: &mut *obs,
                w: &mut w,
                rail: &rail,
                xt: &mut *xt,
                xq: &mut *xq,
                y: &y,
                d: &mut d,
                prev: &prev,
                f: &mut f,
                e: &e,
                sums: &mut sums,
                cut: &cut,
                r: [r0, rh, rh, r1],
                i,
                dt,
                limit,
            };
            rk4_step(&mut c, xm, &h)?;
            // The track now holds z_i (with D(z_i) in d): the next step's outputs follow from
            // this step's forces.
            y = step.next::<S>(&d, &f);
            prev = f;
            rail.end_step::<S>(i, &f);
        }
        if steps > 0 {
            let mut sums = step.sums::<S>();
            step.advance::<S>(xt, 0, nc, &step.inputs(&prev), &mut sums);
            w.end_run(xq);
        }
        let (r, fp) = (roughness[steps], prev.fv[3]);
        let s = rail.sample(&w, model, 0, y.x[0], y.y[0], y.theta, xm, r, &prev, fp);
        model.guard(&s, steps, dt, limit)?;
        if let Some(j) = x.iter().chain(rail.states()).position(|v| !v.is_finite()) {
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

/// The modal loop's work in [`rk4_step`] (step `i`): the contact at the closed form's stage
/// outputs, and between the stages the pieces of the deferred passes over the track's modes (a
/// quarter of the chunks each) and the wheel's.
struct ModalStages<'a, O, S, W, R> {
    model: &'a Model,
    step: &'a ModalStep,
    obs: &'a mut O,
    w: &'a mut W,
    rail: &'a R,
    /// The track state and the wheel modes' state.
    xt: &'a mut [f64],
    xq: &'a mut [f64],
    /// The stage outputs of the current step, and D(z) of the state the pending pass produces.
    y: &'a StageOutputs,
    d: &'a mut StageOutputs,
    /// The forces the pending pass applies (the previous step's), and this step's.
    prev: &'a StageForces,
    f: &'a mut StageForces,
    /// The pending pass's block inputs ([`ModalStep::inputs`] of `prev`) and its sums.
    e: &'a [[f64; 4]; 3],
    sums: &'a mut ChunkSums<S>,
    cut: &'a [usize; 5],
    /// The roughness at the four stages.
    r: [f64; 4],
    i: usize,
    dt: f64,
    limit: f64,
}

impl<O: Observer, S: F4, W: WheelPart<S>, R: Rail> Stages for ModalStages<'_, O, S, W, R> {
    type Mech = [f64; MECH_STATES];
    type Contact = Sample;
    type Stop = Error;

    #[inline(always)]
    fn contact(&mut self, k: usize, z: &Self::Mech) -> Sample {
        let (xr, yr, theta) = if k == 0 {
            (self.y.x[0], self.y.y[0], self.y.theta)
        } else {
            let (xr, yr) = self.step.stage_outputs(k, self.y, self.f);
            (xr, yr, 0.0)
        };
        let fp = if k > 0 {
            self.f.fv[k - 1]
        } else if self.i > 0 {
            self.prev.fv[3]
        } else {
            self.model.load
        };
        let r = self.r[k];
        (self.rail).sample(&*self.w, self.model, k, xr, yr, theta, z, r, self.f, fp)
    }

    #[inline(always)]
    fn observe(&mut self, _x: &Self::Mech, s: &Sample) -> Result<()> {
        self.model.guard(s, self.i, self.dt, self.limit)?;
        self.obs.observe(self.i, s);
        Ok(())
    }

    #[inline(always)]
    fn keep(&mut self, k: usize, s: &Sample) {
        (self.f.fv[k], self.f.fl[k]) = (s.fv, s.fl);
        self.w.record(k, s);
    }

    #[inline(always)]
    fn derivative(&self, z: &Self::Mech, s: &Sample) -> Self::Mech {
        self.model.mech_derivative(z, s, self.model.load)
    }

    #[inline(always)]
    fn after(&mut self, k: usize) {
        let pass = self.i > 0;
        if pass {
            let (lo, hi) = (self.cut[k], self.cut[k + 1]);
            self.step.advance::<S>(self.xt, lo, hi, self.e, self.sums);
            match k {
                0 => self.w.advance(self.xq, 0),
                2 => self.w.advance(self.xq, 1),
                3 => *self.d = self.step.reduce(self.sums),
                _ => {}
            }
        }
        if k == 3 {
            self.w.end_step(pass);
        }
    }
}
