//! FMI 3.0 getters and setters: Float64 (scalars and the arrays, serialised row-major and
//! concatenated, FMI 3.0 section 2.2.6), and the types, clocks, intervals, shifts and
//! dependencies this FMU has none of.

use std::ffi::c_char;

use super::super::exports::{guarded, in_slice, out_slice};
use super::super::instance::{fail, unsupported, Failure, Mode};
use super::super::types::*;

/// Reads Float64 variables, scalars and arrays: `n_values` must be the number of their values.
/// Allowed from the initialisation on (and after an error, for diagnosis); in the state
/// instantiated only the parameters and inputs (their start values or the values set).
///
/// # Safety
/// `instance` is an instance; `value_references` holds `n_value_references` entries and
/// `values` `n_values`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: Fmi3Instance,
    value_references: *const Fmi3ValueReference,
    n_value_references: usize,
    values: *mut f64,
    n_values: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetFloat64", |inst| {
        let vrs = in_slice(value_references, n_value_references, "valueReferences")?;
        if inst.mode == Mode::Instantiated {
            for &vr in vrs {
                let v = inst.variable(vr)?;
                if v.start.is_none() {
                    return Err(fail(format!(
                        "{} (value reference {vr}) is computed from the initialisation on: \
                         call fmi3EnterInitializationMode first (in the state instantiated only \
                         the parameters and inputs can be read)",
                        v.name
                    )));
                }
            }
        }
        let got = inst.read_all(vrs)?;
        if got.len() != n_values {
            return Err(fail(format!(
                "nValues is {n_values} but the {} variables have {} values",
                vrs.len(),
                got.len()
            )));
        }
        out_slice(values, n_values, "values")?.copy_from_slice(&got);
        Ok(FMI2_OK)
    })
}

/// Sets Float64 variables: parameters and inputs before the end of the initialisation, inputs
/// in step mode (Co-Simulation) and in event and continuous-time mode (Model Exchange). All are
/// scalars: `n_values` must equal `n_value_references`. Every value must be finite and in
/// range; on error none is set.
///
/// # Safety
/// `instance` is an instance; `value_references` holds `n_value_references` entries and
/// `values` `n_values`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: Fmi3Instance,
    value_references: *const Fmi3ValueReference,
    n_value_references: usize,
    values: *const f64,
    n_values: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3SetFloat64", |inst| {
        inst.require(
            "fmi3SetFloat64",
            &[
                Mode::Instantiated,
                Mode::Initialisation,
                Mode::Step,
                Mode::Event,
                Mode::ContinuousTime,
            ],
        )?;
        let vrs = in_slice(value_references, n_value_references, "valueReferences")?;
        let mut expected = 0;
        for &vr in vrs {
            expected += inst.variable(vr)?.len();
        }
        if expected != n_values {
            return Err(fail(format!(
                "nValues is {n_values} but the {} variables have {expected} values",
                vrs.len()
            )));
        }
        let values = in_slice(values, n_values, "values")?;
        inst.write_all(vrs, values)?;
        Ok(FMI2_OK)
    })
}

fn none_of(kind: &str, vrs: &[Fmi3ValueReference]) -> Result<Fmi3Status, Failure> {
    match vrs.first() {
        None => Ok(FMI2_OK),
        Some(r) => Err(fail(format!(
            "unknown value reference {r}: this FMU has no {kind} variables (all are Float64)"
        ))),
    }
}

macro_rules! none_of_type {
    ($get:ident, $set:ident, $t:ty, $kind:literal) => {
        #[doc = concat!("This FMU has no ", $kind, " variables: fmi3Error for any value reference.")]
        ///
        /// # Safety
        /// `instance` is an instance; `value_references` holds `n_value_references` entries.
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: Fmi3Instance,
            value_references: *const Fmi3ValueReference,
            n_value_references: usize,
            _values: *mut $t,
            _n_values: usize,
        ) -> Fmi3Status {
            guarded(instance, stringify!($get), |_| {
                none_of($kind, in_slice(value_references, n_value_references, "valueReferences")?)
            })
        }

        #[doc = concat!("This FMU has no ", $kind, " variables: fmi3Error for any value reference.")]
        ///
        /// # Safety
        /// `instance` is an instance; `value_references` holds `n_value_references` entries.
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: Fmi3Instance,
            value_references: *const Fmi3ValueReference,
            n_value_references: usize,
            _values: *const $t,
            _n_values: usize,
        ) -> Fmi3Status {
            guarded(instance, stringify!($set), |_| {
                none_of($kind, in_slice(value_references, n_value_references, "valueReferences")?)
            })
        }
    };
}

none_of_type!(fmi3GetFloat32, fmi3SetFloat32, f32, "Float32");
none_of_type!(fmi3GetInt8, fmi3SetInt8, i8, "Int8");
none_of_type!(fmi3GetUInt8, fmi3SetUInt8, u8, "UInt8");
none_of_type!(fmi3GetInt16, fmi3SetInt16, i16, "Int16");
none_of_type!(fmi3GetUInt16, fmi3SetUInt16, u16, "UInt16");
none_of_type!(fmi3GetInt32, fmi3SetInt32, i32, "Int32");
none_of_type!(fmi3GetUInt32, fmi3SetUInt32, u32, "UInt32");
none_of_type!(fmi3GetInt64, fmi3SetInt64, i64, "Int64");
none_of_type!(fmi3GetUInt64, fmi3SetUInt64, u64, "UInt64");
none_of_type!(fmi3GetBoolean, fmi3SetBoolean, Fmi3Boolean, "Boolean");
none_of_type!(fmi3GetString, fmi3SetString, *const c_char, "String");

