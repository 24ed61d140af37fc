//! Objectives and samplers written in Python, at the plugin seam: they implement the strategy
//! traits of `towsteer-plugin-api` (`Objective`, `Sampler`) and are registered in the study's
//! `Registry` under a name, so that a study uses them wherever it takes a strategy.

use std::sync::{Arc, Mutex};

use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use towsteer_plugin_api::{Objective, PluginError, Registry, Sampler, Sense, StabilitySample};

use crate::convert::{repr, type_name};

/// Where the first Python exception raised by a strategy (or a progress callback) is kept, so
/// that the study that called it raises it again.
pub type ErrorSlot = Arc<Mutex<Option<PyErr>>>;

fn keep(slot: &ErrorSlot, e: PyErr) {
    let mut s = slot.lock().unwrap_or_else(|p| p.into_inner());
    if s.is_none() {
        *s = Some(e);
    }
}

fn failure(name: &str, slot: &ErrorSlot, e: PyErr) -> PluginError {
    let message = e.to_string();
    keep(slot, e);
    PluginError::Strategy {
        strategy: name.to_string(),
        message,
    }
}

/// A Python objective: an object with ``values`` (a list of (name, "maximise" | "minimise")
/// pairs) and ``evaluate(nominal, samples)``, or a plain callable ``f(nominal, samples)`` (one
/// value named after it, maximised unless it has an attribute ``sense = "minimise"``).
/// ``nominal`` is a dict of floats (``instability_speed``, ``flutter_speed``,
/// ``divergence_speed``, ``v_max``; NaN for a speed with none below v_max), ``samples`` a dict
/// of the same keys to 1-D arrays over the perturbed samples; it returns one float or a
/// sequence of one per value.
struct PyObjective {
    name: String,
    obj: Py<PyAny>,
    method: bool,
    values: Vec<(String, Sense)>,
    errors: ErrorSlot,
}

fn sense(text: &str) -> PyResult<Sense> {
    match text {
        "maximise" | "maximize" | "max" => Ok(Sense::Maximise),
        "minimise" | "minimize" | "min" => Ok(Sense::Minimise),
        _ => Err(PyValueError::new_err(format!(
            "an objective value's sense must be \"maximise\" or \"minimise\", got {text:?}"
        ))),
    }
}

fn sample_dict<'py>(py: Python<'py>, s: &StabilitySample) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("instability_speed", s.instability_speed)?;
    d.set_item("flutter_speed", s.flutter_speed)?;
    d.set_item("divergence_speed", s.divergence_speed)?;
    d.set_item("v_max", s.v_max)?;
    Ok(d)
}

fn samples_dict<'py>(py: Python<'py>, s: &[StabilitySample]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: fn(&StabilitySample) -> f64| PyArray1::from_vec(py, s.iter().map(f).collect());
    d.set_item("instability_speed", col(|x| x.instability_speed))?;
    d.set_item("flutter_speed", col(|x| x.flutter_speed))?;
    d.set_item("divergence_speed", col(|x| x.divergence_speed))?;
    d.set_item("v_max", col(|x| x.v_max))?;
    Ok(d)
}

impl Objective for PyObjective {
    fn values(&self) -> Vec<(String, Sense)> {
        self.values.clone()
    }

    fn evaluate(
        &self,
        nominal: &StabilitySample,
        samples: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        Python::attach(|py| -> PyResult<()> {
            let args = (sample_dict(py, nominal)?, samples_dict(py, samples)?);
            let obj = self.obj.bind(py);
            let r = if self.method {
                obj.call_method1("evaluate", args)?
            } else {
                obj.call1(args)?
            };
            let v: Vec<f64> = match r.extract::<f64>() {
                Ok(x) => vec![x],
                Err(_) => r.extract().map_err(|_| {
                    PyTypeError::new_err(format!(
                        "objective '{}' must return a float or a sequence of {} floats, got {}",
                        self.name,
                        out.len(),
                        repr(&r)
                    ))
                })?,
            };
            if v.len() != out.len() {
                return Err(PyValueError::new_err(format!(
                    "objective '{}' declares {} values but returned {}",
                    self.name,
                    out.len(),
                    v.len()
                )));
            }
            out.copy_from_slice(&v);
            Ok(())
        })
        .map_err(|e| failure(&self.name, &self.errors, e))
    }
}

/// A Python sampler: an object with ``sample(n, dims, seed)`` or a plain callable of those
/// arguments, returning n points of [0, 1)^dims as an array-like of shape (n, dims).
struct PySampler {
    name: String,
    obj: Py<PyAny>,
    method: bool,
    errors: ErrorSlot,
}

