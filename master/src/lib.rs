//! hevesim: the paper's trucks on the [`cosim`] master — truck assembly and runs, the
//! dynamic-programming power manager, the six models in process, and the studies and reports
//! Table 1 is made of. The generic FMI importer and stepping live in [`cosim`]; nothing here is
//! needed to run someone else's FMUs.
//!
//! The modules are layers, each using only those before it: [`units`], [`truck`], [`run`],
//! [`optimal`], [`studies`] and [`report`] (whose sweep report [`studies::sweep`] writes).

pub mod optimal;
pub mod report;
pub mod run;
pub mod studies;
pub mod truck;
pub mod units;

/// The code this hevesim was built from (a digest of its sources, made by `build.rs`): what a
/// stored result names beside the FMUs, since the DP and the charge balance shape it too.
pub const SOURCE_ID: &str = env!("HEVESIM_SOURCE_ID");
