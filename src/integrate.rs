//! Classical fixed-step fourth-order Runge-Kutta over the whole state (section 5), with
//! loss-of-contact handling (through the contact laws) and instability detection.
//!
//! The roughness is given sampled at the step, r[i] at t = i dt; the stages at t + dt/2 use the
//! linear interpolation (r[i] + r[i+1]) / 2. Sample i of every output is the state at t_i and the
//! forces computed from it with r[i] -- exactly the first RK4 stage of step i, so recording costs
//! nothing extra. The loop allocates nothing: the stage buffers live in [`Workspace`].

use crate::error::{positive, Error, Result};
use crate::model::{Dynamics, Model, MECH_STATES};
use crate::record::Selected;
use crate::simd::F4;
use crate::statistics::{summarise, Statistics, Summary, Windowed};
use crate::step::{accumulate, rk4_update, stage_arg, Flexible, Rigid, WheelPart};
use crate::track::{FusedStages, ModalStep, ModalTrack, StageForces};
use crate::wheel::WheelStep;

// The run's vocabulary, at the paths the crate has always offered (each item lives in the module
// of its concept).
pub use crate::observe::Observer;
pub use crate::record::{Recording, Series, SERIES};
pub use crate::stability::{rk4_amplification, stability_limit};

/// Preallocated RK4 buffers: the state, two stage arguments (ping-pong) and the stage
/// accumulator of the track states.
#[derive(Debug, Clone)]
pub struct Workspace {
    x: Vec<f64>,
    za: Vec<f64>,
    zb: Vec<f64>,
    acc: Vec<f64>,
}

impl Workspace {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Workspace {
        let (n, nt) = (model.len(), model.mech);
        Workspace {
            x: vec![0.0; n],
            za: vec![0.0; nt],
            zb: vec![0.0; nt],
            acc: vec![0.0; nt],
        }
    }

    /// Whether these buffers are `model`'s: its state length and its split into track and
    /// wheel (two models of one total length can split it differently).
    pub(crate) fn fits(&self, model: &Model) -> bool {
        self.x.len() == model.len() && self.za.len() == model.mech
    }

    /// The current state.
    pub fn state(&self) -> &[f64] {
        &self.x
    }
}

/// Options of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Check dt against the RK4 stability limit of the linearised system before stepping
    /// (default true).
    pub check_step: bool,
    /// A force beyond this multiple of the static load is taken as divergence (default 1e3: a
    /// vertical force of 1000 W needs an interpenetration of ~1 cm, far outside the model).
    pub runaway_factor: f64,
    /// Use the portable SIMD code even where AVX2 is available (default false). Both paths give
    /// bit-identical results; this switch exists to test that.
    pub portable_simd: bool,
    /// Let the batched kernel (`crate::batch`) use AVX-512 where the CPU has it (default true;
    /// false: AVX2). Every path gives the same bits; this switch exists to test that.
    pub avx512: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            check_step: true,
            runaway_factor: 1e3,
            portable_simd: false,
            avx512: true,
        }
    }
}

/// Validate the roughness and dt (names the parameter).
pub fn validate_input(roughness: &[f64], dt: f64) -> Result<()> {
    positive("dt", dt)?;
    if roughness.len() < 2 {
        return Err(Error::param(
            "roughness",
            format!("needs at least 2 samples, got {}", roughness.len()),
        ));
    }
    if let Some((i, v)) = roughness.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::param(
            "roughness",
            format!("must be finite, got {v} at index {i}"),
        ));
    }
    Ok(())
}

