//! hevesim: the paper's trucks on the [`cosim`] master — truck assembly and runs, the
//! dynamic-programming power manager, the six models in process, and the summaries Table 1 is
//! made of. The generic FMI importer and stepping live in [`cosim`]; nothing here is needed to
//! run someone else's FMUs.

pub mod catalog;
pub mod charge_balance;
pub mod chart;
pub mod checks;
pub mod comparison;
pub mod contract;
pub mod embedded;
pub mod in_process;
pub mod learned;
pub mod linked;
pub mod optimal;
pub mod params;
pub mod studies;
pub mod swap;
pub mod sweep;
pub mod truck;
