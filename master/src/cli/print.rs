//! What the truck commands print and write.

use anyhow::Result;
use cosim::output::write_atomically;
use master::charge_balance::ChargeBalance;
use master::checks;
use master::comparison::{
    Comparison, DpPlan, PAPER_CONVENTIONAL, PAPER_DP, PAPER_GAINS, PAPER_RULE_BASED,
};
use master::params::ParamFile;
use master::truck::{self, RunSpec, Strategy, Summary, Truck};
use std::path::Path;

pub fn print_run(s: &Summary) {
    println!(
        "{:?} truck, {:?}, {} ({} s at {} s steps)",
        s.truck, s.strategy, s.cycle, s.duration, s.step
    );
    for u in &s.swapped {
        println!(
            "  swapped unit    {} = {} ({}, GUID {})",
            u.component,
            u.file.display(),
            u.model_name,
            u.guid
        );
    }
    println!(
        "  fuel            {:.4} kg = {:.4} gal",
        s.fuel_kg, s.fuel_gal
    );
    println!(
        "  distance        {:.3} mi driven of {:.3} mi in the trace",
        s.miles, s.cycle_miles
    );
    if s.climb_m > 0.0 || s.descent_m > 0.0 {
        println!(
            "  road            {:.1} m of climb, {:.1} m of descent, net {:+.1} m",
            s.climb_m,
            s.descent_m,
            s.climb_m - s.descent_m
        );
    }
    match &s.charge_balance {
        Some(b) => {
            println!(
                "  fuel economy    {:.2} MPG charge-balanced ({:.4} kg): {}",
                b.mpg,
                b.fuel_kg,
                balance_method(b)
            );
            println!(
                "  raw run         {:.2} MPG; net battery energy {:+.3} MJ = {:+.2} % of the fuel energy ({} J2711's 1 %)",
                s.mpg,
                s.net_battery_energy / 1e6,
                100.0 * b.raw_net_energy_fraction,
                if b.raw_within_j2711 { "within" } else { "outside" }
            );
        }
        None => println!("  fuel economy    {:.2} MPG", s.mpg),
    }
    println!(
        "  speed error     max {:.2} mph ({:.2} mph where full pedal sufficed), RMS {:.2} mph",
        s.max_speed_error_mph, s.max_tracked_error_mph, s.rms_speed_error_mph
    );
    if let Some(f) = &s.shortfall {
        println!(
            "  full pedal      not enough for {:.1} s: at worst {:.1} mph short at t = {:.0} s, where the cycle asks {:.1} mph",
            f.full_pedal_seconds, f.mph, f.time_s, f.cycle_speed_mph
        );
    }
    if s.soc_start.is_finite() {
        println!("  SOC             {:.4} -> {:.4}", s.soc_start, s.soc_end);
    }
    println!(
        "  shifts {} ({} timed out before the gear synchronised, {} dropped by a neutral command), engine starts {}",
        s.shifts, s.shifts_timed_out, s.shifts_dropped, s.engine_starts
    );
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
    if !s.trusted {
        println!("  NOT TRUSTED     {}", s.warnings.join("; "));
    }
}

/// How a charge-balanced figure was obtained, in words.
fn balance_method(b: &ChargeBalance) -> String {
    format!(
        "SAE J2711 {} of fuel on net battery energy over {} runs from SOC {}, fit residual {:.2} g RMS, nearest run at {:+.2} % of the fuel energy, correction {:+.1} g",
        b.method.label(),
        b.points.len(),
        b.points
            .iter()
            .map(|p| format!("{:.3}", p.soc_start))
            .collect::<Vec<_>>()
            .join("/"),
        1e3 * b.fit_rms_kg,
        100.0 * b.nearest_net_energy_fraction,
        1e3 * b.correction_kg
    )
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
    match a.residual_fraction {
        Some(r) => println!("    residual {:.3} % of fuel energy", 100.0 * r),
        None => println!(
            "    residual unknown, terms no unit reports: {}",
            a.unknown_terms.join("; ")
        ),
    }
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

/// A spinner on stderr with the elapsed time and what is being done, for work longer than a
/// second whose steps are not counted (hidden when stderr is not a terminal).
pub fn spinner(what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new_spinner().with_message(what.to_owned());
    if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
        bar.set_style(style);
    }
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}

