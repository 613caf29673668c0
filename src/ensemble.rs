//! Monte Carlo roughness ensembles (issue 7): many realisations of the random-phase roughness of
//! section 5, each synthesised ([`crate::synth`]) and run here, in parallel (rayon), reduced to
//! per-realisation statistics while stepping so that no time series is stored.
//!
//! Per realisation, over the samples `i >= settle` (the statistics window, which skips the
//! start-up from static equilibrium):
//!
//! * [`Summary`] ([`crate::statistics`], as `wheelrail.simulate` reports it): peak, minimum, mean
//!   and rms (about the mean) of f_v; peak |f_l| and rms f_l; the fraction of samples out of
//!   contact (f_v <= 0) and the number of contact-to-no-contact transitions;
//! * one-third-octave band levels of f_v, f_l (dB re 1 N), x_r and y_r (dB re 1e-6 m), exactly the
//!   analysis of `wheelrail.spectra.third_octave(x[settle:], dt, reference=..., window=...)`:
//!   for [`Window::Hann`] the mean removed and the periodic Hann window applied; the one-sided
//!   FFT power `|X_k|^2 / (N^2 mean(w^2))` (`|X_k|^2 / N^2` for [`Window::Rectangular`]),
//!   doubled except at DC and, for even N, Nyquist, summed over the lines with
//!   `lower <= k df < upper`, `10 log10(P / reference^2)`. The band edges are given by the
//!   caller (the Python side passes `spectra`'s, so the bands are the same by construction).
//!
//! A realisation is a pure function of its phase vector: results never depend on the number of
//! threads or on which realisations share a batch.

use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

use num_complex::Complex64;
use rustfft::{Fft, FftPlanner, FftPlannerScalar};

use crate::batch::{BatchObserver, BatchWorkspace, Samples, BATCH};
use crate::error::{positive, probe, try_filled, try_with_capacity, Error, Result};
use crate::integrate::{RunOptions, Workspace};
use crate::model::{Model, Sample};
use crate::observe::Observer;
pub use crate::statistics::Summary;
use crate::statistics::{LaneStatistics, Statistics};
use crate::synth::Synthesiser;

/// The outputs analysed in bands, in the order of [`Outcome::band_levels`].
pub const BAND_OUTPUTS: [&str; 4] = [
    "vertical_force",
    "lateral_force",
    "rail_vertical",
    "rail_lateral",
];

/// Reference rms of each of [`BAND_OUTPUTS`]: 1 N for forces, 1e-6 m for displacements.
pub const BAND_REFERENCES: [f64; 4] = [1.0, 1.0, 1e-6, 1e-6];

/// A series that can be kept in full (the names of `wheelrail.SimulationResult`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// r, m.
    Roughness,
    /// f_v, N.
    VerticalForce,
    /// f_l on the rail, N.
    LateralForce,
    /// f'_l on the wheel, N.
    LateralForceWheel,
    /// x_w, m.
    WheelVertical,
    /// x_r at the contact point, m.
    RailVertical,
    /// y_w, m.
    WheelLateral,
    /// y_r at the contact point, m.
    RailLateral,
    /// theta_r, rad.
    RailRotation,
    /// y_m, m.
    SmallMassLateral,
    /// 1.0 where f_v > 0, else 0.0.
    InContact,
    /// The wheel's contact point, vertical (x_w plus the modes), m.
    WheelContactVertical,
    /// The wheel's contact point, lateral (y_w plus the modes), m.
    WheelContactLateral,
}

impl Channel {
    /// Every channel.
    pub const ALL: [Channel; 13] = [
        Channel::Roughness,
        Channel::VerticalForce,
        Channel::LateralForce,
        Channel::LateralForceWheel,
        Channel::WheelVertical,
        Channel::RailVertical,
        Channel::WheelLateral,
        Channel::RailLateral,
        Channel::RailRotation,
        Channel::SmallMassLateral,
        Channel::InContact,
        Channel::WheelContactVertical,
        Channel::WheelContactLateral,
    ];

    /// The series' name (as in `wheelrail.SimulationResult`).
    pub fn name(self) -> &'static str {
        match self {
            Channel::Roughness => "roughness",
            Channel::VerticalForce => "vertical_force",
            Channel::LateralForce => "lateral_force",
            Channel::LateralForceWheel => "lateral_force_wheel",
            Channel::WheelVertical => "wheel_vertical",
            Channel::RailVertical => "rail_vertical",
            Channel::WheelLateral => "wheel_lateral",
            Channel::RailLateral => "rail_lateral",
            Channel::RailRotation => "rail_rotation",
            Channel::SmallMassLateral => "small_mass_lateral",
            Channel::InContact => "in_contact",
            Channel::WheelContactVertical => "wheel_contact_vertical",
            Channel::WheelContactLateral => "wheel_contact_lateral",
        }
    }

    /// The channel called `name`, or an error naming `keep`.
    pub fn from_name(name: &str) -> Result<Channel> {
        Channel::ALL
            .into_iter()
            .find(|c| c.name() == name)
            .ok_or_else(|| {
                let names: Vec<_> = Channel::ALL.iter().map(|c| c.name()).collect();
                Error::param(
                    "keep",
                    format!("unknown series {name:?}; expected some of {names:?}"),
                )
            })
    }

    #[inline(always)]
    fn value(self, s: &Sample) -> f64 {
        match self {
            Channel::Roughness => s.r,
            Channel::VerticalForce => s.fv,
            Channel::LateralForce => s.fl,
            Channel::LateralForceWheel => s.flw,
            Channel::WheelVertical => s.xw,
            Channel::RailVertical => s.xr,
            Channel::WheelLateral => s.yw,
            Channel::RailLateral => s.yr,
            Channel::RailRotation => s.theta,
            Channel::SmallMassLateral => s.ym,
            Channel::InContact => f64::from(u8::from(s.fv > 0.0)),
            Channel::WheelContactVertical => s.xwc,
            Channel::WheelContactLateral => s.ywc,
        }
    }
}

/// The analysed length of a band analysis over `available` samples: the largest N <= `available`
/// of the form 2^a 3^b 5^c (at least 1), so that the FFT is a fast mixed-radix one. An
/// ensemble analyses the last N samples of its statistics window (`docs/ensemble.md`): for the
/// paper case 50,000 = 2^4 5^5 of the 50,001 = 3 x 7 x 2381 samples after settle (2381 is prime,
/// which rustfft transforms by Rader's algorithm: twice the cost, measured). The rule is
/// `wheelrail.spectra.fft_length`'s.
pub fn fft_length(available: usize) -> usize {
    let mut best = 1;
    let mut p2 = 1usize;
    while p2 <= available {
        let mut p3 = p2;
        while p3 <= available {
            let mut p5 = p3;
            while p5 <= available {
                best = best.max(p5);
                match p5.checked_mul(5) {
                    Some(v) => p5 = v,
                    None => break,
                }
            }
            match p3.checked_mul(3) {
                Some(v) => p3 = v,
                None => break,
            }
        }
        match p2.checked_mul(2) {
            Some(v) => p2 = v,
            None => break,
        }
    }
    best
}

/// Which FFT lines of an `N`-sample series fall in each band: band `j` is the lines
/// `first[j] .. first[j + 1]`, the lines `k` with `edges[j] <= k df < edges[j + 1]`,
/// `df = 1 / (N dt)` (`numpy.searchsorted(arange(N // 2 + 1) * df, edges, side="left")`).
#[derive(Debug, Clone, PartialEq)]
pub struct BandPlan {
    size: usize,
    first: Vec<usize>,
}

