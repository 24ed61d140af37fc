//! The C types of FMI 2.0 (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`) that the exports
//! take and return.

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
