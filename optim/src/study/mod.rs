//! The studies a user runs, as typed descriptions that serialise, and the reports they return
//! (paper sections 4-5 and its reproduction):
//!
//! - [`OptimumStudy`] -> [`OptimumReport`]: the deterministic (or robust single-objective)
//!   optimum of the tow angles by differential evolution;
//! - [`RobustnessStudy`] -> [`RobustReport`]: one design under random tow-angle perturbations
//!   (Eqs. 22 and 24);
//! - [`FrontStudy`] -> [`FrontReport`]: the robust Pareto front (maximise the mean instability
//!   speed, minimise J) by GDE3;
//! - [`Reproduction`] -> [`ReproductionReport`]: the paper's study as a list of such steps for
//!   each of its laminates ([`Reproduction::steps`]).
//!
//! Every study runs on a [`Context`]: a [`BatchEvaluator`] (the one seam to the model, so a
//! distributed back end serves every study), the strategies the study names (a [`Registry`])
//! and a [`Progress`] display. The command-line tool only parses its arguments into a study,
//! runs it and prints or writes the report.
//!
//! ```no_run
//! use towsteer_core::{Design, PlateModel, Settings};
//! use towsteer_optim::study::{Context, OptimumStudy};
//! use towsteer_optim::RayonEvaluator;
//! use towsteer_plugin_api::Registry;
//!
//! let evaluator = RayonEvaluator::new(PlateModel::new(Settings::default()).unwrap());
//! let strategies = Registry::with_builtins();
//! let study = OptimumStudy::new(Design::new(vec![0.0, -45.0, 45.0], 0.0, 0.0));
//! let report = study.run(&Context::new(&evaluator, &strategies)).unwrap();
//! assert!(report.instability_speed > 40.0); // C1: the paper's optimum is 41 m/s
//! println!("{}", serde_json::to_string(&report).unwrap());
//! ```

mod analysis;
mod chordwise;
mod front;
mod manufacturable;
mod optimum;
mod reproduction;
mod robustness;

use std::path::PathBuf;
use std::sync::Arc;

use serde::{Deserialize, Serialize};
use towsteer_core::stability::{Hump, SpeedAtDamping};
use towsteer_core::{Design, PlateModel};
use towsteer_plugin_api::{Objective, Registry, Sampler, StabilitySample};

use crate::checkpoint::Checkpointing;
use crate::error::OptimError;
use crate::evaluate::BatchEvaluator;
use crate::problem::{MinHumpMargin, MinRadius};
use crate::robust::{self, RobustOptions};

pub use analysis::{AnalysisReport, MarginReport};
pub use chordwise::{
    ChordwiseBending, DesignRow, MovedOptimum, PlateAnswer, SlendernessRow, ASPECT_RATIOS,
    CONVERGED_CHORD_TERMS,
};
pub use front::{FrontMember, FrontReport, FrontStudy};
pub use manufacturable::{
    ConstrainedPick, Manufacturable, ManufacturableStudy, AFP_RADIUS, LOOSE_RADIUS, TRADE_OFF_RADII,
};
pub use optimum::{OptimumReport, OptimumStudy, Search};

pub use reproduction::{
    Baseline, CaseResults, DampedPair, DampingRequirement, DesignUnderBoth, PaperCase,
    Reproduction, ReproductionReport, Step, Steps, UnsteadyColumn, UnsteadySpeeds,
    REQUIRED_DAMPING, ROBUST_J_CAP,
};
pub use robustness::{RadiusCheck, RobustReport, RobustnessStudy};

/// Told how the optimisation runs of a study advance (a progress bar, a log line); every
/// method defaults to doing nothing.
pub trait Progress {
    /// A run named `label` of `total` generations starts.
    fn start(&self, _label: &str, _total: usize) {}
    /// `done` generations of the current run are finished.
    fn advance(&self, _done: usize) {}
    /// The current run is over.
    fn finish(&self) {}
    /// Whether the study should stop (a user's interrupt): asked after every generation, and a
    /// run then stops there, as an optimiser observer that returns false stops it.
    fn stop_requested(&self) -> bool {
        false
    }
}

/// A [`Progress`] that shows nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {}

/// What a study runs on: the evaluator of designs, the strategies it names, and a progress
/// display.
#[derive(Clone, Copy)]
pub struct Context<'a> {
    /// Evaluates the designs (the studies read the plate's settings from it too).
    pub evaluator: &'a dyn BatchEvaluator,
    /// The samplers and objectives, looked up by the names in the study.
    pub strategies: &'a Registry,
    /// Told about every optimisation run.
    pub progress: &'a dyn Progress,
}

