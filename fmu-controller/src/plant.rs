//! What the controller knows of the plant, and nothing it does not: copies of the plant's own
//! parameters, each named after the one it copies (`engine_idle_speed` is `engine.idle_speed`)
//! and declared with that parameter's unit, range and start value, which whoever assembles the
//! truck sets to the plant's value (hevesim does for every run, `.ssp` and sweep; see
//! docs/interface.md). Everything the strategies use of the plant — the wheel radius, the mass
//! the driver expects, the traction limit, the idle speed, the engine's and the motor's ratings,
//! the gear ratios, the maps ECMS minimises over — is computed from these copies with the plant
//! crates' own code, so it is the truck's whatever the truck is.

use fmi_export::{Catalog, Declare, FmuModel, Variable};
use fmu_driveline::{RatioSet, TorqueConverter};
use fmu_engine::{CylinderMap, Engine, EngineParams, GovernorParams};
use fmu_motor::{Motor, MotorMaps, MotorParams};
use fmu_vehicle::VehicleParams;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One copy: the controller's parameter and the plant parameter (`component.parameter`) it
/// copies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlantCopy {
    pub name: &'static str,
    pub component: &'static str,
    pub parameter: &'static str,
}

/// A unit that holds the plant copies, which [`declare`] declares as its FMI parameters.
pub(crate) trait HoldsCopies {
    fn copies(&self) -> &PlantCopies;
    fn copies_mut(&mut self) -> &mut PlantCopies;
}

/// Declares the copies once: the struct that holds them, the list of them, and their FMI
/// variables (unit, range and start value read off the plant FMU's own declaration).
macro_rules! plant_copies {
    ($($field:ident: $kind:ident = $fmu:ty, $component:literal . $parameter:literal;)*) => {
        /// The controller's copies of plant parameters (see the module's documentation).
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        pub struct PlantCopies {
            $(pub $field: plant_copies!(@type $kind),)*
        }

        impl Default for PlantCopies {
            /// The plant FMUs' own start values: each plant parameter as its FMU declares it.
            fn default() -> Self {
                PlantCopies {
                    $($field: plant_copies!(@start $kind, plant_variable::<$fmu>($parameter)),)*
                }
            }
        }

        /// Every copy the controller holds, in declaration order.
        pub const PLANT_COPIES: &[PlantCopy] = &[
            $(PlantCopy { name: stringify!($field), component: $component, parameter: $parameter },)*
        ];

        /// The copies as FMI parameters of the unit `M` that holds them (the controller's
        /// FMU): what they are is declared here, apart from the FMU that declares them.
        pub(crate) fn declare<M: FmuModel + HoldsCopies>() -> Vec<Variable<M>> {
            let d = Declare::<M>::default();
            vec![$(
                plant_copies!(@declare $kind, d, $fmu, $component, $parameter, $field)
            ,)*]
        }
    };
    (@start Real, $v:expr) => {
        match $v.access {
            fmi_export::variables::Access::Real { start: Some(x), .. } => x,
            _ => panic!("a Real copy of a Real parameter"),
        }
    };
    (@start Integer, $v:expr) => {
        match $v.access {
            fmi_export::variables::Access::Integer { start: Some(x), .. } => x,
            _ => panic!("an Integer copy of an Integer parameter"),
        }
    };
    (@start String, $v:expr) => {
        match $v.access {
            fmi_export::variables::Access::String { start: Some(x), .. } => x.to_owned(),
            _ => panic!("a String copy of a String parameter"),
        }
    };
    (@type Real) => { f64 };
    (@type Integer) => { i32 };
    (@type String) => { String };
    (@declare $kind:ident, $d:ident, $fmu:ty, $component:literal, $parameter:literal, $field:ident) => {{
        let plant = plant_variable::<$fmu>($parameter);
        let description = concat!(
            "The controller's copy of ", $component, ".", $parameter,
            ", set to the plant's value by whoever assembles the truck (docs/interface.md)"
        );
        plant_copies!(@builder $kind, $d, plant, stringify!($field), description, $field)
    }};
    (@builder Real, $d:ident, $plant:ident, $name:expr, $description:expr, $field:ident) => {{
        let fmi_export::variables::Access::Real { start: Some(start), .. } = $plant.access else {
            panic!("{} copies a Real parameter with a start value", $name)
        };
        let unit = $plant.unit.expect("a Real parameter has a unit");
        let mut b = $d.real($name, unit, $description).parameter(start);
        if let Some(x) = $plant.min { b = b.min(x); }
        if let Some(x) = $plant.max { b = b.max(x); }
        if let Some(u) = $plant.display_unit { b = b.display(u); }
        b.rw(|m| m.copies().$field, |m, v| m.copies_mut().$field = v)
    }};
    (@builder Integer, $d:ident, $plant:ident, $name:expr, $description:expr, $field:ident) => {{
        let fmi_export::variables::Access::Integer { start: Some(start), .. } = $plant.access else {
            panic!("{} copies an Integer parameter with a start value", $name)
        };
        let mut b = $d.integer($name, $description).parameter(start);
        if let Some(x) = $plant.min { b = b.min(x); }
        if let Some(x) = $plant.max { b = b.max(x); }
        b.rw(|m| m.copies().$field, |m, v| m.copies_mut().$field = v)
    }};
    (@builder String, $d:ident, $plant:ident, $name:expr, $description:expr, $field:ident) => {{
        let fmi_export::variables::Access::String { start: Some(start), .. } = $plant.access else {
            panic!("{} copies a String parameter with a start value", $name)
        };
        $d.string($name, $description)
            .parameter(start)
            .rw(|m| &m.copies().$field, |m, v| m.copies_mut().$field = v.to_owned())
    }};
}

