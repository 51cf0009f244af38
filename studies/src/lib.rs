//! studies: what runs many offline cases or reads a run back for people.
//!
//! - [`study`]: what a model declares — the parameters a sweep may vary,
//!   what one case is, the scored quantities with names and units; one
//!   per model ([`bm21`], [`mfu`]), found by [`declared()`];
//! - [`sweep`]: the engine — the cases in parallel, progress, the table,
//!   `sweep.csv` and the plots;
//! - [`cueing_report`]: one launch through the cueing stage, vehicle
//!   versus platform per DOF with the limits;
//! - [`inspect`]: a recording read back — topics, launches with their
//!   peaks, impacts — and its plots;
//! - [`plot`]: the figures (plotters, PNG and SVG).

pub mod ags17;
pub mod bm21;
pub mod cueing_report;
pub mod declared;
pub mod inspect;
pub mod mfu;
pub mod plot;
pub mod study;
pub mod sweep;
pub mod ww4;

pub use declared::declared;
pub use study::{Case, Quantity, Study, StudyError, StudyOptions};
