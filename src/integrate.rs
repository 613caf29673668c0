//! Classical fixed-step fourth-order Runge-Kutta over the whole state (section 5), with
//! loss-of-contact handling (through the contact laws) and instability detection.
//!
//! The roughness is given sampled at the step, r[i] at t = i dt; the stages at t + dt/2 use the
//! linear interpolation (r[i] + r[i+1]) / 2. Sample i of every output is the state at t_i and the
//! forces computed from it with r[i] -- exactly the first RK4 stage of step i, so recording costs
//! nothing extra. The loop allocates nothing: the stage buffers live in [`Workspace`].

use nalgebra::Complex;

use std::mem::MaybeUninit;

use crate::error::{positive, try_with_capacity, try_zeroed, Error, Result};
use crate::model::{Dynamics, Model, Sample, MECH_STATES};
use crate::simd::F4;
use crate::statistics::{summarise, Statistics, Summary, Windowed};
use crate::track::{FusedStages, ModalStep, ModalTrack, Realisation, StageForces};
use crate::wheel::{WheelForces, WheelOutputs, WheelStep, WheelSums};

/// RK4's amplification factor R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 for dy/dt = lambda y, z = lambda dt.
pub fn rk4_amplification(z: Complex<f64>) -> f64 {
    let r = Complex::new(1.0, 0.0) + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)));
    r.norm()
}