impl Sampler for PySampler {
    fn sample(&self, n: usize, dims: usize, seed: u64, out: &mut [f64]) -> Result<(), PluginError> {
        Python::attach(|py| -> PyResult<()> {
            let obj = self.obj.bind(py);
            let r = if self.method {
                obj.call_method1("sample", (n, dims, seed))?
            } else {
                obj.call1((n, dims, seed))?
            };
            let rows: Vec<Vec<f64>> = r.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "sampler '{}' must return an array of shape ({n}, {dims}) of floats, got {}",
                    self.name,
                    repr(&r)
                ))
            })?;
            if rows.len() != n || rows.iter().any(|row| row.len() != dims) {
                return Err(PyValueError::new_err(format!(
                    "sampler '{}' must return an array of shape ({n}, {dims}), got {} rows",
                    self.name,
                    rows.len()
                )));
            }
            for (i, row) in rows.iter().enumerate() {
                for (j, &x) in row.iter().enumerate() {
                    if !(0.0..1.0).contains(&x) {
                        return Err(PyValueError::new_err(format!(
                            "sampler '{}' must return points in [0, 1): point {i}, coordinate \
                             {j} is {x}",
                            self.name
                        )));
                    }
                    out[i * dims + j] = x;
                }
            }
            Ok(())
        })
        .map_err(|e| failure(&self.name, &self.errors, e))
    }
}

/// The name of a Python strategy object: its ``name`` attribute, else its function or class
/// name, prefixed with "python." (a colon would start the NAME:KEY=VALUE parameters).
fn strategy_name(obj: &Bound<'_, PyAny>) -> String {
    let attr = |a: &str| obj.getattr(a).ok().and_then(|n| n.extract::<String>().ok());
    let base = attr("name")
        .or_else(|| attr("__name__"))
        .unwrap_or_else(|| type_name(obj));
    format!("python.{base}")
}

/// The name under which a study finds the objective `obj`: a string names a registered
/// strategy; a Python object is registered in `registry` first.
pub fn objective(
    registry: &Registry,
    obj: &Bound<'_, PyAny>,
    errors: &ErrorSlot,
) -> PyResult<String> {
    if obj.is_instance_of::<PyString>() {
        return obj.extract();
    }
    let method = obj.hasattr("evaluate")?;
    if !method && !obj.is_callable() {
        return Err(PyTypeError::new_err(format!(
            "objective must be a strategy name (str), an object with `values` and \
             `evaluate(nominal, samples)`, or a callable, got {} ({})",
            repr(obj),
            type_name(obj)
        )));
    }
    let name = strategy_name(obj);
    let values = if method {
        let v = obj.getattr("values").map_err(|_| {
            PyTypeError::new_err(format!(
                "objective {name} has `evaluate` but no `values` (a list of (name, \"maximise\" | \
                 \"minimise\") pairs)"
            ))
        })?;
        let v = if v.is_callable() { v.call0()? } else { v };
        let pairs: Vec<(String, String)> = v.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "objective {name}: `values` must be a list of (name, \"maximise\" | \"minimise\") \
                 pairs, got {}",
                repr(&v)
            ))
        })?;
        if pairs.is_empty() {
            return Err(PyValueError::new_err(format!(
                "objective {name}: `values` must list at least one value"
            )));
        }
        pairs
            .into_iter()
            .map(|(n, s)| Ok((n, sense(&s)?)))
            .collect::<PyResult<Vec<_>>>()?
    } else {
        let s = match obj.getattr("sense") {
            Ok(s) => sense(&s.extract::<String>().map_err(|_| {
                PyTypeError::new_err(format!("objective {name}: `sense` must be a string"))
            })?)?,
            Err(_) => Sense::Maximise,
        };
        vec![(name.trim_start_matches("python.").to_string(), s)]
    };
    let strategy = PyObjective {
        name: name.clone(),
        obj: obj.clone().unbind(),
        method,
        values,
        errors: errors.clone(),
    };
    registry
        .register_objective(&name, "an objective written in Python", Arc::new(strategy))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(name)
}

/// The name under which a study finds the sampler `obj` (as [`objective`]).
pub fn sampler(
    registry: &Registry,
    obj: &Bound<'_, PyAny>,
    errors: &ErrorSlot,
) -> PyResult<String> {
    if obj.is_instance_of::<PyString>() {
        return obj.extract();
    }
    let method = obj.hasattr("sample")?;
    if !method && !obj.is_callable() {
        return Err(PyTypeError::new_err(format!(
            "sampler must be a strategy name (str), an object with `sample(n, dims, seed)`, or a \
             callable, got {} ({})",
            repr(obj),
            type_name(obj)
        )));
    }
    let name = strategy_name(obj);
    let strategy = PySampler {
        name: name.clone(),
        obj: obj.clone().unbind(),
        method,
        errors: errors.clone(),
    };
    registry
        .register_sampler(&name, "a sampler written in Python", Arc::new(strategy))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(name)
}
