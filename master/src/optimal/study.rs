//! The DP beside the causal strategies on the very same simplified model, and its plan carried
//! onto the truck: what `hevesim dp`, Table 1 and the fidelity check study.

use super::plan::{solve, solve_to, DpResult, PlannedStage};
use super::rollout::{solve_on_truck, Rollout};
use super::{rule_based, HybridDp, HybridModel, Penalties, SimplifiedRun};
use dp::Target;
use fmu_controller::DriveCycle;
use std::path::Path;

/// Where and how a study carries its plan onto the truck: the hybrid's run spec, the decisions
/// the rollout tries a stage, and where the model's own plan's policy goes too.
#[derive(Clone, Copy)]
pub struct OnTruck<'a> {
    pub spec: &'a crate::run::RunSpec,
    pub candidates: usize,
    pub model_policy: Option<&'a Path>,
}

/// What a DP plan is asked for: where it starts, its grid, and where its policy goes.
#[derive(Debug, Clone, Copy)]
pub struct PlanSpec<'a> {
    /// The start SOC, and the least end SOC the plan returns to [1].
    pub soc0: f64,
    /// The SOC grid's points and the engine torque levels [1].
    pub soc_points: usize,
    pub levels: usize,
    /// Where the policy is written, if anywhere.
    pub policy_file: Option<&'a Path>,
}

impl PlanSpec<'_> {
    /// From `soc0` on the default grid ([`super::DP_SOC_POINTS`] × [`super::DP_TORQUE_LEVELS`]),
    /// no policy written.
    pub fn at(soc0: f64) -> PlanSpec<'static> {
        PlanSpec {
            soc0,
            soc_points: super::DP_SOC_POINTS,
            levels: super::DP_TORQUE_LEVELS,
            policy_file: None,
        }
    }
}

/// The DP beside the paper's rules on the very same simplified model.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DpStudy {
    /// The DP from the requested SOC back to it, on the simplified model.
    pub dp: DpResult,
    /// The same carried onto the truck by the rollout: the plan the policy holds and the
    /// truck replays (when the study was given a truck).
    pub on_truck: Option<Rollout>,
    /// The rules from the same initial SOC (their final SOC is wherever their charge flag
    /// leaves it).
    pub rules: SimplifiedRun,
    /// The DP from the rules' initial SOC to at least their final SOC: the like-for-like
    /// comparison on the objective (fuel + drivability penalties).
    pub dp_at_rules_soc: DpResult,
    /// The same without drivability penalties: the least fuel the model allows.
    pub dp_fuel_only: DpResult,
    /// Beyond the paper: adaptive ECMS and the learned rules from the same initial SOC, and the
    /// DP to at least each one's final SOC.
    pub ecms: SimplifiedRun,
    pub dp_at_ecms_soc: DpResult,
    pub learned: SimplifiedRun,
    pub dp_at_learned_soc: DpResult,
    /// The SOC window the DP searched ([`HybridDp::soc_window`]) [1].
    pub soc_window: (f64, f64),
}

/// The DP's plan alone: what a long route needs, without the four solves a study compares it
/// with (each as long as the plan's own).
#[derive(Debug, Clone, serde::Serialize)]
pub struct DpPlan {
    /// The DP from the requested SOC back to it, on the simplified model.
    pub dp: DpResult,
    /// The same carried onto the truck by the rollout (when given a truck and a policy file).
    pub on_truck: Option<Rollout>,
}

/// Solves the DP of `cycle` as `spec` asks on `model` and, given a truck and a policy file,
/// carries it onto the truck and writes the policy (the model's own plan's policy without a
/// truck): the problem, the plan and its planned stages.
pub fn plan_only(
    model: &HybridModel,
    cycle: &DriveCycle,
    spec: &PlanSpec,
    truck: Option<OnTruck>,
) -> Result<(HybridDp, DpPlan, Vec<PlannedStage>), String> {
    let problem = HybridDp::for_cycle(model, cycle, spec.soc_points, spec.levels);
    let soc0 = spec.soc0;
    let (dp, planned, on_truck) = match (truck, spec.policy_file) {
        (Some(t), Some(file)) => {
            let (dp, planned, rolled) = solve_on_truck(
                &problem,
                model,
                soc0,
                t.spec,
                t.candidates,
                file,
                t.model_policy,
            )?;
            (dp, planned, Some(rolled))
        }
        _ => {
            let (dp, planned) = solve(&problem, soc0, spec.policy_file)?;
            (dp, planned, None)
        }
    };
    Ok((problem, DpPlan { dp, on_truck }, planned))
}

