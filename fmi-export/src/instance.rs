//! One FMU instance: the model, its FMI state, its time and its copy of the callbacks.

use crate::abi::{self, CallbackFunctions, ComponentEnvironment, Status};
use crate::catalog::{Catalog, LOG_CATEGORIES};
use crate::model::FmuModel;
use crate::state::State;
use std::ffi::{c_char, CString};

/// Index of each log category in [`LOG_CATEGORIES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// `logEvents`: events and what the model tells of its run.
    Events = 0,
    /// `logStatusWarning`: calls that return fmi2Warning.
    Warning = 1,
    /// `logStatusDiscard`: calls that return fmi2Discard.
    Discard = 2,
    /// `logStatusError`: calls that return fmi2Error.
    Error = 3,
    /// `logStatusFatal`: calls that return fmi2Fatal.
    Fatal = 4,
}

impl Category {
    fn for_status(status: Status) -> Category {
        match status {
            abi::WARNING => Category::Warning,
            abi::DISCARD => Category::Discard,
            abi::ERROR => Category::Error,
            abi::FATAL => Category::Fatal,
            _ => Category::Events,
        }
    }
}

/// Where an instance's messages go: the importer's logger, filtered by enabled category.
/// Models receive it to report events; text is only formatted when its category is on.
pub struct LogSink {
    logger: Option<abi::CallbackLogger>,
    environment: ComponentEnvironment,
    instance_name: CString,
    enabled: [bool; LOG_CATEGORIES.len()],
}

// The environment pointer is the importer's; we only hand it back to its own logger.
unsafe impl Send for LogSink {}

impl LogSink {
    pub(crate) fn new(
        callbacks: Option<&CallbackFunctions>,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        let mut enabled = [logging_on; LOG_CATEGORIES.len()];
        enabled[Category::Discard as usize] = true;
        enabled[Category::Error as usize] = true;
        enabled[Category::Fatal as usize] = true;
        LogSink {
            logger: callbacks.and_then(|c| c.logger),
            environment: callbacks.map_or(std::ptr::null_mut(), |c| c.component_environment),
            instance_name: c_text(instance_name),
            enabled,
        }
    }

    /// True if messages of this category reach the logger.
    pub fn is_enabled(&self, category: Category) -> bool {
        self.logger.is_some() && self.enabled[category as usize]
    }

    /// Reports a model event (mode change, limit activation); `text` runs only if enabled.
    pub fn event(&self, text: impl FnOnce() -> String) {
        if self.is_enabled(Category::Events) {
            self.emit(abi::OK, Category::Events, &text());
        }
    }

    /// Reports a warning; `text` runs only if enabled.
    pub fn warning(&self, text: impl FnOnce() -> String) {
        if self.is_enabled(Category::Warning) {
            self.emit(abi::WARNING, Category::Warning, &text());
        }
    }

    /// Logs `text` under the category of `status`, if that category is enabled.
    pub(crate) fn status(&self, status: Status, text: &str) {
        let category = Category::for_status(status);
        if self.is_enabled(category) {
            self.emit(status, category, text);
        }
    }

    fn emit(&self, status: Status, category: Category, text: &str) {
        if let Some(logger) = self.logger {
            let category = c_text(LOG_CATEGORIES[category as usize].0);
            let text = c_text(text);
            // SAFETY: the importer gave us this logger; the message goes through "%s" so its
            // content is never interpreted as a format string.
            unsafe {
                logger(
                    self.environment,
                    self.instance_name.as_ptr(),
                    status,
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    text.as_ptr(),
                )
            };
        }
    }

    /// Switches categories on or off by name; `None` means all. Unknown names are returned.
    pub(crate) fn set_categories(
        &mut self,
        on: bool,
        names: Option<&[String]>,
    ) -> Result<(), String> {
        match names {
            None => self.enabled = [on; LOG_CATEGORIES.len()],
            Some(names) => {
                for name in names {
                    let k = LOG_CATEGORIES
                        .iter()
                        .position(|(n, _)| n == name)
                        .ok_or_else(|| format!("unknown log category \"{name}\""))?;
                    self.enabled[k] = on;
                }
            }
        }
        Ok(())
    }
}

