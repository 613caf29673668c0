//! The observer of a run: what receives its samples, one at a time, in order (the records of
//! [`crate::record`], the statistics of [`crate::statistics`], the ensemble's recorders).

use crate::model::Sample;

/// Receives every sample of a run (sample i at t = i dt).
pub trait Observer {
    /// Called once per sample, in order.
    fn observe(&mut self, i: usize, s: &Sample);
}
