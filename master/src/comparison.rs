//! The paper's comparison on one parameter set: the conventional truck, the rule-based hybrid
//! and the DP hybrid over FUDS, the hybrids charge-balanced per SAE J2711 — what Table 1, the
//! sensitivity study and the calibration each evaluate.

use crate::charge_balance::charge_balanced;
use crate::optimal::{self, DpResult, DpStudy, HybridDp, HybridModel, PlannedStage};
use crate::truck::{self, RunSpec, Strategy, Summary, Truck};
use anyhow::{Context, Result};
use fmu_controller::DriveCycle;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The DP grid of the comparison: SOC points and engine torque levels (the grid study's).
pub const DP_SOC_POINTS: usize = 1001;
pub const DP_TORQUE_LEVELS: usize = 41;

/// The start SOC of every raw run and of the DP's plan (paper).
pub const SOC0: f64 = 0.6;

/// What to compare and where.
#[derive(Debug, Clone)]
pub struct ComparisonSpec {
    pub fmu_dir: PathBuf,
    pub step: f64,
    /// `component.parameter=value` for every run and the DP's model (each truck takes those of
    /// its components).
    pub overrides: Vec<String>,
    /// Folder for the results CSVs, the DP policy and its plan; none: a temporary folder, and
    /// no CSVs.
    pub out: Option<PathBuf>,
    /// Progress bars for the runs.
    pub progress: bool,
    /// The full DP study (the rules and the DP on the simplified model too), not only the plan
    /// the truck replays.
    pub study: bool,
}

/// The DP's side of a comparison: its plan, and with `study` the simplified-model benchmarks.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum DpPlan {
    Plan(DpResult),
    Study(Box<DpStudy>),
}

impl DpPlan {
    /// The plan the truck replays.
    pub fn plan(&self) -> &DpResult {
        match self {
            DpPlan::Plan(p) => p,
            DpPlan::Study(s) => &s.dp,
        }
    }
}

/// The three trucks over FUDS on one parameter set.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    pub conventional: Summary,
    pub rule_based: Summary,
    pub dp: Summary,
    pub dp_plan: DpPlan,
    /// The DP's planned trajectory, stage by stage.
    #[serde(skip)]
    pub planned: Vec<PlannedStage>,
}

impl Comparison {
    /// Hybrid gain over the conventional truck [%], charge-balanced.
    pub fn gain(&self, hybrid: &Summary) -> f64 {
        100.0 * (hybrid.reported_mpg() / self.conventional.reported_mpg() - 1.0)
    }

    /// The three results with their labels.
    pub fn results(&self) -> [(&'static str, &Summary); 3] {
        [
            ("conventional", &self.conventional),
            ("rule-based", &self.rule_based),
            ("DP", &self.dp),
        ]
    }
}

/// FUDS as the controller FMU in `fmu_dir` ships it.
pub fn fuds(fmu_dir: &Path) -> Result<DriveCycle> {
    Ok(truck::load_cycle(fmu_dir, "udds")?)
}

/// Runs the comparison: the conventional truck, the rules charge-balanced, the DP solved on
/// the simplified model built from the same FMU models and parameters, then replayed through
/// the six FMUs and charge-balanced.
pub fn compare(spec: &ComparisonSpec) -> Result<Comparison> {
    let scratch = tempfile::tempdir()?;
    let out = spec.out.as_deref().unwrap_or(scratch.path());
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let csv = |name: &str| {
        spec.out
            .as_ref()
            .map(|o| (o.join(format!("fuds_{name}.csv")), 0.1))
    };
    let run = |truck: Truck, strategy: Strategy, name: &str| RunSpec {
        strategy,
        step: spec.step,
        output: csv(name),
        progress: spec.progress,
        overrides: truck::applicable(&spec.overrides, truck),
        ..RunSpec::new(truck, "udds", &spec.fmu_dir)
    };
    // The two FMU runs and the DP do not depend on each other: while one core runs the trucks,
    // the DP's backward pass takes what is left.
    let runs = || -> Result<_> {
        let conventional = truck::run(&run(
            Truck::Conventional,
            Strategy::Conventional,
            "conventional",
        ))?;
        let rule_based = charge_balanced(&run(Truck::Hybrid, Strategy::RuleBased, "rule_based"))?;
        Ok((conventional, rule_based))
    };
    let policy = out.join("dp_policy.bin");
    let plan = || -> Result<_> {
        let model = HybridModel::with_overrides(&spec.fmu_dir, &spec.overrides)
            .map_err(anyhow::Error::msg)?;
        let cycle = fuds(&spec.fmu_dir)?;
        Ok(if spec.study {
            let (study, planned) = optimal::study(
                &model,
                &cycle,
                SOC0,
                DP_SOC_POINTS,
                DP_TORQUE_LEVELS,
                Some(&policy),
            )
            .map_err(anyhow::Error::msg)?;
            (DpPlan::Study(Box::new(study)), planned)
        } else {
            let problem = HybridDp::for_cycle(&model, &cycle, DP_SOC_POINTS, DP_TORQUE_LEVELS);
            let (plan, planned) =
                optimal::solve(&problem, SOC0, Some(&policy)).map_err(anyhow::Error::msg)?;
            (DpPlan::Plan(plan), planned)
        })
    };
    let (runs, plan) = rayon::join(runs, plan);
    let ((conventional, rule_based), (dp_plan, planned)) = (runs?, plan?);
    let mut replay = run(Truck::Hybrid, Strategy::Dp, "dp");
    replay
        .overrides
        .push(format!("controller.dp_policy_file={}", policy.display()));
    let dp = charge_balanced(&replay)?;
    Ok(Comparison {
        conventional,
        rule_based,
        dp,
        dp_plan,
        planned,
    })
}
