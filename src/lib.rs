//! wheelrail: the simulation kernel of the coupled vertical/lateral wheel/rail interaction model of
//! T.X. Wu and D.J. Thompson (2002), "Wheel/rail non-linear interaction with coupling between
//! vertical and lateral directions".
//!
//! Pure Rust; the Python binding lives in `python.rs` behind the `python` feature. Equations are
//! cited by the paper's numbers; units and sign conventions are in `docs/model.md`.
//!
//! The public API is what another crate needs to build and run a model: [`model`] (the wheel,
//! the operating condition, the validated [`model::Model`]), [`contact`], [`tf`], the track
//! description [`track::TrackModel`] and [`track::Realisation`], [`integrate`] (`run`,
//! `simulate`, `record`, [`integrate::Series`], [`integrate::Observer`],
//! [`integrate::RunOptions`], [`integrate::Recording`]), [`statistics`], [`ensemble`] (its
//! configuration, analysis and outcomes), [`synth`], [`paper`] and [`error`]. The realised
//! tracks, the SIMD vectors and the eigenvalue solver are crate-private: their invariants
//! (e.g. AVX available wherever an AVX vector exists) are the kernel's to keep.

pub mod batch;
#[cfg_attr(not(feature = "python"), allow(dead_code))]
pub(crate) mod cache;
pub mod contact;
pub(crate) mod eig;
pub mod ensemble;
pub mod error;
pub mod integrate;
pub mod model;
pub mod moving;
pub mod observe;
pub mod paper;
#[cfg_attr(not(feature = "python"), allow(dead_code))]
pub(crate) mod params;
pub mod record;
pub(crate) mod simd;
pub mod stability;
pub mod statistics;
pub(crate) mod step;
pub mod synth;
pub mod tf;
pub mod track;
pub mod wheel;

pub use error::{Error, Result};
pub use tf::TransferFunction;

#[cfg(feature = "python")]
mod python;
