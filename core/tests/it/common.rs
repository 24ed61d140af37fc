//! Shared helpers of the integration tests.
#![allow(dead_code)]

use towsteer_core::{Design, PlateModel, Settings, StabilityResult};

/// Relative difference |a - b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The default-setting model.
pub fn default_model() -> PlateModel {
    PlateModel::new(Settings::default()).expect("default settings are valid")
}

/// Analyses a [a/b/c]s design.
pub fn analyse(model: &PlateModel, layup: &[f64], t0: f64, t1: f64) -> StabilityResult {
    model
        .analyse(&Design::new(layup.to_vec(), t0, t1))
        .expect("analysis succeeds")
}
