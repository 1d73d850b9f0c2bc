//! The Python module `hevesim._hevesim`: truck runs, the parameter listing, Table 1, the DP and
//! the sweep tasks of the hevesim master, through the same FMUs (those the extension carries, or `fmu_dir`). The pandas
//! wrapping lives in `hevesim/__init__.py`; here only what needs Rust.

use master::studies::sweep;
use master::truck::{self, Strategy, Truck};
use master::run::RunSpec;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;

fn truck_of(name: &str) -> PyResult<Truck> {
    truck::parse_choice("truck", name).map_err(PyValueError::new_err)
}

fn strategy_of(name: Option<&str>, truck: Truck) -> PyResult<Strategy> {
    name.map_or(Ok(truck.paper_strategy()), |n| {
        truck::parse_choice("strategy", n).map_err(PyValueError::new_err)
    })
}

fn fmu_dir(given: Option<PathBuf>) -> PyResult<PathBuf> {
    truck::fmu_dir(given.as_deref()).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Why a communication step `step` [s] is outside the steps the truck is verified at, if it
/// is: what the Python side warns of before a run.
#[pyfunction]
fn unverified_step(step: f64) -> Option<String> {
    master::run::unverified_step(step)
}

/// The folder of the truck's units for runs of `trucks`: `fmu_dir` (or the FMUs the extension
/// carries) with `fmus` (`component=path`) swapped in, each held to the truck's contract first;
/// with the contract's warnings, which the Python side raises as warnings.
#[pyfunction]
#[pyo3(signature = (fmus, trucks, fmu_dir=None))]
fn stage_units(
    fmus: Vec<String>,
    trucks: Vec<String>,
    fmu_dir: Option<PathBuf>,
) -> PyResult<(PathBuf, Vec<String>)> {
    let trucks = trucks
        .iter()
        .map(|t| truck_of(t))
        .collect::<PyResult<Vec<_>>>()?;
    let staged = master::truck::swap::stage(&self::fmu_dir(fmu_dir)?, &fmus, &trucks)
        .map_err(PyValueError::new_err)?;
    Ok((staged.dir, staged.warnings))
}

/// One truck over one cycle, the GIL released while it steps. Returns the summary as JSON
/// (the hybrid charge-balanced unless `raw`) and writes the results CSV (`name [unit]`
/// columns, every `interval` s) to `output`.
#[pyfunction]
#[pyo3(signature = (truck, cycle, strategy, overrides, step, soc0, record, raw, output, interval, fmu_dir=None))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    truck: &str,
    cycle: &str,
    strategy: Option<&str>,
    overrides: Vec<String>,
    step: f64,
    soc0: f64,
    record: Vec<String>,
    raw: bool,
    output: PathBuf,
    interval: f64,
    fmu_dir: Option<PathBuf>,
) -> PyResult<String> {
    let truck = truck_of(truck)?;
    let spec = RunSpec {
        strategy: strategy_of(strategy, truck)?,
        soc_initial: soc0,
        step,
        output: Some((output, interval)),
        overrides,
        record,
        ..RunSpec::new(truck, cycle, &self::fmu_dir(fmu_dir)?)
    };
    let summary = py
        .allow_threads(|| master::run::charge_balance::reported(&spec, raw))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    serde_json::to_string(&summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Every parameter of `truck` (or of one `component`) as JSON: name, value, default, unit,
/// min, max, description, linked.
#[pyfunction]
#[pyo3(signature = (truck, component=None, fmu_dir=None))]
fn params(truck: &str, component: Option<&str>, fmu_dir: Option<PathBuf>) -> PyResult<String> {
    let list = master::truck::catalog::parameters(truck_of(truck)?, component, &self::fmu_dir(fmu_dir)?)
        .map_err(PyValueError::new_err)?;
    serde_json::to_string(&list).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The DP over FUDS on the simplified hybrid built from the FMUs' own models, beside the rules
/// on the same model (what `hevesim dp` prints), as JSON; the GIL released while it solves.
#[pyfunction]
#[pyo3(signature = (soc0, soc_points, torque_levels, fmu_dir=None))]
fn dp(
    py: Python<'_>,
    soc0: f64,
    soc_points: usize,
    torque_levels: usize,
    fmu_dir: Option<PathBuf>,
) -> PyResult<String> {
    let dir = self::fmu_dir(fmu_dir)?;
    if soc_points < 2 || torque_levels < 2 {
        return Err(PyValueError::new_err(
            "soc_points and torque_levels must be at least 2",
        ));
    }
    let study = py
        .allow_threads(|| -> Result<_, String> {
            let model = master::optimal::HybridModel::load(&dir)?;
            let cycle = master::studies::comparison::fuds(&dir).map_err(|e| e.to_string())?;
            let plan = master::optimal::PlanSpec {
                soc0,
                soc_points,
                levels: torque_levels,
                policy_file: None,
            };
            master::optimal::study(&model, &cycle, &plan, None)
        })
        .map_err(PyValueError::new_err)?;
    serde_json::to_string(&study.0).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Table 1 as `hevesim table1` computes it (its CSVs, DP policy and plan written to `out`), as
/// the JSON of `table1.json`; the calibrated column from `params` (a parameter file), else the
/// shipped calibration. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (step, out, params=None, fmu_dir=None))]
fn table1(
    py: Python<'_>,
    step: f64,
    out: PathBuf,
    params: Option<PathBuf>,
    fmu_dir: Option<PathBuf>,
) -> PyResult<String> {
    let dir = self::fmu_dir(fmu_dir)?;
    let calibrated = match params {
        Some(p) => master::truck::params::ParamFile::read(&p).map_err(PyValueError::new_err)?,
        None => master::studies::comparison::shipped_calibration().map_err(runtime)?,
    };
    let table = py
        .allow_threads(|| master::studies::comparison::table1(&dir, step, &out, &calibrated, false))
        .map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
    serde_json::to_string(&table.json()).map_err(runtime)
}

fn runtime(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// A study from its JSON text or its file, checked and planned against the FMUs.
fn plan_of(
    text: Option<&str>,
    path: Option<PathBuf>,
    dir: &std::path::Path,
) -> PyResult<sweep::Plan> {
    let study: sweep::Study = match (text, path) {
        (Some(t), _) => {
            serde_json::from_str(t).map_err(|e| PyValueError::new_err(format!("study: {e}")))?
        }
        (None, Some(p)) => sweep::Study::read(&p).map_err(PyValueError::new_err)?,
        (None, None) => return Err(PyValueError::new_err("give a study: a dict or a path")),
    };
    sweep::plan(&study, dir).map_err(PyValueError::new_err)
}

/// Runs a study's pending tasks on `jobs` threads here (0: every core), each result stored in
/// `out/points` as it finishes; returns how many ran. The GIL is released while they run.
#[pyfunction]
#[pyo3(signature = (text, path, out, jobs, progress, fmu_dir=None))]
fn sweep_local(
    py: Python<'_>,
    text: Option<&str>,
    path: Option<PathBuf>,
    out: PathBuf,
    jobs: usize,
    progress: bool,
    fmu_dir: Option<PathBuf>,
) -> PyResult<usize> {
    let dir = self::fmu_dir(fmu_dir)?;
    let plan = plan_of(text, path, &dir)?;
    py.allow_threads(|| sweep::run_local(&plan, &dir, &out, jobs, progress))
        .map_err(runtime)
}

/// The study's tasks with no stored result in `out`, as (key, task JSON) pairs for a cluster.
#[pyfunction]
#[pyo3(signature = (text, path, out, fmu_dir=None))]
fn sweep_pending(
    text: Option<&str>,
    path: Option<PathBuf>,
    out: PathBuf,
    fmu_dir: Option<PathBuf>,
) -> PyResult<Vec<(String, String)>> {
    let dir = self::fmu_dir(fmu_dir)?;
    let plan = plan_of(text, path, &dir)?;
    let store = sweep::Store::open(&out).map_err(runtime)?;
    plan.pending(&store)
        .iter()
        .map(|t| Ok((t.key().map_err(runtime)?, serde_json::to_string(t).map_err(runtime)?)))
        .collect()
}

/// Runs one task (from [`sweep_pending`]) with the FMUs here and returns its record as JSON;
/// the GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (task, fmu_dir=None))]
fn sweep_task(py: Python<'_>, task: &str, fmu_dir: Option<PathBuf>) -> PyResult<String> {
    let dir = self::fmu_dir(fmu_dir)?;
    let task: sweep::Task =
        serde_json::from_str(task).map_err(|e| PyValueError::new_err(format!("task: {e}")))?;
    let record = py.allow_threads(|| task.run(&dir)).map_err(runtime)?;
    serde_json::to_string(&record).map_err(runtime)
}

/// Stores a record (from [`sweep_task`]) atomically in `out/points`.
#[pyfunction]
fn sweep_save(record: &str, out: PathBuf) -> PyResult<()> {
    let record: sweep::Record =
        serde_json::from_str(record).map_err(|e| PyValueError::new_err(format!("record: {e}")))?;
    sweep::Store::open(&out)
        .and_then(|s| s.save(&record))
        .map_err(runtime)
}

/// Makes the sweep's table, figure and report in `out` from its stored results; returns
/// {"files": [...], "missing": n} as JSON.
#[pyfunction]
#[pyo3(signature = (text, path, out, wall_seconds, fmu_dir=None))]
fn sweep_collect(
    py: Python<'_>,
    text: Option<&str>,
    path: Option<PathBuf>,
    out: PathBuf,
    wall_seconds: f64,
    fmu_dir: Option<PathBuf>,
) -> PyResult<String> {
    let dir = self::fmu_dir(fmu_dir)?;
    let plan = plan_of(text, path, &dir)?;
    let (c, files) = py
        .allow_threads(|| {
            let collected = sweep::collect(&plan, &dir, &out)?;
            let files = master::report::sweep::write(&plan, &collected, &dir, &out, wall_seconds)?;
            Ok::<_, String>((collected, files))
        })
        .map_err(runtime)?;
    let files: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    Ok(serde_json::json!({"files": files, "missing": c.missing}).to_string())
}

#[pymodule]
fn _hevesim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(stage_units, m)?)?;
    m.add_function(wrap_pyfunction!(unverified_step, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(params, m)?)?;
    m.add_function(wrap_pyfunction!(dp, m)?)?;
    m.add_function(wrap_pyfunction!(table1, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_local, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_pending, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_task, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_save, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_collect, m)?)?;
    Ok(())
}
