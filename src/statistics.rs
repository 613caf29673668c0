//! Per-run statistics of the outputs, accumulated while stepping (one pass, O(1) memory), so that
//! a run that keeps no series, or keeps every k-th sample, still sees every step: peak, minimum,
//! mean and rms of f_v, peak |f_l| and rms f_l, loss of contact, and the lateral wheel drift.
//! `wheelrail.simulate` and `wheelrail.ensemble` both report these, over the same window.

use crate::model::Sample;
use crate::observe::Observer;

/// Scalar statistics of a run over its statistics window (the samples `i >= settle`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// max f_v, N.
    pub peak_vertical_force: f64,
    /// min f_v, N (0 when contact is lost).
    pub min_vertical_force: f64,
    /// mean f_v, N.
    pub mean_vertical_force: f64,
    /// rms of f_v - mean f_v (the dynamic force), N.
    pub rms_vertical_force: f64,
    /// max |f_l|, N.
    pub peak_lateral_force: f64,
    /// rms f_l, N.
    pub rms_lateral_force: f64,
    /// Fraction of samples with f_v <= 0.
    pub contact_loss_fraction: f64,
    /// Number of samples i with f_v(i-1) > 0 and f_v(i) <= 0 (both in the window).
    pub contact_loss_events: u64,
    /// y_w at the last sample of the window minus y_w at its first, m.
    pub wheel_lateral_drift: f64,
    /// Number of samples in the window.
    pub samples: u64,
}

/// Streaming accumulator of a [`Summary`] (one pass, O(1) memory).
///
/// The mean and rms of f_v are accumulated as sums of `f_v - shift` and its square, with `shift`
/// the static load, so the sums hold the dynamic part only (no cancellation of W^2).
#[derive(Debug, Clone)]
pub struct Statistics {
    shift: f64,
    count: u64,
    max_fv: f64,
    min_fv: f64,
    sum: f64,
    sum_sq: f64,
    max_fl: f64,
    sum_fl_sq: f64,
    out_of_contact: u64,
    events: u64,
    was_in_contact: Option<bool>,
    first_yw: f64,
    last_yw: f64,
}

impl Statistics {
    /// An empty accumulator; `shift` is subtracted from f_v before summing (use the static load).
    pub fn new(shift: f64) -> Statistics {
        Statistics {
            shift,
            count: 0,
            max_fv: f64::NEG_INFINITY,
            min_fv: f64::INFINITY,
            sum: 0.0,
            sum_sq: 0.0,
            max_fl: 0.0,
            sum_fl_sq: 0.0,
            out_of_contact: 0,
            events: 0,
            was_in_contact: None,
            first_yw: f64::NAN,
            last_yw: f64::NAN,
        }
    }

    /// Add one sample: f_v, f_l (N) and y_w (m).
    #[inline(always)]
    pub fn push(&mut self, fv: f64, fl: f64, yw: f64) {
        if self.count == 0 {
            self.first_yw = yw;
        }
        self.last_yw = yw;
        self.count += 1;
        self.max_fv = self.max_fv.max(fv);
        self.min_fv = self.min_fv.min(fv);
        let d = fv - self.shift;
        self.sum += d;
        self.sum_sq += d * d;
        self.max_fl = self.max_fl.max(fl.abs());
        self.sum_fl_sq += fl * fl;
        let in_contact = fv > 0.0;
        self.out_of_contact += u64::from(!in_contact);
        self.events += u64::from(self.was_in_contact == Some(true) && !in_contact);
        self.was_in_contact = Some(in_contact);
    }