/// Solves the DP of `cycle` as `spec` asks ([`plan_only`]), runs the rules on the same model
/// from its start SOC, and solves the DP again between the rules' initial and final SOC, with
/// and without the drivability penalties, and to ECMS's and the learned rules' end SOCs.
pub fn study(
    model: &HybridModel,
    cycle: &DriveCycle,
    spec: &PlanSpec,
    truck: Option<OnTruck>,
) -> Result<(DpStudy, Vec<PlannedStage>), String> {
    let (mut problem, DpPlan { dp, on_truck }, planned) = plan_only(model, cycle, spec, truck)?;
    let soc0 = spec.soc0;
    let rules = rule_based(&problem, model, soc0);
    let no_worse = Target {
        lo: rules.soc_end,
        hi: f64::INFINITY,
    };
    let (dp_at_rules_soc, _) = solve_to(&problem, rules.soc_start, no_worse, None)?;
    let ecms = super::ecms(&problem, model, soc0);
    let learned = super::learned(&problem, model, soc0);
    let at_least = |end: f64| Target {
        lo: end,
        hi: f64::INFINITY,
    };
    let (dp_at_ecms_soc, _) = solve_to(&problem, soc0, at_least(ecms.soc_end), None)?;
    let (dp_at_learned_soc, _) = solve_to(&problem, soc0, at_least(learned.soc_end), None)?;
    problem.set_penalties(Penalties {
        shift: 0.0,
        start: 0.0,
    });
    let (dp_fuel_only, _) = solve_to(&problem, rules.soc_start, no_worse, None)?;
    Ok((
        DpStudy {
            dp,
            on_truck,
            rules,
            dp_at_rules_soc,
            dp_fuel_only,
            ecms,
            dp_at_ecms_soc,
            learned,
            dp_at_learned_soc,
            soc_window: (problem.grid.min, problem.grid.max),
        },
        planned,
    ))
}

/// Shortfalls closer than this deliver the same work, as far as a fuel comparison goes [J]:
/// 10 kJ, under 0.1 % of a UDDS's wheel work and 1 g of fuel at the penalty's price.
pub const SAME_WORK_J: f64 = 1e4;

/// The DP's margin over a causal run on the same model to the same end SOC. Where the truck
/// cannot meet the cycle (a steep climb at speed), the two may fall short by different
/// amounts, and fuel alone then rewards delivering less: the DP buys delivered work with fuel
/// at its shortfall penalty. The objective (fuel, penalties, shortfall) is what the DP
/// minimizes, and it can never lose there.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LikeForLike {
    /// The DP's fuel and objective against the run's [% more, negative: less].
    pub fuel_percent: f64,
    pub cost_percent: f64,
    /// Work the DP delivers beyond the run's (the run's shortfall less the DP's) [J].
    pub more_delivered_j: f64,
}

impl LikeForLike {
    /// The DP's plan `dp` against the causal run `run`.
    pub fn of(dp: &DpResult, run: &SimplifiedRun) -> LikeForLike {
        LikeForLike {
            fuel_percent: 100.0 * (dp.fuel_kg / run.fuel_kg - 1.0),
            cost_percent: 100.0 * (dp.cost_kg / run.cost_kg - 1.0),
            more_delivered_j: run.shortfall_j - dp.shortfall_j,
        }
    }

    /// Whether both deliver the same work, so their fuel compares like for like.
    pub fn same_work(&self) -> bool {
        self.more_delivered_j.abs() <= SAME_WORK_J
    }

    /// The comparison in words: fuel where both deliver the same work, else the objective
    /// beside the fuel and the work the DP delivers beyond the run's.
    pub fn describe(&self) -> String {
        if self.same_work() {
            format!("{:+.1} % fuel", self.fuel_percent)
        } else {
            format!(
                "{:+.1} % by the objective (fuel, penalties and shortfall); {:+.1} % fuel, for {:+.2} MJ more of the cycle's demand delivered",
                self.cost_percent,
                self.fuel_percent,
                self.more_delivered_j / 1e6
            )
        }
    }
}