impl Model {
    /// Run from static equilibrium over `roughness` (sampled at t = i dt), sending every sample
    /// to `obs`. On success the workspace holds the final state.
    pub fn run<O: Observer>(
        &self,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        ws: &mut Workspace,
        obs: &mut O,
    ) -> Result<()> {
        validate_input(roughness, dt)?;
        if !ws.fits(self) {
            return Err(Error::param("workspace", "was made for another model"));
        }
        if opts.check_step {
            self.check_step(dt)?;
        }
        // The wheel modes' closed-form step, built once per run (None: the rigid wheel).
        let wheel = self.flex.as_ref().map(|f| f.step(dt));
        let wheel = wheel.as_ref();
        match &self.dynamics {
            Dynamics::Companion(t) => self.run_dispatch(&**t, roughness, dt, opts, ws, obs, wheel),
            Dynamics::Modal(t) => self.run_modal_dispatch(t, roughness, dt, opts, ws, obs, wheel),
        }
    }

    /// Run the step loop compiled for the widest SIMD the CPU offers. The loop is the same code
    /// either way; AVX2 only widens the vectors, and the FMA it is compiled with runs only the
    /// explicit fused multiply-adds (`Vector::mul_add` and `f64::mul_add`: the passes, the stage
    /// outputs, the wheel and small-mass stage arguments; docs/model.md, "Fused multiply-adds"),
    /// which the portable path computes as the correctly rounded library fma;
    /// no other product and sum is fused, so every result is bit-identical to the baseline SSE2
    /// build.
    #[allow(clippy::too_many_arguments)]
    fn run_dispatch<T: FusedStages, O: Observer>(
        &self,
        t: &T,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        ws: &mut Workspace,
        obs: &mut O,
        wheel: Option<&WheelStep>,
    ) -> Result<()> {
        #[cfg(target_arch = "x86_64")]
        {
            if !opts.portable_simd
                && std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU supports AVX2 and FMA, checked just above.
                return unsafe { self.run_avx2(t, roughness, dt, opts, ws, obs, wheel) };
            }
        }
        type S = wide::f64x4;
        match wheel {
            None => self.run_with::<T, O, S, _>(t, roughness, dt, opts, ws, obs, Rigid),
            Some(w) => {
                let w = Flexible::<S>::new(w);
                self.run_with::<T, O, S, _>(t, roughness, dt, opts, ws, obs, w)
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[allow(clippy::too_many_arguments)]
    fn run_avx2<T: FusedStages, O: Observer>(
        &self,
        t: &T,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        ws: &mut Workspace,
        obs: &mut O,
        wheel: Option<&WheelStep>,
    ) -> Result<()> {
        type S = crate::simd::Avx;
        match wheel {
            None => self.run_with::<T, O, S, _>(t, roughness, dt, opts, ws, obs, Rigid),
            Some(w) => {
                let w = Flexible::<S>::new(w);
                self.run_with::<T, O, S, _>(t, roughness, dt, opts, ws, obs, w)
            }
        }
    }

    /// The step loop, monomorphised for the track dynamics and the observer (inlined into the
    /// SIMD-width variants of [`Model::run_dispatch`]).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn run_with<T: FusedStages, O: Observer, S: F4, W: WheelPart<S>>(
        &self,
        t: &T,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        ws: &mut Workspace,
        obs: &mut O,
        mut w: W,
    ) -> Result<()> {
        ws.x.copy_from_slice(&self.static_state());
        let limit = opts.runaway_factor * self.load;
        let steps = roughness.len() - 1;
        let (h2, h6) = (0.5 * dt, dt / 6.0);
        let Workspace { x, za, zb, acc } = ws;
        let (xt, xm) = x.split_at_mut(self.mech);
        // The wheel and small-mass states, and the wheel modes' (none for a rigid wheel).
        let (xm, xq) = xm.split_at_mut(MECH_STATES);
        w.begin(xq);
        let (za, zb, acc) = (&mut za[..], &mut zb[..], &mut acc[..]);
        let mut out = t.outputs_simd::<S>(xt);
        for i in 0..steps {
            let pass = i > 0;
            let (r0, r1) = (roughness[i], roughness[i + 1]);
            let rh = 0.5 * (r0 + r1);
            // Stage 1 at (t_i, x): this is sample i.
            let s1 = w.sample(self, 0, out.0, out.1, out.2, xm, r0);
            self.guard(&s1, i, dt, limit)?;
            obs.observe(i, &s1);
            w.record(0, &s1);
            let k = self.mech_derivative(xm, &s1, self.load);
            let mut accm = k;
            let zm = stage_arg(xm, h2, &k);
            if pass {
                w.advance(xq, 0);
            }
            let o = t.stage::<S>(xt, xt, za, acc, s1.fv, s1.fl, h2, 1.0, true);
            // Stage 2 at (t_i + dt/2, x + dt/2 k1).
            let s2 = w.sample(self, 1, o.0, o.1, 0.0, &zm, rh);
            w.record(1, &s2);
            let k = self.mech_derivative(&zm, &s2, self.load);
            accumulate(&mut accm, 2.0, &k);
            let zm = stage_arg(xm, h2, &k);
            let o = t.stage::<S>(xt, za, zb, acc, s2.fv, s2.fl, h2, 2.0, false);
            // Stage 3 at (t_i + dt/2, x + dt/2 k2).
            let s3 = w.sample(self, 2, o.0, o.1, 0.0, &zm, rh);
            w.record(2, &s3);
            let k = self.mech_derivative(&zm, &s3, self.load);
            accumulate(&mut accm, 2.0, &k);
            let zm = stage_arg(xm, dt, &k);
            if pass {
                w.advance(xq, 1);
            }
            let o = t.stage::<S>(xt, zb, za, acc, s3.fv, s3.fl, dt, 2.0, false);
            // Stage 4 at (t_i + dt, x + dt k3), then x += dt/6 (k1 + 2 k2 + 2 k3 + k4).
            let s4 = w.sample(self, 3, o.0, o.1, 0.0, &zm, r1);
            w.record(3, &s4);
            let k = self.mech_derivative(&zm, &s4, self.load);
            rk4_update(xm, h6, &accm, &k);
            w.end_step(pass);
            out = t.finish::<S>(xt, za, acc, s4.fv, s4.fl, h6);
        }
        if steps > 0 {
            w.end_run(xq);
        }
        let s = w.sample(self, 0, out.0, out.1, out.2, xm, roughness[steps]);
        self.guard(&s, steps, dt, limit)?;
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

    /// [`Model::run_dispatch`] for the modal track, stepped in closed form ([`ModalStep`]).
    #[allow(clippy::too_many_arguments)]
    fn run_modal_dispatch<O: Observer>(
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
        #[cfg(target_arch = "x86_64")]
        {
            if !opts.portable_simd
                && std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU supports AVX2 and FMA, checked just above.
                return unsafe { self.run_modal_avx2(&step, roughness, dt, opts, ws, obs, wheel) };
            }
        }
        type S = wide::f64x4;
        match wheel {
            None => self.run_modal_with::<O, S, _>(&step, roughness, dt, opts, ws, obs, Rigid),
            Some(w) => {
                let w = Flexible::<S>::new(w);
                self.run_modal_with::<O, S, _>(&step, roughness, dt, opts, ws, obs, w)
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[allow(clippy::too_many_arguments)]
    fn run_modal_avx2<O: Observer>(
        &self,
        step: &ModalStep,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        ws: &mut Workspace,
        obs: &mut O,
        wheel: Option<&WheelStep>,
    ) -> Result<()> {
        type S = crate::simd::Avx;
        match wheel {
            None => self.run_modal_with::<O, S, _>(step, roughness, dt, opts, ws, obs, Rigid),
            Some(w) => {
                let w = Flexible::<S>::new(w);
                self.run_modal_with::<O, S, _>(step, roughness, dt, opts, ws, obs, w)
            }
        }
    }

    /// The step loop of the modal track (`docs/model.md`, "Time stepping"): the same RK4 as
    /// [`Model::run_with`], with the track's stage outputs taken from [`ModalStep`]'s closed form.
    /// The stage outputs of step i are known at its start (Y(z_i), from the previous step's
    /// pass and forces), the four stages are scalar work, and the pass over the modes that
    /// advances z_(i-1) to z_i runs one step behind, a quarter of the chunks in each stage, where
    /// it overlaps the contact evaluations (nothing in step i waits for it).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn run_modal_with<O: Observer, S: F4, W: WheelPart<S>>(
        &self,
        step: &ModalStep,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        ws: &mut Workspace,
        obs: &mut O,
        mut w: W,
    ) -> Result<()> {
        ws.x.copy_from_slice(&self.static_state());
        let limit = opts.runaway_factor * self.load;
        let steps = roughness.len() - 1;
        let (h2, h6) = (0.5 * dt, dt / 6.0);
        let (xt, xm) = ws.x.split_at_mut(self.mech);
        // The wheel and small-mass states, and the wheel modes' (none for a rigid wheel).
        let (xm, xq) = xm.split_at_mut(MECH_STATES);
        w.begin(xq);
        let nc = step.chunks();
        let cut = [0, nc / 4, nc / 2, (3 * nc) / 4, nc];
        // y: the stage outputs of the current step; d: D(z) of the state the pending pass
        // produces; prev: the forces that pass applies.
        let (mut y, mut d) = step.start(xt);
        let mut prev = StageForces::default();
        for i in 0..steps {
            let pass = i > 0;
            let mut sums = step.sums::<S>();
            let e = step.inputs(&prev);
            let mut f = StageForces::default();
            let (r0, r1) = (roughness[i], roughness[i + 1]);
            let rh = 0.5 * (r0 + r1);
            // Stage 1 at (t_i, x): this is sample i.
            let s1 = w.sample(self, 0, y.x[0], y.y[0], y.theta, xm, r0);
            self.guard(&s1, i, dt, limit)?;
            obs.observe(i, &s1);
            (f.fv[0], f.fl[0]) = (s1.fv, s1.fl);
            w.record(0, &s1);
            let k = self.mech_derivative(xm, &s1, self.load);
            let mut accm = k;
            let zm = stage_arg(xm, h2, &k);
            if pass {
                step.advance::<S>(xt, cut[0], cut[1], &e, &mut sums);
                w.advance(xq, 0);
            }
            // Stage 2 at (t_i + dt/2, x + dt/2 k1).
            let (xr, yr) = step.stage_outputs(1, &y, &f);
            let s2 = w.sample(self, 1, xr, yr, 0.0, &zm, rh);
            (f.fv[1], f.fl[1]) = (s2.fv, s2.fl);
            w.record(1, &s2);
            let k = self.mech_derivative(&zm, &s2, self.load);
            accumulate(&mut accm, 2.0, &k);
            let zm = stage_arg(xm, h2, &k);
            if pass {
                step.advance::<S>(xt, cut[1], cut[2], &e, &mut sums);
            }
            // Stage 3 at (t_i + dt/2, x + dt/2 k2).
            let (xr, yr) = step.stage_outputs(2, &y, &f);
            let s3 = w.sample(self, 2, xr, yr, 0.0, &zm, rh);
            (f.fv[2], f.fl[2]) = (s3.fv, s3.fl);
            w.record(2, &s3);
            let k = self.mech_derivative(&zm, &s3, self.load);
            accumulate(&mut accm, 2.0, &k);
            let zm = stage_arg(xm, dt, &k);
            if pass {
                step.advance::<S>(xt, cut[2], cut[3], &e, &mut sums);
                w.advance(xq, 1);
            }
            // Stage 4 at (t_i + dt, x + dt k3), then x += dt/6 (k1 + 2 k2 + 2 k3 + k4).
            let (xr, yr) = step.stage_outputs(3, &y, &f);
            let s4 = w.sample(self, 3, xr, yr, 0.0, &zm, r1);
            (f.fv[3], f.fl[3]) = (s4.fv, s4.fl);
            w.record(3, &s4);
            let k = self.mech_derivative(&zm, &s4, self.load);
            rk4_update(xm, h6, &accm, &k);
            if pass {
                step.advance::<S>(xt, cut[3], cut[4], &e, &mut sums);
                d = step.reduce(&sums);
            }
            w.end_step(pass);
            // The track now holds z_i (with D(z_i) in d): the next step's outputs follow from
            // this step's forces.
            y = step.next::<S>(&d, &f);
            prev = f;
        }
        if steps > 0 {
            let mut sums = step.sums::<S>();
            step.advance::<S>(xt, 0, nc, &step.inputs(&prev), &mut sums);
            w.end_run(xq);
        }
        let s = w.sample(self, 0, y.x[0], y.y[0], y.theta, xm, roughness[steps]);
        self.guard(&s, steps, dt, limit)?;
        if let Some(j) = ws.x.iter().position(|v| !v.is_finite()) {
            return Err(Error::Diverged {
                time: steps as f64 * dt,
                step: steps,
                reason: format!("state {j} is not finite"),
            });
        }
        obs.observe(steps, &s);
        Ok(())
    }

    /// Run and return every output series (length = `roughness.len()`).
    pub fn simulate(&self, roughness: &[f64], dt: f64, opts: &RunOptions) -> Result<Series> {
        simulate_with(self, roughness, dt, opts)
    }

    /// Run, keeping what `rec` asks for, with the [`Summary`] of every sample `i >= settle`
    /// (NaN statistics if the window is empty). The buffers are allocated before stepping,
    /// fallibly: a record too long for the memory is [`Error::OutOfMemory`].
    pub fn record(
        &self,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        rec: &Recording,
        settle: usize,
    ) -> Result<(Series, Summary)> {
        record_with(self, roughness, dt, opts, rec, settle)
    }
}

/// A model that runs from its static equilibrium under any [`Observer`]: the continuous track's
/// [`Model`] and the moving contact's `MovingModel` share [`simulate_with`] and [`record_with`].
pub(crate) trait ObservedRun {
    /// The static load W, N (the statistics' reference).
    fn static_load(&self) -> f64;
    /// One run over `roughness`, every sample passed to `obs`.
    fn run_observed<O: Observer>(
        &self,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        obs: &mut O,
    ) -> Result<()>;
}

impl ObservedRun for Model {
    fn static_load(&self) -> f64 {
        self.load
    }

    fn run_observed<O: Observer>(
        &self,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        obs: &mut O,
    ) -> Result<()> {
        let mut ws = Workspace::new(self);
        self.run(roughness, dt, opts, &mut ws, obs)
    }
}

/// Run `model` and return every output series (length = `roughness.len()`).
pub(crate) fn simulate_with<M: ObservedRun>(
    model: &M,
    roughness: &[f64],
    dt: f64,
    opts: &RunOptions,
) -> Result<Series> {
    let mut series = Series::new(roughness.len(), &Recording::default())?;
    model.run_observed(roughness, dt, opts, &mut series)?;
    Ok(series)
}

/// Run `model`, keeping what `rec` asks for, with the [`Summary`] of every sample `i >= settle`
/// (NaN statistics if the window is empty); the buffers are allocated before stepping, fallibly.
pub(crate) fn record_with<M: ObservedRun>(
    model: &M,
    roughness: &[f64],
    dt: f64,
    opts: &RunOptions,
    rec: &Recording,
    settle: usize,
) -> Result<(Series, Summary)> {
    let mut series = Series::new(roughness.len(), rec)?;
    let load = model.static_load();
    if series.full {
        // Every sample of every series is kept: the statistics are taken from f_v, f_l and
        // y_w after the run (the same pushes in the same order as while stepping, so the
        // same bits), and the step loop is the plain full recording's.
        model.run_observed(roughness, dt, opts, &mut series)?;
        let (fv, fl, yw) = (series.row(0), series.row(1), series.row(5));
        let summary = summarise(fv, fl, yw, settle, load);
        return Ok((series, summary));
    }
    let mut obs = Windowed {
        start: settle,
        stats: Statistics::new(load),
        inner: Selected(&mut series),
    };
    model.run_observed(roughness, dt, opts, &mut obs)?;
    let summary = obs.stats.summary();
    Ok((series, summary))
}
