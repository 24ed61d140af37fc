//! Plugins out of process: one child process per plugin library, which loads the library with
//! the in-process code of [`crate::Registry`] (so that every check of a plugin's tables and
//! outputs lives in one place) and answers the registry's requests over its stdin and stdout.
//!
//! A plugin that crashes or loops then takes down or holds only its child: a call that finds the
//! child dead returns [`PluginError::Process`] naming the library, the strategy and the cause
//! (`died (signal 11, SIGSEGV) while sampling`), and a call that takes longer than the timeout
//! ([`DEFAULT_PLUGIN_TIMEOUT`], or [`PLUGIN_TIMEOUT_VAR`], or [`PluginHost::with_timeout`]) kills
//! the child and returns the same kind of error. A library whose child died stays unusable.
//!
//! # Protocol
//! Frames in both directions: a `u32` little-endian payload length, then the payload, which is a
//! one-byte tag and little-endian fields (`u64` integers, `f64` as their bits, so that numbers
//! cross bit for bit, NaN included; strings as a `u32` length and UTF-8 bytes). One request, one
//! answer, in order; a batch call is one round trip whatever its length.
//!
//! - The child is started as `PROGRAM [ARGS...] LIBRARY` and first sends `HELLO` (magic,
//!   protocol version, the strategies with their parameters) or `ERROR` (the library was refused:
//!   the same message as in process) and exits.
//! - `CREATE id kind name (key value)*` → `CREATED (value-name sense)*` or `ERROR`.
//! - `SAMPLE id n dims seed` → `NUMBERS n*dims f64` or `ERROR`.
//! - `EVALUATE id nominal n (sample)*` (a sample is its four `f64`) → `NUMBERS` or `ERROR`.
//! - `DESTROY id`, no answer. End of stdin: the child exits.
//!
//! The parts: [`protocol`] (frames and their fields), [`connection`] (the host side: the child
//! process, its timeout and its end), [`remote`] (the strategies that call into a child) and
//! [`child`] (the child side: the main loop of the plugin host and its watchdog).

mod child;
mod connection;
mod protocol;
mod remote;

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::PluginError;

pub use child::serve_plugin_host;
pub(crate) use connection::Connection;
pub(crate) use remote::{RemoteObjective, RemoteSampler};

/// How long one call of an out-of-process plugin may take before its process is killed: 60 s.
///
/// The built-in strategies answer a call (100 points, or an objective over 100 samples) in
/// microseconds, and a study makes one sampler call and one objective call per design, so a call
/// that takes a minute is a plugin that hangs, not one that computes; yet a minute leaves room
/// for a plugin that does real work per call (fitting a surrogate, say) on a loaded machine.
/// Loading a library (its initialisers and entry) has the same limit.
pub const DEFAULT_PLUGIN_TIMEOUT: Duration = Duration::from_secs(60);

/// The environment variable that sets the timeout of a plugin call, in seconds (a number > 0).
pub const PLUGIN_TIMEOUT_VAR: &str = "TOWSTEER_PLUGIN_TIMEOUT";

/// The environment variable naming the plugin host program (default: `towsteer-plugin-host`
/// next to the current executable).
pub const PLUGIN_HOST_VAR: &str = "TOWSTEER_PLUGIN_HOST";

/// The file name of the plugin host program of this crate (`src/bin/towsteer-plugin-host.rs`).
pub const PLUGIN_HOST_PROGRAM: &str = "towsteer-plugin-host";

/// The program that runs one plugin library in a child process, and how long a call may take.
///
/// ```
/// use std::time::Duration;
/// use towsteer_plugin_api::{Isolation, PluginHost, Registry};
///
/// // The towsteer CLI runs itself: `towsteer plugin-host LIBRARY`.
/// let host = PluginHost::new("/usr/bin/towsteer")
///     .arg("plugin-host")
///     .with_timeout(Duration::from_secs(5));
/// let reg = Registry::with_builtins().with_isolation(Isolation::OutOfProcess(host));
/// assert!(matches!(reg.isolation(), Isolation::OutOfProcess(_)));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PluginHost {
    program: PathBuf,
    args: Vec<OsString>,
    timeout: Option<Duration>,
}

impl PluginHost {
    /// A host program, started as `program [args...] LIBRARY`; the timeout is that of
    /// `TOWSTEER_PLUGIN_TIMEOUT` when set, else [`DEFAULT_PLUGIN_TIMEOUT`].
    pub fn new(program: impl Into<PathBuf>) -> Self {
        Self {
            program: program.into(),
            args: Vec::new(),
            timeout: None,
        }
    }

    /// The default host: the program named by `TOWSTEER_PLUGIN_HOST`, else `towsteer-plugin-host`
    /// next to the current executable (or in the parent of cargo's `deps/`, where test binaries
    /// live).
    pub fn locate() -> Self {
        if let Some(p) = std::env::var_os(PLUGIN_HOST_VAR).filter(|p| !p.is_empty()) {
            return Self::new(p);
        }
        let name = format!("{PLUGIN_HOST_PROGRAM}{}", std::env::consts::EXE_SUFFIX);
        let dir = std::env::current_exe()
            .ok()
            .and_then(|e| e.parent().map(Path::to_path_buf))
            .unwrap_or_default();
        let beside = dir.join(&name);
        if !beside.is_file() && dir.file_name().is_some_and(|d| d == "deps") {
            if let Some(up) = dir.parent() {
                return Self::new(up.join(&name));
            }
        }
        Self::new(beside)
    }

    /// One more argument before the library path.
    pub fn arg(mut self, arg: impl Into<OsString>) -> Self {
        self.args.push(arg.into());
        self
    }

    /// The timeout of one call (and of loading), overriding `TOWSTEER_PLUGIN_TIMEOUT`.
    pub fn with_timeout(mut self, timeout: Duration) -> Self {
        self.timeout = Some(timeout);
        self
    }

    /// The program.
    pub fn program(&self) -> &Path {
        &self.program
    }

    /// The timeout of one call: the one given, else `TOWSTEER_PLUGIN_TIMEOUT`, else the default.
    pub fn timeout(&self) -> Result<Duration, PluginError> {
        if let Some(t) = self.timeout {
            return Ok(t);
        }
        let Some(text) = std::env::var_os(PLUGIN_TIMEOUT_VAR) else {
            return Ok(DEFAULT_PLUGIN_TIMEOUT);
        };
        let text = text.to_string_lossy();
        text.trim()
            .parse::<f64>()
            .ok()
            .filter(|s| s.is_finite() && *s > 0.0 && *s < 1e9)
            .map(Duration::from_secs_f64)
            .ok_or_else(|| PluginError::Load {
                path: PLUGIN_TIMEOUT_VAR.to_string(),
                message: format!("expected a number of seconds > 0, got '{text}'"),
            })
    }
}

impl Default for PluginHost {
    fn default() -> Self {
        Self::locate()
    }
}