    /// The statistics of the samples pushed so far (NaN for none).
    pub fn summary(&self) -> Summary {
        if self.count == 0 {
            return Summary {
                peak_vertical_force: f64::NAN,
                min_vertical_force: f64::NAN,
                mean_vertical_force: f64::NAN,
                rms_vertical_force: f64::NAN,
                peak_lateral_force: f64::NAN,
                rms_lateral_force: f64::NAN,
                contact_loss_fraction: f64::NAN,
                contact_loss_events: 0,
                wheel_lateral_drift: f64::NAN,
                samples: 0,
            };
        }
        let n = self.count as f64;
        let mean = self.sum / n;
        let var = (self.sum_sq / n - mean * mean).max(0.0);
        Summary {
            peak_vertical_force: self.max_fv,
            min_vertical_force: self.min_fv,
            mean_vertical_force: self.shift + mean,
            rms_vertical_force: var.sqrt(),
            peak_lateral_force: self.max_fl,
            rms_lateral_force: (self.sum_fl_sq / n).sqrt(),
            contact_loss_fraction: self.out_of_contact as f64 / n,
            contact_loss_events: self.events,
            wheel_lateral_drift: self.last_yw - self.first_yw,
            samples: self.count,
        }
    }
}

/// [`Statistics`] of `N` runs at once, one per lane, for a batched run (`crate::batch`): lane l's
/// accumulators get exactly the pushes, in the same order and with the same operations, that a
/// [`Statistics`] of run l alone would get, so [`LaneStatistics::summary`] gives its bits. The
/// lanes are updated side by side (no branch per lane: the loops vectorise), and a lane whose bit
/// is clear in a push's `live` mask is left as it was (a failed or padding lane, or another run's
/// lane when the runs go one at a time).
#[derive(Debug, Clone)]
pub struct LaneStatistics<const N: usize> {
    shift: f64,
    count: [u64; N],
    max_fv: [f64; N],
    min_fv: [f64; N],
    sum: [f64; N],
    sum_sq: [f64; N],
    max_fl: [f64; N],
    sum_fl_sq: [f64; N],
    out_of_contact: [u64; N],
    events: [u64; N],
    /// 1 where f_v > 0 at the lane's last push, else 0 (meaningless before its first): a 64-bit
    /// integer like the lanes' other fields, so that the update stays in 64-bit vector lanes.
    was_in_contact: [u64; N],
    first_yw: [f64; N],
    last_yw: [f64; N],
}

impl<const N: usize> LaneStatistics<N> {
    /// The mask of every lane (`live` bits are u32).
    const ALL: u32 = {
        assert!(N <= 32, "a u32 live mask holds at most 32 lanes");
        if N == 32 {
            u32::MAX
        } else {
            (1 << N) - 1
        }
    };

    /// Empty accumulators ([`Statistics::new`] in every lane).
    pub fn new(shift: f64) -> Self {
        let s = Statistics::new(shift);
        LaneStatistics {
            shift,
            count: [s.count; N],
            max_fv: [s.max_fv; N],
            min_fv: [s.min_fv; N],
            sum: [s.sum; N],
            sum_sq: [s.sum_sq; N],
            max_fl: [s.max_fl; N],
            sum_fl_sq: [s.sum_fl_sq; N],
            out_of_contact: [s.out_of_contact; N],
            events: [s.events; N],
            was_in_contact: [0; N],
            first_yw: [s.first_yw; N],
            last_yw: [s.last_yw; N],
        }
    }

    /// [`Statistics::push`] of lane l's f_v, f_l and y_w in every lane l whose bit is set in
    /// `live`.
    #[inline(always)]
    pub fn push(&mut self, fv: &[f64; N], fl: &[f64; N], yw: &[f64; N], live: u32) {
        // Every lane live (a batch's usual case) is its own loop, with plain stores: the masked
        // loop's keep-or-update selects compile to masked stores, which some CPUs run slowly.
        if live & Self::ALL == Self::ALL {
            self.update(fv, fl, yw, Self::ALL, true);
        } else {
            self.update(fv, fl, yw, live, false);
        }
    }