plant_copies! {
    vehicle_sprung_mass: Real = fmu_vehicle::VehicleFmu, "vehicle"."sprung_mass";
    vehicle_unsprung_mass_rear: Real = fmu_vehicle::VehicleFmu, "vehicle"."unsprung_mass_rear";
    vehicle_unsprung_mass_front: Real = fmu_vehicle::VehicleFmu, "vehicle"."unsprung_mass_front";
    vehicle_cg_from_front: Real = fmu_vehicle::VehicleFmu, "vehicle"."cg_from_front";
    vehicle_wheel_inertia: Real = fmu_vehicle::VehicleFmu, "vehicle"."wheel_inertia";
    vehicle_wheel_radius: Real = fmu_vehicle::VehicleFmu, "vehicle"."wheel_radius";
    vehicle_friction_coefficient: Real = fmu_vehicle::VehicleFmu, "vehicle"."friction_coefficient";
    vehicle_aero_coefficient: Real = fmu_vehicle::VehicleFmu, "vehicle"."aero_coefficient";
    vehicle_rolling_resistance: Real = fmu_vehicle::VehicleFmu, "vehicle"."rolling_resistance";
    engine_cylinders: Integer = fmu_engine::EngineFmu, "engine"."cylinders";
    engine_map_cylinders: Integer = fmu_engine::EngineFmu, "engine"."map_cylinders";
    engine_fuel_map_scale: Real = fmu_engine::EngineFmu, "engine"."fuel_map_scale";
    engine_fuel_map_table: String = fmu_engine::EngineFmu, "engine"."fuel_map_table";
    engine_torque_curve_table: String = fmu_engine::EngineFmu, "engine"."torque_curve_table";
    engine_idle_speed: Real = fmu_engine::EngineFmu, "engine"."idle_speed";
    engine_governed_speed: Real = fmu_engine::EngineFmu, "engine"."governed_speed";
    engine_high_idle_speed: Real = fmu_engine::EngineFmu, "engine"."high_idle_speed";
    driveline_ratio_set: Integer = fmu_driveline::DrivelineFmu, "driveline"."ratio_set";
    driveline_converter_k_scale: Real = fmu_driveline::DrivelineFmu, "driveline"."converter_k_scale";
    driveline_converter_drive_table: String = fmu_driveline::DrivelineFmu, "driveline"."converter_drive_table";
    driveline_converter_coast_table: String = fmu_driveline::DrivelineFmu, "driveline"."converter_coast_table";
    driveline_charging_pump_torque: Real = fmu_driveline::DrivelineFmu, "driveline"."charging_pump_torque";
    motor_scale: Real = fmu_motor::MotorFmu, "motor"."scale";
    motor_max_speed: Real = fmu_motor::MotorFmu, "motor"."max_speed";
    motor_efficiency_table: String = fmu_motor::MotorFmu, "motor"."efficiency_table";
    motor_limits_table: String = fmu_motor::MotorFmu, "motor"."limits_table";
}

