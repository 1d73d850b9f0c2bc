//! `hevesim params`: every parameter of a truck: value, unit, range, description, and what it
//! follows (`--set component.parameter=value` takes these names).

use super::args::UnitArgs;
use anyhow::Result;
use master::truck::Truck;

/// Every parameter of a truck: value, unit, range, description, and what it follows
/// (`--set component.parameter=value` takes these names).
#[derive(clap::Args)]
pub struct Args {
    /// The truck whose values are shown.
    #[arg(long, value_enum, default_value = "hybrid")]
    pub truck: Truck,
    /// Only this component (engine, driveline, vehicle, motor, battery, controller).
    pub component: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub units: UnitArgs,
}

/// Runs `hevesim params`.
pub fn run(args: Args) -> Result<()> {
    let Args {
        truck,
        component,
        json,
        units,
    } = args;
    let dir = units.dir(&[truck])?;
    let list = master::truck::catalog::parameters(truck, component.as_deref(), &dir)
        .map_err(anyhow::Error::msg)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&list)?);
    } else {
        print_parameters(&list);
    }
    Ok(())
}

/// The parameter table of `hevesim params`: one block per component, one line per parameter
/// (value, unit, range, description, and what a linked parameter follows).
fn print_parameters(list: &[master::truck::catalog::Parameter]) {
    let mut component = "";
    for p in list {
        let (c, name) = p.name.split_once('.').unwrap_or(("", &p.name));
        if c != component {
            component = c;
            println!("\n{c}");
            println!(
                "  {:<28} {:>14} {:<8} {:<16} description",
                "parameter", "value", "unit", "range"
            );
        }
        println!(
            "  {:<28} {:>14} {:<8} {:<16} {}",
            name,
            p.value,
            p.unit.as_deref().unwrap_or(""),
            master::truck::catalog::range_text(p),
            p.description
        );
        if let Some(rule) = &p.linked {
            println!(
                "  {:<28} {:>14} {:<8} {:<16} linked: {rule}",
                "", "", "", ""
            );
        }
    }
    println!("\nSet any of them with --set component.parameter=value (fuds, table1, batch, pack-ssp) or a parameter file (--params).");
}
