//! `hevesim bench`: benchmarks side by side (master vs in process vs fmpy, FMI call cost, DP,
//! growth, parallel runs), written as Markdown.

use anyhow::Result;
use master::truck;
use std::path::PathBuf;

/// Benchmarks side by side (master vs in process vs fmpy, FMI call cost, DP, growth,
/// parallel runs), written as Markdown.
#[derive(clap::Args)]
pub struct Args {
    /// Runs per figure.
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Runs of the (slow) fmpy script; 0 skips it.
    #[arg(long, default_value_t = 3)]
    pub fmpy_runs: usize,
    /// Python with fmpy (tests/run makes .venv).
    #[arg(long, default_value = ".venv/bin/python")]
    pub python: PathBuf,
    #[arg(long, default_value = "BENCHMARKS.md")]
    pub output: PathBuf,
    /// Folder with the six truck FMUs; default: $HEVESIM_FMU_DIR, else target/fmu.
    #[arg(long)]
    pub fmu_dir: Option<PathBuf>,
}

/// Runs `hevesim bench`.
pub fn run(args: Args) -> Result<()> {
    let Args {
        runs,
        fmpy_runs,
        python,
        output,
        fmu_dir,
    } = args;
    crate::bench::bench(
        &truck::fmu_dir(fmu_dir.as_deref())?,
        runs,
        fmpy_runs,
        &python,
        &output,
    )
}
