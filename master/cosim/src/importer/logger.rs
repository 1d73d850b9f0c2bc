//! Where FMU log messages go: the master's log, under the instance's name, and the instance's
//! last error, which error reports quote.

use fmi_export::abi::{CallbackFunctions, ComponentEnvironment, FmiString, Status};
use std::ffi::{c_char, c_uint, c_void, CStr};
use std::sync::Mutex;

/// One instance's log sink; its address is the `componentEnvironment` the FMU hands back.
pub struct InstanceLog {
    /// The instance's name, as log lines show it.
    pub name: String,
    /// The last message the FMU logged with an error status, for
    /// [`crate::importer::FmiError::message`].
    pub last_error: Mutex<Option<String>>,
}

impl InstanceLog {
    /// A sink for the instance `name`, boxed so its address stays fixed while the FMU holds it.
    pub fn new(name: &str) -> Box<InstanceLog> {
        Box::new(InstanceLog {
            name: name.to_owned(),
            last_error: Mutex::new(None),
        })
    }

    /// The callbacks to pass to fmi2Instantiate: this sink's logger and the C allocator. They
    /// point at `self`, which must outlive the instance.
    pub fn callbacks(&self) -> CallbackFunctions {
        CallbackFunctions {
            logger: Some(hevesim_fmi2_logger),
            allocate_memory: Some(calloc),
            free_memory: Some(free),
            step_finished: None,
            component_environment: self as *const InstanceLog as *mut c_void,
        }
    }

    /// The message of the last Discard, Error or Fatal the FMU logged, taken.
    pub fn take_last_error(&self) -> Option<String> {
        self.last_error
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take()
    }
}

unsafe extern "C" {
    /// The C library's allocator, offered to FMUs that use the memory callbacks.
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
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