impl<'a> Context<'a> {
    /// A context that shows no progress.
    pub fn new(evaluator: &'a dyn BatchEvaluator, strategies: &'a Registry) -> Self {
        Self {
            evaluator,
            strategies,
            progress: &Silent,
        }
    }

    /// The same context telling `progress` about its runs.
    pub fn with_progress(self, progress: &'a dyn Progress) -> Self {
        Self { progress, ..self }
    }

    /// The objective strategy of `spec`: `NAME`, or `NAME:KEY=VALUE,KEY=VALUE` with its
    /// parameters (the others take their defaults; see [`strategy_spec`]).
    pub fn objective(&self, spec: &str) -> Result<Arc<dyn Objective>, OptimError> {
        let (name, params) = strategy_spec("objective", spec)?;
        self.strategies
            .objective(name, &params)
            .map_err(OptimError::Lookup)
    }

    /// The sampler strategy of `spec`: `NAME`, or `NAME:KEY=VALUE,KEY=VALUE` with its
    /// parameters (see [`strategy_spec`]).
    pub fn sampler(&self, spec: &str) -> Result<Arc<dyn Sampler>, OptimError> {
        let (name, params) = strategy_spec("sampler", spec)?;
        self.strategies
            .sampler(name, &params)
            .map_err(OptimError::Lookup)
    }

    /// The steering-radius constraint `radius` (m) over the plate's span, checked.
    fn min_radius(&self, radius: Option<f64>) -> Result<Option<MinRadius>, OptimError> {
        radius
            .map(|r| MinRadius::new(r, self.evaluator.settings().span))
            .transpose()
    }

    /// The hump-margin constraint `bound` (a damping ratio) on a plate model of the evaluator's
    /// settings and aerodynamic model, checked.
    fn min_hump_margin(
        &self,
        bound: Option<f64>,
    ) -> Result<Option<Arc<MinHumpMargin>>, OptimError> {
        bound
            .map(|h| {
                let model = PlateModel::new(self.evaluator.settings().clone())?;
                MinHumpMargin::new(h, model).map(Arc::new)
            })
            .transpose()
    }

    /// The flutter margins of `designs` (docs/model.md section 6, "Flutter margins"; section 12
    /// under the unsteady model), on a plate model of the evaluator's settings and aerodynamic
    /// model, in parallel, in input order.
    pub fn margins(&self, designs: &[Design]) -> Result<Vec<Margins>, OptimError> {
        use rayon::prelude::*;
        let model = PlateModel::new(self.evaluator.settings().clone())?;
        designs
            .par_iter()
            .map(|d| {
                let r = model.analyse(d)?;
                let m = model.margins(d, &r)?;
                Ok(Margins {
                    hump_margin_warning: m.warning(),
                    speeds_at_damping: m.speeds_at_damping,
                    hump_margin: m.hump,
                })
            })
            .collect()
    }

    /// The stability of one design.
    fn stability(&self, design: &Design) -> Result<StabilitySample, OptimError> {
        let mut r = self.evaluator.evaluate(std::slice::from_ref(design));
        Ok(r.pop().expect("one result per design")?)
    }
}

/// A strategy's name and its `(key, value)` parameters.
pub type Spec<'s> = (&'s str, Vec<(&'s str, &'s str)>);

/// A strategy as a study names it: `NAME`, or `NAME:KEY=VALUE,KEY=VALUE` with parameters
/// (`reliability:required_speed=35`, `monte-carlo:rounds=20`); `kind` ("objective",
/// "sampler") names it in the error.
///
/// ```
/// use towsteer_optim::study::strategy_spec;
/// assert_eq!(strategy_spec("objective", "lhs").unwrap(), ("lhs", vec![]));
/// assert_eq!(
///     strategy_spec("objective", "reliability:required_speed=35").unwrap(),
///     ("reliability", vec![("required_speed", "35")])
/// );
/// assert!(strategy_spec("objective", "reliability:required_speed").is_err());
/// ```
pub fn strategy_spec<'s>(kind: &'static str, spec: &'s str) -> Result<Spec<'s>, OptimError> {
    let bad = || {
        OptimError::option(
            kind,
            spec,
            "a strategy NAME, or NAME:KEY=VALUE,KEY=VALUE with its parameters (towsteer plugins lists them)",
        )
    };
    let (name, rest) = match spec.split_once(':') {
        Some((name, rest)) => (name.trim(), Some(rest)),
        None => (spec.trim(), None),
    };
    if name.is_empty() {
        return Err(bad());
    }
    let mut params = Vec::new();
    if let Some(rest) = rest {
        for pair in rest.split(',') {
            let (k, v) = pair.split_once('=').ok_or_else(bad)?;
            let (k, v) = (k.trim(), v.trim());
            if k.is_empty() {
                return Err(bad());
            }
            params.push((k, v));
        }
    }
    Ok((name, params))
}

