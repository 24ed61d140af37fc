//! The Rust side of a plugin: describe strategies with [`StrategyDef`] and export them with
//! [`export_plugin!`](crate::export_plugin), which builds the C tables of [`crate::abi`] and wraps
//! every call in a panic boundary.
//!
//! ```
//! use towsteer_plugin_api::export::{Factory, ParameterDef, Params, StrategyDef};
//! use towsteer_plugin_api::{PluginError, Sampler};
//!
//! /// Every coordinate equal to a constant.
//! struct Constant(f64);
//!
//! impl Sampler for Constant {
//!     fn sample(&self, _n: usize, _d: usize, _seed: u64, out: &mut [f64]) -> Result<(), PluginError> {
//!         out.fill(self.0);
//!         Ok(())
//!     }
//! }
//!
//! fn constant(p: &Params) -> Result<Box<dyn Sampler>, String> {
//!     let value = p.f64("value")?;
//!     if !(0.0..1.0).contains(&value) {
//!         return Err(format!("value must be in [0, 1), got {value}"));
//!     }
//!     Ok(Box::new(Constant(value)))
//! }
//!
//! static STRATEGIES: &[StrategyDef] = &[StrategyDef {
//!     name: "constant",
//!     description: "Every coordinate equal to one value (a test sampler).",
//!     parameters: &[ParameterDef {
//!         name: "value",
//!         default: Some("0.5"),
//!         description: "The coordinate, in [0, 1).",
//!     }],
//!     factory: Factory::Sampler(constant),
//! }];
//!
//! towsteer_plugin_api::export_plugin!(name: "constant-plugin", strategies: STRATEGIES);
//! ```

use std::any::Any;
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::OnceLock;

use crate::abi::{
    size_of_u32, TspKeyValue, TspLibrary, TspParameter, TspStrategy, TSP_ABI_VERSION, TSP_ERROR,
    TSP_KIND_OBJECTIVE, TSP_KIND_SAMPLER, TSP_MAXIMISE, TSP_MINIMISE, TSP_OK,
};
use crate::{Objective, ParameterInfo, PluginError, Sampler, Sense, StabilitySample, StrategyKind};

/// A key=value parameter a strategy declares.
#[derive(Debug, Clone, Copy)]
pub struct ParameterDef {
    /// The key.
    pub name: &'static str,
    /// The value used when none is given; `None` makes the parameter required.
    pub default: Option<&'static str>,
    /// What it means, its unit and its accepted values.
    pub description: &'static str,
}

impl ParameterDef {
    /// The owned description the registry lists.
    pub fn info(&self) -> ParameterInfo {
        ParameterInfo {
            name: self.name.to_string(),
            default: self.default.map(str::to_string),
            description: self.description.to_string(),
        }
    }
}

/// Makes a strategy instance from its resolved parameters; the error says which value is bad.
#[derive(Debug, Clone, Copy)]
pub enum Factory {
    /// Makes a sampler.
    Sampler(fn(&Params) -> Result<Box<dyn Sampler>, String>),
    /// Makes an objective.
    Objective(fn(&Params) -> Result<Box<dyn Objective>, String>),
}

/// A strategy a Rust library provides.
#[derive(Debug, Clone, Copy)]
pub struct StrategyDef {
    /// The name it is selected by.
    pub name: &'static str,
    /// One sentence saying what it computes.
    pub description: &'static str,
    /// The parameters it accepts.
    pub parameters: &'static [ParameterDef],
    /// How instances are made.
    pub factory: Factory,
}

impl StrategyDef {
    /// Sampler or objective.
    pub fn kind(&self) -> StrategyKind {
        match self.factory {
            Factory::Sampler(_) => StrategyKind::Sampler,
            Factory::Objective(_) => StrategyKind::Objective,
        }
    }
}

/// The parameters of one strategy instance: every declared key with its value (given or
/// default), as the registry resolved them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Params {
    strategy: String,
    pairs: Vec<(String, String)>,
}

impl Params {
    /// Parameters of `strategy` from key=value pairs.
    pub fn new(strategy: impl Into<String>, pairs: Vec<(String, String)>) -> Self {
        Self {
            strategy: strategy.into(),
            pairs,
        }
    }

    /// The value of `key`, if given.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.pairs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The value of `key`; an error when it is absent.
    pub fn str(&self, key: &str) -> Result<&str, String> {
        self.get(key)
            .ok_or_else(|| format!("parameter '{key}' is required"))
    }

