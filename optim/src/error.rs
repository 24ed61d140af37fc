//! Errors of the optimisation layer.

use thiserror::Error;

/// What can go wrong in an optimisation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OptimError {
    /// An option outside its admissible range (named, with the value and what was expected).
    #[error("{field} = {value} is not admissible: {expected}")]
    Option {
        /// The option.
        field: &'static str,
        /// The rejected value, formatted.
        value: String,
        /// What is admissible.
        expected: &'static str,
    },
    /// The model rejected a design or failed on it.
    #[error(transparent)]
    Model(#[from] towsteer_core::Error),
    /// A strategy (objective or sampler) failed.
    #[error(transparent)]
    Strategy(#[from] towsteer_plugin_api::PluginError),
    /// A study names a strategy that is not registered, or gives it bad parameters.
    #[error("{0}")]
    Lookup(towsteer_plugin_api::PluginError),
    /// No design in the search space meets the steering-radius bound.
    #[error(
        "no design within the bounds meets the minimum steering radius {radius} m: the closest \
         found has a steering radius of {} m (the constraint is infeasible here; widen the bounds \
         or lower the radius)",
        closest.map_or("infinite".into(), |r| format!("{r:.4}"))
    )]
    Infeasible {
        /// The bound (m).
        radius: f64,
        /// The steering radius of the closest design found (m), None when its fibres are
        /// straight.
        closest: Option<f64>,
    },
    /// No design found in the search space meets the hump-margin bound.
    #[error(
        "no design found within the bounds meets the minimum hump margin {bound}: the closest \
         found has a hump margin of {closest:.3e} (the constraint is infeasible here, or the \
         budget too small; widen the bounds, raise the budget or lower the bound)"
    )]
    InfeasibleHumpMargin {
        /// The bound (damping ratio).
        bound: f64,
        /// The hump margin of the closest design found.
        closest: f64,
    },
    /// Writing a file (a checkpoint or a result) failed or was refused.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// Reading or writing a checkpoint failed.
    #[error("checkpoint {path}: {message}")]
    Checkpoint {
        /// The checkpoint file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

impl OptimError {
    pub(crate) fn option(
        field: &'static str,
        value: impl ToString,
        expected: &'static str,
    ) -> Self {
        Self::Option {
            field,
            value: value.to_string(),
            expected,
        }
    }
}
