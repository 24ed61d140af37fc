//! The C types of FMI 2.0 (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`) and FMI 3.0
//! (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`) that the exports take and return.

use std::ffi::{c_char, c_int, c_uint, c_void};

// FMI 2.0 types (fmi2TypesPlatform.h, fmi2FunctionTypes.h).

/// fmi2Status.
pub type Fmi2Status = c_int;
/// fmi2OK.
pub const FMI2_OK: Fmi2Status = 0;
/// fmi2Warning.
pub const FMI2_WARNING: Fmi2Status = 1;
/// fmi2Discard.
pub const FMI2_DISCARD: Fmi2Status = 2;
/// fmi2Error.
pub const FMI2_ERROR: Fmi2Status = 3;
/// fmi2Fatal.
pub const FMI2_FATAL: Fmi2Status = 4;

/// fmi2Component: an instance, opaque to the host.
pub type Fmi2Component = *mut c_void;
/// fmi2FMUstate: a saved instance state, opaque to the host.
pub type Fmi2FmuState = *mut c_void;
/// fmi2ValueReference.
pub type Fmi2ValueReference = c_uint;
/// fmi2Boolean (fmi2True = 1, fmi2False = 0).
pub type Fmi2Boolean = c_int;
/// fmi2Type: fmi2ModelExchange = 0, fmi2CoSimulation = 1.
pub type Fmi2Type = c_int;
/// fmi2StatusKind: fmi2DoStepStatus = 0, fmi2PendingStatus = 1, fmi2LastSuccessfulTime = 2,
/// fmi2Terminated = 3.
pub type Fmi2StatusKind = c_int;

/// fmi2CallbackLogger: `void logger(env, instanceName, status, category, message, ...)`.
pub type Fmi2CallbackLogger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Fmi2Status, *const c_char, *const c_char, ...);

/// fmi2CallbackFunctions, as the host passes it to fmi2Instantiate.
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    /// The host's logger (may be NULL: then nothing is logged).
    pub logger: Option<Fmi2CallbackLogger>,
    /// calloc-like allocator (unused: the library allocates with Rust's allocator).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// free-like deallocator (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// Asynchronous step completion (unused: fmi2DoStep never returns fmi2Pending).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Fmi2Status)>,
    /// The host's pointer passed back to the logger.
    pub component_environment: *mut c_void,
}

/// fmi2EventInfo, filled by fmi2NewDiscreteStates.
#[repr(C)]
pub struct Fmi2EventInfo {
    /// newDiscreteStatesNeeded.
    pub new_discrete_states_needed: Fmi2Boolean,
    /// terminateSimulation.
    pub terminate_simulation: Fmi2Boolean,
    /// nominalsOfContinuousStatesChanged.
    pub nominals_of_continuous_states_changed: Fmi2Boolean,
    /// valuesOfContinuousStatesChanged.
    pub values_of_continuous_states_changed: Fmi2Boolean,
    /// nextEventTimeDefined.
    pub next_event_time_defined: Fmi2Boolean,
    /// nextEventTime.
    pub next_event_time: f64,
}

// FMI 3.0 types (fmi3PlatformTypes.h, fmi3FunctionTypes.h). The status codes are those of FMI
// 2.0 (fmi3OK = 0 .. fmi3Fatal = 4).

/// fmi3Status.
pub type Fmi3Status = c_int;
/// fmi3Instance: an instance, opaque to the host.
pub type Fmi3Instance = *mut c_void;
/// fmi3FMUState: a saved instance state, opaque to the host.
pub type Fmi3FmuState = *mut c_void;
/// fmi3ValueReference (`uint32_t`).
pub type Fmi3ValueReference = u32;
/// fmi3Boolean (C `bool`) as the FMU receives it: read as a byte, any non-zero value true, so
/// that a host's out-of-range byte is never undefined behaviour.
pub type Fmi3Boolean = u8;

/// fmi3LogMessageCallback: `void logMessage(instanceEnvironment, status, category, message)`.
pub type Fmi3LogMessage =
    unsafe extern "C" fn(*mut c_void, Fmi3Status, *const c_char, *const c_char);

/// fmi3IntermediateUpdateCallback (never called: the FMU declares no intermediate update).
pub type Fmi3IntermediateUpdate = unsafe extern "C" fn(
    *mut c_void,
    f64,
    Fmi3Boolean,
    Fmi3Boolean,
    Fmi3Boolean,
    Fmi3Boolean,
    *mut Fmi3Boolean,
    *mut f64,
);

/// fmi3ClockUpdateCallback (never called: the FMU has no clocks).
pub type Fmi3ClockUpdate = unsafe extern "C" fn(*mut c_void);

/// fmi3LockPreemptionCallback / fmi3UnlockPreemptionCallback (never called).
pub type Fmi3Preemption = unsafe extern "C" fn();

/// fmi3DependencyKind.
pub type Fmi3DependencyKind = c_int;

/// fmi3IntervalQualifier.
pub type Fmi3IntervalQualifier = c_int;
