//! The robust Pareto front of the tow angles (paper section 5, Figure 8): maximise the mean
//! instability speed f_eff (Eq. 22), minimise the variation J (Eq. 24), by GDE3.

use serde::{Deserialize, Serialize};
use towsteer_core::structure::laminate::min_steering_radius_of;
use towsteer_core::Design;

use super::{infeasible, observe, CheckpointFile, Context, Margins, Sampling, ACTIVE};
use crate::error::OptimError;
use crate::optimiser::Optimiser;
use crate::pareto::{hypervolume_2d, FrontPoint, ParetoOptions};
use crate::problem::DesignProblem;
use crate::space::DesignSpace;

/// The robust Pareto front of the tow angles of `base` (T0, T1 in [-90, 90] degrees).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrontStudy {
    /// The laminate.
    pub base: Design,
    /// GDE3: budget, F, CR, seed.
    pub gde3: ParetoOptions,
    /// The perturbations every design is scored on (common random numbers).
    pub sampling: Sampling,
    /// Reference point of the hypervolume: (mean instability speed in m/s, J).
    pub reference: [f64; 2],
    /// Smallest admissible steering radius of any fibre (m), by constrained domination; None
    /// for no constraint.
    pub min_radius: Option<f64>,
    /// Smallest admissible hump margin of a member's nominal design (damping ratio,
    /// docs/model.md section 6, "Flutter margins"), by constrained domination; None for no
    /// constraint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_hump_margin: Option<f64>,
    /// Checkpoint of the run, if any.
    pub checkpoint: Option<CheckpointFile>,
}

impl FrontStudy {
    /// The paper's robust front of `base`: GDE3 15 x 15 on `sampling`, seeded like it,
    /// hypervolume from (0 m/s, J = 1), unconstrained.
    pub fn new(base: Design, sampling: Sampling) -> Self {
        Self {
            base,
            gde3: ParetoOptions {
                seed: sampling.seed,
                ..ParetoOptions::default()
            },
            sampling,
            reference: [0.0, 1.0],
            min_radius: None,
            min_hump_margin: None,
            checkpoint: None,
        }
    }

    /// Describes the problem for its checkpoint: a checkpoint resumes only the same one.
    fn fingerprint(&self, ctx: &Context<'_>) -> String {
        format!(
            "pareto {:?} {:?} samples={} sampler={} amplitude={}{}",
            self.base.layup,
            ctx.evaluator.settings(),
            self.sampling.samples,
            self.sampling.sampler,
            self.sampling.amplitude,
            self.min_radius
                .map_or(String::new(), |r| format!(" min_radius={r}"))
        ) + &self
            .min_hump_margin
            .map_or(String::new(), |h| format!(" min_hump_margin={h}"))
            + &super::aero_fingerprint(ctx)
    }

    /// Runs the study.
    pub fn run(&self, ctx: &Context<'_>) -> Result<FrontReport, OptimError> {
        self.run_as(ctx, "pareto")
    }

