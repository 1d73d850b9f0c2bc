//! `hevesim learn`: the controller's learned rules ([`fmu_controller::LearnedRules`]) fitted to
//! the DP's optimal decisions — the paper's next step (solve the DP, study its policy, extract
//! rules). Each cycle's DP is solved on the simplified model from SOC 0.6; every traction stage
//! of its plan is a sample (request, speed, SOC → engine on, engine power), the request being
//! the controller's own ([`optimal::HybridDp::request`]: the shafts' power of the way the plan
//! runs when the stage begins), the very quantity the controller applies the rules to. The on/off line is
//! fitted to the stages where the DP chose (not those its minimum on time held the engine on
//! in), the power law to the stages after the start's; the on/off line is the one that
//! misclassifies the fewest stages (a grid search: three numbers, exhaustively,
//! rather than an optimiser that could stop in a local minimum of a step function); the power
//! law is the least-squares fit over the stages the DP ran the engine in.

use crate::optimal::{self, HybridDp, HybridModel};
use crate::truck;
use crate::truck::params::ParamFile;
use fmu_controller::LearnedRules;
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

/// One traction stage of a DP plan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// The driver's power request [W], > 0.
    pub p_req: f64,
    pub speed: f64,
    pub soc: f64,
    pub engine_on: bool,
    /// Engine shaft power the DP chose [W]: what the controller's split commands the engine.
    pub p_e: f64,
    /// The DP chose the engine's state (it was not held on by the minimum on time).
    pub free: bool,
    /// The engine ran in the stage before too (its power is not a start's).
    pub running: bool,
}

/// The fit and how well it reproduces the DP.
#[derive(Debug, Clone, Serialize)]
pub struct Fit {
    pub rules: LearnedRules,
    pub samples: usize,
    /// Stages whose engine on/off the rules decide as the DP did [1].
    pub on_off_agreement: f64,
    /// RMS error of the engine power law over the DP's engine-on stages [W].
    pub power_rms_w: f64,
    pub cycles: Vec<String>,
}

/// The traction stages of the DP plan of `cycle` with the FMUs in `fmu_dir`.
pub fn samples(fmu_dir: &Path, model: &HybridModel, cycle: &str) -> Result<Vec<Sample>, String> {
    let drive = truck::load_cycle(fmu_dir, cycle).map_err(|e| e.to_string())?;
    let problem = HybridDp::for_cycle(
        model,
        &drive,
        optimal::DP_SOC_POINTS,
        optimal::DP_TORQUE_LEVELS,
    );
    let (_, planned) = optimal::solve(&problem, crate::run::SOC0, None)?;
    let held = 2..=problem.min_on_stages();
    // The way the truck ran in the stage before each: what the controller's request follows.
    let running: Vec<Option<(usize, usize)>> = std::iter::once(None)
        .chain(planned.iter().map(|p| {
            p.engine_on
                .then(|| (usize::from(p.gear) - 1, p.torque_level))
        }))
        .collect();
    Ok(problem
        .demand
        .iter()
        .zip(&planned)
        .enumerate()
        .map(|(k, (d, p))| (d, p, problem.request(k, running[k])))
        .filter(|(d, _, request)| d.pinion_power > 0.0 && *request > 0.0)
        .map(|(d, p, request)| Sample {
            p_req: request,
            speed: d.speed,
            soc: p.soc,
            engine_on: p.engine_on,
            p_e: if p.engine_on {
                p.engine_torque_nm * p.engine_speed_rad_s
            } else {
                0.0
            },
            free: !held.contains(&p.on_stages),
            running: p.on_stages >= 2,
        })
        .collect())
}

/// Fits the rules to `samples` (centred on SOC 0.6); refuses samples that cannot fix the power
/// law (fewer than three independent running stages).
pub fn fit(samples: &[Sample], cycles: &[String]) -> Result<Fit, String> {
    let target = crate::run::SOC0;
    let base = LearnedRules {
        soc_target: target,
        ..LearnedRules::default()
    };
    // The on/off line: every combination of the grid, the fewest disagreements first, the
    // simplest (lowest) values on ties. The line may only rise with SOC (the engine comes on
    // sooner as the charge falls): the plans stay within a few thousandths of 0.6, too close
    // to fix the slope's sign, and a line that fell with SOC would run the pack flat.
    let grid: Vec<(f64, f64, f64)> = (0..=60)
        .flat_map(|p| {
            (0..=10).flat_map(move |s| {
                [0.0, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0]
                    .into_iter()
                    .map(move |v| (2000.0 * f64::from(p), 2.0e5 * f64::from(s), v))
            })
        })
        .collect();
    let free: Vec<&Sample> = samples.iter().filter(|s| s.free).collect();
    let wrong = |&(p_on, p_on_soc, v_on): &(f64, f64, f64)| {
        let r = LearnedRules {
            p_on,
            p_on_soc,
            v_on,
            ..base.clone()
        };
        free.iter()
            .filter(|s| r.engine_wanted(s.p_req, s.speed, s.soc) != s.engine_on)
            .count()
    };
    let (p_on, p_on_soc, v_on) = grid
        .par_iter()
        .map(|g| (wrong(g), *g))
        .min_by(|a, b| a.0.cmp(&b.0).then(a.1 .0.total_cmp(&b.1 .0)))
        .map_or((base.p_on, 0.0, 0.0), |(_, g)| g);
    // The power law: least squares of p_e on (p_req, 1, target − soc) over the stages the engine
    // ran in by the DP's choice, its start's excepted.
    let on: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.engine_on && s.running && s.free)
        .collect();
    let x = |s: &Sample| [s.p_req, 1.0, target - s.soc];
    let mut ata = [[0.0; 3]; 3];
    let mut atb = [0.0; 3];
    for s in &on {
        let xs = x(s);
        for i in 0..3 {
            atb[i] += xs[i] * s.p_e;
            for j in 0..3 {
                ata[i][j] += xs[i] * xs[j];
            }
        }
    }
    let [gain, offset, soc_gain] = solve3(ata, atb).ok_or_else(|| {
        format!(
            "the engine power law cannot be fitted: its {} running stages of the DP's plans do not fix a slope in request and SOC (the system of least squares is singular)",
            on.len()
        )
    })?;
    let rules = LearnedRules {
        p_on,
        p_on_soc,
        v_on,
        gain,
        offset,
        soc_gain,
        soc_target: target,
    };
    let agree = free
        .iter()
        .filter(|s| rules.engine_wanted(s.p_req, s.speed, s.soc) == s.engine_on)
        .count();
    let rms = (on
        .iter()
        .map(|s| (s.p_e - (gain * s.p_req + offset + soc_gain * (target - s.soc))).powi(2))
        .sum::<f64>()
        / on.len().max(1) as f64)
        .sqrt();
    Ok(Fit {
        rules,
        samples: samples.len(),
        on_off_agreement: agree as f64 / free.len().max(1) as f64,
        power_rms_w: rms,
        cycles: cycles.to_vec(),
    })
}

