//! `hevesim batch`: independent truck runs from a JSON list, in parallel; a summary per run and
//! batch.json.

use super::args::UnitArgs;
use super::Global;
use anyhow::Result;
use master::run::checks;
use master::run::Summary;
use master::truck::{self, Truck};
use std::path::{Path, PathBuf};

/// Independent truck runs from a JSON list, in parallel; a summary per run and batch.json.
#[derive(clap::Args)]
pub struct Args {
    /// JSON list of runs: {"name", "truck", optional "strategy", "cycle", "soc0", "step", "set", "raw"}.
    pub runs: PathBuf,
    /// Threads; 0 = one per core.
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    #[arg(long, default_value = "batch")]
    pub out: PathBuf,
    /// A parameter file applied to every run (before each run's own "set").
    #[arg(long)]
    pub params: Option<PathBuf>,
    #[command(flatten)]
    pub units: UnitArgs,
}

/// Runs `hevesim batch`.
pub fn run(args: Args, global: Global) -> Result<()> {
    let Args {
        runs,
        jobs,
        out,
        params,
        units,
    } = args;
    let mut list = master::studies::batch::read(&runs)?;
    for r in &list {
        if let Some(w) = master::run::unverified_step(r.step) {
            eprintln!("warning: run \"{}\": {w}", r.name);
        }
    }
    let base =
        master::truck::params::file_overrides(params.as_deref()).map_err(anyhow::Error::msg)?;
    for r in &mut list {
        r.set.splice(0..0, truck::applicable(&base, r.truck));
    }
    let trucks: Vec<Truck> = list.iter().map(|r| r.truck).collect();
    let done = master::studies::batch::run(&list, &units.dir(&trucks)?, &out, jobs)?;
    let names: Vec<&str> = list.iter().map(|r| r.name.as_str()).collect();
    print_batch(&names, &done);
    println!("{} runs; summaries in {}", done.len(), out.display());
    let labelled = names.iter().copied().zip(&done);
    Ok(checks::verdict(global.strict, labelled)?)
}

/// `hevesim batch`'s results as a table, one row per run.
fn print_batch(names: &[&str], runs: &[Summary]) {
    println!(
        "{:<20} {:<13} {:<12} {:<14} {:>8} {:>10} {:>9} {:>8}",
        "run", "truck", "strategy", "cycle", "MPG", "fuel [kg]", "SOC end", "checks"
    );
    for (name, s) in names.iter().zip(runs) {
        let cycle = Path::new(&s.cycle)
            .file_name()
            .map_or(s.cycle.clone(), |f| f.to_string_lossy().into_owned());
        let soc = if s.soc_end.is_finite() {
            format!("{:.4}", s.soc_end)
        } else {
            "—".into()
        };
        println!(
            "{:<20} {:<13} {:<12} {:<14} {:>8.2} {:>10.4} {:>9} {:>8}",
            name,
            s.truck.name(),
            s.strategy.name(),
            cycle,
            s.reported_mpg(),
            s.reported_fuel_kg(),
            soc,
            if s.trusted { "pass" } else { "FAIL" }
        );
    }
}
