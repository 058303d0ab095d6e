//! Studies: one scenario run many times, over grids of its keys and draws from
//! distributions, each run reduced to a row as it finishes.
//!
//! | file | what |
//! |---|---|
//! | [`spec`] | the study file, checked; the scenario of every run |
//! | [`axis`] | grids and distributions |
//! | [`design`] | run $i$ → its grid cell, its sample, its values, its noise seed |
//! | [`run`] | one run, reduced to a [`RunRecord`] |
//! | [`envelope`] | the $e(t)$ envelope, in memory that does not grow with the runs |
//! | [`summary`] | rates with Wilson intervals, quantiles |
//!
//! `docs/studies.md` documents the file key by key and the outputs of `ppctl study`.

pub mod axis;
pub mod design;
pub mod envelope;
pub mod results;
pub mod run;
pub mod spec;
pub mod summary;

pub use design::{Design, RunPoint, Sampling};
pub use envelope::{Envelope, EnvelopeQuantiles};
pub use run::{envelope_grid, outcome_name, run_all, run_point, RunRecord};
pub use spec::{Study, StudyFile};
