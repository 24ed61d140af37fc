//! The FMI 3.0 interface: all 75 functions of `fmi3Functions.h` (FMI 3.0 section 2.5 requires
//! them all). Model Exchange and Co-Simulation instances are the same `Instance` as FMI
//! 2.0's, with the same model, variables, values and FMU states; this layer translates the
//! calls, the types and the state machine of FMI 3.0 (section 2.3):
//!
//! ```text
//! fmi3InstantiateModelExchange / fmi3InstantiateCoSimulation -> Instantiated
//!   --fmi3EnterInitializationMode--> Initialization Mode --fmi3ExitInitializationMode-->
//!   Model Exchange: Event Mode <--fmi3EnterEventMode / fmi3EnterContinuousTimeMode--> Continuous-Time Mode
//!   Co-Simulation:  Step Mode (fmi3DoStep; no event mode: hasEventMode="false")
//!   --fmi3Terminate--> Terminated;  any fmi3Error -> Terminated (after an error);
//!   fmi3Reset -> Instantiated;  fmi3SetFMUState -> the saved state
//! ```
//!
//! What the FMU has none of, and so refuses with fmi3Error and a logged reason (the instance
//! unchanged): clocks, intervals and shifts, variables of types other than Float64, structural
//! parameters (configuration mode), Scheduled Execution, intermediate update and early return,
//! event mode in Co-Simulation, adjoint derivatives, per-element dependencies and output
//! derivatives.

// The FMI standard names its functions in camel case.
#![allow(non_snake_case)]

mod interface;
mod values;

pub use interface::*;
pub use values::*;

use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::exports::{guarded, in_slice};
use super::instance::{
    check_interface, emit, fail, load_resources_in, Failure, Instance, Kind, Logger, Mode,
};
use super::snapshot;
use super::types::*;
use towsteer_fmi::{FmiVersion, LOG_CATEGORIES};

/// "3.0".
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// Switches logging of the categories (all when `n_categories` is 0) on or off. Errors
/// (logStatusError) are always logged.
///
/// # Safety
/// `instance` is an instance; `categories` holds `n_categories` NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: Fmi3Instance,
    logging_on: Fmi3Boolean,
    n_categories: usize,
    categories: *const *const c_char,
) -> Fmi3Status {
    guarded(instance, "fmi3SetDebugLogging", |inst| {
        set_debug_logging(
            inst,
            logging_on != 0,
            in_slice(categories, n_categories, "categories")?,
        )
    })
}

/// The categories' logging of fmi2SetDebugLogging and fmi3SetDebugLogging.
///
/// # Safety
/// The pointers of `list` are NULL or NUL-terminated strings.
pub(super) unsafe fn set_debug_logging(
    inst: &mut Instance,
    on: bool,
    list: &[*const c_char],
) -> Result<i32, Failure> {
    let mut events = list.is_empty();
    let mut warnings = list.is_empty();
    for &p in list {
        if p.is_null() {
            return Err(fail("a category is NULL"));
        }
        let name = CStr::from_ptr(p).to_string_lossy();
        match name.as_ref() {
            "logEvents" => events = true,
            "logStatusWarning" => warnings = true,
            "logStatusError" => {}
            other => {
                let known: Vec<&str> = LOG_CATEGORIES.iter().map(|c| c.0).collect();
                return Err(fail(format!(
                    "unknown log category \"{other}\" (known: {})",
                    known.join(", ")
                )));
            }
        }
    }
    if events {
        inst.log_events = on;
    }
    if warnings {
        inst.log_warnings = on;
    }
    Ok(FMI2_OK)
}

/// The arguments of an FMI 3.0 instantiation that every interface type has.
struct Request {
    kind: Kind,
    func: &'static str,
    instance_name: *const c_char,
    token: *const c_char,
    resource_path: *const c_char,
    logging_on: Fmi3Boolean,
    environment: *mut c_void,
    log_message: Option<Fmi3LogMessage>,
}

