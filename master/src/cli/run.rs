//! `hevesim run`: run any system given as an SSP 1.0 .ssd file or .ssp archive.

use super::{make_folders, Global};
use anyhow::Result;
use cosim::record::Recorder;
use cosim::run::SystemFile;
use cosim::simulate::Simulation;
use master::run::DEFAULT_STEP;
use std::path::{Path, PathBuf};

/// Run any system given as an SSP 1.0 .ssd file or .ssp archive.
#[derive(clap::Args)]
pub struct Args {
    /// The .ssd or .ssp file, or a single .fmu.
    pub system: PathBuf,
    #[arg(long, default_value_t = 0.0)]
    pub start: f64,
    /// Stop time [s]; default: the system's DefaultExperiment, else the FMUs' (the earliest).
    #[arg(long)]
    pub stop: Option<f64>,
    /// Communication step [s]; default: the system's DefaultExperiment, else the FMUs' (the
    /// smallest), else 0.01 s.
    #[arg(long)]
    pub step: Option<f64>,
    /// Results CSV.
    #[arg(long, default_value = "results.csv")]
    pub output: PathBuf,
    /// Output interval [s].
    #[arg(long, default_value_t = 0.1)]
    pub interval: f64,
    /// Variables to record, as component.variable, comma-separated; default: every connected output.
    #[arg(long, value_delimiter = ',')]
    pub vars: Vec<String>,
    /// Create the folder of --output if it is missing (else refused).
    #[arg(long)]
    pub mkdir: bool,
    /// Override a parameter: component.parameter=value (repeatable).
    #[arg(long = "set")]
    pub overrides: Vec<String>,
}

/// Runs `hevesim run`.
pub fn run(args: Args, global: Global) -> Result<()> {
    let Args {
        system,
        start,
        stop,
        step,
        output,
        interval,
        vars,
        mkdir,
        overrides,
    } = args;
    if mkdir {
        make_folders([Some(output.as_path())])?;
    }
    run_system(
        &system,
        &overrides,
        start,
        stop,
        step,
        &output,
        interval,
        vars,
        global.fmu_logging,
    )
}

#[allow(clippy::too_many_arguments)]
fn run_system(
    path: &Path,
    overrides: &[String],
    start: f64,
    stop: Option<f64>,
    step: Option<f64>,
    output: &Path,
    interval: f64,
    vars: Vec<String>,
    logging: bool,
) -> Result<()> {
    let mut file = SystemFile::open(path)?;
    file.ssd
        .set_parameters(overrides)
        .map_err(anyhow::Error::msg)?;
    let system = file.build(logging)?;
    let (default_stop, default_step) = cosim::run::default_experiment(&file.ssd, &system);
    let stop = match (stop, default_stop) {
        (Some(s), _) => s,
        (None, Some(c)) => {
            eprintln!("stop time {} s from {}", c.value, c.from);
            c.value
        }
        (None, None) => anyhow::bail!(
            "no --stop given, and neither the system nor its FMUs have a DefaultExperiment stopTime"
        ),
    };
    let step = match (step, default_step) {
        (Some(h), _) => h,
        (None, Some(c)) => {
            eprintln!("communication step {} s from {}", c.value, c.from);
            c.value
        }
        (None, None) => DEFAULT_STEP,
    };
    let vars = if vars.is_empty() {
        file.default_outputs(&system)
    } else {
        vars
    };
    if vars.is_empty() {
        eprintln!(
            "warning: the system has no outputs to record, so {} will hold only the time: name variables to record with --vars component.variable,…",
            output.display()
        );
    }
    let mut sim = Simulation::new(system, start, step)?;
    let mut recorder = Recorder::create(output, &mut sim, &vars)?;
    let finished = cosim::run::run(&mut sim, stop, interval, &mut recorder)?;
    if let Some(component) = &finished.ended_by {
        println!(
            "{component} ended the simulation at t = {} s (fmi2Terminated), before the stop time {stop} s",
            finished.time
        );
    }
    println!(
        "{} steps to t = {} s; results in {}",
        finished.steps,
        finished.time,
        output.display()
    );
    Ok(())
}
