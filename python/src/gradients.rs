//! The design gradients of the core (`PlateModel::gradients`) as a `towsteer.Gradients`.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use towsteer_core::sensitivity::Gradients;

use crate::design::pairs_array;

/// The Python `towsteer.Gradients` of `g` for a design of `plies` half-stack plies: arrays of
/// shape (plies, 2) by output key (NaN where not differentiable), the values, the flags with
/// their reasons (per ply and for a shared pair), the shared-pair gradients and the local ones.
pub fn to_python<'py>(py: Python<'py>, g: &Gradients, plies: usize) -> PyResult<Bound<'py, PyAny>> {
    let arrays = PyDict::new(py);
    let values = PyDict::new(py);
    let flags = PyDict::new(py);
    let shared_flags = PyDict::new(py);
    let shared = PyDict::new(py);
    let local = PyDict::new(py);
    let local_shared = PyDict::new(py);
    let nan2 = || PyArray1::from_vec(py, vec![f64::NAN; 2]);
    for (key, s) in g.outputs() {
        let grad = match &s.gradient {
            Ok(v) => v.clone(),
            Err(_) => vec![[f64::NAN; 2]; plies],
        };
        arrays.set_item(key, pairs_array(py, &grad))?;
        values.set_item(key, s.value)?;
        let reason = s.gradient.as_ref().err().map(|e| e.to_string());
        flags.set_item(key, (s.gradient.is_ok(), reason))?;
        let reason = s.shared.as_ref().err().map(|e| e.to_string());
        shared_flags.set_item(key, (s.shared.is_ok(), reason))?;
        match &s.shared {
            Ok(p) => shared.set_item(key, PyArray1::from_vec(py, p.to_vec()))?,
            Err(_) => shared.set_item(key, nan2())?,
        }
        let at = s.local().unwrap_or_else(|| vec![[f64::NAN; 2]; plies]);
        local.set_item(key, pairs_array(py, &at))?;
        match s.local_shared() {
            Some(p) => local_shared.set_item(key, PyArray1::from_vec(py, p.to_vec()))?,
            None => local_shared.set_item(key, nan2())?,
        }
    }
    let cls = py.import("towsteer._gradients")?.getattr("Gradients")?;
    cls.call1((
        arrays,
        values,
        (flags, shared_flags),
        shared,
        (local, local_shared),
        g.damping_ratio,
    ))
}
