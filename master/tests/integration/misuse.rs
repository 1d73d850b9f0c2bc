//! Misuse of the six FMUs through their exported C functions, as a careless or hostile importer
//! would call them: every function in every state the standard forbids, NULL and impossible
//! arguments, unknown and wrong-type value references, non-finite and out-of-range values,
//! bad steps, and writes the variability forbids. Each must return fmi2Error with a log line
//! naming the problem, nothing may crash, and fmi2Reset must bring the instance back.
//!
//! The allowed states are written here from the standard's table (FMI 2.0, section 4.2.4),
//! independently of the glue's own masks, so a wrong mask there fails here.

use crate::common;

use cosim::importer::{Fmu, Functions, InstanceLog};
use fmi_export::abi::{self, CallbackFunctions, Component, FmuState, Status};
use model_description::{Causality, ScalarVariable, ValueKind, Variability};
use std::ffi::CString;
use std::ptr::{null, null_mut};

/// The step every run here takes [s].
const H: f64 = 0.01;

/// The states an importer can bring our FMUs to. (stepFailed needs a model that discards and
/// fatal one that panics: the glue's own tests cover both on a test model.)
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reach {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
}

use Reach::*;

impl Reach {
    const ALL: [Reach; 5] = [
        Instantiated,
        InitializationMode,
        StepComplete,
        Terminated,
        Error,
    ];

    /// The standard's name, as the FMUs' messages use it.
    fn name(self) -> &'static str {
        match self {
            Instantiated => "instantiated",
            InitializationMode => "initializationMode",
            StepComplete => "stepComplete",
            Terminated => "terminated",
            Error => "error",
        }
    }
}

/// One instance driven through raw function pointers, with the master's logger.
struct Raw<'a> {
    fmu: &'a Fmu,
    c: Component,
    log: Box<InstanceLog>,
    _callbacks: Box<CallbackFunctions>,
    time: f64,
}

impl<'a> Raw<'a> {
    /// Instantiates `fmu` with the given resource URI; None if fmi2Instantiate refused, with
    /// the logged reason.
    fn with_resources(fmu: &'a Fmu, uri: Option<&str>) -> Result<Raw<'a>, String> {
        let log = InstanceLog::new("misuse");
        let callbacks = Box::new(log.callbacks());
        let name = c"misuse";
        let guid = CString::new(fmu.description.guid.as_str()).unwrap();
        let uri = uri.map(|u| CString::new(u).unwrap());
        let c = unsafe {
            (fmu.functions().instantiate)(
                name.as_ptr(),
                abi::CO_SIMULATION,
                guid.as_ptr(),
                uri.as_ref().map_or(null(), |u| u.as_ptr()),
                &*callbacks,
                abi::FALSE,
                abi::FALSE,
            )
        };
        if c.is_null() {
            return Err(log.take_last_error().unwrap_or_default());
        }
        Ok(Raw {
            fmu,
            c,
            log,
            _callbacks: callbacks,
            time: 0.0,
        })
    }

    fn new(fmu: &'a Fmu) -> Raw<'a> {
        Self::with_resources(fmu, Some(&fmu.resource_uri())).expect("instantiates")
    }

    fn f(&self) -> &'a Functions {
        self.fmu.functions()
    }

    /// The last error message, taken ("" if none was logged).
    fn error(&self) -> String {
        self.log.take_last_error().unwrap_or_default()
    }

    fn ok(&self, what: &str, s: Status) {
        assert_eq!(s, abi::OK, "{}: {what}: {}", self.fmu.name(), self.error());
    }

    /// fmi2SetupExperiment from 0 (to `stop`, if given) and fmi2EnterInitializationMode,
    /// both expected to succeed.
    fn enter_initialization(&self, stop: Option<f64>) {
        let f = self.f();
        unsafe {
            self.ok(
                "setup",
                (f.setup_experiment)(
                    self.c,
                    abi::FALSE,
                    0.0,
                    0.0,
                    stop.is_some() as abi::Boolean,
                    stop.unwrap_or(0.0),
                ),
            );
            self.ok("enter", (f.enter_initialization_mode)(self.c));
        }
    }

    /// fmi2ExitInitializationMode, where the FMUs read their data files.
    fn exit_initialization(&self) -> Status {
        unsafe { (self.f().exit_initialization_mode)(self.c) }
    }

    /// Sets the String at `vr`, expected to succeed.
    fn set_string(&self, vr: u32, value: &str) {
        let value = CString::new(value).unwrap();
        let s = unsafe { (self.f().set_string)(self.c, &vr, 1, &value.as_ptr()) };
        self.ok("set string", s);
    }

    /// Drives a fresh instance to `state` along the allowed path.
    fn drive_to(&mut self, state: Reach) {
        let f = self.f();
        let c = self.c;
        if state == Instantiated {
            return;
        }
        self.enter_initialization(None);
        if state == InitializationMode {
            return;
        }
        self.ok("exit", self.exit_initialization());
        unsafe {
            self.ok("step", (f.do_step)(c, 0.0, H, abi::TRUE));
            self.time = H;
            match state {
                Terminated => self.ok("terminate", (f.terminate)(c)),
                Error => {
                    let (vr, mut v) = (u32::MAX, 0.0);
                    assert_eq!((f.get_real)(c, &vr, 1, &mut v), abi::ERROR);
                    assert!(self.error().contains("unknown value reference"));
                }
                _ => {}
            }
        }
    }

    /// Steps `n` times from the current time.
    fn run(&mut self, n: usize) {
        for _ in 0..n {
            let s = unsafe { (self.f().do_step)(self.c, self.time, H, abi::TRUE) };
            self.ok("do_step", s);
            self.time += H;
        }
    }

    /// Every Real variable's value, as bits.
    fn reals(&self, vars: &[&ScalarVariable]) -> Vec<u64> {
        let vrs: Vec<u32> = vars.iter().map(|v| v.value_reference).collect();
        let mut out = vec![0.0; vrs.len()];
        let s = unsafe { (self.f().get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.ok("get_real", s);
        out.into_iter().map(f64::to_bits).collect()
    }
}

impl Drop for Raw<'_> {
    fn drop(&mut self) {
        unsafe { (self.f().free_instance)(self.c) }
    }
}

fn load(name: &str) -> Fmu {
    Fmu::load(&common::fmu_dir().join(format!("{name}.fmu"))).unwrap()
}

fn variables(fmu: &Fmu) -> &[ScalarVariable] {
    &fmu.description.model_variables.variables
}

fn of_kind(fmu: &Fmu, kind: ValueKind) -> Vec<&ScalarVariable> {
    variables(fmu)
        .iter()
        .filter(|v| v.value_kind().unwrap().access() == kind)
        .collect()
}

/// A state made by another instance of the same FMU, and its serialized bytes.
struct Fixture<'a> {
    donor: Raw<'a>,
    state: FmuState,
    bytes: Vec<u8>,
}

impl<'a> Fixture<'a> {
    fn new(fmu: &'a Fmu) -> Fixture<'a> {
        let mut donor = Raw::new(fmu);
        donor.drive_to(StepComplete);
        let f = donor.f();
        let mut state: FmuState = null_mut();
        let mut size = 0;
        unsafe {
            donor.ok("get state", (f.get_fmu_state)(donor.c, &mut state));
            donor.ok(
                "size",
                (f.serialized_fmu_state_size)(donor.c, state, &mut size),
            );
        }
        let mut bytes = vec![0u8; size];
        let s = unsafe { (f.serialize_fmu_state)(donor.c, state, bytes.as_mut_ptr().cast(), size) };
        donor.ok("serialize", s);
        Fixture {
            donor,
            state,
            bytes,
        }
    }

    /// Frees a state some call made, through the donor.
    fn free(&self, mut state: FmuState) {
        if !state.is_null() {
            let s = unsafe { (self.donor.f().free_fmu_state)(self.donor.c, &mut state) };
            self.donor.ok("free state", s);
        }
    }
}

impl Drop for Fixture<'_> {
    fn drop(&mut self) {
        self.free(self.state);
    }
}

/// How a call is made: with valid arguments (value-reference arrays empty), at time `t`.
type Make = fn(&Functions, Component, &Fixture, f64) -> Status;

/// What a function allowed in a state answers: fmi2OK; fmi2Error where the FMU does not
/// implement it (with its own reason); fmi2Discard where it asks for a status the FMU cannot
/// give (the standard's 2.1.3), the instance's state unchanged.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Answer {
    Ok,
    Unsupported,
    Unavailable,
}

