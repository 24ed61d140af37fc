//! The panic boundary of the exports and the FMI 2.0 functions common to both interface
//! types and those of Co-Simulation (the FMU-state ones are in `snapshot`, those of Model
//! Exchange in `fmi2_me`).

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::instance::{
    check_interface, emit, fail, load_resources, unsupported, Failure, Instance, Kind, Logger, Mode,
};
use super::types::*;
use crate::boundary::panic_message;
use towsteer_fmi::FmiVersion;

/// Runs `f` on the instance `c` inside the panic boundary. A failure is logged, returns
/// fmi2Error (fmi3Error: the same code) and (unless the function is merely unsupported) puts the
/// instance in the error state (in FMI 3.0: Terminated after an error).
///
/// # Safety
/// `c` is NULL or an instance from fmi2Instantiate not yet freed.
pub(super) unsafe fn guarded(
    c: Fmi2Component,
    func: &str,
    f: impl FnOnce(&mut Instance) -> Result<Fmi2Status, Failure>,
) -> Fmi2Status {
    let Some(inst) = c.cast::<Instance>().as_mut() else {
        return FMI2_ERROR;
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // An FMI 2.0 function on an FMI 3.0 instance (or the reverse) is the host's mistake.
        if !func.starts_with(inst.prefix()) {
            return Err(fail(format!(
                "{func} called on an instance created by {}Instantiate...: use the {} functions",
                inst.prefix(),
                inst.prefix()
            )));
        }
        f(&mut *inst)
    }));
    let failure = match result {
        Ok(Ok(status)) => return status,
        Ok(Err(e)) => e,
        Err(payload) => fail(format!(
            "internal error (panic): {}",
            panic_message(&*payload)
        )),
    };
    // The logger is the host's C code; logging cannot unwind, but keep the boundary whole.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if failure.enters_error {
            inst.mode = Mode::Error;
        }
        inst.log(
            FMI2_ERROR,
            "logStatusError",
            &format!("{func}: {}", failure.message),
        );
    }));
    FMI2_ERROR
}

/// # Safety
/// `p` is NULL or valid for `n` reads.
pub(super) unsafe fn in_slice<'a, T>(
    p: *const T,
    n: usize,
    what: &str,
) -> Result<&'a [T], Failure> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(fail(format!("{what} is NULL but its length is {n}")));
    }
    Ok(std::slice::from_raw_parts(p, n))
}

/// # Safety
/// `p` is NULL or valid for `n` writes.
pub(super) unsafe fn out_slice<'a, T>(
    p: *mut T,
    n: usize,
    what: &str,
) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(fail(format!("{what} is NULL but its length is {n}")));
    }
    Ok(std::slice::from_raw_parts_mut(p, n))
}

/// "default": the standard FMI 2.0 types (double, int, const char*, ...).
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// "2.0".
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// Switches debug logging of the categories (all when `n_categories` is 0) on or off. Errors
/// (logStatusError) are always logged.
///
/// # Safety
/// `c` is an instance; `categories` holds `n_categories` NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n_categories: usize,
    categories: *const *const c_char,
) -> Fmi2Status {
    guarded(c, "fmi2SetDebugLogging", |inst| {
        let list = in_slice(categories, n_categories, "categories")?;
        super::fmi3::set_debug_logging(inst, logging_on != 0, list)
    })
}

/// A new instance of the FMU whose resources are at `fmu_resource_location` (a file URI), of
/// the interface type `fmu_type` (fmi2ModelExchange = 0, fmi2CoSimulation = 1) that the FMU
/// declares; NULL, with the reason logged, when it does not declare it, the GUID does not match
/// the resources, or they cannot be read.
///
/// # Safety
/// The strings are NULL or NUL-terminated; `functions` is NULL or a valid
/// fmi2CallbackFunctions.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: Fmi2Type,
    fmu_guid: *const c_char,
    fmu_resource_location: *const c_char,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let functions = functions.as_ref();
        let name = if instance_name.is_null() {
            CString::default()
        } else {
            CStr::from_ptr(instance_name).to_owned()
        };
        let logger = functions
            .and_then(|f| f.logger.map(|l| Logger::Fmi2(l, f.component_environment)))
            .unwrap_or(Logger::None);
        let report = |message: &str| {
            emit(
                logger,
                &name,
                FMI2_ERROR,
                "logStatusError",
                &format!("fmi2Instantiate: {message}"),
            );
            std::ptr::null_mut()
        };
        if functions.is_none() {
            return std::ptr::null_mut();
        }
        if instance_name.is_null() || name.as_bytes().is_empty() {
            return report("instanceName must be a non-empty string");
        }
        let kind = match fmu_type {
            0 => Kind::ModelExchange,
            1 => Kind::CoSimulation,
            other => {
                return report(&format!(
                    "fmuType {other} is not an fmi2Type (fmi2ModelExchange = 0, \
                     fmi2CoSimulation = 1)"
                ))
            }
        };
        if fmu_guid.is_null() || fmu_resource_location.is_null() {
            return report("fmuGUID and fmuResourceLocation must not be NULL");
        }
        let given = CStr::from_ptr(fmu_guid).to_string_lossy();
        let location = CStr::from_ptr(fmu_resource_location).to_string_lossy();
        let res = match load_resources(&location, &given) {
            Ok(r) => r,
            Err(e) => return report(&e),
        };
        if let Err(e) = check_interface(&res, FmiVersion::Fmi2, kind) {
            return report(&format!("fmuType {fmu_type}: {e}"));
        }
        match Instance::new(
            name.clone(),
            FmiVersion::Fmi2,
            kind,
            logger,
            res,
            logging_on != 0,
        ) {
            Ok(inst) => {
                inst.event(&format!(
                    "instantiated from {location} ({})",
                    towsteer_fmi::discretisation(&inst.resources.settings)
                ));
                Box::into_raw(Box::new(inst)).cast::<c_void>()
            }
            Err(e) => report(&e.message),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// Frees an instance; NULL is a no-op.
///
/// # Safety
/// `c` is NULL or an instance from fmi2Instantiate not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    super::instance::free(c);
}