    /// [`LaneStatistics::push`]; `all`: every lane is live (`live` is then not read).
    #[inline(always)]
    fn update(&mut self, fv: &[f64; N], fl: &[f64; N], yw: &[f64; N], live: u32, all: bool) {
        for l in 0..N {
            let on = all || live & (1 << l) != 0;
            // Each update is the scalar push's, kept or not by `on` (a select, not a branch).
            let (c, fv, fl, yw) = (self.count[l], fv[l], fl[l], yw[l]);
            self.first_yw[l] = if on && c == 0 { yw } else { self.first_yw[l] };
            self.last_yw[l] = if on { yw } else { self.last_yw[l] };
            let on1 = u64::from(on);
            self.count[l] = c + on1;
            let max_fv = self.max_fv[l].max(fv);
            self.max_fv[l] = if on { max_fv } else { self.max_fv[l] };
            let min_fv = self.min_fv[l].min(fv);
            self.min_fv[l] = if on { min_fv } else { self.min_fv[l] };
            let d = fv - self.shift;
            let (sum, sum_sq) = (self.sum[l] + d, self.sum_sq[l] + d * d);
            self.sum[l] = if on { sum } else { self.sum[l] };
            self.sum_sq[l] = if on { sum_sq } else { self.sum_sq[l] };
            let max_fl = self.max_fl[l].max(fl.abs());
            self.max_fl[l] = if on { max_fl } else { self.max_fl[l] };
            let sum_fl_sq = self.sum_fl_sq[l] + fl * fl;
            self.sum_fl_sq[l] = if on { sum_fl_sq } else { self.sum_fl_sq[l] };
            // Loss of contact in 0/1 integers: out of contact = 1 - in; an event is a push out
            // of contact after one in contact.
            let (was, out) = (self.was_in_contact[l], 1 - u64::from(fv > 0.0));
            self.out_of_contact[l] += on1 & out;
            self.events[l] += on1 & u64::from(c > 0) & was & out;
            self.was_in_contact[l] = if on { 1 - out } else { was };
        }
    }

    /// Lane `l`'s accumulators as the [`Statistics`] of its run alone.
    fn lane(&self, l: usize) -> Statistics {
        Statistics {
            shift: self.shift,
            count: self.count[l],
            max_fv: self.max_fv[l],
            min_fv: self.min_fv[l],
            sum: self.sum[l],
            sum_sq: self.sum_sq[l],
            max_fl: self.max_fl[l],
            sum_fl_sq: self.sum_fl_sq[l],
            out_of_contact: self.out_of_contact[l],
            events: self.events[l],
            was_in_contact: (self.count[l] > 0).then_some(self.was_in_contact[l] == 1),
            first_yw: self.first_yw[l],
            last_yw: self.last_yw[l],
        }
    }

    /// The [`Summary`] of lane `l` ([`Statistics::summary`]).
    pub fn summary(&self, l: usize) -> Summary {
        self.lane(l).summary()
    }
}

/// The [`Summary`] of recorded series over the samples `i >= start`: the same pushes in the same
/// order as [`Windowed`] makes while stepping, so the same bits. `shift` is the static load.
pub fn summarise(fv: &[f64], fl: &[f64], yw: &[f64], start: usize, shift: f64) -> Summary {
    let mut stats = Statistics::new(shift);
    let n = fv.len().min(fl.len()).min(yw.len());
    for i in start.min(n)..n {
        stats.push(fv[i], fl[i], yw[i]);
    }
    stats.summary()
}

/// An observer that accumulates [`Statistics`] over the samples `i >= start` and passes every
/// sample on to `inner` (which may keep all, some or none of them).
#[derive(Debug)]
pub struct Windowed<O> {
    /// First sample of the statistics window.
    pub start: usize,
    /// The statistics so far.
    pub stats: Statistics,
    /// The observer that records the series.
    pub inner: O,
}

