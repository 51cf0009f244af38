//! recordings: the MCAP recorder of paced runs (and the CSV export).

pub mod csv;
pub mod index;
pub mod reader;
pub mod recorder;
