//! `hevesim report`: the paper's figures (PNG and SVG) and report.md from the Table 1 results in
//! --out, and fresh 0-60 mph launches.

use super::args::FmuDirArg;
use super::print;
use anyhow::Result;
use master::run::DEFAULT_STEP;
use master::studies::launch::launches;
use std::path::PathBuf;

/// The paper's figures (PNG and SVG) and report.md from the Table 1 results in --out, and
/// fresh 0-60 mph launches.
#[derive(clap::Args)]
pub struct Args {
    /// Communication step [s].
    #[arg(long, default_value_t = DEFAULT_STEP, value_parser = super::args::step_seconds)]
    pub step: f64,
    /// The folder `hevesim table1` wrote; figures go to its figures/ subfolder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    #[command(flatten)]
    pub fmu_dir: FmuDirArg,
}

/// Runs `hevesim report`.
pub fn run(args: Args) -> Result<()> {
    let Args { step, out, fmu_dir } = args;
    let bar = print::spinner("drawing the figures (and running the launches they show)");
    let dir = fmu_dir.dir()?;
    let files = launches(&dir, &out, step)
        .and_then(|launches| master::report::figures::report(&dir, &out, &launches));
    bar.finish_and_clear();
    let files = files?;
    println!(
        "{} figures and {}",
        files.len(),
        out.join("report.md").display()
    );
    Ok(())
}
