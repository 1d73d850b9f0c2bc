//! {{description}}. [`{{Name}}`] is the physics; [`{{Name}}Fmu`] its FMU.

mod fmu;
mod model;

pub use fmu::{{Name}}Fmu;
pub use model::{{{Name}}, {{Name}}Params};

fmi_export::export_fmu!({{Name}}Fmu);
