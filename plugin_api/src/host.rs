//! The host side: a registry of strategies, built in or loaded from plugin libraries.

use std::ffi::{c_char, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::{Arc, RwLock};

use crate::abi::{
    size_of_u32, TspEntryFn, TspKeyValue, TspLibrary, TspStrategy, TSP_ABI_VERSION,
    TSP_ENTRY_SYMBOL, TSP_ERROR_BUFFER_SIZE, TSP_KIND_OBJECTIVE, TSP_KIND_SAMPLER, TSP_MAXIMISE,
    TSP_MINIMISE, TSP_OK,
};
use crate::export::{Factory, Params, StrategyDef};
use crate::process::{Connection, PluginHost, RemoteObjective, RemoteSampler};
use crate::{
    resolve_parameters, Objective, Origin, ParameterInfo, PluginError, Sampler, Sense,
    StabilitySample, StrategyInfo, StrategyKind,
};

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

/// A loaded library; unloaded when the last strategy made from it is dropped.
struct LoadedLibrary {
    _library: libloading::Library,
}

/// A strategy table of a loaded library, with the library kept alive.
#[derive(Clone)]
struct LibraryStrategy {
    /// Keeps the library loaded while the table (and any instance made from it) is alive.
    _library: Arc<LoadedLibrary>,
    table: TspStrategy,
}

// SAFETY: the table's pointers point into the library, which `library` keeps loaded; the ABI
// requires the table functions to be callable from any thread.
unsafe impl Send for LibraryStrategy {}
// SAFETY: as for Send.
unsafe impl Sync for LibraryStrategy {}

#[derive(Clone)]
enum Source {
    Builtin(&'static StrategyDef),
    Library(LibraryStrategy),
    Process(Arc<Connection>),
}

#[derive(Clone)]
struct Entry {
    info: StrategyInfo,
    source: Source,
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

/// A string from a plugin table; `None` when NULL or not UTF-8.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
unsafe fn table_string(p: *const c_char) -> Option<String> {
    if p.is_null() {
        return None;
    }
    // SAFETY: per the contract above.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .ok()
        .map(str::to_string)
}

/// The message a table function left in `buf`.
fn buffer_message(buf: &[u8], status: i32) -> String {
    let text = CStr::from_bytes_until_nul(buf)
        .map(|c| c.to_string_lossy().into_owned())
        .unwrap_or_else(|_| String::from_utf8_lossy(buf).into_owned());
    if text.trim().is_empty() {
        format!("failed with status {status} and no message")
    } else {
        text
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
        }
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
            Isolation::InProcess => Self::open_in_process(&path)?,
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

    /// dlopen, entry, tables.
    fn open_in_process(path: &Path) -> Result<Vec<Entry>, PluginError> {
        // SAFETY: loading a library runs its initialisers; loading a plugin means trusting it.
        let library = unsafe { libloading::Library::new(path) }
            .map_err(|e| load_error(path, format!("not a loadable shared library: {e}")))?;
        // SAFETY: the symbol has the type the ABI prescribes; checked by the version below.
        let entry: TspEntryFn = unsafe {
            *library.get::<TspEntryFn>(TSP_ENTRY_SYMBOL).map_err(|e| {
                load_error(
                    path,
                    format!("not a towsteer plugin: no entry symbol 'towsteer_plugin_entry' ({e})"),
                )
            })?
        };
        // SAFETY: the entry function takes no arguments; Rust plugins catch their panics.
        let table = unsafe { entry() };
        let library = Arc::new(LoadedLibrary { _library: library });
        // SAFETY: `table` is what the entry returned, read as the ABI prescribes.
        unsafe { read_library(path, table, &library) }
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

/// Reads and checks the tables a library's entry returned.
///
/// # Safety
/// `table` is NULL or points to a `TspLibrary` whose first two fields can be read, as every
/// version of the ABI lays them out.
unsafe fn read_library(
    path: &Path,
    table: *const TspLibrary,
    library: &Arc<LoadedLibrary>,
) -> Result<Vec<Entry>, PluginError> {
    if table.is_null() {
        return Err(load_error(path, "towsteer_plugin_entry returned NULL"));
    }
    // Only the version and the size are read before they are checked.
    // SAFETY: the first two u32 fields are common to every ABI version.
    let (version, size) = unsafe {
        let head = table.cast::<u32>();
        (*head, *head.add(1))
    };
    if version != TSP_ABI_VERSION {
        return Err(load_error(
            path,
            format!(
                "plugin ABI version {version}, expected {TSP_ABI_VERSION} (rebuild the plugin against this towsteer's towsteer_plugin.h / towsteer-plugin-api)"
            ),
        ));
    }
    let expected = size_of_u32::<TspLibrary>();
    if size != expected {
        return Err(load_error(
            path,
            format!(
                "TspLibrary table size {size} bytes, expected {expected} (built against another towsteer_plugin.h?)"
            ),
        ));
    }
    // SAFETY: version and size match this ABI's TspLibrary.
    let lib = unsafe { *table };
    if lib.n_strategies > 0 && lib.strategies.is_null() {
        return Err(load_error(path, "strategies is NULL"));
    }
    if lib.n_strategies > TSP_MAX_STRATEGIES {
        return Err(load_error(
            path,
            format!(
                "n_strategies is {}, more than the {TSP_MAX_STRATEGIES} a library may list",
                lib.n_strategies
            ),
        ));
    }
    let mut entries = Vec::with_capacity(lib.n_strategies);
    for i in 0..lib.n_strategies {
        // SAFETY: the library lists n_strategies tables; only struct_size is read before it is
        // checked, and it is the first field in every version.
        let s_ptr = unsafe { lib.strategies.add(i) };
        // SAFETY: as above.
        let size = unsafe { *s_ptr.cast::<u32>() };
        let expected = size_of_u32::<TspStrategy>();
        if size != expected {
            return Err(load_error(
                path,
                format!(
                    "strategy {i}: TspStrategy table size {size} bytes, expected {expected} (built against another towsteer_plugin.h?)"
                ),
            ));
        }
        // SAFETY: the size matches.
        let s = unsafe { *s_ptr };
        // SAFETY: table strings are NUL-terminated or NULL.
        let name = unsafe { table_string(s.name) }
            .filter(|n| !n.is_empty())
            .ok_or_else(|| {
                load_error(
                    path,
                    format!("strategy {i}: name is NULL, empty or not UTF-8"),
                )
            })?;
        let what = |m: &str| load_error(path, format!("strategy '{name}': {m}"));
        // SAFETY: as above.
        let description = unsafe { table_string(s.description) }
            .ok_or_else(|| what("description is NULL or not UTF-8"))?;
        let kind = match s.kind {
            TSP_KIND_SAMPLER => StrategyKind::Sampler,
            TSP_KIND_OBJECTIVE => StrategyKind::Objective,
            k => {
                return Err(what(&format!(
                    "kind {k}, expected {TSP_KIND_SAMPLER} (sampler) or {TSP_KIND_OBJECTIVE} (objective)"
                )))
            }
        };
        let complete = s.create.is_some()
            && s.destroy.is_some()
            && match kind {
                StrategyKind::Sampler => s.sample.is_some(),
                StrategyKind::Objective => {
                    s.value_count.is_some()
                        && s.value_name.is_some()
                        && s.value_sense.is_some()
                        && s.evaluate.is_some()
                }
            };
        if !complete {
            return Err(what(&format!("a function the {kind} needs is NULL")));
        }
        if s.n_parameters > 0 && s.parameters.is_null() {
            return Err(what("parameters is NULL"));
        }
        let mut parameters = Vec::with_capacity(s.n_parameters);
        for k in 0..s.n_parameters {
            // SAFETY: the table lists n_parameters records.
            let p = unsafe { *s.parameters.add(k) };
            // SAFETY: table strings are NUL-terminated or NULL.
            let (pname, pdesc) = unsafe { (table_string(p.name), table_string(p.description)) };
            let (Some(pname), Some(pdesc)) = (pname, pdesc) else {
                return Err(what(&format!(
                    "parameter {k}: name or description NULL or not UTF-8"
                )));
            };
            parameters.push(ParameterInfo {
                name: pname,
                // SAFETY: as above.
                default: unsafe { table_string(p.default_value) },
                description: pdesc,
            });
        }
        entries.push(Entry {
            info: StrategyInfo {
                kind,
                name,
                description,
                parameters,
                origin: Origin::Library(path.to_path_buf()),
            },
            source: Source::Library(LibraryStrategy {
                _library: library.clone(),
                table: s,
            }),
        });
    }
    Ok(entries)
}

/// A strategy instance made by a library; destroyed (and the library released) on drop.
struct Instance {
    strategy: LibraryStrategy,
    name: String,
    ptr: *mut c_void,
}

// SAFETY: the ABI requires instances to be usable from any thread, concurrently for the
// non-mutating calls the host makes through `&self`.
unsafe impl Send for Instance {}
// SAFETY: as for Send.
unsafe impl Sync for Instance {}

impl Instance {
    fn create(
        strategy: LibraryStrategy,
        name: &str,
        params: &[(String, String)],
    ) -> Result<Self, PluginError> {
        let texts: Vec<(CString, CString)> = params
            .iter()
            .map(|(k, v)| {
                let c = |s: &str| {
                    CString::new(s).map_err(|_| {
                        strategy_error(name, format!("parameter {k}: value contains a NUL byte"))
                    })
                };
                Ok((c(k)?, c(v)?))
            })
            .collect::<Result<_, PluginError>>()?;
        let kv: Vec<TspKeyValue> = texts
            .iter()
            .map(|(k, v)| TspKeyValue {
                key: k.as_ptr(),
                value: v.as_ptr(),
            })
            .collect();
        let mut err = vec![0u8; TSP_ERROR_BUFFER_SIZE];
        let create = strategy
            .table
            .create
            .ok_or_else(|| strategy_error(name, "create is NULL"))?;
        // SAFETY: the arguments follow TspCreateFn's contract; checked non-NULL at load.
        let ptr = unsafe {
            create(
                strategy.table.user_data,
                kv.as_ptr(),
                kv.len(),
                err.as_mut_ptr().cast(),
                err.len(),
            )
        };
        if ptr.is_null() {
            return Err(strategy_error(name, buffer_message(&err, -1)));
        }
        Ok(Self {
            strategy,
            name: name.to_string(),
            ptr,
        })
    }

    /// Runs a table function that reports into an error buffer.
    fn call(&self, f: impl FnOnce(*mut c_char, usize) -> i32) -> Result<(), PluginError> {
        let mut err = vec![0u8; TSP_ERROR_BUFFER_SIZE];
        let status = f(err.as_mut_ptr().cast(), err.len());
        if status == TSP_OK {
            Ok(())
        } else {
            Err(strategy_error(&self.name, buffer_message(&err, status)))
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if let Some(destroy) = self.strategy.table.destroy {
            // SAFETY: ptr was made by this table's create and is destroyed once.
            unsafe { destroy(self.ptr) };
        }
    }
}

/// A sampler from a plugin library. Its output is checked: every coordinate must lie in
/// [0, 1).
pub struct PluginSampler {
    instance: Instance,
}

impl std::fmt::Debug for PluginSampler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PluginSampler")
            .field("name", &self.instance.name)
            .finish()
    }
}

impl Sampler for PluginSampler {
    fn sample(&self, n: usize, dims: usize, seed: u64, out: &mut [f64]) -> Result<(), PluginError> {
        let name = &self.instance.name;
        check_sample_buffer(name, n, dims, out.len())?;
        let Some(sample) = self.instance.strategy.table.sample else {
            return Err(strategy_error(name, "sample is NULL"));
        };
        // A coordinate the plugin does not write stays NaN and fails the range check below.
        out.fill(f64::NAN);
        self.instance.call(|err, len| {
            // SAFETY: out holds n * dims doubles; the instance is live.
            unsafe { sample(self.instance.ptr, n, dims, seed, out.as_mut_ptr(), err, len) }
        })?;
        check_coordinates(name, out, dims)
    }
}

/// `out` holds `n * dims` coordinates.
pub(crate) fn check_sample_buffer(
    name: &str,
    n: usize,
    dims: usize,
    len: usize,
) -> Result<(), PluginError> {
    if n.checked_mul(dims) != Some(len) {
        return Err(strategy_error(
            name,
            format!("output buffer holds {len} values, expected n * dims = {n} * {dims}"),
        ));
    }
    Ok(())
}

/// Every coordinate a sampler returned lies in [0, 1) (NaN, the fill of unwritten entries,
/// does not).
pub(crate) fn check_coordinates(name: &str, out: &[f64], dims: usize) -> Result<(), PluginError> {
    if let Some(k) = out.iter().position(|x| !(0.0..1.0).contains(x)) {
        let what = if out[k].is_nan() {
            "NaN (unwritten or not a number)".to_string()
        } else {
            out[k].to_string()
        };
        return Err(strategy_error(
            name,
            format!(
                "returned coordinate {what} (point {}, dimension {}) outside [0, 1)",
                k / dims.max(1),
                k % dims.max(1)
            ),
        ));
    }
    Ok(())
}

/// `out` holds one entry per declared value.
pub(crate) fn check_value_buffer(
    name: &str,
    declared: usize,
    len: usize,
) -> Result<(), PluginError> {
    if len != declared {
        return Err(strategy_error(
            name,
            format!("output buffer holds {len} values, expected {declared}"),
        ));
    }
    Ok(())
}

/// Every value an objective returned is finite (NaN, the fill of unwritten entries, is not).
pub(crate) fn check_values(
    name: &str,
    out: &[f64],
    values: &[(String, Sense)],
) -> Result<(), PluginError> {
    if let Some(k) = out.iter().position(|v| !v.is_finite()) {
        let what = if out[k].is_nan() {
            "NaN (unwritten or not a number)".to_string()
        } else {
            out[k].to_string()
        };
        return Err(strategy_error(
            name,
            format!(
                "returned {what} for value '{}', expected a finite number",
                values[k].0
            ),
        ));
    }
    Ok(())
}

/// An objective from a plugin library. Its value names and senses are read once, when it is
/// made.
pub struct PluginObjective {
    instance: Instance,
    values: Vec<(String, Sense)>,
}

impl std::fmt::Debug for PluginObjective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PluginObjective")
            .field("name", &self.instance.name)
            .field("values", &self.values)
            .finish()
    }
}

impl PluginObjective {
    fn new(instance: Instance) -> Result<Self, PluginError> {
        let name = instance.name.clone();
        let t = instance.strategy.table;
        let (Some(count), Some(vname), Some(vsense)) = (t.value_count, t.value_name, t.value_sense)
        else {
            return Err(strategy_error(&name, "value functions are NULL"));
        };
        // SAFETY: the instance is live.
        let n = unsafe { count(instance.ptr) };
        if n == 0 {
            return Err(strategy_error(&name, "declares no objective values"));
        }
        if n > TSP_MAX_OBJECTIVE_VALUES {
            return Err(strategy_error(
                &name,
                format!(
                    "declares {n} objective values, more than the {TSP_MAX_OBJECTIVE_VALUES} allowed"
                ),
            ));
        }
        let mut values = Vec::with_capacity(n);
        for i in 0..n {
            // SAFETY: the instance is live; names are NUL-terminated or NULL.
            let (vn, vs) = unsafe {
                (
                    table_string(vname(instance.ptr, i)),
                    vsense(instance.ptr, i),
                )
            };
            let vn = vn.ok_or_else(|| {
                strategy_error(&name, format!("value {i}: name is NULL or not UTF-8"))
            })?;
            let sense = match vs {
                TSP_MAXIMISE => Sense::Maximise,
                TSP_MINIMISE => Sense::Minimise,
                other => {
                    return Err(strategy_error(
                        &name,
                        format!("value '{vn}': sense {other}, expected {TSP_MAXIMISE} (maximise) or {TSP_MINIMISE} (minimise)"),
                    ))
                }
            };
            values.push((vn, sense));
        }
        Ok(Self { instance, values })
    }
}

impl Objective for PluginObjective {
    fn values(&self) -> Vec<(String, Sense)> {
        self.values.clone()
    }

    fn evaluate(
        &self,
        nominal: &StabilitySample,
        samples: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        check_value_buffer(&self.instance.name, self.values.len(), out.len())?;
        let Some(evaluate) = self.instance.strategy.table.evaluate else {
            return Err(strategy_error(&self.instance.name, "evaluate is NULL"));
        };
        // A value the plugin does not write stays NaN and is refused below.
        out.fill(f64::NAN);
        self.instance.call(|err, len| {
            // SAFETY: the pointers are valid for the lengths passed; the instance is live.
            unsafe {
                evaluate(
                    self.instance.ptr,
                    nominal,
                    samples.as_ptr(),
                    samples.len(),
                    out.as_mut_ptr(),
                    out.len(),
                    err,
                    len,
                )
            }
        })?;
        check_values(&self.instance.name, out, &self.values)
    }
}
