//! The fidelity check as report.md shows it, from table1.json's `fidelity`: each strategy on
//! the DP's simplified model and on the six FMUs side by side, the DP's plan on the truck
//! against its replay, and the DP's margins on both; what misses its target is said.

use anyhow::{anyhow, Result};
use serde_json::Value;
use std::fmt::Write as _;

/// The number at `key` of `v`, or an error naming it.
fn number(v: &Value, key: &str) -> Result<f64> {
    key.split('.')
        .try_fold(v, |v, k| v.get(k))
        .and_then(Value::as_f64)
        .ok_or_else(|| {
            anyhow!("the fidelity check has no number at {key}: run `hevesim table1` again")
        })
}

/// The rows each pair shows: label, ledger key, scale and decimals.
const ROWS: [(&str, &str, f64, usize); 17] = [
    ("fuel [kg]", "fuel_kg", 1.0, 4),
    ("end SOC [1]", "soc_end", 1.0, 4),
    ("net battery energy [MJ]", "net_battery_energy", 1e-6, 3),
    ("shifts", "shifts", 1.0, 0),
    ("engine starts", "engine_starts", 1.0, 0),
    ("engine on [s]", "engine_on_seconds", 1.0, 0),
    ("engine losses [MJ]", "energy.engine_losses", 1e-6, 2),
    ("converter [MJ]", "energy.converter", 1e-6, 2),
    ("charging pump [MJ]", "energy.charging_pump", 1e-6, 2),
    (
        "gearbox, coupling and axle [MJ]",
        "gearbox_coupling_axle",
        1e-6,
        2,
    ),
    ("shift clutches [MJ]", "energy.shift_clutches", 1e-6, 2),
    ("motor [MJ]", "energy.motor", 1e-6, 2),
    ("battery [MJ]", "energy.battery", 1e-6, 2),
    ("brakes [MJ]", "energy.brakes", 1e-6, 2),
    ("aero, rolling and grade [MJ]", "road", 1e-6, 2),
    (
        "bearings and tyres [MJ]",
        "energy.bearings_and_tyres",
        1e-6,
        2,
    ),
    ("wheel work unmet [MJ]", "energy.unmet", 1e-6, 2),
];

/// A ledger's figure for a row, the sums of terms included.
fn figure(ledger: &Value, key: &str) -> Result<f64> {
    let sum = |keys: &[&str]| -> Result<f64> {
        keys.iter()
            .map(|k| number(ledger, &format!("energy.{k}")))
            .sum()
    };
    match key {
        "gearbox_coupling_axle" => sum(&["gearbox", "coupling", "axle"]),
        "road" => sum(&["aero", "rolling", "grade"]),
        k => number(ledger, k),
    }
}

/// The fidelity section of report.md.
pub fn fidelity_markdown(md: &mut String, table: &Value) -> Result<()> {
    let f = &table["fidelity"];
    let Some(pairs) = f["pairs"].as_array() else {
        return Ok(());
    };
    md.push_str("\n## The simplified model against the six FMUs (`hevesim fidelity`)\n\n");
    md.push_str("Each strategy from SOC 0.6 over FUDS on the DP's simplified model and on the truck, raw; the\nDP's model plan against its replay and fed open loop.\n\n");
    let names: Vec<&str> = pairs.iter().filter_map(|p| p["name"].as_str()).collect();
    writeln!(
        md,
        "| | {} |",
        names
            .iter()
            .map(|n| format!("{n}: model / truck"))
            .collect::<Vec<_>>()
            .join(" | ")
    )?;
    writeln!(md, "|---|{}", "---|".repeat(names.len()))?;
    for (label, key, scale, d) in ROWS {
        let cells = pairs
            .iter()
            .map(|p| {
                let (m, t) = (figure(&p["model"], key)?, figure(&p["truck"], key)?);
                Ok(format!("{:.d$} / {:.d$}", scale * m, scale * t))
            })
            .collect::<Result<Vec<_>>>()?;
        writeln!(md, "| {label} | {} |", cells.join(" | "))?;
    }
    let r = &f["replay"];
    writeln!(
        md,
        "\nThe DP's plan carried onto the truck (the rollout tried {} stage runs and changed {} stages from the model's best) burns {:.4} kg to SOC {:.4}; its replay through the FMUs {:.4} kg to {:.4}.\n",
        number(r, "tried")?,
        number(r, "changed_stages")?,
        number(r, "plan_fuel_kg")?,
        number(r, "plan_soc_end")?,
        number(r, "replay.fuel_kg")?,
        number(r, "replay.soc_end")?
    )?;
    md.push_str("| the DP's margin over | on the model, like for like | on the truck, charge-balanced |\n|---|---|---|\n");
    for m in f["margins"].as_array().into_iter().flatten() {
        writeln!(
            md,
            "| {} | {:+.1} % | {:+.1} % ({:.2} against {:.2} MPG) |",
            m["over"].as_str().unwrap_or("?"),
            number(m, "model_percent")?,
            number(m, "truck_percent")?,
            number(m, "dp_truck_mpg")?,
            number(m, "truck_mpg")?
        )?;
    }
    Ok(())
}
