//! `hevesim sensitivity`: how much each number the paper does not give moves Table 1.
//!
//! Every parameter below is a row of docs/assumptions.md marked chosen, or taken from a stand-in
//! (ADVISOR's public components for the paper's unpublished ones). Each is set to the low and
//! the high end of its range, one at a time, and the whole comparison runs: the conventional
//! truck, the charge-balanced rules and the DP (re-solved on the perturbed model, replayed and
//! charge-balanced). The points run in parallel on every core.

use crate::calibrate::truck_value;
use anyhow::{Context, Result};
use master::comparison::{compare, Comparison, ComparisonSpec};
use master::truck::Truck;
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// How far a parameter is moved.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Range {
    /// ± this fraction of the truck's value.
    Relative(f64),
    /// From, to (in the parameter's SI unit).
    Absolute(f64, f64),
}

impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Range::Relative(r) => write!(f, "±{} % of its value", 100.0 * r),
            Range::Absolute(a, b) => write!(f, "{a:.4} to {b:.4} (SI)"),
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

const RPM: f64 = std::f64::consts::PI / 30.0;

/// ±10 % where nothing better is known (the default).
const TEN: Range = Range::Relative(0.10);

/// The studied parameters; their values and sources are in docs/assumptions.md.
pub const UNCERTAIN: &[Uncertain] = &[
    Uncertain { name: "engine.fuel_map_scale", range: Range::Absolute(0.9, 1.1), why: "ADVISOR's FC_CI163 map stands in for the paper's own engine code: ±10 % in fuel at equal torque" },
    Uncertain { name: "engine.idle_speed", range: Range::Absolute(700.0 * RPM, 900.0 * RPM), why: "ADVISOR's 800 rpm; medium-duty diesels idle at 700–900 rpm" },
    Uncertain { name: "engine.turbo_time_constant", range: Range::Relative(0.5), why: "chosen 0.5 s; turbo lags of 0.25–0.75 s" },
    Uncertain { name: "driveline.converter_k_scale", range: TEN, why: "converter capacity from one dealer's stall-speed figure" },
    Uncertain { name: "driveline.shift_torque_phase", range: Range::Absolute(0.1, 0.2), why: "chosen 0.15 s; automatic transmissions' torque phases of 0.1–0.2 s" },
    Uncertain { name: "driveline.shift_inertia_phase", range: Range::Absolute(0.3, 0.5), why: "chosen 0.4 s; inertia phases of 0.3–0.5 s" },
    Uncertain { name: "driveline.clutch_capacity", range: TEN, why: "chosen shift-clutch capacity" },
    Uncertain { name: "driveline.motor_coupling_efficiency", range: Range::Absolute(0.97, 0.99), why: "chosen 0.98 for one gear mesh; 0.97–0.99" },
    Uncertain { name: "driveline.driveshaft_damping", range: TEN, why: "chosen driveshaft damping" },
    Uncertain { name: "vehicle.rolling_resistance", range: TEN, why: "EPA GEM's vocational baseline tyre stands in for the 4700's tyres" },
    Uncertain { name: "vehicle.bearing_damping", range: TEN, why: "the paper's 3.0 N·m·s/rad applied per driven axle (chosen)" },
    Uncertain { name: "vehicle.slip_stiffness", range: TEN, why: "chosen longitudinal slip stiffness" },
    Uncertain { name: "vehicle.cg_height_over_wheelbase", range: TEN, why: "chosen CG height for load transfer" },
    Uncertain { name: "battery.capacity", range: TEN, why: "ADVISOR's PB25 module stands in for the paper's pack" },
    Uncertain { name: "battery.ohmic_resistance", range: TEN, why: "chosen share of the module's DC resistance" },
    Uncertain { name: "battery.polarization_share", range: Range::Absolute(0.6, 0.8), why: "chosen 70 % of the non-ohmic resistance in the slow branch" },
    Uncertain { name: "battery.polarization_capacitance", range: TEN, why: "chosen for a 60–144 s diffusion time constant" },
    Uncertain { name: "battery.incipient_capacitance", range: TEN, why: "chosen for a 2–5 s charge-transfer time constant" },
    Uncertain { name: "motor.time_constant", range: TEN, why: "chosen 50 ms torque response" },
    Uncertain { name: "controller.driver_kp", range: TEN, why: "chosen driver gain" },
    Uncertain { name: "controller.driver_ki", range: TEN, why: "chosen driver gain" },
    Uncertain { name: "controller.driver_preview", range: TEN, why: "chosen driver preview" },
    Uncertain { name: "controller.p_ch", range: TEN, why: "the paper gives no recharge power; chosen 10 kW" },
    Uncertain { name: "controller.engine_min_on_time", range: TEN, why: "chosen 3 s minimum on time (not in the paper)" },
    Uncertain { name: "controller.shift_min_interval", range: TEN, why: "chosen 2 s between shifts" },
    Uncertain { name: "controller.upshift_full_load_speed", range: Range::Absolute(2250.0 * RPM, 2450.0 * RPM), why: "chosen 2350 rpm full-load upshift; ±100 rpm" },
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

/// Runs the study over `params` on top of `base` overrides, on `jobs` threads (0: every core).
pub fn run(
    fmu_dir: &Path,
    step: f64,
    base: &[String],
    params: &[Uncertain],
    jobs: usize,
) -> Result<Study> {
    let mut points: Vec<Vec<String>> = vec![base.to_vec()];
    let mut ends = Vec::new();
    for u in params {
        // The conventional truck's value where it has the component, else the hybrid's.
        let value = truck_value(u.name, Truck::Conventional, fmu_dir)
            .or_else(|_| truck_value(u.name, Truck::Hybrid, fmu_dir))?;
        let (low, high) = match u.range {
            Range::Relative(f) => (value * (1.0 - f), value * (1.0 + f)),
            Range::Absolute(a, b) => (a, b),
        };
        for v in [low, high] {
            let mut o = base.to_vec();
            o.push(format!("{}={v}", u.name));
            points.push(o);
        }
        ends.push((value, low, high));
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
        .zip(&ends)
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

/// Writes `sensitivity.json`, `report.md` and the tornado figure into `out`.
pub fn write(study: &Study, out: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    cosim::output::write_atomically(
        &out.join("sensitivity.json"),
        serde_json::to_string_pretty(study)?.as_bytes(),
    )?;
    let figures = crate::figures::tornado(&out.join("tornado"), study)?;
    let mut md =
        String::from("# Sensitivity of Table 1 to the numbers the paper does not give\n\n");
    writeln!(
        md,
        "Each parameter at the low and the high end of its range, one at a time; every point runs the conventional truck, the rules and the DP (re-solved), the hybrids charge-balanced per SAE J2711, at a {} s step.\n",
        study.step
    )?;
    let b = study.base;
    writeln!(
        md,
        "Base: conventional {:.2} MPG, rule-based {:.2} MPG ({:+.1} %), DP {:.2} MPG ({:+.1} %){}.\n",
        b.conventional_mpg,
        b.rule_based_mpg,
        b.rule_based_gain,
        b.dp_mpg,
        b.dp_gain,
        if study.base_parameters.is_empty() {
            String::new()
        } else {
            format!(" with {}", study.base_parameters.join(", "))
        }
    )?;
    writeln!(md, "![tornado](tornado.png)\n")?;
    writeln!(md, "| parameter | range (SI) | conventional MPG | rule-based MPG | DP MPG | rule-based gain | DP gain | ECMS MPG | learned rules MPG | why this range |\n|---|---|---|---|---|---|---|---|---|---|")?;
    let mut sorted: Vec<&Swing> = study.swings.iter().collect();
    sorted.sort_by(|a, b| {
        b.swing(0)
            .max(b.swing(1))
            .total_cmp(&a.swing(0).max(a.swing(1)))
    });
    for s in sorted {
        let cell = |k: usize| {
            let (l, h) = (s.low.figures()[k].1, s.high.figures()[k].1);
            format!("{l:.2} → {h:.2}")
        };
        writeln!(
            md,
            "| `{}` | {:.4} → {:.4} (base {:.4}) | {} | {} | {} | {} | {} | {} | {} | {}{} |",
            s.name,
            s.low_value,
            s.high_value,
            s.base_value,
            cell(0),
            cell(1),
            cell(2),
            cell(3),
            cell(4),
            cell(5),
            cell(6),
            s.why,
            if s.low.trusted && s.high.trusted {
                ""
            } else {
                " (a point failed its own checks)"
            }
        )?;
    }
    let report = out.join("report.md");
    cosim::output::write_atomically(&report, md.as_bytes())?;
    let mut files = vec![out.join("sensitivity.json"), report];
    files.extend(figures);
    Ok(files)
}
