//! The simplified hybrid's components: the very models the hybrid truck's FMUs build, with the
//! parameters the truck gives them (and any overrides), so the DP plans for the truck it drives.

use crate::run::in_process::initialized_model;
use crate::truck::{self, Strategy, Truck};
use fmu_controller::{ControllerParams, DriverParams, PlantModel, ShiftSchedule};
use fmu_driveline::{DrivelineParams, TorqueConverter};
use fmu_engine::Engine;
use fmu_motor::Motor;
use fmu_vehicle::VehicleParams;
use std::path::Path;

/// The hybrid's components as Rust models.
#[derive(Debug, Clone)]
pub struct HybridModel {
    pub engine: Engine,
    pub motor: Motor,
    pub battery: super::PlannedPack,
    pub converter: TorqueConverter,
    pub driveline: DrivelineParams,
    pub vehicle: VehicleParams,
    /// The controller's parameters: its minimum engine on time, rules and ECMS settings.
    pub controller: ControllerParams,
    /// The plant as the controller knows it (its ratings, ratios, maps), and the shift
    /// schedule it shifts by: what a causal strategy on this model decides with.
    pub controller_plant: PlantModel,
    pub schedule: ShiftSchedule,
    /// The controller's driver: how it turns the wheels' need into a power request.
    pub driver: DriverParams,
    /// What this truck is ([`crate::truck::identity`]): the provenance its policies carry.
    pub truck: Vec<String>,
}

impl HybridModel {
    /// The hybrid truck of the paper (V6, hybrid ratios, 49 kW motor, 25 × PB25) with the maps
    /// of the FMUs in `fmu_dir`.
    pub fn load(fmu_dir: &Path) -> Result<HybridModel, String> {
        HybridModel::with_overrides(fmu_dir, &[])
    }

    /// The same with `component.parameter=value` overrides, as a truck run takes them: each
    /// component is its FMU's model, parameters set and initialized as the FMU would be.
    pub fn with_overrides(fmu_dir: &Path, overrides: &[String]) -> Result<HybridModel, String> {
        let li_ion = crate::truck::swap::li_ion_battery(fmu_dir)?;
        crate::truck::swap::builtin_only(fmu_dir, "the DP's simplified model", li_ion)?;
        let overrides = crate::truck::swap::fitted_overrides(Truck::Hybrid, fmu_dir, overrides)?;
        let (ssd, _) =
            truck::assemble(Truck::Hybrid, Strategy::RuleBased, "udds", 0.6, &overrides)?;
        let def = |name: &str| {
            ssd.components
                .iter()
                .find(|c| c.name == name)
                .ok_or_else(|| format!("the hybrid truck has no {name}"))
        };
        let unbuilt = |name: &str| format!("the {name} model was not built at initialization");
        let engine = initialized_model::<fmu_engine::EngineFmu>(def("engine")?, fmu_dir)?;
        let motor = initialized_model::<fmu_motor::MotorFmu>(def("motor")?, fmu_dir)?;
        let battery = if li_ion {
            let unit = initialized_model::<fmu_li_ion::LiIonFmu>(def("battery")?, fmu_dir)?;
            super::PlannedPack::LiIon(Box::new(
                unit.pack().cloned().ok_or_else(|| unbuilt("battery"))?,
            ))
        } else {
            let unit = initialized_model::<fmu_battery::BatteryFmu>(def("battery")?, fmu_dir)?;
            super::PlannedPack::LeadAcid(unit.battery().cloned().ok_or_else(|| unbuilt("battery"))?)
        };
        let driveline =
            initialized_model::<fmu_driveline::DrivelineFmu>(def("driveline")?, fmu_dir)?;
        let vehicle = initialized_model::<fmu_vehicle::VehicleFmu>(def("vehicle")?, fmu_dir)?;
        let controller =
            initialized_model::<fmu_controller::ControllerFmu>(def("controller")?, fmu_dir)?;
        let driveline = driveline.driveline().ok_or_else(|| unbuilt("driveline"))?;
        Ok(HybridModel {
            engine: engine.engine().cloned().ok_or_else(|| unbuilt("engine"))?,
            motor: motor.motor().cloned().ok_or_else(|| unbuilt("motor"))?,
            battery,
            converter: driveline.torque_converter().clone(),
            driveline: driveline.params().clone(),
            vehicle: vehicle
                .vehicle()
                .ok_or_else(|| unbuilt("vehicle"))?
                .params()
                .clone(),
            controller: controller.params().clone(),
            controller_plant: controller
                .plant()
                .cloned()
                .ok_or_else(|| unbuilt("controller"))?,
            schedule: controller.schedule()?,
            driver: controller.driver().clone(),
            truck: crate::truck::identity::identity(fmu_dir, &overrides)?,
        })
    }
}
