//! `hevesim fidelity`: the DP's simplified model held to the six FMUs, strategy by strategy and
//! term by term, over a cycle.

use super::args::UnitArgs;
use super::print::spinner;
use anyhow::Result;
use cosim::output::write_atomically;
use master::run::ledger::Ledger;
use master::studies::fidelity::{self, Fidelity, FidelitySpec, Pair};
use std::path::{Path, PathBuf};

/// The DP's simplified model against the six FMUs: each causal strategy, the DP's plan and its
/// replay (closed loop and open loop) on both, side by side, from the same start SOC.
#[derive(clap::Args)]
pub struct Args {
    /// Drive cycle: a built-in or a CSV file, as for `fuds`.
    #[arg(long, default_value = "udds")]
    pub cycle: String,
    #[command(flatten)]
    pub plan: super::args::PlanArgs,
    /// Write each pair's stages (model and truck side by side, one row per DP stage) as CSV
    /// files into this folder, to find where the two part.
    #[arg(long)]
    pub stages: Option<PathBuf>,
    /// Also write the check as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    #[command(flatten)]
    pub units: UnitArgs,
}

/// Runs `hevesim fidelity`: prints the check, writes what was asked, and fails (status 2 with
/// `--strict`) where a pair misses its target.
pub fn run(args: Args, global: super::Global) -> Result<()> {
    let plan = &args.plan;
    let spec = FidelitySpec {
        overrides: plan.overrides()?,
        fmu_dir: args.units.dir(&[master::truck::Truck::Hybrid])?,
        cycle: args.cycle.clone(),
        soc0: plan.soc0,
        soc_points: plan.soc_points,
        torque_levels: plan.torque_levels,
        rollout_candidates: plan.rollout_candidates,
    };
    let bar = spinner(&format!(
        "the fidelity check over {}: the DP and the causal strategies on the simplified model and on the six models, charge-balanced",
        args.cycle
    ));
    let check = fidelity::fidelity(&spec)?;
    bar.finish_and_clear();
    print(&check);
    if let Some(dir) = &args.stages {
        write_stages(dir, &check)?;
    }
    if let Some(path) = &args.json {
        write_atomically(path, serde_json::to_string_pretty(&check)?.as_bytes())?;
    }
    let misses = check.misses();
    if global.strict && !misses.is_empty() {
        eprintln!(
            "error: the fidelity check misses {} target(s)",
            misses.len()
        );
        std::process::exit(2);
    }
    Ok(())
}

/// One row of a pair's table: a label and how the model's and the truck's figure read.
fn rows(m: &Ledger, t: &Ledger) -> Vec<(String, f64, f64, usize)> {
    let mut rows = vec![
        ("fuel [kg]".to_string(), m.fuel_kg, t.fuel_kg, 4),
        ("end SOC [1]".into(), m.soc_end, t.soc_end, 4),
        (
            "net battery energy [MJ]".into(),
            m.net_battery_energy / 1e6,
            t.net_battery_energy / 1e6,
            3,
        ),
        ("shifts".into(), f64::from(m.shifts), f64::from(t.shifts), 0),
        (
            "engagements".into(),
            f64::from(m.engagements),
            f64::from(t.engagements),
            0,
        ),
        (
            "engine starts".into(),
            f64::from(m.engine_starts),
            f64::from(t.engine_starts),
            0,
        ),
        (
            "engine on [s]".into(),
            m.engine_on_seconds,
            t.engine_on_seconds,
            1,
        ),
    ];
    for g in 0..5 {
        let label = if g == 0 {
            "in neutral [s]".to_string()
        } else {
            format!("in gear {g} [s]")
        };
        rows.push((label, m.gear_seconds[g], t.gear_seconds[g], 1));
    }
    for ((name, a), (_, b)) in m.energy.named().into_iter().zip(t.energy.named()) {
        rows.push((format!("{name} [MJ]"), a / 1e6, b / 1e6, 3));
    }
    rows
}

