//! Interpolation tables and the commented, long-format CSV files the component maps come in.
//!
//! Every component model (battery, motor, engine, driveline) looks its maps up through these
//! types, so clamping and interpolation rules are the same everywhere: linear between
//! breakpoints, held constant beyond the ends (no extrapolation of measured data).

mod data_file;
mod table;

pub use data_file::{DataError, DataFile};
pub use table::{locate, AtX, Table1D, Table2D, TableError};
