//! `hevesim contract`: what the truck needs of each component's unit: every input it drives, output
//! it reads (connections, the summary, the energy audit) and parameter it sets or copies, with
//! type, unit and what happens to a unit that lacks it.

use anyhow::{bail, Result};

/// What the truck needs of each component's unit: every input it drives, output it reads
/// (connections, the summary, the energy audit) and parameter it sets or copies, with type,
/// unit and what happens to a unit that lacks it. `--fmu COMPONENT=FILE` is held to this.
#[derive(clap::Args)]
pub struct Args {
    /// Only this component (controller, engine, driveline, motor, battery, vehicle).
    pub component: Option<String>,
    /// Print JSON (the machine-readable contract, docs/contract.json).
    #[arg(long, conflicts_with = "markdown")]
    pub json: bool,
    /// Print the Markdown tables of docs/interface.md.
    #[arg(long)]
    pub markdown: bool,
}

/// Runs `hevesim contract`.
pub fn run(args: Args) -> Result<()> {
    let Args {
        component,
        json,
        markdown,
    } = args;
    let mut contract =
        master::truck::contract::Contract::of_trucks().map_err(anyhow::Error::msg)?;
    if let Some(c) = &component {
        if !master::truck::contract::COMPONENTS.contains(&c.as_str()) {
            bail!(master::truck::contract::unknown_component(c));
        }
        contract.needs.retain(|n| &n.component == c);
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&contract)?);
    } else if markdown {
        print!("{}", contract.markdown());
    } else {
        print_contract(&contract);
    }
    Ok(())
}

/// The contract as a terminal table: one block per component.
fn print_contract(contract: &master::truck::contract::Contract) {
    let mut component = "";
    for n in &contract.needs {
        if n.component != component {
            component = &n.component;
            println!("{component}");
        }
        let unit = n
            .unit
            .as_deref()
            .map_or(String::new(), |u| format!("[{u}]"));
        let missing = match &n.missing {
            master::truck::contract::Missing::Refused => "required",
            master::truck::contract::Missing::AuditTerm { .. } => "optional",
            master::truck::contract::Missing::Skipped { .. } => "linked",
            master::truck::contract::Missing::CopyKeepsBuiltIn { .. } => "copied",
            master::truck::contract::Missing::Unchecked => "checked",
        };
        println!(
            "  {:<9} {:<34} {:<7} {:<10} {missing:<8} {}",
            n.causality,
            n.variable,
            n.kind,
            unit,
            n.uses.join("; ")
        );
    }
}
