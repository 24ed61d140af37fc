//! FMI 3.0 Model Exchange (section 3.2), Co-Simulation (section 4.2), the event mode and the
//! partial derivatives, thin wrappers of `me`, `derivatives` and `Instance::do_step`.

use super::super::exports::{guarded, in_slice, out_slice};
use super::super::instance::{fail, unsupported, Kind, Mode};
use super::super::types::*;

/// Writes `value` through the host's pointer `p`, or fails naming it.
///
/// # Safety
/// `p` is NULL or valid for one write.
unsafe fn put<T>(p: *mut T, value: T, name: &str) -> Result<(), super::super::instance::Failure> {
    p.as_mut()
        .map(|slot| *slot = value)
        .ok_or_else(|| fail(format!("{name} is NULL")))
}

/// Does nothing (providesEvaluateDiscreteStates="false": FMI 3.0 section 2.3.5 says the
/// function is then ignored); allowed in event mode of Model Exchange.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: Fmi3Instance) -> Fmi3Status {
    guarded(instance, "fmi3EvaluateDiscreteStates", |inst| {
        inst.update_discrete_states("fmi3EvaluateDiscreteStates")?;
        Ok(FMI2_OK)
    })
}

/// Event mode: nothing to update (no discrete states, no time events), every flag false.
///
/// # Safety
/// `instance` is an instance; every pointer is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: Fmi3Instance,
    discrete_states_need_update: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    nominals_of_continuous_states_changed: *mut Fmi3Boolean,
    values_of_continuous_states_changed: *mut Fmi3Boolean,
    next_event_time_defined: *mut Fmi3Boolean,
    next_event_time: *mut f64,
) -> Fmi3Status {
    guarded(instance, "fmi3UpdateDiscreteStates", |inst| {
        inst.update_discrete_states("fmi3UpdateDiscreteStates")?;
        put(discrete_states_need_update, 0, "discreteStatesNeedUpdate")?;
        put(terminate_simulation, 0, "terminateSimulation")?;
        put(
            nominals_of_continuous_states_changed,
            0,
            "nominalsOfContinuousStatesChanged",
        )?;
        put(
            values_of_continuous_states_changed,
            0,
            "valuesOfContinuousStatesChanged",
        )?;
        put(next_event_time_defined, 0, "nextEventTimeDefined")?;
        put(next_event_time, 0.0, "nextEventTime")?;
        Ok(FMI2_OK)
    })
}

/// event mode -> continuous-time mode.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: Fmi3Instance) -> Fmi3Status {
    guarded(instance, "fmi3EnterContinuousTimeMode", |inst| {
        inst.enter_continuous_time_mode("fmi3EnterContinuousTimeMode")?;
        Ok(FMI2_OK)
    })
}

/// Never asks for event mode and never terminates (needsCompletedIntegratorStep="false").
///
/// # Safety
/// `instance` is an instance; the two pointers are valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: Fmi3Instance,
    _no_set_fmu_state_prior_to_current_point: Fmi3Boolean,
    enter_event_mode: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
) -> Fmi3Status {
    guarded(instance, "fmi3CompletedIntegratorStep", |inst| {
        inst.completed_integrator_step("fmi3CompletedIntegratorStep")?;
        put(enter_event_mode, 0, "enterEventMode")?;
        put(terminate_simulation, 0, "terminateSimulation")?;
        Ok(FMI2_OK)
    })
}

/// Sets the time (finite).
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(instance: Fmi3Instance, time: f64) -> Fmi3Status {
    guarded(instance, "fmi3SetTime", |inst| {
        inst.set_time("fmi3SetTime", time)?;
        Ok(FMI2_OK)
    })
}

/// Sets the continuous states [q; q'] (2 N M values, every one finite).
///
/// # Safety
/// `instance` is an instance; `continuous_states` holds `n` values.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: Fmi3Instance,
    continuous_states: *const f64,
    n: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3SetContinuousStates", |inst| {
        inst.set_states(
            "fmi3SetContinuousStates",
            in_slice(continuous_states, n, "continuousStates")?,
        )?;
        Ok(FMI2_OK)
    })
}

/// The derivatives [q'; q''] of the states at the current states and inputs.
///
/// # Safety
/// `instance` is an instance; `derivatives` is valid for `n` writes.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: Fmi3Instance,
    derivatives: *mut f64,
    n: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetContinuousStateDerivatives", |inst| {
        let d = inst.derivatives("fmi3GetContinuousStateDerivatives", n)?;
        out_slice(derivatives, n, "derivatives")?.copy_from_slice(&d);
        Ok(FMI2_OK)
    })
}

/// No event indicators (`n` must be 0).
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: Fmi3Instance,
    _event_indicators: *mut f64,
    n: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetEventIndicators", |inst| {
        inst.event_indicators("fmi3GetEventIndicators", n)?;
        Ok(FMI2_OK)
    })
}

/// The continuous states [q; q'].
///
/// # Safety
/// `instance` is an instance; `continuous_states` is valid for `n` writes.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: Fmi3Instance,
    continuous_states: *mut f64,
    n: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetContinuousStates", |inst| {
        let x = inst.states("fmi3GetContinuousStates", n)?;
        out_slice(continuous_states, n, "continuousStates")?.copy_from_slice(&x);
        Ok(FMI2_OK)
    })
}

