//! The master's integration tests, one module per concern, built as one test binary: each
//! binary links the master and its FMU models whole, and a dozen of them made linking the
//! larger part of `cargo test`.

mod common;

mod audit;
mod charge_balance;
mod dp;
mod driveline_physics;
mod errors;
mod fidelity;
mod fuzz;
mod in_process;
mod layout;
mod misuse;
mod parallel;
mod plant_copies;
mod rust_fmi;
mod studies;
mod swap;
