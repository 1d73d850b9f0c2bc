//! One unit of a sweep's work — a design over a cycle under a strategy, or a design's launch —
//! with everything its result depends on, so that its key (a hash of exactly that) names its
//! result file, and any process holding the same FMUs (a thread here, a Dask worker elsewhere)
//! computes the same result.

use crate::optimal::{self, HybridDp, HybridModel};
use crate::run;
use crate::run::charge_balance;
use crate::run::RunSpec;
use crate::truck::{self, Strategy, Truck};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use super::design::{Point, Values};
use super::study::{FactorKind, Study};
use super::units::{self, Units};

/// `bytes` as lowercase hex digits.
fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// What a task runs.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "run", rename_all = "snake_case")]
pub enum Run {
    /// The design over `cycle` under `strategy`, a hybrid charge-balanced (the DP solved for
    /// this design and cycle first).
    Cycle { cycle: String, strategy: Strategy },
    /// The design's 0–60 mph launch at full pedal.
    Launch,
}

/// Settings every task of a study shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub truck: Truck,
    pub soc0: f64,
    pub step: f64,
    pub dp_soc_points: usize,
    pub dp_torque_levels: usize,
    /// The study's fixed `component.parameter=value` overrides.
    pub fixed: Vec<String>,
    /// Which factors are Integer parameters (written without a decimal point).
    pub integers: Vec<String>,
    /// The FMUs' identity ([`fmu_identity`]): a result holds only for the FMUs that made it.
    pub fmus: String,
    /// The identity of each unit combination the study compares ([`units::label`] → its
    /// folder's [`fmu_identity`]); empty when it compares none.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub units: BTreeMap<String, String>,
    /// The content of every file the study names (a cycle, a parameter that is a file):
    /// path → SHA-256 digest; an edited file is another input.
    #[serde(default)]
    pub files: BTreeMap<String, String>,
    /// The code that computes a result ([`crate::SOURCE_ID`]).
    #[serde(default)]
    pub hevesim: String,
}

/// One task: its design's number in the study (for tables, not part of the key), the factor
/// values, what to run and the shared settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Task {
    pub design: usize,
    pub values: Values,
    /// The design's units (component → unit); empty when the study compares none.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub units: Units,
    #[serde(flatten)]
    pub run: Run,
    pub settings: Settings,
}

/// A cycle run's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleResult {
    /// Charge-balanced per SAE J2711 for a hybrid, else the run's own [mi/US gal].
    pub mpg: f64,
    /// The single run from `soc0` [mi/US gal].
    pub mpg_raw: f64,
    /// Fuel as reported (like `mpg`) and raw [kg].
    pub fuel_kg: f64,
    pub fuel_kg_raw: f64,
    /// The end SOC [1]; none for a truck without a battery (a NaN, which JSON cannot store).
    pub soc_end: Option<f64>,
    /// How the charge-balanced figure was made ("regression", "EXTRAPOLATED"); none for a
    /// conventional truck.
    pub balance: Option<String>,
    /// Whether the result passed its own checks; `warnings` says why not.
    pub trusted: bool,
    pub warnings: Vec<String>,
    pub engine_starts: u32,
    pub shifts: u32,
    pub rms_speed_error_mph: f64,
    /// Energy audit residual over the fuel energy [1]; none when a unit leaves a term unknown.
    pub audit_residual: Option<f64>,
    /// The DP's own plan on the simplified model [mi/US gal], for a `dp` task.
    pub dp_plan_mpg: Option<f64>,
}

/// What a task gives: its figures, or the model's refusal (a design the truck cannot drive is a
/// result of the sweep, kept like any other).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Cycle(CycleResult),
    /// Seconds from standstill to 60 mph; none if 60 mph was not reached.
    Launch {
        zero_to_sixty_s: Option<f64>,
    },
    Failed {
        error: String,
    },
}

/// A task's stored result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    pub key: String,
    pub task: Task,
    pub outcome: Outcome,
    /// Wall time of the task [s] (not part of what must repeat).
    pub seconds: f64,
}