/// The plant FMU `M`'s declared parameter `name`. The copies are fixed in this file, so a
/// missing one is a programming error the tests catch, not an input.
fn plant_variable<M: FmuModel>(name: &str) -> &'static Variable<M> {
    Catalog::<M>::get()
        .expect("the plant FMU's declaration is valid")
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("the plant has no parameter \"{name}\""))
}

/// The plant as the controller computes with it, from its copies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantModel {
    /// The vehicle's rolling radius [m].
    pub wheel_radius: f64,
    /// The truck's translating mass [kg].
    pub mass: f64,
    /// Mass a force along the road accelerates, the driven wheels' inertia included [kg].
    pub effective_mass: f64,
    /// ½ρC_dA [kg/m] and rolling resistance [1], for the driver's road load.
    pub aero_coefficient: f64,
    pub rolling_resistance: f64,
    /// The driven axle's traction limit at rest, μ times its load [N].
    pub traction_limit: f64,
    /// The engine's idle speed: a started engine delivers once it turns at 90 % of it [rad/s].
    pub idle_speed: f64,
    /// The engine's peak power over its governed range [W]: the paper's P_e,max.
    pub engine_max_power: f64,
    /// The lowest and highest speed of the engine's map [rad/s]: the shift schedule's range.
    pub engine_map_speeds: (f64, f64),
    /// The motor's peak motoring and generating power [W]: the paper's P_m,max and P_m,min
    /// (≤ 0).
    pub motor_max_power: f64,
    pub motor_min_power: f64,
    /// The gear ratios the shift schedule reads input speed with.
    pub ratios: [f64; 4],
    /// The engine, converter and motor models ECMS minimises over.
    pub maps: fmi_export::Shared<PlantMaps>,
}

/// The hybrid's engine, torque converter and motor as models, the very ones the plant FMUs
/// build from the same parameters, and the transmission's charging pump the engine also
/// drives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantMaps {
    pub engine: Engine,
    pub converter: TorqueConverter,
    pub motor: Motor,
    /// The charging pump's torque at engine speed [N·m]: the engine gives it on top of the
    /// converter's pump torque whenever it turns.
    pub charging_pump_torque: f64,
}

impl PlantCopies {
    /// The vehicle parameters the copies give (the rest at the vehicle's defaults, which
    /// nothing computed here reads).
    pub fn vehicle(&self) -> VehicleParams {
        VehicleParams {
            sprung_mass: self.vehicle_sprung_mass,
            unsprung_mass_rear: self.vehicle_unsprung_mass_rear,
            unsprung_mass_front: self.vehicle_unsprung_mass_front,
            cg_from_front: self.vehicle_cg_from_front,
            wheel_inertia: self.vehicle_wheel_inertia,
            wheel_radius: self.vehicle_wheel_radius,
            friction_coefficient: self.vehicle_friction_coefficient,
            aero_coefficient: self.vehicle_aero_coefficient,
            rolling_resistance: self.vehicle_rolling_resistance,
            ..VehicleParams::default()
        }
    }

