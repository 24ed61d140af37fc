//! Batch evaluation of designs: the one seam between optimisers and the model.

use rayon::prelude::*;
use towsteer_core::{Design, Error, PlateModel, Settings};
use towsteer_plugin_api::StabilitySample;

/// "Evaluate these designs": the stability of each, in order. Optimisers only see this trait,
/// so a distributed back end is one more implementation. Implementations must return the same
/// results whatever their internal parallelism (each design's analysis is deterministic).
pub trait BatchEvaluator: Sync {
    /// The stability of each design, in input order.
    fn evaluate(&self, designs: &[Design]) -> Vec<Result<StabilitySample, Error>>;

    /// The settings of the model the designs are analysed with (the studies read the plate's
    /// span for the steering radius, the ceiling `v_max` and the aerodynamics from them).
    fn settings(&self) -> &Settings;
}

/// Evaluates designs with one [`PlateModel`] on the current rayon thread pool.
#[derive(Debug, Clone)]
pub struct RayonEvaluator {
    model: PlateModel,
}

impl RayonEvaluator {
    /// An evaluator of `model`'s designs.
    pub fn new(model: PlateModel) -> Self {
        Self { model }
    }

    /// The plate model.
    pub fn model(&self) -> &PlateModel {
        &self.model
    }
}

/// The stability of one design as the strategies see it.
pub fn stability_sample(model: &PlateModel, design: &Design) -> Result<StabilitySample, Error> {
    let r = model.analyse(design)?;
    Ok(StabilitySample::new(
        r.flutter.map(|f| f.speed),
        r.divergence_speed,
        r.v_max,
    ))
}

impl BatchEvaluator for RayonEvaluator {
    fn evaluate(&self, designs: &[Design]) -> Vec<Result<StabilitySample, Error>> {
        designs
            .par_iter()
            .with_min_len(1)
            .map(|d| stability_sample(&self.model, d))
            .collect()
    }

    fn settings(&self) -> &Settings {
        self.model.settings()
    }
}
