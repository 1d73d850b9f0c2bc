//! The command line: one module per command, each with its arguments and what it does; the
//! arguments several commands share ([`args`]) and the summary printouts they share
//! ([`print`]).
//!
//! May use everything: it is the top layer, and nothing uses it but `main.rs`.

mod accel;
mod args;
mod batch;
mod bench;
mod calibrate;
mod check;
mod contract;
mod convergence;
mod dp;
mod fidelity;
mod fuds;
mod learn;
mod pack_ssp;
mod params;
mod print;
mod report;
mod run;
mod sensitivity;
mod sweep;
mod table1;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::Path;

#[derive(Parser)]
#[command(
    name = "hevesim",
    version,
    about = "FMI 2.0 co-simulation of the HE-VESIM hybrid truck (and of any CS FMUs)"
)]
pub struct Cli {
    /// Pass FMU log messages through (RUST_LOG=fmu=info shows them).
    #[arg(long, global = true)]
    fmu_logging: bool,
    /// Exit with status 2 when a result fails its own checks (energy audit beyond 0.5 % of the
    /// fuel energy, speed tracking beyond 2 mph where full pedal sufficed, or a charge balance
    /// that could not bracket zero); without it they are warnings on stderr.
    #[arg(long, global = true)]
    strict: bool,
    #[command(subcommand)]
    command: Command,
}

/// The flags every command takes.
#[derive(Clone, Copy)]
pub struct Global {
    /// Pass FMU log messages through.
    pub fmu_logging: bool,
    /// Exit with status 2 when a result fails its own checks.
    pub strict: bool,
}

#[derive(Subcommand)]
enum Command {
    Run(run::Args),
    Check(check::Args),
    Fuds(fuds::Args),
    Accel(accel::Args),
    Table1(table1::Args),
    Sensitivity(sensitivity::Args),
    Calibrate(calibrate::Args),
    Convergence(convergence::Args),
    Dp(dp::Args),
    Fidelity(fidelity::Args),
    Batch(batch::Args),
    Sweep(sweep::Args),
    Learn(learn::Args),
    Bench(bench::Args),
    Report(report::Args),
    Params(params::Args),
    Contract(contract::Args),
    PackSsp(pack_ssp::Args),
}

/// Runs the command `cli` names.
pub fn run(cli: Cli) -> Result<()> {
    let global = Global {
        fmu_logging: cli.fmu_logging,
        strict: cli.strict,
    };
    match cli.command {
        Command::Run(args) => run::run(args, global),
        Command::Check(args) => check::run(args),
        Command::Fuds(args) => fuds::run(args, global),
        Command::Accel(args) => accel::run(args),
        Command::Table1(args) => table1::run(args, global),
        Command::Sensitivity(args) => sensitivity::run(args),
        Command::Calibrate(args) => calibrate::run(args),
        Command::Convergence(args) => convergence::run(args),
        Command::Dp(args) => dp::run(args, global),
        Command::Fidelity(args) => fidelity::run(args, global),
        Command::Batch(args) => batch::run(args, global),
        Command::Sweep(args) => sweep::run(args),
        Command::Learn(args) => learn::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Report(args) => report::run(args),
        Command::Params(args) => params::run(args),
        Command::Contract(args) => contract::run(args),
        Command::PackSsp(args) => pack_ssp::run(args),
    }
}

/// Creates the folders that will hold `files`.
fn make_folders<'a>(files: impl IntoIterator<Item = Option<&'a Path>>) -> Result<()> {
    for dir in files.into_iter().flatten().filter_map(Path::parent) {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
    }
    Ok(())
}