/// Creates an instance of the request's kind (FMI 3.0) from the resources in its
/// `resource_path`, or NULL with the reason logged; `extra` checks the arguments particular to
/// the interface type.
///
/// # Safety
/// The request's strings are NULL or NUL-terminated.
unsafe fn instantiate(r: Request, extra: impl FnOnce() -> Result<(), String>) -> Fmi3Instance {
    let Request {
        kind,
        func,
        instance_name,
        token,
        resource_path,
        logging_on,
        environment,
        log_message,
    } = r;
    let result = catch_unwind(AssertUnwindSafe(|| {
        let name = if instance_name.is_null() {
            CString::default()
        } else {
            CStr::from_ptr(instance_name).to_owned()
        };
        let logger = log_message.map_or(Logger::None, |f| Logger::Fmi3(f, environment));
        let report = |message: &str| {
            emit(
                logger,
                &name,
                FMI2_ERROR,
                "logStatusError",
                &format!("{func}: {message}"),
            );
            std::ptr::null_mut()
        };
        if name.to_bytes().iter().all(u8::is_ascii_whitespace) {
            return report("instanceName must be a non-empty string");
        }
        if let Err(e) = extra() {
            return report(&e);
        }
        if token.is_null() {
            return report("instantiationToken must not be NULL");
        }
        if resource_path.is_null() {
            return report(
                "resourcePath is NULL: the FMU reads its design and settings from \
                 resources/model.json",
            );
        }
        let token = CStr::from_ptr(token).to_string_lossy();
        let dir = CStr::from_ptr(resource_path).to_string_lossy().into_owned();
        let res = match load_resources_in(std::path::Path::new(&dir), &token, "instantiationToken")
        {
            Ok(r) => r,
            Err(e) => return report(&e),
        };
        if let Err(e) = check_interface(&res, FmiVersion::Fmi3, kind) {
            return report(&e);
        }
        match Instance::new(
            name.clone(),
            FmiVersion::Fmi3,
            kind,
            logger,
            res,
            logging_on != 0,
        ) {
            Ok(inst) => {
                inst.event(&format!(
                    "instantiated from {dir} ({})",
                    towsteer_fmi::discretisation(&inst.resources.settings)
                ));
                Box::into_raw(Box::new(inst)).cast::<c_void>()
            }
            Err(e) => report(&e.message),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// A new Model Exchange instance of the FMU whose resources are in `resource_path` (a directory
/// path), or NULL with the reason logged (the FMU does not declare Model Exchange, the token
/// does not match, the resources cannot be read).
///
/// # Safety
/// The strings are NULL or NUL-terminated; `log_message` is NULL or a valid callback.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    instance_environment: *mut c_void,
    log_message: Option<Fmi3LogMessage>,
) -> Fmi3Instance {
    let request = Request {
        kind: Kind::ModelExchange,
        func: "fmi3InstantiateModelExchange",
        instance_name,
        token: instantiation_token,
        resource_path,
        logging_on,
        environment: instance_environment,
        log_message,
    };
    instantiate(request, || Ok(()))
}

/// A new Co-Simulation instance, or NULL with the reason logged; `event_mode_used` must be
/// false (hasEventMode="false") and no intermediate variables can be required (no
/// intermediate update); an early return is never made.
///
/// # Safety
/// The strings are NULL or NUL-terminated; `required_intermediate_variables` holds
/// `n_required_intermediate_variables` entries; the callbacks are NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    _early_return_allowed: Fmi3Boolean,
    _required_intermediate_variables: *const Fmi3ValueReference,
    n_required_intermediate_variables: usize,
    instance_environment: *mut c_void,
    log_message: Option<Fmi3LogMessage>,
    _intermediate_update: Option<Fmi3IntermediateUpdate>,
) -> Fmi3Instance {
    let request = Request {
        kind: Kind::CoSimulation,
        func: "fmi3InstantiateCoSimulation",
        instance_name,
        token: instantiation_token,
        resource_path,
        logging_on,
        environment: instance_environment,
        log_message,
    };
    instantiate(request, || {
        if event_mode_used != 0 {
            return Err(
                "eventModeUsed must be false: this FMU has no event mode in \
                            Co-Simulation (hasEventMode=\"false\")"
                    .to_string(),
            );
        }
        if n_required_intermediate_variables != 0 {
            return Err(format!(
                    "{n_required_intermediate_variables} intermediate variables required, but \
                     this FMU provides no intermediate update (providesIntermediateUpdate=\"false\")"
                ));
        }
        Ok(())
    })
}

/// Scheduled Execution is not declared: NULL, with the reason logged.
///
/// # Safety
/// `instance_name` is NULL or NUL-terminated; `log_message` is NULL or a valid callback.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    instance_environment: *mut c_void,
    log_message: Option<Fmi3LogMessage>,
    _clock_update: Option<Fmi3ClockUpdate>,
    _lock_preemption: Option<Fmi3Preemption>,
    _unlock_preemption: Option<Fmi3Preemption>,
) -> Fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let name = if instance_name.is_null() {
            CString::default()
        } else {
            CStr::from_ptr(instance_name).to_owned()
        };
        let logger = log_message.map_or(Logger::None, |f| Logger::Fmi3(f, instance_environment));
        emit(
            logger,
            &name,
            FMI2_ERROR,
            "logStatusError",
            "fmi3InstantiateScheduledExecution: this FMU does not declare Scheduled Execution \
             (only Co-Simulation and Model Exchange)",
        );
    }));
    std::ptr::null_mut()
}

/// Frees an instance; NULL is a no-op.
///
/// # Safety
/// `instance` is NULL or an instance not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: Fmi3Instance) {
    super::instance::free(instance);
}

/// instantiated -> initialisation mode, with the start time (finite) and the stop time (not
/// before it) when defined. The tolerance is not used: the Co-Simulation step is exact and the
/// Model Exchange equations are explicit.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: Fmi3Instance,
    _tolerance_defined: Fmi3Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi3Boolean,
    stop_time: f64,
) -> Fmi3Status {
    guarded(instance, "fmi3EnterInitializationMode", |inst| {
        inst.require("fmi3EnterInitializationMode", &[Mode::Instantiated])?;
        if !start_time.is_finite() {
            return Err(fail(format!("startTime must be finite, got {start_time}")));
        }
        if stop_time_defined != 0 && (stop_time.is_nan() || stop_time < start_time) {
            return Err(fail(format!(
                "stopTime {stop_time} is before startTime {start_time}"
            )));
        }
        inst.start_time = start_time;
        inst.stop_time = (stop_time_defined != 0).then_some(stop_time);
        inst.time = start_time;
        inst.mode = Mode::Initialisation;
        Ok(FMI2_OK)
    })
}

