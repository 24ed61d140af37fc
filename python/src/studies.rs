//! The studies (`optimise`, `robust`, `pareto`, `lp_optimise`, `reproduce`) from Python: the
//! options of the CLI commands as keyword arguments, a progress callback, Python strategies,
//! and Ctrl-C.
//!
//! A study runs with the GIL released. Its evaluator asks Python for pending signals before every
//! batch of designs and its progress after every generation; on Ctrl-C (or an exception in the
//! progress callback or a Python strategy) the evaluator fails every further design at once and
//! the run stops at the end of its generation, and the exception is raised.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt};
use towsteer_core::{Design, Error, NumericalError, Settings};
use towsteer_optim::de::{BoundHandling, DeOptions, DeStrategy};
use towsteer_optim::pareto::ParetoOptions;
use towsteer_optim::study::{
    CheckpointFile, Context, FrontStudy, OptimumStudy, Progress, Reproduction, RobustnessStudy,
    Sampling, Search,
};
use towsteer_optim::{BatchEvaluator, RayonEvaluator};
use towsteer_plugin_api::{Registry, StabilitySample};

use crate::convert::{finite, lp_error, optim_error, repr, type_name};
use crate::plate::PyPlate;
use crate::report::{recorded, PyReport};
use crate::strategies::{self, ErrorSlot};

/// The keyword options of one study, taken one by one with their checks; what is left at the
/// end is unknown.
pub struct Options<'py> {
    study: &'static str,
    given: Vec<(String, Bound<'py, PyAny>)>,
    accepted: Vec<&'static str>,
}

impl<'py> Options<'py> {
    pub fn new(study: &'static str, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Self> {
        let mut given = Vec::new();
        for (k, v) in kwargs.into_iter().flat_map(|d| d.iter()) {
            given.push((k.extract::<String>()?, v));
        }
        Ok(Self {
            study,
            given,
            accepted: Vec::new(),
        })
    }

