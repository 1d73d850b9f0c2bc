//! Causal strategies run forward on the DP's own simplified model — the paper's rules, adaptive
//! ECMS and the rules learned from the DP: the benchmarks the DP must beat on equal terms (same
//! stages, controls, battery, penalties and final SOC).

use super::problem::Demand;
use super::{HybridDp, HybridModel, Phase};
use dp::Problem;
use fmu_controller::ecms::{Ecms, EcmsParams};
use fmu_controller::{split, ChargeFlag, Shifter};

/// A forward run of a strategy over the simplified model.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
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
    /// The energy the truck falls short of the cycle's demand by [J], as the DP counts it.
    pub shortfall_j: f64,
    /// Stages where the battery could not do what the rules asked, so the engine was started
    /// (or stopped) against them.
    pub overridden_stages: usize,
    /// Stages where nothing the model allows was within the battery's limits: the run is void.
    pub infeasible_stages: usize,
    /// Stages that ended with the SOC outside the model's SOC grid, where it has no pack (it
    /// holds the grid's end there): the run is void, as a comparison with the DP.
    pub outside_grid_stages: usize,
    /// The DP mode and control of every stage: a trajectory the DP could have taken.
    #[serde(skip)]
    pub decisions: Vec<(usize, usize)>,
}

/// A stage as a strategy sees it.
struct Stage<'a> {
    k: usize,
    d: &'a Demand,
    /// The controller's power request ([`HybridDp::request`]) [W].
    request: f64,
    soc: f64,
    /// The motor's power window now [W].
    p_m_max: f64,
    p_m_min: f64,
    /// Whether the engine ran in the stage before.
    running: bool,
    /// The DP mode of the engine on in this stage's gear: starting, in the stages the minimum
    /// on time holds it, or running on.
    on_mode: usize,
    /// The DP mode of the engine running on in this gear, past its start: what a strategy that
    /// prices the engine by its steady map (ECMS, as in the controller) sees.
    running_mode: usize,
}

/// What a strategy asks for in a stage.
enum Ask {
    /// This engine power [W] (0: the engine off); the nearest torque level is applied.
    EnginePower(f64),
    /// The power of this torque level of the engine running on (0: the engine off).
    Level(usize),
}

impl SimplifiedRun {
    /// A run of `stages` stages from `soc0`, nothing done yet.
    fn starting(soc0: f64, stages: usize) -> SimplifiedRun {
        SimplifiedRun {
            soc_start: soc0,
            soc_end: soc0,
            fuel_kg: 0.0,
            mpg: 0.0,
            cost_kg: 0.0,
            shifts: 0,
            engine_starts: 0,
            shortfall_j: 0.0,
            overridden_stages: 0,
            infeasible_stages: 0,
            outside_grid_stages: 0,
            decisions: Vec::with_capacity(stages),
        }
    }
}

