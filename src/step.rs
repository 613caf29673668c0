//! The step: what the step loops of [`crate::integrate`], [`crate::batch`] and [`crate::moving`]
//! share: the RK4 arithmetic of the wheel and small-mass states, the divergence guard of a
//! sample, and the wheel's part of a step loop (rigid or flexible).

use nalgebra::Complex;

use crate::error::{Error, Result};
use crate::model::{Model, Sample, MECH_STATES};
use crate::simd::F4;
use crate::stability::{rk4_amplification, rk4_limit};
use crate::wheel::{WheelForces, WheelOutputs, WheelStep, WheelSums};

/// x + h k for the wheel and small-mass states (one RK4 stage argument), a fused multiply-add
/// per state (`f64::mul_add`: the FMA instruction in the AVX2 builds of the loops, the
/// correctly rounded library fma on the portable path; the batched kernel repeats it).
#[inline(always)]
pub(crate) fn stage_arg(x: &[f64], h: f64, k: &[f64; MECH_STATES]) -> [f64; MECH_STATES] {
    let mut z = [0.0; MECH_STATES];
    for ((zj, xj), kj) in z.iter_mut().zip(x).zip(k) {
        *zj = h.mul_add(*kj, *xj);
    }
    z
}

/// acc += w k (fused, as [`stage_arg`]).
#[inline(always)]
pub(crate) fn accumulate(acc: &mut [f64; MECH_STATES], w: f64, k: &[f64; MECH_STATES]) {
    for (a, kj) in acc.iter_mut().zip(k) {
        *a = w.mul_add(*kj, *a);
    }
}

/// x += h/6 (acc + k): the RK4 update of the wheel and small-mass states (fused, as
/// [`stage_arg`]).
#[inline(always)]
pub(crate) fn rk4_update(x: &mut [f64], h6: f64, acc: &[f64; MECH_STATES], k: &[f64; MECH_STATES]) {
    for ((xj, a), kj) in x.iter_mut().zip(acc).zip(k) {
        *xj = h6.mul_add(a + kj, *xj);
    }
}

/// The wheel's part of a step loop. [`Rigid`] does nothing and samples exactly as the paper's
/// model does (the rigid wheel's arithmetic is unchanged by the flexible wheel's existence);
/// [`Flexible`] steps the wheel's modes in closed form ([`WheelStep`]) with the same deferred
/// pass as the modal track: the stage outputs of step i are known at its start, and the pass that
/// advances the modes to z_i runs during step i, in [`PIECES`] pieces between its stages.
pub(crate) trait WheelPart<S: F4> {
    /// At the start of a run, from the modes' state `q`.
    fn begin(&mut self, q: &[f64]);
    /// The sample of stage `k` (0-based) from the track's contact-point outputs, the wheel and
    /// small-mass states `m` and the roughness `r`.
    #[allow(clippy::too_many_arguments)]
    fn sample(
        &self,
        model: &Model,
        k: usize,
        xr: f64,
        yr: f64,
        theta: f64,
        m: &[f64],
        r: f64,
    ) -> Sample;
    /// Keep the forces of stage `k`.
    fn record(&mut self, k: usize, s: &Sample);
    /// Piece `piece` (0..PIECES) of the pass advancing the modes' state `q` by the previous step.
    fn advance(&mut self, q: &mut [f64], piece: usize);
    /// End of a step (`pass`: whether this step ran a pass): the next step's stage outputs.
    fn end_step(&mut self, pass: bool);
    /// End of the run: the last pending pass, so that `q` is the final state.
    fn end_run(&mut self, q: &mut [f64]);
}

/// The paper's rigid wheel: no modes.
pub(crate) struct Rigid;

impl<S: F4> WheelPart<S> for Rigid {
    #[inline(always)]
    fn begin(&mut self, _q: &[f64]) {}
    #[inline(always)]
    fn sample(
        &self,
        model: &Model,
        _k: usize,
        xr: f64,
        yr: f64,
        theta: f64,
        m: &[f64],
        r: f64,
    ) -> Sample {
        model.sample(xr, yr, theta, m, r)
    }
    #[inline(always)]
    fn record(&mut self, _k: usize, _s: &Sample) {}
    #[inline(always)]
    fn advance(&mut self, _q: &mut [f64], _piece: usize) {}
    #[inline(always)]
    fn end_step(&mut self, _pass: bool) {}
    #[inline(always)]
    fn end_run(&mut self, _q: &mut [f64]) {}
}

/// The flexible wheel's modes in a step loop.
pub(crate) struct Flexible<'a, S> {
    step: &'a WheelStep,
    /// The current step's force-free stage outputs, and D of the state the pending pass gives.
    y: WheelOutputs,
    d: WheelOutputs,
    /// This step's stage forces, and the previous step's (which the pending pass applies).
    f: WheelForces,
    prev: WheelForces,
    sums: WheelSums<S>,
    cut: [usize; PIECES + 1],
}

