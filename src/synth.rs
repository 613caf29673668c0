//! Roughness synthesis (section 5): one period of
//! `r_i = sum_{k=1..K} a_k cos(2 pi k i / n + phi_k)` by one inverse real FFT, tiled to the run
//! length.
//!
//! This is `wheelrail.roughness.synthesise` followed by `numpy.resize` (what `generate` does),
//! computed in Rust so that an ensemble makes each realisation's roughness without a Python
//! round-trip. The sums agree with scipy's to rounding (a different FFT): about 1e-15 of the
//! amplitude sum.
//!
//! The FFT is rustfft's scalar planner (`FftPlannerScalar`), never its runtime-detected SIMD
//! back ends (which the band analysis uses): the scalar code is the same on every x86-64 or ARM
//! machine that runs this binary, so a realisation synthesised on a cluster node is bit-identical
//! to one made locally, whatever the node's vector extensions.
//!
//! For even n the n-point real inverse is one n/2-point complex inverse FFT (the even/odd split):
//! with w = e^(2 pi i / n), M = n/2 and X_(k+M) = conj X_(M-k) (a real series),
//!
//!   x_(2m) + i x_(2m+1) = sum_(k<M) (E_k + i O_k) e^(2 pi i m k / M),
//!   E_k = X_k + conj X_(M-k),  O_k = (X_k - conj X_(M-k)) w^k,
//!
//! where E and O are Hermitian in M, so both sums are real. For odd n it is the n-point complex
//! inverse of the Hermitian spectrum, of which the real part is kept.

use std::fmt;
use std::sync::Arc;

use num_complex::Complex64;
use rustfft::{Fft, FftDirection, FftPlannerScalar};

use crate::error::{probe, try_filled, Error, Result};

/// An inverse-FFT plan for periods of `n` samples carrying lines `k = 1 ..= lines`, with its
/// buffers. Clone it for another thread: the plan is shared, the buffers are copied.
#[derive(Clone)]
pub struct Synthesiser {
    n: usize,
    lines: usize,
    /// The complex inverse FFT: n/2 points (even n) or n (odd n).
    plan: Arc<dyn Fft<f64>>,
    /// w^k = e^(2 pi i k / n), k < n/2 (even n; empty for odd n).
    twiddles: Arc<Vec<Complex64>>,
    /// X_0 ..= X_(n/2), the one-sided spectrum.
    spectrum: Vec<Complex64>,
    /// The complex FFT's input and output.
    buffer: Vec<Complex64>,
    scratch: Vec<Complex64>,
    period: Vec<f64>,
}

impl fmt::Debug for Synthesiser {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Synthesiser")
            .field("n", &self.n)
            .field("lines", &self.lines)
            .finish_non_exhaustive()
    }
}

impl Synthesiser {
    /// A plan for periods of `n` samples and `lines` lines; `n > 2 lines` so that every line lies
    /// below the Nyquist frequency (as `synthesise` requires).
    pub fn new(n: usize, lines: usize) -> Result<Synthesiser> {
        if n <= 2 * lines {
            return Err(Error::param(
                "period",
                format!(
                    "must exceed 2K = {} (every line below the Nyquist frequency), got {n}",
                    2 * lines
                ),
            ));
        }
        // The buffers first, fallibly, and room for the plan's tables (a few times n values)
        // before the planner allocates them infallibly: a period too long for the memory is
        // Error::OutOfMemory, not an abort.
        let zero = Complex64::new(0.0, 0.0);
        let spectrum = try_filled(n / 2 + 1, zero, "the roughness spectrum")?;
        let period = try_filled(n, 0.0, "the roughness period")?;
        let len = if n.is_multiple_of(2) { n / 2 } else { n };
        let buffer = try_filled(len, zero, "the roughness FFT buffer")?;
        let mut twiddles = Vec::new();
        if n.is_multiple_of(2) {
            twiddles = try_filled(len, zero, "the roughness FFT twiddles")?;
            let nf = n as f64;
            for (k, w) in twiddles.iter_mut().enumerate() {
                let (s, c) = (2.0 * std::f64::consts::PI * k as f64 / nf).sin_cos();
                *w = Complex64::new(c, s);
            }
        }
        probe::<Complex64>(len.saturating_mul(4), "the roughness FFT plan")?;
        let plan = FftPlannerScalar::<f64>::new().plan_fft(len, FftDirection::Inverse);
        Ok(Synthesiser {
            n,
            lines,
            spectrum,
            buffer,
            scratch: try_filled(plan.get_inplace_scratch_len(), zero, "the FFT scratch")?,
            period,
            plan,
            twiddles: Arc::new(twiddles),
        })
    }

