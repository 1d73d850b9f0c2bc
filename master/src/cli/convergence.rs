//! `hevesim convergence`: fuel of the FUDS run as the communication step halves.

use super::args::FmuDirArg;
use super::print::spec;
use anyhow::Result;
use master::run;
use master::truck::{Strategy, Truck};
use std::path::Path;

/// Fuel of the FUDS run as the communication step halves.
#[derive(clap::Args)]
pub struct Args {
    #[arg(long, value_enum, default_value = "hybrid")]
    pub truck: Truck,
    /// Steps to try [s], comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.04,0.02,0.01,0.005,0.0025"
    )]
    pub steps: Vec<f64>,
    #[command(flatten)]
    pub fmu_dir: FmuDirArg,
}

/// Runs `hevesim convergence`.
pub fn run(args: Args) -> Result<()> {
    let Args {
        truck,
        steps,
        fmu_dir,
    } = args;
    convergence(&fmu_dir.dir()?, truck, &steps)
}

fn convergence(dir: &Path, truck: Truck, steps: &[f64]) -> Result<()> {
    let strategy = if truck == Truck::Hybrid {
        Strategy::RuleBased
    } else {
        Strategy::Conventional
    };
    println!("| step [ms] | fuel [kg] | change vs previous | MPG | SOC end | audit residual | wall [s] |");
    println!("|---|---|---|---|---|---|---|");
    let mut previous: Option<f64> = None;
    for &h in steps {
        let s = run::run(&spec(dir, truck, strategy, "udds", h, None))?;
        let change = previous.map_or("—".into(), |p| {
            format!("{:+.3} %", 100.0 * (s.fuel_kg / p - 1.0))
        });
        let soc = if s.soc_end.is_finite() {
            format!("{:.4}", s.soc_end)
        } else {
            "—".into()
        };
        println!(
            "| {} | {:.4} | {change} | {:.2} | {soc} | {} | {:.2} |",
            h * 1e3,
            s.fuel_kg,
            s.mpg,
            s.audit.residual_percent(3),
            s.wall_seconds
        );
        previous = Some(s.fuel_kg);
    }
    Ok(())
}