    fn take(&mut self, name: &'static str) -> Option<Bound<'py, PyAny>> {
        self.accepted.push(name);
        let i = self.given.iter().position(|(k, _)| k == name)?;
        let v = self.given.remove(i).1;
        (!v.is_none()).then_some(v)
    }

    /// A whole number in min..=max.
    fn count(
        &mut self,
        name: &'static str,
        default: usize,
        min: usize,
        max: usize,
    ) -> PyResult<usize> {
        let Some(v) = self.take(name) else {
            return Ok(default);
        };
        if v.is_instance_of::<PyBool>() || !v.is_instance_of::<PyInt>() {
            return Err(PyTypeError::new_err(format!(
                "{name} must be a whole number in {min}..={max}, got {} ({})",
                repr(&v),
                type_name(&v)
            )));
        }
        let x: i128 = v.extract()?;
        if x < min as i128 || x > max as i128 {
            return Err(PyValueError::new_err(format!(
                "{name} must be a whole number in {min}..={max}, got {x}"
            )));
        }
        Ok(x as usize)
    }

    fn seed(&mut self, name: &'static str, default: u64) -> PyResult<u64> {
        let Some(v) = self.take(name) else {
            return Ok(default);
        };
        if v.is_instance_of::<PyBool>() || !v.is_instance_of::<PyInt>() {
            return Err(PyTypeError::new_err(format!(
                "{name} must be a whole number in 0..=2^64-1, got {} ({})",
                repr(&v),
                type_name(&v)
            )));
        }
        v.extract().map_err(|_| {
            PyValueError::new_err(format!(
                "{name} must be a whole number in 0..=2^64-1, got {}",
                repr(&v)
            ))
        })
    }

    fn real(&mut self, name: &'static str, default: f64, what: &str) -> PyResult<f64> {
        match self.take(name) {
            Some(v) => finite(name, &v, what),
            None => Ok(default),
        }
    }

    /// A real in (lo, hi] (or [lo, hi] when `closed`).
    fn within(
        &mut self,
        name: &'static str,
        default: f64,
        what: &str,
        (lo, hi): (f64, f64),
        closed: bool,
    ) -> PyResult<f64> {
        let v = self.real(name, default, what)?;
        let inside = if closed { v >= lo } else { v > lo } && v <= hi;
        if inside {
            Ok(v)
        } else {
            let open = if closed { "[" } else { "(" };
            Err(PyValueError::new_err(format!(
                "{name} ({what}) must lie in {open}{lo}, {hi}], got {v}"
            )))
        }
    }

    fn optional_real(&mut self, name: &'static str, what: &str) -> PyResult<Option<f64>> {
        self.take(name).map(|v| finite(name, &v, what)).transpose()
    }

    fn flag(&mut self, name: &'static str, default: bool) -> PyResult<bool> {
        let Some(v) = self.take(name) else {
            return Ok(default);
        };
        if !v.is_instance_of::<PyBool>() {
            return Err(PyTypeError::new_err(format!(
                "{name} must be True or False, got {} ({})",
                repr(&v),
                type_name(&v)
            )));
        }
        v.extract()
    }

    fn string(&mut self, name: &'static str, default: &str, choices: &[&str]) -> PyResult<String> {
        let Some(v) = self.take(name) else {
            return Ok(default.into());
        };
        let s: String = v.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "{name} must be one of {}, got {} ({})",
                choices.join(", "),
                repr(&v),
                type_name(&v)
            ))
        })?;
        if !choices.contains(&s.as_str()) {
            return Err(PyValueError::new_err(format!(
                "{name} must be one of {}, got {s:?}",
                choices.join(", ")
            )));
        }
        Ok(s)
    }

    /// Two finite numbers (lo, hi).
    fn pair(
        &mut self,
        name: &'static str,
        default: (f64, f64),
        what: &str,
    ) -> PyResult<(f64, f64)> {
        let Some(v) = self.take(name) else {
            return Ok(default);
        };
        let items: Vec<Bound<'py, PyAny>> = v
            .try_iter()
            .and_then(|i| i.collect::<PyResult<Vec<_>>>())
            .map_err(|_| {
                PyTypeError::new_err(format!(
                    "{name} must be two numbers ({what}), got {} ({})",
                    repr(&v),
                    type_name(&v)
                ))
            })?;
        if items.len() != 2 {
            return Err(PyValueError::new_err(format!(
                "{name} must be two numbers ({what}), got {}",
                repr(&v)
            )));
        }
        Ok((
            finite(name, &items[0], what)?,
            finite(name, &items[1], what)?,
        ))
    }

    fn path(&mut self, name: &'static str) -> PyResult<Option<PathBuf>> {
        self.take(name)
            .map(|v| {
                v.extract::<PathBuf>().map_err(|_| {
                    PyTypeError::new_err(format!(
                        "{name} must be a path (str or os.PathLike), got {} ({})",
                        repr(&v),
                        type_name(&v)
                    ))
                })
            })
            .transpose()
    }

    fn object(&mut self, name: &'static str) -> Option<Bound<'py, PyAny>> {
        self.take(name)
    }

    /// Fails on the options nobody took.
    fn finish(self) -> PyResult<()> {
        match self.given.first() {
            None => Ok(()),
            Some((k, _)) => Err(PyTypeError::new_err(format!(
                "{}() got an unknown option '{k}' (accepted: {})",
                self.study,
                self.accepted.join(", ")
            ))),
        }
    }
}

/// Progress, interruption and the errors of Python code a study calls.
pub struct Watch {
    progress: Option<Py<PyAny>>,
    run: Mutex<(String, usize)>,
    stop: AtomicBool,
    pub errors: ErrorSlot,
}

impl Watch {
    fn new(progress: Option<Bound<'_, PyAny>>) -> PyResult<Self> {
        if let Some(p) = &progress {
            if !p.is_callable() {
                return Err(PyTypeError::new_err(format!(
                    "progress must be a callable progress(label, done, total), got {} ({})",
                    repr(p),
                    type_name(p)
                )));
            }
        }
        Ok(Self {
            progress: progress.map(Bound::unbind),
            run: Mutex::new((String::new(), 0)),
            stop: AtomicBool::new(false),
            errors: ErrorSlot::default(),
        })
    }

