//! The one-third-octave band analysis of an ensemble's outputs: the analysed length
//! ([`fft_length`]), the bands' FFT lines ([`BandPlan`]), the window ([`Window`]) and the
//! analyser with its FFT plans ([`BandAnalyser`]), exactly `wheelrail.spectra.third_octave`'s
//! analysis (see the module docs of [`crate::ensemble`]).

use std::fmt;
use std::sync::Arc;

use num_complex::Complex64;
use rustfft::{Fft, FftPlanner, FftPlannerScalar};

use crate::error::{positive, probe, try_filled, try_with_capacity, Error, Result};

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
    pub(super) fn with_planner(
        plan: BandPlan,
        window: Window,
        scalar: bool,
    ) -> Result<BandAnalyser> {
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
