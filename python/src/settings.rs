//! `towsteer.Settings`: every setting of the model by the keys of the CLI's JSON (the serialised
//! form of the core's `Settings`, as `towsteer analyse --batch` lines take them), plus `aero`.

use std::str::FromStr;

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt};
use serde_json::{Map, Value};
use towsteer_core::{Aerodynamics, Settings};

use crate::convert::{dict, finite, repr, to_py, type_name};

/// The key of the aerodynamic model: carried beside the core's settings (a future field of
/// them, whose values are the same).
const AERO: &str = "aero";

/// The plate, material, numerical and analysis settings.
///
/// ``Settings(**kwargs)`` takes the keys of ``towsteer analyse --json`` batch lines: ``span``,
/// ``chord``, ``ply_thickness`` (m), ``e1``, ``e2``, ``g12`` (Pa), ``nu12``, ``density``,
/// ``air_density`` (kg/m^3), ``lift_slope`` (1/rad), ``tip_loss_exponent``, ``eccentricity``
/// (chords), ``pitch_damping``, ``terms``, ``gauss_points``, ``chord_terms`` (2, the paper's
/// chordwise-rigid plate, to 12: docs/model.md section 15), ``v_max`` (m/s),
/// ``damping_required``, and ``aero`` (``"quasi-steady"``, the default, or ``"unsteady"``).
/// Keys left out keep their defaults (the paper's plate, docs/model.md section 1). Bad values
/// raise ValueError naming the key, the value and the accepted range; unknown keys and values of
/// the wrong type raise TypeError.
#[pyclass(name = "Settings", module = "towsteer", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct PySettings {
    pub core: Settings,
    pub aero: Aerodynamics,
}

/// The serialised default settings: the accepted keys and the JSON type of each.
fn defaults() -> Map<String, Value> {
    match serde_json::to_value(Settings::default()) {
        Ok(Value::Object(m)) => m,
        _ => Map::new(),
    }
}

impl PySettings {
    /// The settings with the keyword arguments `kwargs` applied over `base`.
    pub fn with(base: &Self, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let known = defaults();
        let mut merged = match serde_json::to_value(&base.core) {
            Ok(Value::Object(m)) => m,
            _ => Map::new(),
        };
        let mut aero = base.aero;
        for (key, value) in kwargs.into_iter().flat_map(|k| k.iter()) {
            let key: String = key
                .extract()
                .map_err(|_| PyTypeError::new_err("setting names must be strings"))?;
            if key == AERO && !known.contains_key(AERO) {
                aero = aero_model(&value)?;
                continue;
            }
            let Some(default) = known.get(&key) else {
                let mut names: Vec<&str> = known.keys().map(String::as_str).collect();
                names.push(AERO);
                return Err(PyTypeError::new_err(format!(
                    "Settings got an unknown key '{key}' (accepted: {})",
                    names.join(", ")
                )));
            };
            merged.insert(key.clone(), json_value(&key, default, &value)?);
        }
        let core: Settings = serde_json::from_value(Value::Object(merged))
            .map_err(|e| PyTypeError::new_err(format!("bad setting: {e}")))?;
        core.validate()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        if known.contains_key(AERO) {
            // The core's settings carry the model themselves.
            if let Some(Value::String(a)) = serde_json::to_value(&core)
                .ok()
                .and_then(|v| v.get(AERO).cloned())
            {
                aero =
                    Aerodynamics::from_str(&a).map_err(|e| PyValueError::new_err(e.to_string()))?;
            }
        }
        let core = towsteer_core::Settings { aero, ..core };
        Ok(Self { core, aero })
    }

    /// The settings as their JSON object, `aero` included.
    pub fn json(&self) -> Map<String, Value> {
        let mut m = match serde_json::to_value(&self.core) {
            Ok(Value::Object(m)) => m,
            _ => Map::new(),
        };
        m.insert(AERO.into(), Value::String(aero_name(self.aero).into()));
        m
    }
}

/// The spelling of an aerodynamic model in settings and reports.
pub fn aero_name(aero: Aerodynamics) -> &'static str {
    match aero {
        Aerodynamics::QuasiSteady => "quasi-steady",
        Aerodynamics::Unsteady => "unsteady",
    }
}

fn aero_model(value: &Bound<'_, PyAny>) -> PyResult<Aerodynamics> {
    let s: String = value.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "aero must be \"quasi-steady\" or \"unsteady\", got {} ({})",
            repr(value),
            type_name(value)
        ))
    })?;
    Aerodynamics::from_str(&s).map_err(|_| {
        PyValueError::new_err(format!(
            "aero must be \"quasi-steady\" or \"unsteady\", got {}",
            repr(value)
        ))
    })
}