    fn fail(&self, e: PyErr) {
        let mut s = self.errors.lock().unwrap_or_else(|p| p.into_inner());
        if s.is_none() {
            *s = Some(e);
        }
        self.stop.store(true, Ordering::SeqCst);
    }

    /// Whether the study must stop: a Python exception was kept, or a signal handler (Ctrl-C)
    /// raised one now.
    fn poll(&self) -> bool {
        if self.stop.load(Ordering::SeqCst) {
            return true;
        }
        if self.errors.lock().map(|e| e.is_some()).unwrap_or(true) {
            self.stop.store(true, Ordering::SeqCst);
            return true;
        }
        if let Err(e) = Python::attach(|py| py.check_signals()) {
            self.fail(e);
        }
        self.stop.load(Ordering::SeqCst)
    }

    fn tell(&self, done: usize) {
        let Some(cb) = &self.progress else {
            return;
        };
        let (label, total) = self.run.lock().map(|r| r.clone()).unwrap_or_default();
        if let Err(e) = Python::attach(|py| cb.bind(py).call1((label, done, total)).map(drop)) {
            self.fail(e);
        }
    }

    fn take_error(&self) -> Option<PyErr> {
        self.errors.lock().unwrap_or_else(|p| p.into_inner()).take()
    }
}

impl Progress for Watch {
    fn start(&self, label: &str, total: usize) {
        if let Ok(mut r) = self.run.lock() {
            *r = (label.to_string(), total);
        }
        self.tell(0);
    }

    fn advance(&self, done: usize) {
        self.tell(done);
        self.poll();
    }

    fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }
}

/// The plate's evaluator, checking for an interrupt before each batch.
struct Interruptible<'a> {
    inner: RayonEvaluator,
    watch: &'a Watch,
}

impl BatchEvaluator for Interruptible<'_> {
    fn evaluate(&self, designs: &[Design]) -> Vec<Result<StabilitySample, Error>> {
        if self.watch.poll() {
            return designs.iter().map(|_| Err(interrupted())).collect();
        }
        self.inner.evaluate(designs)
    }

    fn settings(&self) -> &Settings {
        self.inner.settings()
    }
}

/// The error of a design not analysed because the study was interrupted (the study's own
/// error is then replaced by the interrupt).
fn interrupted() -> Error {
    Error::Numerical(NumericalError::ScanSteps {
        scan: "interrupted",
        steps: 0,
        speed: 0.0,
    })
}

/// Runs `f` on a context of the plate's evaluator, `registry` and `watch` with the GIL released;
/// a kept Python exception (Ctrl-C, a failing callback or strategy) wins over the study's error.
fn run<R, E>(
    py: Python<'_>,
    plate: &PyPlate,
    registry: &Registry,
    watch: &Watch,
    f: impl FnOnce(&Context<'_>) -> Result<R, E> + Send,
    error: fn(E) -> PyErr,
) -> PyResult<R>
where
    R: Send,
    E: Send,
{
    let evaluator = Interruptible {
        inner: RayonEvaluator::new((*plate.model).clone()),
        watch,
    };
    let r = py.detach(|| {
        let ctx = Context::new(&evaluator, registry).with_progress(watch);
        f(&ctx)
    });
    if let Some(e) = watch.take_error() {
        return Err(e);
    }
    r.map_err(error)
}

/// What every study runs with: the built-in strategies and the watch of its progress callback.
struct Call {
    registry: Registry,
    watch: Watch,
}

/// The start of every study: its [`Call`] and its keyword options (`study` names it in
/// messages).
fn begin<'py>(
    study: &'static str,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Call, Options<'py>)> {
    let mut o = Options::new(study, kwargs)?;
    let watch = Watch::new(o.object("progress"))?;
    let call = Call {
        registry: Registry::with_builtins(),
        watch,
    };
    Ok((call, o))
}

