//! wheelrail: the simulation kernel of the coupled vertical/lateral wheel/rail interaction model of
//! T.X. Wu and D.J. Thompson (2002), "Wheel/rail non-linear interaction with coupling between
//! vertical and lateral directions".
//!
//! Pure Rust; the Python binding lives in `python/` behind the `python` feature. Equations are
//! cited by the paper's numbers; units and sign conventions are in `docs/model.md`.
//!
//! The public API is what another crate needs to build and run a model: [`model`] (the wheel,
//! the operating condition, the validated [`model::Model`]), [`contact`], [`tf`], the track
//! description [`track::TrackModel`] and [`track::Realisation`], [`integrate`] (`run`,
//! `simulate`, `record`, [`integrate::RunOptions`], [`integrate::Workspace`], and at their old
//! paths the run's vocabulary: [`observe::Observer`], [`record::Series`],
//! [`record::Recording`], [`stability::stability_limit`]), [`batch`], [`moving`],
//! [`statistics`], [`ensemble`] (its configuration, analysis and outcomes), [`synth`],
//! [`paper`] and [`error`]. The realised tracks, the SIMD vectors and the eigenvalue solver are
//! crate-private: their invariants (e.g. AVX available wherever an AVX vector exists) are the
//! kernel's to keep.
//!
//! Modules, one concept each, each importing only those below it:
//!
//! * the binding: `python/` (`mod.rs` errors, `simulate` and the module; `params.rs`,
//!   `moving.rs`, `ensemble.rs`);
//! * studies: [`ensemble`] (`mod.rs` the ensemble and its run, `bands.rs` the band analysis,
//!   `channel.rs` the kept and analysed outputs, `recorder.rs` the run and batch recorders,
//!   `columns.rs` the outcomes as columns, `cache.rs` the binding's cached ensemble), [`synth`];
//! * the step loops: [`integrate`] (`mod.rs` options, workspace and [`model::Model::run`],
//!   `companion.rs` and `modal.rs` the scalar loops), [`batch`] (`mod.rs` the lanes' samples and
//!   observers, `lanes.rs` the batched loop), [`moving`] (`mod.rs` the moving model, `rail.rs` the
//!   rail's modes and path, `track.rs` their stepping, `contact.rs` the moving contact as the
//!   modal loop's rail);
//! * the step: `step` (`mod.rs` the RK4 stage chain `rk4_chain!`/`rk4_step`, the stage
//!   arithmetic and the sample guard; `wheel.rs` the wheel's part of a loop; `dispatch.rs` the
//!   SIMD/wheel instantiation of a scalar loop); the records and observers: [`observe`] (the
//!   observer trait), [`record`] (what a run keeps), [`statistics`];
//! * the model: [`model`], [`stability`] (the RK4 stability limit and the dt check), `params`
//!   (parameters as plain values, their key, the cached model), [`track`], [`contact`],
//!   [`wheel`], [`paper`];
//! * the bottom: [`tf`], `simd`, `eig`, `cache`, [`error`].
//!
//! `impl Model` is split by concept, deliberately: construction, the contact evaluation and the
//! derivatives in [`model`]; the stability check in [`stability`]; the sample guard in `step`;
//! running in [`integrate`] (its two loops in their files); the batched run in [`batch`].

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