/// The nominal values of the states (those of the model description's `nominal`).
///
/// # Safety
/// `instance` is an instance; `nominals` is valid for `n` writes.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: Fmi3Instance,
    nominals: *mut f64,
    n: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetNominalsOfContinuousStates", |inst| {
        let v = inst.nominals("fmi3GetNominalsOfContinuousStates", n)?;
        out_slice(nominals, n, "nominals")?.copy_from_slice(&v);
        Ok(FMI2_OK)
    })
}

/// 0: the FMU has no event indicators (Model Exchange only).
///
/// # Safety
/// `instance` is an instance; `n` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: Fmi3Instance,
    n: *mut usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetNumberOfEventIndicators", |inst| {
        if inst.kind != Kind::ModelExchange {
            return Err(fail(
                "fmi3GetNumberOfEventIndicators is a Model Exchange function; this instance is \
                 Co-Simulation",
            ));
        }
        put(n, 0, "nEventIndicators")?;
        Ok(FMI2_OK)
    })
}

/// 2 N M: q and q' (Model Exchange only).
///
/// # Safety
/// `instance` is an instance; `n` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: Fmi3Instance,
    n: *mut usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetNumberOfContinuousStates", |inst| {
        let (_, states) = towsteer_fmi::sizes(&inst.resources);
        inst.check_state_count("fmi3GetNumberOfContinuousStates", states)?;
        put(n, states, "nContinuousStates")?;
        Ok(FMI2_OK)
    })
}

/// Co-Simulation without event mode (hasEventMode="false") never is in event mode: fmi3Error.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: Fmi3Instance) -> Fmi3Status {
    guarded(instance, "fmi3EnterStepMode", |inst| {
        Err(fail(format!(
            "fmi3EnterStepMode leaves event mode, which this FMU does not have in \
             Co-Simulation (hasEventMode=\"false\"; the state is {})",
            inst.mode.name()
        )))
    })
}

/// Not provided (maxOutputDerivativeOrder="0"): fmi3Error, the instance unchanged.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: Fmi3Instance,
    _value_references: *const Fmi3ValueReference,
    _n_value_references: usize,
    _orders: *const i32,
    _values: *mut f64,
    _n_values: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetOutputDerivatives", |_| {
        Err(unsupported(
            "not provided by this FMU (maxOutputDerivativeOrder=\"0\")",
        ))
    })
}

/// Advances by `communication_step_size` (positive) from `current_communication_point` (the
/// end of the last step) with the inputs held: exact for the linear system. Never asks for
/// event handling, never terminates, never returns early; `*last_successful_time` is the time
/// reached.
///
/// # Safety
/// `instance` is an instance; the four pointers are valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: Fmi3Instance,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: Fmi3Boolean,
    event_handling_needed: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    early_return: *mut Fmi3Boolean,
    last_successful_time: *mut f64,
) -> Fmi3Status {
    guarded(instance, "fmi3DoStep", |inst| {
        if inst.kind != Kind::CoSimulation {
            return Err(fail(
                "fmi3DoStep is a Co-Simulation function; this instance is Model Exchange",
            ));
        }
        inst.require("fmi3DoStep", &[Mode::Step])?;
        for (p, name) in [
            (event_handling_needed, "eventHandlingNeeded"),
            (terminate_simulation, "terminateSimulation"),
            (early_return, "earlyReturn"),
        ] {
            put(p, 0, name)?;
        }
        let result = inst.do_step(current_communication_point, communication_step_size);
        put(last_successful_time, inst.time, "lastSuccessfulTime")?;
        result?;
        Ok(FMI2_OK)
    })
}

/// Scheduled Execution is not declared: fmi3Error.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    instance: Fmi3Instance,
    _clock_reference: Fmi3ValueReference,
    _activation_time: f64,
) -> Fmi3Status {
    guarded(instance, "fmi3ActivateModelPartition", |_| {
        Err(fail(
            "this FMU does not declare Scheduled Execution (no model partitions)",
        ))
    })
}

/// Model Exchange: the directional derivative of the unknowns (state derivatives, continuous
/// outputs, arrays serialised row-major) with respect to the knowns (the state arrays q and
/// q_dot, the inputs) from the exact linear system (providesDirectionalDerivatives="true").
/// Co-Simulation: not provided, fmi3Error with the instance unchanged.
///
/// # Safety
/// `instance` is an instance; the arrays hold the lengths given.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: Fmi3Instance,
    unknowns: *const Fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const Fmi3ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetDirectionalDerivative", |inst| {
        inst.directional_available()?;
        let unknowns = in_slice(unknowns, n_unknowns, "unknowns")?;
        let knowns = in_slice(knowns, n_knowns, "knowns")?;
        let seed = in_slice(seed, n_seed, "seed")?;
        let d = inst.directional_derivative(unknowns, knowns, seed)?;
        if d.len() != n_sensitivity {
            return Err(fail(format!(
                "nSensitivity is {n_sensitivity} but the unknowns have {} values",
                d.len()
            )));
        }
        out_slice(sensitivity, n_sensitivity, "sensitivity")?.copy_from_slice(&d);
        Ok(FMI2_OK)
    })
}

/// Not provided (providesAdjointDerivatives="false"): fmi3Error, the instance unchanged.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: Fmi3Instance,
    _unknowns: *const Fmi3ValueReference,
    _n_unknowns: usize,
    _knowns: *const Fmi3ValueReference,
    _n_knowns: usize,
    _seed: *const f64,
    _n_seed: usize,
    _sensitivity: *mut f64,
    _n_sensitivity: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetAdjointDerivative", |_| {
        Err(unsupported(
            "not provided by this FMU (providesAdjointDerivatives=\"false\"; \
             fmi3GetDirectionalDerivative is, in Model Exchange)",
        ))
    })
}