/// Sets the start time (finite; a stop time, if given, not before it). The tolerance is not
/// used: the step is exact.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Fmi2Status {
    guarded(c, "fmi2SetupExperiment", |inst| {
        inst.require("fmi2SetupExperiment", &[Mode::Instantiated])?;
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
        Ok(FMI2_OK)
    })
}

/// instantiated -> initialisation mode.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    guarded(c, "fmi2EnterInitializationMode", |inst| {
        inst.require("fmi2EnterInitializationMode", &[Mode::Instantiated])?;
        inst.mode = Mode::Initialisation;
        Ok(FMI2_OK)
    })
}

/// initialisation mode -> step mode (Co-Simulation) or event mode (Model Exchange): builds the
/// model of the parameters and puts the plate at rest at the initial tip deflection.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    guarded(c, "fmi2ExitInitializationMode", |inst| {
        inst.require("fmi2ExitInitializationMode", &[Mode::Initialisation])?;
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

/// step mode (Co-Simulation), event or continuous-time mode (Model Exchange) -> terminated.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    guarded(c, "fmi2Terminate", |inst| {
        inst.terminate("fmi2Terminate")?;
        Ok(FMI2_OK)
    })
}

/// Any state -> instantiated, with the parameters and inputs at their start values.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    guarded(c, "fmi2Reset", |inst| {
        inst.reset()?;
        Ok(FMI2_OK)
    })
}

/// Reads Real variables: allowed from initialisation mode on (and in the error state, for
/// diagnosis).
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut f64,
) -> Fmi2Status {
    guarded(c, "fmi2GetReal", |inst| {
        inst.require(
            "fmi2GetReal",
            &[
                Mode::Initialisation,
                Mode::Step,
                Mode::Event,
                Mode::ContinuousTime,
                Mode::Terminated,
                Mode::Error,
            ],
        )?;
        let vr = in_slice(vr, nvr, "vr")?;
        let value = out_slice(value, nvr, "value")?;
        let values = inst.read_all(vr)?;
        value.copy_from_slice(&values);
        Ok(FMI2_OK)
    })
}

/// Sets Real variables: parameters and inputs before the end of the initialisation, inputs in
/// step mode (Co-Simulation) and in event and continuous-time mode (Model Exchange). Every
/// value must be finite and in range; on error none is set.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const f64,
) -> Fmi2Status {
    guarded(c, "fmi2SetReal", |inst| {
        inst.require(
            "fmi2SetReal",
            &[
                Mode::Instantiated,
                Mode::Initialisation,
                Mode::Step,
                Mode::Event,
                Mode::ContinuousTime,
            ],
        )?;
        let vr = in_slice(vr, nvr, "vr")?;
        let value = in_slice(value, nvr, "value")?;
        inst.write_all(vr, value)?;
        Ok(FMI2_OK)
    })
}

pub(super) fn no_variables(kind: &str, vr: &[Fmi2ValueReference]) -> Result<Fmi2Status, Failure> {
    match vr.first() {
        None => Ok(FMI2_OK),
        Some(r) => Err(fail(format!(
            "unknown value reference {r}: this FMU has no {kind} variables (all are Real)"
        ))),
    }
}

/// This FMU has no Integer variables: fmi2Error for any value reference.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut c_int,
) -> Fmi2Status {
    guarded(c, "fmi2GetInteger", |_| {
        no_variables("Integer", in_slice(vr, nvr, "vr")?)
    })
}

