//! An ensemble's outcomes as columns, the layout the binding returns: one value per
//! realisation for each scalar statistic (NaN, and -1 events, where a realisation failed), the
//! band levels (rows, bands) and the kept series (rows, samples) of each output, row-major, and
//! the failed realisations with their errors.

use super::{Channel, Outcome};
use crate::error::{try_filled, Error, Result};

/// The names of [`Columns::scalars`] (those of `wheelrail.SimulationResult`'s statistics).
pub const SCALAR_NAMES: [&str; 7] = [
    "peak_vertical_force",
    "min_vertical_force",
    "mean_vertical_force",
    "rms_vertical_force",
    "peak_lateral_force",
    "rms_lateral_force",
    "contact_loss_fraction",
];

/// The outcomes of `rows` realisations as columns.
#[derive(Debug)]
pub struct Columns {
    /// [`SCALAR_NAMES`]`[j]` of every realisation.
    pub scalars: [Vec<f64>; 7],
    /// The contact-loss events of every realisation.
    pub events: Vec<i64>,
    /// The band levels of [`super::BAND_OUTPUTS`]`[o]`, (rows, bands) row-major.
    pub levels: [Vec<f64>; 4],
    /// The kept series, in the order of the configuration's `keep`, (rows, samples) row-major.
    pub kept: Vec<Vec<f64>>,
    /// The failed realisations (row, error), in order: numerical failures only.
    pub failures: Vec<(usize, Error)>,
}

impl Columns {
    /// The columns of `outcomes` (`bands` band levels and `samples` samples of each series in
    /// `keep` per realisation), allocated fallibly. An input error or a failed allocation of any
    /// realisation is the batch's error.
    pub fn new(
        outcomes: Vec<Result<Outcome>>,
        bands: usize,
        samples: usize,
        keep: &[Channel],
    ) -> Result<Columns> {
        let rows = outcomes.len();
        let nan = f64::NAN;
        let filled = |len: usize, what: &str| try_filled(len, nan, what);
        let mut scalars: [Vec<f64>; 7] = [
            filled(rows, "statistics")?,
            filled(rows, "statistics")?,
            filled(rows, "statistics")?,
            filled(rows, "statistics")?,
            filled(rows, "statistics")?,
            filled(rows, "statistics")?,
            filled(rows, "statistics")?,
        ];
        let mut events = try_filled(rows, -1i64, "statistics")?;
        let size = rows.saturating_mul(bands);
        let mut levels: [Vec<f64>; 4] = [
            filled(size, "band levels")?,
            filled(size, "band levels")?,
            filled(size, "band levels")?,
            filled(size, "band levels")?,
        ];
        let mut kept: Vec<Vec<f64>> = keep
            .iter()
            .map(|c| try_filled(rows.saturating_mul(samples), nan, c.name()))
            .collect::<Result<_>>()?;
        let mut failures = Vec::new();
        for (i, outcome) in outcomes.into_iter().enumerate() {
            match outcome {
                Ok(o) => {
                    let s = o.summary;
                    let values = [
                        s.peak_vertical_force,
                        s.min_vertical_force,
                        s.mean_vertical_force,
                        s.rms_vertical_force,
                        s.peak_lateral_force,
                        s.rms_lateral_force,
                        s.contact_loss_fraction,
                    ];
                    for (col, v) in scalars.iter_mut().zip(values) {
                        col[i] = v;
                    }
                    events[i] = i64::try_from(s.contact_loss_events).unwrap_or(i64::MAX);
                    for (dst, src) in levels.iter_mut().zip(o.band_levels.chunks(bands)) {
                        dst[i * bands..(i + 1) * bands].copy_from_slice(src);
                    }
                    for (dst, src) in kept.iter_mut().zip(&o.kept) {
                        dst[i * samples..(i + 1) * samples].copy_from_slice(src);
                    }
                }
                Err(e) if e.is_input() => return Err(e),
                Err(e @ Error::OutOfMemory { .. }) => return Err(e),
                Err(e) => failures.push((i, e)),
            }
        }
        Ok(Columns {
            scalars,
            events,
            levels,
            kept,
            failures,
        })
    }
}
