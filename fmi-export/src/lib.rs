//! FMI 2.0 Co-Simulation export, written once for any model behind [`FmuModel`].
//!
//! A model crate implements [`FmuModel`] (variables, instantiate, initialize, do_step) and
//! invokes [`export_fmu!`]; with its `fmi-export` feature on, the crate's cdylib then exports
//! exactly the 34 FMI 2.0 common and co-simulation functions. The model description, value
//! references and GUID all come from the model's one variable declaration ([`Catalog`]).
//!
//! Exports are behind a feature because several model crates are also linked together as
//! plain Rust libraries (by the master and the dynamic programming), where 34 identically
//! named C symbols per crate would collide.
//!
//! A first-order lag as a model: its variables declared once, its model description made
//! from them, and the model stepped in process through those declarations (what the exported
//! FMU does behind fmi2DoStep):
//!
//! ```
//! use fmi_export::{Declare, FmuModel, InProcess, LogSink, ModelInfo, StepError, Variable};
//! use serde::{Deserialize, Serialize};
//! use std::path::Path;
//!
//! #[derive(Clone, Serialize, Deserialize)]
//! struct Lag {
//!     tau: f64,
//!     u: f64,
//!     y: f64,
//! }
//!
//! impl FmuModel for Lag {
//!     fn info() -> ModelInfo {
//!         ModelInfo {
//!             model_name: "Lag",
//!             model_identifier: "lag",
//!             description: "A first-order lag",
//!             version: "1.0",
//!             resources: &[],
//!             default_experiment: None,
//!         }
//!     }
//!     fn variables() -> Vec<Variable<Self>> {
//!         let d = Declare::<Self>::default();
//!         vec![
//!             d.real("u", "1", "Input [1]").input(0.0).rw(|m| m.u, |m, v| m.u = v),
//!             d.real("y", "1", "Output [1]").output().ro(|m| m.y),
//!             d.real("tau", "s", "Time constant [s]")
//!                 .parameter(2.0)
//!                 .min(1e-9)
//!                 .rw(|m| m.tau, |m, v| m.tau = v),
//!         ]
//!     }
//!     fn instantiate(_resources: &Path) -> Result<Self, String> {
//!         Ok(Lag { tau: 2.0, u: 0.0, y: 0.0 })
//!     }
//!     fn initialize(&mut self, _start: f64, _log: &LogSink) -> Result<(), String> {
//!         Ok(())
//!     }
//!     fn do_step(&mut self, _t: f64, h: f64, _log: &LogSink) -> Result<(), StepError> {
//!         self.y += h / self.tau * (self.u - self.y);
//!         Ok(())
//!     }
//! }
//!
//! let xml = fmi_export::model_description_xml::<Lag>()?;
//! assert!(xml.contains(r#"name="tau""#) && xml.contains("guid="));
//!
//! let mut lag = InProcess::<Lag>::new(Path::new("."), "lag")?;
//! lag.set_real(0, 1.0)?; // u, value reference 0: the declaration order
//! let refused = lag.set_real(2, -1.0).unwrap_err(); // tau below its minimum
//! assert!(refused.contains("tau"), "{refused}");
//! lag.enter_initialization(0.0);
//! lag.exit_initialization()?;
//! lag.do_step(0.0, 0.5).map_err(|e| format!("{e:?}"))?;
//! assert_eq!(lag.get_real(1), Some(0.25)); // y after one step of h/tau = 0.25
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

pub mod abi;
mod catalog;
mod core;
pub mod fmi2;
mod in_process;
mod instance;
mod model;
pub mod shared;
mod state;
pub mod units;
pub mod variables;

pub use catalog::{Catalog, LOG_CATEGORIES};
pub use in_process::{InProcess, Saved};
pub use instance::{Category, LogSink};
pub use model::{finite_state, FmuModel, ModelInfo, StepError};
pub use shared::{Kept, Shared};
pub use state::State;
pub use variables::{Declare, Enumeration, Family, Variable};

/// Where a data-file parameter points: a file of that name in the FMU's resources folder if
/// there is one, else the value taken as a path. The one convention every FMU's table
/// parameters follow.
pub fn resource_path(resources: &std::path::Path, name: &str) -> std::path::PathBuf {
    let in_resources = resources.join(name);
    if in_resources.is_file() {
        in_resources
    } else {
        std::path::PathBuf::from(name)
    }
}

/// The model description of `M` as XML, with its GUID: what the packager writes to the FMU.
pub fn model_description_xml<M: FmuModel>() -> Result<String, String> {
    Catalog::<M>::get()?
        .description
        .to_xml()
        .map_err(|e| e.to_string())
}

#[doc(hidden)]
#[macro_export]
macro_rules! __export_wrappers {
    ($model:ty, $($export:ident: $alias:ident / $sys:ident = $imp:ident($($arg:ident: $ty:ty),*) -> $ret:ty;)*) => {
        $(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $export($($arg: $ty),*) -> $ret {
                unsafe { $crate::fmi2::$imp::<$model>($($arg),*) }
            }
            const _: $crate::abi::$alias = $export;
        )*
    };
}

/// Exports the FMI 2.0 functions for `$model` when the invoking crate's `fmi-export` feature
/// is on. Put it once in the model crate's `lib.rs`. It also names the model `FmuUnit`, the
/// one name by which the packager (`cargo xtask fmus`) finds every unit crate's model.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        /// The model this crate exports as an FMU (the packager's name for it).
        pub type FmuUnit = $model;

        #[cfg(feature = "fmi-export")]
        mod fmi2_exports {
            use super::*;
            use $crate::__export_wrappers;
            $crate::for_each_fmi2_function!(__export_wrappers, $model);
        }
    };
}

#[cfg(test)]
mod tests;
