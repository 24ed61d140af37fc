//! The [`Registry`]: the strategies registered by name (built in, loaded in process or running
//! in a plugin host process), how they are made, and the loading of libraries, directories and
//! `TOWSTEER_PLUGIN_PATH`.

use std::path::{Path, PathBuf};
use std::sync::{Arc, RwLock};

use super::instance::{Instance, PluginObjective, PluginSampler};
use super::library::{open_in_process, LibraryStrategy};
use super::{is_plugin_file_name, load_error, strategy_error, Isolation, PLUGIN_PATH_VAR};
use crate::export::{Factory, Params, StrategyDef};
use crate::process::{Connection, RemoteObjective, RemoteSampler};
use crate::{
    resolve_parameters, Objective, Origin, PluginError, Sampler, StrategyInfo, StrategyKind,
};

#[derive(Clone)]
pub(super) enum Source {
    Builtin(&'static StrategyDef),
    Library(LibraryStrategy),
    Process(Arc<Connection>),
    /// A strategy the host program made itself ([`Registry::register_sampler`],
    /// [`Registry::register_objective`]).
    HostSampler(Arc<dyn Sampler>),
    HostObjective(Arc<dyn Objective>),
}

#[derive(Clone)]
pub(super) struct Entry {
    pub(super) info: StrategyInfo,
    pub(super) source: Source,
}

/// The strategies the optimiser can select by name: the built-ins and those of the plugin
/// libraries loaded into it. Loading takes `&self` (the registry locks internally), so a
/// registry can be shared between threads.
///
/// Libraries are loaded only from the paths given to [`Registry::load_library`],
/// [`Registry::load_dir`] and [`Registry::load_plugin_path`] (which [`Registry::load_env`] reads
/// from `TOWSTEER_PLUGIN_PATH`), never implicitly from the working directory. A library stays
/// loaded as long as the registry or any strategy made from it is alive.
///
/// By default each library runs in a child process of its own ([`Isolation::OutOfProcess`]);
/// [`Registry::with_isolation`] chooses another host program or loading in process.
pub struct Registry {
    entries: RwLock<Vec<Entry>>,
    isolation: Isolation,
}

impl std::fmt::Debug for Registry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.strategies()).finish()
    }
}

