//! Optimisation problems: points of a box -> objective values.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use towsteer_core::{Design, PlateModel};
use towsteer_plugin_api::{Objective, PluginError, Sense, StabilitySample};

use crate::error::OptimError;
use crate::evaluate::BatchEvaluator;
use crate::space::{perturb, DesignSpace};

/// A box-constrained problem with one or more objectives, evaluated a batch of points at a time.
pub trait Problem: Sync {
    /// Lower and upper bound of each variable.
    fn bounds(&self) -> &[(f64, f64)];

    /// Name and sense of each objective value.
    fn objectives(&self) -> Vec<(String, Sense)>;

    /// The objective values of each point, in order; `None` for a point that could not be
    /// evaluated (the optimisers rank it last). An `Err` aborts the run.
    fn evaluate(&self, xs: &[Vec<f64>]) -> Result<Vec<Option<Vec<f64>>>, OptimError>;

    /// How far `x` violates the problem's constraints: 0 when it meets them all, positive
    /// otherwise (larger is worse). The optimisers compare feasibility first (Deb's rules): a
    /// feasible point beats an infeasible one, two infeasible points compare by violation, two
    /// feasible ones by their objectives. Unconstrained problems keep the default, 0.
    fn violation(&self, _x: &[f64]) -> f64 {
        0.0
    }
}

/// Feasibility-first "no worse than" of single-objective costs with violations (Deb 2000):
/// both feasible: by cost; otherwise by violation.
pub(crate) fn no_worse(cost_a: f64, viol_a: f64, cost_b: f64, viol_b: f64) -> bool {
    if viol_a == 0.0 && viol_b == 0.0 {
        cost_a <= cost_b
    } else {
        viol_a <= viol_b
    }
}

/// A lower bound on the steering radius of every ply (docs/model.md section 3), the
/// manufacturing constraint of fibre placement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinRadius {
    /// Smallest admissible radius of curvature of a fibre (m).
    pub radius: f64,
    /// Semi-span of the plate (m), over which the tow angle varies.
    pub span: f64,
}

impl MinRadius {
    /// The constraint `min steering radius >= radius` over the span `span`; the radius must
    /// be a positive finite length.
    pub fn new(radius: f64, span: f64) -> Result<Self, OptimError> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(OptimError::option(
                "min-radius",
                radius,
                "a positive, finite radius in metres",
            ));
        }
        Ok(Self { radius, span })
    }

    /// The relative violation max(0, 1 - R_design / R_min) of `design`: 0 when it meets the
    /// bound, up to 1 for the tightest paths.
    pub fn violation(&self, design: &Design) -> f64 {
        match towsteer_core::structure::laminate::min_steering_radius_of(design, self.span) {
            Some(r) => (1.0 - r / self.radius).max(0.0),
            None => 0.0,
        }
    }

    /// Whether the bound is active at `design`: met, within `rel` of the bound.
    pub fn active(&self, design: &Design, rel: f64) -> bool {
        towsteer_core::structure::laminate::min_steering_radius_of(design, self.span)
            .is_some_and(|r| r >= self.radius * (1.0 - 1e-12) && r <= self.radius * (1.0 + rel))
    }
}

/// Objective values turned into costs to minimise (maximised values negated); a point that
/// could not be evaluated costs +inf in every objective.
pub(crate) fn costs(values: &Option<Vec<f64>>, senses: &[Sense]) -> Vec<f64> {
    match values {
        Some(v) => v
            .iter()
            .zip(senses)
            .map(|(&x, s)| match s {
                Sense::Maximise => -x,
                Sense::Minimise => x,
            })
            .map(|c| if c.is_nan() { f64::INFINITY } else { c })
            .collect(),
        None => vec![f64::INFINITY; senses.len()],
    }
}

/// A problem given by a closure that minimises one value per point (test functions).
pub struct FnProblem<F> {
    bounds: Vec<(f64, f64)>,
    f: F,
}

impl<F: Fn(&[f64]) -> f64 + Sync> FnProblem<F> {
    /// Minimise `f` over the box `bounds`.
    pub fn new(bounds: Vec<(f64, f64)>, f: F) -> Self {
        Self { bounds, f }
    }
}

impl<F: Fn(&[f64]) -> f64 + Sync> Problem for FnProblem<F> {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }
    fn objectives(&self) -> Vec<(String, Sense)> {
        vec![("f".into(), Sense::Minimise)]
    }
    fn evaluate(&self, xs: &[Vec<f64>]) -> Result<Vec<Option<Vec<f64>>>, OptimError> {
        Ok(xs.iter().map(|x| Some(vec![(self.f)(x)])).collect())
    }
}

/// A lower bound on the hump margin of the nominal design (docs/model.md section 6, "Flutter
/// margins"): the least damping ratio to which a branch falls back after having risen, below
/// the instability speed. A design without such a dip meets it. Each design's hump margin costs
/// about 26 ms (a tracked V-g grid), so it is computed once per design and kept.
#[derive(Debug)]
pub struct MinHumpMargin {
    /// The smallest admissible hump margin (damping ratio).
    pub bound: f64,
    model: PlateModel,
    seen: Mutex<HashMap<Vec<u64>, f64>>,
}

impl MinHumpMargin {
    /// The constraint `hump margin >= bound` on designs of `model`; the bound must be a damping
    /// ratio in (0, 1).
    pub fn new(bound: f64, model: PlateModel) -> Result<Self, OptimError> {
        if !(bound > 0.0 && bound < 1.0) {
            return Err(OptimError::option(
                "min-hump-margin",
                bound,
                "a damping ratio in (0, 1), e.g. 0.015 (MIL-A-8870C, g = 0.03)",
            ));
        }
        Ok(Self {
            bound,
            model,
            seen: Mutex::new(HashMap::new()),
        })
    }

