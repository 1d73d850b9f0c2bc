//! `hevesim dp`: dynamic-programming power management over a cycle (FUDS unless --cycle) on the
//! simplified hybrid model.

use super::args::UnitArgs;
use super::print::spinner;
use anyhow::Result;
use cosim::output::write_atomically;
use master::optimal::LikeForLike;
use master::truck;
use std::path::{Path, PathBuf};

/// Dynamic-programming power management over a cycle (FUDS unless --cycle) on the
/// simplified hybrid model.
#[derive(clap::Args)]
pub struct Args {
    /// Drive cycle: a built-in or a CSV file, as for `fuds`; its grade is the stages' load.
    #[arg(long, default_value = "udds")]
    pub cycle: String,
    /// Write the policy (for `hevesim fuds --strategy dp --set controller.dp_policy_file=…`):
    /// the plan carried onto the truck by the rollout, which the replay follows, and the
    /// table it falls back on off the plan.
    #[arg(long)]
    pub policy: Option<PathBuf>,
    /// Write the simplified model's own plan as the policy's plan, without the rollout on the
    /// truck.
    #[arg(long)]
    pub model_plan: bool,
    /// Solve the plan alone: without the rules, ECMS and the learned rules on the model and
    /// the four DP solves to their end SOCs that `dp` prints beside it, each as long as the
    /// plan's own (for a long route, whose plan is what is wanted).
    #[arg(long)]
    pub plan_only: bool,
    #[command(flatten)]
    pub plan: super::args::PlanArgs,
    /// Write the planned trajectory (one row per 1 s stage) as CSV.
    #[arg(long)]
    pub trajectory: Option<PathBuf>,
    /// Also write the result as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    #[command(flatten)]
    pub units: UnitArgs,
}

/// Runs `hevesim dp`; a plan that cannot reach its end SOC is warned of (status 2 with
/// `--strict`).
pub fn run(args: Args, global: super::Global) -> Result<()> {
    let overrides = args.plan.overrides()?;
    let dir = args.units.dir(&[truck::Truck::Hybrid])?;
    let on_truck = (!args.model_plan).then(|| master::run::RunSpec {
        soc_initial: args.plan.soc0,
        overrides: overrides.clone(),
        in_process: true,
        ..master::run::RunSpec::new(truck::Truck::Hybrid, &args.cycle, &dir)
    });
    let (dp, json) = if args.plan_only {
        let p = plan(&dir, &args, &overrides, on_truck.as_ref())?;
        print_plan(&p, &args.cycle, args.plan.soc0);
        (p.dp.clone(), serde_json::to_string_pretty(&p)?)
    } else {
        let r = dp(&dir, &args, &overrides, on_truck.as_ref())?;
        print_dp(&r, &args.cycle);
        (r.dp.clone(), serde_json::to_string_pretty(&r)?)
    };
    if let Some(path) = &args.json {
        cosim::output::write_atomically(path, json.as_bytes())?;
    }
    if !dp.meets_end_soc {
        eprintln!(
            "warning: the DP's plan over {} is not charge-sustaining: it ends at SOC {:.4}, short of {:.4}, and no control of the model brings it back (the cycle's end leaves no way to recharge)",
            args.cycle, dp.soc_end, dp.soc_target
        );
        if global.strict {
            std::process::exit(2);
        }
    }
    Ok(())
}

/// The plan `args` asks for.
fn plan_spec(args: &Args) -> master::optimal::PlanSpec<'_> {
    master::optimal::PlanSpec {
        soc0: args.plan.soc0,
        soc_points: args.plan.soc_points,
        levels: args.plan.torque_levels,
        policy_file: args.policy.as_deref(),
    }
}

/// Solves the DP over the cycle `args` names (a built-in name or a CSV path, read as the
/// controller FMU reads it) on the simplified model with `overrides`, carries it onto the
/// truck `on_truck` if given, and writes the policy and the planned trajectory (CSV) if asked;
/// returns the study.
fn dp(
    dir: &Path,
    args: &Args,
    overrides: &[String],
    on_truck: Option<&master::run::RunSpec>,
) -> Result<master::optimal::DpStudy> {
    solved(dir, args, overrides, on_truck, "five solves", |m, c, t| {
        master::optimal::study(m, c, &plan_spec(args), t)
    })
}

/// [`dp`] without the study beside the plan ([`master::optimal::plan_only`]).
fn plan(
    dir: &Path,
    args: &Args,
    overrides: &[String],
    on_truck: Option<&master::run::RunSpec>,
) -> Result<master::optimal::DpPlan> {
    solved(
        dir,
        args,
        overrides,
        on_truck,
        "its plan alone",
        |m, c, t| {
            master::optimal::plan_only(m, c, &plan_spec(args), t)
                .map(|(_, plan, planned)| (plan, planned))
        },
    )
}

