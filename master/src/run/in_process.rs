//! The six truck models as [`Unit`]s running in this process: the same Rust types the FMUs wrap,
//! driven through their declared variables with no FMI boundary. A system of them steps
//! exactly as the system of FMUs does, so comparing the two measures what the boundary costs.

use crate::truck::resources::unpack_resources;
use cosim::importer::{FmiError, StepEnd, Unit, Value};
use cosim::ssp::{ComponentDef, Ssd};
use cosim::system::{System, SystemError};
use fmi_export::{FmuModel, InProcess, Saved, StepError};
use model_description::ModelDescription;
use std::path::Path;

/// A model of type `M` as a [`Unit`].
struct Local<M: FmuModel> {
    name: String,
    model: InProcess<M>,
    time: f64,
    /// States saved by slot, with the time each was saved at.
    saved: Vec<Option<(Saved<M>, f64)>>,
}

impl<M: FmuModel> Local<M> {
    fn fail(&self, function: &'static str, why: String) -> FmiError {
        FmiError {
            instance: self.name.clone(),
            fmu: format!("in-process {}", self.model.description().model_name),
            function,
            status: "fmi2Error",
            time: self.time,
            message: Some(why),
        }
    }

    fn refused(&self, function: &'static str, vr: u32) -> FmiError {
        self.fail(function, format!("value reference {vr} cannot take that"))
    }
}

impl<M: FmuModel> Unit for Local<M> {
    fn name(&self) -> &str {
        &self.name
    }

    fn description(&self) -> &ModelDescription {
        self.model.description()
    }

    #[inline]
    fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), FmiError> {
        self.model
            .refresh()
            .map_err(|why| self.fail("fmi2GetValues", why))?;
        for (&r, o) in vr.iter().zip(out) {
            *o = self
                .model
                .get_real(r)
                .ok_or_else(|| self.refused("fmi2GetReal", r))?;
        }
        Ok(())
    }

    #[inline]
    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), FmiError> {
        for (&r, &v) in vr.iter().zip(values) {
            self.model
                .set_real(r, v)
                .map_err(|why| self.fail("fmi2SetReal", why))?;
        }
        Ok(())
    }

    #[inline]
    fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        self.model
            .refresh()
            .map_err(|why| self.fail("fmi2GetValues", why))?;
        for (&r, o) in vr.iter().zip(out) {
            *o = self
                .model
                .get_integer(r)
                .ok_or_else(|| self.refused("fmi2GetInteger", r))?;
        }
        Ok(())
    }

    #[inline]
    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), FmiError> {
        for (&r, &v) in vr.iter().zip(values) {
            self.model
                .set_integer(r, v)
                .map_err(|why| self.fail("fmi2SetInteger", why))?;
        }
        Ok(())
    }

    #[inline]
    fn get_boolean(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        self.model
            .refresh()
            .map_err(|why| self.fail("fmi2GetValues", why))?;
        for (&r, o) in vr.iter().zip(out) {
            *o = self
                .model
                .get_boolean(r)
                .ok_or_else(|| self.refused("fmi2GetBoolean", r))? as i32;
        }
        Ok(())
    }

    #[inline]
    fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> Result<(), FmiError> {
        for (&r, &v) in vr.iter().zip(values) {
            self.model
                .set_boolean(r, v != 0)
                .map_err(|why| self.fail("fmi2SetBoolean", why))?;
        }
        Ok(())
    }

    fn get_string(&mut self, vr: u32) -> Result<String, FmiError> {
        self.model
            .refresh()
            .map_err(|why| self.fail("fmi2GetString", why))?;
        self.model
            .get_string(vr)
            .map(str::to_owned)
            .ok_or_else(|| self.refused("fmi2GetString", vr))
    }

    fn set_string(&mut self, vr: u32, value: &str) -> Result<(), FmiError> {
        self.model
            .set_string(vr, value)
            .map_err(|why| self.fail("fmi2SetString", why))
    }

    fn set(&mut self, vr: u32, value: &Value) -> Result<(), FmiError> {
        let (function, done) = match value {
            Value::Real(v) => ("fmi2SetReal", self.model.set_real(vr, *v)),
            Value::Integer(v) => ("fmi2SetInteger", self.model.set_integer(vr, *v)),
            Value::Boolean(v) => ("fmi2SetBoolean", self.model.set_boolean(vr, *v)),
            Value::String(v) => ("fmi2SetString", self.model.set_string(vr, v)),
        };
        done.map_err(|why| self.fail(function, why))
    }

    fn enter_initialization(&mut self, start: f64, _stop: Option<f64>) -> Result<(), FmiError> {
        self.time = start;
        self.model.enter_initialization(start);
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), FmiError> {
        self.model
            .exit_initialization()
            .map_err(|why| self.fail("fmi2ExitInitializationMode", why))
    }

    #[inline]
    fn do_step(&mut self, time: f64, h: f64) -> Result<StepEnd, FmiError> {
        self.time = time;
        match self.model.do_step(time, h) {
            Ok(()) => {
                self.time = time + h;
                Ok(StepEnd::Completed)
            }
            Err(StepError::Terminate(_)) => Ok(StepEnd::Terminated(time)),
            Err(StepError::Discard(why) | StepError::Error(why)) => {
                Err(self.fail("fmi2DoStep", why))
            }
        }
    }

    fn terminate(&mut self) -> Result<(), FmiError> {
        Ok(())
    }

    fn save_state(&mut self, slot: usize) -> Result<(), FmiError> {
        if self.saved.len() <= slot {
            self.saved.resize_with(slot + 1, || None);
        }
        match &mut self.saved[slot] {
            Some((saved, time)) => {
                *saved = self.model.save();
                *time = self.time;
            }
            empty => *empty = Some((self.model.save(), self.time)),
        }
        Ok(())
    }

    fn restore_state(&mut self, slot: usize) -> Result<(), FmiError> {
        let Some(Some((saved, time))) = self.saved.get(slot) else {
            return Err(self.fail(
                "fmi2SetFMUstate",
                format!("no state was saved in slot {slot}"),
            ));
        };
        self.model.restore(saved);
        self.time = *time;
        Ok(())
    }
}

