//! The observers of an ensemble's runs: [`Recorder`] (one run) and [`LanesRecorder`] (a batch),
//! each taking the statistics, the band outputs over the window and any kept series while
//! stepping.

use super::channel::Channel;
use crate::batch::{BatchObserver, Samples, BATCH};
use crate::model::Sample;
use crate::observe::Observer;
use crate::statistics::{LaneStatistics, Statistics};

/// Records a run: statistics and the band outputs over the window, and any kept series.
pub(super) struct Recorder<'a> {
    pub(super) start: usize,
    pub(super) stats: Statistics,
    pub(super) window: &'a mut [Vec<f64>; 4],
    pub(super) keep: &'a [Channel],
    pub(super) kept: &'a mut [Vec<f64>],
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
pub(super) const BLOCK: usize = 8;

/// Records a batch of runs: for each lane what [`Recorder`] records of its run alone. The lanes'
/// statistics are accumulated side by side ([`LaneStatistics`]), and the four analysed outputs
/// are staged [`BLOCK`] samples at a time in a small block (interleaved, as the batch delivers
/// them) and copied to each live lane's windows a block at a time: eight lanes' windows written
/// sample by sample cost more than the statistics (32 indexed stores per step, each with its
/// bounds check and its buffer reloaded).
///
/// A lane's samples are written only while its bit is set in `live`, so a batch that runs its
/// realisations one after the other (each seen as one lane) records each in its own lane.
pub(super) struct LanesRecorder<'a> {
    pub(super) start: usize,
    pub(super) stats: LaneStatistics<BATCH>,
    /// The staged samples: [output][sample in block][lane], outputs in `BAND_OUTPUTS`' order.
    pub(super) block: [[[f64; BATCH]; BLOCK]; 4],
    /// Samples in the window (`samples - start`): the last one flushes a part-filled block.
    pub(super) len: usize,
    pub(super) window: &'a mut [[Vec<f64>; 4]; BATCH],
    pub(super) keep: &'a [Channel],
    pub(super) kept: [&'a mut [Vec<f64>]; BATCH],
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
