//! Solving the DP over a cycle: the summary, the planned trajectory and the policy table.

use super::HybridDp;
use dp::{Decision, Problem, Solution, Target};
use fmu_controller::{Decisions, DpPolicy, NO_DECISION};
use std::path::Path;

/// The result of a DP over a cycle.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DpResult {
    /// The cycle's stages (one per `dt` of the cycle) [1].
    pub stages: usize,
    pub soc_points: usize,
    pub torque_levels: usize,
    pub fuel_kg: f64,
    /// The objective: fuel plus the shift, start and shortfall penalties [kg].
    pub cost_kg: f64,
    pub mpg: f64,
    pub soc_end: f64,
    pub shifts: usize,
    pub engine_starts: usize,
    pub engine_on_stages: usize,
    /// Stages where the truck could not deliver the cycle's demand, and the energy it falls
    /// short by over the cycle [J]: two runs that deliver different work are not compared by
    /// their fuel alone.
    pub short_stages: usize,
    pub shortfall_j: f64,
    /// The least end SOC asked for, and whether the plan reaches it (within a grid step): a
    /// cycle may leave no way back (a climb at its end), and the DP's plan is then the closest
    /// it comes, not a charge-sustaining one.
    pub soc_target: f64,
    pub meets_end_soc: bool,
    pub solve_seconds: f64,
    /// Stage-model evaluations in the backward pass per second (modes × their controls × SOC
    /// points per stage).
    pub evaluations_per_second: f64,
    /// Every how many stages the cost-to-go was kept [stages]: 1 when the whole of it fit in
    /// memory, else the checkpoints' spacing, each segment between them solved again when the
    /// forward pass reads it (about one more backward pass).
    pub values_checkpoint_interval: usize,
}

/// A plan as the policy stores it: one decision (DP mode, control) per stage, and the SOC at
/// every stage's decision (one more: the end).
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub decisions: Vec<(usize, usize)>,
    pub soc: Vec<f64>,
}

impl Plan {
    /// The DP's own trajectory from `soc0` as a plan.
    pub fn of_trajectory(trajectory: &[Decision], soc0: f64) -> Plan {
        Plan {
            decisions: trajectory.iter().map(|d| (d.mode, d.control)).collect(),
            soc: std::iter::once(soc0)
                .chain(trajectory.iter().map(|d| d.next))
                .collect(),
        }
    }
}

/// The policy table u*(stage, mode, SOC grid point) the controller replays, the backward
/// pass's own decisions, looked up, not re-optimized; and `plan`, which the replay follows
/// while it is on it.
pub fn policy(problem: &HybridDp, solution: &Solution<HybridDp>, plan: &Plan) -> DpPolicy {
    let (n, stages, modes) = (problem.grid.points, problem.stages(), problem.modes());
    let levels = problem.levels();
    // Built from the solution's runs, stage by stage: never a cell at a time.
    let mut decision = Decisions::default();
    for k in 0..stages {
        for (d, cells) in solution.decision_runs(k) {
            let code = d.map_or(NO_DECISION, |(mode, control)| {
                (mode * levels + control) as u16
            });
            decision.push_run(code, cells);
        }
    }
    debug_assert_eq!(decision.len(), stages * modes * n);
    DpPolicy {
        provenance: fmu_controller::Provenance {
            soc_start: plan.soc.first().copied().unwrap_or(f64::NAN),
            ..problem.provenance.clone()
        },
        dt: problem.dt,
        soc_min: problem.grid.min,
        soc_max: problem.grid.max,
        soc_points: n,
        stages,
        torque_levels: (0..levels)
            .map(|u| problem.level_torque(u) as f32)
            .collect(),
        mode_gears: (0..modes).map(|m| problem.gear(m)).collect(),
        decision,
        planned_soc: plan.soc.clone(),
        planned: plan
            .decisions
            .iter()
            .map(|&(mode, control)| (mode * levels + control) as u16)
            .collect(),
    }
}

/// Writes the policy of `solution` with `plan` to `path`, atomically.
pub fn write_policy(
    problem: &HybridDp,
    solution: &Solution<HybridDp>,
    plan: &Plan,
    path: &Path,
) -> Result<(), String> {
    let bytes = policy(problem, solution, plan).to_bytes()?;
    cosim::output::write_atomically(path, &bytes).map_err(|e| e.to_string())
}

/// One stage of the DP's planned trajectory, as `hevesim dp --trajectory` writes it.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct PlannedStage {
    /// Stage start [s].
    pub time_s: f64,
    /// SOC at the stage start and end [1].
    pub soc: f64,
    pub soc_next: f64,
    /// Gear during the stage (1–4), 0 (neutral) with the engine off.
    pub gear: u8,
    pub engine_on: bool,
    /// Stages the engine has run since its start, this one included (1: the start; 0: off).
    pub on_stages: usize,
    pub engine_torque_nm: f64,
    pub engine_speed_rad_s: f64,
    /// The engine torque level of the stage (0: off, or closed throttle).
    pub torque_level: usize,
    /// The DP mode of the stage (0: the engine off; then the on phases gear by gear).
    pub mode: usize,
    /// Fuel burnt in the stage [kg].
    pub fuel_kg: f64,
    /// Motor electrical power, negative when generating [W].
    pub motor_electrical_power_w: f64,
}