fn local<M: FmuModel>(def: &ComponentDef, resources: &Path) -> Result<Box<dyn Unit>, SystemError> {
    let model = InProcess::<M>::new(resources, &def.name)
        .map_err(|why| SystemError::Invalid(format!("component \"{}\": {why}", def.name)))?;
    Ok(Box::new(Local {
        name: def.name.clone(),
        model,
        time: 0.0,
        saved: Vec::new(),
    }))
}

/// The in-process unit of a component whose source is one of the six truck FMUs (by file
/// name: `engine.fmu`, …), with its data files from `resources`.
pub fn truck_unit(def: &ComponentDef, resources: &Path) -> Result<Box<dyn Unit>, SystemError> {
    let stem = Path::new(&def.source)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or_default();
    match stem {
        "battery" => local::<fmu_battery::BatteryFmu>(def, resources),
        "motor" => local::<fmu_motor::MotorFmu>(def, resources),
        "engine" => local::<fmu_engine::EngineFmu>(def, resources),
        "driveline" => local::<fmu_driveline::DrivelineFmu>(def, resources),
        "vehicle" => local::<fmu_vehicle::VehicleFmu>(def, resources),
        "controller" => local::<fmu_controller::ControllerFmu>(def, resources),
        _ => Err(SystemError::Invalid(format!(
            "component \"{}\": {} is not one of the truck's models",
            def.name, def.source
        ))),
    }
}

/// The model `M` of component `def` (its FMU in `fmu_dir`) with the component's parameters set
/// and initialization done: the very physics its FMU would step, for Rust code that uses the
/// models directly (the DP), so that they follow every parameter the truck's FMUs are given.
pub fn initialized_model<M: FmuModel>(def: &ComponentDef, fmu_dir: &Path) -> Result<M, String> {
    let resources = tempfile::tempdir().map_err(|e| e.to_string())?;
    unpack_resources(&fmu_dir.join(&def.source), resources.path())?;
    let mut local = Local {
        name: def.name.clone(),
        model: InProcess::<M>::new(resources.path(), &def.name)?,
        time: 0.0,
        saved: Vec::new(),
    };
    for (name, value) in &def.parameters {
        let (vr, v) = cosim::system::bind(local.description(), &def.name, name, value)
            .map_err(|e| e.to_string())?;
        local.set(vr, &v).map_err(|e| e.to_string())?;
    }
    local
        .enter_initialization(0.0, None)
        .and_then(|()| local.exit_initialization())
        .map_err(|e| e.to_string())?;
    Ok(local.model.into_model())
}

/// The truck system of `ssd` with every component in process, reading its data files from
/// the resources of the FMU it replaces (in `fmu_dir`), unpacked into `scratch`; the battery is
/// the lithium-ion unit's model where `fmu_dir` swaps that unit in.
pub fn truck_system(ssd: &Ssd, fmu_dir: &Path, scratch: &Path) -> Result<System, SystemError> {
    let li_ion = crate::truck::swap::li_ion_battery(fmu_dir).map_err(SystemError::Invalid)?;
    crate::truck::swap::builtin_only(fmu_dir, "a run in process", li_ion)
        .map_err(SystemError::Invalid)?;
    System::assemble(ssd, |def| {
        let resources = scratch.join(&def.name);
        unpack_resources(&fmu_dir.join(&def.source), &resources)
            .map_err(|why| SystemError::Invalid(format!("component \"{}\": {why}", def.name)))?;
        if li_ion && def.name == "battery" {
            return local::<fmu_li_ion::LiIonFmu>(def, &resources);
        }
        truck_unit(def, &resources)
    })
}
