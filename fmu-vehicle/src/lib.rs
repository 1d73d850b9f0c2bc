//! The paper's enhanced point-mass vehicle (Table 3): longitudinal body and driven wheels,
//! coupled to the heave of the rear axle through the road/tyre interaction, with load transfer
//! to the driven rear axle, tyre force from slip saturating at μ, aerodynamic drag, rolling
//! resistance, grade and the friction brake. [`Vehicle`] is the physics; [`VehicleFmu`] its FMU.

mod fmu;
mod model;
mod road_load;

pub use fmu::VehicleFmu;
pub use model::{Forces, Vehicle, VehicleInputs, VehicleParams, GRAVITY, ROLLING_RESISTANCE};
pub use road_load::SteadyRoadLoad;

fmi_export::export_fmu!(VehicleFmu);