    /// A copy for another thread (the plan shared, the buffers fresh), allocated fallibly.
    pub fn try_clone(&self) -> Result<Synthesiser> {
        let zero = Complex64::new(0.0, 0.0);
        Ok(Synthesiser {
            n: self.n,
            lines: self.lines,
            plan: Arc::clone(&self.plan),
            twiddles: Arc::clone(&self.twiddles),
            spectrum: try_filled(self.spectrum.len(), zero, "the roughness spectrum")?,
            buffer: try_filled(self.buffer.len(), zero, "the roughness FFT buffer")?,
            scratch: try_filled(self.scratch.len(), zero, "the FFT scratch")?,
            period: try_filled(self.period.len(), 0.0, "the roughness period")?,
        })
    }

    /// Samples per period.
    pub fn period_len(&self) -> usize {
        self.n
    }

    /// Number of lines K.
    pub fn lines(&self) -> usize {
        self.lines
    }

    /// One period `r_0 .. r_{n-1}` for line amplitudes `a_k` (m) and phases `phi_k` (rad),
    /// `k = 1 ..= K`.
    pub fn period(&mut self, amplitudes: &[f64], phases: &[f64]) -> Result<&[f64]> {
        if amplitudes.len() != self.lines {
            return Err(Error::param(
                "amplitudes",
                format!("expected {} lines, got {}", self.lines, amplitudes.len()),
            ));
        }
        if phases.len() != self.lines {
            return Err(Error::param(
                "phases",
                format!("expected {} lines, got {}", self.lines, phases.len()),
            ));
        }
        if let Some((k, v)) = amplitudes
            .iter()
            .chain(phases)
            .enumerate()
            .find(|(_, v)| !v.is_finite())
        {
            let (name, k) = if k < self.lines {
                ("amplitudes", k)
            } else {
                ("phases", k - self.lines)
            };
            return Err(Error::param(
                name,
                format!("must be finite, got {v} at index {k}"),
            ));
        }
        // The unnormalised inverse real FFT gives x_i = Z_0 + 2 Re sum_k Z_k e^(2 pi i k i / n)
        // (no Nyquist line: K < n/2), so Z_k = a_k e^(i phi_k) / 2.
        // Only Z_1 ..= Z_K are ever written: the rest of the spectrum keeps the zeros it was
        // allocated with.
        for ((z, &a), &phi) in self.spectrum[1..=self.lines]
            .iter_mut()
            .zip(amplitudes)
            .zip(phases)
        {
            let (s, c) = phi.sin_cos();
            *z = Complex64::new(0.5 * a * c, 0.5 * a * s);
        }
        let x = &self.spectrum;
        if self.n.is_multiple_of(2) {
            // The even/odd split (module docs).
            let m = self.n / 2;
            // Bins k with X_k = X_(M-k) = 0 (lines < k < M - lines) give E + i O = +0 exactly
            // (every product and sum of the formula is +-0, and the last two sums +0), so they
            // are written as zeros and only the two ends are computed (an ensemble's lines fill
            // a few percent of the bins).
            let (lo, hi) = (
                self.lines + 1,
                m.saturating_sub(self.lines).max(self.lines + 1),
            );
            let split = |k: usize| {
                let (a, b) = (x[k], x[m - k].conj());
                let (e, o) = (a + b, (a - b) * self.twiddles[k]);
                Complex64::new(e.re - o.im, e.im + o.re) // E + i O
            };
            for k in (0..lo.min(m)).chain(hi..m) {
                self.buffer[k] = split(k);
            }
            if lo < hi {
                self.buffer[lo..hi].fill(Complex64::new(0.0, 0.0));
            }
            self.plan
                .process_with_scratch(&mut self.buffer, &mut self.scratch);
            for (pair, z) in self.period.chunks_exact_mut(2).zip(&self.buffer) {
                pair[0] = z.re;
                pair[1] = z.im;
            }
        } else {
            // The Hermitian spectrum: X_(n-k) = conj X_k.
            let n = self.n;
            self.buffer[0] = x[0];
            for (k, v) in x.iter().enumerate().take(n / 2 + 1).skip(1) {
                self.buffer[k] = *v;
                self.buffer[n - k] = v.conj();
            }
            self.plan
                .process_with_scratch(&mut self.buffer, &mut self.scratch);
            for (p, z) in self.period.iter_mut().zip(&self.buffer) {
                *p = z.re;
            }
        }
        Ok(&self.period)
    }

