//! Charge-balanced fuel economy of a hybrid, as SAE J2711 (heavy-duty HEVs) and J1711 define it.
//!
//! A hybrid's fuel over a cycle depends on how much charge it borrowed from or lent to its
//! battery. J2711 counts a test as charge sustaining when the net energy change of the battery
//! (NEC) is within 1 % of the fuel energy; otherwise the fuel is corrected to zero NEC by the
//! linear regression of fuel on NEC over tests that start from different states of charge and
//! bracket zero. Here the start SOCs are found by a bracketing search (expand until the NEC
//! changes sign, then regula falsi inside the bracket), at least three runs are regressed, and
//! the result says which method gave it and with what residual: an unbracketed search is
//! reported as an extrapolation, never as converged.
//!
//! NEC is the change of the energy stored in the pack, −∫ V_oc·I dt (positive when charged), as
//! the battery FMU integrates it; J2711's terminal-energy form differs by the pack's I²R losses.

use super::{RunSpec, Summary};
use crate::truck;
use crate::units;
use cosim::simulate::RunError;
use serde::Serialize;

/// J2711: a run is charge sustaining when |NEC| is within this fraction of its fuel energy.
pub const J2711_TOLERANCE: f64 = 0.01;

/// The fewest runs a regression takes (J2711 asks for at least three).
pub const MIN_POINTS: usize = 3;

/// The most runs one charge balance makes before giving up on a bracket.
pub const MAX_RUNS: usize = 8;

/// Start SOCs are searched within the pack's usable range, its `battery.soc_min` to
/// `soc_max` ([`soc_window`]); this one (the built-in packs' defaults) for a pack that
/// declares none.
const DEFAULT_SOC_WINDOW: (f64, f64) = (0.3, 0.9);

/// The start SOCs a charge balance of `spec` may try: its pack's `soc_min` to `soc_max` as the
/// run sets them, or [`DEFAULT_SOC_WINDOW`] for a pack without them.
pub fn soc_window(spec: &RunSpec) -> (f64, f64) {
    let value =
        |name: &str| truck::real_value(name, spec.truck, &spec.overrides, &spec.fmu_dir).ok();
    match (value("battery.soc_min"), value("battery.soc_max")) {
        (Some(lo), Some(hi)) if lo < hi => (lo, hi),
        _ => DEFAULT_SOC_WINDOW,
    }
}

/// The smallest move of the start SOC between runs: closer points make a regression of noise.
const MIN_SOC_MOVE: f64 = 0.005;

/// One run of the regression.
#[derive(Debug, Clone, Serialize)]
pub struct BalancePoint {
    pub soc_start: f64,
    pub soc_end: f64,
    /// Net energy change of the pack [J], positive when it ends fuller.
    pub net_energy: f64,
    /// NEC over the run's fuel energy [1].
    pub net_energy_fraction: f64,
    pub fuel_kg: f64,
    /// Whether the run passed its own checks (audit and tracking).
    pub trusted: bool,
}

/// How the charge-balanced figure was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BalanceMethod {
    /// J2711 regression over runs whose NEC brackets zero: fuel interpolated to NEC = 0.
    Regression,
    /// No start SOC in the window gave the other sign of NEC: the regression's intercept lies
    /// outside its points, an extrapolation, and the result is not trusted.
    Extrapolated,
}

impl BalanceMethod {
    /// The method in a word, as tables print it.
    pub fn label(self) -> &'static str {
        match self {
            BalanceMethod::Regression => "regression",
            BalanceMethod::Extrapolated => "EXTRAPOLATED",
        }
    }
}

/// The charge-balanced result of a hybrid over a cycle.
#[derive(Debug, Clone, Serialize)]
pub struct ChargeBalance {
    pub method: BalanceMethod,
    /// Fuel at zero net battery energy change [kg], and the same in US gallons.
    pub fuel_kg: f64,
    pub fuel_gal: f64,
    /// Fuel economy at zero net battery energy change [mi/US gal].
    pub mpg: f64,
    /// Charge-balanced minus raw fuel [kg] (the raw run is the one from the asked start SOC).
    pub correction_kg: f64,
    /// The raw run's NEC over its fuel energy [1], and whether J2711 counts it as charge
    /// sustaining on its own (|NEC| ≤ 1 % of the fuel energy).
    pub raw_net_energy_fraction: f64,
    pub raw_within_j2711: bool,
    /// Slope of the regression: fuel per stored energy [kg/MJ].
    pub slope_kg_per_mj: f64,
    /// RMS distance of the runs from the regression line [kg] — the fit's residual.
    pub fit_rms_kg: f64,
    /// The run nearest to zero NEC: its NEC over fuel energy [1].
    pub nearest_net_energy_fraction: f64,
    /// Every run of the regression, in the order they were made.
    pub points: Vec<BalancePoint>,
}