impl From<bool> for Answer {
    fn from(implemented: bool) -> Answer {
        if implemented {
            Answer::Ok
        } else {
            Answer::Unsupported
        }
    }
}

/// One FMI function: its name, the states the standard allows it in, what it answers there,
/// and how to call it.
struct Call {
    name: &'static str,
    allowed: &'static [Reach],
    answer: Answer,
    make: Make,
}

const ANY: &[Reach] = &Reach::ALL;
const READ: &[Reach] = &[InitializationMode, StepComplete, Terminated, Error];
const WRITE: &[Reach] = &[Instantiated, InitializationMode, StepComplete];
const STATUS: &[Reach] = &[StepComplete, Terminated];

macro_rules! call {
    ($name:literal, $allowed:expr, $implemented:expr, |$f:ident, $c:ident, $x:ident, $t:ident| $body:expr) => {
        Call {
            name: $name,
            allowed: $allowed,
            answer: Answer::from($implemented),
            make: |$f, $c, $x, $t| {
                let _ = (&$x, $t);
                unsafe { $body }
            },
        }
    };
}

/// Every FMI 2.0 function that takes an instance.
fn calls() -> Vec<Call> {
    vec![
        call!("fmi2SetDebugLogging", ANY, true, |f, c, x, t| (f
            .set_debug_logging)(
            c,
            abi::TRUE,
            0,
            null()
        )),
        call!(
            "fmi2SetupExperiment",
            &[Instantiated],
            true,
            |f, c, x, t| (f.setup_experiment)(c, abi::FALSE, 0.0, 0.0, abi::FALSE, 0.0)
        ),
        call!(
            "fmi2EnterInitializationMode",
            &[Instantiated],
            true,
            |f, c, x, t| (f.enter_initialization_mode)(c)
        ),
        call!(
            "fmi2ExitInitializationMode",
            &[InitializationMode],
            true,
            |f, c, x, t| (f.exit_initialization_mode)(c)
        ),
        call!("fmi2Terminate", &[StepComplete], true, |f, c, x, t| (f
            .terminate)(
            c
        )),
        call!("fmi2Reset", ANY, true, |f, c, x, t| (f.reset)(c)),
        call!("fmi2GetReal", READ, true, |f, c, x, t| (f.get_real)(
            c,
            null(),
            0,
            null_mut()
        )),
        call!("fmi2GetInteger", READ, true, |f, c, x, t| (f.get_integer)(
            c,
            null(),
            0,
            null_mut()
        )),
        call!("fmi2GetBoolean", READ, true, |f, c, x, t| (f.get_boolean)(
            c,
            null(),
            0,
            null_mut()
        )),
        call!("fmi2GetString", READ, true, |f, c, x, t| (f.get_string)(
            c,
            null(),
            0,
            null_mut()
        )),
        call!("fmi2SetReal", WRITE, true, |f, c, x, t| (f.set_real)(
            c,
            null(),
            0,
            null()
        )),
        call!("fmi2SetInteger", WRITE, true, |f, c, x, t| (f.set_integer)(
            c,
            null(),
            0,
            null()
        )),
        call!("fmi2SetBoolean", WRITE, true, |f, c, x, t| (f.set_boolean)(
            c,
            null(),
            0,
            null()
        )),
        call!("fmi2SetString", WRITE, true, |f, c, x, t| (f.set_string)(
            c,
            null(),
            0,
            null()
        )),
        call!("fmi2GetFMUstate", ANY, true, |f, c, x, t| {
            let mut s: FmuState = null_mut();
            let status = (f.get_fmu_state)(c, &mut s);
            x.free(s);
            status
        }),
        call!(
            "fmi2SetFMUstate",
            ANY,
            true,
            |f, c, x, t| (f.set_fmu_state)(c, x.state)
        ),
        call!("fmi2FreeFMUstate", ANY, true, |f, c, x, t| {
            let mut s: FmuState = null_mut();
            x.donor
                .ok("get state", (x.donor.f().get_fmu_state)(x.donor.c, &mut s));
            let status = (f.free_fmu_state)(c, &mut s);
            x.free(s);
            status
        }),
        call!("fmi2SerializedFMUstateSize", ANY, true, |f, c, x, t| {
            let mut size = 0;
            (f.serialized_fmu_state_size)(c, x.state, &mut size)
        }),
        call!("fmi2SerializeFMUstate", ANY, true, |f, c, x, t| {
            let mut buf = vec![0u8; x.bytes.len()];
            (f.serialize_fmu_state)(c, x.state, buf.as_mut_ptr().cast(), buf.len())
        }),
        call!("fmi2DeSerializeFMUstate", ANY, true, |f, c, x, t| {
            let mut s: FmuState = null_mut();
            let status =
                (f.deserialize_fmu_state)(c, x.bytes.as_ptr().cast(), x.bytes.len(), &mut s);
            x.free(s);
            status
        }),
        call!("fmi2GetDirectionalDerivative", READ, false, |f, c, x, t| {
            (f.get_directional_derivative)(c, null(), 0, null(), 0, null(), null_mut())
        }),
        call!("fmi2SetRealInputDerivatives", WRITE, false, |f, c, x, t| {
            (f.set_real_input_derivatives)(c, null(), 0, null(), null())
        }),
        call!(
            "fmi2GetRealOutputDerivatives",
            &[StepComplete, Terminated, Error],
            false,
            |f, c, x, t| (f.get_real_output_derivatives)(c, null(), 0, null(), null_mut())
        ),
        call!("fmi2DoStep", &[StepComplete], true, |f, c, x, t| (f
            .do_step)(
            c,
            t,
            H,
            abi::TRUE
        )),
        call!("fmi2CancelStep", &[], false, |f, c, x, t| (f.cancel_step)(
            c
        )),
        call!(
            "fmi2GetStatus",
            STATUS,
            Answer::Unavailable,
            |f, c, x, t| {
                let mut s = 0;
                (f.get_status)(c, abi::DO_STEP_STATUS, &mut s)
            }
        ),
        call!("fmi2GetRealStatus", STATUS, true, |f, c, x, t| {
            let mut v = f64::NAN;
            (f.get_real_status)(c, abi::LAST_SUCCESSFUL_TIME, &mut v)
        }),
        call!(
            "fmi2GetIntegerStatus",
            STATUS,
            Answer::Unavailable,
            |f, c, x, t| {
                let mut v = 0;
                (f.get_integer_status)(c, abi::DO_STEP_STATUS, &mut v)
            }
        ),
        call!("fmi2GetBooleanStatus", STATUS, true, |f, c, x, t| {
            let mut v = abi::TRUE;
            (f.get_boolean_status)(c, abi::TERMINATED, &mut v)
        }),
        call!(
            "fmi2GetStringStatus",
            STATUS,
            Answer::Unavailable,
            |f, c, x, t| {
                let mut v = null();
                (f.get_string_status)(c, abi::PENDING_STATUS, &mut v)
            }
        ),
    ]
}

