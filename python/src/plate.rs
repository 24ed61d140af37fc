//! `towsteer.Plate`: the plate model of one set of settings, and what it computes for designs
//! (analysis, many analyses in parallel, matrices, modes, sweeps, design gradients).

use std::sync::Arc;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use towsteer_core::stability::{self, FlutterMargins, SweepPoint};
use towsteer_core::{Aerodynamics, Design, PlateModel, StabilityResult};

use crate::convert::{core_error, finite, repr, type_name};
use crate::design::{design_arg, layup_arg, PyDesign};
use crate::report::{analysis_report, recorded, PyReport};
use crate::settings::{settings_arg, PySettings};

/// The plate model of one set of settings: ``Plate(settings=None)`` (the defaults when None).
/// Everything that does not depend on the design is computed once; the methods then evaluate
/// designs. Long computations release the GIL (other Python threads run meanwhile).
#[pyclass(name = "Plate", module = "towsteer", frozen)]
pub struct PyPlate {
    pub model: Arc<PlateModel>,
    pub settings: PySettings,
}

/// Designs `analyse_many` analyses between two checks for a pending signal (Ctrl-C): a few
/// seconds of work at most with the margins, a fraction of a second without.
const CHUNK: usize = 256;

/// Natural frequencies and mode shapes.
type Modes<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// The array of shape (rows, cols) of a flat row-major vector.
fn matrix<'py>(
    py: Python<'py>,
    flat: Vec<f64>,
    rows: usize,
    cols: usize,
) -> Bound<'py, PyArray2<f64>> {
    PyArray1::from_vec(py, flat)
        .reshape([rows, cols])
        .expect("rows * cols entries")
}

fn mat_array<'py>(py: Python<'py>, m: &faer::Mat<f64>) -> Bound<'py, PyArray2<f64>> {
    let (r, c) = (m.nrows(), m.ncols());
    let flat = (0..r * c).map(|k| m[(k / c, k % c)]).collect();
    matrix(py, flat, r, c)
}

/// A speed argument: finite and non-negative (m/s).
fn airspeed(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    let v = finite(name, obj, "an airspeed in m/s")?;
    if v < 0.0 {
        return Err(PyValueError::new_err(format!(
            "{name} must be a non-negative airspeed in m/s, got {v}"
        )));
    }
    Ok(v)
}

impl PyPlate {
    fn aero(&self) -> Aerodynamics {
        self.settings.aero
    }

    /// The analysis and, when asked, the margins of one design (GIL released by the caller).
    fn analysis(
        &self,
        design: &Design,
        margins: bool,
    ) -> Result<(StabilityResult, Option<FlutterMargins>), towsteer_core::Error> {
        let r = self.model.analyse(design)?;
        let m = if margins {
            Some(self.model.margins(design, &r)?)
        } else {
            None
        };
        Ok((r, m))
    }
}

#[pymethods]
impl PyPlate {
    #[new]
    #[pyo3(signature = (settings = None))]
    fn new(settings: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let settings = settings_arg(settings)?;
        let model = PlateModel::new(settings.core.clone()).map_err(core_error)?;
        Ok(Self {
            model: Arc::new(model),
            settings,
        })
    }

    /// The settings of this model.
    #[getter]
    fn settings(&self) -> PySettings {
        self.settings.clone()
    }

    /// Flutter, divergence and instability speeds, natural frequencies, steering radii and
    /// (with ``margins``, the default, about 30 ms more) the flutter margins of a design: a
    /// Report with the keys and numbers of ``towsteer analyse --json``.
    #[pyo3(signature = (design, margins = true))]
    fn analyse(
        &self,
        py: Python<'_>,
        design: &Bound<'_, PyAny>,
        margins: bool,
    ) -> PyResult<PyReport> {
        let d = design_arg(design)?;
        let (r, m) = py
            .detach(|| self.analysis(&d, margins))
            .map_err(core_error)?;
        let data = analysis_report(&d, &self.settings.core, &r, m.as_ref(), self.aero())?;
        let settings = recorded(Some(&d), self.settings.json())?;
        Ok(PyReport::new("analysis", data).with_settings(settings))
    }

