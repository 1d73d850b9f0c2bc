//! A lead-acid battery pack: modules in series, open-circuit voltage and charge/discharge
//! resistance from ADVISOR's Rint data, and the paper's two-RC structure (terminal ohmic Rb,
//! polarization Cp, incipient Ci). [`Battery`] is the physics; [`BatteryFmu`] its FMU.

mod fmu;
mod model;

pub use fmu::BatteryFmu;
pub use model::{rint_current, Battery, BatteryParams, ModuleMaps, PowerLimits, RintLimits};

fmi_export::export_fmu!(BatteryFmu);
