//! An FMI 2.0 co-simulation importer for any FMU: unpack, read, load, instantiate, step.
//!
//! [`Fmu`] owns the unpacked folder (a private temporary directory, removed when the last
//! instance is gone) and the loaded library; [`Instance`] is one instantiation whose methods
//! follow the FMI state machine and turn every non-OK status into an error naming the
//! instance, the function, the time and the FMU's own message. [`Unit`] is what the master
//! steps: an [`Instance`], or any other implementation of the same calls.

mod binary;
mod fmu;
mod instance;
mod logger;
mod unit;

pub use binary::Functions;
pub use fmu::{inspect, read_description, Fmu, ImportError, Unpacked, PLATFORM};
pub use instance::{FmiError, Instance, StepEnd, Value};
pub use logger::InstanceLog;
pub use unit::Unit;
