//! The paper's comparison on one parameter set: the conventional truck, the rule-based hybrid
//! and the DP hybrid over FUDS, the hybrids charge-balanced per SAE J2711 — what Table 1, the
//! sensitivity study and the calibration each evaluate — and beyond the paper, the hybrid under
//! adaptive ECMS and under the rules learned from the DP.

use super::fidelity;
use crate::optimal::rollout::Rollout;
use crate::optimal::{
    self, DpResult, DpStudy, HybridDp, HybridModel, PlannedStage, DP_SOC_POINTS, DP_TORQUE_LEVELS,
};
use crate::run::charge_balance::charge_balanced;
use crate::run::{self, SOC0};
use crate::run::{RunSpec, Summary};
use crate::truck::params::ParamFile;
use crate::truck::{self, Strategy, Truck};
use crate::units;
use anyhow::{Context, Result};
use fmu_controller::DriveCycle;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The paper's Table 1 (FUDS): (MPG, US gallons) per truck.
pub const PAPER_CONVENTIONAL: (f64, f64) = (10.39, 0.7005);
pub const PAPER_RULE_BASED: (f64, f64) = (12.65, 0.5757);
pub const PAPER_DP: (f64, f64) = (13.85, 0.5259);

/// The paper's hybrid gains over the conventional truck [%]: (rule-based, DP).
pub const PAPER_GAINS: (f64, f64) = (21.8, 33.3);

/// The calibration Table 1 reports beside the public-data model unless given another:
/// `hevesim calibrate --target conventional.fuds.mpg=10.39 --free engine.fuel_map_scale`.
pub fn shipped_calibration() -> Result<ParamFile> {
    const SHIPPED: &str = include_str!("../../../data/calibration.json");
    serde_json::from_str(SHIPPED).context("the shipped data/calibration.json")
}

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
    /// Also the conventional truck with the hybrid's engine (the V6 without motor or pack): how
    /// much of each hybrid's gain is the smaller engine, how much the hybrid system.
    pub twin: bool,
}

/// The hybrid's engine in the conventional truck: `engine.cylinders` as the hybrid has it (its
/// inertia follows, as in the hybrid).
pub const V6_TWIN: &str = "engine.cylinders=6";

/// The DP's side of a comparison: its plan on the simplified model and on the truck, and with
/// `study` the simplified-model benchmarks.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum DpPlan {
    Plan {
        model: Box<DpResult>,
        on_truck: Rollout,
    },
    Study(Box<DpStudy>),
}

impl DpPlan {
    /// The plan on the simplified model.
    pub fn plan(&self) -> &DpResult {
        match self {
            DpPlan::Plan { model, .. } => model,
            DpPlan::Study(s) => &s.dp,
        }
    }

    /// The plan carried onto the truck, which the truck replays.
    pub fn on_truck(&self) -> Option<&Rollout> {
        match self {
            DpPlan::Plan { on_truck, .. } => Some(on_truck),
            DpPlan::Study(s) => s.on_truck.as_ref(),
        }
    }
}

/// The three trucks over FUDS on one parameter set.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    pub conventional: Summary,
    pub rule_based: Summary,
    pub dp: Summary,
    /// Adaptive ECMS, a causal strategy beyond the paper.
    pub ecms: Summary,
    /// The rules learned from the DP (the controller's defaults: the fit over FUDS and HWFET).
    pub learned: Summary,
    /// The conventional truck with the hybrid's V6 (with [`ComparisonSpec::twin`]).
    pub conventional_v6: Option<Summary>,
    pub dp_plan: DpPlan,
    /// The DP's planned trajectory, stage by stage.
    #[serde(skip)]
    pub planned: Vec<PlannedStage>,
    /// The simplified model held to the truck (with the DP study): each strategy on both.
    pub fidelity: Option<fidelity::Fidelity>,
}

impl Comparison {
    /// Hybrid gain over the conventional truck [%], charge-balanced.
    pub fn gain(&self, hybrid: &Summary) -> f64 {
        100.0 * (hybrid.reported_mpg() / self.conventional.reported_mpg() - 1.0)
    }

    /// The gain of `hybrid` over the conventional V8 as two factors [%]: the smaller engine's
    /// (the V6 twin over the V8) and the hybrid system's (the hybrid over the V6 twin), with
    /// (1 + gain) = (1 + downsizing)(1 + hybridisation); `None` without the twin.
    pub fn decomposition(&self, hybrid: &Summary) -> Option<(f64, f64)> {
        let v6 = self.conventional_v6.as_ref()?.reported_mpg();
        Some((
            100.0 * (v6 / self.conventional.reported_mpg() - 1.0),
            100.0 * (hybrid.reported_mpg() / v6 - 1.0),
        ))
    }

