//! What the truck commands print and write.

use anyhow::{Context, Result};
use cosim::output::write_atomically;
use master::truck::{self, RunSpec, Strategy, Summary, Truck};
use std::path::Path;

/// The paper's Table 1 (FUDS): (MPG, gallons).
const PAPER_CONVENTIONAL: (f64, f64) = (10.39, 0.7005);
const PAPER_RULE_BASED: (f64, f64) = (12.65, 0.5757);
const PAPER_DP: (f64, f64) = (13.85, 0.5259);

/// Charge sustaining: |SOC end − SOC start| below this [1] (0.1 % of capacity).
const CS_TOLERANCE: f64 = 0.001;

pub fn print_run(s: &Summary) {
    println!(
        "{:?} truck, {:?}, {} ({} s at {} s steps)",
        s.truck, s.strategy, s.cycle, s.duration, s.step
    );
    println!(
        "  fuel            {:.4} kg = {:.4} gal",
        s.fuel_kg, s.fuel_gal
    );
    println!(
        "  distance        {:.3} mi driven of {:.3} mi in the trace",
        s.miles, s.cycle_miles
    );
    println!("  fuel economy    {:.2} MPG", s.mpg);
    println!(
        "  speed error     max {:.2} mph ({:.2} mph where full pedal sufficed), RMS {:.2} mph",
        s.max_speed_error_mph, s.max_tracked_error_mph, s.rms_speed_error_mph
    );
    if s.soc_start.is_finite() {
        println!("  SOC             {:.4} -> {:.4}", s.soc_start, s.soc_end);
    }
    println!("  shifts {}, engine starts {}", s.shifts, s.engine_starts);
    let o = &s.operation;
    println!(
        "  shifting        {:.1} s in all, clutch slip {:.3} MJ; converter loss {:.2} MJ",
        o.shift_seconds,
        s.audit.shift_losses / 1e6,
        o.converter_loss_energy / 1e6
    );
    println!(
        "  engine          BSFC {:.0} g/kWh (fuel over positive brake work); {:.1} s above 2400 rpm, {:.1} s above 2700 rpm",
        o.engine_bsfc_g_per_kwh, o.engine_seconds_above_2400_rpm, o.engine_seconds_above_2700_rpm
    );
    if let Some(t) = s.launch_time {
        println!("  launch time     {t:.2} s");
    }
    print_audit(s);
    println!("  wall time       {:.2} s", s.wall_seconds);
}

fn print_audit(s: &Summary) {
    let a = &s.audit;
    let mj = |j: f64| j / 1e6;
    println!(
        "  energy audit [MJ]: fuel {:.2}, starter {:.3}, battery out {:.3}",
        mj(a.fuel_energy),
        mj(a.starter_work),
        mj(a.battery_energy_out)
    );
    println!(
        "    engine losses {:.2}, driveline {:.3} (+ shifts {:.3}), motor {:.3}, battery {:.3}",
        mj(a.engine_losses),
        mj(a.driveline_losses),
        mj(a.shift_losses),
        mj(a.motor_losses),
        mj(a.battery_losses)
    );
    println!(
        "    wheel work {:.3}: aero {:.3}, rolling {:.3}, grade {:.3}, brakes {:.3}, wheel/tyre {:.3}, kinetic change {:.4}",
        mj(a.wheel_work),
        mj(a.aero),
        mj(a.rolling),
        mj(a.grade),
        mj(a.brakes),
        mj(a.wheel_losses),
        mj(a.vehicle_kinetic_change)
    );
    println!(
        "    residual {:.3} % of fuel energy",
        100.0 * a.residual_fraction
    );
}

fn spec(
    dir: &Path,
    truck: Truck,
    strategy: Strategy,
    cycle: &str,
    step: f64,
    csv: Option<std::path::PathBuf>,
) -> RunSpec {
    RunSpec {
        strategy,
        step,
        output: csv.map(|p| (p, 0.1)),
        progress: true,
        ..RunSpec::new(truck, cycle, dir)
    }
}

/// FUDS as the controller FMU in `dir` ships it.
pub fn fuds(dir: &Path) -> Result<fmu_controller::DriveCycle> {
    let resources = tempfile::tempdir()?;
    master::in_process::unpack_resources(&dir.join("controller.fmu"), resources.path())
        .map_err(anyhow::Error::msg)?;
    fmu_controller::DriveCycle::load("udds", resources.path()).map_err(anyhow::Error::msg)
}