/// This FMU has no Boolean variables: fmi2Error for any value reference.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut Fmi2Boolean,
) -> Fmi2Status {
    guarded(c, "fmi2GetBoolean", |_| {
        no_variables("Boolean", in_slice(vr, nvr, "vr")?)
    })
}

/// This FMU has no String variables: fmi2Error for any value reference.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut *const c_char,
) -> Fmi2Status {
    guarded(c, "fmi2GetString", |_| {
        no_variables("String", in_slice(vr, nvr, "vr")?)
    })
}

/// This FMU has no Integer variables: fmi2Error for any value reference.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const c_int,
) -> Fmi2Status {
    guarded(c, "fmi2SetInteger", |_| {
        no_variables("Integer", in_slice(vr, nvr, "vr")?)
    })
}

/// This FMU has no Boolean variables: fmi2Error for any value reference.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const Fmi2Boolean,
) -> Fmi2Status {
    guarded(c, "fmi2SetBoolean", |_| {
        no_variables("Boolean", in_slice(vr, nvr, "vr")?)
    })
}

/// This FMU has no String variables: fmi2Error for any value reference.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const *const c_char,
) -> Fmi2Status {
    guarded(c, "fmi2SetString", |_| {
        no_variables("String", in_slice(vr, nvr, "vr")?)
    })
}

/// Not provided (canInterpolateInputs="false": inputs are held over each step): fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Fmi2Status {
    guarded(c, "fmi2SetRealInputDerivatives", |_| {
        Err(unsupported(
            "not provided by this FMU (canInterpolateInputs=\"false\": inputs are held over \
             each communication step)",
        ))
    })
}

/// Not provided (maxOutputDerivativeOrder="0"): fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Fmi2Status {
    guarded(c, "fmi2GetRealOutputDerivatives", |_| {
        Err(unsupported(
            "not provided by this FMU (maxOutputDerivativeOrder=\"0\")",
        ))
    })
}

/// Advances by `communication_step_size` (positive) from `current_communication_point` (the
/// end of the last step) with the inputs held: exact for the linear system.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: Fmi2Boolean,
) -> Fmi2Status {
    guarded(c, "fmi2DoStep", |inst| {
        inst.require("fmi2DoStep", &[Mode::Step])?;
        if inst.kind != Kind::CoSimulation {
            return Err(fail(
                "fmi2DoStep is a Co-Simulation function; this instance is Model Exchange",
            ));
        }
        inst.do_step(current_communication_point, communication_step_size)?;
        Ok(FMI2_OK)
    })
}

/// Not provided (canRunAsynchronuously="false": fmi2DoStep never returns fmi2Pending):
/// fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    guarded(c, "fmi2CancelStep", |_| {
        Err(unsupported(
            "no step to cancel: fmi2DoStep is synchronous and never returns fmi2Pending",
        ))
    })
}

pub(super) fn no_status(func: &str, kind: Fmi2StatusKind) -> Failure {
    unsupported(format!(
        "status kind {kind} is not available from {func} (fmi2DoStep is synchronous; \
         available: fmi2GetRealStatus(fmi2LastSuccessfulTime = 2), \
         fmi2GetBooleanStatus(fmi2Terminated = 3))"
    ))
}

/// Not provided (fmi2DoStep is synchronous): fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    _value: *mut Fmi2Status,
) -> Fmi2Status {
    guarded(c, "fmi2GetStatus", |_| {
        Err(no_status("fmi2GetStatus", kind))
    })
}

/// fmi2LastSuccessfulTime (2): the time at the end of the last successful step.
///
/// # Safety
/// `c` is an instance; `value` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut f64,
) -> Fmi2Status {
    guarded(c, "fmi2GetRealStatus", |inst| {
        if kind != 2 {
            return Err(no_status("fmi2GetRealStatus", kind));
        }
        *value.as_mut().ok_or_else(|| fail("value is NULL"))? = inst.time;
        Ok(FMI2_OK)
    })
}

/// Not provided (there are no Integer statuses): fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    _value: *mut c_int,
) -> Fmi2Status {
    guarded(c, "fmi2GetIntegerStatus", |_| {
        Err(no_status("fmi2GetIntegerStatus", kind))
    })
}

/// fmi2Terminated (3): always fmi2False, the slave never asks to stop.
///
/// # Safety
/// `c` is an instance; `value` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    guarded(c, "fmi2GetBooleanStatus", |_| {
        if kind != 3 {
            return Err(no_status("fmi2GetBooleanStatus", kind));
        }
        *value.as_mut().ok_or_else(|| fail("value is NULL"))? = 0;
        Ok(FMI2_OK)
    })
}

/// Not provided (fmi2PendingStatus needs asynchronous steps): fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    _value: *mut *const c_char,
) -> Fmi2Status {
    guarded(c, "fmi2GetStringStatus", |_| {
        Err(no_status("fmi2GetStringStatus", kind))
    })
}
