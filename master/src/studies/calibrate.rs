//! `hevesim calibrate`: fits free parameters, that the paper leaves open, to targets measured on
//! the conventional truck, and writes them as a parameter file. The hybrids are never a target:
//! run on the calibrated set they are predictions.
//!
//! One free parameter and one target: Brent's bracketing root finder on (model − target); more:
//! Nelder–Mead on the sum of squared relative errors (both from argmin).

use crate::run;
use crate::run::{RunSpec, Summary};
use crate::truck::params::ParamFile;
use crate::truck::{self, Truck};
use anyhow::{bail, Context, Result};
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::brent::BrentRoot;
use argmin::solver::neldermead::NelderMead;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;

/// What a target measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Fuel economy [mi/US gal].
    Mpg,
    /// Time of a launch cycle [s].
    LaunchTime,
}

/// A value the conventional truck must reproduce: `conventional.<cycle>.<metric>=<value>`.
#[derive(Debug, Clone, Serialize)]
pub struct Target {
    pub name: String,
    pub cycle: String,
    pub metric: Metric,
    pub value: f64,
}

impl Target {
    /// Parses `conventional.fuds.mpg=10.39` (cycles as `fuds --cycle` takes them; metrics `mpg`,
    /// `launch_time`).
    pub fn parse(text: &str) -> Result<Target> {
        let (name, value) = text
            .split_once('=')
            .with_context(|| format!("target \"{text}\" is not truck.cycle.metric=value"))?;
        let value: f64 = value
            .trim()
            .parse()
            .with_context(|| format!("target \"{text}\": \"{value}\" is not a number"))?;
        if !(value.is_finite() && value > 0.0) {
            bail!("target \"{text}\": {value} is not a positive finite number");
        }
        let parts: Vec<&str> = name.split('.').collect();
        let [truck, cycle, metric] = parts[..] else {
            bail!("target \"{text}\" is not truck.cycle.metric=value (e.g. conventional.fuds.mpg=10.39)");
        };
        match truck {
            "conventional" => {}
            "hybrid" => bail!(
                "target \"{text}\": calibration uses the conventional truck alone, so that the hybrid results stay predictions"
            ),
            other => bail!("target \"{text}\": no truck \"{other}\" (conventional)"),
        }
        let metric = match metric {
            "mpg" => Metric::Mpg,
            "launch_time" => Metric::LaunchTime,
            other => bail!("target \"{text}\": no metric \"{other}\" (mpg, launch_time)"),
        };
        let cycle = if cycle == "fuds" { "udds" } else { cycle };
        Ok(Target {
            name: name.into(),
            cycle: cycle.into(),
            metric,
            value,
        })
    }

    fn measure(&self, s: &Summary) -> Result<f64> {
        match self.metric {
            Metric::Mpg if !s.reported_mpg().is_finite() => bail!(
                "{}: the run's fuel economy is {} MPG ({} kg of fuel): nothing to fit",
                self.name,
                s.reported_mpg(),
                s.reported_fuel_kg()
            ),
            Metric::Mpg => Ok(s.reported_mpg()),
            Metric::LaunchTime => s
                .launch_time
                .with_context(|| format!("{}: the launch did not reach its target", self.name)),
        }
    }
}

/// A free parameter and the interval it is searched in.
#[derive(Debug, Clone, Serialize)]
pub struct Free {
    pub name: String,
    pub low: f64,
    pub high: f64,
}

impl Free {
    /// Parses `component.parameter` (searched from half to twice its value in the conventional
    /// truck with the `base` overrides) or `component.parameter=low:high`.
    pub fn parse(text: &str, base: &[String], fmu_dir: &Path) -> Result<Free> {
        let (name, range) = match text.split_once('=') {
            Some((n, r)) => (n, Some(r)),
            None => (text, None),
        };
        let (low, high) = match range {
            Some(r) => {
                let (a, b) = r.split_once(':').with_context(|| {
                    format!("free parameter \"{text}\": range \"{r}\" is not low:high")
                })?;
                let num = |v: &str| {
                    v.trim().parse::<f64>().with_context(|| {
                        format!("free parameter \"{text}\": \"{v}\" is not a number")
                    })
                };
                (num(a)?, num(b)?)
            }
            None => {
                let v = truck::real_value(name, Truck::Conventional, base, fmu_dir)
                    .map_err(anyhow::Error::msg)?;
                if v == 0.0 {
                    bail!("free parameter \"{name}\" is 0 in the conventional truck: give its range as {name}=low:high");
                }
                let (a, b) = (0.5 * v, 2.0 * v);
                (a.min(b), a.max(b))
            }
        };
        if low.is_nan() || high.is_nan() || low >= high {
            bail!("free parameter \"{text}\": the range must have low < high");
        }
        Ok(Free {
            name: name.into(),
            low,
            high,
        })
    }
}