impl BandPlan {
    /// The plan for band `edges` (Hz, ascending, one more than the bands) and a series of `size`
    /// samples at `dt`. Every band must hold at least one line and end at or below the Nyquist
    /// frequency.
    pub fn new(edges: &[f64], size: usize, dt: f64) -> Result<BandPlan> {
        positive("dt", dt)?;
        if size < 2 {
            return Err(Error::param(
                "settle",
                format!("leaves {size} samples to analyse; at least 2 are needed"),
            ));
        }
        if edges.len() < 2 {
            return Err(Error::param(
                "band_edges",
                format!("needs at least 2 edges, got {}", edges.len()),
            ));
        }
        if let Some(e) = edges.iter().find(|e| !(e.is_finite() && **e > 0.0)) {
            return Err(Error::param(
                "band_edges",
                format!("must be finite and positive, got {e}"),
            ));
        }
        if edges.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::param("band_edges", "must be strictly increasing"));
        }
        let nyquist = 0.5 / dt;
        let top = edges[edges.len() - 1];
        if top > nyquist {
            return Err(Error::param(
                "band_edges",
                format!("the highest band ends at {top:.6} Hz, above the Nyquist frequency {nyquist:.6} Hz"),
            ));
        }
        let df = 1.0 / (size as f64 * dt);
        let lines = size / 2 + 1;
        // Line frequencies exactly as numpy forms them: k as f64 * df.
        let first: Vec<usize> = edges
            .iter()
            .map(|&edge| {
                let mut k = ((edge / df).floor().max(0.0) as usize).min(lines);
                while k > 0 && (k - 1) as f64 * df >= edge {
                    k -= 1;
                }
                while k < lines && (k as f64) * df < edge {
                    k += 1;
                }
                k
            })
            .collect();
        if let Some(j) = first.windows(2).position(|w| w[1] == w[0]) {
            return Err(Error::param(
                "band_edges",
                format!(
                    "band [{:.6}, {:.6}) Hz holds no FFT line of a {size}-sample series \
                     (line spacing {df:.6} Hz): use a longer duration or a shorter settle",
                    edges[j],
                    edges[j + 1]
                ),
            ));
        }
        Ok(BandPlan { size, first })
    }

    /// Number of bands.
    pub fn bands(&self) -> usize {
        self.first.len() - 1
    }

    /// Samples of the analysed series.
    pub fn size(&self) -> usize {
        self.size
    }

    /// The first line of each band, and the end of the last (length bands + 1).
    pub fn first_lines(&self) -> &[usize] {
        &self.first
    }
}

/// One-third-octave analysis of series of a fixed length: the plan, a complex FFT of that
/// length and its buffers. Clone it for another thread (the FFT plan is shared).
///
/// Two real series are analysed with one complex FFT of `x + i y`
/// ([`BandAnalyser::levels_pair`]): `X_k = (Z_k + conj Z_{N-k}) / 2` and
/// `Y_k = (Z_k - conj Z_{N-k}) / 2i`. For the odd lengths of an ensemble window (50001 samples in
/// the paper case) a real FFT costs a full complex FFT anyway, so this halves the work; the
/// rounding differs from separate transforms at the 1e-16 level of the larger series' norm.
///
/// With [`Window::Hann`] each series has its mean removed and is multiplied by the periodic Hann
/// window `w_i = sin^2(pi i / N)` before the transform, and the line powers are divided by
/// `mean(w^2)` (= 3/8): `wheelrail.third_octave(x, dt, window="hann")`. The window is linear and
/// real, so the pair `w (x - mean x) + i w (y - mean y)` still separates as above.
#[derive(Clone)]
pub struct BandAnalyser {
    plan: BandPlan,
    window: Window,
    /// The Hann weights `w_i` (empty for the rectangular window).
    weights: Arc<Vec<f64>>,
    /// `N^2 mean(w^2)`: the normalisation of `|X_k|^2` (N^2 without a window).
    scale: f64,
    fft: Arc<dyn Fft<f64>>,
    buffer: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

/// The data window of the band analysis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Window {
    /// The record as it is (no mean removal): exact for records of whole periods, leaky otherwise.
    Rectangular,
    /// Mean removed, periodic Hann window, power-normalised (Figure 11's analysis; the default).
    #[default]
    Hann,
}

impl Window {
    /// `"hann"` or `"rectangular"` (`None` in Python), else an error naming `window`.
    pub fn from_name(name: &str) -> Result<Window> {
        match name {
            "hann" => Ok(Window::Hann),
            "rectangular" => Ok(Window::Rectangular),
            other => Err(Error::param(
                "window",
                format!("expected \"hann\" or None (rectangular), got {other:?}"),
            )),
        }
    }
}

impl fmt::Debug for BandAnalyser {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("BandAnalyser")
            .field("plan", &self.plan)
            .finish_non_exhaustive()
    }
}

impl BandAnalyser {
    /// An analyser for `plan` with `window`. The buffers are allocated fallibly before the FFT
    /// is planned, and room for the plan's own tables is checked first
    /// ([`Error::OutOfMemory`] for a series too long for the memory).
    pub fn new(plan: BandPlan, window: Window) -> Result<BandAnalyser> {
        Self::with_planner(plan, window, false)
    }

    /// [`BandAnalyser::new`] with rustfft's runtime-detected SIMD back end (AVX, SSE or NEON,
    /// where the CPU has one), or with its scalar code (`scalar`; for the test that the two
    /// agree).
    fn with_planner(plan: BandPlan, window: Window, scalar: bool) -> Result<BandAnalyser> {
        let n = plan.size;
        let zero = Complex64::new(0.0, 0.0);
        let buffer = try_filled(n, zero, "the band analysis buffer")?;
        let (weights, scale) = match window {
            Window::Rectangular => (Vec::new(), (n as f64) * (n as f64)),
            Window::Hann => {
                // w_i = sin^2(pi i / N), formed as numpy does: (pi * i) / N.
                let mut w = try_with_capacity(n, "the Hann window")?;
                let nf = n as f64;
                w.extend((0..n).map(|i| (std::f64::consts::PI * i as f64 / nf).sin().powi(2)));
                let mean_sq = w.iter().map(|v| v * v).sum::<f64>() / nf;
                (w, nf * nf * mean_sq)
            }
        };
        // rustfft's tables for an awkward length (Bluestein) are a few times N complex values:
        // make sure the room exists before the planner allocates it infallibly.
        probe::<Complex64>(n.saturating_mul(4), "the band analysis FFT plan")?;
        let fft = if scalar {
            FftPlannerScalar::<f64>::new().plan_fft_forward(n)
        } else {
            FftPlanner::<f64>::new().plan_fft_forward(n)
        };
        Ok(BandAnalyser {
            buffer,
            scratch: try_filled(fft.get_inplace_scratch_len(), zero, "the FFT scratch")?,
            fft,
            plan,
            window,
            weights: Arc::new(weights),
            scale,
        })
    }

    /// A copy for another thread (the plan and window shared, the buffers fresh), allocated
    /// fallibly.
    pub fn try_clone(&self) -> Result<BandAnalyser> {
        let zero = Complex64::new(0.0, 0.0);
        Ok(BandAnalyser {
            plan: self.plan.clone(),
            window: self.window,
            weights: Arc::clone(&self.weights),
            scale: self.scale,
            fft: Arc::clone(&self.fft),
            buffer: try_filled(self.buffer.len(), zero, "the band analysis buffer")?,
            scratch: try_filled(self.scratch.len(), zero, "the FFT scratch")?,
        })
    }

    /// The window.
    pub fn window(&self) -> Window {
        self.window
    }

