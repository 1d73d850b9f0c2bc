//! `hevesim`: run FMI 2.0 co-simulation systems, and the paper's trucks.

mod batch;
mod bench;
mod figures;
mod report;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use cosim::run::SystemFile;
use cosim::simulate::{Recorder, RunError, Simulation};
use master::truck::{self, RunSpec, Strategy, Truck};
use std::path::{Path, PathBuf};

use master::truck::DEFAULT_STEP;

#[derive(Parser)]
#[command(
    name = "hevesim",
    version,
    about = "FMI 2.0 co-simulation of the HE-VESIM hybrid truck (and of any CS FMUs)"
)]
struct Cli {
    /// Pass FMU log messages through (RUST_LOG=fmu=info shows them).
    #[arg(long, global = true)]
    fmu_logging: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run any system given as an SSP 1.0 .ssd file or .ssp archive.
    Run {
        /// The .ssd or .ssp file.
        system: PathBuf,
        #[arg(long, default_value_t = 0.0)]
        start: f64,
        /// Stop time [s]; default: the SSD's DefaultExperiment.
        #[arg(long)]
        stop: Option<f64>,
        /// Communication step [s].
        #[arg(long, default_value_t = DEFAULT_STEP)]
        step: f64,
        /// Results CSV.
        #[arg(long, default_value = "results.csv")]
        output: PathBuf,
        /// Output interval [s].
        #[arg(long, default_value_t = 0.1)]
        interval: f64,
        /// Variables to record, as component.variable, comma-separated; default: every connected output.
        #[arg(long, value_delimiter = ',')]
        vars: Vec<String>,
    },
    /// Run a truck over the FUDS (or another cycle).
    Fuds {
        #[command(flatten)]
        the: TruckArgs,
        #[arg(long, default_value_t = DEFAULT_STEP)]
        step: f64,
        /// Results CSV (every 0.1 s).
        #[arg(long)]
        output: Option<PathBuf>,
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
        /// Override a parameter: component.parameter=value (repeatable).
        #[arg(long = "set")]
        overrides: Vec<String>,
        /// Also write the summary as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Run the six models in this process instead of through their FMUs (same code, no FMI
        /// boundary; their data files still come from the FMUs).
        #[arg(long)]
        in_process: bool,
    },
    /// The 0-60 and 30-50 mph launches, conventional vs hybrid.
    Accel {
        #[arg(long, default_value_t = DEFAULT_STEP)]
        step: f64,
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// The paper's Table 1: conventional and rule-based hybrid over FUDS, beside the paper.
    Table1 {
        #[arg(long, default_value_t = DEFAULT_STEP)]
        step: f64,
        /// Folder for the JSON summary and the results CSVs.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// Fuel of the FUDS run as the communication step halves.
    Convergence {
        #[arg(long, value_enum, default_value = "hybrid")]
        truck: Truck,
        /// Steps to try [s], comma-separated.
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "0.04,0.02,0.01,0.005,0.0025"
        )]
        steps: Vec<f64>,
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// Dynamic-programming power management over FUDS on the simplified hybrid model.
    Dp {
        #[arg(long, default_value_t = 1001)]
        soc_points: usize,
        #[arg(long, default_value_t = 41)]
        torque_levels: usize,
        #[arg(long, default_value_t = 0.6)]
        soc0: f64,
        /// Write the policy table (for `hevesim fuds --strategy dp --set controller.dp_policy_file=…`).
        #[arg(long)]
        policy: Option<PathBuf>,
        /// Write the planned trajectory (one row per 1 s stage) as CSV.
        #[arg(long)]
        trajectory: Option<PathBuf>,
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// Independent truck runs from a JSON list, in parallel; a summary per run and batch.json.
    Batch {
        /// JSON list of runs: {"name", "truck", optional "strategy", "cycle", "soc0", "step", "set"}.
        runs: PathBuf,
        /// Threads; 0 = one per core.
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        #[arg(long, default_value = "batch")]
        out: PathBuf,
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// Benchmarks side by side (master vs in process vs fmpy, FMI call cost, DP, growth,
    /// parallel runs), written as Markdown.
    Bench {
        /// Runs per figure.
        #[arg(long, default_value_t = 5)]
        runs: usize,
        /// Runs of the (slow) fmpy script; 0 skips it.
        #[arg(long, default_value_t = 3)]
        fmpy_runs: usize,
        /// Python with fmpy (tests/run makes .venv).
        #[arg(long, default_value = ".venv/bin/python")]
        python: PathBuf,
        #[arg(long, default_value = "BENCHMARKS.md")]
        output: PathBuf,
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// The paper's figures (PNG and SVG) and report.md from the Table 1 results in --out, and
    /// fresh 0-60 mph launches.
    Report {
        #[arg(long, default_value_t = DEFAULT_STEP)]
        step: f64,
        /// The folder `hevesim table1` wrote; figures go to its figures/ subfolder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// Write a self-contained .ssp (SystemStructure.ssd + the FMUs) of a truck.
    PackSsp {
        #[command(flatten)]
        the: TruckArgs,
        /// The .ssp to write.
        output: PathBuf,
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
}

/// Which truck, strategy, cycle and initial SOC: the arguments `fuds` and `pack-ssp` share.
#[derive(clap::Args)]
struct TruckArgs {
    #[arg(long, value_enum)]
    truck: Truck,
    /// Power management; default: conventional for the conventional truck, rule-based for the hybrid.
    #[arg(long, value_enum)]
    strategy: Option<Strategy>,
    #[arg(long, default_value = "udds")]
    cycle: String,
    /// Initial battery SOC (hybrid).
    #[arg(long, default_value_t = 0.6)]
    soc0: f64,
}

impl TruckArgs {
    /// The strategy asked for, else the paper's for this truck.
    fn strategy(&self) -> Strategy {
        default_strategy(self.truck, self.strategy)
    }
}

fn default_strategy(truck: Truck, strategy: Option<Strategy>) -> Strategy {
    strategy.unwrap_or(truck.paper_strategy())
}

fn main() {
    // Output piped into `head` and closed early ends the program quietly, as other command-line
    // tools do, instead of a panic in println!. SAFETY: restoring a default signal disposition
    // before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    if let Err(e) = cosim::interrupt::install() {
        log::warn!("runs cannot be stopped cleanly by a signal: {e}");
    }
    if let Err(e) = run(Cli::parse()) {
        // Our error messages already quote their causes; print each cause only once.
        let mut shown = String::new();
        for cause in e.chain().map(|c| c.to_string()) {
            if !shown.contains(&cause) {
                shown = if shown.is_empty() {
                    cause
                } else {
                    format!("{shown}: {cause}")
                };
            }
        }
        eprintln!("error: {shown}");
        // A run stopped by a signal exits as the shell reports a process the signal killed.
        let signal = e
            .chain()
            .find_map(|c| c.downcast_ref::<RunError>().and_then(RunError::signal));
        std::process::exit(signal.map_or(1, |s| 128 + s));
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            system,
            start,
            stop,
            step,
            output,
            interval,
            vars,
        } => run_system(
            &system,
            start,
            stop,
            step,
            &output,
            interval,
            vars,
            cli.fmu_logging,
        ),
        Command::Fuds {
            the,
            step,
            output,
            fmu_dir,
            overrides,
            json,
            in_process,
        } => {
            let spec = RunSpec {
                truck: the.truck,
                strategy: the.strategy(),
                cycle: the.cycle,
                soc_initial: the.soc0,
                step,
                fmu_dir: truck::fmu_dir(fmu_dir.as_deref())?,
                output: output.map(|p| (p, 0.1)),
                progress: true,
                overrides,
                in_process,
            };
            let s = truck::run(&spec)?;
            report::print_run(&s);
            if let Some(path) = json {
                cosim::output::write_atomically(
                    &path,
                    serde_json::to_string_pretty(&s)?.as_bytes(),
                )?;
            }
            Ok(())
        }
        Command::Dp {
            soc_points,
            torque_levels,
            soc0,
            policy,
            trajectory,
            fmu_dir,
        } => {
            let dir = truck::fmu_dir(fmu_dir.as_deref())?;
            let r = report::dp(
                &dir,
                soc0,
                soc_points,
                torque_levels,
                policy.as_deref(),
                trajectory.as_deref(),
            )?;
            println!("{}", serde_json::to_string_pretty(&r)?);
            Ok(())
        }
        Command::Batch {
            runs,
            jobs,
            out,
            fmu_dir,
        } => {
            let list = batch::read(&runs)?;
            let done = batch::run(&list, &truck::fmu_dir(fmu_dir.as_deref())?, &out, jobs)?;
            println!("{} runs; summaries in {}", done.len(), out.display());
            Ok(())
        }
        Command::Bench {
            runs,
            fmpy_runs,
            python,
            output,
            fmu_dir,
        } => bench::bench(
            &truck::fmu_dir(fmu_dir.as_deref())?,
            runs,
            fmpy_runs,
            &python,
            &output,
        ),
        Command::Report { step, out, fmu_dir } => {
            let files = figures::report(&truck::fmu_dir(fmu_dir.as_deref())?, &out, step)?;
            println!(
                "{} figures and {}",
                files.len(),
                out.join("report.md").display()
            );
            Ok(())
        }
        Command::Accel { step, fmu_dir } => {
            report::accel(&truck::fmu_dir(fmu_dir.as_deref())?, step)
        }
        Command::Table1 { step, out, fmu_dir } => {
            report::table1(&truck::fmu_dir(fmu_dir.as_deref())?, step, &out)
        }
        Command::Convergence {
            truck,
            steps,
            fmu_dir,
        } => report::convergence(&truck::fmu_dir(fmu_dir.as_deref())?, truck, &steps),
        Command::PackSsp {
            the,
            output,
            fmu_dir,
        } => {
            let dir = truck::fmu_dir(fmu_dir.as_deref())?;
            let ssd = truck::system(the.truck, the.strategy(), &the.cycle, the.soc0);
            ssd.write_ssp(&output, |c| dir.join(&c.source))
                .with_context(|| format!("writing {}", output.display()))?;
            println!("{}", output.display());
            Ok(())
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn run_system(
    path: &Path,
    start: f64,
    stop: Option<f64>,
    step: f64,
    output: &Path,
    interval: f64,
    vars: Vec<String>,
    logging: bool,
) -> Result<()> {
    let file = SystemFile::open(path)?;
    let stop = stop
        .or(file.ssd.default_experiment.map(|(_, s)| s))
        .context("no --stop given and the SSD has no DefaultExperiment stopTime")?;
    let vars = if vars.is_empty() {
        file.connected_outputs()
    } else {
        vars
    };
    let mut sim = Simulation::new(file.build(logging)?, start, step)?;
    let mut recorder = Recorder::create(output, &mut sim, &vars)?;
    let steps = cosim::run::run(&mut sim, stop, interval, &mut recorder)?;
    println!(
        "{} steps to t = {} s; results in {}",
        steps,
        sim.time,
        output.display()
    );
    Ok(())
}
