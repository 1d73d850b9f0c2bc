//! A lithium-ion pack with the battery contract's interface: strings of Saft 6–7 A·h modules
//! (ADVISOR ESS_LI7_temp), Rint over SOC and temperature, coulombic efficiency and one lumped
//! thermal mass. [`LiIon`] is the physics; [`LiIonFmu`] its FMU. Made with `cargo xtask
//! new-unit li_ion`, then given its physics.

mod fmu;
mod model;

pub use fmu::LiIonFmu;
pub use fmu_battery::PowerLimits;
pub use model::{LiIon, LiIonParams, ModuleMaps, ZERO_CELSIUS};

fmi_export::export_fmu!(LiIonFmu);