/// A 3 × 3 symmetric (least-squares) system by Cramer's rule; `None` when singular.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    // A Gram matrix's determinant over the product of its diagonal is 1 for independent
    // columns and 0 for dependent ones, whatever their units (watts, SOC).
    let diagonal = a[0][0] * a[1][1] * a[2][2];
    let independent = d.abs() > 1e-12 * diagonal.abs();
    if !independent {
        return None;
    }
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let mut m = a;
        for i in 0..3 {
            m[i][k] = b[i];
        }
        *o = det(m) / d;
    }
    Some(out)
}

/// Solves the DP over each of `cycles` (in parallel) with the FMUs in `fmu_dir` and fits the
/// rules to all their traction stages.
pub fn learn(fmu_dir: &Path, cycles: &[String], overrides: &[String]) -> Result<Fit, String> {
    let model = HybridModel::with_overrides(fmu_dir, overrides)?;
    let all: Vec<Vec<Sample>> = cycles
        .par_iter()
        .map(|c| samples(fmu_dir, &model, c))
        .collect::<Result<_, _>>()?;
    fit(&all.concat(), cycles)
}

impl Fit {
    /// The fitted rules as a parameter file for `--strategy learned --params`, saying the
    /// `cycles` they were fitted over.
    pub fn parameter_file(&self, cycles: &[String]) -> ParamFile {
        ParamFile {
            description: format!(
                "rules fitted to the DP's decisions over {} by `hevesim learn`; use with --strategy learned",
                cycles.join(", ")
            ),
            parameters: overrides(&self.rules)
                .into_iter()
                .map(|(k, v)| (k, serde_json::json!(v)))
                .collect(),
        }
    }
}

/// The fit as `controller.learned_*` overrides, as a parameter file holds them.
pub fn overrides(r: &LearnedRules) -> Vec<(String, f64)> {
    [
        ("learned_p_on", r.p_on),
        ("learned_p_on_soc", r.p_on_soc),
        ("learned_v_on", r.v_on),
        ("learned_gain", r.gain),
        ("learned_offset", r.offset),
        ("learned_soc_gain", r.soc_gain),
    ]
    .into_iter()
    .map(|(n, v)| (format!("controller.{n}"), v))
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_recovers_rules_that_made_the_samples() {
        let truth = LearnedRules {
            p_on: 24_000.0,
            p_on_soc: 400_000.0,
            v_on: 2.0,
            gain: 0.9,
            offset: 8_000.0,
            soc_gain: 200_000.0,
            soc_target: 0.6,
        };
        let samples: Vec<Sample> = (0..2000)
            .map(|k| {
                let p_req = 1_000.0 + 97.0 * f64::from(k % 1000);
                let speed = f64::from(k % 13);
                let soc = 0.55 + 0.1 * f64::from(k % 17) / 16.0;
                let on = truth.engine_wanted(p_req, speed, soc);
                Sample {
                    p_req,
                    speed,
                    soc,
                    engine_on: on,
                    p_e: if on {
                        truth.engine_power(p_req, soc)
                    } else {
                        0.0
                    },
                    free: true,
                    running: true,
                }
            })
            .collect();
        let f = fit(&samples, &[]).unwrap();
        assert_eq!(f.on_off_agreement, 1.0, "{:?}", f.rules);
        assert!((f.rules.gain - 0.9).abs() < 1e-9 && (f.rules.offset - 8_000.0).abs() < 1e-3);
        assert!((f.rules.soc_gain - 200_000.0).abs() < 1e-3 && f.power_rms_w < 1e-6);
    }

    #[test]
    fn a_fit_that_cannot_fix_the_law_is_refused() {
        // Every running stage at one request and one SOC: no slope to fit.
        let same = Sample {
            p_req: 30e3,
            speed: 10.0,
            soc: 0.6,
            engine_on: true,
            p_e: 35e3,
            free: true,
            running: true,
        };
        let e = fit(&[same; 50], &[]).unwrap_err();
        assert!(
            e.contains("cannot be fitted") && e.contains("50 running stages"),
            "{e}"
        );
    }
}