/// Largest tau with |R(lambda tau)| <= 1 along the ray from the origin (bisection; the RK4
/// stability region is star-shaped about 0 in the left half-plane).
pub(crate) fn rk4_limit(lambda: Complex<f64>) -> f64 {
    let mag = lambda.norm();
    if mag == 0.0 {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (0.0, 3.0 / mag);
    if rk4_amplification(lambda * hi) <= 1.0 {
        return hi;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if rk4_amplification(lambda * mid) <= 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The RK4 stability limit of the model linearised at static equilibrium: the largest dt for which
/// every eigenvalue of the Jacobian lies in the RK4 stability region, with the limiting eigenvalue.
///
/// The Jacobian is taken in the modal realisation whatever the model uses (eigenvalues do not
/// depend on the realisation, and the companion form's 1e55 entries would spoil them).
pub fn stability_limit(model: &Model) -> Result<(f64, Complex<f64>)> {
    let (track, wheel, contact, op) = model.parts();
    let modal = match Model::realise(track, Realisation::Modal, wheel, contact, op) {
        Ok(m) => m,
        // Repeated poles: no modal form; the companion Jacobian is the best we have.
        Err(Error::RepeatedPole { .. }) => model.clone(),
        Err(e) => return Err(e),
    };
    let jac = modal.static_jacobian();
    // States coupled to nothing (the modal form's padding lanes) are eigenvectors with their
    // diagonal entry as eigenvalue; leaving them out keeps the eigensolver's problem small.
    let n = jac.nrows();
    let decoupled = |j: usize| (0..n).all(|i| i == j || (jac[(i, j)] == 0.0 && jac[(j, i)] == 0.0));
    let (free, coupled): (Vec<usize>, Vec<usize>) = (0..n).partition(|&j| decoupled(j));
    let reduced = nalgebra::DMatrix::from_fn(coupled.len(), coupled.len(), |i, j| {
        jac[(coupled[i], coupled[j])]
    });
    let mut eig = crate::eig::eigenvalues(&reduced).ok_or_else(|| {
        Error::param(
            "track",
            "the eigenvalues of the linearised model did not converge; cannot check dt",
        )
    })?;
    eig.extend(free.iter().map(|&j| Complex::new(jac[(j, j)], 0.0)));
    let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let mut best = (f64::INFINITY, Complex::new(0.0, 0.0));
    for &l in eig.iter() {
        // The free lateral wheel position gives an exact zero eigenvalue, which comes out of the
        // eigensolver as ~1e-16 of the largest: it limits nothing.
        if l.norm() <= 1e-10 * scale {
            continue;
        }
        let t = rk4_limit(l);
        if t < best.0 {
            best = (t, l);
        }
    }
    Ok(best)
}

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

/// Receives every sample of a run (sample i at t = i dt).
pub trait Observer {
    /// Called once per sample, in order.
    fn observe(&mut self, i: usize, s: &Sample);
}

/// Names of the float series of [`Series`], in storage order ([`Series::row`]`(k)`).
pub const SERIES: [&str; 11] = [
    "vertical_force",
    "lateral_force",
    "lateral_force_wheel",
    "wheel_vertical",
    "rail_vertical",
    "wheel_lateral",
    "rail_lateral",
    "rail_rotation",
    "small_mass_lateral",
    "wheel_contact_vertical",
    "wheel_contact_lateral",
];

/// What a run keeps: which of the [`SERIES`] and `in_contact`, and every how many samples.
///
/// Statistics ([`crate::statistics`]) see every sample whatever is kept.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Recording {
    /// `series[k]`: keep [`SERIES`]`[k]` (default all).
    pub series: [bool; SERIES.len()],
    /// Keep `in_contact` (default true).
    pub in_contact: bool,
    /// Keep samples `0, every, 2 every, ...` (default 1: every sample).
    pub every: usize,
}

impl Default for Recording {
    fn default() -> Self {
        Recording {
            series: [true; SERIES.len()],
            in_contact: true,
            every: 1,
        }
    }
}

impl Recording {
    /// Keep the outputs named in `names` (those of [`SERIES`] and `"in_contact"`) every `every`
    /// samples. Errors name `outputs` or `every`.
    pub fn from_names<S: AsRef<str>>(names: &[S], every: usize) -> Result<Recording> {
        if every < 1 {
            return Err(Error::param(
                "every",
                format!("must be at least 1, got {every}"),
            ));
        }
        let mut rec = Recording {
            series: [false; SERIES.len()],
            in_contact: false,
            every,
        };
        for name in names {
            let name = name.as_ref();
            if name == "in_contact" {
                rec.in_contact = true;
            } else if let Some(k) = SERIES.iter().position(|s| *s == name) {
                rec.series[k] = true;
            } else {
                return Err(Error::param(
                    "outputs",
                    format!(
                        "unknown output {name:?}; expected some of {:?} and \"in_contact\"",
                        SERIES
                    ),
                ));
            }
        }
        Ok(rec)
    }

    /// Whether every series and every sample is kept.
    pub fn is_full(&self) -> bool {
        self.every == 1 && self.in_contact && self.series.iter().all(|k| *k)
    }

    /// Samples kept of a run of `n` samples: `0, every, ...` up to `n - 1`.
    pub fn kept_samples(&self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (n - 1) / self.every + 1
        }
    }
}

/// Time series of the outputs a [`Recording`] keeps (by default every output at every sample),
/// preallocated to the run length.
///
/// The float series live in one allocation, one row per kept series in [`SERIES`] order: a
/// caller that runs simulations in a loop then gets the same block back from the allocator each
/// time, instead of fresh ones whose pages the kernel must fault in (measured ~1 ms of a
/// 6 ms paper-case run on this machine). The block is not zeroed (0.1-0.2 ms for the 4.8 MB of
/// the paper case): the samples are stored in order, and only the stored ones are ever read
/// (`filled`; [`Series::into_parts`] zeroes what a failed run left unwritten).
#[derive(Debug, Clone, Default)]
pub struct Series {
    n: usize,
    every: usize,
    next: usize,
    pub(crate) full: bool,
    /// `row_of[k]`: the row of [`SERIES`]`[k]` in `rows`, or `usize::MAX` if it is not kept.
    row_of: [usize; SERIES.len()],
    /// Samples `0..filled` of every kept row are written (in order; the rest is uninitialised).
    filled: usize,
    rows: Vec<MaybeUninit<f64>>,
    /// f_v > 0 (empty if not kept).
    pub in_contact: Vec<bool>,
}

macro_rules! series_rows {
    ($($(#[$doc:meta])* $name:ident = $k:expr;)*) => {
        $(
            $(#[$doc])*
            pub fn $name(&self) -> &[f64] {
                self.row($k)
            }
        )*
    };
}

impl Series {
    /// Buffers for every output at each of `n` samples (panics if the memory is not there: use
    /// [`Series::new`] for sizes that come from a user).
    pub fn with_len(n: usize) -> Series {
        Series::new(n, &Recording::default()).expect("memory for the series")
    }

    /// Buffers for what `rec` keeps of a run of `n` samples, allocated fallibly
    /// ([`Error::OutOfMemory`]).
    pub fn new(n: usize, rec: &Recording) -> Result<Series> {
        if rec.every < 1 {
            return Err(Error::param("every", "must be at least 1, got 0"));
        }
        let m = rec.kept_samples(n);
        let mut row_of = [usize::MAX; SERIES.len()];
        let mut rows = 0;
        for (k, keep) in rec.series.iter().enumerate() {
            if *keep {
                row_of[k] = rows;
                rows += 1;
            }
        }
        let len = rows.checked_mul(m).ok_or_else(|| Error::OutOfMemory {
            what: "the output series".to_string(),
            bytes: usize::MAX,
        })?;
        Ok(Series {
            n: m,
            every: rec.every,
            next: 0,
            full: rec.is_full(),
            row_of,
            filled: 0,
            rows: {
                let mut rows = try_with_capacity(len, "the output series")?;
                rows.resize(len, MaybeUninit::uninit());
                rows
            },
            in_contact: try_zeroed(if rec.in_contact { m } else { 0 }, "the in_contact series")?,
        })
    }

    /// Number of samples kept.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Samples kept: every `every()`-th of the run.
    pub fn every(&self) -> usize {
        self.every
    }

    /// Whether [`SERIES`]`[k]` is kept.
    pub fn has(&self, k: usize) -> bool {
        self.row_of.get(k).is_some_and(|r| *r != usize::MAX)
    }

    /// Series `k` of [`SERIES`] (empty if it is not kept).
    pub fn row(&self, k: usize) -> &[f64] {
        match self.row_of.get(k) {
            Some(&r) if r != usize::MAX => {
                let row = &self.rows[r * self.n..r * self.n + self.filled];
                // SAFETY: samples 0..filled of every kept row have been written (`filled` only
                // grows after a sample is stored in all of them), and MaybeUninit<f64> has the
                // layout of f64.
                unsafe { &*(row as *const [MaybeUninit<f64>] as *const [f64]) }
            }
            _ => &[],
        }
    }

    series_rows! {
        /// f_v, N.
        vertical_force = 0;
        /// f_l on the rail, N.
        lateral_force = 1;
        /// f'_l on the wheel, N.
        lateral_force_wheel = 2;
        /// x_w, m.
        wheel_vertical = 3;
        /// x_r (contact point), m.
        rail_vertical = 4;
        /// y_w, m.
        wheel_lateral = 5;
        /// y_r (contact point), m.
        rail_lateral = 6;
        /// theta_r, rad.
        rail_rotation = 7;
        /// y_m, m.
        small_mass_lateral = 8;
        /// The wheel's contact point, vertical (x_w plus the modes), m.
        wheel_contact_vertical = 9;
        /// The wheel's contact point, lateral (y_w plus the modes), m.
        wheel_contact_lateral = 10;
    }

    /// The kept float series as one row-major (rows, len) block in [`SERIES`] order, the
    /// [`SERIES`] indices of its rows, and `in_contact`.
    pub fn into_parts(self) -> (Vec<f64>, Vec<usize>, Vec<bool>) {
        let kept = (0..SERIES.len())
            .filter(|k| self.row_of[*k] != usize::MAX)
            .collect();
        let mut rows = self.rows;
        if self.filled < self.n {
            // A run that stopped early: the samples it did not reach read as zero.
            for r in rows.chunks_mut(self.n.max(1)) {
                r[self.filled..].fill(MaybeUninit::new(0.0));
            }
        }
        let mut rows = std::mem::ManuallyDrop::new(rows);
        let (ptr, len, cap) = (rows.as_mut_ptr(), rows.len(), rows.capacity());
        // SAFETY: every element is initialised (written by the run or just above), and
        // MaybeUninit<f64> has the size and alignment of f64, so the allocation is a valid
        // Vec<f64> of the same length and capacity; `rows` is not dropped.
        let rows = unsafe { Vec::from_raw_parts(ptr.cast::<f64>(), len, cap) };
        (rows, kept, self.in_contact)
    }

    /// Store sample `i` (a kept one) of a decimated or partial recording. Out of line: it runs
    /// for one sample in `every`, and keeps the full recording's inlined stores small.
    #[inline(never)]
    fn store_selected(&mut self, s: &Sample) {
        let j = self.next / self.every;
        // In order only (`filled`): sample j is the next one of every kept row.
        if j != self.filled || j >= self.n {
            return;
        }
        let values = [
            s.fv, s.fl, s.flw, s.xw, s.xr, s.yw, s.yr, s.theta, s.ym, s.xwc, s.ywc,
        ];
        for (r, v) in self.row_of.iter().zip(values) {
            if *r != usize::MAX {
                self.rows[r * self.n + j] = MaybeUninit::new(v);
            }
        }
        if let Some(c) = self.in_contact.get_mut(j) {
            *c = s.fv > 0.0;
        }
        self.next += self.every;
        self.filled = j + 1;
    }
}

/// The observer of a partial recording (some series, or every k-th sample) into a [`Series`].
pub(crate) struct Selected<'a>(pub(crate) &'a mut Series);

impl Observer for Selected<'_> {
    #[inline(always)]
    fn observe(&mut self, i: usize, s: &Sample) {
        if i == self.0.next {
            self.0.store_selected(s);
        }
    }
}

/// The full recording (every series, every sample); a [`Series`] made for a partial
/// [`Recording`] records through [`Model::record`] instead (as an observer it then stores
/// nothing).
impl Observer for Series {
    #[inline(always)]
    fn observe(&mut self, i: usize, s: &Sample) {
        // Samples are stored in order only (what `filled` relies on; a run observes 0, 1, ...).
        if !self.full || i != self.filled {
            return;
        }
        // Plain stores (no loop over an array of values): this is inlined into the AVX2 step
        // loop, where an out-of-line iterator adapter would run without AVX2.
        let (n, r) = (self.n, &mut self.rows);
        r[i] = MaybeUninit::new(s.fv);
        r[n + i] = MaybeUninit::new(s.fl);
        r[2 * n + i] = MaybeUninit::new(s.flw);
        r[3 * n + i] = MaybeUninit::new(s.xw);
        r[4 * n + i] = MaybeUninit::new(s.xr);
        r[5 * n + i] = MaybeUninit::new(s.yw);
        r[6 * n + i] = MaybeUninit::new(s.yr);
        r[7 * n + i] = MaybeUninit::new(s.theta);
        r[8 * n + i] = MaybeUninit::new(s.ym);
        r[9 * n + i] = MaybeUninit::new(s.xwc);
        r[10 * n + i] = MaybeUninit::new(s.ywc);
        self.in_contact[i] = s.fv > 0.0;
        self.filled = i + 1;
    }
}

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
    /// Refuse `dt` if it is outside the RK4 stability region of the linearised system.
    pub fn check_step(&self, dt: f64) -> Result<()> {
        // The limit depends on the model alone: computed once per model (and its clones, such as
        // the binding's cached one; ~0.5 ms of a 6 ms paper-case run), failures not kept.
        let (limit, mode) = match self.limit.get() {
            Some(v) => *v,
            None => {
                let v = stability_limit(self)?;
                *self.limit.get_or_init(|| v)
            }
        };
        if dt > limit {
            // A wheel mode barely moved by the contact stiffness keeps its frequency: name it
            // when the limiting eigenvalue lies within 10 % of one (the bound is loose enough
            // for the contact's stiffening and tight against the track's modes, all < 10 kHz).
            let wheel_mode = self.wheel.modes.frequencies.iter().find(|f| {
                let w = 2.0 * std::f64::consts::PI * **f;
                (mode.norm() - w).abs() <= 0.1 * w
            });
            let what = if let Some(f) = wheel_mode {
                format!("the wheel mode at {f} Hz")
            } else if self.lateral
                && mode.norm() > 0.3 * self.law.c * self.law.static_approach(self.load) * self.inv_m
            {
                "the small mass m on the creep damper c".to_string()
            } else {
                "a track or contact mode".to_string()
            };
            return Err(Error::StepTooLarge {
                dt,
                limit,
                advice: 0.5 * limit,
                mode_re: mode.re,
                mode_im: mode.im,
                what,
            });
        }
        Ok(())
    }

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