/// Loads the model and the cycle, runs `solve` on them under a spinner saying `what` it
/// solves, and writes the planned trajectory if asked.
fn solved<T>(
    dir: &Path,
    args: &Args,
    overrides: &[String],
    on_truck: Option<&master::run::RunSpec>,
    what: &str,
    solve: impl FnOnce(
        &master::optimal::HybridModel,
        &fmu_controller::DriveCycle,
        Option<master::optimal::OnTruck>,
    ) -> Result<(T, Vec<master::optimal::PlannedStage>), String>,
) -> Result<T> {
    let (soc_points, levels) = (args.plan.soc_points, args.plan.torque_levels);
    let bar = spinner(&format!(
        "the DP over {}, {soc_points} SOC points × (engine off, or 4 gears × engine phase) × {levels} torque levels: {what}{}",
        args.cycle,
        if on_truck.is_some() && args.policy.is_some() { ", and the plan carried onto the truck" } else { "" }
    ));
    let model =
        master::optimal::HybridModel::with_overrides(dir, overrides).map_err(anyhow::Error::msg)?;
    let cycle = truck::load_cycle(dir, &args.cycle)?;
    let truck = on_truck.map(|spec| master::optimal::OnTruck {
        spec,
        candidates: args.plan.rollout_candidates,
        model_policy: None,
    });
    let (result, planned) = solve(&model, &cycle, truck).map_err(anyhow::Error::msg)?;
    bar.finish_and_clear();
    if let Some(path) = args.trajectory.as_deref() {
        let mut w = csv::Writer::from_writer(Vec::new());
        for stage in &planned {
            w.serialize(stage)?;
        }
        write_atomically(path, &w.into_inner()?)?;
    }
    Ok(result)
}

/// `hevesim dp`'s result as a table: the DP from the start SOC, the rules on the same
/// simplified model, and the DP between the rules' own start and end SOC, with and without
/// the drivability penalties.
fn print_dp(s: &master::optimal::DpStudy, cycle: &str) {
    let r = &s.rules;
    print_header(&s.dp, cycle);
    dp_row("DP, back to the start SOC", &s.dp, r.soc_start);
    if let Some(t) = &s.on_truck {
        truck_row(t, r.soc_start);
    }
    println!(
        "{:<36} {:>7.2} {:>10.4} {:>7.4} → {:<6.4} {:>7} {:>7} {:>10}",
        "the paper's rules",
        r.mpg,
        r.fuel_kg,
        r.soc_start,
        r.soc_end,
        r.shifts,
        r.engine_starts,
        "—"
    );
    dp_row("DP, to the rules' end SOC", &s.dp_at_rules_soc, r.soc_start);
    dp_row(
        "DP, the same without penalties",
        &s.dp_fuel_only,
        r.soc_start,
    );
    let void = |run: &master::optimal::SimplifiedRun| {
        (run.outside_grid_stages > 0).then(|| {
            format!(
                "void: its SOC left the model's grid ({}–{}) in {} stages, where the model has no pack",
                s.soc_window.0,
                s.soc_window.1,
                run.outside_grid_stages
            )
        })
    };
    match void(r) {
        Some(why) => println!("DP over the rules like for like: the rules' run is {why}"),
        None => println!(
            "DP over the rules like for like (same start and end SOC): {}",
            LikeForLike::of(&s.dp_at_rules_soc, r).describe()
        ),
    }
    for (label, run, dp) in [
        ("adaptive ECMS", &s.ecms, &s.dp_at_ecms_soc),
        (
            "the rules learned from the DP",
            &s.learned,
            &s.dp_at_learned_soc,
        ),
    ] {
        let against = void(run).unwrap_or_else(|| {
            format!(
                "the DP to its end SOC: {}",
                LikeForLike::of(dp, run).describe()
            )
        });
        println!(
            "{:<36} {:>7.2} {:>10.4} {:>7.4} → {:<6.4} {:>7} {:>7} {:>10}  ({against})",
            label,
            run.mpg,
            run.fuel_kg,
            run.soc_start,
            run.soc_end,
            run.shifts,
            run.engine_starts,
            "—",
        );
    }
}

/// `hevesim dp --plan-only`'s result: the plan, and where it went on the truck.
fn print_plan(p: &master::optimal::DpPlan, cycle: &str, soc0: f64) {
    print_header(&p.dp, cycle);
    dp_row("DP, back to the start SOC", &p.dp, soc0);
    if let Some(t) = &p.on_truck {
        truck_row(t, soc0);
    }
}

/// The table's title and columns.
fn print_header(d: &master::optimal::DpResult, cycle: &str) {
    println!(
        "DP on the simplified hybrid over {cycle} ({} SOC points × (engine off, or 4 gears × engine phase) × {} torque levels)",
        d.soc_points, d.torque_levels
    );
    println!(
        "{:<36} {:>7} {:>10} {:>16} {:>7} {:>7} {:>10}",
        "", "MPG", "fuel [kg]", "SOC start → end", "shifts", "starts", "solve [s]"
    );
}

/// A DP's row, saying where it is not charge-sustaining.
fn dp_row(label: &str, d: &master::optimal::DpResult, start: f64) {
    let missed = (!d.meets_end_soc).then(|| {
        format!(
            "  (not charge-sustaining: it cannot reach SOC {:.4}, the closest it comes)",
            d.soc_target
        )
    });
    println!(
        "{label:<36} {:>7.2} {:>10.4} {:>7.4} → {:<6.4} {:>7} {:>7} {:>10.2}{}",
        d.mpg,
        d.fuel_kg,
        start,
        d.soc_end,
        d.shifts,
        d.engine_starts,
        d.solve_seconds,
        missed.unwrap_or_default()
    )
}

/// The plan carried onto the truck by the rollout.
fn truck_row(t: &master::optimal::rollout::Rollout, start: f64) {
    println!(
        "{:<36} {:>7} {:>10.4} {:>7.4} → {:<6.4}   (the rollout: {} stage runs tried, {} stages changed from the model's best, {:.1} s)",
        "the same carried onto the truck",
        "",
        t.fuel_kg,
        start,
        t.soc_end,
        t.tried,
        t.changed_stages,
        t.seconds
    );
    if let Some(why) = &t.kept_model_plan {
        println!("  the policy keeps the simplified model's own plan: {why}");
    }
}
