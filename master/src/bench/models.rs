//! The micro-benchmarks under `hevesim bench`: what each model's step costs inside a real FUDS
//! run, and what the FMI glue costs per value got or set, so that a gain or a loss in one model
//! or in the glue shows on its own row.

use anyhow::{Context, Result};
use cosim::importer::{FmiError, Fmu, Instance, StepEnd, Unit, Value};
use cosim::simulate::Simulation;
use cosim::system::{System, SystemError};
use master::run;
use master::run::in_process;
use master::run::DEFAULT_STEP;
use master::truck::{self, Strategy, Truck};
use model_description::{Causality, ModelDescription};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// A unit whose `do_step` is timed into a shared counter [ns]; every other call is passed on
/// untimed.
struct Timed {
    unit: Box<dyn Unit>,
    busy: Arc<AtomicU64>,
}

impl Unit for Timed {
    fn name(&self) -> &str {
        self.unit.name()
    }
    fn description(&self) -> &ModelDescription {
        self.unit.description()
    }
    fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), FmiError> {
        self.unit.get_real(vr, out)
    }
    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), FmiError> {
        self.unit.set_real(vr, values)
    }
    fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        self.unit.get_integer(vr, out)
    }
    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), FmiError> {
        self.unit.set_integer(vr, values)
    }
    fn get_boolean(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        self.unit.get_boolean(vr, out)
    }
    fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> Result<(), FmiError> {
        self.unit.set_boolean(vr, values)
    }
    fn get_string(&mut self, vr: u32) -> Result<String, FmiError> {
        self.unit.get_string(vr)
    }
    fn set_string(&mut self, vr: u32, value: &str) -> Result<(), FmiError> {
        self.unit.set_string(vr, value)
    }
    fn set(&mut self, vr: u32, value: &Value) -> Result<(), FmiError> {
        self.unit.set(vr, value)
    }
    fn enter_initialization(&mut self, start: f64, stop: Option<f64>) -> Result<(), FmiError> {
        self.unit.enter_initialization(start, stop)
    }
    fn exit_initialization(&mut self) -> Result<(), FmiError> {
        self.unit.exit_initialization()
    }
    fn do_step(&mut self, time: f64, h: f64) -> Result<StepEnd, FmiError> {
        let start = Instant::now();
        let end = self.unit.do_step(time, h);
        self.busy
            .fetch_add(start.elapsed().as_nanos() as u64, Ordering::Relaxed);
        end
    }
    fn terminate(&mut self) -> Result<(), FmiError> {
        self.unit.terminate()
    }
    fn save_state(&mut self, slot: usize) -> Result<(), FmiError> {
        self.unit.save_state(slot)
    }
    fn restore_state(&mut self, slot: usize) -> Result<(), FmiError> {
        self.unit.restore_state(slot)
    }
}

/// Nanoseconds per 10 ms step of each model of the hybrid over one FUDS run of the rule-based
/// truck, in process or through its FMU (fmi2DoStep), the timer's own ≈ 20 ns per step included.
pub fn model_steps(dir: &Path, through_fmi: bool) -> Result<Vec<(String, f64)>> {
    let ssd = truck::system(Truck::Hybrid, Strategy::RuleBased, "udds", 0.6);
    let scratch = tempfile::tempdir()?;
    let mut clocks = Vec::new();
    let system = System::assemble(&ssd, |def| {
        let unit: Box<dyn Unit> = if through_fmi {
            let fmu = Fmu::load(&dir.join(&def.source)).map_err(|e| SystemError::Import {
                component: def.name.clone(),
                source: Box::new(e),
            })?;
            Box::new(Instance::new(Arc::new(fmu), &def.name, false).map_err(|e| {
                SystemError::Fmi {
                    component: def.name.clone(),
                    source: Box::new(e),
                }
            })?)
        } else {
            let resources = scratch.path().join(&def.name);
            master::truck::resources::unpack_resources(&dir.join(&def.source), &resources)
                .map_err(SystemError::Invalid)?;
            in_process::truck_unit(def, &resources)?
        };
        let busy = Arc::new(AtomicU64::new(0));
        clocks.push((def.name.clone(), busy.clone()));
        Ok(Box::new(Timed { unit, busy }) as Box<dyn Unit>)
    })?;
    let mut sim = Simulation::new(system, 0.0, DEFAULT_STEP)?;
    let duration = sim.probe("controller.cycle_duration")?;
    sim.initialize(None)?;
    let steps = (sim.value(duration) / DEFAULT_STEP).round() as usize;
    for _ in 0..steps {
        sim.advance()?;
    }
    Ok(clocks
        .into_iter()
        .map(|(name, busy)| (name, busy.load(Ordering::Relaxed) as f64 / steps as f64))
        .collect())
}