/// Calls every function in every reachable state on a fresh instance of every FMU: allowed
/// and implemented calls succeed; forbidden ones fail naming the function and the state;
/// allowed but unimplemented ones fail with their own reason.
#[test]
fn every_function_in_every_state() {
    let calls = calls();
    assert_eq!(
        calls.len() + 4,
        abi::FUNCTION_NAMES.len(),
        "one row per function with an instance"
    );
    let mut refused = 0;
    for name in &crate::common::units() {
        let fmu = load(name);
        let fixture = Fixture::new(&fmu);
        for state in Reach::ALL {
            for call in &calls {
                let mut raw = Raw::new(&fmu);
                raw.drive_to(state);
                let status = (call.make)(raw.f(), raw.c, &fixture, raw.time);
                let why = raw.error();
                let case = format!("{name}: {} in state {}", call.name, state.name());
                if !call.allowed.contains(&state) {
                    refused += 1;
                    assert_eq!(status, abi::ERROR, "{case} was accepted");
                    let expected =
                        format!("{} is not allowed in state {}", call.name, state.name());
                    assert!(why.contains(&expected), "{case}: logged \"{why}\"");
                } else {
                    match call.answer {
                        Answer::Ok => assert_eq!(status, abi::OK, "{case}: {why}"),
                        Answer::Unsupported => assert_eq!(status, abi::ERROR, "{case}"),
                        Answer::Unavailable => {
                            assert_eq!(status, abi::DISCARD, "{case}");
                            let mut last = f64::NAN;
                            let after = unsafe {
                                (raw.f().get_real_status)(
                                    raw.c,
                                    abi::LAST_SUCCESSFUL_TIME,
                                    &mut last,
                                )
                            };
                            raw.ok("still usable after the status it could not give", after);
                        }
                    }
                    if call.answer != Answer::Ok {
                        assert!(
                            !why.is_empty() && !why.contains("is not allowed"),
                            "{case}: \"{why}\""
                        );
                    }
                }
            }
        }
    }
    // 5 reachable states × 30 functions, minus the 93 allowed cells, per FMU.
    assert_eq!(
        refused,
        crate::common::units().len() * 57,
        "forbidden cases tried"
    );
}

/// A NULL instance is refused by every function, and freeing it is a no-op.
#[test]
fn a_null_instance_is_refused_everywhere() {
    for name in &crate::common::units() {
        let fmu = load(name);
        let fixture = Fixture::new(&fmu);
        for call in calls() {
            let status = (call.make)(fmu.functions(), null_mut(), &fixture, 0.0);
            assert_eq!(
                status,
                abi::ERROR,
                "{name}: {} with a NULL instance",
                call.name
            );
        }
        unsafe { (fmu.functions().free_instance)(null_mut()) };
    }
}