/// Solves the DP over FUDS on the simplified model (cycle read from the controller FMU's
/// resources), optionally writing the policy and the planned trajectory (CSV); returns the
/// summary.
pub fn dp(
    dir: &Path,
    soc0: f64,
    soc_points: usize,
    levels: usize,
    policy: Option<&Path>,
    trajectory: Option<&Path>,
) -> Result<master::optimal::DpStudy> {
    let model = master::optimal::HybridModel::load(dir).map_err(anyhow::Error::msg)?;
    let cycle = fuds(dir)?;
    let (result, planned) =
        master::optimal::study(&model, &cycle, soc0, soc_points, levels, policy)
            .map_err(anyhow::Error::msg)?;
    if let Some(path) = trajectory {
        let mut w = csv::Writer::from_writer(Vec::new());
        for stage in &planned {
            w.serialize(stage)?;
        }
        write_atomically(path, &w.into_inner()?)?;
    }
    Ok(result)
}

pub fn accel(dir: &Path, step: f64) -> Result<()> {
    println!(
        "{:<14} {:>16} {:>16}",
        "test", "conventional [s]", "hybrid [s]"
    );
    for (cycle, label) in [("accel_0_60", "0-60 mph"), ("accel_30_50", "30-50 mph")] {
        let c = truck::run(&spec(
            dir,
            Truck::Conventional,
            Strategy::Conventional,
            cycle,
            step,
            None,
        ))?;
        let h = truck::run(&spec(
            dir,
            Truck::Hybrid,
            Strategy::RuleBased,
            cycle,
            step,
            None,
        ))?;
        let t = |s: &Summary| {
            s.launch_time
                .map_or("not reached".into(), |t| format!("{t:.2}"))
        };
        println!("{label:<14} {:>16} {:>16}", t(&c), t(&h));
    }
    Ok(())
}

