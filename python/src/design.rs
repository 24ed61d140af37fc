//! `towsteer.Design`: the symmetric half stack and its linear tow paths (docs/model.md section 2).

use numpy::{PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use towsteer_core::structure::laminate::check_ply_count;
use towsteer_core::Design;

use crate::convert::{finite, repr, type_name};

/// A design: the half stack in degrees (outer ply first; the laminate is symmetric) and its
/// tow paths theta_k(x) = theta_k0 + T0 + (T1 - T0) x / s.
///
/// ``Design(layup, t0=0, t1=0, ply_tow=None)``: one (T0, T1) pair for every ply, or with
/// ``ply_tow`` an array of shape ``(plies, 2)`` of per-ply (T0_k, T1_k), all in degrees in
/// [-360, 360]. ``Design.c1()`` and ``Design.c2()`` are the paper's laminates [0/-45/45]s and
/// [-45/45/45]s.
#[pyclass(name = "Design", module = "towsteer", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct PyDesign {
    pub core: Design,
}

/// A list of ply angles from a Python sequence (not a string).
pub fn layup_arg(obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let bad = || {
        PyTypeError::new_err(format!(
            "layup must be a sequence of ply angles in degrees (the half stack, outer ply \
             first), e.g. [0, -45, 45], got {} ({})",
            repr(obj),
            type_name(obj)
        ))
    };
    if obj.is_instance_of::<PyString>() {
        return Err(bad());
    }
    let items: Vec<Bound<'_, PyAny>> = obj
        .try_iter()
        .map_err(|_| bad())?
        .collect::<PyResult<_>>()
        .map_err(|_| bad())?;
    check_ply_count(items.len()).map_err(|e| PyValueError::new_err(format!("layup: {e}")))?;
    items
        .iter()
        .enumerate()
        .map(|(k, a)| finite(&format!("layup[{k}]"), a, "a ply angle in degrees"))
        .collect()
}

/// Per-ply (T0_k, T1_k) pairs from an array-like of shape (plies, 2).
fn ply_tow_arg(obj: &Bound<'_, PyAny>, plies: usize) -> PyResult<Vec<[f64; 2]>> {
    let bad = |got: String| {
        PyValueError::new_err(format!(
            "ply_tow must have shape ({plies}, 2), one [T0, T1] pair in degrees per half-stack \
             ply, got {got}"
        ))
    };
    let rows: Vec<Bound<'_, PyAny>> = obj
        .try_iter()
        .map_err(|_| {
            PyTypeError::new_err(format!(
                "ply_tow must be an array of shape ({plies}, 2), got {} ({})",
                repr(obj),
                type_name(obj)
            ))
        })?
        .collect::<PyResult<_>>()?;
    if rows.len() != plies {
        return Err(bad(format!("{} rows", rows.len())));
    }
    rows.iter()
        .enumerate()
        .map(|(k, row)| {
            let pair: Vec<Bound<'_, PyAny>> = row
                .try_iter()
                .map_err(|_| bad(format!("row {k} = {}", repr(row))))?
                .collect::<PyResult<_>>()?;
            if pair.len() != 2 {
                return Err(bad(format!("row {k} of length {}", pair.len())));
            }
            Ok([
                finite(&format!("ply_tow[{k}, 0]"), &pair[0], "T0 in degrees")?,
                finite(&format!("ply_tow[{k}, 1]"), &pair[1], "T1 in degrees")?,
            ])
        })
        .collect()
}

/// A design, checked.
pub fn checked(d: Design) -> PyResult<PyDesign> {
    d.validate()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(PyDesign { core: d })
}