    /// The value of `key` as a finite number.
    pub fn f64(&self, key: &str) -> Result<f64, String> {
        let text = self.str(key)?;
        match text.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!(
                "parameter {key}={text} is not a finite number (expected e.g. {key}=30)"
            )),
        }
    }

    /// The value of `key` as a whole number >= 0.
    pub fn u64(&self, key: &str) -> Result<u64, String> {
        let text = self.str(key)?;
        text.trim().parse::<u64>().map_err(|_| {
            format!("parameter {key}={text} is not a whole number >= 0 (expected e.g. {key}=8)")
        })
    }

    /// The value of `key` as a boolean (`true`/`false`, `yes`/`no`, `1`/`0`).
    pub fn bool(&self, key: &str) -> Result<bool, String> {
        let text = self.str(key)?;
        match text.trim().to_ascii_lowercase().as_str() {
            "true" | "yes" | "1" => Ok(true),
            "false" | "no" | "0" => Ok(false),
            _ => Err(format!(
                "parameter {key}={text} is not a boolean (expected true or false)"
            )),
        }
    }

    /// The value of `key`, which must be one of `choices`.
    pub fn choice<'a>(&self, key: &str, choices: &[&'a str]) -> Result<&'a str, String> {
        let text = self.str(key)?;
        choices
            .iter()
            .find(|c| c.eq_ignore_ascii_case(text.trim()))
            .copied()
            .ok_or_else(|| {
                format!(
                    "parameter {key}={text} is not one of {}",
                    choices.join(", ")
                )
            })
    }

    /// The strategy these parameters belong to.
    pub fn strategy(&self) -> &str {
        &self.strategy
    }
}

/// The tables of a Rust plugin library, built once by the entry function.
#[derive(Debug)]
pub struct ExportedLibrary {
    table: TspLibrary,
    _strategies: Vec<TspStrategy>,
    _parameters: Vec<Vec<TspParameter>>,
    _strings: Vec<CString>,
}

// SAFETY: the raw pointers point into the heap buffers owned by the same value (or into
// 'static definitions), which are never mutated after construction.
unsafe impl Send for ExportedLibrary {}
// SAFETY: as for Send: immutable after construction.
unsafe impl Sync for ExportedLibrary {}

fn c_string(strings: &mut Vec<CString>, text: &str) -> *const c_char {
    let c = CString::new(text.replace('\0', " ")).unwrap_or_default();
    let ptr = c.as_ptr();
    strings.push(c);
    ptr
}

impl ExportedLibrary {
    /// The tables of `strategies` under the library name `name`.
    pub fn new(name: &str, strategies: &'static [StrategyDef]) -> Self {
        let mut strings = Vec::new();
        let mut parameters = Vec::with_capacity(strategies.len());
        let mut tables = Vec::with_capacity(strategies.len());
        for def in strategies {
            let params: Vec<TspParameter> = def
                .parameters
                .iter()
                .map(|p| TspParameter {
                    name: c_string(&mut strings, p.name),
                    default_value: match p.default {
                        Some(d) => c_string(&mut strings, d),
                        None => std::ptr::null(),
                    },
                    description: c_string(&mut strings, p.description),
                })
                .collect();
            let is_sampler = matches!(def.factory, Factory::Sampler(_));
            tables.push(TspStrategy {
                struct_size: size_of_u32::<TspStrategy>(),
                kind: if is_sampler {
                    TSP_KIND_SAMPLER
                } else {
                    TSP_KIND_OBJECTIVE
                },
                name: c_string(&mut strings, def.name),
                description: c_string(&mut strings, def.description),
                parameters: params.as_ptr(),
                n_parameters: params.len(),
                user_data: (def as *const StrategyDef).cast(),
                create: Some(create),
                destroy: Some(destroy),
                sample: if is_sampler { Some(sample) } else { None },
                value_count: if is_sampler { None } else { Some(value_count) },
                value_name: if is_sampler { None } else { Some(value_name) },
                value_sense: if is_sampler { None } else { Some(value_sense) },
                evaluate: if is_sampler { None } else { Some(evaluate) },
            });
            parameters.push(params);
        }
        let table = TspLibrary {
            abi_version: TSP_ABI_VERSION,
            struct_size: size_of_u32::<TspLibrary>(),
            name: c_string(&mut strings, name),
            strategies: tables.as_ptr(),
            n_strategies: tables.len(),
        };
        Self {
            table,
            _strategies: tables,
            _parameters: parameters,
            _strings: strings,
        }
    }

    /// The table the entry symbol returns.
    pub fn table(&self) -> *const TspLibrary {
        &self.table
    }
}

