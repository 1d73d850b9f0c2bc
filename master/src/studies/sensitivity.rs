//! `hevesim sensitivity`: how much each number the paper does not give moves Table 1.
//!
//! Every parameter below is a row of docs/assumptions.md marked chosen, or taken from a stand-in
//! (ADVISOR's public components for the paper's unpublished ones). Each is set to the low and
//! the high end of its range around the studied truck's own value (with a parameter file, the
//! calibrated truck's), one at a time, and the whole comparison runs: the conventional truck,
//! the charge-balanced rules and the DP (re-solved on the perturbed model, replayed and
//! charge-balanced). The points run in parallel on every core.

use crate::studies::comparison::{compare, Comparison, ComparisonSpec};
use crate::truck::{self, Truck};
use crate::units::RPM;
use anyhow::{Context, Result};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

/// How far a parameter is moved from the studied truck's value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Range {
    /// ± this fraction of the truck's value.
    Relative(f64),
    /// ± this much, in the parameter's SI unit.
    Offset(f64),
}

impl Range {
    /// The low and the high end around `value`.
    pub fn ends(self, value: f64) -> (f64, f64) {
        match self {
            Range::Relative(f) => (value * (1.0 - f), value * (1.0 + f)),
            Range::Offset(d) => (value - d, value + d),
        }
    }
}

impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Range::Relative(r) => write!(f, "±{} % of its value", 100.0 * r),
            Range::Offset(d) => write!(f, "±{d:.4} (SI) of its value"),
        }
    }
}

/// A number the paper does not give, with the range it is studied over and why.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Uncertain {
    pub name: &'static str,
    pub range: Range,
    pub why: &'static str,
}

/// ±10 % where nothing better is known (the default).
const TEN: Range = Range::Relative(0.10);

/// The studied parameters; their values and sources are in docs/assumptions.md.
pub const UNCERTAIN: &[Uncertain] = &[
    Uncertain { name: "engine.fuel_map_scale", range: TEN, why: "ADVISOR's FC_CI163 map stands in for the paper's own engine code: ±10 % in fuel at equal torque" },
    Uncertain { name: "engine.idle_speed", range: Range::Offset(100.0 * RPM), why: "ADVISOR's 800 rpm; medium-duty diesels idle at 700–900 rpm" },
    Uncertain { name: "engine.turbo_time_constant", range: Range::Relative(0.5), why: "chosen 0.5 s; turbo lags of 0.25–0.75 s" },
    Uncertain { name: "driveline.converter_k_scale", range: TEN, why: "converter capacity from one dealer's stall-speed figure" },
    Uncertain { name: "driveline.shift_torque_phase", range: Range::Offset(0.05), why: "chosen 0.15 s; automatic transmissions' torque phases of 0.1–0.2 s" },
    Uncertain { name: "driveline.shift_inertia_phase", range: Range::Offset(0.1), why: "chosen 0.4 s; inertia phases of 0.3–0.5 s" },
    Uncertain { name: "driveline.clutch_capacity", range: TEN, why: "chosen shift-clutch capacity" },
    Uncertain { name: "driveline.motor_coupling_efficiency", range: Range::Offset(0.01), why: "chosen 0.98 for one gear mesh; 0.97–0.99" },
    Uncertain { name: "driveline.driveshaft_damping", range: TEN, why: "chosen driveshaft damping" },
    Uncertain { name: "vehicle.rolling_resistance", range: TEN, why: "EPA GEM's vocational baseline tyre stands in for the 4700's tyres" },
    Uncertain { name: "vehicle.bearing_damping", range: TEN, why: "the paper's 3.0 N·m·s/rad applied per driven axle (chosen)" },
    Uncertain { name: "vehicle.slip_stiffness", range: TEN, why: "chosen longitudinal slip stiffness" },
    Uncertain { name: "vehicle.cg_height_over_wheelbase", range: TEN, why: "chosen CG height for load transfer" },
    Uncertain { name: "battery.capacity", range: TEN, why: "ADVISOR's PB25 module stands in for the paper's pack" },
    Uncertain { name: "battery.ohmic_resistance", range: TEN, why: "chosen share of the module's DC resistance" },
    Uncertain { name: "battery.polarization_share", range: Range::Offset(0.1), why: "chosen 70 % of the non-ohmic resistance in the slow branch" },
    Uncertain { name: "battery.polarization_capacitance", range: TEN, why: "chosen for a 60–144 s diffusion time constant" },
    Uncertain { name: "battery.incipient_capacitance", range: TEN, why: "chosen for a 2–5 s charge-transfer time constant" },
    Uncertain { name: "motor.time_constant", range: TEN, why: "chosen 50 ms torque response" },
    Uncertain { name: "controller.driver_kp", range: TEN, why: "chosen driver gain" },
    Uncertain { name: "controller.driver_ki", range: TEN, why: "chosen driver gain" },
    Uncertain { name: "controller.driver_preview", range: TEN, why: "chosen driver preview" },
    Uncertain { name: "controller.driver_driveline_efficiency", range: Range::Offset(0.15), why: "chosen 0.85; measured over FUDS at pedal above 0.8, the tyres get 0.70 (conventional) to 0.75 (hybrid) of the shaft power" },
    Uncertain { name: "controller.p_ch", range: TEN, why: "the paper gives no recharge power; chosen 10 kW" },
    Uncertain { name: "controller.engine_min_on_time", range: TEN, why: "chosen 3 s minimum on time (not in the paper)" },
    Uncertain { name: "controller.shift_min_interval", range: TEN, why: "chosen 2 s between shifts" },
    Uncertain { name: "controller.upshift_full_load_speed", range: Range::Offset(100.0 * RPM), why: "chosen 2350 rpm full-load upshift; ±100 rpm" },
];