    /// Fill the buffer with `x + i y` (`y` None: zero), windowed as [`BandAnalyser::window`]
    /// says: `w (x - mean x)` for Hann (the mean summed in eight interleaved partial sums;
    /// third_octave's numpy mean sums pairwise, a difference of ~1e-16 of the mean that the
    /// window leaks ~1e-16 of into the bands).
    fn fill(&mut self, x: &[f64], y: Option<&[f64]>) {
        let mean = |v: &[f64]| sum8(v) / v.len() as f64;
        match self.window {
            Window::Rectangular => match y {
                None => {
                    for (z, &a) in self.buffer.iter_mut().zip(x) {
                        *z = Complex64::new(a, 0.0);
                    }
                }
                Some(y) => {
                    for ((z, &a), &b) in self.buffer.iter_mut().zip(x).zip(y) {
                        *z = Complex64::new(a, b);
                    }
                }
            },
            Window::Hann => {
                let w = &self.weights;
                let mx = mean(x);
                match y {
                    None => {
                        for ((z, &a), &wi) in self.buffer.iter_mut().zip(x).zip(w.iter()) {
                            *z = Complex64::new((a - mx) * wi, 0.0);
                        }
                    }
                    Some(y) => {
                        let my = mean(y);
                        for (((z, &a), &b), &wi) in
                            self.buffer.iter_mut().zip(x).zip(y).zip(w.iter())
                        {
                            *z = Complex64::new((a - mx) * wi, (b - my) * wi);
                        }
                    }
                }
            }
        }
    }

    /// The plan.
    pub fn plan(&self) -> &BandPlan {
        &self.plan
    }

    /// The last `plan.size()` samples of `x`, after checking `x`, `reference` and `out`.
    fn check<'x>(
        &self,
        name: &str,
        x: &'x [f64],
        reference: f64,
        out: &[f64],
    ) -> Result<&'x [f64]> {
        let n = self.plan.size;
        if x.len() < n {
            return Err(Error::param(
                name,
                format!("expected at least {n} samples, got {}", x.len()),
            ));
        }
        if out.len() != self.plan.bands() {
            return Err(Error::param(
                "out",
                format!("expected {} bands, got {}", self.plan.bands(), out.len()),
            ));
        }
        positive("reference", reference)?;
        Ok(&x[x.len() - n..])
    }

    /// Band levels `10 log10(P_band / reference^2)` of the last `plan.size()` samples of `x`
    /// (at least that many) into `out` (length `plan.bands()`). A band without power is `-inf`.
    pub fn levels(&mut self, x: &[f64], reference: f64, out: &mut [f64]) -> Result<()> {
        let x = self.check("x", x, reference, out)?;
        self.fill(x, None);
        self.fft
            .process_with_scratch(&mut self.buffer, &mut self.scratch);
        let spectrum = &self.buffer;
        band_sum(
            &self.plan,
            |k| spectrum[k].norm_sqr(),
            self.scale,
            reference,
            out,
        );
        Ok(())
    }

    /// The band levels of two series at once (one complex FFT), as [`BandAnalyser::levels`] of
    /// each (to rounding of the larger series' norm; exactly -inf for a zero `y`): the last
    /// `plan.size()` samples of each.
    #[allow(clippy::too_many_arguments)]
    pub fn levels_pair(
        &mut self,
        x: &[f64],
        y: &[f64],
        ref_x: f64,
        ref_y: f64,
        out_x: &mut [f64],
        out_y: &mut [f64],
    ) -> Result<()> {
        let x = self.check("x", x, ref_x, out_x)?;
        let y = self.check("y", y, ref_y, out_y)?;
        // An identically zero y (f_l with the lateral interaction off) would pick up x's
        // rounding (~1e-16 of its norm) instead of the -inf that its own analysis gives.
        if y.iter().all(|v| *v == 0.0) {
            out_y.fill(f64::NEG_INFINITY);
            return self.levels(x, ref_x, out_x);
        }
        self.fill(x, Some(y));
        self.fft
            .process_with_scratch(&mut self.buffer, &mut self.scratch);
        let (z, n) = (&self.buffer, self.plan.size);
        // |X_k|^2 = |Z_k + conj Z_{N-k}|^2 / 4, |Y_k|^2 = |Z_k - conj Z_{N-k}|^2 / 4 (k >= 1).
        // conj Z_{(N-k) mod N}, written without the integer division (k < N).
        let mirror = |k: usize| z[if k == 0 { 0 } else { n - k }].conj();
        band_sum(
            &self.plan,
            |k| 0.25 * (z[k] + mirror(k)).norm_sqr(),
            self.scale,
            ref_x,
            out_x,
        );
        band_sum(
            &self.plan,
            |k| 0.25 * (z[k] - mirror(k)).norm_sqr(),
            self.scale,
            ref_y,
            out_y,
        );
        Ok(())
    }
}

/// The sum of `v` in eight interleaved partial sums, combined pairwise: a dependency chain of
/// n/8 additions instead of n (the plain sum is latency bound), with rounding no worse.
fn sum8(v: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    let chunks = v.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for j in 0..8 {
            acc[j] += c[j];
        }
    }
    let mut s = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    for r in rest {
        s += r;
    }
    s
}

/// Band levels from the squared magnitudes `abs2(k)` of an unnormalised N-point DFT: the
/// one-sided power `|X_k|^2 / scale` (`scale` = N^2, times mean(w^2) for a window), doubled
/// except at DC and (even N) Nyquist, summed over each band's lines, in dB re `reference`.
#[inline]
fn band_sum(
    plan: &BandPlan,
    abs2: impl Fn(usize) -> f64,
    scale: f64,
    reference: f64,
    out: &mut [f64],
) {
    let n = plan.size;
    let doubled = 1..n.div_ceil(2);
    let ref2 = reference * reference;
    for (j, o) in out.iter_mut().enumerate() {
        // The band's line powers in four interleaved partial sums (see `sum8`), each line
        // doubled where the one-sided spectrum folds two, then normalised once.
        let (lo, hi) = (plan.first[j], plan.first[j + 1]);
        let mut acc = [0.0; 4];
        let mut k = lo;
        while k + 4 <= hi {
            for (a, kk) in acc.iter_mut().zip(k..k + 4) {
                let line = abs2(kk);
                *a += if doubled.contains(&kk) {
                    2.0 * line
                } else {
                    line
                };
            }
            k += 4;
        }
        let mut p = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        for kk in k..hi {
            let line = abs2(kk);
            p += if doubled.contains(&kk) {
                2.0 * line
            } else {
                line
            };
        }
        *o = 10.0 * ((p / scale).max(0.0) / ref2).log10();
    }
}

/// What an ensemble computes, shared by every realisation.
#[derive(Debug, Clone)]
pub struct EnsembleConfig {
    /// Cosine amplitude a_k of line k = 1 ..= K, m (`wheelrail.roughness.line_amplitudes`).
    pub amplitudes: Vec<f64>,
    /// Samples per roughness period (lines at k / (period dt)); period > 2K.
    pub period: usize,
    /// Samples per run (steps + 1): the roughness at t_i = i dt, i < samples.
    pub samples: usize,
    /// The RK4 step and sample interval, s.
    pub dt: f64,
    /// First sample of the statistics window (round(settle / dt)).
    pub settle: usize,
    /// One-third-octave band edges, Hz (ascending, bands + 1 of them).
    pub band_edges: Vec<f64>,
    /// Series kept in full (from t = 0).
    pub keep: Vec<Channel>,
    /// The window of the band analysis (default in Python: Hann).
    pub window: Window,
    /// Run options; the stability check is done once, by [`Ensemble::new`].
    pub run: RunOptions,
}

/// The result of one realisation.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Scalar statistics.
    pub summary: Summary,
    /// Band levels, output-major: `band_levels[o * bands + j]` for output `BAND_OUTPUTS[o]`.
    pub band_levels: Vec<f64>,
    /// The kept series, in the order of [`EnsembleConfig::keep`], `samples` each.
    pub kept: Vec<Vec<f64>>,
}

/// Per-thread buffers of an ensemble run (preallocated; nothing is allocated while stepping):
/// those of the scalar kernel and of the batched one ([`crate::batch`]), and a roughness series
/// and the four analysed outputs' windows for each lane of a batch.
#[derive(Debug, Clone)]
pub struct EnsembleWorkspace {
    run: Workspace,
    batch: BatchWorkspace,
    synth: Synthesiser,
    bands: BandAnalyser,
    roughness: [Vec<f64>; BATCH],
    window: [[Vec<f64>; 4]; BATCH],
}