/// The body of the entry symbol that [`export_plugin!`](crate::export_plugin) generates: builds
/// the tables once; NULL if that panics.
pub fn entry(
    cell: &'static OnceLock<ExportedLibrary>,
    name: &'static str,
    strategies: &'static [StrategyDef],
) -> *const TspLibrary {
    catch_unwind(AssertUnwindSafe(|| {
        cell.get_or_init(|| ExportedLibrary::new(name, strategies))
            .table()
    }))
    .unwrap_or(std::ptr::null())
}

/// Exports Rust strategies from a `cdylib` as a towsteer plugin: defines the entry symbol
/// `towsteer_plugin_entry` whose tables call the strategies inside a panic boundary (a panic
/// becomes an error message for the host; the plugin must not be built with `panic = "abort"`).
///
/// `strategies` is a `&'static [StrategyDef]`; see [`crate::export`] for an example.
#[macro_export]
macro_rules! export_plugin {
    (name: $name:expr, strategies: $strategies:expr $(,)?) => {
        /// The entry symbol of this towsteer plugin library.
        #[no_mangle]
        pub extern "C" fn towsteer_plugin_entry() -> *const $crate::abi::TspLibrary {
            static LIBRARY: ::std::sync::OnceLock<$crate::export::ExportedLibrary> =
                ::std::sync::OnceLock::new();
            $crate::export::entry(&LIBRARY, $name, $strategies)
        }
    };
}

/// A strategy instance behind the C tables.
enum Instance {
    Sampler(Box<dyn Sampler>),
    Objective {
        objective: Box<dyn Objective>,
        names: Vec<CString>,
        senses: Vec<u32>,
    },
}

/// Writes `message` NUL-terminated into the caller's buffer, truncated to fit (at a character
/// boundary).
///
/// # Safety
/// `err` is NULL or valid for writes of `err_len` bytes.
pub unsafe fn write_error(err: *mut c_char, err_len: usize, message: &str) {
    if err.is_null() || err_len == 0 {
        return;
    }
    let mut end = message.len().min(err_len - 1);
    while !message.is_char_boundary(end) {
        end -= 1;
    }
    let bytes = &message.as_bytes()[..end];
    // SAFETY: end < err_len bytes plus the NUL fit in the caller's buffer.
    unsafe {
        std::ptr::copy_nonoverlapping(bytes.as_ptr(), err.cast::<u8>(), end);
        *err.add(end) = 0;
    }
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        format!("panicked: {s}")
    } else if let Some(s) = payload.downcast_ref::<String>() {
        format!("panicked: {s}")
    } else {
        "panicked".to_string()
    }
}

fn message_of(e: PluginError) -> String {
    match e {
        PluginError::Strategy { message, .. } => message,
        other => other.to_string(),
    }
}

/// Runs `f` in the panic boundary; the status, with the message in `err` on failure.
fn guarded(err: *mut c_char, err_len: usize, f: impl FnOnce() -> Result<(), String>) -> i32 {
    let message = match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => return TSP_OK,
        Ok(Err(m)) => m,
        Err(payload) => panic_message(&*payload),
    };
    // SAFETY: the host passes a buffer of err_len bytes (or NULL).
    unsafe { write_error(err, err_len, &message) };
    TSP_ERROR
}

/// Reads a NUL-terminated UTF-8 string the host passed.
///
/// # Safety
/// `p` is NULL or a valid NUL-terminated string.
unsafe fn text<'a>(p: *const c_char, what: &str) -> Result<&'a str, String> {
    if p.is_null() {
        return Err(format!("{what} is NULL"));
    }
    // SAFETY: per the contract above.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| format!("{what} is not UTF-8"))
}

unsafe extern "C" fn create(
    user_data: *const c_void,
    params: *const TspKeyValue,
    n_params: usize,
    err: *mut c_char,
    err_len: usize,
) -> *mut c_void {
    let mut instance = std::ptr::null_mut();
    guarded(err, err_len, || {
        if user_data.is_null() {
            return Err("user_data is NULL".into());
        }
        // SAFETY: user_data is the &'static StrategyDef that ExportedLibrary::new stored.
        let def = unsafe { &*user_data.cast::<StrategyDef>() };
        let pairs = if n_params == 0 {
            Vec::new()
        } else {
            if params.is_null() {
                return Err("params is NULL".into());
            }
            // SAFETY: the host passes n_params valid pairs.
            let kv = unsafe { std::slice::from_raw_parts(params, n_params) };
            kv.iter()
                .map(|p| {
                    // SAFETY: the host passes NUL-terminated strings.
                    let k = unsafe { text(p.key, "parameter key") }?;
                    // SAFETY: as above.
                    let v = unsafe { text(p.value, "parameter value") }?;
                    Ok((k.to_string(), v.to_string()))
                })
                .collect::<Result<Vec<_>, String>>()?
        };
        let params = Params::new(def.name, pairs);
        let made = match def.factory {
            Factory::Sampler(f) => Instance::Sampler(f(&params)?),
            Factory::Objective(f) => {
                let objective = f(&params)?;
                let values = objective.values();
                let names = values
                    .iter()
                    .map(|(n, _)| CString::new(n.replace('\0', " ")).unwrap_or_default())
                    .collect();
                let senses = values
                    .iter()
                    .map(|(_, s)| match s {
                        Sense::Maximise => TSP_MAXIMISE,
                        Sense::Minimise => TSP_MINIMISE,
                    })
                    .collect();
                Instance::Objective {
                    objective,
                    names,
                    senses,
                }
            }
        };
        instance = Box::into_raw(Box::new(made)).cast();
        Ok(())
    });
    instance
}

