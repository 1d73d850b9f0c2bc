//! `hevesim learn`: fit the controller's learned rules (strategy learned) to the DP's optimal
//! decisions over the given cycles; writes a parameter file that fuds, table1, batch and sweeps
//! take with --params (and prints how well the rules reproduce the DP).

use super::args::UnitArgs;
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
    /// Override a parameter of the truck the DP plans and the rules are fitted for:
    /// component.parameter=value (repeatable; wins over --params).
    #[arg(long = "set")]
    pub overrides: Vec<String>,
    /// A parameter file (what `hevesim calibrate` writes).
    #[arg(long)]
    pub params: Option<PathBuf>,
    #[command(flatten)]
    pub units: UnitArgs,
}

/// Runs `hevesim learn`.
pub fn run(args: Args) -> Result<()> {
    let Args {
        cycles,
        output,
        overrides,
        params,
        units,
    } = args;
    let dir = units.dir(&[master::truck::Truck::Hybrid])?;
    let file =
        master::truck::params::file_overrides(params.as_deref()).map_err(anyhow::Error::msg)?;
    let overrides: Vec<String> = master::truck::applicable(&file, master::truck::Truck::Hybrid)
        .into_iter()
        .chain(overrides)
        .collect();
    let bar =
        print::spinner("solving the DP over each cycle and fitting the rules to its decisions");
    let fit = master::optimal::learned::learn(&dir, &cycles, &overrides);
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