impl ChargeBalance {
    /// Whether the figure can be defended: a bracketed regression of trusted runs.
    pub fn trusted(&self) -> bool {
        self.method == BalanceMethod::Regression && self.points.iter().all(|p| p.trusted)
    }
}

/// The run's NEC as a balance point.
fn point(s: &Summary) -> BalancePoint {
    BalancePoint {
        soc_start: s.soc_start,
        soc_end: s.soc_end,
        net_energy: s.net_battery_energy,
        net_energy_fraction: s.net_battery_energy / s.audit.fuel_energy.max(1.0),
        fuel_kg: s.fuel_kg,
        trusted: s.trusted,
    }
}

/// The result to report for `spec`: a hybrid charge-balanced unless `raw` is asked for, any
/// other truck its single run.
pub fn reported(spec: &RunSpec, raw: bool) -> Result<Summary, RunError> {
    if spec.truck == truck::Truck::Hybrid && !raw {
        charge_balanced(spec)
    } else {
        super::run(spec)
    }
}

/// Runs `spec` from its start SOC (the raw run, returned with the balance attached) and from
/// as many other start SOCs as J2711's regression needs.
pub fn charge_balanced(spec: &RunSpec) -> Result<Summary, RunError> {
    let mut raw = super::run(spec)?;
    let window = soc_window(spec);
    let balance = search(&raw, window, |soc| {
        let mut s = spec.clone();
        s.soc_initial = soc;
        s.output = None;
        s.stage_log = None;
        // The raw run showed its progress and said what it had to say before it ran.
        s.progress = false;
        // It starts off the DP plan's SOC on purpose: its replay leaving the plan for the
        // policy's table is the policy at work, not a failed check.
        super::run(&s).map(|mut run| {
            run.trusted = run.trusted_but_for_the_plan;
            run
        })
    })?;
    if !balance.trusted() {
        raw.warn(match balance.method {
            BalanceMethod::Extrapolated => format!(
                "no start SOC in {:.2}–{:.2} brought the net battery energy to the other sign in {} runs: the charge-balanced fuel is extrapolated",
                window.0, window.1, balance.points.len()
            ),
            BalanceMethod::Regression => "a run of the charge balance failed its own checks".into(),
        });
    }
    raw.charge_balance = Some(balance);
    Ok(raw)
}

/// The bracketing search and regression from the raw run `first`, its start SOCs within
/// `window`; `run_from` runs the same truck and cycle from another start SOC.
pub fn search(
    first: &Summary,
    window: (f64, f64),
    mut run_from: impl FnMut(f64) -> Result<Summary, RunError>,
) -> Result<ChargeBalance, RunError> {
    let mut points = vec![point(first)];
    let mut run = |soc: f64, points: &mut Vec<BalancePoint>| -> Result<(), RunError> {
        points.push(point(&run_from(soc)?));
        Ok(())
    };
    // Expand: move the start SOC toward where the run ended (a charge-depleting run starts
    // lower next time), doubling the move until the NEC changes sign.
    let mut step = first.soc_end - first.soc_start;
    if step.abs() < MIN_SOC_MOVE {
        step = MIN_SOC_MOVE.copysign(first.net_battery_energy);
    }
    while bracket(&points).is_none() && points.len() < MAX_RUNS {
        let last = points.last().expect("the raw run").soc_start;
        let next = (last + step).clamp(window.0, window.1);
        if (next - last).abs() < 1e-9 {
            break;
        }
        run(next, &mut points)?;
        step *= 2.0;
    }
    // Inside the bracket: regula falsi on NEC(start SOC) until there are enough points and one
    // is within J2711's tolerance.
    while let Some((lo, hi)) = bracket(&points) {
        let enough = points.len() >= MIN_POINTS
            && nearest(&points).net_energy_fraction.abs() <= J2711_TOLERANCE;
        if enough || points.len() >= MAX_RUNS {
            break;
        }
        let (a, b) = (&points[lo], &points[hi]);
        let guess = a.soc_start
            - a.net_energy * (b.soc_start - a.soc_start) / (b.net_energy - a.net_energy);
        // Keep the new point off the bracket's ends so the regression gets a distinct run.
        let margin = 0.1 * (b.soc_start - a.soc_start).abs();
        let (low, high) = (
            a.soc_start.min(b.soc_start) + margin,
            a.soc_start.max(b.soc_start) - margin,
        );
        // max then min, not clamp: a run whose SOC is NaN must not panic the search.
        run(guess.max(low).min(high), &mut points)?;
    }
    let method = if bracket(&points).is_some() {
        BalanceMethod::Regression
    } else {
        BalanceMethod::Extrapolated
    };
    let (intercept, slope, rms) = regression(&points);
    let fuel_gal = units::gallons(intercept);
    Ok(ChargeBalance {
        method,
        fuel_kg: intercept,
        fuel_gal,
        mpg: first.miles / fuel_gal,
        correction_kg: intercept - first.fuel_kg,
        raw_net_energy_fraction: points[0].net_energy_fraction,
        raw_within_j2711: points[0].net_energy_fraction.abs() <= J2711_TOLERANCE,
        slope_kg_per_mj: slope * 1e6,
        fit_rms_kg: rms,
        nearest_net_energy_fraction: nearest(&points).net_energy_fraction,
        points,
    })
}

