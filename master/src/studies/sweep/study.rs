//! What a sweep studies, as a person writes it in `study.toml` (or a dict from Python): the
//! truck, the strategies, the cycles, fixed parameters, and the design — a full factorial over
//! listed levels, or a Latin hypercube over ranges — checked against the FMUs' own parameter
//! list before anything runs, so a misspelt name or an out-of-range level is refused at once
//! with a did-you-mean instead of after a thousand runs.

use crate::optimal::{DP_SOC_POINTS, DP_TORQUE_LEVELS};
use crate::run::DEFAULT_STEP;
use crate::truck::catalog::{self, Parameter};
use crate::truck::{self, Strategy, Truck};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// A sweep: every design of `design` runs over every cycle under every strategy.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Names the study in its report.
    #[serde(default = "default_name")]
    pub name: String,
    #[serde(default = "hybrid")]
    pub truck: Truck,
    /// Power managements to compare; default: the truck's paper strategy.
    #[serde(default)]
    pub strategies: Vec<Strategy>,
    /// Built-in cycle names or CSV paths; default: udds.
    #[serde(default = "udds")]
    pub cycles: Vec<String>,
    /// Also time each design's 0–60 mph launch (at full pedal, under the truck's paper
    /// strategy: at full pedal every strategy asks for all the power there is).
    #[serde(default = "yes")]
    pub launch: bool,
    /// Initial SOC of every raw run and of the DP's plan [1].
    #[serde(default = "soc0")]
    pub soc0: f64,
    /// Communication step [s].
    #[serde(default = "step")]
    pub step: f64,
    /// The DP's grid where a strategy is `dp`: SOC points and engine torque levels.
    #[serde(default = "soc_points")]
    pub dp_soc_points: usize,
    #[serde(default = "torque_levels")]
    pub dp_torque_levels: usize,
    /// `component.parameter` = value for every run (numbers, strings or booleans).
    #[serde(default)]
    pub params: BTreeMap<String, serde_json::Value>,
    pub design: Design,
}

/// The designs: a kind and its factors.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Design {
    #[serde(default)]
    pub kind: DesignKind,
    /// Latin hypercube: how many designs [1].
    #[serde(default)]
    pub samples: Option<usize>,
    /// Latin hypercube: the random stream's seed (the same seed gives the same designs).
    #[serde(default)]
    pub seed: u64,
    /// `component.parameter` → its levels (a list, or from/to/levels), or for a Latin
    /// hypercube its range (from/to).
    #[serde(default)]
    pub factors: BTreeMap<String, Factor>,
    /// Components whose unit is a factor: component → the units to compare, each its own name
    /// for the built-in unit (`battery`), a unit of the FMU folder by name (`li_ion`) or an FMU
    /// file; every design runs with each combination.
    #[serde(default)]
    pub units: BTreeMap<String, Vec<String>>,
}

/// How the designs fill the factors' space.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum DesignKind {
    /// Every combination of the factors' levels.
    #[default]
    Factorial,
    /// `samples` designs, each factor's range cut into `samples` equal strata and every stratum
    /// sampled once (McKay, Beckman and Conover 1979).
    LatinHypercube,
}

/// One factor: its levels, or a range.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Factor {
    Levels(Vec<f64>),
    Range {
        from: f64,
        to: f64,
        /// Factorial: evenly spaced levels from `from` to `to` [1].
        #[serde(default)]
        levels: Option<usize>,
    },
}

fn default_name() -> String {
    "sweep".into()
}
fn hybrid() -> Truck {
    Truck::Hybrid
}
fn udds() -> Vec<String> {
    vec!["udds".into()]
}
fn yes() -> bool {
    true
}
fn soc0() -> f64 {
    0.6
}
fn step() -> f64 {
    DEFAULT_STEP
}
fn soc_points() -> usize {
    DP_SOC_POINTS
}
fn torque_levels() -> usize {
    DP_TORQUE_LEVELS
}

/// What a factor's parameter is, from its FMU's model description.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FactorKind {
    Real,
    Integer,
}

