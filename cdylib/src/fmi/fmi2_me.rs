//! The FMI 2.0 Model Exchange functions (FMI 2.0 section 3.2) and fmi2GetDirectionalDerivative,
//! thin wrappers of `me` and `derivatives`.

use super::exports::{guarded, in_slice, out_slice};
use super::instance::fail;
use super::types::*;

/// continuous-time mode -> event mode.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: Fmi2Component) -> Fmi2Status {
    guarded(c, "fmi2EnterEventMode", |inst| {
        inst.enter_event_mode("fmi2EnterEventMode")?;
        Ok(FMI2_OK)
    })
}

/// Event mode: nothing to update (no discrete states, no time events), all flags false.
///
/// # Safety
/// `c` is an instance; `info` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: Fmi2Component,
    info: *mut Fmi2EventInfo,
) -> Fmi2Status {
    guarded(c, "fmi2NewDiscreteStates", |inst| {
        let info = info.as_mut().ok_or_else(|| fail("fmi2EventInfo is NULL"))?;
        inst.update_discrete_states("fmi2NewDiscreteStates")?;
        *info = Fmi2EventInfo {
            new_discrete_states_needed: 0,
            terminate_simulation: 0,
            nominals_of_continuous_states_changed: 0,
            values_of_continuous_states_changed: 0,
            next_event_time_defined: 0,
            next_event_time: 0.0,
        };
        Ok(FMI2_OK)
    })
}

/// event mode -> continuous-time mode.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Fmi2Component) -> Fmi2Status {
    guarded(c, "fmi2EnterContinuousTimeMode", |inst| {
        inst.enter_continuous_time_mode("fmi2EnterContinuousTimeMode")?;
        Ok(FMI2_OK)
    })
}

/// Never asks for event mode and never terminates (completedIntegratorStepNotNeeded="true").
///
/// # Safety
/// `c` is an instance; the two pointers are valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: Fmi2Component,
    _no_set_fmu_state_prior_to_current_point: Fmi2Boolean,
    enter_event_mode: *mut Fmi2Boolean,
    terminate_simulation: *mut Fmi2Boolean,
) -> Fmi2Status {
    guarded(c, "fmi2CompletedIntegratorStep", |inst| {
        let enter = enter_event_mode
            .as_mut()
            .ok_or_else(|| fail("enterEventMode is NULL"))?;
        let terminate = terminate_simulation
            .as_mut()
            .ok_or_else(|| fail("terminateSimulation is NULL"))?;
        inst.completed_integrator_step("fmi2CompletedIntegratorStep")?;
        (*enter, *terminate) = (0, 0);
        Ok(FMI2_OK)
    })
}

/// Sets the time (finite).
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: Fmi2Component, time: f64) -> Fmi2Status {
    guarded(c, "fmi2SetTime", |inst| {
        inst.set_time("fmi2SetTime", time)?;
        Ok(FMI2_OK)
    })
}

/// Sets the continuous states x = [q; q'] (`nx` = 2 N M, every value finite).
///
/// # Safety
/// `c` is an instance; `x` holds `nx` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: Fmi2Component,
    x: *const f64,
    nx: usize,
) -> Fmi2Status {
    guarded(c, "fmi2SetContinuousStates", |inst| {
        inst.set_states("fmi2SetContinuousStates", in_slice(x, nx, "x")?)?;
        Ok(FMI2_OK)
    })
}

/// The derivatives [q'; q''] of the states at the current states and inputs.
///
/// # Safety
/// `c` is an instance; `derivatives` is valid for `nx` writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: Fmi2Component,
    derivatives: *mut f64,
    nx: usize,
) -> Fmi2Status {
    guarded(c, "fmi2GetDerivatives", |inst| {
        let out = out_slice(derivatives, nx, "derivatives")?;
        out.copy_from_slice(&inst.derivatives("fmi2GetDerivatives", nx)?);
        Ok(FMI2_OK)
    })
}

/// No event indicators (`ni` must be 0).
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: Fmi2Component,
    _event_indicators: *mut f64,
    ni: usize,
) -> Fmi2Status {
    guarded(c, "fmi2GetEventIndicators", |inst| {
        inst.event_indicators("fmi2GetEventIndicators", ni)?;
        Ok(FMI2_OK)
    })
}

/// The continuous states [q; q'].
///
/// # Safety
/// `c` is an instance; `x` is valid for `nx` writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: Fmi2Component,
    x: *mut f64,
    nx: usize,
) -> Fmi2Status {
    guarded(c, "fmi2GetContinuousStates", |inst| {
        let out = out_slice(x, nx, "x")?;
        out.copy_from_slice(&inst.states("fmi2GetContinuousStates", nx)?);
        Ok(FMI2_OK)
    })
}

/// The nominal values of the states (those of the model description).
///
/// # Safety
/// `c` is an instance; `x_nominal` is valid for `nx` writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: Fmi2Component,
    x_nominal: *mut f64,
    nx: usize,
) -> Fmi2Status {
    guarded(c, "fmi2GetNominalsOfContinuousStates", |inst| {
        let out = out_slice(x_nominal, nx, "x_nominal")?;
        out.copy_from_slice(&inst.nominals("fmi2GetNominalsOfContinuousStates", nx)?);
        Ok(FMI2_OK)
    })
}

/// Model Exchange: the directional derivative of the unknowns (state derivatives, continuous
/// outputs) with respect to the knowns (states, inputs) from the exact linear system
/// (providesDirectionalDerivative="true" in ModelExchange). Co-Simulation: not provided
/// (providesDirectionalDerivative="false"), fmi2Error with the state unchanged.
///
/// # Safety
/// `c` is an instance; the arrays hold the lengths given.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    v_unknown_ref: *const Fmi2ValueReference,
    n_unknown: usize,
    v_known_ref: *const Fmi2ValueReference,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> Fmi2Status {
    guarded(c, "fmi2GetDirectionalDerivative", |inst| {
        inst.directional_available()?;
        let unknowns = in_slice(v_unknown_ref, n_unknown, "vUnknown_ref")?;
        let knowns = in_slice(v_known_ref, n_known, "vKnown_ref")?;
        let seed = in_slice(dv_known, n_known, "dvKnown")?;
        let out = out_slice(dv_unknown, n_unknown, "dvUnknown")?;
        let d = inst.directional_derivative(unknowns, knowns, seed)?;
        if d.len() != out.len() {
            return Err(fail(format!(
                "internal: {} sensitivities for {} unknowns",
                d.len(),
                out.len()
            )));
        }
        out.copy_from_slice(&d);
        Ok(FMI2_OK)
    })
}
