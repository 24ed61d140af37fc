//! The report of one analysis with the keys and numbers of `towsteer analyse --json` (the CLI's
//! `src/analyse.rs` `Report`, which python/tests/test_cli_agreement.py compares it with on every
//! key), and `towsteer.Report`, the result object of analyses and studies.

use pyo3::exceptions::{PyAttributeError, PyKeyError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;
use serde_json::{Map, Value};
use towsteer_core::stability::{FlutterMargins, Hump, SpeedAtDamping, ValidityLimit};
use towsteer_core::structure::laminate::{min_steering_radius_of, steering_radii};
use towsteer_core::{Aerodynamics, Design, Settings, StabilityResult};

use crate::convert::{dict, json_error, to_py};

/// The JSON report of one design, field for field that of `towsteer analyse --json`.
#[derive(Debug, Serialize)]
struct AnalysisReport {
    layup: Vec<f64>,
    t0: f64,
    t1: f64,
    /// Per-ply tow angles, for the designs that have them (the CLI cannot take such designs).
    #[serde(skip_serializing_if = "Option::is_none")]
    ply_tow: Option<Vec<[f64; 2]>>,
    terms: usize,
    v_max: f64,
    flutter_speed: Option<f64>,
    flutter_frequency_hz: Option<f64>,
    divergence_speed: Option<f64>,
    instability_speed: Option<f64>,
    natural_frequencies_hz: Vec<f64>,
    min_steering_radius: Option<f64>,
    steering_radii: Vec<Option<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    unconverged_modes_unstable_below: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    warning: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stable_to: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    limited_by: Option<ValidityLimit>,
    #[serde(flatten)]
    margins: Option<MarginReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    aero_model: Option<Aerodynamics>,
}

#[derive(Debug, Serialize)]
struct MarginReport {
    speeds_at_damping: Vec<SpeedAtDamping>,
    hump_margin: Option<Hump>,
    #[serde(skip_serializing_if = "Option::is_none")]
    hump_margin_warning: Option<String>,
}

/// The report of `design`'s analysis `r` (and margins) under `settings` and `aero`.
pub fn analysis_report(
    design: &Design,
    settings: &Settings,
    r: &StabilityResult,
    margins: Option<&FlutterMargins>,
    aero: Aerodynamics,
) -> PyResult<Map<String, Value>> {
    let report = AnalysisReport {
        layup: design.layup.clone(),
        t0: design.t0,
        t1: design.t1,
        ply_tow: design.ply_tow.clone(),
        terms: settings.terms,
        v_max: settings.v_max,
        flutter_speed: r.flutter.map(|f| f.speed),
        flutter_frequency_hz: r.flutter.map(|f| f.frequency_hz),
        divergence_speed: r.divergence_speed,
        instability_speed: r.instability_speed(),
        natural_frequencies_hz: r.natural_frequencies_hz.iter().take(8).copied().collect(),
        min_steering_radius: min_steering_radius_of(design, settings.span),
        steering_radii: steering_radii(design, settings.span)
            .into_iter()
            .map(|r| r.is_finite().then_some(r))
            .collect(),
        unconverged_modes_unstable_below: r.unconverged.map(|u| u.speed),
        warning: r.warning(),
        stable_to: r.limited_by.as_ref().and(r.stable_to()),
        limited_by: r.limited_by.clone(),
        margins: margins.map(|m| MarginReport {
            speeds_at_damping: m.speeds_at_damping.clone(),
            hump_margin: m.hump,
            hump_margin_warning: m.warning(),
        }),
        aero_model: (aero != Aerodynamics::QuasiSteady).then_some(aero),
    };
    match serde_json::to_value(&report).map_err(json_error)? {
        Value::Object(m) => Ok(m),
        _ => Ok(Map::new()),
    }
}

/// The settings of a run as the CLI records them under `settings` in every JSON report (so a
/// report reruns from itself): the design's keys (`layup`, `t0`, `t1`, and `ply_tow` for the
/// designs that have them), then the plate's (`PySettings::json`, `aero` included).
pub fn recorded(design: Option<&Design>, settings: Map<String, Value>) -> PyResult<Value> {
    let mut m = Map::new();
    if let Some(d) = design {
        m.insert(
            "layup".into(),
            serde_json::to_value(&d.layup).map_err(json_error)?,
        );
        m.insert("t0".into(), serde_json::to_value(d.t0).map_err(json_error)?);
        m.insert("t1".into(), serde_json::to_value(d.t1).map_err(json_error)?);
        if let Some(p) = &d.ply_tow {
            m.insert(
                "ply_tow".into(),
                serde_json::to_value(p).map_err(json_error)?,
            );
        }
    }
    m.extend(settings);
    Ok(Value::Object(m))
}

/// The result of an analysis or a study: its keys are those of the CLI's JSON output of the
/// same command (``towsteer analyse --json``, ``towsteer optimise --json``, ...), as attributes,
/// as items (``r["flutter_speed"]``) and as a dict (``r.to_dict()``). Speeds are m/s (None when
/// none below v_max), frequencies Hz, radii m.
#[pyclass(name = "Report", module = "towsteer", frozen)]
pub struct PyReport {
    kind: &'static str,
    data: Map<String, Value>,
}

impl PyReport {
    pub fn new(kind: &'static str, data: Map<String, Value>) -> Self {
        Self { kind, data }
    }

    /// This report with the settings of its run (`recorded`) under `settings`, as the CLI's.
    pub fn with_settings(mut self, settings: Value) -> Self {
        self.data.insert("settings".into(), settings);
        self
    }

    /// The report of any serialisable study report.
    pub fn of(kind: &'static str, report: &impl Serialize) -> PyResult<Self> {
        match serde_json::to_value(report).map_err(json_error)? {
            Value::Object(m) => Ok(Self::new(kind, m)),
            other => {
                let mut m = Map::new();
                m.insert("value".into(), other);
                Ok(Self::new(kind, m))
            }
        }
    }
}

#[pymethods]
impl PyReport {
    /// The report as a dict with the CLI's JSON keys (a new dict on every call).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        dict(py, &self.data)
    }

    /// The report as the JSON text the CLI prints.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.data).map_err(json_error)
    }

    /// The keys of the report.
    fn keys(&self) -> Vec<String> {
        self.data.keys().cloned().collect()
    }

    /// What the report is of: "analysis", "optimum", "robustness", "front", "lp", "reproduction".
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind
    }

    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.data.get(name) {
            Some(v) => to_py(py, v),
            None => Err(PyAttributeError::new_err(format!(
                "this {} report has no key '{name}' (keys: {})",
                self.kind,
                self.keys().join(", ")
            ))),
        }
    }

    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.data.get(name) {
            Some(v) => to_py(py, v),
            None => Err(PyKeyError::new_err(name.to_string())),
        }
    }

    fn __contains__(&self, name: &str) -> bool {
        self.data.contains_key(name)
    }

    fn __dir__(&self) -> Vec<String> {
        let mut k = self.keys();
        k.extend(["to_dict", "to_json", "keys", "kind"].map(String::from));
        k
    }

    fn __repr__(&self) -> String {
        let shown: Vec<String> = self
            .data
            .iter()
            .filter(|(_, v)| !v.is_array() && !v.is_object())
            .take(8)
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        format!("Report[{}]({}, ...)", self.kind, shown.join(", "))
    }
}