/// One evaluation of the model.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    pub parameters: BTreeMap<String, f64>,
    pub values: BTreeMap<String, f64>,
}

/// The fit: what was asked, what came out, how.
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    pub method: &'static str,
    pub targets: Vec<Target>,
    pub free: Vec<Free>,
    pub base: Vec<String>,
    pub fitted: BTreeMap<String, f64>,
    /// Model value at the fit, per target.
    pub achieved: BTreeMap<String, f64>,
    /// (model − target) / target at the fit, per target.
    pub relative_errors: BTreeMap<String, f64>,
    pub evaluations: Vec<Evaluation>,
}

/// The model as the optimizer sees it: free parameter values → target values, each evaluation
/// recorded.
struct Model<'a> {
    fmu_dir: &'a Path,
    step: f64,
    base: &'a [String],
    free: &'a [Free],
    targets: &'a [Target],
    log: Mutex<Vec<Evaluation>>,
    bar: indicatif::ProgressBar,
}

impl Model<'_> {
    fn values(&self, x: &[f64]) -> Result<Vec<f64>> {
        let mut overrides = self.base.to_vec();
        let mut parameters = BTreeMap::new();
        for (f, v) in self.free.iter().zip(x) {
            overrides.push(format!("{}={v}", f.name));
            parameters.insert(f.name.clone(), *v);
        }
        let mut by_cycle: BTreeMap<&str, Summary> = BTreeMap::new();
        let mut values = Vec::new();
        for t in self.targets {
            if !by_cycle.contains_key(t.cycle.as_str()) {
                let spec = RunSpec {
                    step: self.step,
                    overrides: overrides.clone(),
                    ..RunSpec::new(Truck::Conventional, &t.cycle, self.fmu_dir)
                };
                by_cycle.insert(&t.cycle, run::run(&spec)?);
            }
            values.push(t.measure(&by_cycle[t.cycle.as_str()])?);
        }
        let text: Vec<String> = parameters
            .iter()
            .map(|(k, v)| format!("{k}={v:.6}"))
            .collect();
        self.bar.set_message(format!(
            "{} → {}",
            text.join(", "),
            self.targets
                .iter()
                .zip(&values)
                .map(|(t, v)| format!("{} {v:.3} (target {})", t.name, t.value))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        self.bar.inc(1);
        self.log.lock().expect("not poisoned").push(Evaluation {
            parameters,
            values: self
                .targets
                .iter()
                .zip(&values)
                .map(|(t, v)| (t.name.clone(), *v))
                .collect(),
        });
        Ok(values)
    }

    fn relative_errors(&self, values: &[f64]) -> Vec<f64> {
        self.targets
            .iter()
            .zip(values)
            .map(|(t, v)| (v - t.value) / t.value)
            .collect()
    }
}

/// One free parameter, one target: the root of (model − target).
struct Root<'a>(&'a Model<'a>);

impl CostFunction for Root<'_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, x: &f64) -> Result<f64, argmin::core::Error> {
        let v = self.0.values(&[*x])?;
        Ok(self.0.relative_errors(&v)[0])
    }
}

/// Several: least squares of the relative errors, out-of-range points priced out.
struct LeastSquares<'a>(&'a Model<'a>);

impl CostFunction for LeastSquares<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let outside = self
            .0
            .free
            .iter()
            .zip(x)
            .any(|(f, v)| *v < f.low || *v > f.high);
        if outside {
            return Ok(f64::INFINITY);
        }
        let v = self.0.values(x)?;
        Ok(self.0.relative_errors(&v).iter().map(|e| e * e).sum())
    }
}