/// Solves the DP over `cycle` (a built-in name or a CSV path, read as the controller FMU reads
/// it) on the simplified model, optionally writing the policy and the planned trajectory (CSV);
/// returns the summary.
pub fn dp(
    dir: &Path,
    cycle: &str,
    soc0: f64,
    soc_points: usize,
    levels: usize,
    policy: Option<&Path>,
    trajectory: Option<&Path>,
) -> Result<master::optimal::DpStudy> {
    let bar = spinner(&format!(
        "the DP over {cycle}, {soc_points} SOC points × (engine off, or 4 gears × engine phase) × {levels} torque levels: three solves"
    ));
    let model = master::optimal::HybridModel::load(dir).map_err(anyhow::Error::msg)?;
    let cycle = truck::load_cycle(dir, cycle)?;
    let (result, planned) =
        master::optimal::study(&model, &cycle, soc0, soc_points, levels, policy)
            .map_err(anyhow::Error::msg)?;
    bar.finish_and_clear();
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

/// Table 1: the public-data model, the model calibrated on the conventional truck alone (the
/// hybrids' columns then predictions, not fits), and the paper; then the public model's details.
pub fn table1(
    dir: &Path,
    step: f64,
    out: &Path,
    strict: bool,
    calibrated: &ParamFile,
) -> Result<()> {
    let bar = spinner(
        "Table 1: two columns side by side, each the three trucks over FUDS through the FMUs (the hybrids charge-balanced) and a DP",
    );
    let table = master::comparison::table1(dir, step, out, calibrated, true);
    bar.finish_and_clear();
    let table = table?;
    let (public, fitted) = (&table.public, &table.calibrated);
    let mut w = csv::Writer::from_writer(Vec::new());
    for stage in &public.planned {
        w.serialize(stage)?;
    }
    write_atomically(&out.join("dp_plan.csv"), &w.into_inner()?)?;

    print_three_columns(public, fitted, calibrated);
    println!();
    print_details(public);

    let json = table.json();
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
    let label = |c: &'static str, kind: &str| format!("{kind} {c}");
    let labels: Vec<(String, &Summary)> = public
        .results()
        .into_iter()
        .map(|(l, s)| (label(l, "public"), s))
        .chain(
            fitted
                .results()
                .into_iter()
                .map(|(l, s)| (label(l, "calibrated"), s)),
        )
        .collect();
    Ok(checks::verdict(
        strict,
        labels.iter().map(|(l, s)| (l.as_str(), *s)),
    )?)
}

/// Table 1 in three columns: public data, calibrated on the conventional truck, the paper.
fn print_three_columns(public: &Comparison, fitted: &Comparison, calibrated: &ParamFile) {
    println!("Table 1 — FUDS fuel economy; hybrids charge-balanced per SAE J2711");
    let row = |label: &str, a: String, b: String, c: String| {
        println!("{label:<30} {a:>16} {b:>16} {c:>10}")
    };
    row(
        "",
        "public data".into(),
        "calibrated (*)".into(),
        "paper".into(),
    );
    let mpg = |s: &Summary| format!("{:.2}", s.reported_mpg());
    let checked = |s: &Summary| if s.trusted { "" } else { " (!)" };
    for (label, p, f, paper) in [
        (
            "conventional MPG",
            &public.conventional,
            &fitted.conventional,
            PAPER_CONVENTIONAL.0,
        ),
        (
            "rule-based MPG",
            &public.rule_based,
            &fitted.rule_based,
            PAPER_RULE_BASED.0,
        ),
        ("DP MPG", &public.dp, &fitted.dp, PAPER_DP.0),
    ] {
        row(
            label,
            format!("{}{}", mpg(p), checked(p)),
            format!("{}{}", mpg(f), checked(f)),
            format!("{paper:.2}"),
        );
    }
    let twin = |c: &Comparison| {
        c.conventional_v6
            .as_ref()
            .map_or("—".into(), |s| format!("{}{}", mpg(s), checked(s)))
    };
    row(
        "conventional with the V6 MPG",
        twin(public),
        twin(fitted),
        "—".into(),
    );
    let gain = |c: &Comparison, s: &Summary| format!("{:+.1} %", c.gain(s));
    let parts = |c: &Comparison, s: &Summary| {
        c.decomposition(s)
            .map_or("—".into(), |(d, h)| format!("{d:+.1} / {h:+.1} %"))
    };
    for (label, p, f, paper) in [
        (
            "rule-based gain",
            &public.rule_based,
            &fitted.rule_based,
            PAPER_GAINS.0,
        ),
        ("DP gain", &public.dp, &fitted.dp, PAPER_GAINS.1),
    ] {
        row(
            label,
            gain(public, p),
            gain(fitted, f),
            format!("{paper:+.1} %"),
        );
        row(
            "  V6 / hybrid system",
            parts(public, p),
            parts(fitted, f),
            "—".into(),
        );
    }
    // Beyond the paper: adaptive ECMS (causal) and the rules learned from the DP.
    for (mpg_label, gain_label, p, f) in [
        (
            "ECMS MPG (beyond the paper)",
            "ECMS gain",
            &public.ecms,
            &fitted.ecms,
        ),
        (
            "learned rules MPG (beyond)",
            "learned rules gain",
            &public.learned,
            &fitted.learned,
        ),
    ] {
        let with_check = |s: &Summary| format!("{}{}", mpg(s), checked(s));
        row(mpg_label, with_check(p), with_check(f), "—".into());
        row(gain_label, gain(public, p), gain(fitted, f), "—".into());
    }
    println!(
        "(*) calibrated on the conventional truck alone ({}): its hybrid columns are predictions, not fits.",
        calibrated.overrides().join(", ")
    );
    if public
        .results()
        .iter()
        .chain(fitted.results().iter())
        .any(|(_, s)| !s.trusted)
    {
        println!("(!) failed its own checks: see the warnings");
    }
}

/// The public model's runs in detail.
fn print_details(c: &Comparison) {
    let (conv, rb, dpr) = (&c.conventional, &c.rule_based, &c.dp);
    println!("Public-data model in detail (paper values in brackets)");
    let row = |label: &str, c: String, r: String, d: String| {
        println!("{label:<38} {c:>18} {r:>20} {d:>20}")
    };
    row("", "conventional".into(), "rule-based".into(), "DP".into());
    row(
        "MPG",
        format!("{:.2} [{:.2}]", conv.mpg, PAPER_CONVENTIONAL.0),
        format!("{:.2} [{:.2}]", rb.reported_mpg(), PAPER_RULE_BASED.0),
        format!("{:.2} [{:.2}]", dpr.reported_mpg(), PAPER_DP.0),
    );
    fn balance(s: &Summary) -> &ChargeBalance {
        s.charge_balance.as_ref().expect("a hybrid is balanced")
    }
    row(
        "fuel [gal]",
        format!("{:.4} [{:.4}]", conv.fuel_gal, PAPER_CONVENTIONAL.1),
        format!("{:.4} [{:.4}]", balance(rb).fuel_gal, PAPER_RULE_BASED.1),
        format!("{:.4} [{:.4}]", balance(dpr).fuel_gal, PAPER_DP.1),
    );
    row(
        "gain over conventional [%]",
        "—".into(),
        format!("{:+.1} [{:+.1}]", c.gain(rb), PAPER_GAINS.0),
        format!("{:+.1} [{:+.1}]", c.gain(dpr), PAPER_GAINS.1),
    );
    let raw = |s: &Summary| {
        format!(
            "{:.2} ({:+.2} %)",
            s.mpg,
            100.0 * balance(s).raw_net_energy_fraction
        )
    };
    row(
        "raw run from SOC 0.6: MPG (NEC/fuel)",
        "—".into(),
        raw(rb),
        raw(dpr),
    );
    let fit = |s: &Summary| {
        let b = balance(s);
        format!("{}, {} runs", b.method.label(), b.points.len())
    };
    row("charge balance", "—".into(), fit(rb), fit(dpr));
    let residual = |s: &Summary| {
        let b = balance(s);
        format!(
            "{:.2} g; {:+.2} %",
            1e3 * b.fit_rms_kg,
            100.0 * b.nearest_net_energy_fraction
        )
    };
    row(
        "fit RMS; nearest run's NEC/fuel",
        "—".into(),
        residual(rb),
        residual(dpr),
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
    row("max / RMS speed error [mph]", err(conv), err(rb), err(dpr));
    if let DpPlan::Study(study) = &c.dp_plan {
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
    }
    let audit = |s: &Summary| s.audit.residual_percent(3).replace(" %", "");
    row(
        "energy audit residual [% fuel]",
        audit(conv),
        audit(rb),
        audit(dpr),
    );
    let trusted = |s: &Summary| if s.trusted { "yes" } else { "NO" }.to_string();
    row(
        "passes its own checks",
        trusted(conv),
        trusted(rb),
        trusted(dpr),
    );
    row(
        "wall time [s]",
        format!("{:.2}", conv.wall_seconds),
        format!("{:.2} per run", rb.wall_seconds),
        format!(
            "{:.2} per run + DP {:.2}",
            dpr.wall_seconds,
            c.dp_plan.plan().solve_seconds
        ),
    );
    println!("DP: solved on the simplified model (1001 SOC points x modes: the engine off, or in gear 1-4 starting, held on by its minimum on time or running; x 41 torque levels) built from the FMUs' own models, replayed in closed loop through the six FMUs.");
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

/// The sensitivity study's five largest swings of each Table 1 figure.
pub fn print_sensitivity(study: &crate::sensitivity::Study) {
    let b = study.base;
    println!(
        "base: conventional {:.2} MPG, rule-based {:.2} ({:+.1} %), DP {:.2} ({:+.1} %), ECMS {:.2}, learned rules {:.2}",
        b.conventional_mpg, b.rule_based_mpg, b.rule_based_gain, b.dp_mpg, b.dp_gain, b.ecms_mpg, b.learned_mpg
    );
    for (k, (figure, _)) in b.figures().iter().enumerate() {
        let mut swings: Vec<&crate::sensitivity::Swing> = study.swings.iter().collect();
        swings.sort_by(|x, y| y.swing(k).total_cmp(&x.swing(k)));
        println!("{figure}: largest swings");
        for s in swings.iter().take(5) {
            println!(
                "  {:<38} {:.2} -> {:.2}  (swing {:.2})",
                s.name,
                s.low.figures()[k].1,
                s.high.figures()[k].1,
                s.swing(k)
            );
        }
    }
}

/// What a calibration fitted and how close it came.
pub fn print_calibration(c: &crate::calibrate::Calibration) {
    println!("calibration ({}, {} runs)", c.method, c.evaluations.len());
    for (name, value) in &c.fitted {
        println!("  {name} = {value:.6}");
    }
    for t in &c.targets {
        println!(
            "  {}: {:.4} (target {}, {:+.3} %)",
            t.name,
            c.achieved[&t.name],
            t.value,
            100.0 * c.relative_errors[&t.name]
        );
    }
}

/// The parameter table of `hevesim params`: one block per component, one line per parameter
/// (value, unit, range, description, and what a linked parameter follows).
pub fn print_parameters(list: &[master::catalog::Parameter]) {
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
            master::catalog::range_text(p),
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

/// `hevesim dp`'s result as a table: the DP from the start SOC, the rules on the same
/// simplified model, and the DP between the rules' own start and end SOC, with and without
/// the drivability penalties.
pub fn print_dp(s: &master::optimal::DpStudy, cycle: &str) {
    println!(
        "DP on the simplified hybrid over {cycle} ({} SOC points × (engine off, or 4 gears × engine phase) × {} torque levels)",
        s.dp.soc_points, s.dp.torque_levels
    );
    println!(
        "{:<36} {:>7} {:>10} {:>16} {:>7} {:>7} {:>10}",
        "", "MPG", "fuel [kg]", "SOC start → end", "shifts", "starts", "solve [s]"
    );
    let dp_row = |label: &str, d: &master::optimal::DpResult, start: f64| {
        println!(
            "{label:<36} {:>7.2} {:>10.4} {:>7.4} → {:<6.4} {:>7} {:>7} {:>10.2}",
            d.mpg, d.fuel_kg, start, d.soc_end, d.shifts, d.engine_starts, d.solve_seconds
        )
    };
    let r = &s.rules;
    dp_row("DP, back to the start SOC", &s.dp, r.soc_start);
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
                master::optimal::SOC_WINDOW.0,
                master::optimal::SOC_WINDOW.1,
                run.outside_grid_stages
            )
        })
    };
    match void(r) {
        Some(why) => println!("DP over the rules like for like: the rules' run is {why}"),
        None => println!(
            "DP over the rules like for like (same start and end SOC): {:+.1} % fuel",
            100.0 * (s.dp_at_rules_soc.fuel_kg / r.fuel_kg - 1.0)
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
                "the DP to its end SOC: {:+.1} % fuel",
                100.0 * (dp.fuel_kg / run.fuel_kg - 1.0)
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

/// `hevesim batch`'s results as a table, one row per run.
pub fn print_batch(names: &[&str], runs: &[Summary]) {
    println!(
        "{:<20} {:<13} {:<12} {:<14} {:>8} {:>10} {:>9} {:>8}",
        "run", "truck", "strategy", "cycle", "MPG", "fuel [kg]", "SOC end", "checks"
    );
    for (name, s) in names.iter().zip(runs) {
        let cycle = Path::new(&s.cycle)
            .file_name()
            .map_or(s.cycle.clone(), |f| f.to_string_lossy().into_owned());
        let soc = if s.soc_end.is_finite() {
            format!("{:.4}", s.soc_end)
        } else {
            "—".into()
        };
        println!(
            "{:<20} {:<13} {:<12} {:<14} {:>8.2} {:>10.4} {:>9} {:>8}",
            name,
            s.truck.name(),
            s.strategy.name(),
            cycle,
            s.reported_mpg(),
            s.reported_fuel_kg(),
            soc,
            if s.trusted { "pass" } else { "FAIL" }
        );
    }
}

/// The designs of a sweep, one per line, as `hevesim sweep --dry-run` lists them.
pub fn print_designs(plan: &master::sweep::Plan) {
    for (i, d) in plan.designs.iter().enumerate() {
        let values: Vec<String> = d
            .values
            .iter()
            .map(|(n, x)| format!("{n}={}", master::catalog::number(*x)))
            .chain(d.units.iter().map(|(c, u)| format!("{c}={u}")))
            .collect();
        println!("{i:>5}  {}", values.join("  "));
    }
}

/// A finished sweep's best design per cycle and strategy, and the size of its fronts.
pub fn print_sweep(c: &master::sweep::Collected) {
    use master::sweep::table::Row;
    println!(
        "{:<10} {:<12} {:>7} {:>9} {:>10} {:>8} {:>8}  best design (highest trusted MPG)",
        "cycle", "strategy", "results", "untrusted", "best MPG", "front 1", "front 2"
    );
    let mut groups: Vec<(String, String)> = Vec::new();
    for r in &c.rows {
        let g = (r.cycle.clone(), r.strategy.name());
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    for (cycle, strategy) in groups {
        let rows: Vec<&Row> = c
            .rows
            .iter()
            .filter(|r| r.cycle == cycle && r.strategy.name() == strategy)
            .collect();
        let best = rows
            .iter()
            .filter(|r| r.trusted())
            .max_by(|a, b| a.mpg().unwrap_or(0.0).total_cmp(&b.mpg().unwrap_or(0.0)));
        let design = best.map_or("—".to_string(), |r| {
            r.values
                .iter()
                .map(|(n, x)| format!("{n}={}", master::catalog::number(*x)))
                .chain(r.units.iter().map(|(c, u)| format!("{c}={u}")))
                .collect::<Vec<_>>()
                .join(" ")
        });
        println!(
            "{:<10} {:<12} {:>7} {:>9} {:>10} {:>8} {:>8}  {design}",
            cycle,
            strategy,
            rows.len(),
            rows.iter().filter(|r| !r.trusted()).count(),
            best.and_then(|r| r.mpg())
                .map_or("—".into(), |m| format!("{m:.2}")),
            rows.iter().filter(|r| r.pareto_launch).count(),
            rows.iter().filter(|r| r.pareto_pack).count(),
        );
    }
    println!("front 1: fuel vs 0-60 mph time; front 2: fuel vs pack energy");
    if c.missing > 0 {
        println!("{} tasks have no result yet", c.missing);
    }
}

/// The contract as a terminal table: one block per component.
pub fn print_contract(contract: &master::contract::Contract) {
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
            master::contract::Missing::Refused => "required",
            master::contract::Missing::AuditTerm { .. } => "optional",
            master::contract::Missing::Skipped { .. } => "linked",
            master::contract::Missing::CopyKeepsBuiltIn { .. } => "copied",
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
