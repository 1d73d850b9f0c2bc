//! The FMI 2.0 C ABI, as in `fmi2FunctionTypes.h` / `fmi2TypesPlatform.h`.
//!
//! Kept here, instead of depending on `fmi-sys` at build time, so FMUs build with nothing but
//! Rust (fmi-sys runs bindgen, which needs libclang). A test checks every alias below against
//! fmi-sys's generated `fmi2*TYPE` definitions, so the two cannot drift apart.

use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`: an instance handle.
pub type Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's context pointer, passed back to callbacks.
pub type ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: an opaque snapshot handle.
pub type FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type ValueReference = c_uint;
/// `fmi2Real`.
pub type Real = f64;
/// `fmi2Integer`.
pub type Integer = c_int;
/// `fmi2Boolean`: 0 is false, anything else true.
pub type Boolean = c_int;
/// `fmi2String`: a NUL-terminated UTF-8 string.
pub type FmiString = *const c_char;
/// `fmi2Byte`.
pub type Byte = c_char;
/// `fmi2Status`.
pub type Status = c_uint;
/// `fmi2Type`.
pub type FmuType = c_uint;
/// `fmi2StatusKind`.
pub type StatusKind = c_uint;

/// `fmi2OK`.
pub const OK: Status = 0;
/// `fmi2Warning`.
pub const WARNING: Status = 1;
/// `fmi2Discard`.
pub const DISCARD: Status = 2;
/// `fmi2Error`.
pub const ERROR: Status = 3;
/// `fmi2Fatal`.
pub const FATAL: Status = 4;
/// `fmi2True`.
pub const TRUE: Boolean = 1;
/// `fmi2False`.
pub const FALSE: Boolean = 0;
/// `fmi2CoSimulation`.
pub const CO_SIMULATION: FmuType = 1;
/// `fmi2DoStepStatus`.
pub const DO_STEP_STATUS: StatusKind = 0;
/// `fmi2PendingStatus`.
pub const PENDING_STATUS: StatusKind = 1;
/// `fmi2LastSuccessfulTime`.
pub const LAST_SUCCESSFUL_TIME: StatusKind = 2;
/// `fmi2Terminated`.
pub const TERMINATED: StatusKind = 3;

/// `fmi2CallbackLogger`: variadic; we always pass the text through a `"%s"` format.
pub type CallbackLogger =
    unsafe extern "C" fn(ComponentEnvironment, FmiString, Status, FmiString, FmiString, ...);
/// `fmi2CallbackAllocateMemory`.
pub type CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
/// `fmi2CallbackFreeMemory`.
pub type CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
/// `fmi2StepFinished`.
pub type StepFinished = unsafe extern "C" fn(ComponentEnvironment, Status);

/// `fmi2CallbackFunctions`, copied at instantiation.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct CallbackFunctions {
    /// `logger`: where the FMU logs.
    pub logger: Option<CallbackLogger>,
    /// `allocateMemory`: the importer's allocator (unused: the FMU allocates its own memory).
    pub allocate_memory: Option<CallbackAllocateMemory>,
    /// `freeMemory`: its counterpart.
    pub free_memory: Option<CallbackFreeMemory>,
    /// `stepFinished`: for asynchronous steps (unused: steps complete before they return).
    pub step_finished: Option<StepFinished>,
    /// `componentEnvironment`: handed back to `logger` with every message.
    pub component_environment: ComponentEnvironment,
}

/// Calls `$callback!` with the table of the 34 FMI 2.0 common + co-simulation functions:
/// exported name, type alias / fmi-sys type name, implementing function in [`crate::fmi2`],
/// signature.
/// The one place these signatures are written.
#[macro_export]
#[doc(hidden)]
macro_rules! for_each_fmi2_function {
    ($callback:ident $(, $extra:tt)*) => {
        $callback! { $($extra,)*
            fmi2GetTypesPlatform: GetTypesPlatform / fmi2GetTypesPlatformTYPE = get_types_platform() -> $crate::abi::FmiString;
            fmi2GetVersion: GetVersion / fmi2GetVersionTYPE = get_version() -> $crate::abi::FmiString;
            fmi2SetDebugLogging: SetDebugLogging / fmi2SetDebugLoggingTYPE = set_debug_logging(c: $crate::abi::Component, logging_on: $crate::abi::Boolean, n_categories: usize, categories: *const $crate::abi::FmiString) -> $crate::abi::Status;
            fmi2Instantiate: Instantiate / fmi2InstantiateTYPE = instantiate(instance_name: $crate::abi::FmiString, fmu_type: $crate::abi::FmuType, guid: $crate::abi::FmiString, resource_location: $crate::abi::FmiString, functions: *const $crate::abi::CallbackFunctions, visible: $crate::abi::Boolean, logging_on: $crate::abi::Boolean) -> $crate::abi::Component;
            fmi2FreeInstance: FreeInstance / fmi2FreeInstanceTYPE = free_instance(c: $crate::abi::Component) -> ();
            fmi2SetupExperiment: SetupExperiment / fmi2SetupExperimentTYPE = setup_experiment(c: $crate::abi::Component, tolerance_defined: $crate::abi::Boolean, tolerance: $crate::abi::Real, start_time: $crate::abi::Real, stop_time_defined: $crate::abi::Boolean, stop_time: $crate::abi::Real) -> $crate::abi::Status;
            fmi2EnterInitializationMode: EnterInitializationMode / fmi2EnterInitializationModeTYPE = enter_initialization_mode(c: $crate::abi::Component) -> $crate::abi::Status;
            fmi2ExitInitializationMode: ExitInitializationMode / fmi2ExitInitializationModeTYPE = exit_initialization_mode(c: $crate::abi::Component) -> $crate::abi::Status;
            fmi2Terminate: Terminate / fmi2TerminateTYPE = terminate(c: $crate::abi::Component) -> $crate::abi::Status;
            fmi2Reset: Reset / fmi2ResetTYPE = reset(c: $crate::abi::Component) -> $crate::abi::Status;
            fmi2GetReal: GetReal / fmi2GetRealTYPE = get_real(c: $crate::abi::Component, vr: *const $crate::abi::ValueReference, nvr: usize, value: *mut $crate::abi::Real) -> $crate::abi::Status;
            fmi2GetInteger: GetInteger / fmi2GetIntegerTYPE = get_integer(c: $crate::abi::Component, vr: *const $crate::abi::ValueReference, nvr: usize, value: *mut $crate::abi::Integer) -> $crate::abi::Status;
            fmi2GetBoolean: GetBoolean / fmi2GetBooleanTYPE = get_boolean(c: $crate::abi::Component, vr: *const $crate::abi::ValueReference, nvr: usize, value: *mut $crate::abi::Boolean) -> $crate::abi::Status;
            fmi2GetString: GetString / fmi2GetStringTYPE = get_string(c: $crate::abi::Component, vr: *const $crate::abi::ValueReference, nvr: usize, value: *mut $crate::abi::FmiString) -> $crate::abi::Status;
            fmi2SetReal: SetReal / fmi2SetRealTYPE = set_real(c: $crate::abi::Component, vr: *const $crate::abi::ValueReference, nvr: usize, value: *const $crate::abi::Real) -> $crate::abi::Status;
            fmi2SetInteger: SetInteger / fmi2SetIntegerTYPE = set_integer(c: $crate::abi::Component, vr: *const $crate::abi::ValueReference, nvr: usize, value: *const $crate::abi::Integer) -> $crate::abi::Status;
            fmi2SetBoolean: SetBoolean / fmi2SetBooleanTYPE = set_boolean(c: $crate::abi::Component, vr: *const $crate::abi::ValueReference, nvr: usize, value: *const $crate::abi::Boolean) -> $crate::abi::Status;
            fmi2SetString: SetString / fmi2SetStringTYPE = set_string(c: $crate::abi::Component, vr: *const $crate::abi::ValueReference, nvr: usize, value: *const $crate::abi::FmiString) -> $crate::abi::Status;
            fmi2GetFMUstate: GetFmuState / fmi2GetFMUstateTYPE = get_fmu_state(c: $crate::abi::Component, state: *mut $crate::abi::FmuState) -> $crate::abi::Status;
            fmi2SetFMUstate: SetFmuState / fmi2SetFMUstateTYPE = set_fmu_state(c: $crate::abi::Component, state: $crate::abi::FmuState) -> $crate::abi::Status;
            fmi2FreeFMUstate: FreeFmuState / fmi2FreeFMUstateTYPE = free_fmu_state(c: $crate::abi::Component, state: *mut $crate::abi::FmuState) -> $crate::abi::Status;
            fmi2SerializedFMUstateSize: SerializedFmuStateSize / fmi2SerializedFMUstateSizeTYPE = serialized_fmu_state_size(c: $crate::abi::Component, state: $crate::abi::FmuState, size: *mut usize) -> $crate::abi::Status;
            fmi2SerializeFMUstate: SerializeFmuState / fmi2SerializeFMUstateTYPE = serialize_fmu_state(c: $crate::abi::Component, state: $crate::abi::FmuState, bytes: *mut $crate::abi::Byte, size: usize) -> $crate::abi::Status;
            fmi2DeSerializeFMUstate: DeSerializeFmuState / fmi2DeSerializeFMUstateTYPE = deserialize_fmu_state(c: $crate::abi::Component, bytes: *const $crate::abi::Byte, size: usize, state: *mut $crate::abi::FmuState) -> $crate::abi::Status;
            fmi2GetDirectionalDerivative: GetDirectionalDerivative / fmi2GetDirectionalDerivativeTYPE = get_directional_derivative(c: $crate::abi::Component, unknown: *const $crate::abi::ValueReference, n_unknown: usize, known: *const $crate::abi::ValueReference, n_known: usize, dv_known: *const $crate::abi::Real, dv_unknown: *mut $crate::abi::Real) -> $crate::abi::Status;
            fmi2SetRealInputDerivatives: SetRealInputDerivatives / fmi2SetRealInputDerivativesTYPE = set_real_input_derivatives(c: $crate::abi::Component, vr: *const $crate::abi::ValueReference, nvr: usize, order: *const $crate::abi::Integer, value: *const $crate::abi::Real) -> $crate::abi::Status;
            fmi2GetRealOutputDerivatives: GetRealOutputDerivatives / fmi2GetRealOutputDerivativesTYPE = get_real_output_derivatives(c: $crate::abi::Component, vr: *const $crate::abi::ValueReference, nvr: usize, order: *const $crate::abi::Integer, value: *mut $crate::abi::Real) -> $crate::abi::Status;
            fmi2DoStep: DoStep / fmi2DoStepTYPE = do_step(c: $crate::abi::Component, current_communication_point: $crate::abi::Real, communication_step_size: $crate::abi::Real, no_set_fmu_state_prior: $crate::abi::Boolean) -> $crate::abi::Status;
            fmi2CancelStep: CancelStep / fmi2CancelStepTYPE = cancel_step(c: $crate::abi::Component) -> $crate::abi::Status;
            fmi2GetStatus: GetStatus / fmi2GetStatusTYPE = get_status(c: $crate::abi::Component, kind: $crate::abi::StatusKind, value: *mut $crate::abi::Status) -> $crate::abi::Status;
            fmi2GetRealStatus: GetRealStatus / fmi2GetRealStatusTYPE = get_real_status(c: $crate::abi::Component, kind: $crate::abi::StatusKind, value: *mut $crate::abi::Real) -> $crate::abi::Status;
            fmi2GetIntegerStatus: GetIntegerStatus / fmi2GetIntegerStatusTYPE = get_integer_status(c: $crate::abi::Component, kind: $crate::abi::StatusKind, value: *mut $crate::abi::Integer) -> $crate::abi::Status;
            fmi2GetBooleanStatus: GetBooleanStatus / fmi2GetBooleanStatusTYPE = get_boolean_status(c: $crate::abi::Component, kind: $crate::abi::StatusKind, value: *mut $crate::abi::Boolean) -> $crate::abi::Status;
            fmi2GetStringStatus: GetStringStatus / fmi2GetStringStatusTYPE = get_string_status(c: $crate::abi::Component, kind: $crate::abi::StatusKind, value: *mut $crate::abi::FmiString) -> $crate::abi::Status;
        }
    };
}

macro_rules! define_function_types {
    ($($export:ident: $alias:ident / $sys:ident = $imp:ident($($arg:ident: $ty:ty),*) -> $ret:ty;)*) => {
        $(
            #[doc = concat!("The C signature of `", stringify!($export), "`.")]
            pub type $alias = unsafe extern "C" fn($($ty),*) -> $ret;
        )*
        /// The exported names of all FMI 2.0 common and co-simulation functions.
        pub const FUNCTION_NAMES: &[&str] = &[$(stringify!($export)),*];
    };
}
for_each_fmi2_function!(define_function_types);