/// NULL arrays with a length, impossible lengths, and NULL out-pointers are refused with the
/// argument named; an empty request succeeds.
#[test]
fn null_arrays_and_impossible_lengths() {
    for name in &crate::common::units() {
        let fmu = load(name);
        let output = of_kind(&fmu, ValueKind::Real)
            .into_iter()
            .find(|v| v.causality == Causality::Output)
            .unwrap()
            .value_reference;
        let check_in = |state: Reach, what: &str, call: &dyn Fn(&Raw) -> Status, needle: &str| {
            let mut raw = Raw::new(&fmu);
            raw.drive_to(state);
            assert_eq!(call(&raw), abi::ERROR, "{name}: {what} accepted");
            let why = raw.error();
            assert!(why.contains(needle), "{name}: {what}: logged \"{why}\"");
        };
        let check = |what: &str, call: &dyn Fn(&Raw) -> Status, needle: &str| {
            check_in(StepComplete, what, call, needle)
        };
        let v = [0.0f64; 4];
        let vr = [output; 4];
        unsafe {
            check(
                "NULL vr",
                &|r| (r.f().get_real)(r.c, null(), 1, v.as_ptr().cast_mut()),
                "vr is NULL",
            );
            check(
                "NULL value",
                &|r| (r.f().get_real)(r.c, vr.as_ptr(), 1, null_mut()),
                "value is NULL",
            );
            check(
                "NULL set value",
                &|r| (r.f().set_real)(r.c, vr.as_ptr(), 1, null()),
                "value is NULL",
            );
            check(
                "nvr = SIZE_MAX",
                &|r| (r.f().get_real)(r.c, vr.as_ptr(), usize::MAX, v.as_ptr().cast_mut()),
                "cannot be an array",
            );
            check(
                "nvr = SIZE_MAX/4",
                &|r| (r.f().get_integer)(r.c, vr.as_ptr(), usize::MAX / 4, null_mut()),
                "cannot be an array",
            );
            check(
                "huge nvr, NULL",
                &|r| (r.f().set_boolean)(r.c, null(), 1 << 40, null()),
                "vr is NULL",
            );
            check_in(
                Instantiated,
                "NULL string",
                &|r| {
                    let s = of_kind(&fmu, ValueKind::String);
                    match s.first() {
                        Some(p) => (r.f().set_string)(r.c, &p.value_reference, 1, &null()),
                        None => (r.f().set_string)(r.c, &u32::MAX, 1, &c"x".as_ptr()),
                    }
                },
                if of_kind(&fmu, ValueKind::String).is_empty() {
                    "unknown value reference"
                } else {
                    "NULL"
                },
            );
            check(
                "NULL categories",
                &|r| (r.f().set_debug_logging)(r.c, abi::TRUE, 2, null()),
                "categories is NULL",
            );
            check(
                "unknown category",
                &|r| (r.f().set_debug_logging)(r.c, abi::TRUE, 1, &c"noSuchCategory".as_ptr()),
                "noSuchCategory",
            );
            check(
                "NULL FMU state out",
                &|r| (r.f().get_fmu_state)(r.c, null_mut()),
                "FMUstate is NULL",
            );
            check(
                "NULL FMU state in",
                &|r| (r.f().set_fmu_state)(r.c, null_mut()),
                "FMUstate is NULL",
            );
            check(
                "NULL size",
                &|r| {
                    let mut s = null_mut();
                    (r.f().get_fmu_state)(r.c, &mut s);
                    let status = (r.f().serialized_fmu_state_size)(r.c, s, null_mut());
                    (r.f().free_fmu_state)(r.c, &mut s);
                    status
                },
                "NULL",
            );
            check(
                "small buffer",
                &|r| {
                    let mut s = null_mut();
                    (r.f().get_fmu_state)(r.c, &mut s);
                    let mut buf = [0u8; 8];
                    let status =
                        (r.f().serialize_fmu_state)(r.c, s, buf.as_mut_ptr().cast(), buf.len());
                    (r.f().free_fmu_state)(r.c, &mut s);
                    status
                },
                "smaller than the state",
            );
            check(
                "garbage state bytes",
                &|r| {
                    let mut s = null_mut();
                    (r.f().deserialize_fmu_state)(r.c, c"garbage".as_ptr().cast(), 7, &mut s)
                },
                "not a serialized state",
            );
            check(
                "status value NULL",
                &|r| (r.f().get_real_status)(r.c, abi::LAST_SUCCESSFUL_TIME, null_mut()),
                "value is NULL",
            );
            // An empty request is valid and touches nothing.
            let raw = Raw::new(&fmu);
            raw.ok("nvr 0 set", (raw.f().set_real)(raw.c, null(), 0, null()));
        }
    }
}

/// A truncated serialized state is refused, not misread.
#[test]
fn a_truncated_serialized_state_is_refused() {
    for name in &crate::common::units() {
        let fmu = load(name);
        let fixture = Fixture::new(&fmu);
        for cut in [fixture.bytes.len() / 2, fixture.bytes.len() - 1] {
            let raw = Raw::new(&fmu);
            let mut s: FmuState = null_mut();
            let status = unsafe {
                (raw.f().deserialize_fmu_state)(raw.c, fixture.bytes.as_ptr().cast(), cut, &mut s)
            };
            assert_eq!(
                status,
                abi::ERROR,
                "{name}: {cut} of {} bytes accepted",
                fixture.bytes.len()
            );
            assert!(raw.error().contains("corrupt serialized state"));
            assert!(s.is_null());
        }
    }
}

/// Unknown value references and ones of another type are refused with the reference named.
#[test]
fn unknown_and_wrong_type_value_references() {
    for name in &crate::common::units() {
        let fmu = load(name);
        let last = variables(&fmu)
            .iter()
            .map(|v| v.value_reference)
            .max()
            .unwrap();
        let real = of_kind(&fmu, ValueKind::Real)[0].value_reference;
        for vr in [last + 1, u32::MAX] {
            let mut raw = Raw::new(&fmu);
            raw.drive_to(StepComplete);
            let mut v = 0.0;
            assert_eq!(
                unsafe { (raw.f().get_real)(raw.c, &vr, 1, &mut v) },
                abi::ERROR
            );
            assert!(raw
                .error()
                .contains(&format!("unknown value reference {vr}")));
        }
        let mut raw = Raw::new(&fmu);
        raw.drive_to(StepComplete);
        let mut i = 0;
        assert_eq!(
            unsafe { (raw.f().get_integer)(raw.c, &real, 1, &mut i) },
            abi::ERROR
        );
        let why = raw.error();
        assert!(
            why.contains(&format!("value reference {real}")) && why.contains("is a Real, not a"),
            "{why}"
        );
    }
}