impl Study {
    /// Reads a study from TOML (`.toml`) or JSON (any other name).
    pub fn read(path: &Path) -> Result<Study, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let parsed = if path.extension().is_some_and(|e| e == "toml") {
            toml::from_str(&text).map_err(|e| e.to_string())
        } else {
            serde_json::from_str(&text).map_err(|e| e.to_string())
        };
        parsed.map_err(|e| format!("{}: {e}", path.display()))
    }

    /// The strategies to run: those asked for, else the truck's paper strategy.
    pub fn strategies(&self) -> Vec<Strategy> {
        if self.strategies.is_empty() {
            vec![self.truck.paper_strategy()]
        } else {
            self.strategies.clone()
        }
    }

    /// The fixed parameters as `component.parameter=value` overrides.
    pub fn fixed_overrides(&self) -> Vec<String> {
        crate::truck::params::overrides_of(&self.params)
    }

    /// Checks the study against the truck's parameters in `fmu_dir` and returns each factor's
    /// kind and unit: names exist (else a did-you-mean), factors are numbers within their parameter's
    /// range, the strategies suit the truck, the cycles load.
    pub fn check(
        &self,
        fmu_dir: &Path,
    ) -> Result<BTreeMap<String, (FactorKind, Option<String>)>, String> {
        if self.design.factors.is_empty() && self.design.units.is_empty() {
            return Err("the design has no factors: give [design.factors] at least one \"component.parameter\" = [levels], or [design.units] a component's units".into());
        }
        for s in self.strategies() {
            if self.truck == Truck::Conventional && s != Strategy::Conventional
                || self.truck == Truck::Hybrid && s == Strategy::Conventional
            {
                return Err(format!(
                    "the {} truck cannot run the {} strategy",
                    self.truck.name(),
                    s.name()
                ));
            }
        }
        if !(0.0..=1.0).contains(&self.soc0) || self.step.is_nan() || self.step <= 0.0 {
            return Err(format!(
                "soc0 = {} must be within [0, 1] and step = {} s above 0",
                self.soc0, self.step
            ));
        }
        if let Err(why) = crate::optimal::check_grid(self.dp_soc_points, self.dp_torque_levels) {
            return Err(format!("dp_soc_points and dp_torque_levels: {why}"));
        }
        for c in &self.cycles {
            truck::load_cycle(fmu_dir, c).map_err(|e| e.to_string())?;
        }
        let mut lists = Vec::new();
        for dir in self.unit_dirs(fmu_dir)? {
            lists.push(catalog::parameters(self.truck, None, &dir)?);
        }
        // Every unit combination must have every parameter; the first one's description gives
        // the factor its kind, unit and range.
        for name in self.params.keys().chain(self.design.factors.keys()) {
            let sets = self.unit_sets();
            let lacking: Vec<_> = lists
                .iter()
                .zip(&sets)
                .filter(|(list, _)| !list.iter().any(|p| &p.name == name))
                .collect();
            // Missing everywhere is a misspelling, which `find` below answers.
            if let Some((_, set)) = lacking.first().filter(|_| lacking.len() < lists.len()) {
                return Err(format!(
                    "{name} is not a parameter of the truck with {}: every unit a study compares must have every parameter it sets",
                    super::units::label(set)
                ));
            }
        }
        let list = &lists[0];
        let find = |name: &str| -> Result<&Parameter, String> {
            list.iter().find(|p| p.name == name).ok_or_else(|| {
                format!(
                    "the {} truck has no parameter \"{name}\"{} (`hevesim params` lists them)",
                    self.truck.name(),
                    cosim::names::did_you_mean(name, list.iter().map(|p| p.name.as_str()))
                )
            })
        };
        for name in self.params.keys() {
            find(name)?;
        }
        let mut kinds = BTreeMap::new();
        for (name, factor) in &self.design.factors {
            let p = find(name)?;
            let kind = match p.kind {
                "Real" => FactorKind::Real,
                "Integer" => FactorKind::Integer,
                other => {
                    return Err(format!(
                        "{name} is a {other} parameter; a factor must be a Real or an Integer"
                    ))
                }
            };
            let (lo, hi) = factor.bounds()?;
            let outside = p.min.is_some_and(|m| lo < m) || p.max.is_some_and(|m| hi > m);
            if outside {
                return Err(format!(
                    "{name} from {} to {} leaves its range {}",
                    crate::units::number(lo),
                    crate::units::number(hi),
                    catalog::range_text(p)
                ));
            }
            if self.params.contains_key(name) {
                return Err(format!("{name} is both a fixed parameter and a factor"));
            }
            kinds.insert(name.clone(), (kind, p.unit.clone()));
        }
        Ok(kinds)
    }
}

impl Study {
    /// Every combination of the study's unit choices (one empty combination when it compares
    /// no units), in [`super::design::with_units`]'s order.
    pub fn unit_sets(&self) -> Vec<super::units::Units> {
        super::units::combinations(&self.design.units)
    }

    /// The units' folder of each of [`Self::unit_sets`] over `fmu_dir`, each unit checked and
    /// staged ([`super::units::dir`]).
    fn unit_dirs(&self, fmu_dir: &Path) -> Result<Vec<std::path::PathBuf>, String> {
        for (component, choices) in &self.design.units {
            if !crate::truck::contract::COMPONENTS.contains(&component.as_str()) {
                return Err(format!(
                    "[design.units]: {}",
                    crate::truck::contract::unknown_component(component)
                ));
            }
            let mut seen = std::collections::BTreeSet::new();
            if choices.is_empty() || !choices.iter().all(|c| seen.insert(c)) {
                return Err(format!(
                    "[design.units] {component}: give the units to compare, each once (\"{component}\" is the built-in one)"
                ));
            }
        }
        self.unit_sets()
            .iter()
            .map(|set| super::units::dir(fmu_dir, set, self.truck))
            .collect()
    }
}

impl Factor {
    /// The smallest and largest value the factor takes.
    pub fn bounds(&self) -> Result<(f64, f64), String> {
        let (lo, hi) = match self {
            Factor::Levels(v) if v.is_empty() => return Err("a factor has no levels".into()),
            Factor::Levels(v) => v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                }),
            Factor::Range { from, to, .. } => (from.min(*to), from.max(*to)),
        };
        if lo.is_finite() && hi.is_finite() {
            Ok((lo, hi))
        } else {
            Err("a factor's levels must be finite numbers".into())
        }
    }
}
