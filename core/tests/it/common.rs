//! Shared helpers of the integration tests.
#![allow(dead_code)]

use towsteer_core::{Aerodynamics, Design, PlateModel, Settings, StabilityResult};

/// Relative difference |a - b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The default-setting model.
pub fn default_model() -> PlateModel {
    PlateModel::new(Settings::default()).expect("default settings are valid")
}

/// `s` without the bounds that involve the design (`Settings::design_bounds` off): for draws and
/// regression cases outside them (docs/model.md section 11).
pub fn unbounded(s: Settings) -> Settings {
    Settings {
        design_bounds: false,
        ..s
    }
}

/// The model of `model`'s settings under the unsteady aerodynamics.
pub fn unsteady(model: &PlateModel) -> PlateModel {
    PlateModel::new(Settings {
        aero: Aerodynamics::Unsteady,
        ..model.settings().clone()
    })
    .expect("valid settings")
}

/// Analyses a [a/b/c]s design.
pub fn analyse(model: &PlateModel, layup: &[f64], t0: f64, t1: f64) -> StabilityResult {
    model
        .analyse(&Design::new(layup.to_vec(), t0, t1))
        .expect("analysis succeeds")
}

/// `f` of every item, on two threads at most (the CI machine has two cores), in item order.
pub fn on_two_threads<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(2));
    let chunk = items.len().div_ceil(threads).max(1);
    let f = &f;
    std::thread::scope(|scope| {
        let handles: Vec<_> = items
            .chunks(chunk)
            .map(|part| scope.spawn(move || part.iter().map(f).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("oracle thread"))
            .collect()
    })
}
