//! `hevesim accel`: the 0-60 and 30-50 mph launches, conventional vs hybrid.

use super::args::UnitArgs;
use super::print::spec;
use anyhow::Result;
use master::run::Summary;
use master::run::{self, DEFAULT_STEP};
use master::truck::{Strategy, Truck};
use std::path::Path;

/// The 0-60 and 30-50 mph launches, conventional vs hybrid.
#[derive(clap::Args)]
pub struct Args {
    /// Communication step [s].
    #[arg(long, default_value_t = DEFAULT_STEP, value_parser = super::args::step_seconds)]
    pub step: f64,
    #[command(flatten)]
    pub units: UnitArgs,
}

/// Runs `hevesim accel`.
pub fn run(args: Args) -> Result<()> {
    let Args { step, units } = args;
    accel(&units.dir(&[Truck::Conventional, Truck::Hybrid])?, step)
}

fn accel(dir: &Path, step: f64) -> Result<()> {
    println!(
        "{:<14} {:>16} {:>16}",
        "test", "conventional [s]", "hybrid [s]"
    );
    for (cycle, label) in [("accel_0_60", "0-60 mph"), ("accel_30_50", "30-50 mph")] {
        let c = run::run(&spec(
            dir,
            Truck::Conventional,
            Strategy::Conventional,
            cycle,
            step,
            None,
        ))?;
        let h = run::run(&spec(
            dir,
            Truck::Hybrid,
            Strategy::RuleBased,
            cycle,
            step,
            None,
        ))?;
        let t = |s: &Summary| {
            s.launch_time
                .map_or("not reached".into(), |t| format!("{t:.2}"))
        };
        println!("{label:<14} {:>16} {:>16}", t(&c), t(&h));
    }
    Ok(())
}
