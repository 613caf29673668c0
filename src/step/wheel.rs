//! The wheel's part of a step loop: the paper's rigid wheel, or the flexible wheel's modes
//! stepped in closed form beside the track's.

use crate::model::{Model, Sample};
use crate::simd::F4;
use crate::wheel::{WheelForces, WheelOutputs, WheelStep, WheelSums};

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
