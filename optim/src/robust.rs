//! Robustness of a design under tow-angle perturbations (paper Eqs. 22-24, docs/model.md section 7).

use serde::{Deserialize, Serialize};
use towsteer_plugin_api::{Sampler, StabilitySample};

use crate::error::OptimError;

/// How a design's neighbourhood is sampled.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobustOptions {
    /// Perturbed samples N per design.
    pub samples: usize,
    /// Amplitude a (degrees): T0 and T1 each get an independent uniform perturbation in [-a, a].
    pub amplitude: f64,
    /// Seed of the sampler.
    pub seed: u64,
}

impl Default for RobustOptions {
    fn default() -> Self {
        Self {
            samples: 100,
            amplitude: 2.0,
            seed: 1,
        }
    }
}

impl RobustOptions {
    /// Checks the options.
    pub fn validate(&self) -> Result<(), OptimError> {
        if self.samples == 0 || self.samples > 1_000_000 {
            return Err(OptimError::option(
                "samples",
                self.samples,
                "a whole number in 1..=1000000",
            ));
        }
        if !(self.amplitude.is_finite() && self.amplitude > 0.0 && self.amplitude <= 90.0) {
            return Err(OptimError::option(
                "amplitude",
                self.amplitude,
                "a positive angle of at most 90 degrees",
            ));
        }
        Ok(())
    }
}

/// The N perturbations (d0, d1) in degrees: the sampler's points in [0, 1)^2 mapped to
/// [-a, a]^2. One set serves every design of a run (common random numbers), so that designs
/// are compared on the same neighbourhood.
pub fn perturbations(
    sampler: &dyn Sampler,
    options: &RobustOptions,
) -> Result<Vec<[f64; 2]>, OptimError> {
    options.validate()?;
    let n = options.samples;
    let mut u = vec![0.0; 2 * n];
    sampler.sample(n, 2, options.seed, &mut u)?;
    let a = options.amplitude;
    Ok(u.chunks_exact(2)
        .map(|p| [a * (2.0 * p[0] - 1.0), a * (2.0 * p[1] - 1.0)])
        .collect())
}

/// Statistics of the instability speed over a design's perturbed samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobustSummary {
    /// Instability speed of the nominal design (m/s).
    pub nominal: f64,
    /// Smallest over the samples.
    pub min: f64,
    /// Largest over the samples.
    pub max: f64,
    /// Standard deviation over the samples (with the N - 1 divisor).
    pub std: f64,
    /// Number of samples.
    pub samples: usize,
    /// How many samples (and the nominal) had no instability below the ceiling (speed censored
    /// at v_max).
    pub censored: usize,
}

impl RobustSummary {
    /// The statistics of `samples` around `nominal`.
    pub fn new(nominal: &StabilitySample, samples: &[StabilitySample]) -> Self {
        let v: Vec<f64> = samples.iter().map(|s| s.instability_speed).collect();
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = if v.len() > 1 {
            v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        Self {
            nominal: nominal.instability_speed,
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            std: var.sqrt(),
            samples: v.len(),
            censored: samples.iter().filter(|s| s.censored()).count()
                + usize::from(nominal.censored()),
        }
    }
}
