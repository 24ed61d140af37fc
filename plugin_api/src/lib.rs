//! # towsteer-plugin-api
//!
//! The seam through which robustness objectives and sampling schemes reach the towsteer
//! optimiser. A strategy is either built in (linked statically) or loaded from a shared library;
//! the optimiser only sees the traits [`Sampler`] and [`Objective`].
#![warn(missing_docs)]

use std::fmt;

/// The stability of one design, as strategies see it. `#[repr(C)]` so that the same record
/// crosses the plugin boundary unchanged.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilitySample {
    /// min(flutter, divergence) in m/s; equal to `v_max` when neither occurs below it (the
    /// speed is then censored at the analysis ceiling, see [`StabilitySample::censored`]).
    pub instability_speed: f64,
    /// Flutter speed in m/s, NaN when none below `v_max`.
    pub flutter_speed: f64,
    /// Divergence speed in m/s, NaN when none below `v_max`.
    pub divergence_speed: f64,
    /// The analysis ceiling in m/s.
    pub v_max: f64,
}

impl StabilitySample {
    /// A sample from optional flutter and divergence speeds below the ceiling `v_max`.
    pub fn new(flutter: Option<f64>, divergence: Option<f64>, v_max: f64) -> Self {
        let f = flutter.unwrap_or(f64::NAN);
        let d = divergence.unwrap_or(f64::NAN);
        let inst = match (flutter, divergence) {
            (Some(a), Some(b)) => a.min(b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => v_max,
        };
        Self {
            instability_speed: inst,
            flutter_speed: f,
            divergence_speed: d,
            v_max,
        }
    }

    /// True when no instability was found below the ceiling.
    pub fn censored(&self) -> bool {
        self.flutter_speed.is_nan() && self.divergence_speed.is_nan()
    }
}

/// Whether an objective value is to be maximised or minimised.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// Larger is better (a speed).
    Maximise = 0,
    /// Smaller is better (a variation).
    Minimise = 1,
}

/// An error reported by a strategy or by the plugin machinery.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PluginError {
    /// The strategy itself reported a failure (bad parameter, bad input, panic caught at the
    /// boundary...).
    #[error("strategy '{strategy}': {message}")]
    Strategy {
        /// Strategy name.
        strategy: String,
        /// What went wrong.
        message: String,
    },
    /// Loading a plugin library failed.
    #[error("plugin {path}: {message}")]
    Load {
        /// The library file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// No strategy of that kind and name is registered.
    #[error("no {kind} strategy named '{name}' (known: {known})")]
    Unknown {
        /// "sampler" or "objective".
        kind: &'static str,
        /// The requested name.
        name: String,
        /// The registered names, comma separated.
        known: String,
    },
}

/// A sampling scheme: N points in the unit cube [0, 1)^d, determined by the seed alone.
pub trait Sampler: Send + Sync {
    /// Fills `out` (row-major, `n` points of `dims` coordinates, `out.len() == n * dims`) with
    /// points in [0, 1)^dims. The same `(n, dims, seed)` gives the same points, bit for bit.
    fn sample(&self, n: usize, dims: usize, seed: u64, out: &mut [f64]) -> Result<(), PluginError>;
}

/// A robustness objective: maps the nominal stability of a design and that of its perturbed
/// samples to one or more objective values.
pub trait Objective: Send + Sync {
    /// One entry per value: its name and whether it is maximised or minimised.
    fn values(&self) -> Vec<(String, Sense)>;

    /// Writes `self.values().len()` values into `out`. `samples` may be empty for a
    /// deterministic evaluation.
    fn evaluate(
        &self,
        nominal: &StabilitySample,
        samples: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError>;
}

/// The kind of a strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StrategyKind {
    /// A [`Sampler`].
    Sampler,
    /// An [`Objective`].
    Objective,
}

impl fmt::Display for StrategyKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Sampler => "sampler",
            Self::Objective => "objective",
        })
    }
}