impl Settings {
    /// The settings `study` gives every task, for factors of these `kinds` and FMUs of identity
    /// `fmus`.
    pub fn of(
        study: &Study,
        kinds: &BTreeMap<String, FactorKind>,
        fmus: &str,
    ) -> Result<Settings, String> {
        let fixed = study.fixed_overrides();
        let named = study.cycles.iter().map(String::as_str).chain(
            fixed
                .iter()
                .filter_map(|o| o.split_once('=').map(|(_, v)| v)),
        );
        let mut files = BTreeMap::new();
        for name in named {
            let path = Path::new(name);
            if path.is_file() {
                let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
                files.insert(name.to_owned(), hex(&Sha256::digest(&bytes)));
            }
        }
        Ok(Settings {
            truck: study.truck,
            soc0: study.soc0,
            step: study.step,
            dp_soc_points: study.dp_soc_points,
            dp_torque_levels: study.dp_torque_levels,
            fixed,
            integers: kinds
                .iter()
                .filter(|(_, k)| **k == FactorKind::Integer)
                .map(|(n, _)| n.clone())
                .collect(),
            fmus: fmus.to_owned(),
            units: BTreeMap::new(),
            files,
            hevesim: crate::SOURCE_ID.to_owned(),
        })
    }

    /// A design's overrides: the fixed ones, then the factors' (Integers without a point).
    pub fn overrides(&self, values: &Values) -> Vec<String> {
        let factors = values.iter().map(|(name, x)| {
            if self.integers.contains(name) {
                format!("{name}={}", *x as i64)
            } else {
                format!("{name}={x:?}")
            }
        });
        self.fixed.iter().cloned().chain(factors).collect()
    }
}

impl Task {
    /// The tasks of `study` for `designs`: per design its launch (if asked), then each cycle
    /// under each strategy.
    pub fn all(study: &Study, designs: &[Point], settings: &Settings) -> Vec<Task> {
        let mut tasks = Vec::new();
        for (design, point) in designs.iter().enumerate() {
            let task = |run| Task {
                design,
                values: point.values.clone(),
                units: point.units.clone(),
                run,
                settings: settings.clone(),
            };
            if study.launch {
                tasks.push(task(Run::Launch));
            }
            for cycle in &study.cycles {
                for strategy in study.strategies() {
                    tasks.push(task(Run::Cycle {
                        cycle: cycle.clone(),
                        strategy,
                    }));
                }
            }
        }
        tasks
    }