/// Whether the standard lets an importer set `v` in `state`.
fn settable(v: &ScalarVariable, state: Reach) -> bool {
    match (v.causality, v.variability) {
        (_, Variability::Constant) => false,
        (Causality::Input, _) => matches!(state, Instantiated | InitializationMode | StepComplete),
        (Causality::Parameter, Variability::Fixed) => {
            matches!(state, Instantiated | InitializationMode)
        }
        (Causality::Parameter, Variability::Tunable) => {
            matches!(state, Instantiated | InitializationMode | StepComplete)
        }
        _ => false,
    }
}

/// Sets `v` to `x` (converted to its type) in `raw`.
fn set(raw: &Raw, v: &ScalarVariable, x: f64) -> Status {
    let vr = v.value_reference;
    unsafe {
        match v.value_kind().unwrap().access() {
            ValueKind::Real => (raw.f().set_real)(raw.c, &vr, 1, &x),
            ValueKind::Boolean => (raw.f().set_boolean)(raw.c, &vr, 1, &(x as i32)),
            ValueKind::String => (raw.f().set_string)(raw.c, &vr, 1, &c"x".as_ptr()),
            _ => (raw.f().set_integer)(raw.c, &vr, 1, &(x as i32)),
        }
    }
}

/// The value an importer would legally write: the start value, else something in range.
fn legal(v: &ScalarVariable) -> f64 {
    v.real
        .as_ref()
        .and_then(|r| r.start.or(r.min).or(r.max))
        .or_else(|| v.integer.as_ref().and_then(|i| i.start.map(f64::from)))
        .or_else(|| v.enumeration.as_ref().and_then(|e| e.start.map(f64::from)))
        .unwrap_or(0.0)
}

/// Every variable, written in every state: accepted exactly where its causality and
/// variability allow (outputs never; fixed parameters only before initialization ends),
/// refused elsewhere with the variable and the state named.
#[test]
fn every_variable_written_in_every_state() {
    let (mut accepted, mut refused) = (0, 0);
    for name in &crate::common::units() {
        let fmu = load(name);
        for v in variables(&fmu) {
            for state in [Instantiated, InitializationMode, StepComplete] {
                let mut raw = Raw::new(&fmu);
                raw.drive_to(state);
                let status = set(&raw, v, legal(v));
                let why = raw.error();
                let case = format!(
                    "{name}: set {} ({:?}, {:?}) in {}",
                    v.name,
                    v.causality,
                    v.variability,
                    state.name()
                );
                if settable(v, state) {
                    accepted += 1;
                    assert_eq!(status, abi::OK, "{case}: {why}");
                } else {
                    refused += 1;
                    assert_eq!(status, abi::ERROR, "{case} accepted");
                    assert!(
                        why.contains(&format!("\"{}\"", v.name)) && why.contains(state.name()),
                        "{case}: \"{why}\""
                    );
                }
            }
        }
    }
    assert!(
        accepted > 200 && refused > 200,
        "{accepted} accepted, {refused} refused"
    );
}

/// NaN and ±inf are refused for every settable Real, and values outside a declared [min, max].
#[test]
fn non_finite_and_out_of_range_values() {
    let mut cases = 0;
    for name in &crate::common::units() {
        let fmu = load(name);
        for v in of_kind(&fmu, ValueKind::Real) {
            if !settable(v, Instantiated) {
                continue;
            }
            let r = v.real.as_ref().unwrap();
            let beyond = [
                r.min.map(|m| m - 1.0 - m.abs()),
                r.max.map(|m| m + 1.0 + m.abs()),
            ];
            let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
                .into_iter()
                .map(|x| (x, "is not a finite number"))
                .chain(beyond.into_iter().flatten().map(|x| (x, "is outside")));
            for (x, needle) in bad {
                cases += 1;
                let raw = Raw::new(&fmu);
                assert_eq!(
                    set(&raw, v, x),
                    abi::ERROR,
                    "{name}: {} = {x} accepted",
                    v.name
                );
                let why = raw.error();
                assert!(
                    why.contains(needle) && why.contains(&v.name),
                    "{name}: {} = {x}: \"{why}\"",
                    v.name
                );
            }
        }
    }
    assert!(cases > 150, "{cases} cases");
}