unsafe extern "C" fn destroy(instance: *mut c_void) {
    if instance.is_null() {
        return;
    }
    // SAFETY: made by Box::into_raw in `create`, destroyed once by the host.
    let boxed = unsafe { Box::from_raw(instance.cast::<Instance>()) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

/// # Safety
/// `instance` is NULL or a live instance made by `create`.
unsafe fn instance<'a>(p: *const c_void) -> Result<&'a Instance, String> {
    if p.is_null() {
        return Err("instance is NULL".into());
    }
    // SAFETY: per the contract above.
    Ok(unsafe { &*p.cast::<Instance>() })
}

unsafe extern "C" fn sample(
    inst: *const c_void,
    n: usize,
    dims: usize,
    seed: u64,
    out: *mut f64,
    err: *mut c_char,
    err_len: usize,
) -> i32 {
    guarded(err, err_len, || {
        // SAFETY: the host passes an instance it created.
        let Instance::Sampler(s) = (unsafe { instance(inst) })? else {
            return Err("instance is not a sampler".into());
        };
        let len = n
            .checked_mul(dims)
            .ok_or_else(|| format!("n * dims overflows ({n} x {dims})"))?;
        if len == 0 {
            return s.sample(n, dims, seed, &mut []).map_err(message_of);
        }
        if out.is_null() {
            return Err("out is NULL".into());
        }
        // SAFETY: the host passes a buffer of n * dims doubles.
        let out = unsafe { std::slice::from_raw_parts_mut(out, len) };
        s.sample(n, dims, seed, out).map_err(message_of)
    })
}

unsafe extern "C" fn value_count(inst: *const c_void) -> usize {
    // SAFETY: the host passes an instance it created.
    match unsafe { instance(inst) } {
        Ok(Instance::Objective { names, .. }) => names.len(),
        _ => 0,
    }
}

unsafe extern "C" fn value_name(inst: *const c_void, index: usize) -> *const c_char {
    // SAFETY: the host passes an instance it created.
    match unsafe { instance(inst) } {
        Ok(Instance::Objective { names, .. }) => {
            names.get(index).map_or(std::ptr::null(), |n| n.as_ptr())
        }
        _ => std::ptr::null(),
    }
}

unsafe extern "C" fn value_sense(inst: *const c_void, index: usize) -> u32 {
    // SAFETY: the host passes an instance it created.
    match unsafe { instance(inst) } {
        Ok(Instance::Objective { senses, .. }) => senses.get(index).copied().unwrap_or(u32::MAX),
        _ => u32::MAX,
    }
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn evaluate(
    inst: *const c_void,
    nominal: *const StabilitySample,
    samples: *const StabilitySample,
    n_samples: usize,
    out: *mut f64,
    n_out: usize,
    err: *mut c_char,
    err_len: usize,
) -> i32 {
    guarded(err, err_len, || {
        // SAFETY: the host passes an instance it created.
        let Instance::Objective { objective, .. } = (unsafe { instance(inst) })? else {
            return Err("instance is not an objective".into());
        };
        if nominal.is_null() || out.is_null() {
            return Err("nominal or out is NULL".into());
        }
        let samples = if n_samples == 0 {
            &[][..]
        } else if samples.is_null() {
            return Err("samples is NULL".into());
        } else {
            // SAFETY: the host passes n_samples records.
            unsafe { std::slice::from_raw_parts(samples, n_samples) }
        };
        // SAFETY: the host passes one record and n_out doubles.
        let (nominal, out) = unsafe { (&*nominal, std::slice::from_raw_parts_mut(out, n_out)) };
        objective
            .evaluate(nominal, samples, out)
            .map_err(message_of)
    })
}
