//! The optimum of the tow angles by differential evolution (paper section 4; robust objectives
//! with samples, section 5).

use serde::{Deserialize, Serialize};
use towsteer_core::structure::laminate::min_steering_radius_of;
use towsteer_core::Design;

use super::{infeasible, observe, CheckpointFile, Context, Margins, Sampling, ACTIVE};
use crate::de::DeOptions;
use crate::error::OptimError;
use crate::optimiser::Optimiser;
use crate::problem::DesignProblem;
use crate::space::{DesignSpace, Variable};

/// What is searched: the variables (one T0/T1 pair, or one per ply), their bounds (degrees)
/// and the steering-radius constraint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Search {
    /// A T0/T1 pair per ply instead of one shared pair.
    pub per_ply: bool,
    /// Bounds of every tow angle (degrees).
    pub bounds: (f64, f64),
    /// Smallest admissible steering radius of any fibre (m), handled feasibility-first; None
    /// for no constraint.
    pub min_radius: Option<f64>,
    /// Smallest admissible hump margin of the nominal design (damping ratio, docs/model.md
    /// section 6, "Flutter margins"), handled feasibility-first; None for no constraint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_hump_margin: Option<f64>,
}

impl Default for Search {
    /// One shared T0/T1 pair in [-90, 90] degrees, unconstrained: the paper's problem.
    fn default() -> Self {
        Self {
            per_ply: false,
            bounds: (-90.0, 90.0),
            min_radius: None,
            min_hump_margin: None,
        }
    }
}

/// The optimum of an objective strategy over the tow angles of `base` by differential
/// evolution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimumStudy {
    /// The laminate (its tow angles are the starting design only as far as `search` keeps
    /// them).
    pub base: Design,
    /// Differential evolution: budget, scheme, seed.
    pub de: DeOptions,
    /// The variables, bounds and constraint.
    pub search: Search,
    /// Objective strategy (single-valued), e.g. `instability-speed`, or `mean-effective` with
    /// samples for a robust optimum.
    pub objective: String,
    /// The perturbations of robust objectives (`samples` 0: deterministic).
    pub sampling: Sampling,
    /// Checkpoint of the run, if any.
    pub checkpoint: Option<CheckpointFile>,
}

impl OptimumStudy {
    /// The paper's deterministic optimum of `base`: the instability speed over one T0/T1 pair
    /// in [-90, 90] degrees, DE rand/1/bin 20 x 20, seed 1.
    pub fn new(base: Design) -> Self {
        Self {
            base,
            de: DeOptions::default(),
            search: Search::default(),
            objective: "instability-speed".into(),
            sampling: Sampling {
                samples: 0,
                ..Sampling::default()
            },
            checkpoint: None,
        }
    }

    /// Describes the problem for its checkpoint: a checkpoint resumes only the same one.
    fn fingerprint(&self, ctx: &Context<'_>) -> String {
        format!(
            "optimise {:?} {:?} per_ply={} bounds={:?} objective={} samples={} sampler={} amplitude={}{}",
            self.base.layup,
            ctx.evaluator.settings(),
            self.search.per_ply,
            self.search.bounds,
            self.objective,
            self.sampling.samples,
            self.sampling.sampler,
            self.sampling.amplitude,
            self.search
                .min_radius
                .map_or(String::new(), |r| format!(" min_radius={r}")),
        ) + &self
            .search
            .min_hump_margin
            .map_or(String::new(), |h| format!(" min_hump_margin={h}"))
            + &super::aero_fingerprint(ctx)
    }

    fn space(&self) -> Result<DesignSpace, OptimError> {
        let (lo, hi) = self.search.bounds;
        if !(lo < hi && lo >= -360.0 && hi <= 360.0) {
            return Err(OptimError::option(
                "bounds",
                format!("{lo},{hi}"),
                "LO,HI with -360 <= LO < HI <= 360 degrees",
            ));
        }
        let vars = if self.search.per_ply {
            (0..self.base.layup.len())
                .flat_map(|k| [(Variable::PlyT0(k), lo, hi), (Variable::PlyT1(k), lo, hi)])
                .collect()
        } else {
            vec![(Variable::T0, lo, hi), (Variable::T1, lo, hi)]
        };
        DesignSpace::new(self.base.clone(), vars)
    }

    /// Runs the study.
    pub fn run(&self, ctx: &Context<'_>) -> Result<OptimumReport, OptimError> {
        self.run_as(ctx, "optimise")
    }