/// Runs a causal strategy over `problem`'s stages from `soc0`, as the controller FMU runs it:
/// the controller's power request of each stage ([`HybridDp::request`]: the shafts' power of
/// the way the truck runs when the stage begins), the controller's shift schedule on its own
/// gear ratios, `decide` the engine, which stays on for the controller's minimum on time once
/// started and passes through the DP's start and spin-up stages as the DP's plan does; where
/// the battery cannot do what it asks, the other choice is taken.
fn forward(
    problem: &HybridDp,
    model: &HybridModel,
    soc0: f64,
    mut decide: impl FnMut(&Stage) -> Ask,
) -> SimplifiedRun {
    let plant = &model.controller_plant;
    let full_pedal = plant.engine_max_power + plant.motor_max_power;
    let min_on_time = model.controller.engine_min_on_time;
    let mut shifter = Shifter::new(model.schedule.clone(), 1);
    let mut on_since: Option<f64> = None;
    // The gear and the stages since the start of the engine in the stage before (0: off), and
    // its gear index and torque level while it ran.
    let (mut last_gear, mut on_stages) = (1u8, 0usize);
    let mut running_at: Option<(usize, usize)> = None;
    let mut run = SimplifiedRun::starting(soc0, problem.demand.len());
    let mut soc = soc0;
    for (k, d) in problem.demand.iter().enumerate() {
        let t = k as f64 * problem.dt;
        let request = problem.request(k, running_at);
        let pedal = (request / full_pedal).clamp(0.0, 1.0);
        let gear = shifter.update(t, d.output_speed, &plant.ratios, pedal, d.speed);
        let (t_min, t_max) = model.motor.envelope(d.motor_speed);
        let g = usize::from(gear.clamp(1, 4)) - 1;
        let running = on_stages > 0;
        let stage = Stage {
            k,
            d,
            request,
            soc,
            p_m_max: plant
                .motor_max_power
                .min(t_max * d.motor_speed.max(model.controller.min_conversion_speed)),
            p_m_min: plant.motor_min_power.max(t_min * d.motor_speed),
            running,
            on_mode: problem.mode_of(Phase::On {
                gear: g,
                stage: on_stages + 1,
            }),
            running_mode: problem.mode_of(Phase::On {
                gear: g,
                stage: usize::MAX,
            }),
        };
        let (on_mode, running_mode) = (stage.on_mode, stage.running_mode);
        let ask = decide(&stage);
        let wanted = match ask {
            Ask::EnginePower(p) => p > 0.0,
            Ask::Level(u) => u > 0,
        };
        on_since = fmu_controller::held_on(on_since, t, wanted, min_on_time);
        // The engine torque level asked for, or the one whose power is nearest the power asked
        // for, among those the battery can take (a running engine also has its closed throttle,
        // all it has while braking or standing).
        let engine = || {
            let target = match ask {
                Ask::Level(u) if u > 0 => problem
                    .action(k, running_mode, u)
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
            run.decisions.push((0, 0));
            continue;
        };
        if on && on_since.is_none() {
            on_since = Some(t);
        } else if !on {
            on_since = None;
        }
        let mode = if on { on_mode } else { 0 };
        run.decisions.push((mode, u));
        run.fuel_kg += problem.action(k, mode, u).map_or(0.0, |a| a.fuel);
        run.cost_kg += cost;
        run.shortfall_j += problem.shortfall(k, mode, u, soc);
        if on && running && gear != last_gear {
            run.shifts += 1;
            run.cost_kg += problem.penalties().shift;
        }
        if on && !running {
            run.engine_starts += 1;
            run.cost_kg += problem.penalties().start;
        }
        last_gear = gear;
        on_stages = if on { on_stages + 1 } else { 0 };
        running_at = on.then_some((g, u));
        run.outside_grid_stages += !problem.holds(soc_next) as usize;
        soc = soc_next;
    }
    run.soc_end = soc;
    run.mpg = crate::units::mpg(problem.distance, run.fuel_kg);
    run
}

/// The paper's rule table over `problem`'s stages from `soc0`, with the controller's
/// thresholds: [`split`] gives the engine power, the charge flag its hysteresis.
pub fn rule_based(problem: &HybridDp, model: &HybridModel, soc0: f64) -> SimplifiedRun {
    let thresholds = &model.controller.thresholds;
    let p_e_max = model.controller_plant.engine_max_power;
    let mut flag = ChargeFlag(false);
    forward(problem, model, soc0, |s| {
        let charging = flag.update(s.soc, thresholds);
        let p = s.request;
        Ask::EnginePower(split(p, charging, thresholds, p_e_max, s.p_m_max, s.p_m_min).p_e)
    })
}

/// The rules learned from the DP (the controller's `learned` strategy, its law and its caps)
/// over `problem`'s stages from `soc0`.
pub fn learned(problem: &HybridDp, model: &HybridModel, soc0: f64) -> SimplifiedRun {
    let rules = &model.controller.learned;
    let p_e_max = model.controller_plant.engine_max_power;
    forward(problem, model, soc0, |s| {
        let p = s.request;
        Ask::EnginePower(if p > 0.0 {
            rules.engine_share(p, s.d.speed, s.soc, (s.p_m_min, s.p_m_max), p_e_max)
        } else {
            0.0
        })
    })
}

/// Adaptive ECMS (the controller's `ecms` strategy) over `problem`'s stages from `soc0`: in each
/// stage the torque level of least fuel + s × electrical energy (charging at the strategy's
/// charge efficiency, a start penalty while the engine is off), s adapted on the SOC error. As
/// the controller's ECMS it prices the engine by its steady running, never the start's
/// transient it cannot foresee; the runner then makes the start pay for it.
pub fn ecms(problem: &HybridDp, model: &HybridModel, soc0: f64) -> SimplifiedRun {
    let params: &EcmsParams = &model.controller.ecms;
    let mut memory = Ecms::default();
    let lhv = model.engine.params().fuel_lhv;
    forward(problem, model, soc0, |st| {
        let s = memory.factor(params, st.soc, problem.dt);
        let cost = |u: usize| -> Option<f64> {
            let mode = if u > 0 { st.running_mode } else { 0 };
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