/// initialisation mode -> event mode (Model Exchange) or step mode (Co-Simulation): builds the
/// model of the parameters and puts the plate at rest at the initial tip deflection.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: Fmi3Instance) -> Fmi3Status {
    guarded(instance, "fmi3ExitInitializationMode", |inst| {
        inst.require("fmi3ExitInitializationMode", &[Mode::Initialisation])?;
        inst.prepare()?;
        inst.mode = match inst.kind {
            Kind::CoSimulation => Mode::Step,
            Kind::ModelExchange => Mode::Event,
        };
        inst.event(&format!(
            "initialised: V = {} m/s, initial tip deflection {} m, t = {} s",
            inst.model.airspeed, inst.params.initial_tip_deflection, inst.time
        ));
        Ok(FMI2_OK)
    })
}

/// Model Exchange: continuous-time mode -> event mode. Co-Simulation has no event mode.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: Fmi3Instance) -> Fmi3Status {
    guarded(instance, "fmi3EnterEventMode", |inst| {
        inst.enter_event_mode("fmi3EnterEventMode")?;
        Ok(FMI2_OK)
    })
}

/// step, event or continuous-time mode -> terminated.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: Fmi3Instance) -> Fmi3Status {
    guarded(instance, "fmi3Terminate", |inst| {
        inst.terminate("fmi3Terminate")?;
        Ok(FMI2_OK)
    })
}

/// Any state -> instantiated, with the parameters and inputs at their start values.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: Fmi3Instance) -> Fmi3Status {
    guarded(instance, "fmi3Reset", |inst| {
        inst.reset()?;
        Ok(FMI2_OK)
    })
}

/// Saves the instance state (into `*state` if it already holds one, else a new one).
///
/// # Safety
/// `instance` is an instance; `state` is valid for one read and write, `*state` NULL or a
/// state of this instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: Fmi3Instance,
    state: *mut Fmi3FmuState,
) -> Fmi3Status {
    guarded(instance, "fmi3GetFMUState", |inst| {
        snapshot::save(inst, state)?;
        Ok(FMI2_OK)
    })
}

/// Restores a state saved by fmi3GetFMUState or fmi3DeserializeFMUState.
///
/// # Safety
/// `instance` is an instance; `state` is NULL or a live state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: Fmi3Instance,
    state: Fmi3FmuState,
) -> Fmi3Status {
    guarded(instance, "fmi3SetFMUState", |inst| {
        inst.restore(&snapshot::saved(state)?.clone())?;
        Ok(FMI2_OK)
    })
}

/// Frees a saved state and sets `*state` to NULL; a NULL `*state` is a no-op.
///
/// # Safety
/// `instance` is an instance; `state` is valid for one read and write, `*state` NULL or a live
/// state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: Fmi3Instance,
    state: *mut Fmi3FmuState,
) -> Fmi3Status {
    guarded(instance, "fmi3FreeFMUState", |_| {
        snapshot::free(state)?;
        Ok(FMI2_OK)
    })
}

/// The size in bytes of the serialised form of `state`.
///
/// # Safety
/// `instance` is an instance; `state` is NULL or a live state; `size` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: Fmi3Instance,
    state: Fmi3FmuState,
    size: *mut usize,
) -> Fmi3Status {
    guarded(instance, "fmi3SerializedFMUStateSize", |_| {
        let n = snapshot::saved(state)?.serialise().len();
        *size.as_mut().ok_or_else(|| fail("size is NULL"))? = n;
        Ok(FMI2_OK)
    })
}

/// Writes the serialised form of `state` into `serialized_state` (exactly `size` bytes, the
/// value of fmi3SerializedFMUStateSize).
///
/// # Safety
/// `instance` is an instance; `state` is NULL or a live state; `serialized_state` holds `size`
/// bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: Fmi3Instance,
    state: Fmi3FmuState,
    serialized_state: *mut u8,
    size: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3SerializeFMUState", |_| {
        snapshot::serialise_into(state, serialized_state, size)?;
        Ok(FMI2_OK)
    })
}

/// A state from its serialised form (into `*state` if it already holds one, else a new one);
/// free it with fmi3FreeFMUState.
///
/// # Safety
/// `instance` is an instance; `serialized_state` holds `size` bytes; `state` is valid for one
/// read and write.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: Fmi3Instance,
    serialized_state: *const u8,
    size: usize,
    state: *mut Fmi3FmuState,
) -> Fmi3Status {
    guarded(instance, "fmi3DeserializeFMUState", |inst| {
        snapshot::deserialise_into(inst, serialized_state, size, state)?;
        Ok(FMI2_OK)
    })
}
