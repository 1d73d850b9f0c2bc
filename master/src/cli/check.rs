//! `hevesim check`: whether FMUs work on this machine: each loaded with its binary for this
//! platform and put through every call an importer makes (instantiate, set up, initialize, get
//! every variable and set back each one the standard allows, steps, reset, terminate, free).

use anyhow::{bail, Result};
use std::path::PathBuf;

/// Whether FMUs work on this machine: each loaded with its binary for this platform and put
/// through every call an importer makes (instantiate, set up, initialize, get every
/// variable and set back each one the standard allows, steps, reset, terminate, free).
#[derive(clap::Args)]
pub struct Args {
    /// The .fmu files.
    #[arg(required = true)]
    pub fmus: Vec<PathBuf>,
    /// Communication steps before the reset.
    #[arg(long, default_value_t = 100)]
    pub steps: usize,
    /// Communication step [s].
    #[arg(long, default_value_t = 0.01)]
    pub step: f64,
}

/// Runs `hevesim check`.
pub fn run(args: Args) -> Result<()> {
    let Args { fmus, steps, step } = args;
    check_fmus(&fmus, steps, step)
}

/// `hevesim check`: one line per FMU; fails naming each FMU that failed.
fn check_fmus(fmus: &[PathBuf], steps: usize, step: f64) -> Result<()> {
    if !(step.is_finite() && step > 0.0) {
        bail!("--step {step} is not a positive number of seconds");
    }
    let mut failed = Vec::new();
    for path in fmus {
        match cosim::check::exercise(path, steps, step) {
            Ok(e) => println!(
                "{}: {} from binaries/{}: {} variables got, {} set initializing, {} set before each of {} steps of {} s, reset, initialized and stepped again, terminated, freed: ok",
                path.display(),
                e.model,
                e.platform,
                e.variables,
                e.set_initializing,
                e.set_stepping,
                e.steps,
                step
            ),
            Err(e) => {
                eprintln!("{}: {e}", path.display());
                failed.push(path.display().to_string());
            }
        }
    }
    if !failed.is_empty() {
        bail!(
            "{} of {} FMUs failed: {}",
            failed.len(),
            fmus.len(),
            failed.join(", ")
        );
    }
    Ok(())
}