pub fn table1(dir: &Path, step: f64, out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let conv = truck::run(&spec(
        dir,
        Truck::Conventional,
        Strategy::Conventional,
        "udds",
        step,
        Some(out.join("fuds_conventional.csv")),
    ))?;
    let rb_spec = spec(
        dir,
        Truck::Hybrid,
        Strategy::RuleBased,
        "udds",
        step,
        Some(out.join("fuds_rule_based.csv")),
    );
    let (rb_first, rb, runs) = truck::charge_sustaining(&rb_spec, CS_TOLERANCE, 8)?;
    let policy = out.join("dp_policy.bin");
    let dp_prediction = dp(
        dir,
        0.6,
        1001,
        41,
        Some(&policy),
        Some(&out.join("dp_plan.csv")),
    )?;
    let mut dp_spec = spec(
        dir,
        Truck::Hybrid,
        Strategy::Dp,
        "udds",
        step,
        Some(out.join("fuds_dp.csv")),
    );
    dp_spec.overrides = vec![format!("controller.dp_policy_file={}", policy.display())];
    let dpr = truck::run(&dp_spec)?;
    let gain = |s: &Summary| 100.0 * (s.mpg / conv.mpg - 1.0);
    let sustained = |s: &Summary| {
        if (s.soc_end - s.soc_start).abs() < CS_TOLERANCE {
            "yes"
        } else {
            "no"
        }
    };

    println!("Table 1 — FUDS fuel economy (paper values in brackets)");
    let row = |label: &str, c: String, r: String, d: String| {
        println!("{label:<34} {c:>18} {r:>20} {d:>20}")
    };
    row("", "conventional".into(), "rule-based".into(), "DP".into());
    row(
        "MPG",
        format!("{:.2} [{:.2}]", conv.mpg, PAPER_CONVENTIONAL.0),
        format!("{:.2} [{:.2}]", rb.mpg, PAPER_RULE_BASED.0),
        format!("{:.2} [{:.2}]", dpr.mpg, PAPER_DP.0),
    );
    row(
        "fuel [gal]",
        format!("{:.4} [{:.4}]", conv.fuel_gal, PAPER_CONVENTIONAL.1),
        format!("{:.4} [{:.4}]", rb.fuel_gal, PAPER_RULE_BASED.1),
        format!("{:.4} [{:.4}]", dpr.fuel_gal, PAPER_DP.1),
    );
    row(
        "gain over conventional [%]",
        "—".into(),
        format!("{:+.1} [+21.8]", gain(&rb)),
        format!("{:+.1} [+33.3]", gain(&dpr)),
    );
    row(
        "miles driven / in the trace",
        format!("{:.3} / {:.3}", conv.miles, conv.cycle_miles),
        format!("{:.3} / {:.3}", rb.miles, rb.cycle_miles),
        format!("{:.3} / {:.3}", dpr.miles, dpr.cycle_miles),
    );
    let err = |s: &Summary| {
        format!(
            "{:.2} / {:.2}",
            s.max_speed_error_mph, s.rms_speed_error_mph
        )
    };
    row(
        "max / RMS speed error [mph]",
        err(&conv),
        err(&rb),
        err(&dpr),
    );
    let soc = |s: &Summary| format!("{:.4} -> {:.4}", s.soc_start, s.soc_end);
    row("SOC start -> end", "—".into(), soc(&rb), soc(&dpr));
    row(
        "charge sustaining (|dSOC| < 0.001)",
        "—".into(),
        format!("{} ({runs} runs)", sustained(&rb)),
        sustained(&dpr).into(),
    );
    row(
        "first run from SOC 0.6: MPG",
        "—".into(),
        format!("{:.2} (end {:.4})", rb_first.mpg, rb_first.soc_end),
        "".into(),
    );
    let study = &dp_prediction;
    row(
        "simplified model, from 0.6 [MPG]",
        "".into(),
        "".into(),
        format!("{:.2} (end {:.4})", study.dp.mpg, study.dp.soc_end),
    );
    row(
        "simplified model, at the rules' SOC",
        "".into(),
        format!(
            "{:.2} ({:.4} -> {:.4})",
            study.rules.mpg, study.rules.soc_start, study.rules.soc_end
        ),
        format!(
            "{:.2} (end {:.4})",
            study.dp_at_rules_soc.mpg, study.dp_at_rules_soc.soc_end
        ),
    );
    let audit = |s: &Summary| format!("{:.3}", 100.0 * s.audit.residual_fraction);
    row(
        "energy audit residual [% fuel]",
        audit(&conv),
        audit(&rb),
        audit(&dpr),
    );
    row(
        "wall time [s]",
        format!("{:.2}", conv.wall_seconds),
        format!("{:.2} per run", rb.wall_seconds),
        format!(
            "{:.2} + DP {:.2}",
            dpr.wall_seconds, dp_prediction.dp.solve_seconds
        ),
    );
    println!("DP: solved on the simplified model (1001 SOC points x 4 gears x 41 torque levels), replayed in closed loop through the six FMUs.");

    let json = serde_json::json!({
        "paper": {"conventional": {"mpg": PAPER_CONVENTIONAL.0, "gal": PAPER_CONVENTIONAL.1},
                  "rule_based": {"mpg": PAPER_RULE_BASED.0, "gal": PAPER_RULE_BASED.1},
                  "dp": {"mpg": PAPER_DP.0, "gal": PAPER_DP.1}},
        "conventional": conv,
        "rule_based": rb,
        "rule_based_first_run": rb_first,
        "charge_sustaining_runs": runs,
        "gain_percent": gain(&rb),
        "dp": dpr,
        "dp_prediction": dp_prediction,
        "dp_gain_percent": gain(&dpr),
    });
    let path = out.join("table1.json");
    write_atomically(&path, serde_json::to_string_pretty(&json)?.as_bytes())?;
    println!("summary: {}", path.display());
    let figures = crate::figures::report(dir, out, step)?;
    println!(
        "report: {} ({} figures in {})",
        out.join("report.md").display(),
        figures.len(),
        out.join("figures").display()
    );
    Ok(())
}

pub fn convergence(dir: &Path, truck: Truck, steps: &[f64]) -> Result<()> {
    let strategy = if truck == Truck::Hybrid {
        Strategy::RuleBased
    } else {
        Strategy::Conventional
    };
    println!("| step [ms] | fuel [kg] | change vs previous | MPG | SOC end | audit residual | wall [s] |");
    println!("|---|---|---|---|---|---|---|");
    let mut previous: Option<f64> = None;
    for &h in steps {
        let s = truck::run(&spec(dir, truck, strategy, "udds", h, None))?;
        let change = previous.map_or("—".into(), |p| {
            format!("{:+.3} %", 100.0 * (s.fuel_kg / p - 1.0))
        });
        let soc = if s.soc_end.is_finite() {
            format!("{:.4}", s.soc_end)
        } else {
            "—".into()
        };
        println!(
            "| {} | {:.4} | {change} | {:.2} | {soc} | {:.3} % | {:.2} |",
            h * 1e3,
            s.fuel_kg,
            s.mpg,
            100.0 * s.audit.residual_fraction,
            s.wall_seconds
        );
        previous = Some(s.fuel_kg);
    }
    Ok(())
}
