//! The DP's plan carried onto the truck: a rollout over the six models (Bertsekas's rollout
//! with the DP's cost-to-go as the heuristic; the paper's "it can work with numerical black
//! boxes such as HE-VESIM"). At every stage the truck's state is saved, the decisions the
//! simplified model ranks best are each tried on the truck for one stage (the best of every
//! mode it may go to and the next best few), and the one of least fuel, start and shift
//! penalties, speed owed to the trace and the DP's cost-to-go from the SOC the truck reached is
//! kept. The truck then goes on from there. The plan so made is the truck's own: the
//! controller replays it stage by stage while it is on it, the policy table off it.

use super::plan::{solve_model, write_policy, DpResult, Plan, PlannedStage, Solved};
use super::{HybridDp, HybridModel, SHORTFALL_PENALTY, STARTER_FUEL_EQUIVALENT};
use crate::run::{self, RunSpec, Started};
use cosim::importer::Value;
use cosim::simulate::RunError;
use dp::{Decision, Problem, Target};
use std::path::Path;

/// The saved state the rollout returns to for each candidate.
const STAGE_START: usize = 0;

/// How many decisions a stage tries, the simplified model's best first, unless told otherwise.
/// Chosen on HWFET and UDDS HDV (docs/assumptions.md).
pub const CANDIDATES: usize = 6;

/// What the rollout did.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Rollout {
    /// The plan: the decision taken at each stage and the SOC the truck had at each.
    #[serde(skip)]
    pub plan: Plan,
    /// The truck's fuel over the plan [kg] and its SOC at the end [1].
    pub fuel_kg: f64,
    pub soc_end: f64,
    /// Stages that took another decision than the simplified model's best.
    pub changed_stages: usize,
    /// Stage runs of the truck tried, and the wall time [s].
    pub tried: usize,
    pub seconds: f64,
    /// Why the model's own plan was kept instead (its replay on the truck did better by the
    /// DP's own price of charge, or the rollout could not go on); none when the rollout's plan
    /// is the policy's.
    pub kept_model_plan: Option<String>,
}

/// Carries `solved` (the DP over `problem`, from `model`) onto the truck `truck` (the hybrid
/// under the DP strategy, replaying the model's own plan, run in process or through its FMUs)
/// from its start SOC.
pub fn rollout(
    problem: &HybridDp,
    model: &HybridModel,
    solved: &Solved,
    truck: &RunSpec,
    candidates: usize,
) -> Result<Rollout, RunError> {
    let started = std::time::Instant::now();
    let mut t = run::start(truck)?;
    let steps = (problem.dt / truck.step).round() as usize;
    if steps == 0 || (steps as f64 * truck.step - problem.dt).abs() > 1e-9 * problem.dt {
        return Err(RunError::Invalid(format!(
            "the DP's {} s stage is not a whole number of {} s steps",
            problem.dt, truck.step
        )));
    }
    let first = solved
        .trajectory
        .first()
        .ok_or_else(|| RunError::Invalid("the DP has no stage to roll out".into()))?;
    // Stage 0 is decided as the controller initializes, by the model's plan; every later
    // stage's decision is taken on the step that ends at its start, with the SOC of the step
    // before.
    let mut plan = Plan {
        decisions: vec![(first.mode, first.control)],
        soc: vec![truck.soc_initial],
    };
    let mass = model.vehicle.effective_mass();
    let (mut tried, mut changed) = (0, 0);
    advance(&mut t, steps - 1)?;
    for k in 1..problem.stages() {
        t.sim.save_state(STAGE_START)?;
        let (soc, fuel, starter) = (t.soc(), t.fuel_used(), t.starter_work());
        let from = plan.decisions[k - 1].0;
        // Beyond the DP's SOC grid the model ranks from its edge.
        let grid = problem.grid;
        let ranked =
            solved
                .solution
                .ranked(k, from, soc.clamp(grid.min, grid.max), candidates.max(1));
        let Some(&first) = ranked.first() else {
            return Err(RunError::Invalid(format!(
                "the truck left what the DP planned for at stage {k} (t = {k} s, SOC {soc:.4}, DP mode {from}): no decision of the simplified model leads on from there"
            )));
        };
        let mut best: Option<(Decision, (f64, f64))> = None;
        for d in &ranked {
            t.sim.restore_state(STAGE_START)?;
            command(&mut t, problem, d)?;
            advance(&mut t, steps)?;
            tried += 1;
            let (behind, cycle) = t.speed_behind();
            // The kinetic energy the truck owes the trace, which it must make up later.
            let owed = 0.5 * mass * (cycle * cycle - (cycle - behind).powi(2)).max(0.0);
            let stage = t.fuel_used() - fuel
                + STARTER_FUEL_EQUIVALENT * (t.starter_work() - starter)
                + SHORTFALL_PENALTY * owed
                + switch_cost(problem, from, d.mode)?;
            let next = (k + 1).min(problem.stages());
            let Some((to_go, level)) = solved.solution.value(next, d.mode, t.soc()) else {
                continue;
            };
            let score = (stage + to_go, level);
            if dp::beats(score, best.map(|(_, b)| b)) {
                best = Some((*d, score));
            }
        }
        let chosen = best.map_or(first, |(d, _)| d);
        changed += usize::from((chosen.mode, chosen.control) != (first.mode, first.control));
        t.sim.restore_state(STAGE_START)?;
        command(&mut t, problem, &chosen)?;
        advance(&mut t, steps)?;
        plan.decisions.push((chosen.mode, chosen.control));
        plan.soc.push(soc);
    }
    // The last stage's end.
    advance(&mut t, 1)?;
    plan.soc.push(t.soc());
    Ok(Rollout {
        fuel_kg: t.fuel_used(),
        soc_end: t.soc(),
        plan,
        changed_stages: changed,
        tried,
        seconds: started.elapsed().as_secs_f64(),
        kept_model_plan: None,
    })
}