    /// The hump margin of `design` (`None`: no dip), or the analysis error.
    pub fn hump_margin(&self, design: &Design) -> Result<Option<f64>, towsteer_core::Error> {
        let r = self.model.analyse(design)?;
        Ok(self.model.hump(design, &r)?.map(|h| h.damping_ratio))
    }

    /// The relative violation max(0, 1 - h / bound) of `design` with hump margin h (above 1 for
    /// a negative margin; 0 without a hump); a design that cannot be analysed violates it by
    /// `f64::MAX`.
    pub fn violation(&self, design: &Design) -> f64 {
        let key: Vec<u64> = design
            .layup
            .iter()
            .chain([design.t0, design.t1].iter())
            .chain(design.ply_tow.iter().flatten().flatten())
            .map(|v| v.to_bits())
            .collect();
        let lock = || self.seen.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(v) = lock().get(&key) {
            return *v;
        }
        let v = match self.hump_margin(design) {
            Ok(Some(h)) => (1.0 - h / self.bound).max(0.0),
            Ok(None) => 0.0,
            Err(_) => f64::MAX,
        };
        lock().insert(key, v);
        v
    }
}

/// Plate designs of a [`DesignSpace`], scored by objective strategies on the nominal design and
/// (for robust problems) its perturbed neighbours. All designs of a batch, nominal and
/// perturbed, go to the evaluator in one call.
pub struct DesignProblem<'a> {
    space: DesignSpace,
    evaluator: &'a dyn BatchEvaluator,
    objectives: Vec<Arc<dyn Objective>>,
    perturbations: Vec<[f64; 2]>,
    senses: Vec<(String, Sense)>,
    min_radius: Option<MinRadius>,
    min_hump_margin: Option<Arc<MinHumpMargin>>,
}

impl<'a> DesignProblem<'a> {
    /// A problem over `space` scored by `objectives` (their values are concatenated), with the
    /// perturbations (d0, d1) in degrees applied to each design (empty: deterministic).
    pub fn new(
        space: DesignSpace,
        evaluator: &'a dyn BatchEvaluator,
        objectives: Vec<Arc<dyn Objective>>,
        perturbations: Vec<[f64; 2]>,
    ) -> Result<Self, OptimError> {
        if objectives.is_empty() {
            return Err(OptimError::option(
                "objectives",
                0,
                "at least one objective strategy",
            ));
        }
        let senses = objectives.iter().flat_map(|o| o.values()).collect();
        Ok(Self {
            space,
            evaluator,
            objectives,
            perturbations,
            senses,
            min_radius: None,
            min_hump_margin: None,
        })
    }

    /// The problem with the steering-radius constraint `bound` on the nominal design.
    pub fn with_min_radius(mut self, bound: Option<MinRadius>) -> Self {
        self.min_radius = bound;
        self
    }

    /// The problem with the hump-margin constraint `bound` on the nominal design.
    pub fn with_min_hump_margin(mut self, bound: Option<Arc<MinHumpMargin>>) -> Self {
        self.min_hump_margin = bound;
        self
    }

    /// The steering-radius constraint, if any.
    pub fn min_radius(&self) -> Option<MinRadius> {
        self.min_radius
    }

    /// The design space.
    pub fn space(&self) -> &DesignSpace {
        &self.space
    }

    /// Designs analysed per point: the nominal and its perturbed neighbours.
    pub fn analyses_per_point(&self) -> usize {
        1 + self.perturbations.len()
    }

    /// The nominal and perturbed stability of each point (None where an analysis failed).
    pub fn stability(&self, xs: &[Vec<f64>]) -> Vec<Option<Vec<StabilitySample>>> {
        let per = self.analyses_per_point();
        let mut designs: Vec<Design> = Vec::with_capacity(xs.len() * per);
        for x in xs {
            let d = self.space.design(x);
            for p in &self.perturbations {
                designs.push(perturb(&d, p[0], p[1]));
            }
            designs.push(d);
        }
        let results = self.evaluator.evaluate(&designs);
        results
            .chunks(per)
            .map(|chunk| chunk.iter().map(|r| r.as_ref().ok().copied()).collect())
            .collect()
    }

    /// Objective values from a point's stability (nominal last).
    pub fn score(&self, stability: &[StabilitySample]) -> Result<Vec<f64>, PluginError> {
        let (nominal, samples) = stability.split_last().expect("the nominal is always there");
        let mut out = Vec::with_capacity(self.senses.len());
        for o in &self.objectives {
            let k = o.values().len();
            let mut v = vec![f64::NAN; k];
            o.evaluate(nominal, samples, &mut v)?;
            out.extend(v);
        }
        Ok(out)
    }
}

impl Problem for DesignProblem<'_> {
    fn bounds(&self) -> &[(f64, f64)] {
        self.space.bounds()
    }

    fn objectives(&self) -> Vec<(String, Sense)> {
        self.senses.clone()
    }

    /// The steering-radius violation plus the hump-margin violation (each relative to its
    /// bound).
    fn violation(&self, x: &[f64]) -> f64 {
        let design = self.space.design(x);
        let radius = self.min_radius.map_or(0.0, |c| c.violation(&design));
        let hump = self
            .min_hump_margin
            .as_ref()
            .map_or(0.0, |c| c.violation(&design));
        radius + hump
    }

    fn evaluate(&self, xs: &[Vec<f64>]) -> Result<Vec<Option<Vec<f64>>>, OptimError> {
        self.stability(xs)
            .into_iter()
            .map(|s| match s {
                Some(s) => Ok(Some(self.score(&s)?)),
                None => Ok(None),
            })
            .collect()
    }
}
