//! The report of one analysis with the keys and numbers of `towsteer analyse --json` (the same
//! `towsteer_optim::study::AnalysisReport`, which python/tests/test_cli_agreement.py compares
//! with the CLI's on every key), and `towsteer.Report`, the result object of analyses and
//! studies.

use pyo3::exceptions::{PyAttributeError, PyKeyError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;
use serde_json::{Map, Value};
use towsteer_core::stability::FlutterMargins;
use towsteer_core::{Aerodynamics, Design, Settings, StabilityResult};
use towsteer_optim::study::AnalysisReport;

use crate::convert::{dict, json_error, to_py};

/// The report of `design`'s analysis `r` (and margins) under `settings` and `aero`: the CLI's
/// (`towsteer_optim::study::AnalysisReport`, which both print), as a JSON object.
pub fn analysis_report(
    design: &Design,
    settings: &Settings,
    r: &StabilityResult,
    margins: Option<&FlutterMargins>,
    aero: Aerodynamics,
) -> PyResult<Map<String, Value>> {
    let report = AnalysisReport::new(design, settings, aero, r, margins);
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
