//! The fidelity check: the DP's simplified model held to the six FMUs. Each causal strategy
//! (the rules, ECMS, the learned rules) runs on the simplified model and on the truck from the
//! same start SOC over the same cycle; the DP's plan is set beside its closed-loop replay and
//! beside its decisions fed open loop into the truck (which separates what the model gets wrong
//! from what the replay's loop corrects). Each pair is booked the same way ([`Ledger`]): fuel,
//! end SOC and the pack's net energy, shifts, engagements and starts, engine-on time, time in
//! each gear and every energy term. Then the DP's margin over each causal strategy on the model
//! (like for like, to the strategy's own end SOC) against its margin on the truck (both
//! charge-balanced per SAE J2711).

use crate::optimal::{self, HybridModel, SimplifiedRun};
use crate::run::charge_balance::charge_balanced;
use crate::run::ledger::Ledger;
use crate::run::{self, RunSpec, Stage, Summary};
use crate::truck::{self, Strategy, Truck};
use anyhow::Result;
use serde::Serialize;
use std::path::PathBuf;

/// What to check, and on what.
#[derive(Debug, Clone)]
pub struct FidelitySpec {
    pub fmu_dir: PathBuf,
    pub cycle: String,
    pub soc0: f64,
    /// `component.parameter=value` for the model and every run.
    pub overrides: Vec<String>,
    pub soc_points: usize,
    pub torque_levels: usize,
    /// The decisions the rollout tries a stage, the model's best first.
    pub rollout_candidates: usize,
}

/// What the check holds each pair to: the targets.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Tolerance {
    /// Fuel, relative [1]; end SOC, absolute [1].
    pub fuel: f64,
    pub soc_end: f64,
    /// Shifts and engine starts, relative [1] (none: not held).
    pub events: Option<f64>,
}

/// The DP's plan against its replay: fuel within 0.5 %, end SOC within 0.003.
pub const DP_TOLERANCE: Tolerance = Tolerance {
    fuel: 0.005,
    soc_end: 0.003,
    events: None,
};

/// A causal strategy on the model against the truck: fuel within 1 %, end SOC within 0.005,
/// shifts and starts within 15 %.
pub const CAUSAL_TOLERANCE: Tolerance = Tolerance {
    fuel: 0.01,
    soc_end: 0.005,
    events: Some(0.15),
};

/// One strategy on the model and on the truck.
#[derive(Debug, Clone, Serialize)]
pub struct Pair {
    pub name: &'static str,
    pub model: Ledger,
    pub truck: Ledger,
    pub tolerance: Tolerance,
    /// The stages of each, for `--stages`.
    #[serde(skip)]
    pub model_stages: Vec<Stage>,
    #[serde(skip)]
    pub truck_stages: Vec<Stage>,
}

/// Relative difference of `truck` from `model` [1] (0 when both are 0).
fn relative(model: f64, truck: f64) -> f64 {
    if model == truck {
        0.0
    } else {
        truck / model - 1.0
    }
}

impl Pair {
    /// Truck over model, less one: the fuel's relative error [1].
    pub fn fuel_error(&self) -> f64 {
        relative(self.model.fuel_kg, self.truck.fuel_kg)
    }

    /// Truck less model: the end SOC's error [1].
    pub fn soc_error(&self) -> f64 {
        self.truck.soc_end - self.model.soc_end
    }

    /// Relative errors of the shifts and the engine starts [1].
    pub fn event_errors(&self) -> (f64, f64) {
        let e = |m: u32, t: u32| relative(f64::from(m), f64::from(t));
        (
            e(self.model.shifts, self.truck.shifts),
            e(self.model.engine_starts, self.truck.engine_starts),
        )
    }