/// The check as tables: per pair, model against truck with the difference; then the DP's
/// margins, and what misses its target.
fn print(c: &Fidelity) {
    println!(
        "Fidelity over {} from SOC {}: the DP's simplified model against the six FMUs (run in process)",
        c.cycle, c.soc0
    );
    for p in &c.pairs {
        print_pair(p);
    }
    let r = &c.replay;
    println!();
    println!(
        "The DP's plan on the truck (the rollout: {} stage runs tried, {} stages changed from the model's best, {:.1} s) against its replay",
        r.tried, r.changed_stages, r.seconds
    );
    println!(
        "  {:<28} {:>10} {:>10} {:>10}",
        "", "plan", "replay", "difference"
    );
    for (label, plan, replay, decimals) in [
        ("fuel [kg]", r.plan_fuel_kg, r.replay.fuel_kg, 4),
        ("end SOC [1]", r.plan_soc_end, r.replay.soc_end, 4),
    ] {
        println!(
            "  {label:<28} {plan:>10.decimals$} {replay:>10.decimals$} {:>+10.decimals$}",
            replay - plan
        );
    }
    println!();
    println!("The DP's margin (fuel per mile saved, % of the strategy's): on the model like for like, on the truck charge-balanced");
    println!(
        "{:<16} {:>8} {:>8} {:>12} {:>12}",
        "over", "model", "truck", "truck MPG", "DP's MPG"
    );
    for m in &c.margins {
        println!(
            "{:<16} {:>7.2}% {:>7.2}% {:>12.2} {:>12.2}",
            m.over, m.model_percent, m.truck_percent, m.truck_mpg, m.dp_truck_mpg
        );
    }
    let misses = c.misses();
    if misses.is_empty() {
        println!("Every pair and margin meets its target.");
    } else {
        println!("Misses ({}):", misses.len());
        for m in misses {
            println!("  {m}");
        }
    }
}

fn print_pair(p: &Pair) {
    println!();
    println!("{}", p.name);
    println!(
        "  {:<28} {:>10} {:>10} {:>10}",
        "", "model", "truck", "difference"
    );
    for (label, m, t, decimals) in rows(&p.model, &p.truck) {
        println!(
            "  {label:<28} {m:>10.decimals$} {t:>10.decimals$} {:>+10.decimals$}",
            t - m
        );
    }
}

/// `dir/<pair>.csv`: each pair's stages, the model's and the truck's columns side by side.
fn write_stages(dir: &Path, c: &Fidelity) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    for p in &c.pairs {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "time [s]",
            "model soc [1]",
            "truck soc [1]",
            "model gear",
            "truck gear",
            "model engine on",
            "truck engine on",
            "model engine torque [N.m]",
            "truck engine torque [N.m]",
            "model engine speed [rad/s]",
            "truck engine speed [rad/s]",
            "model fuel [kg]",
            "truck fuel [kg]",
            "model motor electrical power [W]",
            "truck motor electrical power [W]",
            "model shaft power [W]",
            "truck shaft power [W]",
        ])?;
        for (m, t) in p.model_stages.iter().zip(&p.truck_stages) {
            let on = |b: bool| if b { "1" } else { "0" }.to_string();
            w.write_record([
                m.time_s.to_string(),
                m.soc.to_string(),
                t.soc.to_string(),
                m.gear.to_string(),
                t.gear.to_string(),
                on(m.engine_on),
                on(t.engine_on),
                m.engine_torque_nm.to_string(),
                t.engine_torque_nm.to_string(),
                m.engine_speed_rad_s.to_string(),
                t.engine_speed_rad_s.to_string(),
                m.fuel_kg.to_string(),
                t.fuel_kg.to_string(),
                m.motor_electrical_power_w.to_string(),
                t.motor_electrical_power_w.to_string(),
                m.shaft_power_w.to_string(),
                t.shaft_power_w.to_string(),
            ])?;
        }
        let name = p
            .name
            .replace([',', ' '], "_")
            .replace("__", "_")
            .to_lowercase();
        write_atomically(&dir.join(format!("{name}.csv")), &w.into_inner()?)?;
    }
    Ok(())
}