/// Records a run: statistics and the band outputs over the window, and any kept series.
struct Recorder<'a> {
    start: usize,
    stats: Statistics,
    window: &'a mut [Vec<f64>; 4],
    keep: &'a [Channel],
    kept: &'a mut [Vec<f64>],
}

impl Observer for Recorder<'_> {
    #[inline(always)]
    fn observe(&mut self, i: usize, s: &Sample) {
        for (c, buf) in self.keep.iter().zip(self.kept.iter_mut()) {
            buf[i] = c.value(s);
        }
        if i >= self.start {
            let j = i - self.start;
            self.stats.push(s.fv, s.fl, s.yw);
            let [fv, fl, xr, yr] = &mut *self.window;
            fv[j] = s.fv;
            fl[j] = s.fl;
            xr[j] = s.xr;
            yr[j] = s.yr;
        }
    }
}

/// Samples staged per block by [`LanesRecorder`].
const BLOCK: usize = 8;

/// Records a batch of runs: for each lane what [`Recorder`] records of its run alone. The lanes'
/// statistics are accumulated side by side ([`LaneStatistics`]), and the four analysed outputs
/// are staged [`BLOCK`] samples at a time in a small block (interleaved, as the batch delivers
/// them) and copied to each live lane's windows a block at a time: eight lanes' windows written
/// sample by sample cost more than the statistics (32 indexed stores per step, each with its
/// bounds check and its buffer reloaded).
///
/// A lane's samples are written only while its bit is set in `live`, so a batch that runs its
/// realisations one after the other (each seen as one lane) records each in its own lane.
struct LanesRecorder<'a> {
    start: usize,
    stats: LaneStatistics<BATCH>,
    /// The staged samples: [output][sample in block][lane], outputs in `BAND_OUTPUTS`' order.
    block: [[[f64; BATCH]; BLOCK]; 4],
    /// Samples in the window (`samples - start`): the last one flushes a part-filled block.
    len: usize,
    window: &'a mut [[Vec<f64>; 4]; BATCH],
    keep: &'a [Channel],
    kept: [&'a mut [Vec<f64>]; BATCH],
}

impl LanesRecorder<'_> {
    /// Copy samples `j0 .. j0 + n` of the window from the block to the lanes in `live`.
    #[inline(always)]
    fn flush(&mut self, j0: usize, n: usize, live: u32) {
        for (l, window) in self.window.iter_mut().enumerate() {
            if live & (1 << l) == 0 {
                continue;
            }
            for (series, block) in window.iter_mut().zip(&self.block) {
                for (x, row) in series[j0..j0 + n].iter_mut().zip(block) {
                    *x = row[l];
                }
            }
        }
    }
}

impl BatchObserver for LanesRecorder<'_> {
    #[inline(always)]
    fn observe(&mut self, i: usize, s: &Samples, live: u32) {
        if !self.keep.is_empty() {
            for (l, kept) in self.kept.iter_mut().enumerate() {
                if live & (1 << l) != 0 {
                    let smp = s.lane(l);
                    for (c, buf) in self.keep.iter().zip(kept.iter_mut()) {
                        buf[i] = c.value(&smp);
                    }
                }
            }
        }
        if i >= self.start {
            let j = i - self.start;
            self.stats.push(&s.fv, &s.fl, &s.yw, live);
            let b = j % BLOCK;
            let [fv, fl, xr, yr] = &mut self.block;
            (fv[b], fl[b], xr[b], yr[b]) = (s.fv, s.fl, s.xr, s.yr);
            if b + 1 == BLOCK || j + 1 == self.len {
                self.flush(j - b, b + 1, live);
            }
        }
    }
}

/// A validated ensemble: the model, the roughness line spectrum and the analysis.
#[derive(Debug, Clone)]
pub struct Ensemble {
    model: Model,
    cfg: EnsembleConfig,
    synth: Synthesiser,
    bands: BandAnalyser,
}

impl Ensemble {
    /// Validate `cfg` against `model` and check dt against the RK4 stability limit once (if
    /// `cfg.run.check_step`). Errors name the parameter.
    pub fn new(model: Model, mut cfg: EnsembleConfig) -> Result<Ensemble> {
        positive("dt", cfg.dt)?;
        if cfg.amplitudes.is_empty() {
            return Err(Error::param("amplitudes", "needs at least one line"));
        }
        if let Some((k, a)) = cfg
            .amplitudes
            .iter()
            .enumerate()
            .find(|(_, a)| !a.is_finite())
        {
            return Err(Error::param(
                "amplitudes",
                format!("must be finite, got {a} at index {k}"),
            ));
        }
        if cfg.samples < 2 {
            return Err(Error::param(
                "duration",
                format!("gives {} samples; at least 2 are needed", cfg.samples),
            ));
        }
        if cfg.settle >= cfg.samples {
            return Err(Error::param(
                "settle",
                format!(
                    "starts the statistics at sample {}, beyond the last sample {}",
                    cfg.settle,
                    cfg.samples - 1
                ),
            ));
        }
        let synth = Synthesiser::new(cfg.period, cfg.amplitudes.len())?;
        // The bands of the last fft_length(window) samples of the statistics window (the
        // recorder keeps the whole window; the analyser takes its tail).
        let plan = BandPlan::new(
            &cfg.band_edges,
            fft_length(cfg.samples - cfg.settle),
            cfg.dt,
        )?;
        let bands = BandAnalyser::new(plan, cfg.window)?;
        if cfg.run.check_step {
            model.check_step(cfg.dt)?;
            cfg.run.check_step = false;
        }
        positive("runaway_factor", cfg.run.runaway_factor)?;
        Ok(Ensemble {
            model,
            cfg,
            synth,
            bands,
        })
    }

    /// Number of lines K (phases per realisation).
    pub fn lines(&self) -> usize {
        self.cfg.amplitudes.len()
    }

    /// Number of bands.
    pub fn bands(&self) -> usize {
        self.bands.plan().bands()
    }

    /// The configuration.
    pub fn config(&self) -> &EnsembleConfig {
        &self.cfg
    }

    /// Whether `ws` is a workspace of this ensemble's sizes (as [`Ensemble::workspace`] makes).
    fn fits(&self, ws: &EnsembleWorkspace) -> bool {
        ws.run.fits(&self.model)
            && ws.batch.fits(&self.model)
            && ws.roughness[0].len() == self.cfg.samples
            && ws.window[0][0].len() == self.cfg.samples - self.cfg.settle
            && ws.synth.period_len() == self.synth.period_len()
            && ws.synth.lines() == self.synth.lines()
            && ws.bands.plan() == self.bands.plan()
            && ws.bands.window() == self.bands.window()
    }

    /// A workspace from `spare` if one there fits this ensemble, else a new one.
    fn take_workspace(&self, spare: &mut Vec<EnsembleWorkspace>) -> Result<EnsembleWorkspace> {
        while let Some(ws) = spare.pop() {
            if self.fits(&ws) {
                return Ok(ws);
            }
        }
        self.workspace()
    }

    /// Buffers for one thread, allocated fallibly ([`Error::OutOfMemory`]).
    pub fn workspace(&self) -> Result<EnsembleWorkspace> {
        let window = self.cfg.samples - self.cfg.settle;
        let what = "the statistics window";
        // N zeroed series of n samples each.
        fn series<const N: usize>(n: usize, what: &str) -> Result<[Vec<f64>; N]> {
            let v = (0..N)
                .map(|_| try_filled(n, 0.0, what))
                .collect::<Result<Vec<_>>>()?;
            Ok(v.try_into().expect("N series"))
        }
        let mut windows = Vec::with_capacity(BATCH);
        for _ in 0..BATCH {
            windows.push(series::<4>(window, what)?);
        }
        Ok(EnsembleWorkspace {
            run: Workspace::new(&self.model),
            batch: BatchWorkspace::new(&self.model),
            synth: self.synth.try_clone()?,
            bands: self.bands.try_clone()?,
            roughness: series::<BATCH>(self.cfg.samples, "the roughness series")?,
            window: windows.try_into().expect("BATCH windows"),
        })
    }