/// Table 1's five figures for one parameter set, and beyond the paper the MPG of ECMS and of
/// the learned rules.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Outcome {
    pub conventional_mpg: f64,
    pub rule_based_mpg: f64,
    pub dp_mpg: f64,
    /// Charge-balanced gains over the conventional truck [%].
    pub rule_based_gain: f64,
    pub dp_gain: f64,
    /// Beyond the paper, charge-balanced [mi/gal].
    pub ecms_mpg: f64,
    pub learned_mpg: f64,
    /// Whether every result passed its own checks.
    pub trusted: bool,
}

impl Outcome {
    fn of(c: &Comparison) -> Outcome {
        Outcome {
            conventional_mpg: c.conventional.reported_mpg(),
            rule_based_mpg: c.rule_based.reported_mpg(),
            dp_mpg: c.dp.reported_mpg(),
            rule_based_gain: c.gain(&c.rule_based),
            dp_gain: c.gain(&c.dp),
            ecms_mpg: c.ecms.reported_mpg(),
            learned_mpg: c.learned.reported_mpg(),
            trusted: c.results().iter().all(|(_, s)| s.trusted),
        }
    }

    /// The figures with their names and units, in a fixed order: Table 1's five, then ECMS
    /// and the learned rules.
    pub fn figures(&self) -> [(&'static str, f64); 7] {
        [
            ("conventional MPG", self.conventional_mpg),
            ("rule-based MPG", self.rule_based_mpg),
            ("DP MPG", self.dp_mpg),
            ("rule-based gain [%]", self.rule_based_gain),
            ("DP gain [%]", self.dp_gain),
            ("ECMS MPG", self.ecms_mpg),
            ("learned rules MPG", self.learned_mpg),
        ]
    }
}

/// One parameter moved to both ends of its range.
#[derive(Debug, Clone, Serialize)]
pub struct Swing {
    pub name: String,
    pub why: String,
    pub base_value: f64,
    pub low_value: f64,
    pub high_value: f64,
    pub low: Outcome,
    pub high: Outcome,
}

impl Swing {
    /// |high − low| of figure `k` of [`Outcome::figures`].
    pub fn swing(&self, k: usize) -> f64 {
        (self.high.figures()[k].1 - self.low.figures()[k].1).abs()
    }
}

/// The whole study.
#[derive(Debug, Clone, Serialize)]
pub struct Study {
    pub base: Outcome,
    pub base_parameters: Vec<String>,
    pub step: f64,
    pub swings: Vec<Swing>,
}

/// The studied parameters: all of [`UNCERTAIN`], or those named in `only` (with a did-you-mean).
pub fn select(only: &[String]) -> Result<Vec<Uncertain>> {
    if only.is_empty() {
        return Ok(UNCERTAIN.to_vec());
    }
    only.iter()
        .map(|name| {
            UNCERTAIN
                .iter()
                .find(|u| u.name == name)
                .copied()
                .with_context(|| {
                    let closest = UNCERTAIN
                        .iter()
                        .min_by_key(|u| strsim::levenshtein(u.name, name))
                        .map_or("", |u| u.name);
                    format!(
                        "\"{name}\" is not one of the studied parameters; did you mean \"{closest}\"? (hevesim sensitivity --list shows them)"
                    )
                })
        })
        .collect()
}

/// The studied truck's value of `u` (with the `base` overrides: the conventional truck's where
/// it has the component, else the hybrid's) and the low and high end around it.
pub fn ends(u: &Uncertain, base: &[String], fmu_dir: &Path) -> Result<(f64, f64, f64)> {
    let value = truck::real_value(u.name, Truck::Conventional, base, fmu_dir)
        .or_else(|_| truck::real_value(u.name, Truck::Hybrid, base, fmu_dir))
        .map_err(anyhow::Error::msg)?;
    let (low, high) = u.range.ends(value);
    Ok((value, low, high))
}

/// Runs the study over `params` on top of `base` overrides, on `jobs` threads (0: every core).
pub fn run(
    fmu_dir: &Path,
    step: f64,
    base: &[String],
    params: &[Uncertain],
    jobs: usize,
) -> Result<Study> {
    let mut points: Vec<Vec<String>> = vec![base.to_vec()];
    let mut moved = Vec::new();
    for u in params {
        let (value, low, high) = ends(u, base, fmu_dir)?;
        for v in [low, high] {
            let mut o = base.to_vec();
            o.push(format!("{}={v}", u.name));
            points.push(o);
        }
        moved.push((value, low, high));
    }
    let bar = indicatif::ProgressBar::new(points.len() as u64).with_style(
        indicatif::ProgressStyle::with_template(
            "sensitivity [{bar:40}] {pos}/{len} comparisons, eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    // The first failure ends the study (rayon stops handing out points once one fails).
    let outcomes: Result<Vec<Outcome>> = pool.install(|| {
        points
            .par_iter()
            .map(|overrides| {
                let c = compare(&ComparisonSpec {
                    fmu_dir: fmu_dir.to_owned(),
                    step,
                    overrides: overrides.clone(),
                    out: None,
                    progress: false,
                    study: false,
                    twin: false,
                })
                .with_context(|| {
                    if overrides.is_empty() {
                        "the base comparison".to_string()
                    } else {
                        format!("the comparison with {}", overrides.join(", "))
                    }
                })?;
                bar.inc(1);
                Ok(Outcome::of(&c))
            })
            .collect()
    });
    bar.finish_and_clear();
    let outcomes = outcomes?;
    let swings = params
        .iter()
        .zip(&moved)
        .enumerate()
        .map(|(k, (u, &(base_value, low_value, high_value)))| Swing {
            name: u.name.into(),
            why: u.why.into(),
            base_value,
            low_value,
            high_value,
            low: outcomes[1 + 2 * k],
            high: outcomes[2 + 2 * k],
        })
        .collect();
    Ok(Study {
        base: outcomes[0],
        base_parameters: base.to_vec(),
        step,
        swings,
    })
}
