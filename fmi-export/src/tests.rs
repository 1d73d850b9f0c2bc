//! The glue, driven through its C entry points with a small integrator model.

use crate::abi::{self, *};
use crate::fmi2 as f;
use crate::{Catalog, Declare, FmuModel, LogSink, ModelInfo, StepError, Variable};
use serde::{Deserialize, Serialize};
use std::ffi::{c_char, CStr, CString};
use std::path::Path;
use std::sync::Mutex;

/// y' = gain · u, with a label, a step counter and a switch that makes the model panic.
#[derive(Clone, Default, Serialize, Deserialize)]
struct Integrator {
    gain: f64,
    u: f64,
    y: f64,
    label: String,
    steps: i32,
    explode: bool,
    inits: i32,
}

impl FmuModel for Integrator {
    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "Integrator",
            model_identifier: "integrator",
            description: "y' = gain * u",
            version: "1",
            resources: &[],
            default_experiment: Some((0.0, 10.0, 0.1)),
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = Declare::<Self>::default();
        vec![
            d.real("gain", "1/s", "Integrator gain")
                .parameter(2.0)
                .min(0.0)
                .rw(|m| m.gain, |m, v| m.gain = v),
            d.real("u", "m/s", "Input rate")
                .input(0.0)
                .rw(|m| m.u, |m, v| m.u = v),
            d.real("y", "m", "Integrated output").output().ro(|m| m.y),
            d.string("label", "A text parameter")
                .parameter("none")
                .rw(|m| &m.label, |m, v| m.label = v.into()),
            d.integer("steps", "Steps taken").output().ro(|m| m.steps),
            d.boolean("explode", "Panic in the next step")
                .input(false)
                .rw(|m| m.explode, |m, v| m.explode = v),
            d.integer("inits", "Initializations run")
                .output()
                .ro(|m| m.inits),
        ]
    }

    fn instantiate(_resources: &Path) -> Result<Self, String> {
        Ok(Self::default())
    }

    fn initialize(&mut self, _start_time: f64, log: &LogSink) -> Result<(), String> {
        log.event(|| "initialized".into());
        self.y = 0.0;
        self.inits += 1;
        Ok(())
    }

    fn check_state(&self) -> Result<(), String> {
        crate::finite_state(&[("y", self.y)])
    }

    fn do_step(&mut self, _t: f64, h: f64, _log: &LogSink) -> Result<(), StepError> {
        if self.explode {
            panic!("boom");
        }
        if self.u > 1e6 {
            return Err(StepError::Discard("rate too large for one step".into()));
        }
        self.y += self.gain * self.u * h;
        self.steps += 1;
        Ok(())
    }
}

type M = Integrator;

/// Every fmi2 alias and every implementation has exactly the signature fmi-sys generates from
/// the official headers (a compile-time check: a mismatch does not build).
#[test]
fn signatures_match_the_official_headers() {
    use fmi_sys::fmi2 as sys;
    macro_rules! check {
        () => {};
        // Identical except for the nominal callback-struct type, whose layout is checked below.
        (fmi2Instantiate: $alias:ident / $sys:ident = $imp:ident($($arg:ident: $ty:ty),*) -> $ret:ty; $($rest:tt)*) => {
            type Official = unsafe extern "C" fn(FmiString, FmuType, FmiString, FmiString, *const sys::fmi2CallbackFunctions, Boolean, Boolean) -> Component;
            let ours: abi::$alias = f::$imp::<M>;
            let _: sys::$sys = Some(unsafe { std::mem::transmute::<abi::$alias, Official>(ours) });
            check!($($rest)*);
        };
        ($export:ident: $alias:ident / $sys:ident = $imp:ident($($arg:ident: $ty:ty),*) -> $ret:ty; $($rest:tt)*) => {
            let _: sys::$sys = Some(f::$imp::<M> as abi::$alias);
            check!($($rest)*);
        };
    }
    crate::for_each_fmi2_function!(check);
    assert_eq!(abi::FUNCTION_NAMES.len(), 34);
    use std::mem::{align_of, offset_of, size_of};
    assert_eq!(
        size_of::<sys::fmi2CallbackFunctions>(),
        size_of::<CallbackFunctions>()
    );
    assert_eq!(
        align_of::<sys::fmi2CallbackFunctions>(),
        align_of::<CallbackFunctions>()
    );
    assert_eq!(
        offset_of!(sys::fmi2CallbackFunctions, logger),
        offset_of!(CallbackFunctions, logger)
    );
    assert_eq!(
        offset_of!(sys::fmi2CallbackFunctions, allocateMemory),
        offset_of!(CallbackFunctions, allocate_memory)
    );
    assert_eq!(
        offset_of!(sys::fmi2CallbackFunctions, freeMemory),
        offset_of!(CallbackFunctions, free_memory)
    );
    assert_eq!(
        offset_of!(sys::fmi2CallbackFunctions, stepFinished),
        offset_of!(CallbackFunctions, step_finished)
    );
    assert_eq!(
        offset_of!(sys::fmi2CallbackFunctions, componentEnvironment),
        offset_of!(CallbackFunctions, component_environment)
    );
    let logger: Option<CallbackLogger> = None;
    let _: sys::fmi2CallbackLogger = logger;
}

