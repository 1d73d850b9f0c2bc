//! The paper's look-up-table diesel: brake torque from (engine speed, fuel per cylinder per
//! cycle), built by inverting ADVISOR's 7.3 L fuel map; the fuel injection controller with idle
//! and overspeed governors and the smoke limiter on a lagging boost; engine rotational dynamics
//! with closed-throttle friction. The V6 is the V8 with 6 of its 8 cylinders.
//! [`Engine`] is the physics; [`EngineFmu`] its FMU.

mod controller;
mod fmu;
mod map;
mod model;

pub use controller::{FuelCommand, FuelController, FuelLimit, GovernorParams, TurboParams};
pub use fmu::{EngineFmu, DEFAULT_FUEL_MAP, DEFAULT_TORQUE_CURVES};
pub use map::{CylinderMap, MapData};
pub use model::{Engine, EngineDynamics, EngineParams, EngineState};

fmi_export::export_fmu!(EngineFmu);