    /// What falls outside the tolerance, said; empty where the pair meets it.
    pub fn misses(&self) -> Vec<String> {
        let t = &self.tolerance;
        let mut out = Vec::new();
        if self.fuel_error().abs() > t.fuel {
            out.push(format!(
                "fuel {:+.2} % (within ±{} %)",
                100.0 * self.fuel_error(),
                100.0 * t.fuel
            ));
        }
        if self.soc_error().abs() > t.soc_end {
            out.push(format!(
                "end SOC {:+.4} (within ±{})",
                self.soc_error(),
                t.soc_end
            ));
        }
        if let Some(limit) = t.events {
            let (shifts, starts) = self.event_errors();
            for (what, e) in [("shifts", shifts), ("engine starts", starts)] {
                if e.abs() > limit {
                    out.push(format!(
                        "{what} {:+.0} % (within ±{:.0} %)",
                        100.0 * e,
                        100.0 * limit
                    ));
                }
            }
        }
        out
    }
}

/// The DP's margin over one causal strategy, as the fuel it saves per mile [% of the
/// strategy's]: like for like on the model (the DP to the strategy's end SOC), and
/// charge-balanced on the truck.
#[derive(Debug, Clone, Serialize)]
pub struct Margin {
    pub over: &'static str,
    pub model_percent: f64,
    pub truck_percent: f64,
    /// Charge-balanced MPG on the truck: the strategy's and the DP replay's.
    pub truck_mpg: f64,
    pub dp_truck_mpg: f64,
}

impl Margin {
    /// Whether the DP is at least as good on the truck, and its margin there within a point
    /// of the model's.
    pub fn holds(&self) -> bool {
        self.dp_truck_mpg >= self.truck_mpg
            && (self.truck_percent - self.model_percent).abs() <= 1.0
    }
}

/// The DP's plan on the truck (the rollout's) against its replay in the controller FMU.
#[derive(Debug, Clone, Serialize)]
pub struct ReplayCheck {
    /// The plan's fuel [kg] and end SOC [1] as the rollout ran it on the truck.
    pub plan_fuel_kg: f64,
    pub plan_soc_end: f64,
    /// The replay, closed loop, from the plan's start SOC.
    pub replay: Ledger,
    /// Stages where the rollout took another decision than the simplified model's best, the
    /// stage runs it tried and its wall time [s].
    pub changed_stages: usize,
    pub tried: usize,
    pub seconds: f64,
    /// Why the policy keeps the model's own plan, if it does.
    pub kept_model_plan: Option<String>,
}

impl ReplayCheck {
    /// Replay over plan, less one: the fuel's relative error [1].
    pub fn fuel_error(&self) -> f64 {
        relative(self.plan_fuel_kg, self.replay.fuel_kg)
    }

    /// What falls outside [`DP_TOLERANCE`], said.
    pub fn misses(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.fuel_error().abs() > DP_TOLERANCE.fuel {
            out.push(format!(
                "fuel {:+.2} % (within ±{} %)",
                100.0 * self.fuel_error(),
                100.0 * DP_TOLERANCE.fuel
            ));
        }
        let soc = self.replay.soc_end - self.plan_soc_end;
        if soc.abs() > DP_TOLERANCE.soc_end {
            out.push(format!(
                "end SOC {soc:+.4} (within ±{})",
                DP_TOLERANCE.soc_end
            ));
        }
        out
    }
}

/// The whole check over one cycle.
#[derive(Debug, Clone, Serialize)]
pub struct Fidelity {
    pub cycle: String,
    pub soc0: f64,
    /// The causal strategies, then the DP's model plan against its replay and fed open loop.
    pub pairs: Vec<Pair>,
    /// The DP's plan on the truck against its replay.
    pub replay: ReplayCheck,
    pub margins: Vec<Margin>,
}

impl Fidelity {
    /// Every pair's and margin's miss, named: empty where the check passes.
    pub fn misses(&self) -> Vec<String> {
        let replay = self
            .replay
            .misses()
            .into_iter()
            .map(|m| format!("the DP's plan on the truck against its replay: {m}"));
        let pairs = self
            .pairs
            .iter()
            .filter(|p| p.name != OPEN_LOOP && p.name != MODEL_PLAN)
            .flat_map(|p| {
                p.misses()
                    .into_iter()
                    .map(move |m| format!("{}: {m}", p.name))
            });
        let margins = self.margins.iter().filter(|m| !m.holds()).map(|m| {
            format!(
                "the DP over {}: {:+.1} % on the truck against {:+.1} % on the model",
                m.over, m.truck_percent, m.model_percent
            )
        });
        pairs.chain(replay).chain(margins).collect()
    }
}

