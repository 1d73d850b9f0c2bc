//! `hevesim bench`: benchmarks side by side (master vs in process vs fmpy, FMI call cost, DP,
//! growth, parallel runs), written as Markdown.

use super::args::FmuDirArg;
use anyhow::Result;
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
    /// A built checkout of the commit a speed issue started from (its target/release/hevesim
    /// and target/fmu), measured beside this build for the "× faster" targets;
    /// `cargo xtask bench --baseline REV` builds one.
    #[arg(long)]
    pub baseline: Option<PathBuf>,
    /// Which of the DP's scale rows (time and memory against route length and SOC points) to
    /// measure.
    #[arg(long, value_enum, default_value_t = crate::bench::Scale::All)]
    pub scale: crate::bench::Scale,
    #[command(flatten)]
    pub fmu_dir: FmuDirArg,
}

/// Runs `hevesim bench`.
pub fn run(args: Args) -> Result<()> {
    let Args {
        runs,
        fmpy_runs,
        python,
        output,
        baseline,
        scale,
        fmu_dir,
    } = args;
    crate::bench::bench(
        &fmu_dir.dir()?,
        runs,
        fmpy_runs,
        &python,
        &output,
        baseline.as_deref(),
        scale,
    )
}
