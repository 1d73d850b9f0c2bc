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
}

/// Solves the DP of `cycle` from `soc0` (writing the policy to `policy_file` if given), runs the
/// rules on the same model, and solves the DP again between the rules' initial and final SOC,
/// with and without the drivability penalties.
pub fn study(
    model: &HybridModel,
    cycle: &DriveCycle,
    soc0: f64,
    soc_points: usize,
    levels: usize,
    policy_file: Option<&Path>,
    truck: Option<OnTruck>,
) -> Result<(DpStudy, Vec<PlannedStage>), String> {
    let mut problem = HybridDp::for_cycle(model, cycle, soc_points, levels);
    let (dp, planned, on_truck) = match (truck, policy_file) {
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
            let (dp, planned) = solve(&problem, soc0, policy_file)?;
            (dp, planned, None)
        }
    };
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
        },
        planned,
    ))
}