/// Zero, negative and non-finite steps, a wrong communication point, and a step past the
/// stop time are refused.
#[test]
fn bad_steps() {
    for name in &crate::common::units() {
        let fmu = load(name);
        for (t, h, needle) in [
            (H, 0.0, "communicationStepSize 0"),
            (H, -H, "must be a positive number"),
            (H, f64::NAN, "must be a positive number"),
            (H, f64::INFINITY, "must be a positive number"),
            (H, f64::NEG_INFINITY, "must be a positive number"),
            (H + 1.0, H, "is not the FMU's current time"),
            (0.0, H, "is not the FMU's current time"),
            (f64::NAN, H, "is not the FMU's current time"),
        ] {
            let mut raw = Raw::new(&fmu);
            raw.drive_to(StepComplete);
            assert_eq!(
                unsafe { (raw.f().do_step)(raw.c, t, h, abi::TRUE) },
                abi::ERROR,
                "{name}: step ({t}, {h})"
            );
            let why = raw.error();
            assert!(why.contains(needle), "{name}: step ({t}, {h}): \"{why}\"");
        }
        // A step of 30 years: refused by the FMUs that sub-step at a fixed size, taken at once
        // by the others.
        let mut raw = Raw::new(&fmu);
        raw.drive_to(StepComplete);
        let status = unsafe { (raw.f().do_step)(raw.c, H, 1e9, abi::TRUE) };
        if ["engine", "driveline", "vehicle"].contains(&name.as_str()) {
            assert_eq!(status, abi::DISCARD, "{name}: a 1e9 s step");
            assert!(raw
                .error()
                .contains("longer than this FMU's limit of 600 s"));
        } else {
            raw.ok("a 1e9 s step", status);
        }
        let raw = Raw::new(&fmu);
        raw.enter_initialization(Some(2.0 * H));
        raw.ok("exit", raw.exit_initialization());
        unsafe {
            let f = raw.f();
            raw.ok("step 1", (f.do_step)(raw.c, 0.0, H, abi::TRUE));
            raw.ok("step 2", (f.do_step)(raw.c, H, H, abi::TRUE));
            assert_eq!((f.do_step)(raw.c, 2.0 * H, H, abi::TRUE), abi::ERROR);
            assert!(raw.error().contains("goes past stopTime"));
        }
        let raw = Raw::new(&fmu);
        for (start, stop, needle) in [
            (f64::NAN, 1.0, "startTime NaN is not finite"),
            (1.0, 0.5, "is before startTime"),
            (0.0, f64::NAN, "is before startTime"),
        ] {
            let s = unsafe {
                (raw.f().setup_experiment)(raw.c, abi::FALSE, 0.0, start, abi::TRUE, stop)
            };
            assert_eq!(s, abi::ERROR);
            assert!(
                raw.error().contains(needle),
                "{name}: setup {start}..{stop}"
            );
            raw.ok("reset", unsafe { (raw.f().reset)(raw.c) });
        }
    }
}

/// After an error, fmi2Reset brings the instance back: the same run then gives bit-identical
/// outputs to a fresh instance's.
#[test]
fn reset_after_an_error_reproduces_a_fresh_run() {
    for name in &crate::common::units() {
        let fmu = load(name);
        let reals = of_kind(&fmu, ValueKind::Real);
        let mut fresh = Raw::new(&fmu);
        fresh.drive_to(StepComplete);
        fresh.run(200);
        let expected = fresh.reals(&reals);

        let mut raw = Raw::new(&fmu);
        raw.drive_to(StepComplete);
        raw.run(50);
        let nan = f64::NAN;
        let input = of_kind(&fmu, ValueKind::Real)
            .into_iter()
            .find(|v| v.causality == Causality::Input)
            .map_or(u32::MAX, |v| v.value_reference);
        assert_eq!(
            unsafe { (raw.f().set_real)(raw.c, &input, 1, &nan) },
            abi::ERROR
        );
        raw.error();
        assert_eq!(
            unsafe { (raw.f().do_step)(raw.c, raw.time, H, abi::TRUE) },
            abi::ERROR
        );
        assert!(raw
            .error()
            .contains("fmi2DoStep is not allowed in state error"));
        raw.ok("reset", unsafe { (raw.f().reset)(raw.c) });
        raw.time = 0.0;
        raw.drive_to(StepComplete);
        raw.run(200);
        assert_eq!(
            raw.reals(&reals),
            expected,
            "{name}: the run after reset differs"
        );
    }
}

/// fmuResourceLocation: NULL, not a URI, not a file: URI, a folder that does not exist, a file
/// instead of a folder, and no callbacks at all; each refused at fmi2Instantiate with the
/// reason logged (the last without a logger to log to).
#[test]
fn bad_resource_locations() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("plain.txt");
    std::fs::write(&file, "x").unwrap();
    let file_uri = url::Url::from_file_path(&file).unwrap().to_string();
    for name in &crate::common::units() {
        let fmu = load(name);
        for (uri, needle) in [
            (None, "fmuResourceLocation is NULL"),
            (Some(""), "is not a URI"),
            (Some("resources"), "is not a URI"),
            (Some("http://example.org/resources/"), "only file: URIs"),
            (Some("file:///no/such/folder/"), "does not exist"),
            (Some(file_uri.as_str()), "does not exist"),
        ] {
            match Raw::with_resources(&fmu, uri) {
                Ok(_) => panic!("{name}: resource location {uri:?} accepted"),
                Err(why) => assert!(why.contains(needle), "{name}: {uri:?}: \"{why}\""),
            }
        }
        let guid = CString::new(fmu.description.guid.as_str()).unwrap();
        let uri = CString::new(fmu.resource_uri()).unwrap();
        let c = unsafe {
            (fmu.functions().instantiate)(
                c"x".as_ptr(),
                abi::CO_SIMULATION,
                guid.as_ptr(),
                uri.as_ptr(),
                null(),
                abi::FALSE,
                abi::FALSE,
            )
        };
        assert!(c.is_null(), "{name}: instantiated without callbacks");
    }
}

/// The unpacked resources folder of `fmu`.
fn resources(fmu: &Fmu) -> std::path::PathBuf {
    url::Url::parse(&fmu.resource_uri())
        .unwrap()
        .to_file_path()
        .unwrap()
}

/// The data files each FMU reads: its table parameters (String parameters naming a CSV in
/// resources/) and the file each names by default.
fn tables(fmu: &Fmu) -> Vec<(&ScalarVariable, String)> {
    of_kind(fmu, ValueKind::String)
        .into_iter()
        .filter_map(|v| {
            let start = v.string.as_ref()?.start.clone()?;
            start.ends_with(".csv").then_some((v, start))
        })
        .collect()
}

/// Bad versions of a good CSV (comment lines, a header, rows): each must be refused.
fn corruptions(good: &str) -> Vec<(&'static str, Vec<u8>)> {
    let lines: Vec<&str> = good.lines().collect();
    let h = lines.iter().position(|l| !l.starts_with('#')).unwrap();
    let row = h + 2;
    let with = |at: usize, text: String| {
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        l[at] = text;
        l.join("\n").into_bytes()
    };
    let fields: Vec<&str> = lines[row].split(',').collect();
    let replaced = |x: &str| {
        let mut f = fields.clone();
        f[1] = x;
        with(row, f.join(","))
    };
    vec![
        ("empty", Vec::new()),
        ("header only", lines[..=h].join("\n").into_bytes()),
        ("text in a number", replaced("abc")),
        ("NaN", replaced("NaN")),
        ("inf", replaced("inf")),
        (
            "a missing field",
            with(row, fields[..fields.len() - 1].join(",")),
        ),
        ("an extra field", with(row, format!("{},7", lines[row]))),
        (
            "unknown columns",
            with(h, lines[h].replace(|c: char| c.is_alphabetic(), "q")),
        ),
        ("binary", (0..=255u8).cycle().take(3000).collect()),
        (
            "invalid UTF-8",
            [lines[..=h].join("\n").as_bytes(), b"\n\xff\xfe,1,2\n"].concat(),
        ),
    ]
}