/// A C string of `text`, with any interior NUL replaced so nothing is silently cut off.
pub(crate) fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', "\u{FFFD}")).expect("NULs replaced")
}

/// The time bounds of the experiment, from fmi2SetupExperiment.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Clock {
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
    /// The model has ended the simulation (what fmi2Terminated reports).
    #[serde(default)]
    pub terminated: bool,
}

impl Clock {
    /// Whether a clock read back from a serialized state is one the glue's checks can work with:
    /// finite times, a start no later than the present, a stop time (if any) after the start.
    /// A NaN would turn the communication-point check off, and a NaN stop time never stops.
    pub fn check(&self) -> Result<(), String> {
        let times = [
            ("time", self.time),
            ("start time", self.start_time),
            ("last successful time", self.last_successful_time),
        ];
        if let Some((name, t)) = times.iter().find(|(_, t)| !t.is_finite()) {
            return Err(format!("its {name} is {t}"));
        }
        if let Some(stop) = self.stop_time {
            if !(stop.is_finite() && stop >= self.start_time) {
                return Err(format!(
                    "its stop time {stop} is not a time after its start time {}",
                    self.start_time
                ));
            }
        }
        if self.time < self.start_time || self.last_successful_time > self.time {
            return Err(format!(
                "its times are out of order: start {}, last successful {}, now {}",
                self.start_time, self.last_successful_time, self.time
            ));
        }
        Ok(())
    }
}

impl Default for Clock {
    fn default() -> Self {
        Clock {
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            terminated: false,
        }
    }
}

/// What fmi2GetFMUstate saves and fmi2SetFMUstate restores.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Snapshot<M> {
    pub state: State,
    pub clock: Clock,
    pub model: M,
    /// Values were set in Initialization Mode since the model was last initialized: restored,
    /// the outputs are computed again before they are read.
    pub init_dirty: bool,
}

/// An FMU instance behind an `fmi2Component` pointer.
pub struct Instance<M: FmuModel> {
    pub state: State,
    pub clock: Clock,
    pub model: M,
    /// The model as instantiated, before any set: what fmi2Reset returns to.
    pub fresh: M,
    pub log: LogSink,
    pub catalog: &'static Catalog<M>,
    /// Strings returned by fmi2GetString, kept alive until the next call.
    pub returned_strings: Vec<CString>,
    /// Parameters or inputs changed since the model last initialized (before stepping).
    pub init_dirty: bool,
}

impl<M: FmuModel> Instance<M> {
    /// Logs an error and moves to the error state, as any fmi2Error return does.
    pub fn fail(&mut self, text: &str) -> Status {
        self.log.status(abi::ERROR, text);
        if self.state != State::Fatal {
            self.state = State::Error;
        }
        abi::ERROR
    }

    /// Logs why a status the importer asked for is not available and answers fmi2Discard, the
    /// instance's state unchanged: what the standard says a slave that cannot give a status
    /// returns (2.1.3), as the Reference FMUs do.
    pub fn unavailable(&self, text: &str) -> Status {
        self.log.status(abi::DISCARD, text);
        abi::DISCARD
    }

    /// Logs why a step was discarded and moves to stepFailed, as any fmi2Discard from
    /// fmi2DoStep does.
    pub fn discard(&mut self, text: &str) -> Status {
        self.log.status(abi::DISCARD, text);
        self.state = State::StepFailed;
        abi::DISCARD
    }

    /// Saves everything the standard calls the FMU state.
    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            state: self.state,
            clock: self.clock,
            model: self.model.clone(),
            init_dirty: self.init_dirty,
        }
    }

    /// The pointers returned by fmi2GetString point into strings kept here.
    pub fn keep_string(&mut self, s: &str) -> *const c_char {
        self.returned_strings.push(c_text(s));
        self.returned_strings.last().expect("just pushed").as_ptr()
    }
}
