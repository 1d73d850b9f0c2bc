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

pub mod abi;
mod catalog;
pub mod functions;
mod in_process;
mod instance;
mod model;
pub mod shared;
mod state;
pub mod units;
pub mod variables;

pub use catalog::{Catalog, LOG_CATEGORIES};
pub use in_process::InProcess;
pub use instance::{Category, LogSink};
pub use model::{FmuModel, ModelInfo, StepError};
pub use shared::Shared;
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
                unsafe { $crate::functions::$imp::<$model>($($arg),*) }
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