/// Every table parameter of every FMU pointed at a corrupted copy of its file: initialization
/// fails naming the file; after fmi2Reset the good table works again.
#[test]
fn replacement_tables_with_bad_rows() {
    let dir = tempfile::tempdir().unwrap();
    let mut cases = 0;
    for name in &crate::common::units() {
        let fmu = load(name);
        let resources = resources(&fmu);
        for (v, default) in tables(&fmu) {
            let good = std::fs::read_to_string(resources.join(&default)).unwrap();
            for (what, bytes) in corruptions(&good) {
                cases += 1;
                let path = dir.path().join(format!("{name}-{}.csv", cases));
                std::fs::write(&path, bytes).unwrap();
                let mut raw = Raw::new(&fmu);
                raw.set_string(v.value_reference, path.to_str().unwrap());
                raw.enter_initialization(None);
                let status = raw.exit_initialization();
                let why = raw.error();
                assert_eq!(
                    status,
                    abi::ERROR,
                    "{name}: {} with {what} accepted",
                    v.name
                );
                let file = path.file_name().unwrap().to_str().unwrap();
                assert!(
                    why.contains(file),
                    "{name}: {} with {what}: \"{why}\"",
                    v.name
                );
                raw.ok("reset", unsafe { (raw.f().reset)(raw.c) });
                raw.drive_to(StepComplete);
                raw.run(10);
            }
        }
    }
    // Seven tables of the plant FMUs' and the controller's cycle, the controller's six copies of
    // the plant's tables, the Li-ion pack's two; ten corruptions each.
    assert_eq!(cases, 10 * 15, "tables × corruptions tried");
}

/// A resource file corrupted inside the FMU's own folder fails the same way.
#[test]
fn a_corrupt_resource_file() {
    for name in &crate::common::units() {
        let fmu = load(name);
        let Some((_, default)) = tables(&fmu).into_iter().next() else {
            continue;
        };
        let original = resources(&fmu);
        let copy = tempfile::tempdir().unwrap();
        for entry in std::fs::read_dir(&original).unwrap() {
            let p = entry.unwrap().path();
            std::fs::copy(&p, copy.path().join(p.file_name().unwrap())).unwrap();
        }
        std::fs::write(copy.path().join(&default), b"\x00\x01garbage\n").unwrap();
        let uri = url::Url::from_directory_path(copy.path())
            .unwrap()
            .to_string();
        match Raw::with_resources(&fmu, Some(&uri)) {
            Err(why) => assert!(why.contains(&default), "{name}: \"{why}\""),
            Ok(raw) => {
                raw.enter_initialization(None);
                let status = raw.exit_initialization();
                assert_eq!(status, abi::ERROR, "{name}: corrupt {default} accepted");
                let why = raw.error();
                assert!(why.contains(&default), "{name}: \"{why}\"");
            }
        };
    }
}

/// The controller's own data: a cycle CSV and a DP policy file, both corrupted.
#[test]
fn bad_cycle_and_policy_files() {
    /// The DP-policy strategy, under which the policy file is read.
    const DP_POLICY: i32 = 3;
    let fmu = load("controller");
    let dir = tempfile::tempdir().unwrap();
    let var = |n: &str| {
        variables(&fmu)
            .iter()
            .find(|v| v.name == n)
            .unwrap()
            .value_reference
    };
    let cycles: &[(&str, &[u8])] = &[
        ("empty", b""),
        ("header only", b"time_s,speed_m_s\n"),
        ("text", b"time_s,speed_m_s\n0,0\n1,abc\n"),
        ("NaN speed", b"time_s,speed_m_s\n0,0\n1,NaN\n"),
        ("time going back", b"time_s,speed_m_s\n0,0\n2,1\n1,1\n"),
        ("negative speed", b"time_s,speed_m_s\n0,0\n1,-3\n"),
        ("no speed column", b"time_s,velocity\n0,0\n1,1\n"),
        ("binary", b"\x00\xff\x13\x37"),
    ];
    let policies: &[(&str, &[u8])] = &[
        ("empty", b""),
        ("garbage", b"not a policy"),
        ("a bad body", b"hevesim-dp-policy-2\x00\x01\x02\x03"),
    ];
    let cases = cycles.iter().map(|c| (c, var("cycle"), None)).chain(
        policies
            .iter()
            .map(|c| (c, var("dp_policy_file"), Some(DP_POLICY))),
    );
    for (i, (&(what, bytes), vr, strategy)) in cases.enumerate() {
        let path = dir.path().join(format!("bad{i}.csv"));
        std::fs::write(&path, bytes).unwrap();
        let raw = Raw::new(&fmu);
        if let Some(s) = strategy {
            let set = unsafe { (raw.f().set_integer)(raw.c, &var("strategy"), 1, &s) };
            raw.ok("strategy", set);
        }
        raw.set_string(vr, path.to_str().unwrap());
        raw.enter_initialization(None);
        assert_eq!(raw.exit_initialization(), abi::ERROR, "{what} accepted");
        let why = raw.error();
        assert!(why.contains(&format!("bad{i}.csv")), "{what}: \"{why}\"");
    }
}

