//! The 49 kW permanent-magnet motor/controller of the paper (ADVISOR MC_PM49): efficiency map
//! η(T, ω), motoring and generating envelopes, the battery-limited torque, a first-order lag
//! and the bus current of the paper's eq. (1)–(3). [`Motor`] is the physics; [`MotorFmu`] its FMU.

mod fmu;
mod model;

pub use fmu::{MotorFmu, DEFAULT_EFFICIENCY, DEFAULT_LIMITS};
pub use model::{Limit, Motor, MotorMaps, MotorParams, TorqueLimits};

fmi_export::export_fmu!(MotorFmu);