/// The closest pair of runs with NEC of opposite signs (or one at zero), as indices.
fn bracket(points: &[BalancePoint]) -> Option<(usize, usize)> {
    let mut best: Option<(usize, usize, f64)> = None;
    for (i, a) in points.iter().enumerate() {
        for (j, b) in points.iter().enumerate().skip(i + 1) {
            if a.net_energy * b.net_energy <= 0.0 {
                let width = (a.soc_start - b.soc_start).abs();
                if best.is_none_or(|(_, _, w)| width < w) {
                    best = Some((i, j, width));
                }
            }
        }
    }
    best.map(|(i, j, _)| (i, j))
}

fn nearest(points: &[BalancePoint]) -> &BalancePoint {
    points
        .iter()
        .min_by(|a, b| a.net_energy.abs().total_cmp(&b.net_energy.abs()))
        .expect("at least the raw run")
}

/// Least squares fuel = intercept + slope · NEC: (intercept [kg], slope [kg/J], RMS residual
/// [kg]). One point, or points at one NEC, give that fuel with no slope.
fn regression(points: &[BalancePoint]) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.net_energy).sum::<f64>() / n;
    let my = points.iter().map(|p| p.fuel_kg).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.net_energy - mx).powi(2)).sum();
    let sxy: f64 = points
        .iter()
        .map(|p| (p.net_energy - mx) * (p.fuel_kg - my))
        .sum();
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let intercept = my - slope * mx;
    let rms = (points
        .iter()
        .map(|p| (p.fuel_kg - intercept - slope * p.net_energy).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    (intercept, slope, rms)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(net_energy: f64, fuel_kg: f64) -> BalancePoint {
        BalancePoint {
            soc_start: 0.6 - net_energy * 1e-8,
            soc_end: 0.6,
            net_energy,
            net_energy_fraction: net_energy / 8.5e7,
            fuel_kg,
            trusted: true,
        }
    }

    #[test]
    fn the_regression_recovers_a_line_and_its_intercept() {
        // 0.0233 kg of diesel per MJ stored is about what the truck's engine-and-motor path
        // costs; the fit must find any exact line exactly.
        let line = |e: f64| 1.95 + 0.0233e-6 * e;
        let pts = [p(-4e5, line(-4e5)), p(1e5, line(1e5)), p(3e5, line(3e5))];
        let (a, b, rms) = regression(&pts);
        assert!((a - 1.95).abs() < 1e-12 && (b - 0.0233e-6).abs() < 1e-15 && rms < 1e-12);
    }

    #[test]
    fn a_bracket_needs_opposite_signs_and_is_the_narrowest() {
        assert_eq!(bracket(&[p(-1e5, 2.0), p(-2e5, 2.0)]), None);
        assert_eq!(
            bracket(&[p(-3e5, 2.0), p(-1e5, 2.0), p(2e5, 2.0)]),
            Some((1, 2))
        );
    }
}
