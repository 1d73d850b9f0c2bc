//! `hevesim learn`: fit the controller's learned rules (strategy learned) to the DP's optimal
//! decisions over the given cycles; writes a parameter file that fuds, table1, batch and sweeps
//! take with --params (and prints how well the rules reproduce the DP).

use super::args::FmuDirArg;
use super::print;
use anyhow::Result;
use std::path::PathBuf;

/// Fit the controller's learned rules (strategy learned) to the DP's optimal decisions over
/// the given cycles; writes a parameter file that fuds, table1, batch and sweeps take with
/// --params (and prints how well the rules reproduce the DP).
#[derive(clap::Args)]
pub struct Args {
    /// Cycles whose DP plans are fitted, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "udds,hwfet")]
    pub cycles: Vec<String>,
    #[arg(long, default_value = "learned.json")]
    pub output: PathBuf,
    #[command(flatten)]
    pub fmu_dir: FmuDirArg,
}

/// Runs `hevesim learn`.
pub fn run(args: Args) -> Result<()> {
    let Args {
        cycles,
        output,
        fmu_dir,
    } = args;
    let dir = fmu_dir.dir()?;
    let bar =
        print::spinner("solving the DP over each cycle and fitting the rules to its decisions");
    let fit = master::optimal::learned::learn(&dir, &cycles, &[]);
    bar.finish_and_clear();
    let fit = fit.map_err(anyhow::Error::msg)?;
    let file = fit.parameter_file(&cycles);
    for (k, v) in &file.parameters {
        println!("{k:<36} {v}");
    }
    println!(
        "{} traction stages of {}: engine on/off as the DP in {:.1} %, engine power RMS error {:.1} kW",
        fit.samples,
        cycles.join(", "),
        100.0 * fit.on_off_agreement,
        fit.power_rms_w / 1e3
    );
    file.write(&output, ("fit", serde_json::to_value(&fit)?))
        .map_err(anyhow::Error::msg)?;
    println!("parameter file: {}", output.display());
    Ok(())
}
