//! Causal strategies run forward on the DP's own simplified model — the paper's rules, adaptive
//! ECMS and the rules learned from the DP: the benchmarks the DP must beat on equal terms (same
//! stages, controls, battery, penalties and final SOC).

use super::problem::Demand;
use super::{HybridDp, HybridModel, Phase};
use dp::Problem;
use fmu_controller::ecms::{Ecms, EcmsParams};
use fmu_controller::{split, ChargeFlag, LearnedRules, ShiftSchedule, Shifter, Thresholds};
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

/// A stage as a strategy sees it.
struct Stage<'a> {
    k: usize,
    d: &'a Demand,
    soc: f64,
    /// The motor's power window now [W].
    p_m_max: f64,
    p_m_min: f64,
    /// Whether the engine ran in the stage before.
    running: bool,
    /// The DP mode of the engine on in this stage's gear: starting, or running on.
    on_mode: usize,
}

/// What a strategy asks for in a stage.
enum Ask {
    /// This engine power [W] (0: the engine off); the nearest torque level is applied.
    EnginePower(f64),
    /// This torque level (0: the engine off).
    Level(usize),
}

/// Runs a causal strategy over `problem`'s stages from `soc0`: the shift schedule picks the
/// gear, `decide` the engine, the engine stays on for `min_on_time` once started (as in the
/// controller FMU), and where the battery cannot do what it asks, the other choice is taken.
fn forward(
    problem: &HybridDp,
    model: &HybridModel,
    thresholds: &Thresholds,
    min_on_time: f64,
    soc0: f64,
    mut decide: impl FnMut(&Stage) -> Ask,
) -> SimplifiedRun {
    let ratios = RatioSet::Hybrid.ratios();
    let mut shifter = Shifter::new(ShiftSchedule::default(), 1);
    let (mut on_since, mut last_gear, mut last_on): (Option<f64>, u8, bool) = (None, 1, false);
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
    let th = thresholds;
    for (k, d) in problem.demand.iter().enumerate() {
        let t = k as f64 * problem.dt;
        let pedal = (d.pinion_power / (th.p_e_max + th.p_m_max)).clamp(0.0, 1.0);
        let gear = shifter.update(t, d.output_speed, &ratios, pedal, d.speed);
        let (t_min, t_max) = model.motor.envelope(d.motor_speed);
        let g = gear as usize - 1;
        let stage = Stage {
            k,
            d,
            soc,
            p_m_max: th.p_m_max.min(t_max * d.motor_speed.max(10.0)),
            p_m_min: th.p_m_min.max(t_min * d.motor_speed),
            running: last_on,
            on_mode: problem.mode_of(Phase::On {
                gear: g,
                stage: if last_on { usize::MAX } else { 1 },
            }),
        };
        let on_mode = stage.on_mode;
        let ask = decide(&stage);
        let wanted = match ask {
            Ask::EnginePower(p) => p > 0.0,
            Ask::Level(u) => u > 0,
        };
        on_since = match on_since {
            Some(since) if !wanted && t - since >= min_on_time => None,
            Some(since) => Some(since),
            None if wanted => Some(t),
            None => None,
        };
        // The engine torque level asked for, or the one whose power is nearest the power asked
        // for, among those the battery can take (a running engine also has its closed throttle,
        // all it has while braking or standing).
        let engine = || {
            let target = match ask {
                Ask::Level(u) if u > 0 => problem
                    .action(k, on_mode, u)
                    .map(|a| a.engine_torque * a.engine_speed),
                Ask::EnginePower(p) => Some(p),
                Ask::Level(_) => Some(0.0),
            }?;
            (0..problem.levels())
                .filter_map(|u| {
                    let a = problem.action(k, on_mode, u)?;
                    let next = problem.step(k, on_mode, u, soc)?;
                    Some(((a.engine_torque * a.engine_speed - target).abs(), u, next))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, u, next)| (u, true, next))
        };
        let electric = || problem.step(k, 0, 0, soc).map(|n| (0, false, n));
        let (preferred, other) = if on_since.is_some() {
            (engine(), electric())
        } else {
            (electric(), engine())
        };
        run.overridden_stages += (preferred.is_none() && other.is_some()) as usize;
        let Some((u, on, (soc_next, cost))) = preferred.or(other) else {
            run.infeasible_stages += 1;
            continue;
        };
        if on && on_since.is_none() {
            on_since = Some(t);
        } else if !on {
            on_since = None;
        }
        let mode = if on { on_mode } else { 0 };
        run.fuel_kg += problem.action(k, mode, u).map_or(0.0, |a| a.fuel);
        run.cost_kg += cost;
        if on && last_on && gear != last_gear {
            run.shifts += 1;
            run.cost_kg += problem.penalties().shift;
        }
        if on && !last_on {
            run.engine_starts += 1;
            run.cost_kg += problem.penalties().start;
        }
        (last_gear, last_on) = (gear, on);
        soc = soc_next;
    }
    run.soc_end = soc;
    run.mpg = crate::truck::mpg(problem.distance, run.fuel_kg);
    run
}

