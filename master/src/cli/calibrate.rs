//! `hevesim calibrate`: fit free parameters to targets measured on the conventional truck (argmin:
//! Brent's root finder for one parameter and one target, Nelder-Mead otherwise); writes a parameter
//! file that fuds, table1, batch and sensitivity take with --params.

use super::args::FmuDirArg;
use super::print;
use anyhow::Result;
use master::run::DEFAULT_STEP;
use std::path::PathBuf;

/// Fit free parameters to targets measured on the conventional truck (argmin: Brent's root
/// finder for one parameter and one target, Nelder-Mead otherwise); writes a parameter file
/// that fuds, table1, batch and sensitivity take with --params.
#[derive(clap::Args)]
pub struct Args {
    /// truck.cycle.metric=value (repeatable): conventional.fuds.mpg=10.39; metrics mpg,
    /// launch_time; the conventional truck only.
    #[arg(long = "target", required = true)]
    pub targets: Vec<String>,
    /// component.parameter, or component.parameter=low:high (repeatable); default range:
    /// half to twice its value.
    #[arg(long = "free", required = true)]
    pub free: Vec<String>,
    /// A parameter file to start from (kept in the output).
    #[arg(long)]
    pub params: Option<PathBuf>,
    #[arg(long, default_value = "calibration.json")]
    pub output: PathBuf,
    /// Communication step [s].
    #[arg(long, default_value_t = DEFAULT_STEP, value_parser = super::args::step_seconds)]
    pub step: f64,
    #[command(flatten)]
    pub fmu_dir: FmuDirArg,
}

/// Runs `hevesim calibrate`.
pub fn run(args: Args) -> Result<()> {
    let Args {
        targets,
        free,
        params,
        output,
        step,
        fmu_dir,
    } = args;
    let dir = fmu_dir.dir()?;
    let targets = targets
        .iter()
        .map(|t| master::studies::calibrate::Target::parse(t))
        .collect::<Result<Vec<_>>>()?;
    let base =
        master::truck::params::file_overrides(params.as_deref()).map_err(anyhow::Error::msg)?;
    let free = free
        .iter()
        .map(|f| master::studies::calibrate::Free::parse(f, &base, &dir))
        .collect::<Result<Vec<_>>>()?;
    let bar =
        print::spinner("calibrating: runs of the conventional truck until the targets are met");
    let c = master::studies::calibrate::calibrate(&dir, step, &base, &free, &targets);
    bar.finish_and_clear();
    let c = c?;
    master::studies::calibrate::write(&c, params.as_deref(), &output)?;
    print_calibration(&c);
    println!("parameter file: {}", output.display());
    Ok(())
}

/// What a calibration fitted and how close it came.
fn print_calibration(c: &master::studies::calibrate::Calibration) {
    println!("calibration ({}, {} runs)", c.method, c.evaluations.len());
    for (name, value) in &c.fitted {
        println!("  {name} = {value:.6}");
    }
    for t in &c.targets {
        println!(
            "  {}: {:.4} (target {}, {:+.3} %)",
            t.name,
            c.achieved[&t.name],
            t.value,
            100.0 * c.relative_errors[&t.name]
        );
    }
}
