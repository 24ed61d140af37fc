//! The host side: a registry of strategies, built in or loaded from plugin libraries.
//!
//! The parts: [`registry`] (the [`Registry`] and its loading entry points), [`library`]
//! (loading a library in process and checking its tables), [`instance`] (the strategies such a
//! library makes, [`PluginSampler`] and [`PluginObjective`]) and [`checks`] (the checks of a
//! strategy's output, shared with the strategies that run out of process).

mod checks;
mod instance;
mod library;
mod registry;

use std::path::Path;

use crate::process::PluginHost;
use crate::PluginError;

pub(crate) use checks::{check_coordinates, check_sample_buffer, check_value_buffer, check_values};
pub use instance::{PluginObjective, PluginSampler};
pub use registry::Registry;

/// The most strategies one library may list: a `n_strategies` above it is an over-claim (the
/// host would read tables past the end of the library's array) and the library is refused.
pub const TSP_MAX_STRATEGIES: usize = 4096;

/// The most objective values one objective may declare (`value_count`).
pub const TSP_MAX_OBJECTIVE_VALUES: usize = 256;

/// The environment variable listing plugin directories, `:`-separated.
pub const PLUGIN_PATH_VAR: &str = "TOWSTEER_PLUGIN_PATH";

/// The start of the file name of a plugin library, after the platform's `lib` prefix (if any):
/// [`Registry::load_dir`] opens only `libtowsteer_plugin_*.so` and `towsteer_plugin_*.so`.
pub const PLUGIN_FILE_PREFIX: &str = "towsteer_plugin_";

/// Whether a file name declares a plugin library: `libtowsteer_plugin_NAME.so` or
/// `towsteer_plugin_NAME.so` (the platform's library suffix), with a non-empty NAME. A plugin
/// directory may hold other files and libraries; only these are opened.
///
/// ```
/// use towsteer_plugin_api::is_plugin_file_name;
/// assert!(is_plugin_file_name("libtowsteer_plugin_halton.so"));
/// assert!(!is_plugin_file_name("libhalton.so"));
/// ```
pub fn is_plugin_file_name(name: &str) -> bool {
    let suffix = std::env::consts::DLL_SUFFIX;
    let stem = name
        .strip_prefix(std::env::consts::DLL_PREFIX)
        .unwrap_or(name);
    stem.strip_prefix(PLUGIN_FILE_PREFIX)
        .and_then(|rest| rest.strip_suffix(suffix))
        .is_some_and(|middle| !middle.is_empty())
}

/// How a registry runs the plugin libraries it loads (built-in strategies always run in
/// process).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Isolation {
    /// Each library in a child process of its own, started with this host program (the
    /// default): a plugin that crashes or hangs costs an error naming it, not the host process.
    OutOfProcess(PluginHost),
    /// Each library loaded into this process: calls cost nothing extra, but a plugin that
    /// crashes takes the process with it and one that loops hangs it.
    InProcess,
}

impl Default for Isolation {
    /// Out of process, with [`PluginHost::locate`].
    fn default() -> Self {
        Self::OutOfProcess(PluginHost::locate())
    }
}

fn load_error(path: &Path, message: impl Into<String>) -> PluginError {
    PluginError::Load {
        path: path.display().to_string(),
        message: message.into(),
    }
}

fn strategy_error(name: &str, message: impl Into<String>) -> PluginError {
    PluginError::Strategy {
        strategy: name.to_string(),
        message: message.into(),
    }
}