/// Fits `free` to `targets` on top of the `base` overrides.
pub fn calibrate(
    fmu_dir: &Path,
    step: f64,
    base: &[String],
    free: &[Free],
    targets: &[Target],
) -> Result<Calibration> {
    if free.is_empty() || targets.is_empty() {
        bail!("calibration needs at least one --free parameter and one --target");
    }
    let bar = indicatif::ProgressBar::new_spinner().with_style(
        indicatif::ProgressStyle::with_template("calibrating {pos} runs {spinner} {wide_msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    let model = Model {
        fmu_dir,
        step,
        base,
        free,
        targets,
        log: Mutex::new(Vec::new()),
        bar,
    };
    let (method, fitted) = if free.len() == 1 && targets.len() == 1 {
        let f = &free[0];
        let ends = [model.values(&[f.low])?[0], model.values(&[f.high])?[0]];
        let goal = targets[0].value;
        if (ends[0] - goal) * (ends[1] - goal) > 0.0 {
            bail!(
                "{} = {goal} is not reached for {} in [{}, {}]: the model gives {:.3} and {:.3} there; widen the range ({}=low:high)",
                targets[0].name, f.name, f.low, f.high, ends[0], ends[1], f.name
            );
        }
        let solver = BrentRoot::new(f.low, f.high, 1e-5 * (f.high - f.low));
        let result = Executor::new(Root(&model), solver)
            .configure(|s| s.param(0.5 * (f.low + f.high)).max_iters(60))
            .run()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let x = *result
            .state()
            .get_best_param()
            .context("the root finder found no parameter")?;
        ("Brent root finder (argmin BrentRoot)", vec![x])
    } else {
        let start: Vec<f64> = free.iter().map(|f| 0.5 * (f.low + f.high)).collect();
        let mut simplex = vec![start.clone()];
        for (k, f) in free.iter().enumerate() {
            let mut p = start.clone();
            p[k] += 0.25 * (f.high - f.low);
            simplex.push(p);
        }
        let solver = NelderMead::new(simplex)
            .with_sd_tolerance(1e-8)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let result = Executor::new(LeastSquares(&model), solver)
            .configure(|s| s.max_iters(200))
            .run()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let x = result
            .state()
            .get_best_param()
            .context("Nelder-Mead found no parameters")?
            .clone();
        (
            "Nelder-Mead on squared relative errors (argmin NelderMead)",
            x,
        )
    };
    let values = model.values(&fitted)?;
    model.bar.finish_and_clear();
    let errors = model.relative_errors(&values);
    Ok(Calibration {
        method,
        targets: targets.to_vec(),
        free: free.to_vec(),
        base: base.to_vec(),
        fitted: free
            .iter()
            .zip(&fitted)
            .map(|(f, v)| (f.name.clone(), *v))
            .collect(),
        achieved: targets
            .iter()
            .zip(&values)
            .map(|(t, v)| (t.name.clone(), *v))
            .collect(),
        relative_errors: targets
            .iter()
            .zip(&errors)
            .map(|(t, e)| (t.name.clone(), *e))
            .collect(),
        evaluations: model.log.into_inner().expect("not poisoned"),
    })
}

/// The calibration as a parameter file: the base overrides' values and the fitted ones, with
/// the fit itself beside them.
pub fn write(c: &Calibration, base_file: Option<&Path>, path: &Path) -> Result<()> {
    let mut parameters: BTreeMap<String, serde_json::Value> = match base_file {
        Some(p) => ParamFile::read(p).map_err(anyhow::Error::msg)?.parameters,
        None => BTreeMap::new(),
    };
    for (k, v) in &c.fitted {
        parameters.insert(k.clone(), serde_json::json!(v));
    }
    let description = format!(
        "calibrated on the conventional truck alone ({}) by `hevesim calibrate`: {}",
        c.targets
            .iter()
            .map(|t| format!("{} = {}", t.name, t.value))
            .collect::<Vec<_>>()
            .join(", "),
        c.method
    );
    let file = ParamFile {
        description,
        parameters,
    };
    file.write(path, ("calibration", serde_json::to_value(c)?))
        .map_err(anyhow::Error::msg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_name_the_conventional_truck_a_cycle_and_a_metric() {
        let t = Target::parse("conventional.fuds.mpg=10.39").unwrap();
        assert_eq!(
            (t.cycle.as_str(), t.metric, t.value),
            ("udds", Metric::Mpg, 10.39)
        );
        let t = Target::parse("conventional.accel_0_60.launch_time=31").unwrap();
        assert_eq!(t.metric, Metric::LaunchTime);
        for (bad, why) in [
            ("hybrid.fuds.mpg=12.65", "conventional truck alone"),
            ("conventional.fuds.mpg", "is not truck.cycle.metric=value"),
            ("conventional.fuds.mpg=fast", "is not a number"),
            (
                "conventional.fuds.mpg=nan",
                "is not a positive finite number",
            ),
            (
                "conventional.fuds.mpg=inf",
                "is not a positive finite number",
            ),
            (
                "conventional.fuds.mpg=-3",
                "is not a positive finite number",
            ),
            ("conventional.fuds.speed=3", "no metric \"speed\""),
            ("truck.fuds.mpg=3", "no truck \"truck\""),
        ] {
            let e = Target::parse(bad).unwrap_err().to_string();
            assert!(e.contains(why), "{bad}: {e}");
        }
    }
}
