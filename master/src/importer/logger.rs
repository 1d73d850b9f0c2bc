//! Where FMU log messages go: the master's log, under the instance's name, and the instance's
//! last error, which error reports quote.

use fmi_export::abi::{ComponentEnvironment, FmiString, Status};
use std::ffi::{c_char, c_uint, c_void, CStr};
use std::sync::Mutex;

/// One instance's log sink; its address is the `componentEnvironment` the FMU hands back.
pub struct InstanceLog {
    pub name: String,
    pub last_error: Mutex<Option<String>>,
}

unsafe extern "C" {
    /// The variadic `fmi2CallbackLogger` compiled from `logger.c`.
    pub fn hevesim_fmi2_logger(
        environment: ComponentEnvironment,
        instance: FmiString,
        status: Status,
        category: FmiString,
        message: FmiString,
        ...
    );
}

/// Called by the C shim with the formatted text.
#[unsafe(no_mangle)]
extern "C" fn hevesim_log_message(
    environment: *mut c_void,
    instance: *const c_char,
    status: c_uint,
    category: *const c_char,
    text: *const c_char,
) {
    let s = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let (instance, category, text) = (s(instance), s(category), s(text));
    // SAFETY: the environment is the InstanceLog we registered; it outlives the instance.
    let sink = unsafe { (environment as *const InstanceLog).as_ref() };
    let name = sink.map_or(instance.as_str(), |l| l.name.as_str());
    match status {
        0 => log::info!(target: "fmu", "[{name}] {category}: {text}"),
        1 => log::warn!(target: "fmu", "[{name}] {category}: {text}"),
        _ => {
            log::debug!(target: "fmu", "[{name}] {category}: {text}");
            if let Some(l) = sink {
                *l.last_error.lock().unwrap_or_else(|p| p.into_inner()) = Some(text);
            }
        }
    }
}