    /// The results with their labels: the paper's three, then ECMS and the learned rules.
    pub fn results(&self) -> [(&'static str, &Summary); 5] {
        [
            ("conventional", &self.conventional),
            ("rule-based", &self.rule_based),
            ("DP", &self.dp),
            ("ECMS", &self.ecms),
            ("learned rules", &self.learned),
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
        let conventional = run::run(&run(
            Truck::Conventional,
            Strategy::Conventional,
            "conventional",
        ))?;
        let conventional_v6 = if spec.twin {
            let mut twin = run(
                Truck::Conventional,
                Strategy::Conventional,
                "conventional_v6",
            );
            twin.overrides.push(V6_TWIN.into());
            Some(run::run(&twin)?)
        } else {
            None
        };
        let rule_based = charge_balanced(&run(Truck::Hybrid, Strategy::RuleBased, "rule_based"))?;
        let ecms = charge_balanced(&run(Truck::Hybrid, Strategy::Ecms, "ecms"))?;
        let learned = charge_balanced(&run(Truck::Hybrid, Strategy::Learned, "learned"))?;
        Ok((conventional, conventional_v6, rule_based, ecms, learned))
    };
    let policy = out.join("dp_policy.bin");
    // The plan is carried onto the truck in process: the same models as the FMUs, bit for bit.
    let truck = RunSpec {
        in_process: true,
        output: None,
        progress: false,
        ..run(Truck::Hybrid, Strategy::Dp, "dp")
    };
    let model_policy = out.join("dp_model_plan.bin");
    let plan = || dp_plan(spec, &truck, &policy, &model_policy);
    let (runs, plan) = rayon::join(runs, plan);
    let (
        (conventional, conventional_v6, rule_based, ecms, learned),
        ((dp_plan, planned), model, cycle),
    ) = (runs?, plan?);
    let mut replay = run(Truck::Hybrid, Strategy::Dp, "dp");
    replay
        .overrides
        .push(format!("controller.dp_policy_file={}", policy.display()));
    let dp = charge_balanced(&replay)?;
    let fidelity = match &dp_plan {
        DpPlan::Study(study) => {
            let open = run(Truck::Hybrid, Strategy::Dp, "dp_model_plan_open_loop");
            let truck = [&rule_based, &ecms, &learned, &dp];
            let model_plan = (open, model_policy.as_path());
            Some(check_fidelity(
                study, &planned, &model, &cycle, truck, model_plan,
            )?)
        }
        DpPlan::Plan { .. } => None,
    };
    Ok(Comparison {
        conventional,
        conventional_v6,
        rule_based,
        dp,
        ecms,
        learned,
        dp_plan,
        planned,
        fidelity,
    })
}

/// The DP's side of a comparison: solved over FUDS on the simplified model (with `spec.study`
/// beside the causal strategies there) and carried onto `truck` by the rollout, its policy
/// written to `policy` (and the model's own plan to `model_policy`); with the planned stages,
/// the model and the cycle.
fn dp_plan(
    spec: &ComparisonSpec,
    truck: &RunSpec,
    policy: &Path,
    model_policy: &Path,
) -> Result<((DpPlan, Vec<PlannedStage>), HybridModel, DriveCycle)> {
    let model =
        HybridModel::with_overrides(&spec.fmu_dir, &spec.overrides).map_err(anyhow::Error::msg)?;
    let cycle = fuds(&spec.fmu_dir)?;
    let planned = if spec.study {
        let on_truck = optimal::OnTruck {
            spec: truck,
            candidates: optimal::rollout::CANDIDATES,
            model_policy: Some(model_policy),
        };
        let plan = optimal::PlanSpec {
            policy_file: Some(policy),
            ..optimal::PlanSpec::at(SOC0)
        };
        let (study, planned) =
            optimal::study(&model, &cycle, &plan, Some(on_truck)).map_err(anyhow::Error::msg)?;
        (DpPlan::Study(Box::new(study)), planned)
    } else {
        let problem = HybridDp::for_cycle(&model, &cycle, DP_SOC_POINTS, DP_TORQUE_LEVELS);
        let (model, planned, on_truck) = optimal::solve_on_truck(
            &problem,
            &model,
            SOC0,
            truck,
            optimal::rollout::CANDIDATES,
            policy,
            None,
        )
        .map_err(anyhow::Error::msg)?;
        (
            DpPlan::Plan {
                model: Box::new(model),
                on_truck,
            },
            planned,
        )
    };
    Ok((planned, model, cycle))
}

/// The fidelity check of a comparison's DP study: its runs on the model beside the truck's
/// (the rules, ECMS, the learned rules and the DP replay, charge-balanced), and the model's
/// plan (its policy file) fed open loop into `open`, the hybrid's run spec.
fn check_fidelity(
    study: &DpStudy,
    planned: &[PlannedStage],
    model: &HybridModel,
    cycle: &DriveCycle,
    [rules, ecms, learned, dp]: [&Summary; 4],
    (mut open, model_policy): (RunSpec, &Path),
) -> Result<fidelity::Fidelity> {
    (open.output, open.progress) = (None, false);
    open.overrides.extend([
        format!("controller.dp_policy_file={}", model_policy.display()),
        "controller.dp_open_loop=true".into(),
    ]);
    let open_loop = &run::run(&open)?;
    let problem = HybridDp::for_cycle(model, cycle, DP_SOC_POINTS, DP_TORQUE_LEVELS);
    fidelity::assemble(&fidelity::Inputs {
        cycle: "udds",
        soc0: SOC0,
        problem: &problem,
        model,
        drive: cycle,
        study,
        planned,
        rules,
        ecms,
        learned,
        dp,
        open_loop,
    })
}

/// Table 1: the comparison on the public-data model (with the DP study) and on the model
/// calibrated on the conventional truck, side by side.
#[derive(Debug, Clone)]
pub struct Table1 {
    pub public: Comparison,
    pub calibrated: Comparison,
    pub parameters: ParamFile,
}

/// Computes Table 1 with the FMUs in `fmu_dir`: the public column's results CSVs, DP policy and
/// plan go to `out`, the calibrated column's to `out/calibrated`.
pub fn table1(
    fmu_dir: &Path,
    step: f64,
    out: &Path,
    calibrated: &ParamFile,
    progress: bool,
) -> Result<Table1> {
    let li_ion = crate::truck::swap::li_ion_battery(fmu_dir).map_err(anyhow::Error::msg)?;
    crate::truck::swap::builtin_only(
        fmu_dir,
        "Table 1's DP column (the DP plans on its simplified model)",
        li_ion,
    )
    .map_err(|e| anyhow::anyhow!("{e}; run the other strategies with fuds or batch --fmu"))?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let spec = |overrides: Vec<String>, out: PathBuf, study: bool| ComparisonSpec {
        fmu_dir: fmu_dir.to_owned(),
        step,
        overrides,
        out: Some(out),
        progress,
        study,
        twin: true,
    };
    // The two columns are independent: computed side by side.
    let (public, fitted) = rayon::join(
        || compare(&spec(Vec::new(), out.to_owned(), true)),
        || compare(&spec(calibrated.overrides(), out.join("calibrated"), false)),
    );
    Ok(Table1 {
        public: public?,
        calibrated: fitted?,
        parameters: calibrated.clone(),
    })
}

impl Table1 {
    /// `table1.json`: the paper's figures, both columns as reported, and the public column's
    /// runs and DP in full.
    pub fn json(&self) -> serde_json::Value {
        let reported = |c: &Comparison| {
            let twin = c.conventional_v6.as_ref().map(|v6| serde_json::json!({"mpg": v6.reported_mpg(), "gal": units::gallons(v6.reported_fuel_kg()), "miles": v6.miles, "shortfall": v6.shortfall}));
            let parts = |s: &Summary| {
                c.decomposition(s)
                    .map(|(d, h)| serde_json::json!({"downsizing": d, "hybridisation": h}))
            };
            serde_json::json!({
                "conventional": {"mpg": c.conventional.reported_mpg(), "gal": units::gallons(c.conventional.reported_fuel_kg())},
                "conventional_v6": twin,
                "gain_factors_percent": {"rule_based": parts(&c.rule_based), "dp": parts(&c.dp), "ecms": parts(&c.ecms), "learned": parts(&c.learned)},
                "rule_based": {"mpg": c.rule_based.reported_mpg(), "gal": units::gallons(c.rule_based.reported_fuel_kg())},
                "dp": {"mpg": c.dp.reported_mpg(), "gal": units::gallons(c.dp.reported_fuel_kg())},
                "ecms": {"mpg": c.ecms.reported_mpg(), "gal": units::gallons(c.ecms.reported_fuel_kg())},
                "learned": {"mpg": c.learned.reported_mpg(), "gal": units::gallons(c.learned.reported_fuel_kg())},
                "gain_percent": {"rule_based": c.gain(&c.rule_based), "dp": c.gain(&c.dp), "ecms": c.gain(&c.ecms), "learned": c.gain(&c.learned)}})
        };
        let (public, fitted) = (&self.public, &self.calibrated);
        serde_json::json!({
            "paper": {"conventional": {"mpg": PAPER_CONVENTIONAL.0, "gal": PAPER_CONVENTIONAL.1},
                      "rule_based": {"mpg": PAPER_RULE_BASED.0, "gal": PAPER_RULE_BASED.1},
                      "dp": {"mpg": PAPER_DP.0, "gal": PAPER_DP.1},
                      "gain_percent": {"rule_based": PAPER_GAINS.0, "dp": PAPER_GAINS.1}},
            "reported": reported(public),
            "calibrated": {"parameters": &self.parameters, "reported": reported(fitted), "runs": fitted},
            "conventional": public.conventional,
            "rule_based": public.rule_based,
            "gain_percent": public.gain(&public.rule_based),
            "dp": public.dp,
            "dp_prediction": public.dp_plan,
            "dp_gain_percent": public.gain(&public.dp),
            "ecms": public.ecms,
            "learned": public.learned,
            "fidelity": public.fidelity,
        })
    }
}