    /// Runs the study, telling the progress display it is `label`.
    pub(crate) fn run_as(
        &self,
        ctx: &Context<'_>,
        label: &str,
    ) -> Result<OptimumReport, OptimError> {
        self.de.validate()?;
        let perturbations = if self.sampling.samples > 0 {
            self.sampling.perturbations(ctx)?
        } else {
            Vec::new()
        };
        let objective = ctx.objective(&self.objective)?;
        let values = objective.values().len();
        if values != 1 {
            return Err(OptimError::Option {
                field: "objective",
                value: format!("{} ({values} values)", self.objective),
                expected: "a single-valued objective (a Pareto front takes several)",
            });
        }
        let constraint = ctx.min_radius(self.search.min_radius)?;
        let hump_constraint = ctx.min_hump_margin(self.search.min_hump_margin)?;
        let n_samples = perturbations.len();
        let problem =
            DesignProblem::new(self.space()?, ctx.evaluator, vec![objective], perturbations)?
                .with_min_radius(constraint)
                .with_min_hump_margin(hump_constraint.clone());
        let fingerprint = self.fingerprint(ctx);
        let checkpoint = self.checkpoint.as_ref().map(|c| c.with(&fingerprint));
        let mut observer = observe(ctx.progress, label, self.de.generations);
        let r = self.de.optimise(&problem, checkpoint, &mut observer);
        ctx.progress.finish();
        let r = r?;
        let design = problem.space().design(&r.x);
        if let (Some(c), true) = (constraint, r.violation > 0.0) {
            if c.violation(&design) > 0.0 {
                return Err(infeasible(&c, &design));
            }
        }
        if let (Some(c), true) = (&hump_constraint, r.violation > 0.0) {
            return Err(OptimError::InfeasibleHumpMargin {
                bound: c.bound,
                closest: c.hump_margin(&design)?.unwrap_or(f64::INFINITY),
            });
        }
        let s = ctx.stability(&design)?;
        let margins = ctx.margins(std::slice::from_ref(&design))?.remove(0);
        let span = ctx.evaluator.settings().span;
        Ok(OptimumReport {
            layup: design.layup.clone(),
            t0: design.tow(0).0,
            t1: design.tow(0).1,
            ply_tow: design.ply_tow.clone(),
            objective: self.objective.clone(),
            objective_value: r.value,
            instability_speed: s.instability_speed,
            flutter_speed: defined(s.flutter_speed),
            divergence_speed: defined(s.divergence_speed),
            min_steering_radius: min_steering_radius_of(&design, span),
            min_radius: constraint.map(|c| c.radius),
            min_radius_active: constraint.map(|c| c.active(&design, ACTIVE)),
            evaluations: r.evaluations,
            analyses: r.evaluations * (1 + n_samples),
            population: self.de.population,
            generations: r.generations,
            seed: self.de.seed,
            history: r.history,
            min_hump_margin: self.search.min_hump_margin,
            aero_model: super::aero_of(ctx),
            margins,
        })
    }
}

/// A speed of a [`towsteer_plugin_api::StabilitySample`] (NaN: none below the ceiling).
fn defined(v: f64) -> Option<f64> {
    (!v.is_nan()).then_some(v)
}

/// The optimum an [`OptimumStudy`] found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimumReport {
    /// Half stack (degrees).
    pub layup: Vec<f64>,
    /// Root tow angle (degrees; the first ply's with per-ply tow angles).
    pub t0: f64,
    /// Tip tow angle (degrees).
    pub t1: f64,
    /// Per-ply tow angles, when searched per ply.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ply_tow: Option<Vec<[f64; 2]>>,
    /// Objective strategy.
    pub objective: String,
    /// The objective value at the optimum.
    pub objective_value: f64,
    /// Nominal instability speed (m/s; v_max when none below it).
    pub instability_speed: f64,
    /// Flutter speed (m/s) or null.
    pub flutter_speed: Option<f64>,
    /// Divergence speed (m/s) or null.
    pub divergence_speed: Option<f64>,
    /// Smallest radius of curvature of any fibre of the optimum (m), null when straight.
    pub min_steering_radius: Option<f64>,
    /// The steering-radius constraint (m), null when none was given.
    pub min_radius: Option<f64>,
    /// Whether the optimum lies on the constraint (its radius within 1 % of the bound); null
    /// without a constraint.
    pub min_radius_active: Option<bool>,
    /// Designs evaluated (each robust one counts once, its samples not included).
    pub evaluations: usize,
    /// Plate analyses run (designs x (1 + samples)).
    pub analyses: usize,
    /// Population.
    pub population: usize,
    /// Generations.
    pub generations: usize,
    /// Seed.
    pub seed: u64,
    /// Best objective value per generation.
    pub history: Vec<f64>,
    /// The hump-margin constraint (damping ratio), absent when none was given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_hump_margin: Option<f64>,
    /// The aerodynamic model, when not the quasi-steady default (`unsteady`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aero_model: Option<towsteer_core::Aerodynamics>,
    /// The optimum's flutter margins (`speeds_at_damping`, `hump_margin`,
    /// `hump_margin_warning`).
    #[serde(flatten)]
    pub margins: Margins,
}