impl<O: Observer> Observer for Windowed<O> {
    #[inline(always)]
    fn observe(&mut self, i: usize, s: &Sample) {
        if i >= self.start {
            self.stats.push(s.fv, s.fl, s.yw);
        }
        self.inner.observe(i, s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_by_hand() {
        // f_v: 10, 0, 4, 0, 0, 6 (shift 5); f_l: 1, -3, 0, 2, 0, 0.
        let mut s = Statistics::new(5.0);
        for (fv, fl) in [
            (10.0, 1.0),
            (0.0, -3.0),
            (4.0, 0.0),
            (0.0, 2.0),
            (0.0, 0.0),
            (6.0, 0.0),
        ] {
            s.push(fv, fl, 1.0);
        }
        let m = s.summary();
        assert_eq!(m.peak_vertical_force, 10.0);
        assert_eq!(m.min_vertical_force, 0.0);
        // mean 20/6; population variance = (100+0+16+0+0+36)/6 - (20/6)^2 = 152/6 - 400/36
        let mean = 20.0 / 6.0;
        assert!((m.mean_vertical_force - mean).abs() < 1e-14);
        let var = 152.0 / 6.0 - mean * mean;
        assert!((m.rms_vertical_force - var.sqrt()).abs() < 1e-14);
        assert_eq!(m.peak_lateral_force, 3.0);
        assert!((m.rms_lateral_force - (14.0f64 / 6.0).sqrt()).abs() < 1e-15);
        assert_eq!(m.contact_loss_fraction, 0.5);
        // contact -> loss at samples 1 and 3 (not 4: already out)
        assert_eq!(m.contact_loss_events, 2);
        assert_eq!((m.wheel_lateral_drift, m.samples), (0.0, 6));
    }

    /// A tiny deterministic generator (xorshift64*), so the test needs no dependency.
    fn next(seed: &mut u64) -> f64 {
        *seed ^= *seed >> 12;
        *seed ^= *seed << 25;
        *seed ^= *seed >> 27;
        (seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn lane_statistics_are_each_lanes_scalar_statistics() {
        // Four lanes, pushed under changing masks: lane 0 always, lane 1 from push 3 on, lane 2
        // every other push, lane 3 only in pushes 100-199, where every lane is live (the unmasked
        // loop). f_v is in contact, exactly zero (out of contact) or negative zero; f_l of both
        // signs. Each lane must give the bits of a scalar accumulator fed only the pushes its bit
        // was set for (the comparison is of whole Summary values).
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut lanes = LaneStatistics::<4>::new(50.0);
        let mut scalar: [Statistics; 4] = std::array::from_fn(|_| Statistics::new(50.0));
        for i in 0..400u32 {
            let mut fv = [0.0; 4];
            let mut fl = [0.0; 4];
            let mut yw = [0.0; 4];
            for l in 0..4 {
                let u = next(&mut seed);
                fv[l] = if u < 0.3 {
                    0.0
                } else if u < 0.35 {
                    -0.0
                } else {
                    200.0 * next(&mut seed)
                };
                fl[l] = 40.0 * (next(&mut seed) - 0.5);
                yw[l] = 1e-3 * next(&mut seed);
            }
            let live = if (100..200).contains(&i) {
                0b1111
            } else {
                1 | (u32::from(i >= 3) << 1) | (u32::from(i % 2 == 0) << 2)
            };
            lanes.push(&fv, &fl, &yw, live);
            for l in 0..4 {
                if live & (1 << l) != 0 {
                    scalar[l].push(fv[l], fl[l], yw[l]);
                }
            }
        }
        for (l, s) in scalar.iter().enumerate() {
            let (a, b) = (lanes.summary(l), s.summary());
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "lane {l}");
        }
        assert!(scalar[0].summary().contact_loss_events > 10);
        assert_eq!(lanes.summary(3).samples, 100);
        let empty = LaneStatistics::<4>::new(50.0).summary(0);
        assert_eq!(
            format!("{empty:?}"),
            format!("{:?}", Statistics::new(50.0).summary())
        );
    }

    #[test]
    fn statistics_start_out_of_contact_is_not_an_event() {
        let mut s = Statistics::new(0.0);
        for fv in [0.0, 0.0, 1.0, 1.0] {
            s.push(fv, 0.0, 0.0);
        }
        let m = s.summary();
        assert_eq!(m.contact_loss_events, 0);
        assert_eq!(m.contact_loss_fraction, 0.5);
        assert!(Statistics::new(0.0).summary().peak_vertical_force.is_nan());
    }
}
