//! The Python module `hevesim._hevesim`: truck runs and the parameter listing of the hevesim
//! master, through the same FMUs (those the extension carries, or `fmu_dir`). The pandas
//! wrapping lives in `hevesim/__init__.py`; here only what needs Rust.

use master::truck::{self, RunSpec, Strategy, Truck};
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
        .allow_threads(|| master::charge_balance::reported(&spec, raw))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    serde_json::to_string(&summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Every parameter of `truck` (or of one `component`) as JSON: name, value, default, unit,
/// min, max, description, linked.
#[pyfunction]
#[pyo3(signature = (truck, component=None, fmu_dir=None))]
fn params(truck: &str, component: Option<&str>, fmu_dir: Option<PathBuf>) -> PyResult<String> {
    let list = master::catalog::parameters(truck_of(truck)?, component, &self::fmu_dir(fmu_dir)?)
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
            let cycle = master::comparison::fuds(&dir).map_err(|e| e.to_string())?;
            master::optimal::study(&model, &cycle, soc0, soc_points, torque_levels, None)
        })
        .map_err(PyValueError::new_err)?;
    serde_json::to_string(&study.0).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

#[pymodule]
fn _hevesim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(params, m)?)?;
    m.add_function(wrap_pyfunction!(dp, m)?)?;
    Ok(())
}
