//! Studies on the trucks, computation only (their reports are [`crate::report`]'s and the
//! command line's): the paper's comparison (Table 1), its launches, calibration of what the paper leaves
//! open, the sensitivity of Table 1 to it, batches of runs, and sweeps of designs.
//!
//! May use: [`crate::truck`], [`crate::run`], [`crate::optimal`], [`crate::units`], and
//! [`crate::report`] for the sweep's report and figure it writes beside its table.

pub mod batch;
pub mod calibrate;
pub mod comparison;
pub mod fidelity;
pub mod launch;
pub mod sensitivity;
pub mod sweep;
