//! `hevesim pack-ssp`: write a self-contained .ssp (SystemStructure.ssd + the FMUs) of a truck.

use super::args::{TruckArgs, UnitArgs};
use anyhow::{Context, Result};
use master::run::DEFAULT_STEP;
use master::truck;
use std::path::PathBuf;

/// Write a self-contained .ssp (SystemStructure.ssd + the FMUs) of a truck.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub the: TruckArgs,
    /// The .ssp to write.
    pub output: PathBuf,
    #[command(flatten)]
    pub units: UnitArgs,
}

/// Runs `hevesim pack-ssp`.
pub fn run(args: Args) -> Result<()> {
    let Args { the, output, units } = args;
    let dir = units.dir(&[the.truck])?;
    let overrides = master::truck::swap::fitted_overrides(the.truck, &dir, &the.overrides()?)
        .map_err(anyhow::Error::msg)?;
    let (mut ssd, notes) =
        truck::assemble(the.truck, the.strategy(), &the.cycle, the.soc0, &overrides)
            .map_err(anyhow::Error::msg)?;
    for note in notes {
        eprintln!("warning: {note}");
    }
    master::truck::swap::fit(&mut ssd, &dir).map_err(anyhow::Error::msg)?;
    ssd.default_experiment = Some((0.0, truck::load_cycle(&dir, &the.cycle)?.duration));
    ssd.default_step = Some(DEFAULT_STEP);
    ssd.write_ssp(&output, |c| dir.join(&c.source))
        .with_context(|| format!("writing {}", output.display()))?;
    println!("{}", output.display());
    Ok(())
}
