//! The paper's rule-based strategy run forward on the DP's own simplified model: the benchmark
//! the DP must beat on equal terms (same stages, controls, battery, penalties and final SOC).

use super::problem::mode;
use super::{HybridDp, HybridModel};
use dp::Problem;
use fmu_controller::{split, ChargeFlag, ShiftSchedule, Shifter, Thresholds};
use fmu_driveline::RatioSet;

/// A forward run of a strategy over the simplified model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SimplifiedRun {
    pub soc_start: f64,
    pub soc_end: f64,
    pub fuel_kg: f64,
    /// Miles per US gallon of diesel.
    pub mpg: f64,
    /// Fuel plus the shift, start and shortfall penalties: the DP's objective [kg].
    pub cost_kg: f64,
    pub shifts: usize,
    pub engine_starts: usize,
    /// Stages where the battery could not do what the rules asked, so the engine was started
    /// (or stopped) against them.
    pub overridden_stages: usize,
    /// Stages where nothing the model allows was within the battery's limits: the run is void.
    pub infeasible_stages: usize,
}

/// The rules' state between stages.
struct RuleState {
    shifter: Shifter,
    flag: ChargeFlag,
    on_since: Option<f64>,
    gear: u8,
    on: bool,
}

/// Runs the rule table over `problem`'s stages from `soc0`: the shift schedule picks the gear,
/// [`split`] the engine power, and the engine torque level nearest that power is applied (the
/// engine stays on for `min_on_time` once started, as in the controller FMU).
pub fn rule_based(
    problem: &HybridDp,
    model: &HybridModel,
    thresholds: &Thresholds,
    min_on_time: f64,
    soc0: f64,
) -> SimplifiedRun {
    let ratios = RatioSet::Hybrid.ratios();
    let mut st = RuleState {
        shifter: Shifter::new(ShiftSchedule::default(), 1),
        flag: ChargeFlag(false),
        on_since: None,
        gear: 1,
        on: false,
    };
    let mut run = SimplifiedRun {
        soc_start: soc0,
        soc_end: soc0,
        fuel_kg: 0.0,
        mpg: 0.0,
        cost_kg: 0.0,
        shifts: 0,
        engine_starts: 0,
        overridden_stages: 0,
        infeasible_stages: 0,
    };
    let mut soc = soc0;
    for (k, d) in problem.demand.iter().enumerate() {
        let t = k as f64 * problem.dt;
        let th = thresholds;
        let pedal = (d.pinion_power / (th.p_e_max + th.p_m_max)).clamp(0.0, 1.0);
        let gear = st
            .shifter
            .update(t, d.output_speed, &ratios, pedal, d.speed);
        let (t_min, t_max) = model.motor.envelope(d.motor_speed);
        let p_m_max = th.p_m_max.min(t_max * d.motor_speed.max(10.0));
        let p_m_min = th.p_m_min.max(t_min * d.motor_speed);
        let charging = st.flag.update(soc, th);
        let s = split(d.pinion_power, charging, th, p_m_max, p_m_min);
        let wanted = s.p_e > 0.0;
        st.on_since = match st.on_since {
            Some(since) if !wanted && t - since >= min_on_time => None,
            Some(since) => Some(since),
            None if wanted => Some(t),
            None => None,
        };
        let g = gear as usize - 1;
        // The engine torque level whose power is nearest the rules' engine power, among those
        // the battery can take (none while braking or standing).
        let engine = || {
            (1..problem.levels())
                .filter_map(|u| {
                    let a = problem.action(k, g, u)?;
                    let next = problem.step(k, mode(g, true), u, soc)?;
                    Some(((a.engine_torque * a.engine_speed - s.p_e).abs(), u, next))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, u, next)| (u, true, next))
        };
        let electric = || {
            problem
                .step(k, mode(g, false), 0, soc)
                .map(|n| (0, false, n))
        };
        // Where the battery cannot do what the rules say, the other choice is taken.
        let (preferred, other) = if st.on_since.is_some() {
            (engine(), electric())
        } else {
            (electric(), engine())
        };
        run.overridden_stages += (preferred.is_none() && other.is_some()) as usize;
        let Some((u, on, (soc_next, cost))) = preferred.or(other) else {
            run.infeasible_stages += 1;
            continue;
        };
        if on && st.on_since.is_none() {
            st.on_since = Some(t);
        } else if !on {
            st.on_since = None;
        }
        run.fuel_kg += problem.action(k, g, u).map_or(0.0, |a| a.fuel);
        run.cost_kg += cost;
        if gear != st.gear {
            run.shifts += 1;
            run.cost_kg += problem.penalties().shift;
        }
        if on && !st.on {
            run.engine_starts += 1;
            run.cost_kg += problem.penalties().start;
        }
        (st.gear, st.on) = (gear, on);
        soc = soc_next;
    }
    run.soc_end = soc;
    run.mpg = crate::truck::mpg(problem.distance, run.fuel_kg);
    run
}