/// The open-loop pair's name: the model's plan's decisions fed into the truck whatever its
/// SOC, which measures the simplified model against the truck on the DP's own decisions.
pub const OPEN_LOOP: &str = "DP, the model's plan open loop";

/// The model's plan against the truck's replay of the plan on the truck: how far the
/// simplified model's own figure is from what the truck does.
pub const MODEL_PLAN: &str = "DP, the model's plan against the replay";

/// What the check works on: the model and its problem over the cycle, the DP's study with its
/// plan carried onto the truck, and the two policies (the truck's plan, the model's own).
struct Planned {
    model: HybridModel,
    cycle: fmu_controller::DriveCycle,
    problem: optimal::HybridDp,
    study: optimal::DpStudy,
    planned: Vec<optimal::PlannedStage>,
    policy: PathBuf,
    model_policy: PathBuf,
    _scratch: tempfile::TempDir,
}

/// The DP of `spec` solved and carried onto the truck.
fn plan(spec: &FidelitySpec) -> Result<Planned> {
    let model =
        HybridModel::with_overrides(&spec.fmu_dir, &spec.overrides).map_err(anyhow::Error::msg)?;
    let cycle = truck::load_cycle(&spec.fmu_dir, &spec.cycle)?;
    let scratch = tempfile::tempdir()?;
    let policy = scratch.path().join("dp_policy.bin");
    let model_policy = scratch.path().join("dp_model_plan.bin");
    let problem = optimal::HybridDp::for_cycle(&model, &cycle, spec.soc_points, spec.torque_levels);
    let plan = optimal::PlanSpec {
        soc0: spec.soc0,
        soc_points: spec.soc_points,
        levels: spec.torque_levels,
        policy_file: Some(&policy),
    };
    let (study, planned) = optimal::study(
        &model,
        &cycle,
        &plan,
        Some(optimal::OnTruck {
            spec: &truck_spec(spec, &[], None),
            candidates: spec.rollout_candidates,
            model_policy: Some(&model_policy),
        }),
    )
    .map_err(anyhow::Error::msg)?;
    Ok(Planned {
        model,
        cycle,
        problem,
        study,
        planned,
        policy,
        model_policy,
        _scratch: scratch,
    })
}

/// The hybrid over `spec`'s cycle in process from its start SOC, with `extra` overrides and
/// cut into stages of `stages` [s] if given.
fn truck_spec(spec: &FidelitySpec, extra: &[String], stages: Option<f64>) -> RunSpec {
    RunSpec {
        soc_initial: spec.soc0,
        overrides: [
            truck::applicable(&spec.overrides, Truck::Hybrid),
            extra.to_vec(),
        ]
        .concat(),
        in_process: true,
        stage_log: stages,
        ..RunSpec::new(Truck::Hybrid, &spec.cycle, &spec.fmu_dir)
    }
}

/// Runs the check `spec` asks for.
pub fn fidelity(spec: &FidelitySpec) -> Result<Fidelity> {
    let p = plan(spec)?;
    let truck_run = |strategy: Strategy, extra: &[String]| -> Result<Summary> {
        let run = RunSpec {
            strategy,
            ..truck_spec(spec, extra, Some(p.problem.dt))
        };
        Ok(charge_balanced(&run)?)
    };
    let replay = [format!("controller.dp_policy_file={}", p.policy.display())];
    let open = [
        format!("controller.dp_policy_file={}", p.model_policy.display()),
        "controller.dp_open_loop=true".into(),
    ];
    let open_loop = run::run(&RunSpec {
        strategy: Strategy::Dp,
        ..truck_spec(spec, &open, Some(p.problem.dt))
    })?;
    assemble(&Inputs {
        cycle: &spec.cycle,
        soc0: spec.soc0,
        problem: &p.problem,
        model: &p.model,
        drive: &p.cycle,
        study: &p.study,
        planned: &p.planned,
        rules: &truck_run(Strategy::RuleBased, &[])?,
        ecms: &truck_run(Strategy::Ecms, &[])?,
        learned: &truck_run(Strategy::Learned, &[])?,
        dp: &truck_run(Strategy::Dp, &replay)?,
        open_loop: &open_loop,
    })
}

