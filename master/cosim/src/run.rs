//! A whole run of a system file: open it, build it, step it to its stop time, record.

use crate::record::Recorder;
use crate::simulate::{Progress, RunError, Simulation};
use crate::ssp::{unpack_ssp, Ssd, SspError, UnpackedSsp};
use crate::system::{System, SystemError};
use std::path::{Path, PathBuf};

/// A system read from an `.ssd` file or unpacked from an `.ssp` archive, with the folder its
/// FMU sources are relative to (an unpacked archive lives as long as this value).
pub struct SystemFile {
    /// The system.
    pub ssd: Ssd,
    /// The folder its FMU sources are relative to.
    pub base: PathBuf,
    _unpacked: Option<UnpackedSsp>,
}

impl SystemFile {
    /// Opens `path`: an `.ssp` archive is unpacked, a single `.fmu` becomes a system of that
    /// one component (named after the file), anything else is read as an SSD.
    pub fn open(path: &Path) -> Result<SystemFile, SspError> {
        if path.extension().is_some_and(|e| e == "fmu") {
            let name = path
                .file_stem()
                .map_or("fmu".into(), |s| s.to_string_lossy().into_owned());
            let source = path
                .file_name()
                .map_or(String::new(), |f| f.to_string_lossy().into_owned());
            return Ok(SystemFile {
                ssd: Ssd {
                    name: name.clone(),
                    system: name.clone(),
                    components: vec![crate::ssp::ComponentDef {
                        name,
                        source,
                        parameters: Vec::new(),
                    }],
                    ..Ssd::default()
                },
                base: path.parent().unwrap_or(Path::new(".")).to_owned(),
                _unpacked: None,
            });
        }
        if path.extension().is_some_and(|e| e == "ssp") {
            let unpacked = unpack_ssp(path)?;
            Ok(SystemFile {
                ssd: unpacked.ssd.clone(),
                base: unpacked.dir.path().to_owned(),
                _unpacked: Some(unpacked),
            })
        } else {
            Ok(SystemFile {
                ssd: Ssd::read(path)?,
                base: path.parent().unwrap_or(Path::new(".")).to_owned(),
                _unpacked: None,
            })
        }
    }

    /// Loads and connects the system's FMUs.
    pub fn build(&self, logging: bool) -> Result<System, SystemError> {
        System::build(&self.ssd, &self.base, logging)
    }

    /// What a run records when not told otherwise: every connected output, in connection
    /// order, each once; for a system without connections (a single FMU), every output of
    /// every component of `system`.
    pub fn default_outputs(&self, system: &System) -> Vec<String> {
        let connected = self.connected_outputs();
        if !connected.is_empty() {
            return connected;
        }
        system
            .components
            .iter()
            .flat_map(|c| {
                c.instance
                    .description()
                    .model_variables
                    .variables
                    .iter()
                    .filter(|v| {
                        v.causality == model_description::Causality::Output && v.string.is_none()
                    })
                    .map(move |v| format!("{}.{}", c.name, v.name))
            })
            .collect()
    }

    /// Every connected output as `component.variable`, in connection order, each once.
    pub fn connected_outputs(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for c in &self.ssd.connections {
            let name = format!("{}.{}", c.start_element, c.start_connector);
            if !names.contains(&name) {
                names.push(name);
            }
        }
        names
    }
}

/// A value of the experiment and where it came from, for the user to see.
#[derive(Debug, Clone, PartialEq)]
pub struct Chosen {
    /// The value (a time or a step) \[s\].
    pub value: f64,
    /// Where it came from, e.g. "the system's DefaultExperiment".
    pub from: String,
}

/// The stop time and step a run takes when none are given: the system's DefaultExperiment,
/// else the components' own (the earliest stop time and the smallest step any declares).
pub fn default_experiment(ssd: &Ssd, system: &System) -> (Option<Chosen>, Option<Chosen>) {
    let declared = |f: fn(&model_description::DefaultExperiment) -> Option<f64>| {
        system
            .components
            .iter()
            .filter_map(|c| {
                let d = c.instance.description().default_experiment.as_ref()?;
                Some((f(d)?, c.name.as_str()))
            })
            .filter(|(v, _)| v.is_finite() && *v > 0.0)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(value, name)| Chosen {
                value,
                from: format!("{name}'s DefaultExperiment"),
            })
    };
    let system_says = "the system's DefaultExperiment".to_string();
    let stop = ssd
        .default_experiment
        .map(|(_, s)| Chosen {
            value: s,
            from: system_says.clone(),
        })
        .or_else(|| declared(|d| d.stop_time));
    let step = ssd
        .default_step
        .map(|h| Chosen {
            value: h,
            from: system_says,
        })
        .or_else(|| declared(|d| d.step_size));
    (stop, step)
}

/// How a whole run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Finished {
    /// Communication steps taken (a shorter last one included).
    pub steps: usize,
    /// The time the run ended at \[s\].
    pub time: f64,
    /// The component that ended the simulation before the stop time, if one did.
    pub ended_by: Option<String>,
}

/// Initializes `sim`, steps it to `stop`, and records a row at the start, every `interval`
/// seconds and at the end, then terminates every component. When `stop` is not a whole number
/// of steps away, the last step is shorter and lands on `stop` exactly; that needs every
/// component to handle a variable communication step, which is checked before anything runs.
/// A component may end the run earlier (fmi2Terminated): the run then ends normally at its
/// time, with a last row there. A failed step flushes the rows so far and names the results
/// file in its error.
pub fn run(
    sim: &mut Simulation,
    stop: f64,
    interval: f64,
    recorder: &mut Recorder,
) -> Result<Finished, RunError> {
    let span = stop - sim.time;
    if !(span.is_finite() && span >= 0.0) {
        return Err(RunError::Invalid(format!(
            "stop time {stop} s is before the start time {} s",
            sim.time
        )));
    }
    // Steps within a millionth of a step of the stop time count as landing on it.
    let full = (span / sim.step + 1e-6).floor() as usize;
    let short = span - full as f64 * sim.step > 1e-6 * sim.step;
    if short {
        let fixed = sim.fixed_step_components();
        if !fixed.is_empty() {
            return Err(RunError::Invalid(format!(
                "stop time {stop} s is not a whole number of {} s steps from {} s, and {} cannot \
                 take a shorter last step (no canHandleVariableCommunicationStepSize): choose a \
                 stop time or step that divides the run",
                sim.step,
                sim.time,
                fixed.join(", ")
            )));
        }
    }
    let total = full + usize::from(short);
    sim.initialize(Some(stop))?;
    recorder.record(sim)?;
    let every = ((interval / sim.step).round() as usize).max(1);
    let mut steps = 0;
    let mut ended_by = None;
    while steps < total {
        let progress = if steps < full {
            sim.advance()
        } else {
            sim.advance_to(stop)
        };
        match progress {
            Err(e) => return Err(recorder.stopped(sim.time, e)),
            Ok(Progress::Ended { component, .. }) => {
                if recorder.last_time() != Some(sim.time) {
                    recorder.record(sim)?;
                }
                ended_by = Some(component);
                break;
            }
            Ok(Progress::Stepped) => {
                steps += 1;
                if steps.is_multiple_of(every) || steps == total {
                    recorder.record(sim)?;
                }
            }
        }
    }
    recorder.flush()?;
    sim.terminate()?;
    Ok(Finished {
        steps,
        time: sim.time,
        ended_by,
    })
}
