//! The C ABI of towsteer plugins, version [`TSP_ABI_VERSION`].
//!
//! A plugin is a shared library that exports one symbol, `towsteer_plugin_entry` (see
//! [`TSP_ENTRY_SYMBOL`]), a function without arguments returning a pointer to a [`TspLibrary`]
//! that stays valid until the library is unloaded. The library lists its strategies, each a
//! [`TspStrategy`] table of `extern "C"` functions. The host checks `abi_version` and the
//! `struct_size` of every table before it calls anything.
//!
//! Conventions of every function in the tables:
//! - Status: `0` ([`TSP_OK`]) on success, any other value on failure. On failure the function
//!   writes a NUL-terminated message (truncated to fit) into the caller's buffer `err` of
//!   `err_len` bytes, which the host shows to the user.
//! - Memory: the host owns every pointer it passes and borrows it for the duration of the
//!   call only; the plugin owns its strategy instances and the strings it returns, which must
//!   stay valid until the instance is destroyed (`destroy`) or, for the tables, until unload.
//! - Threads: `sample`, `value_count`, `value_name`, `value_sense` and `evaluate` may be called
//!   concurrently on the same instance from several threads; they must not mutate it.
//!
//! The C header `include/towsteer_plugin.h` is generated from this file by cbindgen.

use std::ffi::{c_char, c_void};

use crate::StabilitySample;

/// The version of this ABI. A library built against another version is refused at load.
pub const TSP_ABI_VERSION: u32 = 1;

/// Success status of every table function.
pub const TSP_OK: i32 = 0;

/// Failure status of every table function (any non-zero value is a failure).
pub const TSP_ERROR: i32 = 1;

/// `TspStrategy::kind` of a sampler.
pub const TSP_KIND_SAMPLER: u32 = 0;

/// `TspStrategy::kind` of an objective.
pub const TSP_KIND_OBJECTIVE: u32 = 1;

/// Sense of an objective value that is maximised (a speed).
pub const TSP_MAXIMISE: u32 = 0;

/// Sense of an objective value that is minimised (a variation).
pub const TSP_MINIMISE: u32 = 1;

/// Size in bytes of the error buffer the host passes to every table function.
pub const TSP_ERROR_BUFFER_SIZE: usize = 1024;

/// The name of the entry symbol every plugin library exports, NUL-terminated.
pub const TSP_ENTRY_SYMBOL: &[u8] = b"towsteer_plugin_entry\0";

/// A key=value parameter a strategy accepts.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TspParameter {
    /// The key, e.g. `"scramble"`.
    pub name: *const c_char,
    /// The value used when the user gives none, or NULL when the parameter is required.
    pub default_value: *const c_char,
    /// What it means, its unit and its accepted values.
    pub description: *const c_char,
}

/// One key=value pair given to `TspStrategy::create`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TspKeyValue {
    /// The key, one of the strategy's declared parameters.
    pub key: *const c_char,
    /// The value as text.
    pub value: *const c_char,
}

/// Creates an instance from the parameters: every declared parameter exactly once, in
/// declaration order, with the default filled in by the host where the user gave none (the host
/// rejects unknown keys and missing required ones before calling). `user_data` is the table's
/// `user_data`. Returns NULL on failure after writing a message into `err`.
pub type TspCreateFn = Option<
    unsafe extern "C" fn(
        user_data: *const c_void,
        params: *const TspKeyValue,
        n_params: usize,
        err: *mut c_char,
        err_len: usize,
    ) -> *mut c_void,
>;

/// Destroys an instance made by `create`.
pub type TspDestroyFn = Option<unsafe extern "C" fn(instance: *mut c_void)>;

/// Sampler: writes `n * dims` coordinates in [0, 1) into `out` (row-major: point `i`,
/// coordinate `j` at `out[i * dims + j]`), determined by `(n, dims, seed)` alone.
pub type TspSampleFn = Option<
    unsafe extern "C" fn(
        instance: *const c_void,
        n: usize,
        dims: usize,
        seed: u64,
        out: *mut f64,
        err: *mut c_char,
        err_len: usize,
    ) -> i32,
>;

/// Objective: the number of values it produces (at least 1).
pub type TspValueCountFn = Option<unsafe extern "C" fn(instance: *const c_void) -> usize>;

/// Objective: the name of value `index` (NUL-terminated, owned by the instance).
pub type TspValueNameFn =
    Option<unsafe extern "C" fn(instance: *const c_void, index: usize) -> *const c_char>;

/// Objective: the sense of value `index`, [`TSP_MAXIMISE`] or [`TSP_MINIMISE`].
pub type TspValueSenseFn =
    Option<unsafe extern "C" fn(instance: *const c_void, index: usize) -> u32>;

/// Objective: writes `n_out` (= `value_count`) values into `out` from the nominal stability
/// and `n_samples` perturbed samples (`samples` may be NULL when `n_samples` is 0).
pub type TspEvaluateFn = Option<
    unsafe extern "C" fn(
        instance: *const c_void,
        nominal: *const StabilitySample,
        samples: *const StabilitySample,
        n_samples: usize,
        out: *mut f64,
        n_out: usize,
        err: *mut c_char,
        err_len: usize,
    ) -> i32,
>;

/// One strategy of a library: its description and its functions. A sampler fills `sample` and
/// leaves the objective functions NULL; an objective fills `value_count`, `value_name`,
/// `value_sense` and `evaluate` and leaves `sample` NULL.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TspStrategy {
    /// `sizeof(TspStrategy)` as the plugin was compiled; checked by the host.
    pub struct_size: u32,
    /// [`TSP_KIND_SAMPLER`] or [`TSP_KIND_OBJECTIVE`].
    pub kind: u32,
    /// Name the user selects it by, e.g. `"lhs"`: lower case, digits and '-'.
    pub name: *const c_char,
    /// One sentence saying what it computes.
    pub description: *const c_char,
    /// The parameters it accepts.
    pub parameters: *const TspParameter,
    /// Length of `parameters`.
    pub n_parameters: usize,
    /// Passed unchanged to `create`.
    pub user_data: *const c_void,
    /// See [`TspCreateFn`].
    pub create: TspCreateFn,
    /// See [`TspDestroyFn`].
    pub destroy: TspDestroyFn,
    /// See [`TspSampleFn`] (samplers).
    pub sample: TspSampleFn,
    /// See [`TspValueCountFn`] (objectives).
    pub value_count: TspValueCountFn,
    /// See [`TspValueNameFn`] (objectives).
    pub value_name: TspValueNameFn,
    /// See [`TspValueSenseFn`] (objectives).
    pub value_sense: TspValueSenseFn,
    /// See [`TspEvaluateFn`] (objectives).
    pub evaluate: TspEvaluateFn,
}

/// What the entry symbol returns: the library's strategies.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TspLibrary {
    /// [`TSP_ABI_VERSION`] as the plugin was compiled; checked by the host.
    pub abi_version: u32,
    /// `sizeof(TspLibrary)` as the plugin was compiled; checked by the host.
    pub struct_size: u32,
    /// A short name of the library, e.g. `"towsteer-builtin"`.
    pub name: *const c_char,
    /// The strategies.
    pub strategies: *const TspStrategy,
    /// Length of `strategies`.
    pub n_strategies: usize,
}

/// The type of the entry symbol `towsteer_plugin_entry`.
pub type TspEntryFn = unsafe extern "C" fn() -> *const TspLibrary;

/// The size of a table as its `struct_size` field holds it.
pub(crate) const fn size_of_u32<T>() -> u32 {
    std::mem::size_of::<T>() as u32
}
