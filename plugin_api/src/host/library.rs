//! Loading a plugin library into this process: dlopen, its entry, and the checks of the tables
//! it returns (ABI version, table sizes, strategy names, functions, parameters).

use std::ffi::{c_char, CStr};
use std::path::Path;
use std::sync::Arc;

use super::registry::{Entry, Source};
use super::{load_error, TSP_MAX_STRATEGIES};
use crate::abi::{
    size_of_u32, TspEntryFn, TspLibrary, TspStrategy, TSP_ABI_VERSION, TSP_ENTRY_SYMBOL,
    TSP_KIND_OBJECTIVE, TSP_KIND_SAMPLER,
};
use crate::{Origin, ParameterInfo, PluginError, StrategyInfo, StrategyKind};

/// A loaded library; unloaded when the last strategy made from it is dropped.
struct LoadedLibrary {
    _library: libloading::Library,
}

/// A strategy table of a loaded library, with the library kept alive.
#[derive(Clone)]
pub(super) struct LibraryStrategy {
    /// Keeps the library loaded while the table (and any instance made from it) is alive.
    _library: Arc<LoadedLibrary>,
    pub(super) table: TspStrategy,
}

// SAFETY: the table's pointers point into the library, which `library` keeps loaded; the ABI
// requires the table functions to be callable from any thread.
unsafe impl Send for LibraryStrategy {}
// SAFETY: as for Send.
unsafe impl Sync for LibraryStrategy {}

/// A string from a plugin table; `None` when NULL or not UTF-8.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
pub(super) unsafe fn table_string(p: *const c_char) -> Option<String> {
    if p.is_null() {
        return None;
    }
    // SAFETY: per the contract above.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .ok()
        .map(str::to_string)
}

/// dlopen, entry, tables.
pub(super) fn open_in_process(path: &Path) -> Result<Vec<Entry>, PluginError> {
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