/// Per model: its name and the ns per step of `first` and of `second` (each a
/// [`model_steps`] run), taken alternately `runs` times.
#[allow(clippy::type_complexity)]
pub fn paired_steps(
    runs: usize,
    mut first: impl FnMut() -> Result<Vec<(String, f64)>>,
    mut second: impl FnMut() -> Result<Vec<(String, f64)>>,
) -> Result<Vec<(String, Vec<f64>, Vec<f64>)>> {
    let mut steps: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    for _ in 0..runs {
        let (a, b) = (first()?, second()?);
        for (k, ((name, x), (_, y))) in a.into_iter().zip(b).enumerate() {
            match steps.get_mut(k) {
                Some((_, v, w)) => {
                    v.push(x);
                    w.push(y);
                }
                None => steps.push((name, vec![x], vec![y])),
            }
        }
    }
    Ok(steps)
}

/// Nanoseconds per value of getting every Real output of the vehicle and of setting its three
/// inputs, through its FMU and in process: (get FMI, get in process, set FMI, set in process).
pub fn glue_per_value(dir: &Path, iterations: usize) -> Result<[f64; 4]> {
    let fmu = Arc::new(Fmu::load(&dir.join("vehicle.fmu"))?);
    let resources = tempfile::tempdir()?;
    master::truck::resources::unpack_resources(&dir.join("vehicle.fmu"), resources.path())
        .map_err(anyhow::Error::msg)?;
    let def = cosim::ssp::ComponentDef {
        name: "vehicle".into(),
        source: "vehicle.fmu".into(),
        parameters: Vec::new(),
    };
    let mut through_fmi = Instance::new(fmu, "vehicle", false)?;
    let mut local = in_process::truck_unit(&def, resources.path())?;
    let mut out = [0.0; 4];
    for (k, unit) in [&mut through_fmi as &mut dyn Unit, local.as_mut()]
        .into_iter()
        .enumerate()
    {
        let md = unit.description();
        let reals = |causality: Causality| -> Vec<u32> {
            md.model_variables
                .variables
                .iter()
                .filter(|v| v.causality == causality && v.real.is_some())
                .map(|v| v.value_reference)
                .collect()
        };
        let (outputs, inputs) = (reals(Causality::Output), reals(Causality::Input));
        anyhow::ensure!(
            outputs.len() > 10 && inputs.len() == 3,
            "the vehicle's interface changed"
        );
        unit.enter_initialization(0.0, None)?;
        unit.exit_initialization()?;
        unit.do_step(0.0, DEFAULT_STEP)?;
        let mut values = vec![0.0; outputs.len()];
        let start = Instant::now();
        for _ in 0..iterations {
            unit.get_real(&outputs, &mut values)?;
        }
        out[k] = start.elapsed().as_nanos() as f64 / (iterations * outputs.len()) as f64;
        let set = [1000.0, 0.0, 0.0];
        let start = Instant::now();
        for _ in 0..iterations {
            unit.set_real(&inputs, &set)?;
        }
        out[2 + k] = start.elapsed().as_nanos() as f64 / (iterations * inputs.len()) as f64;
        anyhow::ensure!(
            values.iter().all(|v| v.is_finite()),
            "a vehicle output is not finite"
        );
    }
    Ok([out[0], out[1], out[2], out[3]])
}

/// The hybrid's summary for the physics check: (fuel [kg], audit residual [fraction of the
/// fuel energy]) of one rule-based FUDS run from SOC 0.6 through the FMUs.
pub fn hybrid_physics(dir: &Path) -> Result<(f64, f64)> {
    let s = run::run(&run::RunSpec::new(Truck::Hybrid, "udds", dir))
        .context("the hybrid's FUDS run")?;
    let residual = s
        .audit
        .residual_fraction
        .context("the hybrid's FUDS audit has an unknown term")?;
    Ok((s.fuel_kg, residual))
}