/// Pieces of a step's pass over the wheel modes: one after stage 1's wheel/small-mass stage
/// argument and one after stage 3's, where the processor overlaps them with the latency-bound
/// contact evaluations. (Measured with benches/bench_wheel_modes.py: seven smaller pieces, one
/// after each stage argument and contact evaluation, cost ~15 ns more per step at 40 modes, the
/// per-piece loads and stores of the nine sums and the eight forces outweighing the overlap.)
const PIECES: usize = 2;

impl<'a, S: F4> Flexible<'a, S> {
    pub(crate) fn new(step: &'a WheelStep) -> Self {
        let nc = step.chunks();
        Flexible {
            step,
            y: WheelOutputs::default(),
            d: WheelOutputs::default(),
            f: WheelForces::default(),
            prev: WheelForces::default(),
            sums: step.sums::<S>(),
            cut: std::array::from_fn(|j| j * nc / PIECES),
        }
    }
}

impl<S: F4> WheelPart<S> for Flexible<'_, S> {
    fn begin(&mut self, q: &[f64]) {
        (self.y, self.d) = self.step.start(q);
    }
    #[inline(always)]
    fn sample(
        &self,
        model: &Model,
        k: usize,
        xr: f64,
        yr: f64,
        theta: f64,
        m: &[f64],
        r: f64,
    ) -> Sample {
        let w = self.step.stage(k, &self.y, &self.f);
        model.sample_at(xr, yr, theta, m, w, r)
    }
    #[inline(always)]
    fn record(&mut self, k: usize, s: &Sample) {
        (self.f.fv[k], self.f.flw[k]) = (s.fv, s.flw);
    }
    #[inline(always)]
    fn advance(&mut self, q: &mut [f64], piece: usize) {
        let (lo, hi) = (self.cut[piece], self.cut[piece + 1]);
        self.step
            .advance::<S>(q, lo, hi, &self.prev, &mut self.sums);
    }
    #[inline(always)]
    fn end_step(&mut self, pass: bool) {
        if pass {
            self.d = self.step.reduce(&self.sums);
            self.sums = self.step.sums::<S>();
        }
        self.y = self.step.next::<S>(&self.d, &self.f);
        self.prev = self.f;
    }
    fn end_run(&mut self, q: &mut [f64]) {
        let mut sums = self.step.sums::<S>();
        self.step
            .advance::<S>(q, 0, self.step.chunks(), &self.prev, &mut sums);
    }
}

impl Model {
    /// Divergence checks on one sample: non-finite outputs, runaway forces, and the small-mass
    /// mode (the stiffest, growing with f_v^(2/3)) leaving the RK4 stability region.
    #[inline(always)]
    pub(crate) fn guard(&self, s: &Sample, i: usize, dt: f64, limit: f64) -> Result<()> {
        let sum = s.fv + s.fl + s.flw + s.xw + s.xr + s.yw + s.yr + s.ym + s.xwc + s.ywc;
        if !sum.is_finite() || s.fv > limit || s.fl.abs() > limit || s.flw.abs() > limit {
            return Err(Error::Diverged {
                time: i as f64 * dt,
                step: i,
                reason: format!(
                    "forces f_v = {:.3e} N, f_l = {:.3e} N, f'_l = {:.3e} N (static load {:.3e} N)",
                    s.fv, s.fl, s.flw, self.load
                ),
            });
        }
        // Modes of m s^2 + c s + k_T = 0 (the small mass between the rail and the wheel, which
        // move far more slowly). Cheap exit while both c dt/m and k_T dt^2/m are below 1, where
        // every root lies well inside the RK4 region.
        if self.lateral && (s.c * dt * self.inv_m > 1.0 || s.kt * dt * dt * self.inv_m > 1.0) {
            let (b, k) = (s.c * self.inv_m, s.kt * self.inv_m);
            let disc = b * b - 4.0 * k;
            let lam = if disc >= 0.0 {
                Complex::new(-0.5 * (b + disc.sqrt()), 0.0)
            } else {
                Complex::new(-0.5 * b, 0.5 * (-disc).sqrt())
            };
            if rk4_amplification(lam * dt) > 1.0 {
                return Err(Error::Diverged {
                    time: i as f64 * dt,
                    step: i,
                    reason: format!(
                        "at f_v = {:.3e} N the small-mass mode ({:.3e}{:+.3e}j rad/s; c = {:.3e} N s/m, \
                         k_T = {:.3e} N/m) is outside the RK4 stability region for dt = {dt:.3e} s \
                         (stable up to about {:.3e} s)",
                        s.fv,
                        lam.re,
                        lam.im,
                        s.c,
                        s.kt,
                        rk4_limit(lam)
                    ),
                });
            }
        }
        Ok(())
    }
}