/// This FMU has no Binary variables: fmi3Error for any value reference.
///
/// # Safety
/// `instance` is an instance; `value_references` holds `n_value_references` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: Fmi3Instance,
    value_references: *const Fmi3ValueReference,
    n_value_references: usize,
    _value_sizes: *mut usize,
    _values: *mut *const u8,
    _n_values: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetBinary", |_| {
        none_of(
            "Binary",
            in_slice(value_references, n_value_references, "valueReferences")?,
        )
    })
}

/// This FMU has no Binary variables: fmi3Error for any value reference.
///
/// # Safety
/// `instance` is an instance; `value_references` holds `n_value_references` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: Fmi3Instance,
    value_references: *const Fmi3ValueReference,
    n_value_references: usize,
    _value_sizes: *const usize,
    _values: *const *const u8,
    _n_values: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3SetBinary", |_| {
        none_of(
            "Binary",
            in_slice(value_references, n_value_references, "valueReferences")?,
        )
    })
}

/// This FMU has no clocks: fmi3Error for any value reference.
///
/// # Safety
/// `instance` is an instance; `value_references` holds `n_value_references` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: Fmi3Instance,
    value_references: *const Fmi3ValueReference,
    n_value_references: usize,
    _values: *mut Fmi3Boolean,
) -> Fmi3Status {
    guarded(instance, "fmi3GetClock", |_| {
        none_of(
            "Clock",
            in_slice(value_references, n_value_references, "valueReferences")?,
        )
    })
}

/// This FMU has no clocks: fmi3Error for any value reference.
///
/// # Safety
/// `instance` is an instance; `value_references` holds `n_value_references` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: Fmi3Instance,
    value_references: *const Fmi3ValueReference,
    n_value_references: usize,
    _values: *const Fmi3Boolean,
) -> Fmi3Status {
    guarded(instance, "fmi3SetClock", |_| {
        none_of(
            "Clock",
            in_slice(value_references, n_value_references, "valueReferences")?,
        )
    })
}

fn no_clocks() -> Failure {
    unsupported("this FMU has no clocks (so no intervals or shifts)")
}

macro_rules! clock_query {
    ($name:ident, $($arg:ident: $t:ty),*) => {
        /// This FMU has no clocks: fmi3Error, the instance unchanged.
        ///
        /// # Safety
        /// `instance` is an instance.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance: Fmi3Instance,
            _value_references: *const Fmi3ValueReference,
            _n_value_references: usize,
            $($arg: $t),*
        ) -> Fmi3Status {
            guarded(instance, stringify!($name), |_| Err(no_clocks()))
        }
    };
}

clock_query!(fmi3GetIntervalDecimal, _intervals: *mut f64, _qualifiers: *mut Fmi3IntervalQualifier);
clock_query!(fmi3GetIntervalFraction, _counters: *mut u64, _resolutions: *mut u64, _qualifiers: *mut Fmi3IntervalQualifier);
clock_query!(fmi3GetShiftDecimal, _shifts: *mut f64);
clock_query!(fmi3GetShiftFraction, _counters: *mut u64, _resolutions: *mut u64);
clock_query!(fmi3SetIntervalDecimal, _intervals: *const f64);
clock_query!(fmi3SetIntervalFraction, _counters: *const u64, _resolutions: *const u64);
clock_query!(fmi3SetShiftDecimal, _shifts: *const f64);
clock_query!(fmi3SetShiftFraction, _counters: *const u64, _resolutions: *const u64);

/// Not provided (providesPerElementDependencies="false": the dependencies are those of
/// ModelStructure): fmi3Error, the instance unchanged.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: Fmi3Instance,
    _value_reference: Fmi3ValueReference,
    _n_dependencies: *mut usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetNumberOfVariableDependencies", |_| {
        Err(unsupported(
            "not provided (providesPerElementDependencies=\"false\"): the dependencies are \
             those of the ModelStructure",
        ))
    })
}

/// Not provided (providesPerElementDependencies="false"): fmi3Error, the instance unchanged.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: Fmi3Instance,
    _dependent: Fmi3ValueReference,
    _element_indices_of_dependent: *mut usize,
    _independents: *mut Fmi3ValueReference,
    _element_indices_of_independents: *mut usize,
    _dependency_kinds: *mut Fmi3DependencyKind,
    _n_dependencies: usize,
) -> Fmi3Status {
    guarded(instance, "fmi3GetVariableDependencies", |_| {
        Err(unsupported(
            "not provided (providesPerElementDependencies=\"false\"): the dependencies are \
             those of the ModelStructure",
        ))
    })
}

/// This FMU has no structural parameters: fmi3Error.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: Fmi3Instance) -> Fmi3Status {
    guarded(instance, "fmi3EnterConfigurationMode", |_| {
        Err(fail(
            "this FMU has no structural parameters, so no configuration mode (FMI 3.0 section \
             2.3.3: it must not be called)",
        ))
    })
}

/// This FMU has no structural parameters: fmi3Error.
///
/// # Safety
/// `instance` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: Fmi3Instance) -> Fmi3Status {
    guarded(instance, "fmi3ExitConfigurationMode", |_| {
        Err(fail(
            "this FMU has no structural parameters, so no configuration mode to exit",
        ))
    })
}