/// What the check is made from: the DP's study on the model (and its plan carried onto the
/// truck), and the truck's runs from the same start SOC: each causal strategy and the DP's
/// replay charge-balanced, the model's plan fed open loop.
pub struct Inputs<'a> {
    pub cycle: &'a str,
    pub soc0: f64,
    pub problem: &'a optimal::HybridDp,
    pub model: &'a HybridModel,
    pub drive: &'a fmu_controller::DriveCycle,
    pub study: &'a optimal::DpStudy,
    pub planned: &'a [optimal::PlannedStage],
    pub rules: &'a Summary,
    pub ecms: &'a Summary,
    pub learned: &'a Summary,
    pub dp: &'a Summary,
    pub open_loop: &'a Summary,
}

/// The check from its inputs: the model's books of each trajectory beside the truck's.
pub fn assemble(i: &Inputs) -> Result<Fidelity> {
    let on_model = |decisions: &[(usize, usize)]| {
        optimal::ledger(i.problem, i.model, i.drive, decisions, i.soc0).map_err(anyhow::Error::msg)
    };
    let s = i.study;
    let causal: [(&'static str, &Summary, &SimplifiedRun, f64); 3] = [
        ("rule-based", i.rules, &s.rules, s.dp_at_rules_soc.fuel_kg),
        ("ECMS", i.ecms, &s.ecms, s.dp_at_ecms_soc.fuel_kg),
        (
            "learned rules",
            i.learned,
            &s.learned,
            s.dp_at_learned_soc.fuel_kg,
        ),
    ];
    let mut pairs = Vec::new();
    for (name, truck, run, _) in &causal {
        let (books, stages) = on_model(&run.decisions)?;
        pairs.push(pair(name, books, stages, truck, CAUSAL_TOLERANCE));
    }
    let plan: Vec<(usize, usize)> = i.planned.iter().map(|s| (s.mode, s.torque_level)).collect();
    let (plan_books, plan_stages) = on_model(&plan)?;
    pairs.push(pair(
        MODEL_PLAN,
        plan_books.clone(),
        plan_stages.clone(),
        i.dp,
        DP_TOLERANCE,
    ));
    pairs.push(pair(
        OPEN_LOOP,
        plan_books,
        plan_stages,
        i.open_loop,
        DP_TOLERANCE,
    ));
    let rolled = s
        .on_truck
        .as_ref()
        .ok_or_else(|| anyhow::anyhow!("the study made no plan on the truck"))?;
    let replay = ReplayCheck {
        plan_fuel_kg: rolled.fuel_kg,
        plan_soc_end: rolled.soc_end,
        replay: i.dp.ledger(),
        changed_stages: rolled.changed_stages,
        tried: rolled.tried,
        seconds: rolled.seconds,
        kept_model_plan: rolled.kept_model_plan.clone(),
    };
    let dp_mpg = i.dp.reported_mpg();
    let margins = causal
        .iter()
        .map(|(name, truck, run, dp_fuel)| Margin {
            over: name,
            model_percent: 100.0 * (1.0 - dp_fuel / run.fuel_kg),
            truck_percent: 100.0 * (1.0 - truck.reported_mpg() / dp_mpg),
            truck_mpg: truck.reported_mpg(),
            dp_truck_mpg: dp_mpg,
        })
        .collect();
    Ok(Fidelity {
        cycle: i.cycle.to_owned(),
        soc0: i.soc0,
        pairs,
        replay,
        margins,
    })
}

/// A pair from the model's books and stages and the truck's run.
fn pair(
    name: &'static str,
    model: Ledger,
    model_stages: Vec<Stage>,
    truck: &Summary,
    tolerance: Tolerance,
) -> Pair {
    Pair {
        name,
        model,
        truck: truck.ledger(),
        tolerance,
        model_stages,
        truck_stages: truck.stages.clone(),
    }
}
