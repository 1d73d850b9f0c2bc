//! `hevesim sweep`: a design study from a TOML file: a full-factorial or Latin-hypercube design
//! over named parameters, every design over the study's cycles under its strategies (charge-
//! balanced, the DP solved per design and cycle) and its 0-60 mph launch, on every core; writes
//! results.csv and .json, pareto.png/.svg and report.md to --out.

/// The study `hevesim sweep --example` prints.
const EXAMPLE_STUDY: &str = include_str!("../../../docs/studies/sizing.toml");

use super::args::UnitArgs;
use super::print;
use anyhow::{Context, Result};
use master::studies::sweep;
use std::path::PathBuf;

/// A design study from a TOML file: a full-factorial or Latin-hypercube design over named
/// parameters, every design over the study's cycles under its strategies (charge-balanced,
/// the DP solved per design and cycle) and its 0-60 mph launch, on every core; writes
/// results.csv and .json, pareto.png/.svg and report.md to --out. An interrupted sweep
/// resumes: each task's result is kept in <out>/points/ under a key made of its inputs.
#[derive(clap::Args)]
pub struct Args {
    /// The study (.toml, or .json); `hevesim sweep --example` prints one to start from.
    #[arg(required_unless_present = "example")]
    pub study: Option<PathBuf>,
    #[arg(long, default_value = "sweep")]
    pub out: PathBuf,
    /// Threads; 0 = one per core.
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// List the designs and how many tasks are stored already, run nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Print an example study (docs/studies/sizing.toml) and exit.
    #[arg(long)]
    pub example: bool,
    #[command(flatten)]
    pub units: UnitArgs,
}

/// Runs `hevesim sweep`.
pub fn run(args: Args) -> Result<()> {
    let Args {
        study,
        out,
        jobs,
        dry_run,
        example,
        units,
    } = args;
    if example {
        print!("{EXAMPLE_STUDY}");
        return Ok(());
    }
    let path = study.context("give a study file")?;
    let study = sweep::Study::read(&path).map_err(anyhow::Error::msg)?;
    if let Some(w) = master::run::unverified_step(study.step) {
        eprintln!("warning: {}: {w}", path.display());
    }
    let dir = units.dir(&[study.truck])?;
    let plan = sweep::plan(&study, &dir).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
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
        print_designs(&plan);
        return Ok(());
    }
    let start = std::time::Instant::now();
    let ran = sweep::run_local(&plan, &dir, &out, jobs, true);
    // What finished is tabled even when the sweep was stopped.
    let bar = print::spinner("tabling the results, drawing the Pareto fronts");
    let wall_seconds = start.elapsed().as_secs_f64();
    let written = sweep::collect(&plan, &dir, &out).and_then(|collected| {
        let files = master::report::sweep::write(&plan, &collected, &dir, &out, wall_seconds)?;
        Ok((collected, files))
    });
    bar.finish_and_clear();
    let (collected, files) = written.map_err(anyhow::Error::msg)?;
    ran.map_err(anyhow::Error::msg)?;
    print_sweep(&collected);
    for f in &files {
        println!("{}", f.display());
    }
    Ok(())
}

/// The designs of a sweep, one per line, as `hevesim sweep --dry-run` lists them.
fn print_designs(plan: &sweep::Plan) {
    for (i, d) in plan.designs.iter().enumerate() {
        let values: Vec<String> = d
            .values
            .iter()
            .map(|(n, x)| format!("{n}={}", master::units::number(*x)))
            .chain(d.units.iter().map(|(c, u)| format!("{c}={u}")))
            .collect();
        println!("{i:>5}  {}", values.join("  "));
    }
}

/// A finished sweep's best design per cycle and strategy, and the size of its fronts.
fn print_sweep(c: &sweep::Collected) {
    use sweep::table::Row;
    println!(
        "{:<10} {:<12} {:>7} {:>9} {:>10} {:>8} {:>8}  best design (highest trusted MPG)",
        "cycle", "strategy", "results", "untrusted", "best MPG", "front 1", "front 2"
    );
    let mut groups: Vec<(String, String)> = Vec::new();
    for r in &c.rows {
        let g = (r.cycle.clone(), r.strategy.name());
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    for (cycle, strategy) in groups {
        let rows: Vec<&Row> = c
            .rows
            .iter()
            .filter(|r| r.cycle == cycle && r.strategy.name() == strategy)
            .collect();
        let best = rows
            .iter()
            .filter(|r| r.trusted())
            .max_by(|a, b| a.mpg().unwrap_or(0.0).total_cmp(&b.mpg().unwrap_or(0.0)));
        let design = best.map_or("—".to_string(), |r| {
            r.values
                .iter()
                .map(|(n, x)| format!("{n}={}", master::units::number(*x)))
                .chain(r.units.iter().map(|(c, u)| format!("{c}={u}")))
                .collect::<Vec<_>>()
                .join(" ")
        });
        println!(
            "{:<10} {:<12} {:>7} {:>9} {:>10} {:>8} {:>8}  {design}",
            cycle,
            strategy,
            rows.len(),
            rows.iter().filter(|r| !r.trusted()).count(),
            best.and_then(|r| r.mpg())
                .map_or("—".into(), |m| format!("{m:.2}")),
            rows.iter().filter(|r| r.pareto_launch).count(),
            rows.iter().filter(|r| r.pareto_pack).count(),
        );
    }
    println!("front 1: fuel vs 0-60 mph time; front 2: fuel vs pack energy");
    if c.missing > 0 {
        println!("{} tasks have no result yet", c.missing);
    }
}
