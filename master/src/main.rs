//! `hevesim`: run FMI 2.0 co-simulation systems, and the paper's trucks.

mod batch;
mod bench;
mod bench_models;
mod calibrate;
mod figures;
mod report;
mod sensitivity;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use cosim::run::SystemFile;
use cosim::simulate::{Recorder, RunError, Simulation};
use master::truck::{self, RunSpec, Strategy, Truck};
use master::{charge_balance, checks, sweep};
use std::path::{Path, PathBuf};

use master::truck::DEFAULT_STEP;

/// The study `hevesim sweep --example` prints.
const EXAMPLE_STUDY: &str = include_str!("../../docs/studies/sizing.toml");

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
    /// Exit with status 2 when a result fails its own checks (energy audit beyond 0.5 % of the
    /// fuel energy, speed tracking beyond 2 mph where full pedal sufficed, or a charge balance
    /// that could not bracket zero); without it they are warnings on stderr.
    #[arg(long, global = true)]
    strict: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run any system given as an SSP 1.0 .ssd file or .ssp archive.
    Run {
        /// The .ssd or .ssp file, or a single .fmu.
        system: PathBuf,
        #[arg(long, default_value_t = 0.0)]
        start: f64,
        /// Stop time [s]; default: the system's DefaultExperiment, else the FMUs' (the earliest).
        #[arg(long)]
        stop: Option<f64>,
        /// Communication step [s]; default: the system's DefaultExperiment, else the FMUs' (the
        /// smallest), else 0.01 s.
        #[arg(long)]
        step: Option<f64>,
        /// Results CSV.
        #[arg(long, default_value = "results.csv")]
        output: PathBuf,
        /// Output interval [s].
        #[arg(long, default_value_t = 0.1)]
        interval: f64,
        /// Variables to record, as component.variable, comma-separated; default: every connected output.
        #[arg(long, value_delimiter = ',')]
        vars: Vec<String>,
        /// Create the folder of --output if it is missing (else refused).
        #[arg(long)]
        mkdir: bool,
        /// Override a parameter: component.parameter=value (repeatable).
        #[arg(long = "set")]
        overrides: Vec<String>,
    },
    /// Whether FMUs work on this machine: each loaded with its binary for this platform and put
    /// through every call an importer makes (instantiate, set up, initialize, get every
    /// variable and set back each one the standard allows, steps, reset, terminate, free).
    Check {
        /// The .fmu files.
        #[arg(required = true)]
        fmus: Vec<PathBuf>,
        /// Communication steps before the reset.
        #[arg(long, default_value_t = 100)]
        steps: usize,
        /// Communication step [s].
        #[arg(long, default_value_t = 0.01)]
        step: f64,
    },
    /// Run a truck over the FUDS (or another cycle).
    Fuds {
        #[command(flatten)]
        the: TruckArgs,
        /// Communication step [s].
        #[arg(long, default_value_t = DEFAULT_STEP)]
        step: f64,
        /// Results CSV (every 0.1 s).
        #[arg(long)]
        output: Option<PathBuf>,
        /// Variables the results CSV records, as component.variable, comma-separated; default:
        /// speeds, pedals, gears, engine, driveline, motor and battery essentials.
        #[arg(long, value_delimiter = ',')]
        vars: Vec<String>,
        #[command(flatten)]
        units: UnitArgs,
        /// Also write the summary as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Run the six models in this process instead of through their FMUs (same code, no FMI
        /// boundary; their data files still come from the FMUs).
        #[arg(long)]
        in_process: bool,
        /// Report the single run from --soc0. Default for the hybrid: charge-balanced per SAE
        /// J2711 (fuel regressed on net battery energy over runs from several start SOCs).
        #[arg(long)]
        raw: bool,
        /// Create the folders of --output and --json if they are missing (else refused).
        #[arg(long)]
        mkdir: bool,
    },
    /// The 0-60 and 30-50 mph launches, conventional vs hybrid.
    Accel {
        /// Communication step [s].
        #[arg(long, default_value_t = DEFAULT_STEP)]
        step: f64,
        #[command(flatten)]
        units: UnitArgs,
    },
    /// The paper's Table 1: the conventional truck, the rule-based and the DP hybrids over FUDS,
    /// charge-balanced, for the public-data model and the model calibrated on the conventional
    /// truck, beside the paper.
    Table1 {
        /// Communication step [s].
        #[arg(long, default_value_t = DEFAULT_STEP)]
        step: f64,
        /// The calibrated column's parameter file; default: the calibration shipped in
        /// data/calibration.json (`hevesim calibrate` makes one).
        #[arg(long)]
        params: Option<PathBuf>,
        /// Folder for the JSON summary and the results CSVs.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        #[command(flatten)]
        units: UnitArgs,
    },
    /// How much each number the paper does not give moves Table 1: every such parameter at the
    /// low and high end of its range, one at a time, on every core; writes sensitivity.json,
    /// report.md and a tornado figure (PNG, SVG).
    Sensitivity {
        /// Communication step [s].
        #[arg(long, default_value_t = DEFAULT_STEP)]
        step: f64,
        /// Study only these parameters (comma-separated); default: all (see --list).
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
        /// List the studied parameters with their ranges and why, then exit.
        #[arg(long)]
        list: bool,
        /// A parameter file every point starts from (e.g. a calibration).
        #[arg(long)]
        params: Option<PathBuf>,
        #[arg(long, default_value = "sensitivity")]
        out: PathBuf,
        /// Threads; 0 = one per core.
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        /// Folder with the six truck FMUs; default: $HEVESIM_FMU_DIR, else target/fmu.
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// Fit free parameters to targets measured on the conventional truck (argmin: Brent's root
    /// finder for one parameter and one target, Nelder-Mead otherwise); writes a parameter file
    /// that fuds, table1, batch and sensitivity take with --params.
    Calibrate {
        /// truck.cycle.metric=value (repeatable): conventional.fuds.mpg=10.39; metrics mpg,
        /// launch_time; the conventional truck only.
        #[arg(long = "target", required = true)]
        targets: Vec<String>,
        /// component.parameter, or component.parameter=low:high (repeatable); default range:
        /// half to twice its value.
        #[arg(long = "free", required = true)]
        free: Vec<String>,
        /// A parameter file to start from (kept in the output).
        #[arg(long)]
        params: Option<PathBuf>,
        #[arg(long, default_value = "calibration.json")]
        output: PathBuf,
        /// Communication step [s].
        #[arg(long, default_value_t = DEFAULT_STEP)]
        step: f64,
        /// Folder with the six truck FMUs; default: $HEVESIM_FMU_DIR, else target/fmu.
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
        /// Folder with the six truck FMUs; default: $HEVESIM_FMU_DIR, else target/fmu.
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// Dynamic-programming power management over a cycle (FUDS unless --cycle) on the
    /// simplified hybrid model.
    Dp {
        /// Drive cycle: a built-in or a CSV file, as for `fuds`; its grade is the stages' load.
        #[arg(long, default_value = "udds")]
        cycle: String,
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
        /// Also write the result as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Folder with the six truck FMUs; default: $HEVESIM_FMU_DIR, else target/fmu.
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// Independent truck runs from a JSON list, in parallel; a summary per run and batch.json.
    Batch {
        /// JSON list of runs: {"name", "truck", optional "strategy", "cycle", "soc0", "step", "set", "raw"}.
        runs: PathBuf,
        /// Threads; 0 = one per core.
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        #[arg(long, default_value = "batch")]
        out: PathBuf,
        /// A parameter file applied to every run (before each run's own "set").
        #[arg(long)]
        params: Option<PathBuf>,
        #[command(flatten)]
        units: UnitArgs,
    },
    /// A design study from a TOML file: a full-factorial or Latin-hypercube design over named
    /// parameters, every design over the study's cycles under its strategies (charge-balanced,
    /// the DP solved per design and cycle) and its 0-60 mph launch, on every core; writes
    /// results.csv and .json, pareto.png/.svg and report.md to --out. An interrupted sweep
    /// resumes: each task's result is kept in <out>/points/ under a key made of its inputs.
    Sweep {
        /// The study (.toml, or .json); `hevesim sweep --example` prints one to start from.
        #[arg(required_unless_present = "example")]
        study: Option<PathBuf>,
        #[arg(long, default_value = "sweep")]
        out: PathBuf,
        /// Threads; 0 = one per core.
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        /// List the designs and how many tasks are stored already, run nothing.
        #[arg(long)]
        dry_run: bool,
        /// Print an example study (docs/studies/sizing.toml) and exit.
        #[arg(long)]
        example: bool,
        #[command(flatten)]
        units: UnitArgs,
    },
    /// Fit the controller's learned rules (strategy learned) to the DP's optimal decisions over
    /// the given cycles; writes a parameter file that fuds, table1, batch and sweeps take with
    /// --params (and prints how well the rules reproduce the DP).
    Learn {
        /// Cycles whose DP plans are fitted, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "udds,hwfet")]
        cycles: Vec<String>,
        #[arg(long, default_value = "learned.json")]
        output: PathBuf,
        /// Folder with the six truck FMUs; default: $HEVESIM_FMU_DIR, else target/fmu.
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
        /// Folder with the six truck FMUs; default: $HEVESIM_FMU_DIR, else target/fmu.
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// The paper's figures (PNG and SVG) and report.md from the Table 1 results in --out, and
    /// fresh 0-60 mph launches.
    Report {
        /// Communication step [s].
        #[arg(long, default_value_t = DEFAULT_STEP)]
        step: f64,
        /// The folder `hevesim table1` wrote; figures go to its figures/ subfolder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Folder with the six truck FMUs; default: $HEVESIM_FMU_DIR, else target/fmu.
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// Every parameter of a truck: value, unit, range, description, and what it follows
    /// (`--set component.parameter=value` takes these names).
    Params {
        /// The truck whose values are shown.
        #[arg(long, value_enum, default_value = "hybrid")]
        truck: Truck,
        /// Only this component (engine, driveline, vehicle, motor, battery, controller).
        component: Option<String>,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        units: UnitArgs,
    },
    /// What the truck needs of each component's unit: every input it drives, output it reads
    /// (connections, the summary, the energy audit) and parameter it sets or copies, with type,
    /// unit and what happens to a unit that lacks it. `--fmu COMPONENT=FILE` is held to this.
    Contract {
        /// Only this component (controller, engine, driveline, motor, battery, vehicle).
        component: Option<String>,
        /// Print JSON (the machine-readable contract, docs/contract.json).
        #[arg(long, conflicts_with = "markdown")]
        json: bool,
        /// Print the Markdown tables of docs/interface.md.
        #[arg(long)]
        markdown: bool,
    },
    /// Write a self-contained .ssp (SystemStructure.ssd + the FMUs) of a truck.
    PackSsp {
        #[command(flatten)]
        the: TruckArgs,
        /// The .ssp to write.
        output: PathBuf,
        #[command(flatten)]
        units: UnitArgs,
    },
}

/// Where the truck's units come from: the built-in six, any of them swapped for an FMU.
#[derive(clap::Args)]
struct UnitArgs {
    /// Folder with the six truck FMUs; default: $HEVESIM_FMU_DIR, else the FMUs this hevesim
    /// carries, else target/fmu.
    #[arg(long)]
    fmu_dir: Option<PathBuf>,
    /// Swap a component's unit for another FMU: COMPONENT=FILE (repeatable; controller,
    /// engine, driveline, motor, battery or vehicle), held to the truck's contract before
    /// anything runs (`hevesim contract` lists it).
    #[arg(long = "fmu", value_name = "COMPONENT=FILE")]
    fmu: Vec<String>,
}

impl UnitArgs {
    /// The folder of the units, for runs of `trucks`: the FMU folder, or the swapped set
    /// staged over it; the contract's warnings are printed.
    fn dir(&self, trucks: &[Truck]) -> Result<PathBuf> {
        let base = truck::fmu_dir(self.fmu_dir.as_deref())?;
        let staged = master::swap::stage(&base, &self.fmu, trucks).map_err(anyhow::Error::msg)?;
        for w in &staged.warnings {
            eprintln!("warning: {w}");
        }
        Ok(staged.dir)
    }
}

/// Which truck, strategy, cycle and initial SOC: the arguments `fuds` and `pack-ssp` share.
#[derive(clap::Args)]
struct TruckArgs {
    #[arg(long, value_enum)]
    truck: Truck,
    /// Power management; default: conventional for the conventional truck, rule-based for the hybrid.
    #[arg(long, value_enum)]
    strategy: Option<Strategy>,
    /// Drive cycle: a built-in (udds = fuds, udds_hdv, hwfet, long_haul, accel_0_60, accel_30_50)
    /// or a CSV file with a time_s column, speed_m_s or speed_mph, and optionally the road as
    /// grade (rise over run), grade_percent, grade_rad or elevation_m.
    #[arg(long, default_value = "udds")]
    cycle: String,
    /// Initial battery SOC (hybrid) [1].
    #[arg(long, default_value_t = 0.6)]
    soc0: f64,
    /// Override a parameter: component.parameter=value (repeatable; wins over --params).
    /// `hevesim params` lists every parameter with its unit, default and range.
    #[arg(long = "set")]
    overrides: Vec<String>,
    /// A parameter file (what `hevesim calibrate` writes).
    #[arg(long)]
    params: Option<PathBuf>,
}

impl TruckArgs {
    /// The strategy asked for, else the paper's for this truck.
    fn strategy(&self) -> Strategy {
        default_strategy(self.truck, self.strategy)
    }

    /// The parameter file's overrides that apply to this truck, then the `--set` ones.
    fn overrides(&self) -> Result<Vec<String>> {
        let file =
            master::params::file_overrides(self.params.as_deref()).map_err(anyhow::Error::msg)?;
        Ok(truck::applicable(&file, self.truck)
            .into_iter()
            .chain(self.overrides.iter().cloned())
            .collect())
    }
}

fn default_strategy(truck: Truck, strategy: Option<Strategy>) -> Strategy {
    strategy.unwrap_or(truck.paper_strategy())
}

fn main() {
    // Output piped into `head` and closed early ends the program quietly, as other command-line
    // tools do, instead of a panic in println!. SAFETY: restoring a default signal disposition
    // before any thread exists.
    #[cfg(unix)]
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
        let untrusted = e.chain().any(|c| c.is::<checks::Untrusted>());
        std::process::exit(signal.map_or(if untrusted { 2 } else { 1 }, |s| 128 + s));
    }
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
            mkdir,
            overrides,
        } => {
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
                cli.fmu_logging,
            )
        }
        Command::Check { fmus, steps, step } => check_fmus(&fmus, steps, step),
        Command::Fuds {
            the,
            step,
            output,
            units,
            json,
            in_process,
            raw,
            mkdir,
            vars,
        } => {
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
            };
            let s = charge_balance::reported(&spec, raw)?;
            report::print_run(&s);
            if let Some(path) = json {
                cosim::output::write_atomically(
                    &path,
                    serde_json::to_string_pretty(&s)?.as_bytes(),
                )?;
            }
            let label = format!("{:?} truck over {}", spec.truck, s.cycle);
            Ok(checks::verdict(cli.strict, [(label.as_str(), &s)])?)
        }
        Command::Dp {
            cycle,
            soc_points,
            torque_levels,
            soc0,
            policy,
            trajectory,
            json,
            fmu_dir,
        } => {
            let dir = truck::fmu_dir(fmu_dir.as_deref())?;
            let r = report::dp(
                &dir,
                &cycle,
                soc0,
                soc_points,
                torque_levels,
                policy.as_deref(),
                trajectory.as_deref(),
            )?;
            report::print_dp(&r, &cycle);
            if let Some(path) = json {
                cosim::output::write_atomically(
                    &path,
                    serde_json::to_string_pretty(&r)?.as_bytes(),
                )?;
            }
            Ok(())
        }
        Command::Batch {
            runs,
            jobs,
            out,
            params,
            units,
        } => {
            let mut list = batch::read(&runs)?;
            let base =
                master::params::file_overrides(params.as_deref()).map_err(anyhow::Error::msg)?;
            for r in &mut list {
                r.set.splice(0..0, truck::applicable(&base, r.truck));
            }
            let trucks: Vec<Truck> = list.iter().map(|r| r.truck).collect();
            let done = batch::run(&list, &units.dir(&trucks)?, &out, jobs)?;
            let names: Vec<&str> = list.iter().map(|r| r.name.as_str()).collect();
            report::print_batch(&names, &done);
            println!("{} runs; summaries in {}", done.len(), out.display());
            let labelled = names.iter().copied().zip(&done);
            Ok(checks::verdict(cli.strict, labelled)?)
        }
        Command::Sweep {
            study,
            out,
            jobs,
            dry_run,
            example,
            units,
        } => {
            if example {
                print!("{EXAMPLE_STUDY}");
                return Ok(());
            }
            let path = study.context("give a study file")?;
            let study = sweep::Study::read(&path).map_err(anyhow::Error::msg)?;
            let dir = units.dir(&[study.truck])?;
            let plan = sweep::plan(&study, &dir)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            let stored = plan.tasks.len()
                - plan
                    .pending(&sweep::Store::open(&out).map_err(anyhow::Error::msg)?)
                    .len();
            eprintln!(
                "{} designs, {} tasks: {stored} stored in {}, {} to run",
                plan.designs.len(),
                plan.tasks.len(),
                out.join("points").display(),
                plan.tasks.len() - stored
            );
            if dry_run {
                report::print_designs(&plan);
                return Ok(());
            }
            let start = std::time::Instant::now();
            let ran = sweep::run_local(&plan, &dir, &out, jobs, true);
            // What finished is tabled even when the sweep was stopped.
            let bar = report::spinner("tabling the results, drawing the Pareto fronts");
            let collected = sweep::collect(&plan, &dir, &out, start.elapsed().as_secs_f64());
            bar.finish_and_clear();
            let collected = collected.map_err(anyhow::Error::msg)?;
            ran.map_err(anyhow::Error::msg)?;
            report::print_sweep(&collected);
            for f in &collected.files {
                println!("{}", f.display());
            }
            Ok(())
        }
        Command::Learn {
            cycles,
            output,
            fmu_dir,
        } => {
            let dir = truck::fmu_dir(fmu_dir.as_deref())?;
            let bar = report::spinner(
                "solving the DP over each cycle and fitting the rules to its decisions",
            );
            let fit = master::learned::learn(&dir, &cycles, &[]);
            bar.finish_and_clear();
            let fit = fit.map_err(anyhow::Error::msg)?;
            let parameters: std::collections::BTreeMap<String, serde_json::Value> =
                master::learned::overrides(&fit.rules)
                    .into_iter()
                    .map(|(k, v)| (k, serde_json::json!(v)))
                    .collect();
            for (k, v) in &parameters {
                println!("{k:<36} {v}");
            }
            println!(
                "{} traction stages of {}: engine on/off as the DP in {:.1} %, engine power RMS error {:.1} kW",
                fit.samples,
                cycles.join(", "),
                100.0 * fit.on_off_agreement,
                fit.power_rms_w / 1e3
            );
            let json = serde_json::json!({
                "description": format!("rules fitted to the DP's decisions over {} by `hevesim learn`; use with --strategy learned", cycles.join(", ")),
                "parameters": parameters,
                "fit": fit,
            });
            cosim::output::write_atomically(
                &output,
                serde_json::to_string_pretty(&json)?.as_bytes(),
            )?;
            println!("parameter file: {}", output.display());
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
            let bar = report::spinner("drawing the figures (and running the launches they show)");
            let files = figures::report(&truck::fmu_dir(fmu_dir.as_deref())?, &out, step);
            bar.finish_and_clear();
            let files = files?;
            println!(
                "{} figures and {}",
                files.len(),
                out.join("report.md").display()
            );
            Ok(())
        }
        Command::Accel { step, units } => {
            report::accel(&units.dir(&[Truck::Conventional, Truck::Hybrid])?, step)
        }
        Command::Table1 {
            step,
            params,
            out,
            units,
        } => {
            let calibrated = match params {
                Some(p) => master::params::ParamFile::read(&p).map_err(anyhow::Error::msg)?,
                None => master::comparison::shipped_calibration()?,
            };
            report::table1(
                &units.dir(&[Truck::Conventional, Truck::Hybrid])?,
                step,
                &out,
                cli.strict,
                &calibrated,
            )
        }
        Command::Sensitivity {
            step,
            only,
            list,
            params,
            out,
            jobs,
            fmu_dir,
        } => {
            if list {
                for u in sensitivity::UNCERTAIN {
                    println!("{:<38} {:<26} {}", u.name, u.range.to_string(), u.why);
                }
                return Ok(());
            }
            let chosen = sensitivity::select(&only)?;
            let base =
                master::params::file_overrides(params.as_deref()).map_err(anyhow::Error::msg)?;
            let dir = truck::fmu_dir(fmu_dir.as_deref())?;
            eprintln!(
                "{} parameters at two ends each: {} comparisons (conventional; rules, DP, ECMS and learned rules charge-balanced)",
                chosen.len(),
                1 + 2 * chosen.len()
            );
            let study = sensitivity::run(&dir, step, &base, &chosen, jobs)?;
            let files = sensitivity::write(&study, &out)?;
            report::print_sensitivity(&study);
            for f in files {
                println!("{}", f.display());
            }
            Ok(())
        }
        Command::Calibrate {
            targets,
            free,
            params,
            output,
            step,
            fmu_dir,
        } => {
            let dir = truck::fmu_dir(fmu_dir.as_deref())?;
            let targets = targets
                .iter()
                .map(|t| calibrate::Target::parse(t))
                .collect::<Result<Vec<_>>>()?;
            let base =
                master::params::file_overrides(params.as_deref()).map_err(anyhow::Error::msg)?;
            let free = free
                .iter()
                .map(|f| calibrate::Free::parse(f, &base, &dir))
                .collect::<Result<Vec<_>>>()?;
            let bar = report::spinner(
                "calibrating: runs of the conventional truck until the targets are met",
            );
            let c = calibrate::calibrate(&dir, step, &base, &free, &targets);
            bar.finish_and_clear();
            let c = c?;
            calibrate::write(&c, params.as_deref(), &output)?;
            report::print_calibration(&c);
            println!("parameter file: {}", output.display());
            Ok(())
        }
        Command::Convergence {
            truck,
            steps,
            fmu_dir,
        } => report::convergence(&truck::fmu_dir(fmu_dir.as_deref())?, truck, &steps),
        Command::Params {
            truck,
            component,
            json,
            units,
        } => {
            let dir = units.dir(&[truck])?;
            let list = master::catalog::parameters(truck, component.as_deref(), &dir)
                .map_err(anyhow::Error::msg)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&list)?);
            } else {
                report::print_parameters(&list);
            }
            Ok(())
        }
        Command::Contract {
            component,
            json,
            markdown,
        } => {
            let mut contract =
                master::contract::Contract::of_trucks().map_err(anyhow::Error::msg)?;
            if let Some(c) = &component {
                if !master::contract::COMPONENTS.contains(&c.as_str()) {
                    bail!(master::contract::unknown_component(c));
                }
                contract.needs.retain(|n| &n.component == c);
            }
            if json {
                println!("{}", serde_json::to_string_pretty(&contract)?);
            } else if markdown {
                print!("{}", contract.markdown());
            } else {
                report::print_contract(&contract);
            }
            Ok(())
        }
        Command::PackSsp { the, output, units } => {
            let dir = units.dir(&[the.truck])?;
            let (mut ssd, notes) = truck::assemble(
                the.truck,
                the.strategy(),
                &the.cycle,
                the.soc0,
                &the.overrides()?,
            )
            .map_err(anyhow::Error::msg)?;
            for note in notes {
                eprintln!("warning: {note}");
            }
            master::swap::fit(&mut ssd, &dir, &the.overrides()?).map_err(anyhow::Error::msg)?;
            ssd.default_experiment = Some((0.0, truck::load_cycle(&dir, &the.cycle)?.duration));
            ssd.default_step = Some(DEFAULT_STEP);
            ssd.write_ssp(&output, |c| dir.join(&c.source))
                .with_context(|| format!("writing {}", output.display()))?;
            println!("{}", output.display());
            Ok(())
        }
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
