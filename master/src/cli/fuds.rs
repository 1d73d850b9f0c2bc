//! `hevesim fuds`: run a truck over the FUDS (or another cycle).

use super::args::{TruckArgs, UnitArgs};
use super::{make_folders, print, Global};
use anyhow::Result;
use master::run::{charge_balance, checks, RunSpec, DEFAULT_STEP};
use std::path::PathBuf;

/// Run a truck over the FUDS (or another cycle).
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub the: TruckArgs,
    /// Communication step [s].
    #[arg(long, default_value_t = DEFAULT_STEP, value_parser = super::args::step_seconds)]
    pub step: f64,
    /// Results CSV (every 0.1 s).
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Variables the results CSV records, as component.variable, comma-separated; default:
    /// speeds, pedals, gears, engine, driveline, motor and battery essentials.
    #[arg(long, value_delimiter = ',')]
    pub vars: Vec<String>,
    #[command(flatten)]
    pub units: UnitArgs,
    /// Also write the summary as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Run the six models in this process instead of through their FMUs (same code, no FMI
    /// boundary; their data files still come from the FMUs).
    #[arg(long)]
    pub in_process: bool,
    /// Report the single run from --soc0. Default for the hybrid: charge-balanced per SAE
    /// J2711 (fuel regressed on net battery energy over runs from several start SOCs).
    #[arg(long)]
    pub raw: bool,
    /// Create the folders of --output and --json if they are missing (else refused).
    #[arg(long)]
    pub mkdir: bool,
}

/// Runs `hevesim fuds`.
pub fn run(args: Args, global: Global) -> Result<()> {
    let Args {
        the,
        step,
        output,
        units,
        json,
        in_process,
        raw,
        mkdir,
        vars,
    } = args;
    if mkdir {
        make_folders([output.as_deref(), json.as_deref()])?;
    }
    let spec = RunSpec {
        truck: the.truck,
        strategy: the.strategy(),
        overrides: the.overrides()?,
        cycle: the.cycle,
        soc_initial: the.soc0,
        step,
        fmu_dir: units.dir(&[the.truck])?,
        output: output.map(|p| (p, 0.1)),
        progress: true,
        in_process,
        record: vars,
        stage_log: None,
    };
    let s = charge_balance::reported(&spec, raw)?;
    print::print_run(&s);
    if let Some(path) = json {
        cosim::output::write_atomically(&path, serde_json::to_string_pretty(&s)?.as_bytes())?;
    }
    let label = format!("{:?} truck over {}", spec.truck, s.cycle);
    Ok(checks::verdict(global.strict, [(label.as_str(), &s)])?)
}
