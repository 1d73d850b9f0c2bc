//! `report.md`: the run settings, Table 1 beside the paper, the launches, the energy audits
//! and every figure with its caption, from table1.json.

use crate::studies::launch::Launch;
use crate::truck::swap::Swapped;
use anyhow::{anyhow, bail, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The number at `path` (keys joined by dots) of table1.json, or an error naming the key: a
/// report must not print NaN for a figure it could not find.
pub(super) fn number(table: &serde_json::Value, path: &str) -> Result<f64> {
    path.split('.')
        .try_fold(table, |v, key| v.get(key))
        .and_then(serde_json::Value::as_f64)
        .ok_or_else(|| anyhow!("table1.json has no number at {path}: run `hevesim table1` again"))
}

/// The columns of table1.json that Table 1 and the audits show.
pub(super) const COLUMNS: [&str; 3] = ["conventional", "rule_based", "dp"];

/// `report.md`: Table 1 beside the paper, the launch times, the energy audits, the figures.
pub(super) fn write_markdown(
    out: &Path,
    table: &serde_json::Value,
    launches: &[Launch],
    files: &[PathBuf],
) -> Result<()> {
    let mut md = String::from("# hevesim report\n\n");
    settings_markdown(&mut md, table)?;
    table1_markdown(&mut md, table)?;
    launches_markdown(&mut md, launches)?;
    audits_markdown(&mut md, table)?;
    crate::report::fidelity::fidelity_markdown(&mut md, table)?;
    figures_markdown(&mut md, out, files)?;
    Ok(cosim::output::write_atomically(
        &out.join("report.md"),
        md.as_bytes(),
    )?)
}

/// The run settings, and the units the hybrid runs that are not the built-in ones.
pub(super) fn settings_markdown(md: &mut String, table: &serde_json::Value) -> Result<()> {
    let n = |path: &str| number(table, path);
    writeln!(
        md,
        "Run settings: FUDS (EPA UDDS, {:.0} s, {:.3} mi) at a {} ms communication step; hybrids from SOC {}; \
         the calibrated column with {} ({}).\n",
        n("conventional.duration")?,
        n("conventional.cycle_miles")?,
        1e3 * n("conventional.step")?,
        n("rule_based.soc_start")?,
        table["calibrated"]["parameters"]["parameters"]
            .as_object()
            .map_or(String::new(), |p| p
                .iter()
                .map(|(k, v)| format!("{k} = {v}"))
                .collect::<Vec<_>>()
                .join(", ")),
        table["calibrated"]["parameters"]["description"]
            .as_str()
            .unwrap_or("")
    )?;
    let swapped: Vec<Swapped> =
        serde_json::from_value(table["rule_based"]["swapped"].clone()).unwrap_or_default();
    crate::report::swapped_units(md, "The hybrid's ", &swapped);
    Ok(())
}

/// Table 1 beside the paper, the gain's factors, the raw runs, the charge balance, and the
/// strategies beyond the paper.
pub(super) fn table1_markdown(md: &mut String, table: &serde_json::Value) -> Result<()> {
    let n = |path: &str| number(table, path);
    let cols = COLUMNS;
    md.push_str("## Table 1 — FUDS (paper in brackets)\n\nHybrids charge-balanced per SAE J2711: fuel regressed on the net battery energy change over\nruns from several start SOCs, read at zero change.\n\n");
    writeln!(
        md,
        "| | conventional | rule-based | DP |\n|---|---|---|---|"
    )?;
    let row = |k: &str, d: usize| -> Result<String> {
        let cells = cols
            .iter()
            .map(|c| {
                let (model, paper) = (
                    n(&format!("reported.{c}.{k}"))?,
                    n(&format!("paper.{c}.{k}"))?,
                );
                Ok(format!("{model:.d$} ({paper:.d$})", d = d))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(cells.join(" | "))
    };
    writeln!(md, "| MPG | {} |", row("mpg", 2)?)?;
    writeln!(md, "| fuel [gal] | {} |", row("gal", 4)?)?;
    writeln!(
        md,
        "| gain over conventional | — | {:+.1} % (+21.8 %) | {:+.1} % (+33.3 %) |",
        n("gain_percent")?,
        n("dp_gain_percent")?
    )?;
    let factors = |c: &str| -> Result<String> {
        Ok(format!(
            "{:+.1} % × {:+.1} %",
            n(&format!("reported.gain_factors_percent.{c}.downsizing"))?,
            n(&format!("reported.gain_factors_percent.{c}.hybridisation"))?
        ))
    };
    writeln!(
        md,
        "| the gain as the smaller engine × the hybrid system, over the conventional truck with the hybrid's V6 ({:.2} MPG) | — | {} | {} |",
        n("reported.conventional_v6.mpg")?,
        factors("rule_based")?,
        factors("dp")?
    )?;
    writeln!(
        md,
        "| raw run from SOC 0.6: MPG (net battery energy / fuel energy) | — | {:.2} ({:+.2} %) | {:.2} ({:+.2} %) |",
        n("rule_based.mpg")?,
        100.0 * n("rule_based.charge_balance.raw_net_energy_fraction")?,
        n("dp.mpg")?,
        100.0 * n("dp.charge_balance.raw_net_energy_fraction")?,
    )?;
    let method = |c: &str| -> Result<String> {
        let b = &table[c]["charge_balance"];
        Ok(format!(
            "{}, {} runs, fit RMS {:.2} g",
            b["method"]
                .as_str()
                .ok_or_else(|| anyhow!("table1.json has no {c}.charge_balance.method"))?,
            b["points"].as_array().map_or(0, Vec::len),
            1e3 * n(&format!("{c}.charge_balance.fit_rms_kg"))?
        ))
    };
    writeln!(
        md,
        "| charge balance | — | {} | {} |",
        method("rule_based")?,
        method("dp")?
    )?;
    writeln!(
        md,
        "\nBeyond the paper, adaptive ECMS (causal: the split of least fuel + equivalence factor × electrical power, the factor adapted on the SOC error) gets {:.2} MPG ({:+.1} % over the conventional truck), charge-balanced.\n",
        n("reported.ecms.mpg")?,
        n("reported.gain_percent.ecms")?
    )?;
    let l = fmu_controller::LearnedRules::default();
    writeln!(
        md,
        "The rules learned from the DP (`hevesim learn`, fitted to the DP's plans over FUDS and HWFET: the engine on above {:.1} kW of request plus {:.0} kW per unit SOC above 0.6, from {:.1} m/s, delivering {:.3} × the request + {:.1} kW + {:.0} kW × (0.6 − SOC)) get {:.2} MPG ({:+.1} %); their raw run from SOC 0.6 ends at {:.3}.\n",
        l.p_on / 1e3,
        l.p_on_soc / 1e3,
        l.v_on,
        l.gain,
        l.offset / 1e3,
        l.soc_gain / 1e3,
        n("reported.learned.mpg")?,
        n("reported.gain_percent.learned")?,
        n("learned.soc_end")?
    )?;
    Ok(())
}

/// The launch times.
pub(super) fn launches_markdown(md: &mut String, launches: &[Launch]) -> Result<()> {
    writeln!(
        md,
        "\n## Launches (full pedal)\n\n| truck | 0–60 mph [s] | 30–50 mph [s] |\n|---|---|---|"
    )?;
    for l in launches {
        let time = l.zero_to_sixty.launch_time.ok_or_else(|| {
            anyhow!(
                "the {} truck's 0–60 mph run has no launch time",
                l.truck.name()
            )
        })?;
        let p = l.thirty_to_fifty;
        writeln!(md, "| {} | {time:.2} | {p:.2} |", l.truck.name())?;
    }
    Ok(())
}

/// The energy audits of the three FUDS runs.
pub(super) fn audits_markdown(md: &mut String, table: &serde_json::Value) -> Result<()> {
    let n = |path: &str| number(table, path);
    let cols = COLUMNS;
    writeln!(md, "\n## Energy audits over FUDS [MJ]\n\n| | conventional | rule-based | DP |\n|---|---|---|---|")?;
    let audit = |k: &str, scale: f64, d: usize| -> Result<String> {
        let cells = cols
            .iter()
            .map(|c| {
                Ok(format!(
                    "{:.d$}",
                    scale * n(&format!("{c}.audit.{k}"))?,
                    d = d
                ))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(cells.join(" | "))
    };
    for (label, key) in [
        ("fuel energy", "fuel_energy"),
        ("battery energy out", "battery_energy_out"),
        ("engine losses", "engine_losses"),
        ("driveline losses", "driveline_losses"),
        ("shift clutch losses", "shift_losses"),
        ("motor losses", "motor_losses"),
        ("battery losses", "battery_losses"),
        ("wheel work", "wheel_work"),
        ("aero", "aero"),
        ("rolling", "rolling"),
        ("brakes", "brakes"),
        ("wheel and tyre losses", "wheel_losses"),
    ] {
        writeln!(md, "| {label} | {} |", audit(key, 1e-6, 3)?)?;
    }
    writeln!(
        md,
        "| residual [% of fuel] | {} |",
        audit("residual_fraction", 100.0, 3)?
    )?;
    Ok(())
}

/// Every figure with its caption, the PNG shown and the SVG linked.
pub(super) fn figures_markdown(md: &mut String, out: &Path, files: &[PathBuf]) -> Result<()> {
    md.push_str("\n## Figures\n\n");
    for png in files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
    {
        let rel = png.strip_prefix(out).unwrap_or(png);
        let stem = png
            .file_stem()
            .map_or(String::new(), |s| s.to_string_lossy().into_owned());
        let caption = caption(&stem);
        writeln!(
            md,
            "![{caption}]({})\n\n*{caption}* ([SVG]({}))\n",
            rel.display(),
            rel.with_extension("svg").display()
        )?;
    }
    if files.is_empty() {
        bail!("no figures were drawn");
    }
    Ok(())
}

/// What each figure shows, for its caption in report.md.
pub(super) fn caption(stem: &str) -> &'static str {
    match stem {
        "fig10_11_launch" => "Fig. 10/11 — the 0–60 mph launch at full pedal: speed, cumulative fuel, the hybrid's motor torque and both engines' torque, up to where the slower truck reaches 60 mph; dashed lines mark each truck's 0–60 time.",
        "fig12_fuds" => "Fig. 12 — the FUDS speed trace and the wheel torque it demands of the truck on a level road, second by second.",
        "fig13_rule_based_430_540" => "Fig. 13 — the rule-based hybrid over FUDS 430–540 s, shaded by where the power flows (the engine's shaft power and the motor's electrical power beyond 1 kW): both driving, the engine driving and charging the pack, the engine alone, the motor alone, regenerating, stopped, coasting or friction braking.",
        "fig14_dp_vs_rules_690_765" => "Fig. 14 — the DP policy (dashed) against the rules (solid) over FUDS 690–765 s; both runs start from SOC 0.6 at t = 0, so by 690 s their SOCs differ by what each strategy did before.",
        "fig15_bsfc_operating_points" => "Fig. 15 — the engines' operating points, one a second, on their iso-BSFC maps (200, 210, 220, 240, 260, 300 and 400 g/kWh, the best point marked) below the full-load line.",
        "tornado" => "The largest sensitivities of the hybrids' gains.",
        _ => "",
    }
}