    /// The roughness series of the realisation with `phases` (what [`Ensemble::run_one`] runs).
    pub fn roughness(&self, phases: &[f64], ws: &mut EnsembleWorkspace) -> Result<Vec<f64>> {
        ws.synth
            .series(&self.cfg.amplitudes, phases, &mut ws.roughness[0])?;
        Ok(ws.roughness[0].clone())
    }

    /// Synthesise, run and analyse one realisation (the scalar kernel).
    pub fn run_one(&self, phases: &[f64], ws: &mut EnsembleWorkspace) -> Result<Outcome> {
        let cfg = &self.cfg;
        ws.synth
            .series(&cfg.amplitudes, phases, &mut ws.roughness[0])?;
        let mut kept = self.kept_buffers()?;
        let mut rec = Recorder {
            start: cfg.settle,
            stats: Statistics::new(self.model.load),
            window: &mut ws.window[0],
            keep: &cfg.keep,
            kept: &mut kept,
        };
        self.model
            .run(&ws.roughness[0], cfg.dt, &cfg.run, &mut ws.run, &mut rec)?;
        let summary = rec.stats.summary();
        self.outcome(&mut ws.bands, &ws.window[0], summary, kept)
    }

    /// Synthesise, run and analyse up to [`BATCH`] realisations at once in the batched kernel
    /// ([`Model::run_batch`]): each result is [`Ensemble::run_one`]'s for its phases, bit for
    /// bit. (More than [`BATCH`] phase vectors are run [`BATCH`] at a time.)
    pub fn run_lanes(&self, phases: &[&[f64]], ws: &mut EnsembleWorkspace) -> Vec<Result<Outcome>> {
        if phases.len() > BATCH {
            return phases
                .chunks(BATCH)
                .flat_map(|p| self.run_lanes(p, ws))
                .collect();
        }
        let cfg = &self.cfg;
        let mut out: Vec<Option<Result<Outcome>>> = phases.iter().map(|_| None).collect();
        // Synthesise; a lane whose synthesis or buffers fail keeps its error and does not run.
        // The others run in lanes 0.. of the batch: lane j is realisation run[j].
        let mut run = Vec::with_capacity(BATCH);
        let mut kept = Vec::with_capacity(BATCH);
        for (l, p) in phases.iter().enumerate() {
            let slot = &mut ws.roughness[run.len()];
            match ws
                .synth
                .series(&cfg.amplitudes, p, slot)
                .and_then(|()| self.kept_buffers())
            {
                Ok(k) => {
                    run.push(l);
                    kept.push(k);
                }
                Err(e) => out[l] = Some(Err(e)),
            }
        }
        if !run.is_empty() {
            let EnsembleWorkspace {
                batch,
                bands,
                roughness,
                window,
                ..
            } = ws;
            let rough: Vec<&[f64]> = roughness[..run.len()].iter().map(Vec::as_slice).collect();
            let (res, summaries) = {
                let mut ks = kept.iter_mut();
                let mut rec = LanesRecorder {
                    start: cfg.settle,
                    stats: LaneStatistics::new(self.model.load),
                    block: [[[0.0; BATCH]; BLOCK]; 4],
                    len: cfg.samples - cfg.settle,
                    window,
                    keep: &cfg.keep,
                    kept: std::array::from_fn(|_| {
                        ks.next().map_or(&mut [][..], |k| k.as_mut_slice())
                    }),
                };
                let res = self
                    .model
                    .run_batch(&rough, cfg.dt, &cfg.run, batch, &mut rec);
                (
                    res,
                    std::array::from_fn::<_, BATCH, _>(|l| rec.stats.summary(l)),
                )
            };
            match res {
                Ok(results) => {
                    for (j, r) in results.into_iter().enumerate() {
                        let k = std::mem::take(&mut kept[j]);
                        out[run[j]] =
                            Some(r.and_then(|()| self.outcome(bands, &window[j], summaries[j], k)));
                    }
                }
                Err(e) => {
                    for l in &run {
                        out[*l] = Some(Err(e.clone()));
                    }
                }
            }
        }
        out.into_iter()
            .map(|o| o.expect("every realisation has a result"))
            .collect()
    }

    /// Buffers for the kept series of one realisation (allocated fallibly).
    fn kept_buffers(&self) -> Result<Vec<Vec<f64>>> {
        let cfg = &self.cfg;
        cfg.keep
            .iter()
            .map(|c| try_filled(cfg.samples, 0.0, c.name()))
            .collect()
    }

    /// The outcome of one realisation from its statistics, its four analysed outputs' `window`
    /// and its kept series: the band levels.
    fn outcome(
        &self,
        bands: &mut BandAnalyser,
        window: &[Vec<f64>; 4],
        summary: Summary,
        kept: Vec<Vec<f64>>,
    ) -> Result<Outcome> {
        let nb = self.bands();
        let mut band_levels = vec![0.0; BAND_OUTPUTS.len() * nb];
        let (forces, displacements) = band_levels.split_at_mut(2 * nb);
        let (fv, fl) = forces.split_at_mut(nb);
        let (xr, yr) = displacements.split_at_mut(nb);
        let [w_fv, w_fl, w_xr, w_yr] = window;
        let r = BAND_REFERENCES;
        bands.levels_pair(w_fv, w_fl, r[0], r[1], fv, fl)?;
        bands.levels_pair(w_xr, w_yr, r[2], r[3], xr, yr)?;
        Ok(Outcome {
            summary,
            band_levels,
            kept,
        })
    }

    /// Run the realisations whose phase vectors are the rows of `phases` (row-major,
    /// `lines()` per row) on `threads` threads; one result per row, in row order. The results do
    /// not depend on `threads`.
    pub fn run_batch(&self, phases: &[f64], threads: usize) -> Result<Vec<Result<Outcome>>> {
        self.run_batch_in(phases, threads, &mut Vec::new())
    }