/// Messages the FMU logged, as "status|category|text".
static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// A non-variadic logger: on x86-64 System V a variadic call passes the first six integer
/// arguments in registers exactly like this, so the `"%s"` argument arrives as `arg`.
unsafe extern "C" fn record(
    _env: *mut std::ffi::c_void,
    name: FmiString,
    status: Status,
    category: FmiString,
    fmt: FmiString,
    arg: FmiString,
) {
    let s = |p| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    assert_eq!(s(fmt), "%s", "message must be passed through a %s format");
    LOG.lock()
        .unwrap()
        .push(format!("{}|{status}|{}|{}", s(name), s(category), s(arg)));
}

fn callbacks() -> CallbackFunctions {
    CallbackFunctions {
        // SAFETY: see `record`.
        logger: Some(unsafe {
            std::mem::transmute::<usize, CallbackLogger>(record as *const () as usize)
        }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

/// An existing folder as a `file:` URI on any platform (a Unix path such as
/// CARGO_MANIFEST_DIR has no drive for a Windows build run under wine).
fn resources_uri() -> CString {
    let url = url::Url::from_directory_path(std::env::temp_dir()).unwrap();
    CString::new(url.as_str()).unwrap()
}

fn guid() -> CString {
    CString::new(Catalog::<M>::get().unwrap().guid.clone()).unwrap()
}

fn log_contains(name: &str, needle: &str) -> bool {
    LOG.lock()
        .unwrap()
        .iter()
        .any(|l| l.starts_with(&format!("{name}|")) && l.contains(needle))
}

struct Fmu {
    c: Component,
    name: String,
    _callbacks: Box<CallbackFunctions>,
}

impl Fmu {
    fn new(name: &str) -> Fmu {
        Self::with(name, &guid(), CO_SIMULATION, &resources_uri()).expect("instantiates")
    }

    fn with(name: &str, guid: &CStr, kind: FmuType, resources: &CStr) -> Option<Fmu> {
        let cb = Box::new(callbacks());
        let cname = CString::new(name).unwrap();
        let c = unsafe {
            f::instantiate::<M>(
                cname.as_ptr(),
                kind,
                guid.as_ptr(),
                resources.as_ptr(),
                &*cb,
                FALSE,
                FALSE,
            )
        };
        (!c.is_null()).then(|| Fmu {
            c,
            name: name.into(),
            _callbacks: cb,
        })
    }

    fn start(&self, stop: Option<f64>) {
        unsafe {
            assert_eq!(
                f::setup_experiment::<M>(
                    self.c,
                    FALSE,
                    0.0,
                    0.0,
                    stop.is_some() as Boolean,
                    stop.unwrap_or(0.0)
                ),
                OK
            );
            assert_eq!(f::enter_initialization_mode::<M>(self.c), OK);
            assert_eq!(f::exit_initialization_mode::<M>(self.c), OK);
        }
    }

    fn set(&self, vr: u32, v: f64) -> Status {
        unsafe { f::set_real::<M>(self.c, &vr, 1, &v) }
    }

    fn get(&self, vr: u32) -> (Status, f64) {
        let mut v = f64::NAN;
        let s = unsafe { f::get_real::<M>(self.c, &vr, 1, &mut v) };
        (s, v)
    }

    fn step(&self, t: f64, h: f64) -> Status {
        unsafe { f::do_step::<M>(self.c, t, h, TRUE) }
    }

    fn logged(&self, needle: &str) -> bool {
        log_contains(&self.name, needle)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { f::free_instance::<M>(self.c) }
    }
}

const GAIN: u32 = 0;
const U: u32 = 1;
const Y: u32 = 2;
const LABEL: u32 = 3;
const STEPS: u32 = 4;
const EXPLODE: u32 = 5;
const INITS: u32 = 6;

#[test]
fn the_description_is_derived_from_the_declaration() {
    let cat = Catalog::<M>::get().unwrap();
    let xml = crate::model_description_xml::<M>().unwrap();
    let md = model_description::ModelDescription::from_xml(&xml).unwrap();
    assert_eq!(md.guid, cat.guid);
    assert!(cat.guid.starts_with('{') && cat.guid.len() == 38);
    let names: Vec<&str> = md
        .model_variables
        .variables
        .iter()
        .map(|v| v.name.as_str())
        .collect();
    assert_eq!(
        names,
        ["gain", "u", "y", "label", "steps", "explode", "inits"]
    );
    assert_eq!(md.variable("y").unwrap().value_reference, Y);
    let units: Vec<&str> = md
        .unit_definitions
        .as_ref()
        .unwrap()
        .units
        .iter()
        .map(|u| u.name.as_str())
        .collect();
    assert_eq!(units, ["1/s", "m", "m/s"]);
    let outputs = &md.model_structure.outputs.as_ref().unwrap().unknowns;
    assert_eq!(
        outputs.iter().map(|u| u.index).collect::<Vec<_>>(),
        [3, 5, 7]
    );
    assert!(outputs.iter().all(|u| u.dependencies == Some(vec![])));
    let init = &md
        .model_structure
        .initial_unknowns
        .as_ref()
        .unwrap()
        .unknowns;
    assert_eq!(init[0].dependencies, Some(vec![1, 2, 4, 6]));
    let cs = md.co_simulation.unwrap();
    assert_eq!(cs.can_not_use_memory_management_functions, Some(true));
    assert_eq!(cs.can_serialize_fmu_state, Some(true));
}

#[test]
fn a_normal_run_integrates_with_variable_steps() {
    let fmu = Fmu::new("normal");
    fmu.start(Some(1.0));
    assert_eq!(fmu.set(U, 3.0), OK);
    let mut t = 0.0;
    for h in [0.1, 0.25, 0.05, 0.6] {
        assert_eq!(fmu.step(t, h), OK);
        t += h;
    }
    let (s, y) = fmu.get(Y);
    assert_eq!(s, OK);
    assert!((y - 2.0 * 3.0 * 1.0).abs() < 1e-12, "y = {y}");
    let mut last = 0.0;
    assert_eq!(
        unsafe { f::get_real_status::<M>(fmu.c, LAST_SUCCESSFUL_TIME, &mut last) },
        OK
    );
    assert!((last - 1.0).abs() < 1e-12);
    let mut steps = 0;
    assert_eq!(
        unsafe { f::get_integer::<M>(fmu.c, &STEPS, 1, &mut steps) },
        OK
    );
    assert_eq!(steps, 4);
    let mut label: FmiString = std::ptr::null();
    assert_eq!(
        unsafe { f::get_string::<M>(fmu.c, &LABEL, 1, &mut label) },
        OK
    );
    assert_eq!(unsafe { CStr::from_ptr(label) }.to_str().unwrap(), "none");
    assert_eq!(unsafe { f::terminate::<M>(fmu.c) }, OK);
}

#[test]
fn instantiate_checks_guid_type_and_resources() {
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    assert!(Fmu::with("badguid", &wrong, CO_SIMULATION, &resources_uri()).is_none());
    assert!(log_contains("badguid", "GUID mismatch"));
    assert!(Fmu::with("me", &guid(), 0, &resources_uri()).is_none());
    assert!(log_contains("me", "Co-Simulation (1) only"));
    let missing = std::env::temp_dir()
        .join("hevesim-no-such-folder")
        .join("resources");
    let nowhere = CString::new(
        url::Url::from_directory_path(missing)
            .unwrap()
            .as_str()
            .to_owned(),
    )
    .unwrap();
    assert!(Fmu::with("nores", &guid(), CO_SIMULATION, &nowhere).is_none());
    assert!(log_contains("nores", "does not exist"));
    let http = CString::new("http://example.org/r").unwrap();
    assert!(Fmu::with("http", &guid(), CO_SIMULATION, &http).is_none());
    assert!(log_contains("http", "only file: URIs"));
}

#[test]
fn calls_out_of_order_fail_and_reset_recovers() {
    let fmu = Fmu::new("order");
    assert_eq!(fmu.step(0.0, 0.1), ERROR);
    assert!(fmu.logged("fmi2DoStep is not allowed in state instantiated"));
    // In the error state only diagnosis, FMU-state functions, Reset and Free remain.
    assert_eq!(unsafe { f::enter_initialization_mode::<M>(fmu.c) }, ERROR);
    assert_eq!(fmu.get(Y).0, OK);
    assert_eq!(unsafe { f::reset::<M>(fmu.c) }, OK);
    fmu.start(None);
    assert_eq!(fmu.step(0.0, 0.1), OK);
    assert_eq!(unsafe { f::exit_initialization_mode::<M>(fmu.c) }, ERROR);
    assert!(fmu.logged("fmi2ExitInitializationMode is not allowed in state stepComplete"));
}

#[test]
fn do_step_refuses_bad_steps() {
    let cases: [(f64, f64, &str); 5] = [
        (0.0, 0.0, "must be a positive number"),
        (0.0, -1.0, "must be a positive number"),
        (0.0, f64::NAN, "must be a positive number"),
        (0.5, 0.1, "is not the FMU's current time"),
        (0.0, 2.5, "goes past stopTime 2"),
    ];
    for (k, (t, h, why)) in cases.into_iter().enumerate() {
        let fmu = Fmu::new(&format!("badstep{k}"));
        fmu.start(Some(2.0));
        assert_eq!(fmu.step(t, h), ERROR, "t={t} h={h}");
        assert!(fmu.logged(why), "{why}");
    }
    let fmu = Fmu::new("exactstop");
    fmu.start(Some(2.0));
    assert_eq!(
        fmu.step(0.0, 2.0),
        OK,
        "a step ending exactly at stopTime is allowed"
    );
}

#[test]
fn set_refuses_what_the_declaration_forbids() {
    let fmu = Fmu::new("sets");
    assert_eq!(fmu.set(GAIN, -1.0), ERROR);
    assert!(fmu.logged("outside [0, inf]"));
    let fmu = Fmu::new("sets2");
    fmu.start(None);
    assert_eq!(
        fmu.set(GAIN, 1.0),
        ERROR,
        "a fixed parameter after initialization"
    );
    assert!(fmu.logged("\"gain\" (Parameter, Fixed) cannot be set in state stepComplete"));
    let cases: [(u32, f64, &str); 4] = [
        (Y, 1.0, "\"y\" (Output"),
        (U, f64::NAN, "NaN is not a finite number"),
        (U, f64::INFINITY, "inf is not a finite number"),
        (99, 1.0, "unknown value reference 99"),
    ];
    for (k, (vr, v, why)) in cases.into_iter().enumerate() {
        let fmu = Fmu::new(&format!("set{k}"));
        fmu.start(None);
        assert_eq!(fmu.set(vr, v), ERROR);
        assert!(fmu.logged(why), "{why}");
    }
    let fmu = Fmu::new("settype");
    let mut x = 0;
    fmu.start(None);
    assert_eq!(unsafe { f::get_integer::<M>(fmu.c, &Y, 1, &mut x) }, ERROR);
    assert!(fmu.logged("is a Real, not a Integer"));
    let fmu = Fmu::new("nullarray");
    fmu.start(None);
    assert_eq!(
        unsafe { f::get_real::<M>(fmu.c, std::ptr::null(), 2, &mut 0.0) },
        ERROR
    );
    assert!(fmu.logged("vr is NULL"));
    assert_eq!(
        unsafe { f::get_real::<M>(std::ptr::null_mut(), &Y, 1, &mut 0.0) },
        ERROR
    );
}

/// The in-process path refuses what fmi2SetReal refuses, in the same words (issue 27): a
/// model never sees in process a value its FMU would not take.
#[test]
fn the_in_process_path_checks_values_as_the_fmi_functions_do() {
    let mut m = crate::InProcess::<M>::new(Path::new("."), "in process").unwrap();
    let err = m.set_real(GAIN, -1.0).unwrap_err();
    assert!(err.contains("\"gain\": -1 is outside [0, inf]"), "{err}");
    assert!(m
        .set_real(U, f64::NAN)
        .unwrap_err()
        .contains("NaN is not a finite number"));
    assert!(m.set_real(Y, 1.0).unwrap_err().contains("\"y\" (Output"));
    assert!(m
        .set_integer(GAIN, 1)
        .unwrap_err()
        .contains("is a Real, not an Integer"));
    assert!(m
        .set_real(99, 1.0)
        .unwrap_err()
        .contains("unknown value reference 99"));
    m.set_real(GAIN, 3.0).unwrap();
    m.enter_initialization(0.0);
    m.exit_initialization().unwrap();
    let err = m.set_real(GAIN, 1.0).unwrap_err();
    assert!(
        err.contains("(Parameter, Fixed) cannot be set in state stepComplete"),
        "{err}"
    );
    m.set_real(U, 2.0).unwrap();
    m.do_step(0.0, 0.5).unwrap();
    assert_eq!(m.get_real(Y), Some(3.0));
}

/// An instance whose first step the model discarded: in stepFailed.
fn step_failed(name: &str) -> Fmu {
    let fmu = Fmu::new(name);
    fmu.start(None);
    fmu.set(U, 1e7);
    assert_eq!(fmu.step(0.0, 0.1), DISCARD);
    assert!(fmu.logged("rate too large"));
    fmu
}

#[test]
fn a_discarded_step_is_reported() {
    let fmu = step_failed("discard");
    assert_eq!(fmu.step(0.0, 0.1), ERROR, "no stepping from stepFailed");
    assert_eq!(
        unsafe { f::terminate::<M>(fmu.c) },
        ERROR,
        "the error above moved it to the error state"
    );
}

/// From stepFailed the standard allows reading, terminating, the status queries and the FMU
/// state calls; writing and stepping are refused. (The master's misuse suite cannot reach
/// this state: the truck FMUs never discard.)
#[test]
fn step_failed_allows_diagnosis_and_terminate_only() {
    let fmu = step_failed("failed");
    assert_eq!(fmu.get(Y).0, OK);
    let mut t = f64::NAN;
    assert_eq!(
        unsafe { f::get_real_status::<M>(fmu.c, LAST_SUCCESSFUL_TIME, &mut t) },
        OK
    );
    assert_eq!(t, 0.0, "the discarded step did not succeed");
    let mut state: FmuState = std::ptr::null_mut();
    assert_eq!(unsafe { f::get_fmu_state::<M>(fmu.c, &mut state) }, OK);
    assert_eq!(unsafe { f::free_fmu_state::<M>(fmu.c, &mut state) }, OK);
    assert_eq!(unsafe { f::terminate::<M>(fmu.c) }, OK);

    let fmu = step_failed("failed");
    assert_eq!(fmu.set(U, 1.0), ERROR);
    assert!(fmu.logged("fmi2SetReal is not allowed in state stepFailed"));
    let fmu = step_failed("failed");
    assert_eq!(unsafe { f::exit_initialization_mode::<M>(fmu.c) }, ERROR);
    assert!(fmu.logged("fmi2ExitInitializationMode is not allowed in state stepFailed"));
}

/// A panic in the model becomes fmi2Fatal at the C boundary. After it every call with the
/// instance is refused, naming the fatal error, and the instance stays fatal (an error does
/// not demote it to the recoverable error state): it can only be freed.
#[test]
fn a_panic_becomes_fatal_and_the_instance_can_only_be_freed() {
    let fmu = Fmu::new("panics");
    fmu.start(None);
    assert_eq!(
        unsafe { f::set_boolean::<M>(fmu.c, &EXPLODE, 1, &TRUE) },
        OK
    );
    assert_eq!(fmu.step(0.0, 0.1), FATAL);
    assert!(fmu.logged("internal error: boom"));
    let c = fmu.c;
    let mut state: FmuState = std::ptr::null_mut();
    let (mut r, mut i, mut b, mut size) = (0.0, 0, 0, 0usize);
    let mut text: FmiString = std::ptr::null();
    let statuses = unsafe {
        [
            f::set_debug_logging::<M>(c, TRUE, 0, std::ptr::null()),
            f::setup_experiment::<M>(c, FALSE, 0.0, 0.0, FALSE, 0.0),
            f::enter_initialization_mode::<M>(c),
            f::exit_initialization_mode::<M>(c),
            f::terminate::<M>(c),
            f::get_real::<M>(c, &Y, 1, &mut r),
            f::get_integer::<M>(c, &STEPS, 1, &mut i),
            f::get_boolean::<M>(c, &EXPLODE, 1, &mut b),
            f::get_string::<M>(c, &LABEL, 1, &mut text),
            f::set_real::<M>(c, &U, 1, &1.0),
            f::set_integer::<M>(c, std::ptr::null(), 0, std::ptr::null()),
            f::set_boolean::<M>(c, &EXPLODE, 1, &FALSE),
            f::set_string::<M>(c, std::ptr::null(), 0, std::ptr::null()),
            f::get_fmu_state::<M>(c, &mut state),
            f::serialized_fmu_state_size::<M>(c, state, &mut size),
            f::do_step::<M>(c, 0.0, 0.1, TRUE),
            f::get_real_status::<M>(c, LAST_SUCCESSFUL_TIME, &mut r),
            f::get_boolean_status::<M>(c, TERMINATED, &mut b),
            f::reset::<M>(c),
        ]
    };
    assert!(statuses.iter().all(|&s| s == ERROR), "{statuses:?}");
    assert!(state.is_null());
    assert!(fmu.logged("fmi2Reset: the instance had a fatal error and can only be freed"));
}

fn run(fmu: &Fmu, from: f64, n: usize) -> Vec<u64> {
    (0..n)
        .map(|k| {
            let t = from + k as f64 * 0.1;
            fmu.set(U, (t * 7.0).sin());
            assert_eq!(fmu.step(t, 0.1), OK);
            fmu.get(Y).1.to_bits()
        })
        .collect()
}

#[test]
fn fmu_state_restores_the_trajectory_bit_for_bit() {
    let fmu = Fmu::new("state");
    fmu.start(None);
    run(&fmu, 0.0, 5);
    let mut saved: FmuState = std::ptr::null_mut();
    assert_eq!(unsafe { f::get_fmu_state::<M>(fmu.c, &mut saved) }, OK);
    let first = run(&fmu, 0.5, 10);
    assert_eq!(unsafe { f::set_fmu_state::<M>(fmu.c, saved) }, OK);
    assert_eq!(run(&fmu, 0.5, 10), first);

    let mut bytes = state_bytes(&fmu, saved);
    let size = bytes.len();
    let other = Fmu::new("state-copy");
    let mut restored: FmuState = std::ptr::null_mut();
    assert_eq!(
        unsafe { f::deserialize_fmu_state::<M>(other.c, bytes.as_ptr(), size, &mut restored) },
        OK
    );
    assert_eq!(unsafe { f::set_fmu_state::<M>(other.c, restored) }, OK);
    assert_eq!(run(&other, 0.5, 10), first);

    bytes[size / 2 + 20] ^= 0x55;
    bytes[3] ^= 1;
    let mut bad: FmuState = std::ptr::null_mut();
    assert_eq!(
        unsafe { f::deserialize_fmu_state::<M>(other.c, bytes.as_ptr(), size, &mut bad) },
        ERROR
    );
    assert!(other.logged("not a serialized state of this FMU"));
    for s in [&mut saved, &mut restored] {
        assert_eq!(unsafe { f::free_fmu_state::<M>(fmu.c, s) }, OK);
        assert!(s.is_null());
    }
}

#[test]
fn two_instances_do_not_share_state() {
    let (a, b) = (Fmu::new("a"), Fmu::new("b"));
    a.start(None);
    b.start(None);
    a.set(U, 1.0);
    b.set(U, -4.0);
    for k in 0..10 {
        assert_eq!(a.step(k as f64 * 0.1, 0.1), OK);
        assert_eq!(b.step(k as f64 * 0.1, 0.1), OK);
    }
    assert!((a.get(Y).1 - 2.0).abs() < 1e-12);
    assert!((b.get(Y).1 + 8.0).abs() < 1e-12);
}

#[test]
fn only_enabled_categories_are_logged() {
    let fmu = Fmu::new("quiet");
    fmu.start(None);
    assert!(
        !fmu.logged("initialized"),
        "events are off when loggingOn is false"
    );
    let fmu = Fmu::new("loud");
    let cat = CString::new("logEvents").unwrap();
    assert_eq!(
        unsafe { f::set_debug_logging::<M>(fmu.c, TRUE, 1, &cat.as_ptr()) },
        OK
    );
    fmu.start(None);
    assert!(fmu.logged("|0|logEvents|initialized"));
    let bad = CString::new("logNothing").unwrap();
    assert_eq!(
        unsafe { f::set_debug_logging::<M>(fmu.c, TRUE, 1, &bad.as_ptr()) },
        ERROR
    );
    assert!(fmu.logged("unknown log category \"logNothing\""));
}

#[test]
fn unsupported_functions_say_so() {
    let fmu = Fmu::new("unsupported");
    fmu.start(None);
    let mut x = 0.0;
    let order = 1;
    assert_eq!(
        unsafe { f::get_real_output_derivatives::<M>(fmu.c, &Y, 1, &order, &mut x) },
        ERROR
    );
    assert!(fmu.logged("maxOutputDerivativeOrder"));
    assert_eq!(unsafe { f::cancel_step::<M>(fmu.c) }, ERROR);
    let fmu = Fmu::new("unsupported2");
    fmu.start(None);
    // A status it cannot give is fmi2Discard, and the instance goes on (the standard's 2.1.3).
    let mut s = OK;
    assert_eq!(
        unsafe { f::get_status::<M>(fmu.c, DO_STEP_STATUS, &mut s) },
        DISCARD
    );
    assert!(fmu.logged("never returns fmi2Pending"));
    let mut last = f64::NAN;
    assert_eq!(
        unsafe { f::get_real_status::<M>(fmu.c, LAST_SUCCESSFUL_TIME, &mut last) },
        OK
    );
    let mut terminated = TRUE;
    assert_eq!(
        unsafe { f::get_boolean_status::<M>(fmu.c, DO_STEP_STATUS, &mut terminated) },
        DISCARD
    );
    assert_eq!(fmu.step(0.0, 0.1), OK, "still stepping");
    assert_eq!(
        unsafe { CStr::from_ptr(f::get_version::<M>()) }.to_str(),
        Ok("2.0")
    );
}

/// The serialized bytes of the state `saved` of `fmu`, through fmi2SerializedFMUstateSize and
/// fmi2SerializeFMUstate.
fn state_bytes(fmu: &Fmu, saved: FmuState) -> Vec<c_char> {
    let mut size = 0;
    assert_eq!(
        unsafe { f::serialized_fmu_state_size::<M>(fmu.c, saved, &mut size) },
        OK
    );
    let mut bytes = vec![0 as c_char; size];
    assert_eq!(
        unsafe { f::serialize_fmu_state::<M>(fmu.c, saved, bytes.as_mut_ptr(), size) },
        OK
    );
    bytes
}

/// The serialized bytes of `fmu`'s present state, and the snapshot they hold.
fn serialized(fmu: &Fmu) -> (Vec<c_char>, crate::instance::Snapshot<M>) {
    let mut saved: FmuState = std::ptr::null_mut();
    assert_eq!(unsafe { f::get_fmu_state::<M>(fmu.c, &mut saved) }, OK);
    let bytes = state_bytes(fmu, saved);
    assert_eq!(unsafe { f::free_fmu_state::<M>(fmu.c, &mut saved) }, OK);
    let raw: Vec<u8> = bytes.iter().map(|&b| b as u8).collect();
    let header = f::STATE_TAG.len() + guid().as_bytes().len();
    (bytes, postcard::from_bytes(&raw[header..]).unwrap())
}

/// `snap` serialized as the glue serializes it, and what fmi2DeSerializeFMUstate says of it.
fn deserialize(fmu: &Fmu, bytes: &[c_char], snap: &crate::instance::Snapshot<M>) -> Status {
    let header = f::STATE_TAG.len() + guid().as_bytes().len();
    let mut raw: Vec<u8> = bytes[..header].iter().map(|&b| b as u8).collect();
    raw.extend(postcard::to_allocvec(snap).unwrap());
    let mut state: FmuState = std::ptr::null_mut();
    let status =
        unsafe { f::deserialize_fmu_state::<M>(fmu.c, raw.as_ptr().cast(), raw.len(), &mut state) };
    if !state.is_null() {
        assert_eq!(unsafe { f::free_fmu_state::<M>(fmu.c, &mut state) }, OK);
    }
    status
}

/// A serialized state whose clock is not a time (a NaN would turn the communication-point check
/// off; a NaN stop time never stops) or whose model fails its own check is refused, naming why;
/// the same state with sound numbers is taken (issue 41, item 9).
#[test]
fn a_state_with_a_clock_or_model_that_is_not_sound_is_refused() {
    let fmu = Fmu::new("sound-state");
    fmu.start(Some(10.0));
    run(&fmu, 0.0, 3);
    let (bytes, snap) = serialized(&fmu);
    let other = Fmu::new("sound-state-copy");
    assert_eq!(deserialize(&other, &bytes, &snap), OK);
    let mut bad = snap.clone();
    bad.clock.time = f64::NAN;
    assert_eq!(deserialize(&other, &bytes, &bad), ERROR);
    assert!(other.logged("corrupt serialized state: its time is NaN"));
    let other = Fmu::new("sound-state-stop");
    let mut bad = snap.clone();
    bad.clock.stop_time = Some(f64::NAN);
    assert_eq!(deserialize(&other, &bytes, &bad), ERROR);
    assert!(other.logged("its stop time NaN is not a time after its start time"));
    let other = Fmu::new("sound-state-model");
    let mut bad = snap.clone();
    bad.model.y = f64::INFINITY;
    assert_eq!(deserialize(&other, &bytes, &bad), ERROR);
    assert!(other.logged("corrupt serialized state: its y is inf"));
}

/// A step that leaves the model in a state it cannot go on from is an error naming the state,
/// in fmi2DoStep and in process alike.
#[test]
fn a_step_that_leaves_an_unsound_state_is_an_error_naming_it() {
    let fmu = Fmu::new("overflow");
    assert_eq!(fmu.set(GAIN, 1e308), OK);
    fmu.start(None);
    assert_eq!(fmu.set(U, 1e5), OK);
    assert_eq!(fmu.step(0.0, 0.1), ERROR);
    assert!(fmu.logged("the step left the model in a state it cannot go on from: its y is inf"));
    let mut m = crate::InProcess::<M>::new(Path::new("."), "in process").unwrap();
    m.set_real(GAIN, 1e308).unwrap();
    m.enter_initialization(0.0);
    m.exit_initialization().unwrap();
    m.set_real(U, 1e5).unwrap();
    match m.do_step(0.0, 0.1) {
        Err(StepError::Error(why)) => assert!(why.contains("its y is inf"), "{why}"),
        other => panic!("{:?}", other.err()),
    }
}

/// A state taken in Initialization Mode with values set since the last initialization keeps
/// them pending: restored, the next read initializes again (issue 41, item 9).
#[test]
fn a_state_taken_with_values_pending_initializes_again_when_restored() {
    let fmu = Fmu::new("pending");
    let inits = |fmu: &Fmu| {
        let mut v = -1;
        assert_eq!(unsafe { f::get_integer::<M>(fmu.c, &INITS, 1, &mut v) }, OK);
        v
    };
    unsafe {
        assert_eq!(
            f::setup_experiment::<M>(fmu.c, FALSE, 0.0, 0.0, FALSE, 0.0),
            OK
        );
        assert_eq!(f::enter_initialization_mode::<M>(fmu.c), OK);
    }
    assert_eq!(fmu.set(GAIN, 3.0), OK);
    let mut saved: FmuState = std::ptr::null_mut();
    assert_eq!(unsafe { f::get_fmu_state::<M>(fmu.c, &mut saved) }, OK);
    assert_eq!(inits(&fmu), 1);
    assert_eq!(inits(&fmu), 1, "nothing set since");
    assert_eq!(unsafe { f::set_fmu_state::<M>(fmu.c, saved) }, OK);
    // The restored model had not initialized yet: its read runs the initialization it missed.
    assert_eq!(inits(&fmu), 1);
    assert_eq!(unsafe { f::set_fmu_state::<M>(fmu.c, saved) }, OK);
    assert_eq!(fmu.set(GAIN, 4.0), OK);
    assert_eq!(inits(&fmu), 1);
    assert_eq!(unsafe { f::free_fmu_state::<M>(fmu.c, &mut saved) }, OK);
}
