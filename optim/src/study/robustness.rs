//! The robustness of one design under tow-angle perturbations (paper Eqs. 22-24).

use serde::{Deserialize, Serialize};
use towsteer_core::structure::laminate::min_steering_radius_of;
use towsteer_core::Design;
use towsteer_plugin_api::StabilitySample;

use super::{Context, Margins, Sampling};
use crate::error::OptimError;
use crate::robust::RobustSummary;
use crate::space::perturb;

/// N perturbed analyses of one design: the mean (objective `mean-effective`) and J (objective
/// `variation`) through the strategy seam, min, max and std directly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustnessStudy {
    /// The design.
    pub design: Design,
    /// Its neighbourhood (at least one sample).
    pub sampling: Sampling,
    /// A steering-radius bound (m): the report then says whether the nominal design and how
    /// many of the samples meet it.
    pub min_radius: Option<f64>,
}

impl RobustnessStudy {
    /// The robustness of `design` under `sampling`, with no radius bound.
    pub fn new(design: Design, sampling: Sampling) -> Self {
        Self {
            design,
            sampling,
            min_radius: None,
        }
    }

    /// Runs the study.
    pub fn run(&self, ctx: &Context<'_>) -> Result<RobustReport, OptimError> {
        let constraint = ctx.min_radius(self.min_radius)?;
        let perturbations = self.sampling.perturbations(ctx)?;
        let mean = ctx.objective("mean-effective")?;
        let variation = ctx.objective("variation")?;
        let design = &self.design;
        let designs: Vec<Design> = perturbations
            .iter()
            .map(|p| perturb(design, p[0], p[1]))
            .collect();
        let nominal = ctx.stability(design)?;
        let samples: Vec<StabilitySample> = ctx
            .evaluator
            .evaluate(&designs)
            .into_iter()
            .collect::<Result<_, _>>()?;
        let value = |o: &dyn towsteer_plugin_api::Objective| -> Result<f64, OptimError> {
            let mut v = vec![f64::NAN; o.values().len()];
            o.evaluate(&nominal, &samples, &mut v)?;
            Ok(v[0])
        };
        let s = RobustSummary::new(&nominal, &samples);
        let margins = ctx.margins(std::slice::from_ref(design))?.remove(0);
        Ok(RobustReport {
            t0: design.t0,
            t1: design.t1,
            nominal: s.nominal,
            min_steering_radius: min_steering_radius_of(design, ctx.evaluator.settings().span),
            min_radius: constraint.map(|c| {
                let sample_meets: Vec<bool> =
                    designs.iter().map(|d| c.violation(d) == 0.0).collect();
                RadiusCheck {
                    radius: c.radius,
                    nominal_meets: c.violation(design) == 0.0,
                    samples_meeting: sample_meets.iter().filter(|&&m| m).count(),
                    sample_meets,
                }
            }),
            mean: value(mean.as_ref())?,
            min: s.min,
            max: s.max,
            std: s.std,
            j: value(variation.as_ref())?,
            samples: s.samples,
            sampler: self.sampling.sampler.clone(),
            amplitude: self.sampling.amplitude,
            seed: self.sampling.seed,
            censored: s.censored,
            sample_speeds: samples.iter().map(|s| s.instability_speed).collect(),
            aero_model: super::aero_of(ctx),
            margins,
        })
    }
}

/// The robustness of one design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustReport {
    /// Root tow angle (degrees).
    pub t0: f64,
    /// Tip tow angle (degrees).
    pub t1: f64,
    /// Nominal instability speed (m/s).
    pub nominal: f64,
    /// Smallest radius of curvature of any fibre of the nominal design (m), null when straight.
    pub min_steering_radius: Option<f64>,
    /// With a radius bound: the bound (m), whether the nominal design meets it and how many of
    /// the perturbed samples do.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_radius: Option<RadiusCheck>,
    /// Mean instability speed over the samples, f_eff of Eq. 22 (m/s).
    pub mean: f64,
    /// Smallest (m/s).
    pub min: f64,
    /// Largest (m/s).
    pub max: f64,
    /// Standard deviation (m/s, N - 1 divisor).
    pub std: f64,
    /// Variation J of Eq. 24.
    pub j: f64,
    /// Samples N.
    pub samples: usize,
    /// Sampler strategy.
    pub sampler: String,
    /// Amplitude (degrees).
    pub amplitude: f64,
    /// Seed.
    pub seed: u64,
    /// Samples with no instability below v_max (speed censored at v_max).
    pub censored: usize,
    /// The instability speed of each sample, in sample order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sample_speeds: Vec<f64>,
    /// The aerodynamic model, when not the quasi-steady default (`unsteady`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aero_model: Option<towsteer_core::Aerodynamics>,
    /// The nominal design's flutter margins (`speeds_at_damping`, `hump_margin`,
    /// `hump_margin_warning`).
    #[serde(flatten)]
    pub margins: Margins,
}

/// Whether a design and its perturbed samples meet a steering-radius bound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RadiusCheck {
    /// The bound (m).
    pub radius: f64,
    /// Whether the nominal design meets it.
    pub nominal_meets: bool,
    /// How many perturbed samples meet it.
    pub samples_meeting: usize,
    /// Whether each perturbed sample meets it, in the order of `sample_speeds`.
    #[serde(default)]
    pub sample_meets: Vec<bool>,
}
