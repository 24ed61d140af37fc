//! Conversions at the boundary: JSON values (the serialised form of the library's settings and
//! reports) to and from Python objects, and the library's errors to Python exceptions.

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString};
use serde_json::{Map, Value};

pyo3::create_exception!(
    towsteer,
    NumericalError,
    PyRuntimeError,
    "A numerical procedure of the model failed (an eigen solver that did not converge, a search \
     that exceeded its bound): the input was acceptable, the computation gave no answer."
);
pyo3::create_exception!(
    towsteer,
    InfeasibleError,
    PyRuntimeError,
    "No design within the bounds of a study meets its constraint (steering radius or hump \
     margin); the message names the bound and the closest design found."
);

/// A JSON value as a Python object: null -> None, numbers -> int or float, arrays -> list,
/// objects -> dict.
pub fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) if !n.is_f64() => i.into_pyobject(py)?.into_any(),
            (_, Some(u)) if !n.is_f64() => u.into_pyobject(py)?.into_any(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(m) => dict(py, m)?.into_any(),
    })
}

/// A JSON object as a Python dict.
pub fn dict<'py>(py: Python<'py>, m: &Map<String, Value>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, x) in m {
        d.set_item(k, to_py(py, x)?)?;
    }
    Ok(d)
}

/// The Python type name of an object, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// `repr(obj)`, for messages.
pub fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// A real number given as `name` (an int or a float, not a bool), as f64; TypeError otherwise.
pub fn number(name: &str, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    if obj.is_instance_of::<PyBool>()
        || !(obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() || has_float(obj))
    {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a number ({what}), got {} ({})",
            repr(obj),
            type_name(obj)
        )));
    }
    obj.extract::<f64>().map_err(|_| {
        PyValueError::new_err(format!(
            "{name} must be a finite number ({what}), got {}",
            repr(obj)
        ))
    })
}

/// Whether `obj` is a NumPy scalar or another object with `__float__` that is not a string.
fn has_float(obj: &Bound<'_, PyAny>) -> bool {
    !obj.is_instance_of::<PyString>() && obj.hasattr("__float__").unwrap_or(false)
}

/// A finite real number given as `name` ([`number`], and ValueError when NaN or infinite).
pub fn finite(name: &str, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    let v = number(name, obj, what)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(PyValueError::new_err(format!(
            "{name} must be a finite number ({what}), got {v}"
        )))
    }
}

/// The Python exception of a core error: bad settings, designs or matrices are ValueError, a
/// numerical failure is NumericalError.
pub fn core_error(e: towsteer_core::Error) -> PyErr {
    match e {
        towsteer_core::Error::Settings(_) | towsteer_core::Error::System(_) => {
            PyValueError::new_err(e.to_string())
        }
        towsteer_core::Error::Numerical(_) => NumericalError::new_err(e.to_string()),
    }
}

/// The Python exception of an optimisation-layer error.
pub fn optim_error(e: towsteer_optim::OptimError) -> PyErr {
    use towsteer_optim::OptimError as E;
    match e {
        E::Model(m) => core_error(m),
        E::Option { .. } | E::Lookup(_) | E::Checkpoint { .. } => {
            PyValueError::new_err(e.to_string())
        }
        E::Infeasible { .. } | E::InfeasibleHumpMargin { .. } => {
            InfeasibleError::new_err(e.to_string())
        }
        E::Strategy(_) => PyRuntimeError::new_err(e.to_string()),
        E::Write { .. } => PyOSError::new_err(e.to_string()),
    }
}

/// The Python exception of a lamination-parameter study error.
pub fn lp_error(e: towsteer_lp::LpError) -> PyErr {
    use towsteer_lp::LpError as E;
    match e {
        E::Core(c) => core_error(c),
        E::Optim(o) => optim_error(o),
        E::Option { .. } | E::NotFinite { .. } => PyValueError::new_err(e.to_string()),
        _ => NumericalError::new_err(e.to_string()),
    }
}

/// A serialisation failure (never expected for the library's types) as RuntimeError.
pub fn json_error(e: serde_json::Error) -> PyErr {
    PyRuntimeError::new_err(format!("serialisation failed: {e}"))
}
