//! What a run keeps: the [`Recording`] (which output series, every how many samples) and the
//! [`Series`] it fills, a preallocated block written in order by the step loop as an
//! [`Observer`].

use std::mem::MaybeUninit;

use crate::error::{try_with_capacity, try_zeroed, Error, Result};
use crate::model::Sample;
use crate::observe::Observer;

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

/// A finished [`Series`] as columns (the binding's output): the kept float series as one
/// row-major (rows, len) block, the [`SERIES`] name of each row, and `in_contact` if kept.
#[derive(Debug)]
pub struct SeriesColumns {
    /// Samples per row.
    pub len: usize,
    /// The kept float series, row-major.
    pub block: Vec<f64>,
    /// The name of each row of `block`.
    pub names: Vec<&'static str>,
    /// `in_contact`, if the recording kept it.
    pub in_contact: Option<Vec<bool>>,
}

impl Series {
    /// The series as columns; `in_contact` as the [`Recording`]'s (whether it was kept).
    pub fn into_columns(self, in_contact: bool) -> SeriesColumns {
        let len = self.len();
        let (block, kept, contact) = self.into_parts();
        SeriesColumns {
            len,
            block,
            names: kept.iter().map(|k| SERIES[*k]).collect(),
            in_contact: in_contact.then_some(contact),
        }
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
/// [`Recording`] records through [`crate::model::Model::record`] instead (as an observer it then stores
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A series too long for the memory is an error, not an abort (as the buffers of
    /// `crate::error`).
    #[test]
    fn impossible_series_are_errors_not_aborts() {
        let series = Series::new(usize::MAX / 2, &Default::default());
        assert!(
            matches!(series, Err(Error::OutOfMemory { .. })),
            "{series:?}"
        );
    }
}