/// Sets the controller's supervisor decision to `d`, coded as the policy codes decisions.
fn command(t: &mut Started, problem: &HybridDp, d: &Decision) -> Result<(), RunError> {
    let code = (d.mode * problem.levels() + d.control) as i32;
    t.set_input("controller.dp_command", &Value::Integer(code))
}

/// `n` communication steps within the cycle.
fn advance(t: &mut Started, n: usize) -> Result<(), RunError> {
    for _ in 0..n {
        run::step_within_cycle(&mut t.sim, None)?;
    }
    Ok(())
}

/// The drivability penalty of going from mode `from` to `to`: the DP's own, from its
/// successors.
fn switch_cost(problem: &HybridDp, from: usize, to: usize) -> Result<f64, RunError> {
    problem
        .successors(from)
        .iter()
        .find(|(m, _)| *m == to)
        .map(|&(_, cost)| cost)
        .ok_or_else(|| RunError::Invalid(format!("the DP has no move from mode {from} to {to}")))
}

/// The DP solved on the simplified model from `soc0` back to at least `soc0`, then carried
/// onto the truck `truck` (the hybrid's run spec: its cycle, units, parameters and step) by the
/// rollout ([`rollout`], trying `candidates` decisions a stage, the model's best
/// first); the policy with the truck's plan goes to `policy_file`, the
/// same with the model's own plan to `model_policy` if given. Returns the model's plan
/// (summary and stages) and the rollout's.
pub fn solve_on_truck(
    problem: &HybridDp,
    model: &HybridModel,
    soc0: f64,
    truck: &crate::run::RunSpec,
    candidates: usize,
    policy_file: &Path,
    model_policy: Option<&Path>,
) -> Result<(DpResult, Vec<PlannedStage>, Rollout), String> {
    let target = Target {
        lo: soc0,
        hi: f64::INFINITY,
    };
    let solved = solve_model(problem, soc0, target)?;
    let scratch = tempfile::tempdir().map_err(|e| e.to_string())?;
    let base = model_policy.map_or_else(|| scratch.path().join("model_plan.bin"), Path::to_owned);
    let model_plan = Plan::of_trajectory(&solved.trajectory, soc0);
    write_policy(problem, &solved.solution, &model_plan, &base)?;
    let mut spec = truck.clone();
    spec.strategy = crate::truck::Strategy::Dp;
    spec.soc_initial = soc0;
    spec.output = None;
    spec.stage_log = None;
    spec.overrides
        .push(format!("controller.dp_policy_file={}", base.display()));
    let started = std::time::Instant::now();
    let rolled = rollout(problem, model, &solved, &spec, candidates);
    let kept = keep_the_better(problem, &solved, &spec, model_plan, rolled, soc0)
        .map_err(|e| e.to_string())?;
    let kept = Rollout {
        seconds: started.elapsed().as_secs_f64(),
        ..kept
    };
    write_policy(problem, &solved.solution, &kept.plan, policy_file)?;
    Ok((solved.result, solved.planned, kept))
}

/// The rollout's plan, unless the model's own plan (`model_plan`, which `spec` replays) does
/// better on the truck by the DP's own measure — fuel, with the end SOC's shortfall or surplus
/// against `soc0` priced at the DP's marginal value of charge at the start — or the rollout
/// could not go on: a rollout never leaves the truck worse than the plan it started from.
fn keep_the_better(
    problem: &HybridDp,
    solved: &Solved,
    spec: &RunSpec,
    model_plan: Plan,
    rolled: Result<Rollout, RunError>,
    soc0: f64,
) -> Result<Rollout, RunError> {
    let base = run::run(spec)?;
    let price = charge_price(problem, solved, soc0);
    let score = |fuel: f64, soc_end: f64| fuel + price * (soc0 - soc_end);
    let base_score = score(base.fuel_kg, base.soc_end);
    let why = match rolled {
        Ok(r) if score(r.fuel_kg, r.soc_end) <= base_score => return Ok(r),
        Ok(r) => format!(
            "the model's own plan replayed did better on the truck: {:.4} kg to SOC {:.4} against the rollout's {:.4} kg to {:.4}",
            base.fuel_kg, base.soc_end, r.fuel_kg, r.soc_end
        ),
        Err(e) => format!("the rollout could not go on: {e}"),
    };
    Ok(Rollout {
        plan: model_plan,
        fuel_kg: base.fuel_kg,
        soc_end: base.soc_end,
        changed_stages: 0,
        tried: 0,
        seconds: 0.0,
        kept_model_plan: Some(why),
    })
}

/// The DP's marginal value of charge at the start [kg of fuel per unit SOC]: its cost-to-go's
/// slope at `soc0` over one grid spacing each way (0 where it has none).
fn charge_price(problem: &HybridDp, solved: &Solved, soc0: f64) -> f64 {
    let d = problem.grid.spacing();
    let j = |soc: f64| solved.solution.value(0, 0, soc).map(|(c, _)| c);
    match (j(soc0 - d), j(soc0 + d)) {
        (Some(lo), Some(hi)) => ((lo - hi) / (2.0 * d)).max(0.0),
        _ => 0.0,
    }
}
