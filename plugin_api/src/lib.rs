//! # towsteer-plugin-api
//!
//! The seam through which robustness objectives and sampling schemes reach the towsteer
//! optimiser. A strategy is either built in (linked statically) or loaded from a shared library;
//! the optimiser only sees the traits [`Sampler`] and [`Objective`].
//!
//! - [`abi`]: the C ABI (`#[repr(C)]` tables of `extern "C"` functions) that plugin libraries
//!   export; its C header is `include/towsteer_plugin.h`.
//! - [`export`] and [`export_plugin!`]: how a Rust `cdylib` exports strategies.
//! - [`builtin`]: the built-in samplers and objectives, which the registry links statically
//!   and the plugin library `towsteer-builtin-strategies` exports through the ABI.
//! - `Registry` (feature `host`, on by default): the built-in strategies and those loaded from
//!   libraries, looked up by name. Each library runs in a child process of its own by default
//!   (`Isolation`, `PluginHost`, the binary `towsteer-plugin-host`), so that a plugin that
//!   crashes or hangs is an error naming it (`PluginError::Process`), not the host's end.
//!
//! ```
//! # #[cfg(feature = "host")] {
//! use towsteer_plugin_api::{Objective, Registry, Sampler, StabilitySample};
//!
//! let reg = Registry::with_builtins();
//! let lhs = reg.sampler("lhs", &[("jitter", "true")]).unwrap();
//! let mut points = vec![0.0; 8 * 2];
//! lhs.sample(8, 2, 42, &mut points).unwrap();
//! let mean = reg.objective("mean-effective", &[]).unwrap();
//! let nominal = StabilitySample::new(Some(40.0), None, 150.0);
//! let samples = [StabilitySample::new(Some(38.0), None, 150.0), StabilitySample::new(Some(42.0), None, 150.0)];
//! let mut value = [0.0];
//! mean.evaluate(&nominal, &samples, &mut value).unwrap();
//! assert_eq!(value[0], 40.0);
//! # }
//! ```
#![warn(missing_docs)]

use std::fmt;
use std::path::PathBuf;

pub mod abi;
pub mod codec;
pub mod export;
#[cfg(feature = "host")]
mod host;
#[cfg(feature = "host")]
mod process;

pub mod builtin;

#[cfg(feature = "host")]
pub use host::{
    is_plugin_file_name, Isolation, PluginObjective, PluginSampler, Registry, PLUGIN_FILE_PREFIX,
    PLUGIN_PATH_VAR,
};
#[cfg(feature = "host")]
pub use process::{
    serve_plugin_host, PluginHost, DEFAULT_PLUGIN_TIMEOUT, PLUGIN_HOST_PROGRAM, PLUGIN_HOST_VAR,
    PLUGIN_TIMEOUT_VAR,
};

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
    /// The child process of an out-of-process plugin library died, stalled past the timeout
    /// (and was killed) or answered nonsense; the library's strategies cannot be called again.
    #[error("plugin '{strategy}' in {path} {failure}")]
    Process {
        /// The library file.
        path: String,
        /// The strategy whose call failed.
        strategy: String,
        /// What happened, e.g. "died (signal 11, SIGSEGV) while sampling".
        failure: String,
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

/// A key=value parameter of a strategy, as listed by the registry.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParameterInfo {
    /// The key.
    pub name: String,
    /// The default value; `None` when the parameter is required.
    pub default: Option<String>,
    /// What it means, its unit and its accepted values.
    pub description: String,
}

/// Where a strategy comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// Linked into towsteer.
    Builtin,
    /// Loaded from this shared library.
    Library(PathBuf),
    /// Made and registered by the program holding the registry (for example a Python object
    /// registered by the Python package).
    Host,
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Builtin => f.write_str("built-in"),
            Self::Library(p) => write!(f, "{}", p.display()),
            Self::Host => f.write_str("registered by the host program"),
        }
    }
}

/// A registered strategy.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StrategyInfo {
    /// Sampler or objective.
    pub kind: StrategyKind,
    /// The name it is selected by.
    pub name: String,
    /// One sentence saying what it computes.
    pub description: String,
    /// The key=value parameters it accepts.
    pub parameters: Vec<ParameterInfo>,
    /// Built in, or the library it was loaded from.
    pub origin: Origin,
}

/// Resolves the parameters a user gave against those a strategy declares: every declared
/// parameter once, in declaration order, the given value or else the default. Rejects unknown
/// keys, keys given twice and missing required parameters, naming them.
pub fn resolve_parameters(
    strategy: &str,
    declared: &[ParameterInfo],
    given: &[(&str, &str)],
) -> Result<Vec<(String, String)>, PluginError> {
    let fail = |message: String| PluginError::Strategy {
        strategy: strategy.to_string(),
        message,
    };
    let known = || {
        if declared.is_empty() {
            "it takes no parameters".to_string()
        } else {
            let names: Vec<&str> = declared.iter().map(|p| p.name.as_str()).collect();
            format!("expected one of: {}", names.join(", "))
        }
    };
    for (i, (key, _)) in given.iter().enumerate() {
        if !declared.iter().any(|p| p.name == *key) {
            return Err(fail(format!("unknown parameter '{key}' ({})", known())));
        }
        if given[..i].iter().any(|(k, _)| k == key) {
            return Err(fail(format!("parameter '{key}' is given twice")));
        }
    }
    declared
        .iter()
        .map(|p| {
            let value = given
                .iter()
                .find(|(k, _)| *k == p.name)
                .map(|(_, v)| v.to_string())
                .or_else(|| p.default.clone())
                .ok_or_else(|| {
                    fail(format!(
                        "parameter '{}' is required ({})",
                        p.name, p.description
                    ))
                })?;
            Ok((p.name.clone(), value))
        })
        .collect()
}