impl Call {
    /// [`run`]s the study `f` and returns its report of `kind` with the settings that produced
    /// it (and the `design`, when the study has one).
    fn report<R, E>(
        &self,
        py: Python<'_>,
        plate: &PyPlate,
        kind: &'static str,
        design: Option<&Design>,
        f: impl FnOnce(&Context<'_>) -> Result<R, E> + Send,
        error: fn(E) -> PyErr,
    ) -> PyResult<PyReport>
    where
        R: Send + serde::Serialize,
        E: Send,
    {
        let r = run(py, plate, &self.registry, &self.watch, f, error)?;
        let settings = recorded(design, plate.settings.json())?;
        Ok(PyReport::of(kind, &r)?.with_settings(settings))
    }
}

/// The sampling options shared by the robust studies.
fn sampling(
    o: &mut Options<'_>,
    registry: &Registry,
    errors: &ErrorSlot,
    samples: (usize, usize),
) -> PyResult<Sampling> {
    let samples = o.count("samples", samples.0, samples.1, 1_000_000)?;
    let sampler = match o.object("sampler") {
        Some(s) => strategies::sampler(registry, &s, errors)?,
        None => "lhs".into(),
    };
    let amplitude = o.real("amplitude", 2.0, "the perturbation amplitude in degrees")?;
    let seed = o.seed("seed", 1)?;
    let s = Sampling {
        sampler,
        samples,
        amplitude,
        seed,
    };
    if samples > 0 {
        s.options().validate().map_err(optim_error)?;
    }
    Ok(s)
}

fn checkpoint(o: &mut Options<'_>) -> PyResult<Option<CheckpointFile>> {
    let path = o.path("checkpoint")?;
    let resume = o.flag("resume", false)?;
    if resume && path.is_none() {
        return Err(PyValueError::new_err("resume=True needs a checkpoint file"));
    }
    Ok(path.map(|path| CheckpointFile { path, resume }))
}

fn bounds(o: &mut Options<'_>) -> PyResult<(f64, f64)> {
    let (lo, hi) = o.pair("bounds", (-90.0, 90.0), "LO, HI in degrees")?;
    if !(lo < hi && lo >= -360.0 && hi <= 360.0) {
        return Err(PyValueError::new_err(format!(
            "bounds must be (LO, HI) with -360 <= LO < HI <= 360 degrees, got ({lo}, {hi})"
        )));
    }
    Ok((lo, hi))
}

/// `Plate.optimise`.
pub fn optimise(
    py: Python<'_>,
    plate: &PyPlate,
    design: Design,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyReport> {
    let (call, mut o) = begin("optimise", kwargs)?;
    let de = DeOptions {
        population: o.count("pop", 20, 4, 100_000)?,
        generations: o.count("gens", 20, 0, 1_000_000)?,
        f: o.within("de_f", 0.7, "the differential weight F", (0.0, 2.0), false)?,
        cr: o.within(
            "de_cr",
            0.9,
            "the crossover probability CR",
            (0.0, 1.0),
            true,
        )?,
        strategy: match o
            .string("strategy", "rand1bin", &["rand1bin", "best1bin"])?
            .as_str()
        {
            "best1bin" => DeStrategy::Best1Bin,
            _ => DeStrategy::Rand1Bin,
        },
        bounds: BoundHandling::Reflect,
        jde: o.flag("jde", false)?,
        seed: 0,
    };
    let search = Search {
        per_ply: o.flag("per_ply", false)?,
        bounds: bounds(&mut o)?,
        min_radius: o.optional_real("min_radius", "a steering radius in m")?,
        min_hump_margin: o.optional_real("min_hump_margin", "a damping ratio")?,
    };
    let objective = match o.object("objective") {
        Some(obj) => strategies::objective(&call.registry, &obj, &call.watch.errors)?,
        None => "instability-speed".into(),
    };
    let sampling = sampling(&mut o, &call.registry, &call.watch.errors, (0, 0))?;
    let checkpoint = checkpoint(&mut o)?;
    o.finish()?;
    let de = DeOptions {
        seed: sampling.seed,
        ..de
    };
    de.validate().map_err(optim_error)?;
    let study = OptimumStudy {
        base: design,
        de,
        search,
        objective,
        sampling,
        checkpoint,
    };
    call.report(
        py,
        plate,
        "optimum",
        Some(&study.base),
        |ctx| study.run(ctx),
        optim_error,
    )
}

/// `Plate.robust`.
pub fn robust(
    py: Python<'_>,
    plate: &PyPlate,
    design: Design,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyReport> {
    let (call, mut o) = begin("robust", kwargs)?;
    let sampling = sampling(&mut o, &call.registry, &call.watch.errors, (100, 1))?;
    let min_radius = o.optional_real("min_radius", "a steering radius in m")?;
    o.finish()?;
    let study = RobustnessStudy {
        min_radius,
        ..RobustnessStudy::new(design, sampling)
    };
    call.report(
        py,
        plate,
        "robustness",
        Some(&study.design),
        |ctx| study.run(ctx),
        optim_error,
    )
}

/// `Plate.pareto`.
pub fn pareto(
    py: Python<'_>,
    plate: &PyPlate,
    design: Design,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyReport> {
    let (call, mut o) = begin("pareto", kwargs)?;
    let population = o.count("pop", 15, 4, 100_000)?;
    let generations = o.count("gens", 15, 0, 1_000_000)?;
    let sampling = sampling(&mut o, &call.registry, &call.watch.errors, (100, 1))?;
    let (m, j) = o.pair("reference", (0.0, 1.0), "mean speed in m/s, J")?;
    let min_radius = o.optional_real("min_radius", "a steering radius in m")?;
    let min_hump_margin = o.optional_real("min_hump_margin", "a damping ratio")?;
    let checkpoint = checkpoint(&mut o)?;
    o.finish()?;
    let gde3 = ParetoOptions {
        population,
        generations,
        seed: sampling.seed,
        ..ParetoOptions::default()
    };
    let study = FrontStudy {
        gde3,
        reference: [m, j],
        min_radius,
        min_hump_margin,
        checkpoint,
        ..FrontStudy::new(design, sampling)
    };
    call.report(
        py,
        plate,
        "front",
        Some(&study.base),
        |ctx| study.run(ctx),
        optim_error,
    )
}

/// `Plate.lp_optimise`.
pub fn lp_optimise(
    py: Python<'_>,
    plate: &PyPlate,
    layup: Vec<f64>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyReport> {
    let (call, mut o) = begin("lp_optimise", kwargs)?;
    let stations = o.count("stations", 5, 2, 1000)?;
    let seed = if o.given.iter().any(|(k, _)| k == "seed") {
        Some(o.seed("seed", 1)?)
    } else {
        o.accepted.push("seed");
        None
    };
    let min_radius = o.optional_real("min_radius", "a steering radius in m")?;
    o.finish()?;
    let design = Design::new(layup.clone(), 0.0, 0.0);
    let mut study = towsteer_lp::study::LpStudy::new(layup, stations);
    study.min_radius = min_radius;
    if let Some(seed) = seed {
        study.de.seed = seed;
    }
    call.report(
        py,
        plate,
        "lp",
        Some(&design),
        |ctx| study.run(ctx),
        lp_error,
    )
}

/// `Plate.reproduce`.
pub fn reproduce(
    py: Python<'_>,
    plate: &PyPlate,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyReport> {
    let (call, mut o) = begin("reproduce", kwargs)?;
    let seed = o.seed("seed", 1)?;
    let samples = o.count("samples", 100, 1, 1_000_000)?;
    let sampler = match o.object("sampler") {
        Some(s) => strategies::sampler(&call.registry, &s, &call.watch.errors)?,
        None => "lhs".into(),
    };
    let extended = o.flag("extended", true)?;
    o.finish()?;
    let study = Reproduction {
        seed,
        samples,
        sampler,
        extended,
        ..Reproduction::default()
    };
    call.report(
        py,
        plate,
        "reproduction",
        None,
        |ctx| study.run(ctx),
        optim_error,
    )
}