    /// Analyses many designs of one layup in parallel (the GIL released), returning arrays.
    ///
    /// ``tow`` has shape ``(n, 2)`` (one shared T0, T1 per design) or ``(n, 2 * plies)`` (per
    /// ply: T0_1, T1_1, T0_2, T1_2, ...), degrees. Returns a dict of arrays of length n:
    /// ``flutter_speed``, ``flutter_frequency_hz``, ``divergence_speed``, ``instability_speed``
    /// (NaN when none below v_max or when the analysis failed), ``min_steering_radius`` (inf
    /// for straight fibres), ``natural_frequencies_hz`` (n, 8), with ``margins`` also
    /// ``hump_margin``, ``hump_speed`` (NaN without a dip) and ``speeds_at_damping`` (n, 3) at
    /// the ratios ``damping_ratios``; and ``error``, a list of None or the message of a design
    /// whose analysis failed. Ctrl-C stops it (KeyboardInterrupt) within 256 designs.
    #[pyo3(signature = (layup, tow, margins = false))]
    fn analyse_many<'py>(
        &self,
        py: Python<'py>,
        layup: &Bound<'py, PyAny>,
        tow: &Bound<'py, PyAny>,
        margins: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let layup = layup_arg(layup)?;
        let plies = layup.len();
        let arr: PyReadonlyArray2<f64> = tow.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "tow must be a 2-D array of floats of shape (n, 2) or (n, {}), got {} ({})",
                2 * plies,
                repr(tow),
                type_name(tow)
            ))
        })?;
        let view = arr.as_array();
        let (n, cols) = view.dim();
        if cols != 2 && cols != 2 * plies {
            return Err(PyValueError::new_err(format!(
                "tow must have shape (n, 2) (shared T0, T1) or (n, {}) (T0, T1 per ply), got \
                 ({n}, {cols})",
                2 * plies
            )));
        }
        let mut designs = Vec::with_capacity(n);
        for i in 0..n {
            let d = if cols == 2 {
                Design::new(layup.clone(), view[(i, 0)], view[(i, 1)])
            } else {
                Design::with_ply_tow(
                    layup.clone(),
                    (0..plies)
                        .map(|k| [view[(i, 2 * k)], view[(i, 2 * k + 1)]])
                        .collect(),
                )
            };
            d.validate()
                .map_err(|e| PyValueError::new_err(format!("tow[{i}]: {e}")))?;
            designs.push(d);
        }
        drop(arr);
        // In chunks, so that Ctrl-C (a pending signal) stops a long batch between two of them.
        let mut results = Vec::with_capacity(n);
        for chunk in designs.chunks(CHUNK) {
            let part: Vec<_> = py.detach(|| {
                chunk
                    .par_iter()
                    .with_min_len(1)
                    .map(|d| self.analysis(d, margins))
                    .collect()
            });
            results.extend(part);
            py.check_signals()?;
        }
        let nan = f64::NAN;
        let span = self.settings.core.span;
        let k_freq = 8.min(self.settings.core.dofs());
        let ratios = stability::MARGIN_DAMPING_RATIOS;
        let mut cols_out: [Vec<f64>; 7] = Default::default();
        let mut freqs = vec![nan; n * k_freq];
        let mut at_damping = vec![nan; n * ratios.len()];
        let mut errors: Vec<Option<String>> = Vec::with_capacity(n);
        for (i, (res, d)) in results.iter().zip(&designs).enumerate() {
            let radius = towsteer_core::structure::laminate::min_steering_radius_of(d, span)
                .unwrap_or(f64::INFINITY);
            cols_out[4].push(radius);
            match res {
                Ok((r, m)) => {
                    cols_out[0].push(r.flutter.map_or(nan, |f| f.speed));
                    cols_out[1].push(r.flutter.map_or(nan, |f| f.frequency_hz));
                    cols_out[2].push(r.divergence_speed.unwrap_or(nan));
                    cols_out[3].push(r.instability_speed().unwrap_or(nan));
                    for (j, f) in r.natural_frequencies_hz.iter().take(k_freq).enumerate() {
                        freqs[i * k_freq + j] = *f;
                    }
                    let hump = m.as_ref().and_then(|m| m.hump);
                    cols_out[5].push(hump.map_or(nan, |h| h.damping_ratio));
                    cols_out[6].push(hump.map_or(nan, |h| h.speed));
                    if let Some(m) = m {
                        for (j, s) in m.speeds_at_damping.iter().enumerate() {
                            at_damping[i * ratios.len() + j] = s.speed.unwrap_or(nan);
                        }
                    }
                    errors.push(None);
                }
                Err(e) => {
                    for c in [0, 1, 2, 3, 5, 6] {
                        cols_out[c].push(nan);
                    }
                    errors.push(Some(e.to_string()));
                }
            }
        }
        let out = PyDict::new(py);
        let names = [
            "flutter_speed",
            "flutter_frequency_hz",
            "divergence_speed",
            "instability_speed",
            "min_steering_radius",
            "hump_margin",
            "hump_speed",
        ];
        for (name, col) in names.iter().zip(cols_out) {
            if !margins && (*name == "hump_margin" || *name == "hump_speed") {
                continue;
            }
            out.set_item(name, PyArray1::from_vec(py, col))?;
        }
        out.set_item("natural_frequencies_hz", matrix(py, freqs, n, k_freq))?;
        if margins {
            out.set_item("speeds_at_damping", matrix(py, at_damping, n, ratios.len()))?;
            out.set_item("damping_ratios", ratios.to_vec())?;
        }
        out.set_item("error", errors)?;
        Ok(out)
    }

    /// The state matrix S(V) at airspeed ``v`` (m/s): quasi-steady, the 2n x 2n
    /// [0, I; -A^-1 (rho V^2 C + E), -rho V A^-1 B] of the state [q; q'] (paper Eq. 20); unsteady,
    /// the 4n x 4n finite-state matrix of [Omega r; r'; Omega y1; Omega y2] (docs/model.md
    /// section 12).
    fn state_space<'py>(
        &self,
        py: Python<'py>,
        design: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let d = design_arg(design)?;
        let v = airspeed("v", v)?;
        let (flat, dim) = py
            .detach(|| -> Result<(Vec<f64>, usize), towsteer_core::Error> {
                match self.aero() {
                    Aerodynamics::QuasiSteady => {
                        let s = self.model.system(&d)?.state_matrix(v);
                        let k = s.nrows();
                        Ok(((0..k * k).map(|i| s[(i / k, i % k)]).collect(), k))
                    }
                    Aerodynamics::Unsteady => {
                        let u = self.model.unsteady_system(&d)?;
                        Ok((u.state_matrix(v), u.state_dim()))
                    }
                }
            })
            .map_err(core_error)?;
        if let Some(bad) = flat.iter().find(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "v = {v:e} m/s is out of range: S(V) has the non-finite entry {bad}"
            )));
        }
        Ok(matrix(py, flat, dim, dim))
    }

    /// The matrices of A q'' + rho V B q' + (rho V^2 C + E) q = 0 (paper Eq. 19) of a design in
    /// the Ritz coordinates (docs/model.md sections 4-5): a dict of the n x n arrays ``A``
    /// (mass), ``B`` (aerodynamic damping), ``C`` (aerodynamic stiffness), ``E`` (structural
    /// stiffness), and ``rho``, the air density.
    fn matrices<'py>(
        &self,
        py: Python<'py>,
        design: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = design_arg(design)?;
        let sys = py.detach(|| self.model.system(&d)).map_err(core_error)?;
        let out = PyDict::new(py);
        out.set_item("A", mat_array(py, sys.mass()))?;
        out.set_item("B", mat_array(py, sys.aero_damping()))?;
        out.set_item("C", mat_array(py, sys.aero_stiffness()))?;
        out.set_item("E", mat_array(py, sys.stiffness()))?;
        out.set_item("rho", sys.air_density())?;
        Ok(out)
    }

    /// The in-vacuo natural modes of a design: (frequencies in Hz, ascending, shape (n,); mode
    /// shapes as the columns of an (n, n) array in the Ritz coordinates, mass-normalised:
    /// Phi^T A Phi = I, Phi^T E Phi = diag((2 pi f)^2)).
    fn natural_modes<'py>(
        &self,
        py: Python<'py>,
        design: &Bound<'py, PyAny>,
    ) -> PyResult<Modes<'py>> {
        let d = design_arg(design)?;
        let modal = py.detach(|| self.model.modal(&d)).map_err(core_error)?;
        Ok((
            PyArray1::from_vec(py, modal.natural_frequencies_hz()),
            mat_array(py, &modal.phi),
        ))
    }

    /// A V-g / V-f sweep with mode tracking at the ascending ``speeds`` (m/s, >= 0; default
    /// 0, ``step``, ... up to v_max, as ``towsteer sweep``): a dict of ``speed`` (m,),
    /// ``frequency_hz`` and ``damping_ratio`` (m, branches; NaN where a branch is not
    /// oscillatory). Quasi-steady: every branch of the full model, by the index of the in-vacuo
    /// mode it starts from; unsteady: the p-k method with Jones' C(k) on the eight lowest modes
    /// (at speeds above 0).
    #[pyo3(signature = (design, speeds = None, step = 0.5))]
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        design: &Bound<'py, PyAny>,
        speeds: Option<Vec<f64>>,
        step: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = design_arg(design)?;
        let speeds = match speeds {
            Some(s) => {
                for (i, v) in s.iter().enumerate() {
                    if !(v.is_finite() && *v >= 0.0) || (i > 0 && *v <= s[i - 1]) {
                        return Err(PyValueError::new_err(format!(
                            "speeds must be finite, non-negative and ascending (m/s): speeds[{i}] = {v}"
                        )));
                    }
                }
                s
            }
            None => {
                let v_max = self.settings.core.v_max;
                if !(step.is_finite() && step > 0.0 && v_max / step <= 100_000.0) {
                    return Err(PyValueError::new_err(format!(
                        "step must be a positive speed increment in m/s of at least {:.3e} (at \
                         most 100000 speeds up to v_max = {v_max}), got {step}",
                        v_max / 100_000.0
                    )));
                }
                let count = (v_max / step).floor() as usize + 1;
                (0..count).map(|i| i as f64 * step).collect()
            }
        };
        let points: Vec<SweepPoint> = py
            .detach(|| -> Result<Vec<SweepPoint>, towsteer_core::Error> {
                match self.aero() {
                    Aerodynamics::QuasiSteady => {
                        Ok(stability::sweep(&self.model.modal(&d)?, &speeds)?)
                    }
                    Aerodynamics::Unsteady => {
                        let positive: Vec<f64> =
                            speeds.iter().copied().filter(|&v| v > 0.0).collect();
                        let mut pts = self.model.unsteady_system(&d)?.pk_sweep(
                            &towsteer_core::aero::theodorsen::jones,
                            8,
                            &positive,
                        )?;
                        // A branch that lands on another's root repeats it: shown once.
                        for p in &mut pts {
                            for m in 1..p.modes.len() {
                                if let Some(a) = p.modes[m] {
                                    let same = |b: &Option<(f64, f64)>| {
                                        b.is_some_and(|b| {
                                            (a.0 - b.0).abs() <= 1e-9 * a.0
                                                && (a.1 - b.1).abs() <= 1e-9
                                        })
                                    };
                                    if p.modes[..m].iter().any(same) {
                                        p.modes[m] = None;
                                    }
                                }
                            }
                        }
                        Ok(pts)
                    }
                }
            })
            .map_err(core_error)?;
        let m = points.len();
        let width = points.iter().map(|p| p.modes.len()).max().unwrap_or(0);
        let mut freq = vec![f64::NAN; m * width];
        let mut damp = vec![f64::NAN; m * width];
        for (i, p) in points.iter().enumerate() {
            for (b, v) in p.modes.iter().enumerate() {
                if let Some((f, z)) = v {
                    freq[i * width + b] = *f;
                    damp[i * width + b] = *z;
                }
            }
        }
        let out = PyDict::new(py);
        out.set_item(
            "speed",
            PyArray1::from_vec(py, points.iter().map(|p| p.speed).collect()),
        )?;
        out.set_item("frequency_hz", matrix(py, freq, m, width))?;
        out.set_item("damping_ratio", matrix(py, damp, m, width))?;
        Ok(out)
    }

    /// The analytic gradients of a design's outputs with respect to T0_k and T1_k of every ply
    /// (degrees), quasi-steady aerodynamics (docs/model.md section 14): a ``towsteer.Gradients``
    /// (a dict from each output's JSON key to an array of shape (plies, 2), NaN where not
    /// differentiable, with ``values``, ``differentiable`` (flag and reason) and ``shared``
    /// beside it). ``speed_at_damping`` is the instability speed at the required damping ratio
    /// ``damping_ratio``.
    #[pyo3(signature = (design, damping_ratio = None))]
    fn gradients<'py>(
        &self,
        py: Python<'py>,
        design: &Bound<'py, PyAny>,
        damping_ratio: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let d = design_arg(design)?;
        let zeta = match damping_ratio {
            Some(z) => finite("damping_ratio", z, "a required damping ratio")?,
            None => 0.01,
        };
        if self.aero() != Aerodynamics::QuasiSteady {
            return Err(PyValueError::new_err(
                "gradients are those of the quasi-steady model: aero must be \"quasi-steady\" \
                 (the unsteady model has no design gradients yet)",
            ));
        }
        let g = py
            .detach(|| self.model.gradients(&d, zeta))
            .map_err(core_error)?;
        crate::gradients::to_python(py, &g, d.layup.len())
    }

    /// The optimum of the tow angles by differential evolution (``towsteer optimise``): a
    /// Report with the keys of ``towsteer optimise --json``. ``design`` is a Design (its layup;
    /// its tow angles are not a start) or a layup. Options (the CLI's, defaults as there):
    /// ``pop=20``, ``gens=20``, ``seed=1``, ``strategy="rand1bin"`` (or ``"best1bin"``),
    /// ``de_f=0.7``, ``de_cr=0.9``, ``jde=False``, ``per_ply=False``, ``bounds=(-90, 90)``,
    /// ``min_radius=None`` (m), ``min_hump_margin=None``, ``objective="instability-speed"`` (a
    /// strategy name or a Python objective), ``samples=0``, ``sampler="lhs"`` (a name or a
    /// Python sampler), ``amplitude=2``, ``checkpoint=None`` (a path), ``resume=False``,
    /// ``progress=None`` (called as ``progress(label, done, total)`` after every generation).
    /// Ctrl-C stops the run at the end of the generation and raises KeyboardInterrupt.
    #[pyo3(signature = (design, **options))]
    fn optimise(
        &self,
        py: Python<'_>,
        design: &Bound<'_, PyAny>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyReport> {
        crate::studies::optimise(py, self, study_design(design)?, options)
    }

    /// The robustness of a design under random tow-angle perturbations (``towsteer robust``,
    /// paper Eqs. 22 and 24). Options: ``samples=100``, ``sampler="lhs"`` (a name or a Python
    /// sampler), ``amplitude=2``, ``seed=1``, ``min_radius=None``, ``progress=None``.
    #[pyo3(signature = (design, **options))]
    fn robust(
        &self,
        py: Python<'_>,
        design: &Bound<'_, PyAny>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyReport> {
        crate::studies::robust(py, self, design_arg(design)?, options)
    }

    /// The robust Pareto front (maximise the mean instability speed, minimise J) by GDE3
    /// (``towsteer pareto``; the report of its front.json). Options: ``pop=15``, ``gens=15``,
    /// ``samples=100``, ``sampler="lhs"``, ``amplitude=2``, ``seed=1``, ``reference=(0, 1)``,
    /// ``min_radius=None``, ``min_hump_margin=None``, ``checkpoint=None``, ``resume=False``,
    /// ``progress=None``.
    #[pyo3(signature = (design, **options))]
    fn pareto(
        &self,
        py: Python<'_>,
        design: &Bound<'_, PyAny>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyReport> {
        crate::studies::pareto(py, self, study_design(design)?, options)
    }

    /// The lamination-parameter bound and the fibre angles retrieved from it
    /// (``towsteer lp-optimise``). Options: ``stations=5``, ``seed`` (of the direct optimum's
    /// differential evolution), ``min_radius=None``, ``progress=None``.
    #[pyo3(signature = (layup, **options))]
    fn lp_optimise(
        &self,
        py: Python<'_>,
        layup: &Bound<'_, PyAny>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyReport> {
        let layup = study_design(layup)?.layup;
        crate::studies::lp_optimise(py, self, layup, options)
    }

    /// The paper's study (``towsteer reproduce``; the data of its results.json, on this
    /// plate's settings). Options: ``seed=1``, ``samples=100``, ``sampler="lhs"``,
    /// ``extended=True``, ``progress=None``.
    #[pyo3(signature = (**options))]
    fn reproduce(&self, py: Python<'_>, options: Option<&Bound<'_, PyDict>>) -> PyResult<PyReport> {
        crate::studies::reproduce(py, self, options)
    }

    fn __repr__(&self) -> String {
        format!("Plate({})", self.settings.repr_text())
    }
}

/// A design argument of a study: a Design, or a layup for straight fibres.
pub fn study_design(obj: &Bound<'_, PyAny>) -> PyResult<Design> {
    if let Ok(d) = obj.extract::<PyRef<PyDesign>>() {
        return Ok(d.core.clone());
    }
    let layup = layup_arg(obj)?;
    crate::design::checked(Design::new(layup, 0.0, 0.0)).map(|d| d.core)
}