/// Serialized states with one to four bytes overwritten, restored and stepped: refused at
/// fmi2DeSerializeFMUstate, or restored and then stepping answers OK, Discard or Error (the
/// state may hold nonsense) — never a panic, a crash or a hang. 300 per FMU, from a fixed seed.
#[test]
fn corrupted_serialized_states_never_crash_or_hang() {
    let (done, finished) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut tally = [0usize; 2];
        for name in &crate::common::units() {
            let fmu = load(name);
            let fixture = Fixture::new(&fmu);
            let mut seed = 12345u64;
            for case in 0..300 {
                let mut bytes = fixture.bytes.clone();
                for _ in 0..1 + case % 4 {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let at = (seed >> 33) as usize % bytes.len();
                    bytes[at] = (seed >> 13) as u8;
                }
                let raw = Raw::new(&fmu);
                let f = raw.f();
                let mut s: FmuState = null_mut();
                let read = unsafe {
                    (f.deserialize_fmu_state)(raw.c, bytes.as_ptr().cast(), bytes.len(), &mut s)
                };
                if read != abi::OK {
                    assert_eq!(read, abi::ERROR, "{name} case {case}");
                    tally[0] += 1;
                    continue;
                }
                assert_eq!(unsafe { (f.set_fmu_state)(raw.c, s) }, abi::OK);
                fixture.free(s);
                let step = unsafe { (f.do_step)(raw.c, H, H, abi::TRUE) };
                assert!(
                    [abi::OK, abi::DISCARD, abi::ERROR].contains(&step),
                    "{name} case {case}: step returned {step}: {}",
                    raw.error()
                );
                tally[1] += 1;
            }
        }
        done.send(tally).unwrap();
    });
    let [refused, stepped] = match finished.recv_timeout(std::time::Duration::from_secs(120)) {
        Ok(tally) => tally,
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => panic!("a corrupted state hung the FMU"),
        Err(_) => panic!("a case failed (see the panic above)"),
    };
    assert_eq!(refused + stepped, crate::common::units().len() * 300);
    assert!(
        refused > 50 && stepped > 50,
        "{refused} refused, {stepped} stepped"
    );
}

/// Serialized states with a number spoiled at every byte offset of the model's part (NaN,
/// ±inf, huge, negative, zero): each is refused by fmi2DeSerializeFMUstate, or restored and
/// stepped; no call ever panics (fmi2Fatal), whatever the state's parameters, limits and
/// integrals now hold (issue 27: clamps whose bounds come from the state).
#[test]
fn spoiled_serialized_states_never_panic() {
    let spoilers: [f64; 5] = [f64::NAN, f64::NEG_INFINITY, 1e300, -1.0, 0.0];
    let mut restored = 0;
    for name in &crate::common::units() {
        let fmu = load(name);
        let fixture = Fixture::new(&fmu);
        let body = STATE_HEADER + fmu.description.guid.len();
        let mut raw = Raw::new(&fmu);
        raw.drive_to(StepComplete);
        for at in body..fixture.bytes.len() {
            for value in spoilers {
                let mut bytes = fixture.bytes.clone();
                let value = value.to_le_bytes();
                let end = (at + 8).min(bytes.len());
                bytes[at..end].copy_from_slice(&value[..end - at]);
                let f = raw.f();
                let mut s: FmuState = null_mut();
                let status = unsafe {
                    (f.deserialize_fmu_state)(raw.c, bytes.as_ptr().cast(), bytes.len(), &mut s)
                };
                assert_ne!(
                    status,
                    abi::FATAL,
                    "{name}: deserializing with {value:?} at {at}"
                );
                if status != abi::OK {
                    raw.error();
                    continue;
                }
                let set = unsafe { (f.set_fmu_state)(raw.c, s) };
                assert_ne!(set, abi::FATAL, "{name}: setting with {value:?} at {at}");
                restored += 1;
                for k in 0..5 {
                    let step = unsafe { (f.do_step)(raw.c, H * (1 + k) as f64, H, abi::TRUE) };
                    let why = raw.error();
                    assert_ne!(
                        step,
                        abi::FATAL,
                        "{name}: {value:?} at {at}, step {k}: {why}"
                    );
                    if step != abi::OK {
                        break;
                    }
                }
                // The next case's fmi2SetFMUstate brings a failed instance back (the FMU-state
                // calls work in the error state), so no reset is needed between cases.
                fixture.free(s);
            }
        }
    }
    assert!(
        restored > 1000,
        "only {restored} spoiled states were accepted: the test would prove little"
    );
}

/// Bytes before the serialized model: the state tag (see fmi-export's fmi2/fmu_state.rs).
const STATE_HEADER: usize = b"hevesim-fmu-state-2\0".len();

/// A step that fails leaves the model as it was before it (issue 27): the engine, whose speed
/// leaves the finite numbers under an absurd load, reports the speed it had before the step.
#[test]
fn a_failed_step_leaves_the_engine_as_it_was() {
    let fmu = load("engine");
    let raw = Raw::new(&fmu);
    let vr = |name: &str| {
        variables(&fmu)
            .iter()
            .find(|v| v.name == name)
            .unwrap()
            .value_reference
    };
    // The lightest engine the declaration allows, so that a huge load overflows its speed.
    raw.enter_initialization(None);
    raw.ok("inertia", unsafe {
        (raw.f().set_real)(raw.c, &vr("inertia"), 1, &1e-3)
    });
    raw.ok("exit", raw.exit_initialization());
    raw.ok("step", unsafe {
        (raw.f().do_step)(raw.c, 0.0, H, abi::TRUE)
    });
    let (speed, fuel) = (vr("speed"), vr("fuel_used"));
    let before = raw.reals(&[
        variables(&fmu).iter().find(|v| v.name == "speed").unwrap(),
        variables(&fmu)
            .iter()
            .find(|v| v.name == "fuel_used")
            .unwrap(),
    ]);
    let f = raw.f();
    raw.ok("set load", unsafe {
        (f.set_real)(raw.c, &vr("load_torque"), 1, &-1e308)
    });
    let status = unsafe { (f.do_step)(raw.c, H, H, abi::TRUE) };
    assert_eq!(status, abi::ERROR);
    let why = raw.error();
    assert!(
        why.contains("engine speed became") && why.contains("left as it was before the step"),
        "{why}"
    );
    let mut after = [0.0; 2];
    let s = unsafe { (f.get_real)(raw.c, [speed, fuel].as_ptr(), 2, after.as_mut_ptr()) };
    assert_eq!(s, abi::OK);
    assert_eq!(after.map(f64::to_bits).to_vec(), before);
}