    /// [`Ensemble::run_batch`] with the per-thread workspaces taken from `spare` (those that fit
    /// this ensemble; new ones for the rest) and returned to it: a caller that runs one ensemble
    /// chunk after chunk reuses the buffers (~20 MB per thread for the paper case) instead of
    /// allocating and faulting them in for every chunk. Every buffer a realisation reads is
    /// written by it first, so the results are those of fresh workspaces (tested).
    pub fn run_batch_in(
        &self,
        phases: &[f64],
        threads: usize,
        spare: &mut Vec<EnsembleWorkspace>,
    ) -> Result<Vec<Result<Outcome>>> {
        let k = self.lines();
        if !phases.len().is_multiple_of(k) {
            return Err(Error::param(
                "phases",
                format!("length {} is not a multiple of the {k} lines", phases.len()),
            ));
        }
        if threads == 0 {
            return Err(Error::param("workers", "must be at least 1"));
        }
        let rows: Vec<&[f64]> = phases.chunks(k).collect();
        let m = rows.len();
        if m == 1 || threads == 1 || m <= BATCH {
            let mut ws = self.take_workspace(spare)?;
            let out = if m == 1 {
                // One realisation: the scalar kernel (a batch would step idle lanes).
                vec![self.run_one(rows[0], &mut ws)]
            } else {
                self.run_lanes(&rows, &mut ws)
            };
            spare.push(ws);
            return Ok(out);
        }
        // Each thread takes BATCH realisations at a time.
        let threads = threads.min(m.div_ceil(BATCH));
        // One workspace per thread, taken or allocated here (fallibly) before any thread starts.
        let workspaces = (0..threads)
            .map(|_| self.take_workspace(spare).map(Mutex::new))
            .collect::<Result<Vec<_>>>()?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::param("workers", format!("cannot start {threads} threads: {e}")))?;
        // One workspace per thread (allocated once per batch), realisations handed out BATCH at
        // a time from a counter: dynamic balance, which matters on a shared machine. A
        // realisation's result does not depend on which others share its batch.
        let next = AtomicUsize::new(0);
        let done = Mutex::new(Vec::with_capacity(m));
        pool.scope(|s| {
            for ws in &workspaces {
                s.spawn(|_| {
                    let mut ws = ws.lock().unwrap_or_else(PoisonError::into_inner);
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(BATCH, Ordering::Relaxed);
                        if i >= m {
                            break;
                        }
                        let lanes = &rows[i..(i + BATCH).min(m)];
                        let out = self.run_lanes(lanes, &mut ws);
                        mine.extend(out.into_iter().enumerate().map(|(j, o)| (i + j, o)));
                    }
                    done.lock()
                        .unwrap_or_else(PoisonError::into_inner)
                        .extend(mine);
                });
            }
        });
        spare.extend(
            workspaces
                .into_iter()
                .map(|w| w.into_inner().unwrap_or_else(PoisonError::into_inner)),
        );
        let mut done = done.into_inner().unwrap_or_else(PoisonError::into_inner);
        done.sort_unstable_by_key(|(i, _)| *i);
        Ok(done.into_iter().map(|(_, outcome)| outcome).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::Contact;
    use crate::model::{Operating, Wheel};
    use crate::track::{Realisation, TrackModel};

    /// Uniform pseudo-random numbers in [-0.5, 0.5) from `seed` (64-bit LCG, top 53 bits).
    fn noise(seed: u64) -> impl FnMut() -> f64 {
        let mut st = seed;
        move || {
            st = st
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (st >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    #[test]
    fn simd_and_scalar_ffts_give_the_same_band_levels() {
        // The band analysis takes rustfft's SIMD back end where the CPU has one; its levels must
        // be the scalar code's to rounding. A broadband record (every band well above the FFT's
        // rounding of the total power, ~1e-16 of it), N = 50,000 as in the paper case:
        // differences are ~eps log2(N) relative in power, 1e-13 dB; 1e-10 dB leaves room for
        // the bands 40 dB below the largest.
        let (n, dt) = (50_000usize, 2e-6);
        let mut noise = noise(7);
        let x: Vec<f64> = (0..n).map(|_| noise()).collect();
        let y: Vec<f64> = (0..n).map(|_| 1e-3 * noise()).collect();
        let edges: Vec<f64> = (0..=25)
            .map(|b| 50.0 * 10f64.powf(b as f64 / 10.0))
            .collect();
        for window in [Window::Hann, Window::Rectangular] {
            let plan = BandPlan::new(&edges, n, dt).unwrap();
            let nb = plan.bands();
            let mut simd = BandAnalyser::with_planner(plan.clone(), window, false).unwrap();
            let mut scalar = BandAnalyser::with_planner(plan, window, true).unwrap();
            let (mut a, mut b) = (vec![0.0; 2 * nb], vec![0.0; 2 * nb]);
            let (ax, ay) = a.split_at_mut(nb);
            simd.levels_pair(&x, &y, 1.0, 1.0, ax, ay).unwrap();
            let (bx, by) = b.split_at_mut(nb);
            scalar.levels_pair(&x, &y, 1.0, 1.0, bx, by).unwrap();
            for (i, (p, q)) in a.iter().zip(&b).enumerate() {
                assert!(
                    p.is_finite() && (p - q).abs() < 1e-10,
                    "{window:?} {i}: {p} vs {q}"
                );
            }
        }
    }

    #[test]
    fn band_plan_counts_lines_half_open() {
        // N = 100 at dt = 1e-3: df = 10 Hz, lines k = 0 ..= 50 at 0, 10, ..., 500 Hz.
        let plan = BandPlan::new(&[10.0, 30.0, 40.0, 500.0], 100, 1e-3).unwrap();
        // [10, 30): k = 1, 2; [30, 40): k = 3 (an edge on a line belongs to the upper band);
        // [40, 500): k = 4 ..= 49 (the Nyquist line at 500 Hz is not below the upper edge).
        assert_eq!(plan.first_lines(), &[1, 3, 4, 50]);
        assert_eq!(plan.bands(), 3);
        let err = |edges: &[f64]| BandPlan::new(edges, 100, 1e-3).unwrap_err().to_string();
        assert!(err(&[10.0, 35.0, 38.0]).contains("holds no FFT line"));
        assert!(err(&[10.0, 600.0]).contains("Nyquist"));
        assert!(err(&[20.0, 10.0]).contains("increasing"));
        assert!(err(&[0.0, 10.0]).contains("positive"));
    }

    #[test]
    fn band_levels_of_sines_by_hand() {
        // x = 3 sin(2 pi 50 t) + 2 cos(2 pi 120 t) + 0.5 + 0.25 (-1)^i, N = 200 at dt = 1e-3
        // (df = 5 Hz): the DC and Nyquist lines lie in no band.
        let (n, dt) = (200usize, 1e-3);
        let tau = 2.0 * std::f64::consts::PI;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                let nyquist = if i % 2 == 0 { 0.25 } else { -0.25 };
                3.0 * (tau * 50.0 * t).sin() + 2.0 * (tau * 120.0 * t).cos() + 0.5 + nyquist
            })
            .collect();
        let plan = BandPlan::new(&[45.0, 100.0, 500.0], n, dt).unwrap();
        assert_eq!(plan.first_lines(), &[9, 20, 100]);
        let mut an = BandAnalyser::new(plan, Window::Rectangular).unwrap();
        let mut out = [0.0; 2];
        an.levels(&x, 1.0, &mut out).unwrap();
        // mean squares 3^2 / 2 and 2^2 / 2; FFT rounding ~1e-15 relative, 1e-12 dB is generous.
        assert!((out[0] - 10.0 * 4.5f64.log10()).abs() < 1e-12, "{out:?}");
        assert!((out[1] - 10.0 * 2.0f64.log10()).abs() < 1e-12, "{out:?}");
        // A zero signal has no power: -inf, as third_octave gives.
        let mut z = [0.0; 2];
        an.levels(&vec![0.0; n], 1e-6, &mut z).unwrap();
        assert!(z.iter().all(|v| *v == f64::NEG_INFINITY));
        assert!(an.levels(&vec![0.0; n - 1], 1.0, &mut z).is_err());
    }

    #[test]
    fn band_levels_odd_length_doubles_the_last_line() {
        // N = 201 at dt = 1e-3: df = 1000/201 Hz, Nyquist 500 Hz lies between lines 100 and 101,
        // so line 100 (497.5 Hz) is an ordinary one-sided line. x = 2 um cos on line 100 and
        // 1 um sin on line 10: mean squares 2 and 0.5 um^2 (dB re 1 um: 3.01 and -3.01).
        let n = 201usize;
        let tau = 2.0 * std::f64::consts::PI;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let a = tau * ((100 * i) % n) as f64 / n as f64;
                let b = tau * ((10 * i) % n) as f64 / n as f64;
                2e-6 * a.cos() + 1e-6 * b.sin()
            })
            .collect();
        let plan = BandPlan::new(&[40.0, 60.0, 400.0, 500.0], n, 1e-3).unwrap();
        assert_eq!(plan.first_lines(), &[9, 13, 81, 101]);
        let mut an = BandAnalyser::new(plan, Window::Rectangular).unwrap();
        let mut out = [0.0; 3];
        an.levels(&x, 1e-6, &mut out).unwrap();
        assert!((out[0] - 10.0 * 0.5f64.log10()).abs() < 1e-12, "{out:?}");
        assert!(out[1] < -250.0, "{out:?}"); // rounding only
        assert!((out[2] - 10.0 * 2.0f64.log10()).abs() < 1e-12, "{out:?}");
    }

    #[test]
    fn hann_band_levels_of_a_sine_by_hand() {
        // x = 3 sin(2 pi 50 t) + 7 (a mean the window must not leak), N = 200 at dt = 1e-3:
        // the sine sits on line 10; the periodic Hann window spreads it over lines 9, 10, 11 with
        // |X|^2 weights 1/16, 1/4, 1/16 of (N A / 2)^2, which sum to mean(w^2) = 3/8 of the
        // unwindowed power: normalised by N^2 mean(w^2), the band [40, 65) Hz (lines 8..12)
        // holds the mean square A^2 / 2 = 4.5 exactly; the band above holds nothing but rounding.
        let (n, dt) = (200usize, 1e-3);
        let tau = 2.0 * std::f64::consts::PI;
        let x: Vec<f64> = (0..n)
            .map(|i| 3.0 * (tau * ((10 * i) % n) as f64 / n as f64).sin() + 7.0)
            .collect();
        let plan = BandPlan::new(&[40.0, 65.0, 400.0], n, dt).unwrap();
        assert_eq!(plan.first_lines(), &[8, 13, 80]);
        let mut an = BandAnalyser::new(plan.clone(), Window::Hann).unwrap();
        let mut out = [0.0; 2];
        an.levels(&x, 1.0, &mut out).unwrap();
        // FFT rounding ~1e-15 relative: 1e-12 dB.
        assert!((out[0] - 10.0 * 4.5f64.log10()).abs() < 1e-12, "{out:?}");
        assert!(out[1] < -250.0, "{out:?}");
        // The same series paired with another: each as analysed alone, to rounding.
        let y: Vec<f64> = (0..n)
            .map(|i| 0.5 * (tau * ((30 * i) % n) as f64 / n as f64).cos() - 2.0)
            .collect();
        let (mut px, mut py, mut sy) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        an.levels_pair(&x, &y, 1.0, 1.0, &mut px, &mut py).unwrap();
        an.levels(&y, 1.0, &mut sy).unwrap();
        assert!((px[0] - out[0]).abs() < 1e-12, "{px:?}");
        // y: 0.5 cos on line 30 (in the upper band): mean square 0.125.
        assert!((py[1] - 10.0 * 0.125f64.log10()).abs() < 1e-12, "{py:?}");
        assert!((sy[1] - py[1]).abs() < 1e-12, "{sy:?} {py:?}");
        // The rectangular window keeps the plain analysis.
        let mut rect = BandAnalyser::new(plan, Window::Rectangular).unwrap();
        rect.levels(&x, 1.0, &mut out).unwrap();
        assert!((out[0] - 10.0 * 4.5f64.log10()).abs() < 1e-12, "{out:?}");
    }

    #[test]
    fn a_pair_analyses_like_two_singles() {
        // A large offset and broadband x (like f_v ~ 1e5 N) packed with a small y: each comes
        // out as analysed alone, to rounding of the larger one's norm.
        let n = 1001usize;
        let mut noise = noise(3);
        let x: Vec<f64> = (0..n).map(|_| 1e5 + 1e4 * noise()).collect();
        let y: Vec<f64> = (0..n).map(|_| 1e-2 * noise()).collect();
        let edges: Vec<f64> = (-10..=7)
            .map(|b| 1000.0 * 10f64.powf((2.0 * b as f64 - 1.0) / 20.0))
            .collect();
        let mut an =
            BandAnalyser::new(BandPlan::new(&edges, n, 1e-4).unwrap(), Window::Rectangular)
                .unwrap();
        let bands = edges.len() - 1;
        let (mut px, mut py, mut sx, mut sy) = (
            vec![0.0; bands],
            vec![0.0; bands],
            vec![0.0; bands],
            vec![0.0; bands],
        );
        an.levels_pair(&x, &y, 1.0, 1e-6, &mut px, &mut py).unwrap();
        an.levels(&x, 1.0, &mut sx).unwrap();
        an.levels(&y, 1e-6, &mut sy).unwrap();
        let mut zero = vec![0.0; bands];
        an.levels_pair(&x, &vec![0.0; n], 1.0, 1.0, &mut px, &mut zero)
            .unwrap();
        assert!(zero.iter().all(|v| *v == f64::NEG_INFINITY));
        assert_eq!(px, sx);
        an.levels_pair(&x, &y, 1.0, 1e-6, &mut px, &mut py).unwrap();
        for j in 0..bands {
            // y is 1e-7 of x: its bands carry the pair's rounding, ~1e-16 * |x| / |y| relative
            // in power, i.e. ~1e-8 dB; x's only its own.
            assert!((px[j] - sx[j]).abs() < 1e-11, "{j}: {} vs {}", px[j], sx[j]);
            assert!((py[j] - sy[j]).abs() < 1e-6, "{j}: {} vs {}", py[j], sy[j]);
        }
    }

    fn paper_model() -> Model {
        Model::new(
            &TrackModel::paper(Realisation::Modal),
            &Wheel::default(),
            &Contact::default(),
            &Operating::default(),
        )
        .unwrap()
    }

    fn config() -> EnsembleConfig {
        // Lines every 50 Hz from 50 Hz to 2 kHz, 2 um each, over 2000 steps of 5 us.
        let dt = 5e-6;
        let period = 4000; // 1 / (50 Hz * 5 us)
        EnsembleConfig {
            amplitudes: vec![2e-6; 40],
            period,
            samples: 2001,
            dt,
            settle: 200,
            band_edges: vec![
                1000.0 * 10f64.powf(-23.0 / 20.0),
                1000.0 * 10f64.powf(-1.0 / 20.0),
                1000.0 * 10f64.powf(1.0 / 20.0),
                1000.0 * 10f64.powf(3.0 / 20.0),
            ],
            keep: vec![
                Channel::VerticalForce,
                Channel::Roughness,
                Channel::InContact,
            ],
            window: Window::Rectangular,
            run: RunOptions::default(),
        }
    }

    fn phases(count: usize, lines: usize) -> Vec<f64> {
        let mut st = 7u64;
        (0..count * lines)
            .map(|_| {
                st = st
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                std::f64::consts::PI * (2.0 * ((st >> 11) as f64 / (1u64 << 53) as f64) - 1.0)
            })
            .collect()
    }

    #[test]
    fn fft_length_is_the_largest_smooth_length_not_above() {
        // Brute force: the largest n' <= n whose only prime factors are 2, 3 and 5.
        let smooth = |mut m: usize| {
            for p in [2, 3, 5] {
                while m.is_multiple_of(p) {
                    m /= p;
                }
            }
            m == 1
        };
        for n in (1..3000).chain(49_990..50_010).chain([1 << 20, 1_000_003]) {
            let want = (1..=n).rev().find(|m| smooth(*m)).unwrap();
            assert_eq!(fft_length(n), want, "{n}");
        }
        assert_eq!(fft_length(50_001), 50_000); // the paper case: 0.11 s - 10 ms at 2 us
        assert_eq!(fft_length(usize::MAX) % 2, 0); // no overflow
    }

    #[test]
    fn one_realisation_matches_simulate() {
        let model = paper_model();
        let ens = Ensemble::new(model.clone(), config()).unwrap();
        let p = phases(1, ens.lines());
        let mut ws = ens.workspace().unwrap();
        let r = ens.roughness(&p, &mut ws).unwrap();
        let out = ens.run_one(&p, &mut ws).unwrap();
        let series = model.simulate(&r, 5e-6, &RunOptions::default()).unwrap();
        assert_eq!(out.kept[0], series.vertical_force());
        assert_eq!(out.kept[1], r);
        let contact: Vec<f64> = series
            .in_contact
            .iter()
            .map(|c| if *c { 1.0 } else { 0.0 })
            .collect();
        assert_eq!(out.kept[2], contact);
        let w = &series.vertical_force()[200..];
        let peak = w.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(out.summary.peak_vertical_force, peak);
        let mean = w.iter().sum::<f64>() / w.len() as f64;
        let var = w.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / w.len() as f64;
        assert!((out.summary.mean_vertical_force - mean).abs() <= 1e-12 * mean);
        assert!((out.summary.rms_vertical_force - var.sqrt()).abs() <= 1e-9 * var.sqrt());
        // The bands of f_v analysed on their own: the last fft_length samples of the window.
        let w = &w[w.len() - fft_length(w.len())..];
        let plan = BandPlan::new(&config().band_edges, w.len(), 5e-6).unwrap();
        let mut an = BandAnalyser::new(plan, Window::Rectangular).unwrap();
        let mut levels = vec![0.0; 3];
        an.levels(w, 1.0, &mut levels).unwrap();
        // The ensemble packs f_v and f_l into one complex FFT: rounding only.
        for (a, b) in out.band_levels[..3].iter().zip(&levels) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }

    #[test]
    fn batches_do_not_depend_on_threads() {
        let ens = Ensemble::new(paper_model(), config()).unwrap();
        let p = phases(5, ens.lines());
        let one = ens.run_batch(&p, 1).unwrap();
        let two = ens.run_batch(&p, 2).unwrap();
        let three = ens.run_batch(&p, 3).unwrap();
        assert_eq!(one, two);
        assert_eq!(one, three);
        // and a realisation does not depend on its batch
        let single = ens.run_batch(&p[ens.lines()..2 * ens.lines()], 2).unwrap();
        assert_eq!(single[0], one[1]);
    }

    #[test]
    fn batched_realisations_are_the_scalar_ones() {
        // The batched kernel (BATCH = 8 realisations in SIMD lanes) against the scalar kernel,
        // one realisation at a time: identical outcomes (statistics, band levels, kept series),
        // with lanes that lose contact and lanes that diverge (runaway beyond 2.45 W) among
        // lanes that do neither (checked below), and a short last batch (14 = 8 + 6).
        let mut cfg = config();
        cfg.amplitudes = (0..40).map(|j| 2e-6 + 1e-6 * (j % 3) as f64).collect();
        cfg.amplitudes = (0..40).map(|j| 8e-6 + 4e-6 * (j % 3) as f64).collect();
        cfg.run.runaway_factor = 2.45;
        let vertical = Model::new(
            &TrackModel::paper(Realisation::Modal),
            &Wheel::default(),
            &Contact::default(),
            &Operating {
                lateral: false,
                ..Operating::default()
            },
        )
        .unwrap();
        let ens = Ensemble::new(vertical, cfg).unwrap();
        let k = ens.lines();
        let mut p = phases(14, k);
        // Realisations 2, 5 and 11: one set of coherent phases (the roughness peaks outside the
        // run).
        for r in [2, 5, 11] {
            p[r * k..(r + 1) * k].fill(0.3);
        }
        let mut ws = ens.workspace().unwrap();
        let scalar: Vec<_> = p.chunks(k).map(|q| ens.run_one(q, &mut ws)).collect();
        let lost = scalar
            .iter()
            .filter(|o| matches!(o, Ok(o) if o.summary.contact_loss_fraction > 0.0))
            .count();
        let diverged = scalar.iter().filter(|o| o.is_err()).count();
        let kept = scalar.len() - diverged - lost;
        assert!(
            lost > 0 && diverged > 0 && kept > 0,
            "{lost} {diverged} {kept}"
        );
        for threads in [1, 2] {
            assert_eq!(
                ens.run_batch(&p, threads).unwrap(),
                scalar,
                "{threads} threads"
            );
        }
    }

    #[test]
    fn lane_by_lane_batches_are_the_scalar_ones() {
        // A companion-form track: the batch runs its realisations one after the other, each as
        // one lane of the batch's recorder, which must record each in its own lane only; with a
        // window of 3 + 8k samples (the last block part-filled) and of 8k (all blocks full).
        for (samples, settle) in [(2003, 200), (2008, 200)] {
            let mut cfg = config();
            cfg.samples = samples;
            cfg.settle = settle;
            let model = Model::new(
                &TrackModel::paper(Realisation::Companion),
                &Wheel::default(),
                &Contact::default(),
                &Operating::default(),
            )
            .unwrap();
            let ens = Ensemble::new(model, cfg).unwrap();
            let k = ens.lines();
            let p = phases(10, k);
            let mut ws = ens.workspace().unwrap();
            let scalar: Vec<_> = p.chunks(k).map(|q| ens.run_one(q, &mut ws)).collect();
            assert!(scalar.iter().all(|o| o.is_ok()));
            assert_ne!(scalar[0], scalar[1]);
            assert_eq!(ens.run_batch(&p, 1).unwrap(), scalar, "{samples} samples");
        }
    }

    #[test]
    fn reused_workspaces_give_the_results_of_fresh_ones() {
        // Workspaces kept from a previous chunk (as the binding keeps them between calls), and
        // one of another ensemble's sizes (which is dropped, not used), against fresh ones:
        // the same outcomes, bit for bit, on one thread and on two.
        let ens = Ensemble::new(paper_model(), config()).unwrap();
        let k = ens.lines();
        let p = phases(30, k);
        let (first, second) = p.split_at(19 * k);
        let mut other_cfg = config();
        other_cfg.samples = 1501;
        let other = Ensemble::new(paper_model(), other_cfg).unwrap();
        for threads in [1, 2] {
            let fresh = ens.run_batch(second, threads).unwrap();
            let mut spare = vec![other.workspace().unwrap()];
            let a = ens.run_batch_in(first, threads, &mut spare).unwrap();
            assert_eq!(a, ens.run_batch(first, threads).unwrap());
            assert_eq!(spare.len(), threads, "the misfit was dropped");
            assert!(spare.iter().all(|w| ens.fits(w)));
            let b = ens.run_batch_in(second, threads, &mut spare).unwrap();
            assert_eq!(b, fresh, "{threads} threads");
        }
    }

    #[test]
    fn divergence_is_a_per_realisation_failure() {
        // A runaway limit of 1.05 W: a realisation of zero roughness stays at W and completes,
        // random ones overshoot and are reported as diverged, each on its own.
        let mut cfg = config();
        cfg.run.runaway_factor = 1.05;
        let lines = cfg.amplitudes.len();
        let strict = Ensemble::new(paper_model(), cfg).unwrap();
        let out = strict.run_batch(&phases(3, lines), 2).unwrap();

        assert_eq!(out.len(), 3);
        for o in &out {
            assert!(matches!(o, Err(Error::Diverged { .. })), "{o:?}");
        }
        let mut quiet = config();
        quiet.amplitudes.fill(0.0);
        quiet.run.runaway_factor = 1.05;
        let calm = Ensemble::new(paper_model(), quiet).unwrap();
        let out = calm.run_batch(&phases(3, lines), 2).unwrap();
        for o in &out {
            let s = o.as_ref().unwrap().summary;
            assert_eq!(s.contact_loss_events, 0);
            assert!((s.peak_vertical_force / 100e3 - 1.0).abs() < 1e-9, "{s:?}");
        }
    }

    #[test]
    fn refuses_bad_configurations() {
        let name = |cfg: EnsembleConfig| match Ensemble::new(paper_model(), cfg) {
            Err(Error::InvalidParameter { name, .. }) => name,
            Err(e) => panic!("unexpected {e}"),
            Ok(_) => panic!("accepted"),
        };
        let mut c = config();
        c.settle = c.samples;
        assert_eq!(name(c), "settle");
        let mut c = config();
        c.period = 80;
        assert_eq!(name(c), "period");
        let mut c = config();
        c.amplitudes[3] = f64::NAN;
        assert_eq!(name(c), "amplitudes");
        let mut c = config();
        c.dt = -1.0;
        assert_eq!(name(c), "dt");
        let mut c = config();
        c.band_edges = vec![1.0, 1.5];
        assert_eq!(name(c), "band_edges");
        let mut c = config();
        c.dt = 1e-4;
        c.band_edges = vec![100.0, 200.0];
        assert!(matches!(
            Ensemble::new(paper_model(), c),
            Err(Error::StepTooLarge { .. })
        ));
        assert!(Channel::from_name("vertical_force").is_ok());
        let e = Channel::from_name("force").unwrap_err();
        assert!(e.to_string().starts_with("keep: unknown series"), "{e}");
    }
}