impl Default for Registry {
    fn default() -> Self {
        Self::new()
    }
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self {
            entries: RwLock::new(Vec::new()),
            isolation: Isolation::default(),
        }
    }

    /// A registry holding the built-in strategies (samplers `monte-carlo`, `lhs`, `sobol`;
    /// objectives `instability-speed`, `mean-effective`, `variation`, `reliability`,
    /// `mean-and-variation`).
    pub fn with_builtins() -> Self {
        let entries = crate::builtin::STRATEGIES
            .iter()
            .map(|def| Entry {
                info: StrategyInfo {
                    kind: def.kind(),
                    name: def.name.to_string(),
                    description: def.description.to_string(),
                    parameters: def.parameters.iter().map(|p| p.info()).collect(),
                    origin: Origin::Builtin,
                },
                source: Source::Builtin(def),
            })
            .collect();
        Self {
            entries: RwLock::new(entries),
            isolation: Isolation::default(),
        }
    }

    /// The same registry, loading the libraries that come after as `isolation` says.
    pub fn with_isolation(mut self, isolation: Isolation) -> Self {
        self.isolation = isolation;
        self
    }

    /// How libraries are loaded.
    pub fn isolation(&self) -> &Isolation {
        &self.isolation
    }

    /// The child processes running the libraries loaded out of process, with their library:
    /// one per library, in loading order (a process that died is still listed).
    pub fn plugin_processes(&self) -> Vec<(PathBuf, u32)> {
        let mut out: Vec<(PathBuf, u32)> = Vec::new();
        for e in self.read().iter() {
            if let Source::Process(c) = &e.source {
                if !out.iter().any(|(_, pid)| *pid == c.pid()) {
                    out.push((c.path().to_path_buf(), c.pid()));
                }
            }
        }
        out
    }

    fn read(&self) -> std::sync::RwLockReadGuard<'_, Vec<Entry>> {
        self.entries.read().unwrap_or_else(|e| e.into_inner())
    }

    /// Every registered strategy, in registration order.
    pub fn strategies(&self) -> Vec<StrategyInfo> {
        self.read().iter().map(|e| e.info.clone()).collect()
    }

    fn find(&self, kind: StrategyKind, name: &str) -> Result<Entry, PluginError> {
        let entries = self.read();
        if let Some(e) = entries
            .iter()
            .find(|e| e.info.kind == kind && e.info.name == name)
        {
            return Ok(e.clone());
        }
        let known: Vec<&str> = entries
            .iter()
            .filter(|e| e.info.kind == kind)
            .map(|e| e.info.name.as_str())
            .collect();
        Err(PluginError::Unknown {
            kind: match kind {
                StrategyKind::Sampler => "sampler",
                StrategyKind::Objective => "objective",
            },
            name: name.to_string(),
            known: known.join(", "),
        })
    }

    /// A sampler by name, with key=value parameters (defaults for those not given).
    pub fn sampler(
        &self,
        name: &str,
        params: &[(&str, &str)],
    ) -> Result<Arc<dyn Sampler>, PluginError> {
        let entry = self.find(StrategyKind::Sampler, name)?;
        let resolved = resolve_parameters(name, &entry.info.parameters, params)?;
        match entry.source {
            Source::Builtin(def) => match def.factory {
                Factory::Sampler(f) => f(&Params::new(name, resolved))
                    .map(Arc::from)
                    .map_err(|m| strategy_error(name, m)),
                Factory::Objective(_) => Err(strategy_error(name, "is not a sampler")),
            },
            Source::Library(lib) => {
                let instance = Instance::create(lib, name, &resolved)?;
                Ok(Arc::new(PluginSampler { instance }))
            }
            Source::Process(conn) => Ok(Arc::new(RemoteSampler::create(conn, name, &resolved)?)),
            Source::HostSampler(s) => Ok(s),
            Source::HostObjective(_) => Err(strategy_error(name, "is not a sampler")),
        }
    }

    /// An objective by name, with key=value parameters (defaults for those not given).
    pub fn objective(
        &self,
        name: &str,
        params: &[(&str, &str)],
    ) -> Result<Arc<dyn Objective>, PluginError> {
        let entry = self.find(StrategyKind::Objective, name)?;
        let resolved = resolve_parameters(name, &entry.info.parameters, params)?;
        match entry.source {
            Source::Builtin(def) => match def.factory {
                Factory::Objective(f) => f(&Params::new(name, resolved))
                    .map(Arc::from)
                    .map_err(|m| strategy_error(name, m)),
                Factory::Sampler(_) => Err(strategy_error(name, "is not an objective")),
            },
            Source::Library(lib) => {
                let instance = Instance::create(lib, name, &resolved)?;
                Ok(Arc::new(PluginObjective::new(instance)?))
            }
            Source::Process(conn) => Ok(Arc::new(RemoteObjective::create(conn, name, &resolved)?)),
            Source::HostObjective(o) => Ok(o),
            Source::HostSampler(_) => Err(strategy_error(name, "is not an objective")),
        }
    }

    /// Registers a sampler made by the program that holds the registry (a language binding's
    /// object, say), under `name`, without parameters; it runs in process. Refused when a
    /// sampler of that name is registered already.
    pub fn register_sampler(
        &self,
        name: &str,
        description: &str,
        sampler: Arc<dyn Sampler>,
    ) -> Result<(), PluginError> {
        self.register_host(
            StrategyKind::Sampler,
            name,
            description,
            Source::HostSampler(sampler),
        )
    }

    /// Registers an objective made by the program that holds the registry, as
    /// [`Registry::register_sampler`] does a sampler.
    pub fn register_objective(
        &self,
        name: &str,
        description: &str,
        objective: Arc<dyn Objective>,
    ) -> Result<(), PluginError> {
        self.register_host(
            StrategyKind::Objective,
            name,
            description,
            Source::HostObjective(objective),
        )
    }

    fn register_host(
        &self,
        kind: StrategyKind,
        name: &str,
        description: &str,
        source: Source,
    ) -> Result<(), PluginError> {
        let mut entries = self.entries.write().unwrap_or_else(|e| e.into_inner());
        if let Some(o) = entries
            .iter()
            .find(|o| o.info.kind == kind && o.info.name == name)
        {
            return Err(strategy_error(
                name,
                format!(
                    "a {kind} of this name is already registered ({})",
                    o.info.origin
                ),
            ));
        }
        entries.push(Entry {
            info: StrategyInfo {
                kind,
                name: name.to_string(),
                description: description.to_string(),
                parameters: Vec::new(),
                origin: Origin::Host,
            },
            source,
        });
        Ok(())
    }

    /// Loads the plugin library at `path` and registers its strategies. All or nothing: a
    /// library whose tables are wrong (ABI version, table size, missing functions) or whose
    /// strategy names are already registered is refused with the reason, and nothing of it is
    /// registered. Returns the names of the strategies it added.
    ///
    /// The file is loaded whatever its name (the naming rule is that of [`Registry::load_dir`]),
    /// in a child process or in this one as [`Registry::isolation`] says.
    pub fn load_library(&self, path: impl AsRef<Path>) -> Result<Vec<String>, PluginError> {
        let given = path.as_ref();
        // An absolute path, so that dlopen never searches the library path for a bare name.
        let path = given
            .canonicalize()
            .map_err(|e| load_error(given, format!("cannot open: {e}")))?;
        let new = match &self.isolation {
            Isolation::InProcess => open_in_process(&path)?,
            Isolation::OutOfProcess(host) => {
                let (conn, strategies) = Connection::open(host, &path)?;
                strategies
                    .into_iter()
                    .map(|info| Entry {
                        info,
                        source: Source::Process(conn.clone()),
                    })
                    .collect()
            }
        };
        self.register(&path, new)
    }

    /// Adds the strategies of one library, unless a name is taken.
    fn register(&self, path: &Path, new: Vec<Entry>) -> Result<Vec<String>, PluginError> {
        let mut entries = self.entries.write().unwrap_or_else(|e| e.into_inner());
        for (i, e) in new.iter().enumerate() {
            let clash = entries
                .iter()
                .chain(&new[..i])
                .find(|o| o.info.kind == e.info.kind && o.info.name == e.info.name);
            if let Some(o) = clash {
                return Err(load_error(
                    path,
                    format!(
                        "{} '{}' is already registered ({})",
                        e.info.kind, e.info.name, o.info.origin
                    ),
                ));
            }
        }
        let names = new.iter().map(|e| e.info.name.clone()).collect();
        entries.extend(new);
        Ok(names)
    }

    /// Loads every plugin library directly inside `dir`, in file-name order: the files named
    /// `libtowsteer_plugin_*.so` or `towsteer_plugin_*.so` ([`is_plugin_file_name`]); other files,
    /// libraries included, are not opened. Stops at the first library that fails to load, with
    /// its error; those loaded before it stay registered. Returns the libraries loaded.
    pub fn load_dir(&self, dir: impl AsRef<Path>) -> Result<Vec<PathBuf>, PluginError> {
        let dir = dir.as_ref();
        let read = std::fs::read_dir(dir)
            .map_err(|e| load_error(dir, format!("cannot read plugin directory: {e}")))?;
        let mut files: Vec<PathBuf> = read
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.is_file()
                    && p.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(is_plugin_file_name)
            })
            .collect();
        files.sort();
        for f in &files {
            self.load_library(f)?;
        }
        Ok(files)
    }

    /// Loads the plugin directories of a `:`-separated list such as `TOWSTEER_PLUGIN_PATH`.
    /// Empty entries are skipped (they do not mean the working directory); relative entries
    /// are refused.
    pub fn load_plugin_path(&self, list: &str) -> Result<Vec<PathBuf>, PluginError> {
        let mut loaded = Vec::new();
        for dir in list.split(':').filter(|d| !d.is_empty()) {
            let p = Path::new(dir);
            if !p.is_absolute() {
                return Err(load_error(
                    p,
                    format!("{PLUGIN_PATH_VAR} entries must be absolute directories, got '{dir}'"),
                ));
            }
            loaded.extend(self.load_dir(p)?);
        }
        Ok(loaded)
    }

    /// Loads the directories listed in the environment variable `TOWSTEER_PLUGIN_PATH`, if set.
    pub fn load_env(&self) -> Result<Vec<PathBuf>, PluginError> {
        match std::env::var(PLUGIN_PATH_VAR) {
            Ok(list) => self.load_plugin_path(&list),
            Err(std::env::VarError::NotPresent) => Ok(Vec::new()),
            Err(std::env::VarError::NotUnicode(v)) => Err(load_error(
                Path::new(&v),
                format!("{PLUGIN_PATH_VAR} is not valid UTF-8"),
            )),
        }
    }
}
