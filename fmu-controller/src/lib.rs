//! The controller FMU: the driver (the paper's IVS), the drive cycles, the shift schedule of the
//! 4-speed automatic, and the power management — conventional, the paper's rule-based
//! strategy, a DP policy's replay, adaptive ECMS, or rules learned from the DP. [`Controller`] is the logic; [`ControllerFmu`] its FMU.

mod cycle;
mod decisions;
mod driver;
pub mod ecms;
mod fmu;
mod learned;
mod model;
pub mod plant;
mod policy;
mod replay;
pub mod route;
mod rule_based;
mod shift;
pub mod thresholds;

pub use cycle::{DriveCycle, Launch, Schedule, BUILT_IN, COLUMNS};
pub use decisions::{Decisions, NO_DECISION};
pub use driver::{full_pedal_force, Driver, DriverCommand, DriverParams, RoadLoad};
pub use fmu::ControllerFmu;
pub use learned::LearnedRules;
pub use model::{
    held_on, Clip, Commands, Controller, ControllerParams, Measurements, Strategy,
    READY_SHARE_OF_IDLE,
};
pub use plant::{PlantCopies, PlantCopy, PlantMaps, PlantModel, PLANT_COPIES};
pub use policy::{DpPolicy, PolicyCommand, Provenance};
pub use replay::{Decided, Replay, ReplayRules};
pub use route::{Route, MAX_GRADE};
pub use rule_based::{split, ChargeFlag, Mode, Row, Split, Thresholds};
pub use shift::{ShiftSchedule, Shifter};

fmi_export::export_fmu!(ControllerFmu);