/// The flutter margins of a reported design (docs/model.md section 6, "Flutter margins"):
/// serialised at the end of each report that has them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Margins {
    /// The instability speed at required damping ratios 0.005, 0.01 and 0.03.
    #[serde(default)]
    pub speeds_at_damping: Vec<SpeedAtDamping>,
    /// The least damping ratio of a branch dip below the instability speed, null when none.
    #[serde(default)]
    pub hump_margin: Option<Hump>,
    /// Present when the hump margin is below 0.015 (MIL-A-8870C, g = 0.03): the warning text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hump_margin_warning: Option<String>,
}

/// How the neighbourhood of a design is sampled: N perturbations of T0 and T1, uniform in
/// [-a, a] degrees, from a sampler strategy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sampling {
    /// Sampler strategy (built in: monte-carlo, lhs, sobol).
    pub sampler: String,
    /// Perturbed samples N per design (0 in an [`OptimumStudy`]: deterministic).
    pub samples: usize,
    /// Amplitude a (degrees).
    pub amplitude: f64,
    /// Seed of the sampler.
    pub seed: u64,
}

impl Default for Sampling {
    /// The paper's: 100 Latin-hypercube samples, +-2 degrees, seed 1.
    fn default() -> Self {
        let o = RobustOptions::default();
        Self {
            sampler: "lhs".into(),
            samples: o.samples,
            amplitude: o.amplitude,
            seed: o.seed,
        }
    }
}

impl Sampling {
    /// The sampler's options.
    pub fn options(&self) -> RobustOptions {
        RobustOptions {
            samples: self.samples,
            amplitude: self.amplitude,
            seed: self.seed,
        }
    }

    /// The N perturbations (d0, d1) in degrees (checked options, the sampler looked up).
    pub fn perturbations(&self, ctx: &Context<'_>) -> Result<Vec<[f64; 2]>, OptimError> {
        let sampler = ctx.sampler(&self.sampler)?;
        robust::perturbations(sampler.as_ref(), &self.options())
    }
}

/// A checkpoint file of an optimisation run: written atomically after every generation, and
/// continued from when `resume` is set and it exists.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CheckpointFile {
    /// The file.
    pub path: PathBuf,
    /// Continue from it if it exists.
    pub resume: bool,
}

impl CheckpointFile {
    fn with<'a>(&'a self, fingerprint: &'a str) -> Checkpointing<'a> {
        Checkpointing {
            path: &self.path,
            resume: self.resume,
            fingerprint,
        }
    }
}

/// The aerodynamic model a report names: `None` for the quasi-steady default (whose reports
/// are unchanged), the model otherwise.
fn aero_of(ctx: &Context<'_>) -> Option<towsteer_core::Aerodynamics> {
    let aero = ctx.evaluator.settings().aero;
    (aero != towsteer_core::Aerodynamics::QuasiSteady).then_some(aero)
}

/// The aerodynamic model in a checkpoint's fingerprint: nothing for the quasi-steady default
/// (so that its checkpoints stay valid), " aero=unsteady" otherwise.
fn aero_fingerprint(ctx: &Context<'_>) -> String {
    match ctx.evaluator.settings().aero {
        towsteer_core::Aerodynamics::QuasiSteady => String::new(),
        towsteer_core::Aerodynamics::Unsteady => " aero=unsteady".into(),
    }
}

/// A relative margin within which a design "lies on" the steering-radius bound.
pub const ACTIVE: f64 = 0.01;

/// The error when the best design found does not meet the steering-radius bound.
fn infeasible(c: &MinRadius, best: &Design) -> OptimError {
    OptimError::Infeasible {
        radius: c.radius,
        closest: towsteer_core::structure::laminate::min_steering_radius_of(best, c.span),
    }
}

/// Tells `progress` about one run under `label`, as an optimiser observer.
fn observe<'a>(
    progress: &'a dyn Progress,
    label: &str,
    total: usize,
) -> impl FnMut(usize, usize, f64) -> bool + 'a {
    progress.start(label, total);
    move |done, _, _| {
        progress.advance(done);
        !progress.stop_requested()
    }
}
