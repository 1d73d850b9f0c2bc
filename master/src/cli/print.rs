//! What the truck commands print and write.

use master::run::charge_balance::ChargeBalance;
use master::run::{RunSpec, Summary};
use master::truck::{Strategy, Truck};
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
        "  shifts {} gear to gear ({} timed out before the gear synchronised, {} dropped by a neutral command), engagements from neutral {}, engine starts {}",
        s.shifts, s.shifts_timed_out, s.shifts_dropped, s.engagements, s.engine_starts
    );
    if s.strategy == master::truck::Strategy::Dp {
        let parted = s.dp_parted_at.map_or_else(
            || "never left it".to_string(),
            |k| format!("left it at stage {k} (t = {k} s)"),
        );
        println!(
            "  DP replay      {} stages on its plan; {parted}",
            s.dp_plan_stages
        );
    }
    let o = &s.operation;
    println!(
        "  shifting        {:.1} s in all, clutch slip {:.3} MJ; converter loss {:.2} MJ",
        o.shift_seconds,
        s.audit.shift_losses / 1e6,
        o.converter_loss_energy / 1e6
    );
    let above = |speed: Option<f64>, seconds: Option<f64>, what: &str| match (speed, seconds) {
        (Some(rpm), Some(t)) => format!("{t:.1} s above {what} ({rpm:.0} rpm)"),
        _ => format!("its {what} not declared"),
    };
    println!(
        "  engine          BSFC {:.0} g/kWh (fuel over positive brake work); {}, {}",
        o.engine_bsfc_g_per_kwh,
        above(
            o.engine_governed_speed_rpm,
            o.engine_seconds_above_governed_speed,
            "its governed speed, the map's end"
        ),
        above(
            o.engine_high_idle_rpm,
            o.engine_seconds_above_high_idle,
            "high idle"
        )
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

pub fn spec(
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