/// Solves the DP from `soc0` back to at least `soc0`, runs its forward pass, and
/// writes the policy to `policy_file` if given. Returns the summary and the planned trajectory.
pub fn solve(
    problem: &HybridDp,
    soc0: f64,
    policy_file: Option<&Path>,
) -> Result<(DpResult, Vec<PlannedStage>), String> {
    let at_least_initial = Target {
        lo: soc0,
        hi: f64::INFINITY,
    };
    solve_to(problem, soc0, at_least_initial, policy_file)
}

/// Solves the DP from `soc0` to a final SOC within `target`; see [`solve`].
pub fn solve_to(
    problem: &HybridDp,
    soc0: f64,
    target: Target,
    policy_file: Option<&Path>,
) -> Result<(DpResult, Vec<PlannedStage>), String> {
    let solved = solve_model(problem, soc0, target)?;
    if let Some(path) = policy_file {
        let plan = Plan::of_trajectory(&solved.trajectory, soc0);
        write_policy(problem, &solved.solution, &plan, path)?;
    }
    Ok((solved.result, solved.planned))
}

/// A DP solved on the simplified model: the solution (cost-to-go and decisions everywhere),
/// its trajectory from the start SOC, the summary and the planned stages.
pub struct Solved<'p> {
    pub solution: Solution<'p, HybridDp>,
    pub trajectory: Vec<Decision>,
    pub result: DpResult,
    pub planned: Vec<PlannedStage>,
}

/// Solves the DP from `soc0` to a final SOC within `target` and runs its forward pass; a DP
/// that would not fit in the memory available is refused before it starts ([`super::memory`]).
pub fn solve_model(problem: &HybridDp, soc0: f64, target: Target) -> Result<Solved<'_>, String> {
    super::memory::check(problem)?;
    let (grid, levels, soc_points) = (problem.grid, problem.levels(), problem.grid.points);
    let start = std::time::Instant::now();
    let solution = dp::solve(problem, grid, target);
    let solve_seconds = start.elapsed().as_secs_f64();
    let trajectory = solution.trajectory(0, soc0);
    let mut soc = soc0;
    let mut on_stages = 0;
    let planned: Vec<PlannedStage> = trajectory
        .iter()
        .enumerate()
        .map(|(k, d)| {
            let a = problem.action(k, d.mode, d.control);
            on_stages = if problem.gear(d.mode) > 0 {
                on_stages + 1
            } else {
                0
            };
            let stage = PlannedStage {
                time_s: k as f64 * problem.dt,
                soc,
                soc_next: d.next,
                gear: problem.gear(d.mode),
                engine_on: problem.gear(d.mode) > 0,
                on_stages,
                engine_torque_nm: a.map_or(0.0, |a| a.engine_torque),
                engine_speed_rad_s: a.map_or(0.0, |a| a.engine_speed),
                torque_level: d.control,
                mode: d.mode,
                fuel_kg: a.map_or(0.0, |a| a.fuel),
                motor_electrical_power_w: a.map_or(0.0, |a| a.electrical_power),
            };
            soc = d.next;
            stage
        })
        .collect();
    if planned.len() != problem.stages() {
        return Err(format!(
            "the DP found no charge-sustaining trajectory from SOC {soc0} (stopped at stage {})",
            planned.len()
        ));
    }
    let fuel: f64 = planned.iter().map(|p| p.fuel_kg).sum();
    let shifts = planned
        .windows(2)
        .filter(|w| w[0].engine_on && w[1].engine_on && w[0].gear != w[1].gear)
        .count();
    // A start is a stage whose engine runs its first stage (the first stage's too).
    let starts = planned.iter().filter(|p| p.on_stages == 1).count();
    let engine_on_stages = planned.iter().filter(|p| p.engine_on).count();
    let shortfalls: Vec<f64> = planned
        .iter()
        .enumerate()
        .map(|(k, p)| problem.shortfall(k, p.mode, p.torque_level, p.soc))
        .collect();
    let short_stages = shortfalls.iter().filter(|&&e| e > 0.0).count();
    // The engine-off mode tries one control, a start every torque level, a running engine
    // those and its closed throttle.
    let per_point = 1 + (problem.modes() - 1) * levels - 4;
    let evaluations = (problem.stages() * per_point * soc_points) as f64;
    let result = DpResult {
        stages: problem.stages(),
        soc_points,
        torque_levels: levels,
        fuel_kg: fuel,
        cost_kg: trajectory.iter().map(|d| d.cost).sum(),
        mpg: crate::units::mpg(problem.distance, fuel),
        soc_end: soc,
        shifts,
        engine_starts: starts,
        engine_on_stages,
        short_stages,
        shortfall_j: shortfalls.iter().sum(),
        soc_target: target.lo,
        meets_end_soc: soc >= target.lo - grid.spacing(),
        solve_seconds,
        evaluations_per_second: evaluations / solve_seconds,
        values_checkpoint_interval: solution.checkpoint_interval(),
    };
    Ok(Solved {
        solution,
        trajectory,
        result,
        planned,
    })
}