/// The JSON value of setting `key` from a Python value, checked against the type of its default:
/// whole numbers for the counts (terms, gauss_points, chord_terms), finite reals for the others.
fn json_value(key: &str, default: &Value, value: &Bound<'_, PyAny>) -> PyResult<Value> {
    match default {
        Value::Number(n) if n.is_u64() => {
            if value.is_instance_of::<PyBool>() || !value.is_instance_of::<PyInt>() {
                if let Ok(v) = value.extract::<f64>() {
                    if !value.is_instance_of::<PyBool>() && v.fract() == 0.0 && v.is_finite() {
                        return count(key, v);
                    }
                }
                return Err(PyTypeError::new_err(format!(
                    "{key} must be a whole number, got {} ({})",
                    repr(value),
                    type_name(value)
                )));
            }
            let v: i128 = value.extract().map_err(|_| {
                PyValueError::new_err(format!("{key} is out of range, got {}", repr(value)))
            })?;
            count(key, v as f64)
        }
        Value::Number(_) => {
            let v = finite(key, value, "a setting of the model")?;
            serde_json::Number::from_f64(v)
                .map(Value::Number)
                .ok_or_else(|| PyValueError::new_err(format!("{key} must be finite, got {v}")))
        }
        Value::String(_) => value.extract::<String>().map(Value::String).map_err(|_| {
            PyTypeError::new_err(format!(
                "{key} must be a string, got {} ({})",
                repr(value),
                type_name(value)
            ))
        }),
        Value::Bool(_) if value.is_instance_of::<PyBool>() => {
            Ok(Value::Bool(value.extract::<bool>()?))
        }
        _ => Err(PyTypeError::new_err(format!(
            "{key} must be like its default {default}, got {} ({})",
            repr(value),
            type_name(value)
        ))),
    }
}

/// A whole-number setting: a negative or huge value is reported with the setting's accepted
/// range, as the core states it for an out-of-range value.
fn count(key: &str, v: f64) -> PyResult<Value> {
    if (0.0..=1e15).contains(&v) {
        return Ok(Value::from(v as u64));
    }
    // The core's message for the nearest representable value names the range.
    let probe = if v < 0.0 { 0u64 } else { u64::from(u32::MAX) };
    let mut m = defaults();
    m.insert(key.to_string(), Value::from(probe));
    let range = serde_json::from_value::<Settings>(Value::Object(m))
        .ok()
        .and_then(|s| s.validate().err())
        .map(|e| {
            e.to_string()
                .replace(&format!("got {probe}"), &format!("got {v}"))
        });
    Err(PyValueError::new_err(range.unwrap_or_else(|| {
        format!("{key} must be a whole number in range, got {v}")
    })))
}

#[pymethods]
impl PySettings {
    #[new]
    #[pyo3(signature = (**kwargs))]
    fn new(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::with(
            &Self {
                core: Settings::default(),
                aero: Aerodynamics::QuasiSteady,
            },
            kwargs,
        )
    }

    /// A copy with the given keys changed.
    #[pyo3(signature = (**kwargs))]
    fn replace(&self, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::with(self, kwargs)
    }

    /// The settings as a dict of the JSON keys (``aero`` included).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        dict(py, &self.json())
    }

    /// The accepted keys.
    #[staticmethod]
    fn keys() -> Vec<String> {
        let mut k: Vec<String> = defaults().keys().cloned().collect();
        if !k.iter().any(|x| x == AERO) {
            k.push(AERO.into());
        }
        k
    }

    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.json().get(name) {
            Some(v) => to_py(py, v),
            None => Err(pyo3::exceptions::PyAttributeError::new_err(format!(
                "Settings has no key '{name}' (keys: {})",
                Self::keys().join(", ")
            ))),
        }
    }

    fn __dir__(&self) -> Vec<String> {
        let mut k = Self::keys();
        k.extend(["replace", "to_dict", "keys"].map(String::from));
        k
    }

    fn __repr__(&self) -> String {
        self.repr_text()
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let ctor = py.import("towsteer")?.getattr("_settings_from_dict")?;
        Ok((ctor, (self.to_dict(py)?,)))
    }
}

impl PySettings {
    /// `Settings(key=value, ...)` of the keys that differ from the defaults.
    pub fn repr_text(&self) -> String {
        let d = defaults();
        let changed: Vec<String> = self
            .json()
            .into_iter()
            .filter(|(k, v)| {
                if k == AERO {
                    self.aero != Aerodynamics::QuasiSteady
                } else {
                    d.get(k) != Some(v)
                }
            })
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        format!("Settings({})", changed.join(", "))
    }
}

/// `Settings` from a dict (pickling).
#[pyfunction]
pub fn _settings_from_dict(d: &Bound<'_, PyDict>) -> PyResult<PySettings> {
    PySettings::new(Some(d))
}

/// The settings an argument gives: a `Settings`, None (the defaults) or a dict of keys.
pub fn settings_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<PySettings> {
    match obj {
        None => PySettings::new(None),
        Some(o) if o.is_none() => PySettings::new(None),
        Some(o) => {
            if let Ok(s) = o.extract::<PyRef<PySettings>>() {
                return Ok(s.clone());
            }
            if let Ok(d) = o.cast::<PyDict>() {
                return PySettings::new(Some(d));
            }
            Err(PyTypeError::new_err(format!(
                "settings must be a towsteer.Settings (or a dict of its keys), got {} ({})",
                repr(o),
                type_name(o)
            )))
        }
    }
}