    /// A hash of everything the result depends on (not the design's number): 32 hex digits;
    /// an error naming the task where its inputs cannot be written down exactly (a value that
    /// is not a finite number, which JSON would write as null).
    pub fn key(&self) -> Result<String, String> {
        if let Some((name, x)) = self.values.iter().find(|(_, x)| !x.is_finite()) {
            return Err(format!(
                "the task {} cannot be stored: {name} = {x} is not a finite number",
                self.label()
            ));
        }
        #[derive(Serialize)]
        struct Inputs<'a> {
            values: &'a Values,
            #[serde(skip_serializing_if = "BTreeMap::is_empty")]
            units: &'a Units,
            run: &'a Run,
            settings: &'a Settings,
        }
        let inputs = Inputs {
            values: &self.values,
            units: &self.units,
            run: &self.run,
            settings: &self.settings,
        };
        let json = serde_json::to_vec(&inputs)
            .map_err(|e| format!("the task {} cannot be stored: {e}", self.label()))?;
        Ok(hex(&Sha256::digest(&json)[..16]))
    }

    /// The run's overrides: the fixed ones, then the factors'.
    pub fn overrides(&self) -> Vec<String> {
        self.settings.overrides(&self.values)
    }

    /// The task as a person reads it: `motor.scale=0.5 battery.module_count=15, udds, dp`.
    pub fn label(&self) -> String {
        let values: Vec<String> = self
            .values
            .iter()
            .map(|(n, x)| format!("{n}={}", crate::units::number(*x)))
            .chain(self.units.iter().map(|(c, u)| format!("{c}={u}")))
            .collect();
        let run = match &self.run {
            Run::Cycle { cycle, strategy } => format!("{cycle}, {}", strategy.name()),
            Run::Launch => "0-60 mph".into(),
        };
        format!("{}, {run}", values.join(" "))
    }

    /// Runs the task with the FMUs in `fmu_dir`, which must be the FMUs the task was planned
    /// for. A model's refusal is an [`Outcome::Failed`]; only a run stopped by a signal, or
    /// FMUs other than the planned ones, is an error.
    pub fn run(&self, fmu_dir: &Path) -> Result<Record, TaskError> {
        if self.settings.hevesim != crate::SOURCE_ID {
            return Err(TaskError::Fmus(format!(
                "this hevesim (build {}) is not the one the sweep was planned with ({}): run it with the same hevesim",
                crate::SOURCE_ID,
                self.settings.hevesim
            )));
        }
        let here = fmu_identity(fmu_dir, self.settings.truck).map_err(TaskError::Fmus)?;
        if here != self.settings.fmus {
            return Err(TaskError::Fmus(format!(
                "the FMUs in {} ({here}) are not those the sweep was planned with ({}): run it with the same hevesim",
                fmu_dir.display(),
                self.settings.fmus
            )));
        }
        let staged =
            units::dir(fmu_dir, &self.units, self.settings.truck).map_err(TaskError::Fmus)?;
        if !self.units.is_empty() {
            let label = units::label(&self.units);
            let here = fmu_identity(&staged, self.settings.truck).map_err(TaskError::Fmus)?;
            if self.settings.units.get(&label) != Some(&here) {
                return Err(TaskError::Fmus(format!(
                    "the units {label} are not those the sweep was planned with: run it with the same FMUs"
                )));
            }
        }
        let fmu_dir = staged.as_path();
        let start = Instant::now();
        let outcome = match self.outcome(fmu_dir) {
            Ok(o) => o,
            Err(Failure::Interrupted(e)) => return Err(TaskError::Interrupted(e)),
            Err(Failure::Model(error)) => Outcome::Failed { error },
        };
        Ok(Record {
            key: self.key().map_err(TaskError::Key)?,
            task: self.clone(),
            outcome,
            seconds: start.elapsed().as_secs_f64(),
        })
    }

    fn outcome(&self, fmu_dir: &Path) -> Result<Outcome, Failure> {
        let s = &self.settings;
        let spec = |cycle: &str, strategy: Strategy| RunSpec {
            strategy,
            soc_initial: s.soc0,
            step: s.step,
            overrides: self.overrides(),
            ..RunSpec::new(s.truck, cycle, fmu_dir)
        };
        match &self.run {
            Run::Launch => {
                let summary = run::run(&spec("accel_0_60", s.truck.paper_strategy()))?;
                Ok(Outcome::Launch {
                    zero_to_sixty_s: summary.launch_time,
                })
            }
            Run::Cycle { cycle, strategy } => {
                let mut spec = spec(cycle, *strategy);
                let scratch = tempfile::tempdir().map_err(|e| Failure::Model(e.to_string()))?;
                let mut plan = None;
                if *strategy == Strategy::Dp {
                    let model = HybridModel::with_overrides(fmu_dir, &spec.overrides)?;
                    let drive = truck::load_cycle(fmu_dir, cycle)?;
                    let problem =
                        HybridDp::for_cycle(&model, &drive, s.dp_soc_points, s.dp_torque_levels);
                    let policy = scratch.path().join("dp_policy.bin");
                    let truck = RunSpec {
                        in_process: true,
                        ..spec.clone()
                    };
                    let (result, _, _) = optimal::solve_on_truck(
                        &problem,
                        &model,
                        s.soc0,
                        &truck,
                        optimal::rollout::CANDIDATES,
                        &policy,
                        None,
                    )?;
                    plan = Some(result.mpg);
                    spec.overrides
                        .push(format!("controller.dp_policy_file={}", policy.display()));
                }
                let r = charge_balance::reported(&spec, false)?;
                Ok(Outcome::Cycle(CycleResult {
                    mpg: r.reported_mpg(),
                    mpg_raw: r.mpg,
                    fuel_kg: r.reported_fuel_kg(),
                    fuel_kg_raw: r.fuel_kg,
                    soc_end: r.soc_end.is_finite().then_some(r.soc_end),
                    balance: r
                        .charge_balance
                        .as_ref()
                        .map(|b| b.method.label().to_owned()),
                    trusted: r.trusted,
                    warnings: r.warnings.clone(),
                    engine_starts: r.engine_starts,
                    shifts: r.shifts,
                    rms_speed_error_mph: r.rms_speed_error_mph,
                    audit_residual: r.audit.residual_fraction,
                    dp_plan_mpg: plan,
                }))
            }
        }
    }
}

/// Why a task gave no record.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// A signal stopped its run: the sweep stops, the task is not stored.
    #[error("{0}")]
    Interrupted(cosim::simulate::RunError),
    /// The FMUs here (or this hevesim) are not those the task was planned with, or cannot be
    /// read.
    #[error("{0}")]
    Fmus(String),
    /// The task's inputs cannot be written down to key its result ([`Task::key`]).
    #[error("{0}")]
    Key(String),
}