    /// The series at `t_i = i dt` for `i = 0 .. out.len()`: the period repeated as often as
    /// needed (`numpy.resize`), so a shorter series is the start of the period.
    pub fn series(&mut self, amplitudes: &[f64], phases: &[f64], out: &mut [f64]) -> Result<()> {
        let period = self.period(amplitudes, phases)?;
        for chunk in out.chunks_mut(period.len()) {
            chunk.copy_from_slice(&period[..chunk.len()]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A deterministic pseudo-random sequence in [0, 1) (64-bit LCG, top 53 bits).
    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Amplitudes uniform in [0, 1e-5) m and phases uniform in [-pi, pi) for `lines` lines.
    fn random_lines(lines: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut st = seed;
        let a: Vec<f64> = (0..lines).map(|_| 1e-5 * uniform(&mut st)).collect();
        let p: Vec<f64> = (0..lines)
            .map(|_| PI * (2.0 * uniform(&mut st) - 1.0))
            .collect();
        (a, p)
    }

    fn direct(amplitudes: &[f64], phases: &[f64], n: usize, i: usize) -> f64 {
        amplitudes
            .iter()
            .zip(phases)
            .enumerate()
            .map(|(k, (a, p))| {
                let k = (k + 1) as f64;
                // angle reduced exactly: (k i mod n) / n
                let m = ((k as usize) * i) % n;
                a * (2.0 * PI * m as f64 / n as f64 + p).cos()
            })
            .sum()
    }

    #[test]
    fn matches_a_direct_sum_of_cosines() {
        // Even and odd n, and a prime n (Bluestein/Rader paths of rustfft); n = 2 x prime puts
        // the prime on the even path's half-length FFT.
        for (n, lines) in [
            (64, 20),
            (100, 49),
            (243, 100),
            (1009, 300),
            (2000, 997),
            (2018, 1000),
            (8, 3),
            (3, 1),
            // Sparse lines, as an ensemble's (1124 of 50,000 bins): zero bins between the ends.
            (64, 5),
            (1000, 30),
            (20000, 300),
        ] {
            let (a, p) = random_lines(lines, 42 + n as u64);
            let mut s = Synthesiser::new(n, lines).unwrap();
            let got = s.period(&a, &p).unwrap().to_vec();
            let scale: f64 = a.iter().sum();
            for (i, g) in got.iter().enumerate() {
                let want = direct(&a, &p, n, i);
                // Rounding of an n-point FFT and of the direct sum: a few eps * log2(n) * sum|a|.
                assert!(
                    (g - want).abs() <= 1e-14 * scale,
                    "n = {n}, i = {i}: {g} vs {want}"
                );
            }
        }
    }

    #[test]
    fn zero_bins_are_the_split_formulas_bits() {
        // The even/odd split of every bin, as `period` wrote it before the zero bins between the
        // two ends were filled in directly: the same FFT input bits, so the same period.
        let (n, lines) = (4000, 37);
        let (a, p) = random_lines(lines, 7);
        let mut s = Synthesiser::new(n, lines).unwrap();
        let got = s.period(&a, &p).unwrap().to_vec();
        let m = n / 2;
        let mut x = vec![Complex64::new(0.0, 0.0); m + 1];
        for (k, (a, p)) in a.iter().zip(&p).enumerate() {
            let (sn, c) = p.sin_cos();
            x[k + 1] = Complex64::new(0.5 * a * c, 0.5 * a * sn);
        }
        let mut buffer: Vec<Complex64> = (0..m)
            .map(|k| {
                let (a, b) = (x[k], x[m - k].conj());
                let (e, o) = (a + b, (a - b) * s.twiddles[k]);
                Complex64::new(e.re - o.im, e.im + o.re)
            })
            .collect();
        s.plan.process(&mut buffer);
        for (i, z) in buffer.iter().enumerate() {
            assert_eq!(got[2 * i].to_bits(), z.re.to_bits(), "sample {}", 2 * i);
            assert_eq!(
                got[2 * i + 1].to_bits(),
                z.im.to_bits(),
                "sample {}",
                2 * i + 1
            );
        }
    }

    #[test]
    fn unit_cosine_on_line_two() {
        // The docstring example of wheelrail.roughness.synthesise.
        let mut s = Synthesiser::new(8, 2).unwrap();
        let got = s.period(&[0.0, 1.0], &[0.0, 0.0]).unwrap();
        let want = [1.0, 0.0, -1.0, 0.0, 1.0, 0.0, -1.0, 0.0];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-15);
        }
    }

    #[test]
    fn series_repeats_the_period() {
        let mut s = Synthesiser::new(10, 3).unwrap();
        let (a, p) = ([1.0, 0.5, 0.25], [0.1, -2.0, 3.0]);
        let period = s.period(&a, &p).unwrap().to_vec();
        let mut out = vec![0.0; 25];
        s.series(&a, &p, &mut out).unwrap();
        for (i, v) in out.iter().enumerate() {
            assert_eq!(*v, period[i % 10]);
        }
        let mut short = vec![0.0; 4];
        s.series(&a, &p, &mut short).unwrap();
        assert_eq!(short[..], period[..4]);
    }

    #[test]
    fn refuses_bad_input() {
        assert!(matches!(
            Synthesiser::new(10, 5),
            Err(Error::InvalidParameter { ref name, .. }) if name == "period"
        ));
        let mut s = Synthesiser::new(10, 2).unwrap();
        let e = s.period(&[1.0], &[0.0, 0.0]).unwrap_err();
        assert!(e.to_string().starts_with("amplitudes:"), "{e}");
        let e = s.period(&[1.0, 1.0], &[0.0, f64::NAN]).unwrap_err();
        assert!(e.to_string().contains("phases: must be finite"), "{e}");
        assert!(e.to_string().contains("index 1"), "{e}");
    }
}