    /// The plant model of these copies, its tables read as the plant FMUs read them (a name
    /// in `resources`, which holds the plant FMUs' data files, or a path).
    pub fn model(&self, resources: &Path) -> Result<PlantModel, String> {
        let table = |name: &str| fmi_export::resource_path(resources, name);
        let cylinders = u32::try_from(self.engine_cylinders)
            .map_err(|_| format!("engine_cylinders = {}", self.engine_cylinders))?;
        let map_cylinders = u32::try_from(self.engine_map_cylinders)
            .map_err(|_| format!("engine_map_cylinders = {}", self.engine_map_cylinders))?;
        let map = CylinderMap::read(
            &table(&self.engine_fuel_map_table),
            &table(&self.engine_torque_curve_table),
            map_cylinders,
            self.engine_fuel_map_scale,
        )
        .map_err(|e| format!("the engine's map: {e}"))?;
        let engine = Engine::new(
            EngineParams {
                governor: GovernorParams {
                    idle_speed: self.engine_idle_speed,
                    governed_speed: self.engine_governed_speed,
                    high_idle_speed: self.engine_high_idle_speed,
                    ..GovernorParams::default()
                },
                ..EngineParams::with_cylinders(cylinders)
            },
            map,
            self.engine_idle_speed,
        )
        .map_err(|e| format!("the engine: {e}"))?;
        let converter = TorqueConverter::read(
            &table(&self.driveline_converter_drive_table),
            &table(&self.driveline_converter_coast_table),
            self.driveline_converter_k_scale,
        )
        .map_err(|e| format!("the torque converter: {e}"))?;
        let motor_maps = MotorMaps::read(
            &table(&self.motor_efficiency_table),
            &table(&self.motor_limits_table),
        )
        .map_err(|e| format!("the motor's maps: {e}"))?;
        let motor = Motor::new(
            MotorParams {
                scale: self.motor_scale,
                max_speed: self.motor_max_speed,
                ..MotorParams::default()
            },
            motor_maps,
        )
        .map_err(|e| format!("the motor: {e}"))?;
        let vehicle = self.vehicle();
        let (motor_min_power, motor_max_power) = motor.peak_powers();
        Ok(PlantModel {
            wheel_radius: vehicle.wheel_radius,
            mass: vehicle.mass(),
            effective_mass: vehicle.effective_mass(),
            aero_coefficient: vehicle.aero_coefficient,
            rolling_resistance: vehicle.rolling_resistance,
            traction_limit: vehicle.static_traction_limit(),
            idle_speed: self.engine_idle_speed,
            engine_max_power: engine.peak_power(),
            engine_map_speeds: engine.map_speeds(),
            motor_max_power,
            motor_min_power,
            ratios: RatioSet::of_parameter(self.driveline_ratio_set).ratios(),
            maps: fmi_export::Shared::new(PlantMaps {
                engine,
                converter,
                motor,
                charging_pump_torque: self.driveline_charging_pump_torque,
            }),
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The data files the plant FMUs ship.
    pub fn data() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../data")
    }

    /// The hybrid truck's plant: the plant FMUs' defaults with the V6 and the hybrid ratios.
    pub fn hybrid() -> PlantModel {
        PlantCopies {
            engine_cylinders: 6,
            driveline_ratio_set: 2,
            ..PlantCopies::default()
        }
        .model(&data())
        .unwrap()
    }

    #[test]
    fn the_copies_start_at_the_plants_own_values_and_units() {
        let c = PlantCopies::default();
        let v = VehicleParams::default();
        assert_eq!(c.vehicle_wheel_radius, v.wheel_radius);
        assert_eq!(c.engine_cylinders, 8);
        assert_eq!(c.engine_fuel_map_table, fmu_engine::DEFAULT_FUEL_MAP);
        let declared = declare::<crate::fmu::ControllerFmu>();
        assert_eq!(declared.len(), PLANT_COPIES.len());
        let radius = declared
            .iter()
            .find(|d| d.name == "vehicle_wheel_radius")
            .unwrap();
        assert_eq!(radius.unit, Some("m"));
        assert_eq!(
            radius.min,
            plant_variable::<fmu_vehicle::VehicleFmu>("wheel_radius").min
        );
    }

    #[test]
    fn the_ratings_are_the_plant_models_own() {
        let p = hybrid();
        // The V6 of the ADVISOR map peaks at its governed 2700 rpm; the 49 kW motor's envelope.
        let rpm = std::f64::consts::PI / 30.0;
        let v6 = 6.0 / 8.0 * 603.82 * 2700.0 * rpm;
        assert!(
            (p.engine_max_power - v6).abs() < 0.01 * v6,
            "{}",
            p.engine_max_power
        );
        // The envelope's tabulated powers peak at 48.98 kW motoring and 45.0 kW generating;
        // interpolated linearly in torque between the table's speeds, it reaches a little more.
        assert!(
            (48.97e3..49.8e3).contains(&p.motor_max_power),
            "{}",
            p.motor_max_power
        );
        assert!(
            (-45.5e3..-44.99e3).contains(&p.motor_min_power),
            "{}",
            p.motor_min_power
        );
        assert_eq!(p.ratios, RatioSet::Hybrid.ratios());
        let v = VehicleParams::default();
        assert_eq!(p.traction_limit, v.static_traction_limit());
        assert_eq!(p.effective_mass, v.effective_mass());
    }
}