enum Failure {
    Interrupted(cosim::simulate::RunError),
    Model(String),
}

impl From<cosim::simulate::RunError> for Failure {
    fn from(e: cosim::simulate::RunError) -> Failure {
        if e.signal().is_some() {
            Failure::Interrupted(e)
        } else {
            Failure::Model(e.to_string())
        }
    }
}

impl From<String> for Failure {
    fn from(e: String) -> Failure {
        Failure::Model(e)
    }
}

/// The identity of the FMUs `truck` runs in `fmu_dir`: a SHA-256 of their names and bytes
/// (16 hex digits), computed once per folder and file times in a process.
pub fn fmu_identity(fmu_dir: &Path, truck: Truck) -> Result<String, String> {
    /// A folder and its files' modification times → their identity.
    type Seen = HashMap<(PathBuf, Vec<std::time::SystemTime>), String>;
    static SEEN: Mutex<Option<Seen>> = Mutex::new(None);
    let ssd = truck::system(truck, truck.paper_strategy(), "udds", 0.6);
    let mut files: Vec<PathBuf> = ssd
        .components
        .iter()
        .map(|c| fmu_dir.join(&c.source))
        .collect();
    files.sort();
    let read_err = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    let times = files
        .iter()
        .map(|f| {
            f.metadata()
                .and_then(|m| m.modified())
                .map_err(|e| read_err(f, e))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let at = (fmu_dir.to_owned(), times);
    if let Some(id) = SEEN.lock().ok().and_then(|s| s.as_ref()?.get(&at).cloned()) {
        return Ok(id);
    }
    let mut hash = Sha256::new();
    for f in &files {
        hash.update(f.file_name().unwrap_or_default().as_encoded_bytes());
        hash.update(std::fs::read(f).map_err(|e| read_err(f, e))?);
    }
    let id: String = hash.finalize()[..8]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    if let Ok(mut seen) = SEEN.lock() {
        seen.get_or_insert_with(HashMap::new).insert(at, id.clone());
    }
    Ok(id)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_task_whose_inputs_cannot_be_written_down_has_no_key() {
        let settings = Settings {
            truck: crate::truck::Truck::Hybrid,
            soc0: 0.6,
            step: 0.01,
            dp_soc_points: 1001,
            dp_torque_levels: 41,
            fixed: Vec::new(),
            integers: Vec::new(),
            fmus: "test".into(),
            units: BTreeMap::new(),
            files: BTreeMap::new(),
            hevesim: crate::SOURCE_ID.into(),
        };
        let task = |x: f64| Task {
            design: 0,
            values: [("motor.scale".to_string(), x)].into_iter().collect(),
            units: Units::new(),
            run: Run::Launch,
            settings: settings.clone(),
        };
        assert_eq!(task(1.0).key().unwrap().len(), 32);
        assert_ne!(task(1.0).key().unwrap(), task(1.5).key().unwrap());
        for bad in [f64::NAN, f64::INFINITY] {
            let e = task(bad).key().unwrap_err();
            assert!(e.contains("is not a finite number"), "{e}");
        }
        // Another build of hevesim, or another content of a file it names, is another task.
        let mut other = task(1.0);
        other.settings.hevesim = "another build".into();
        assert_ne!(other.key().unwrap(), task(1.0).key().unwrap());
        let mut edited = task(1.0);
        edited.settings.files.insert("mine.csv".into(), "00".into());
        assert_ne!(edited.key().unwrap(), task(1.0).key().unwrap());
    }

    #[test]
    fn a_study_names_the_content_of_its_cycle_files() {
        let dir = tempfile::tempdir().unwrap();
        let cycle = dir.path().join("mine.csv");
        let study = |speed: u32| {
            std::fs::write(&cycle, format!("time_s,speed_mph\n0,0\n10,{speed}\n20,0\n")).unwrap();
            let toml = format!(
                "cycles = [{:?}, \"udds\"]\n[design.factors]\n\"motor.scale\" = [1.0]\n",
                cycle.display().to_string()
            );
            let study: Study = toml::from_str(&toml).unwrap();
            Settings::of(&study, &BTreeMap::new(), "test").unwrap()
        };
        let (thirty, fifty) = (study(30), study(50));
        assert_eq!(thirty.files.len(), 1, "the file, not the built-in");
        assert_ne!(thirty.files, fifty.files);
        assert_eq!(thirty.hevesim, crate::SOURCE_ID);
    }
}