#[pymethods]
impl PyDesign {
    #[new]
    #[pyo3(signature = (layup, t0 = None, t1 = None, ply_tow = None))]
    fn new(
        layup: &Bound<'_, PyAny>,
        t0: Option<&Bound<'_, PyAny>>,
        t1: Option<&Bound<'_, PyAny>>,
        ply_tow: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let layup = layup_arg(layup)?;
        let angle = |name: &str, v: Option<&Bound<'_, PyAny>>| match v {
            Some(v) if !v.is_none() => finite(name, v, "a tow angle in degrees"),
            _ => Ok(0.0),
        };
        let (t0, t1) = (angle("t0", t0)?, angle("t1", t1)?);
        let design = match ply_tow.filter(|p| !p.is_none()) {
            Some(p) => {
                if t0 != 0.0 || t1 != 0.0 {
                    return Err(PyValueError::new_err(
                        "give either t0/t1 (one pair shared by every ply) or ply_tow (a pair per \
                         ply), not both",
                    ));
                }
                let pairs = ply_tow_arg(p, layup.len())?;
                Design::with_ply_tow(layup, pairs)
            }
            None => Design::new(layup, t0, t1),
        };
        checked(design)
    }

    /// The paper's C1 laminate [0/-45/45]s, straight fibres unless tow angles are given.
    #[staticmethod]
    #[pyo3(signature = (t0 = 0.0, t1 = 0.0))]
    fn c1(t0: f64, t1: f64) -> PyResult<Self> {
        checked(Design::new(Design::c1().layup, t0, t1))
    }

    /// The paper's C2 laminate [-45/45/45]s, straight fibres unless tow angles are given.
    #[staticmethod]
    #[pyo3(signature = (t0 = 0.0, t1 = 0.0))]
    fn c2(t0: f64, t1: f64) -> PyResult<Self> {
        checked(Design::new(Design::c2().layup, t0, t1))
    }

    /// Ply angles of the half stack (degrees, outer ply first).
    #[getter]
    fn layup(&self) -> Vec<f64> {
        self.core.layup.clone()
    }

    /// The shared root tow angle T0 (degrees; 0 when the design has per-ply angles).
    #[getter]
    fn t0(&self) -> f64 {
        self.core.t0
    }

    /// The shared tip tow angle T1 (degrees).
    #[getter]
    fn t1(&self) -> f64 {
        self.core.t1
    }

    /// The per-ply (T0_k, T1_k) array of shape (plies, 2), or None when one pair is shared.
    #[getter]
    fn ply_tow<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.core.ply_tow.as_ref().map(|p| pairs_array(py, p))
    }

    /// The (T0_k, T1_k) of every ply, shared or not, shape (plies, 2).
    #[getter]
    fn tow<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let pairs: Vec<[f64; 2]> = (0..self.core.layup.len())
            .map(|k| {
                let (a, b) = self.core.tow(k);
                [a, b]
            })
            .collect();
        pairs_array(py, &pairs)
    }

    /// Number of half-stack plies.
    #[getter]
    fn plies(&self) -> usize {
        self.core.layup.len()
    }

    /// Whether every ply follows one shared (T0, T1) pair.
    #[getter]
    fn shared(&self) -> bool {
        self.core.ply_tow.is_none()
    }

    /// The design as a dict (``layup``, ``t0``, ``t1`` and, when given, ``ply_tow``).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("layup", self.core.layup.clone())?;
        d.set_item("t0", self.core.t0)?;
        d.set_item("t1", self.core.t1)?;
        if let Some(p) = &self.core.ply_tow {
            d.set_item("ply_tow", p.iter().map(|x| x.to_vec()).collect::<Vec<_>>())?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let layup: Vec<String> = self.core.layup.iter().map(|a| format!("{a}")).collect();
        match &self.core.ply_tow {
            None => format!(
                "Design([{}], t0={}, t1={})",
                layup.join(", "),
                self.core.t0,
                self.core.t1
            ),
            Some(p) => {
                let pairs: Vec<String> = p.iter().map(|[a, b]| format!("[{a}, {b}]")).collect();
                format!(
                    "Design([{}], ply_tow=[{}])",
                    layup.join(", "),
                    pairs.join(", ")
                )
            }
        }
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let cls = py.import("towsteer")?.getattr("Design")?;
        let args = match &self.core.ply_tow {
            None => (self.core.layup.clone(), self.core.t0, self.core.t1).into_pyobject(py)?,
            Some(p) => (
                self.core.layup.clone(),
                0.0,
                0.0,
                p.iter().map(|x| x.to_vec()).collect::<Vec<_>>(),
            )
                .into_pyobject(py)?,
        };
        Ok((cls, args.into_any()))
    }
}

/// (T0, T1) pairs as an array of shape (len, 2).
pub fn pairs_array<'py>(py: Python<'py>, p: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = p.iter().flatten().copied().collect();
    numpy::PyArray1::from_vec(py, flat)
        .reshape([p.len(), 2])
        .expect("a (len, 2) array has len * 2 entries")
}

/// The design an argument gives: a `Design` (TypeError otherwise).
pub fn design_arg(obj: &Bound<'_, PyAny>) -> PyResult<Design> {
    if let Ok(d) = obj.extract::<PyRef<PyDesign>>() {
        return Ok(d.core.clone());
    }
    Err(PyTypeError::new_err(format!(
        "design must be a towsteer.Design, e.g. Design([0, -45, 45], t0=-13.84, t1=62.83), got {} \
         ({})",
        repr(obj),
        type_name(obj)
    )))
}