    /// Runs the study, telling the progress display it is `label`.
    pub(crate) fn run_as(&self, ctx: &Context<'_>, label: &str) -> Result<FrontReport, OptimError> {
        let perturbations = self.sampling.perturbations(ctx)?;
        let constraint = ctx.min_radius(self.min_radius)?;
        let hump_constraint = ctx.min_hump_margin(self.min_hump_margin)?;
        let problem = DesignProblem::new(
            DesignSpace::tow_angles(self.base.clone()),
            ctx.evaluator,
            vec![
                ctx.objective("mean-effective")?,
                ctx.objective("variation")?,
            ],
            perturbations,
        )?
        .with_min_radius(constraint)
        .with_min_hump_margin(hump_constraint.clone());
        let fingerprint = self.fingerprint(ctx);
        let checkpoint = self.checkpoint.as_ref().map(|c| c.with(&fingerprint));
        let mut observer = observe(ctx.progress, label, self.gde3.generations);
        let r = self.gde3.optimise(&problem, checkpoint, &mut observer);
        ctx.progress.finish();
        let r = r?;
        let span = ctx.evaluator.settings().span;
        let designs: Vec<Design> = r
            .front
            .iter()
            .map(|p| problem.space().design(&p.x))
            .collect();
        let margins = ctx.margins(&designs)?;
        let member = |(p, margins): (&FrontPoint, Margins)| FrontMember {
            t0: p.x[0],
            t1: p.x[1],
            mean: p.values[0],
            j: p.values[1],
            min_steering_radius: min_steering_radius_of(&problem.space().design(&p.x), span),
            margins,
        };
        let front: Vec<FrontMember> = r.front.iter().zip(margins).map(member).collect();
        if front.is_empty() {
            // The archive keeps feasible points only: no design met the bounds.
            let least = r
                .least_violating
                .as_ref()
                .map(|x| problem.space().design(x));
            let closest = least.as_ref().unwrap_or(&self.base);
            if let Some(c) = constraint.filter(|c| c.violation(closest) > 0.0) {
                return Err(infeasible(&c, closest));
            }
            if let Some(c) = &hump_constraint {
                return Err(OptimError::InfeasibleHumpMargin {
                    bound: c.bound,
                    closest: c.hump_margin(closest)?.unwrap_or(f64::INFINITY),
                });
            }
        }
        let active = r
            .front
            .iter()
            .filter(|p| constraint.is_some_and(|c| c.active(&problem.space().design(&p.x), ACTIVE)))
            .count();
        let costs: Vec<[f64; 2]> = front.iter().map(|m| [-m.mean, m.j]).collect();
        let reference = self.reference;
        Ok(FrontReport {
            layup: self.base.layup.clone(),
            hypervolume: hypervolume_2d(&costs, [-reference[0], reference[1]]),
            reference,
            front,
            evaluations: r.evaluations,
            analyses: r.evaluations * (1 + self.sampling.samples),
            population: self.gde3.population,
            generations: r.generations,
            samples: self.sampling.samples,
            sampler: self.sampling.sampler.clone(),
            seed: self.gde3.seed,
            min_radius: constraint.map(|c| c.radius),
            min_radius_active_members: active,
            min_hump_margin: hump_constraint.map(|c| c.bound),
            aero_model: super::aero_of(ctx),
        })
    }
}

/// A Pareto front of (mean instability speed, J).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrontReport {
    /// Half stack (degrees).
    pub layup: Vec<f64>,
    /// The front, sorted by mean speed.
    pub front: Vec<FrontMember>,
    /// Hypervolume of the front with respect to `reference`.
    pub hypervolume: f64,
    /// Reference point (mean m/s, J).
    pub reference: [f64; 2],
    /// Designs evaluated.
    pub evaluations: usize,
    /// Plate analyses run.
    pub analyses: usize,
    /// Population.
    pub population: usize,
    /// Generations.
    pub generations: usize,
    /// Samples per design.
    pub samples: usize,
    /// Sampler.
    pub sampler: String,
    /// Seed.
    pub seed: u64,
    /// The steering-radius constraint (m), null when none was given.
    pub min_radius: Option<f64>,
    /// Front members on the constraint (radius within 1 % of the bound).
    pub min_radius_active_members: usize,
    /// The hump-margin constraint (damping ratio), absent when none was given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_hump_margin: Option<f64>,
    /// The aerodynamic model, when not the quasi-steady default (`unsteady`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aero_model: Option<towsteer_core::Aerodynamics>,
}

impl FrontReport {
    /// The robust pick: the highest mean with J at most `j_cap`, else the least J; None when
    /// the front is empty.
    pub fn pick(&self, j_cap: f64) -> Option<FrontMember> {
        self.front
            .iter()
            .filter(|m| m.j <= j_cap)
            .max_by(|a, b| a.mean.total_cmp(&b.mean))
            .or_else(|| self.front.iter().min_by(|a, b| a.j.total_cmp(&b.j)))
            .cloned()
    }
}

/// One member of a front.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrontMember {
    /// Root tow angle (degrees).
    pub t0: f64,
    /// Tip tow angle (degrees).
    pub t1: f64,
    /// Mean instability speed (m/s).
    pub mean: f64,
    /// Variation J.
    pub j: f64,
    /// Smallest radius of curvature of any fibre (m), null when straight.
    pub min_steering_radius: Option<f64>,
    /// The member's nominal flutter margins (`speeds_at_damping`, `hump_margin`,
    /// `hump_margin_warning`).
    #[serde(flatten)]
    pub margins: Margins,
}