/// The paper's rule table over `problem`'s stages from `soc0`: [`split`] gives the engine
/// power, the charge flag its hysteresis.
pub fn rule_based(
    problem: &HybridDp,
    model: &HybridModel,
    thresholds: &Thresholds,
    min_on_time: f64,
    soc0: f64,
) -> SimplifiedRun {
    let mut flag = ChargeFlag(false);
    forward(problem, model, thresholds, min_on_time, soc0, |s| {
        let charging = flag.update(s.soc, thresholds);
        Ask::EnginePower(split(s.d.pinion_power, charging, thresholds, s.p_m_max, s.p_m_min).p_e)
    })
}

/// The rules learned from the DP (the controller's `learned` strategy) over `problem`'s
/// stages from `soc0`.
pub fn learned(
    problem: &HybridDp,
    model: &HybridModel,
    thresholds: &Thresholds,
    rules: &LearnedRules,
    min_on_time: f64,
    soc0: f64,
) -> SimplifiedRun {
    forward(problem, model, thresholds, min_on_time, soc0, |s| {
        let p = s.d.pinion_power;
        Ask::EnginePower(
            if p > 0.0 && (rules.engine_wanted(p, s.d.speed, s.soc) || p > s.p_m_max) {
                rules
                    .engine_power(p, s.soc)
                    .max(p - s.p_m_max)
                    .min(thresholds.p_e_max)
            } else {
                0.0
            },
        )
    })
}

/// Adaptive ECMS (the controller's `ecms` strategy) over `problem`'s stages from `soc0`: in each
/// stage the torque level of least fuel + s × electrical energy (charging at the strategy's
/// charge efficiency, a start penalty while the engine is off), s adapted on the SOC error.
pub fn ecms(
    problem: &HybridDp,
    model: &HybridModel,
    thresholds: &Thresholds,
    params: &EcmsParams,
    min_on_time: f64,
    soc0: f64,
) -> SimplifiedRun {
    let mut memory = Ecms::default();
    let lhv = model.engine.params().fuel_lhv;
    forward(problem, model, thresholds, min_on_time, soc0, |st| {
        let s = memory.factor(params, st.soc, problem.dt);
        let cost = |u: usize| -> Option<f64> {
            let mode = if u > 0 { st.on_mode } else { 0 };
            let a = problem.action(st.k, mode, u)?;
            problem.step(st.k, mode, u, st.soc)?;
            let e = a.electrical_power;
            let e = if e < 0.0 {
                e * params.charge_efficiency
            } else {
                e
            };
            let start = if u > 0 && !st.running {
                params.start_penalty
            } else {
                0.0
            };
            Some(a.cost + (s * e + start) * problem.dt / lhv)
        };
        let best = (0..problem.levels())
            .filter_map(|u| Some((cost(u)?, u)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map_or(0, |(_, u)| u);
        Ask::Level(best)
    })
}
