//! # towsteer-capi
//!
//! The C ABI of towsteer: a shared library `libtowsteer.so` with the header
//! `include/towsteer.h`, generated from this crate by cbindgen (config `cdylib/cbindgen.toml`):
//! the types here, the functions in `exports.rs`. It is a thin shell over `towsteer-core`: an
//! opaque [`TsModel`] handle holds the settings, the design, the airspeed and gust input, the
//! cached plate model, aeroelastic system and time-response model, the state, the cached
//! discretisation and the cached stability analysis.
//!
//! Every exported function runs inside a panic boundary; failures return a [`TsStatus`] code
//! and leave a message readable with [`ts_last_error_message`]. A failed call leaves the model
//! as it was.
//!
//! The files by concern: `lib.rs` (the C types), `boundary.rs` (errors, the panic boundary, the
//! checks of arguments), `parameters.rs` (the one table of named parameters), `model.rs` (the
//! model behind the handle), `exports.rs` (the `ts_*` functions), `gradients.rs`
//! (`ts_model_gradients`, the design gradients) and [`fmi`] (the FMU).
//!
//! ```
//! use std::ffi::CString;
//! use towsteer::*;
//! unsafe {
//!     let m = ts_model_new();
//!     let mut s = std::mem::zeroed::<TsStability>();
//!     assert_eq!(ts_model_evaluate(m, &mut s), TsStatus::TS_OK as i32);
//!     assert!((s.flutter_speed - 31.149).abs() < 0.02); // docs/model.md section 8
//!     let name = CString::new("span").unwrap();
//!     assert_eq!(ts_model_set_parameter(m, name.as_ptr(), -1.0), TsStatus::TS_ERR_INVALID_VALUE as i32);
//!     ts_model_free(m);
//! }
//! ```
#![warn(missing_docs)]

mod boundary;
mod exports;
pub mod fmi;
mod gradients;
mod model;
mod parameters;

pub use exports::*;
pub use gradients::*;
pub use model::TsModel;

/// Major version of the library (TOWSTEER_VERSION_MAJOR in the header).
pub const TOWSTEER_VERSION_MAJOR: u32 = 0;
/// Minor version of the library.
pub const TOWSTEER_VERSION_MINOR: u32 = 2;
/// Patch version of the library.
pub const TOWSTEER_VERSION_PATCH: u32 = 0;

/// Capacity of the frequency arrays of TsStability.
pub const TS_MAX_MODES: usize = 16;

/// Status codes returned by the `int` functions of the library.
#[repr(C)]
#[allow(
    non_camel_case_types,
    clippy::enum_variant_names,
    clippy::upper_case_acronyms
)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TsStatus {
    /// Success.
    TS_OK = 0,
    /// A required pointer argument is NULL.
    TS_ERR_NULL_POINTER = 1,
    /// A parameter, output or matrix name is not known (or not valid UTF-8).
    TS_ERR_UNKNOWN_NAME = 2,
    /// A value is NaN, infinite or out of its range.
    TS_ERR_INVALID_VALUE = 3,
    /// An output buffer is shorter than the result.
    TS_ERR_BUFFER_TOO_SMALL = 4,
    /// A numerical procedure failed (eigen solver, overflowing response).
    TS_ERR_NUMERICAL = 5,
    /// An internal error (a Rust panic caught at the boundary); the model should be freed.
    TS_ERR_PANIC = 6,
}

/// The matrices of A q'' + rho V B q' + (rho V^2 C + E) q = 0 (paper Eq. 19), for
/// ts_model_matrix.
#[repr(C)]
#[allow(non_camel_case_types, clippy::upper_case_acronyms)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TsMatrix {
    /// Mass matrix A.
    TS_MATRIX_A = 0,
    /// Aerodynamic damping matrix B.
    TS_MATRIX_B = 1,
    /// Aerodynamic stiffness matrix C.
    TS_MATRIX_C = 2,
    /// Structural stiffness matrix E.
    TS_MATRIX_E = 3,
}

/// Result of ts_model_evaluate. Speeds in m/s, frequencies in Hz; a speed is +INFINITY when
/// there is no such instability below `v_max`. With `aero_model` 1 (unsteady) the speeds are
/// those of the unsteady model (the core's `PlateModel::analyse` under the unsteady aerodynamics), and S(V) below is
/// its 4n x 4n finite-state matrix (ts_model_state_matrix): the margin fields are over its 4n
/// roots, whose lag roots are real (and 0 at V = 0, where the growth rates are then 0).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TsStability {
    /// Flutter speed (m/s), +INFINITY when none below v_max. When the first instability is in
    /// a mode not converged in M, this is still the model's speed at M (conservative), and the
    /// output `unconverged_modes_unstable_below` and ts_model_warning say so.
    pub flutter_speed: f64,
    /// Flutter frequency (Hz), NAN when there is no flutter below v_max.
    pub flutter_frequency_hz: f64,
    /// Divergence speed (m/s), +INFINITY when none below v_max.
    pub divergence_speed: f64,
    /// Instability speed min(flutter, divergence) (m/s), +INFINITY when none below v_max.
    pub instability_speed: f64,
    /// The current airspeed (m/s) at which the margin fields below are evaluated.
    pub airspeed: f64,
    /// Smallest damping ratio -Re(lambda)/|lambda| over the converged oscillatory roots of S(V)
    /// at the current airspeed (frequency at most `converged_below_hz`; negative: unstable),
    /// +INFINITY when there is none. The all-roots figure is `all_roots_min_damping_ratio`.
    pub min_damping_ratio: f64,
    /// Largest real part (1/s) of the converged roots of S(V) at the current airspeed: the
    /// growth (positive) or decay (negative) rate of the modes the stability answer is about.
    pub max_growth_rate: f64,
    /// Frequency Im(lambda)/2pi (Hz) of the converged root with the largest real part (0 if it
    /// is real).
    pub dominant_frequency_hz: f64,
    /// Number of entries written to `frequencies_hz` (at most TS_MAX_MODES).
    pub n_frequencies: usize,
    /// Frequencies (Hz) of the oscillatory roots of S(V) at the current airspeed, ascending.
    pub frequencies_hz: [f64; TS_MAX_MODES],
    /// Number of entries written to `natural_frequencies_hz` (at most TS_MAX_MODES).
    pub n_natural_frequencies: usize,
    /// In-vacuo natural frequencies (Hz), ascending.
    pub natural_frequencies_hz: [f64; TS_MAX_MODES],
    /// Smallest radius of curvature of any fibre of the tow paths (m), +INFINITY for straight
    /// fibres (docs/model.md section 3).
    pub min_steering_radius: f64,
    /// Upper frequency (Hz) of the converged roots: the in-vacuo natural frequency f_{n/2} of
    /// the n = N M modes (the lower half of the Ritz spectrum, where Rayleigh-Ritz frequencies
    /// are converged; the bound of the unconverged-mode check of the flutter search).
    pub converged_below_hz: f64,
    /// Smallest damping ratio over every oscillatory root of S(V), converged or not (at high
    /// frequency a Ritz mode of the discretisation, not of the plate).
    pub all_roots_min_damping_ratio: f64,
    /// Largest real part (1/s) of every root of S(V), converged or not: the asymptotic growth or
    /// decay rate of a free response of the discretised model, which a simulated tip response
    /// follows once its converged modes have decayed.
    pub all_roots_max_growth_rate: f64,
    /// The speed (m/s) the stability search ran to: `v_max`, or the validity limit of the
    /// aerodynamics for this design when that is lower (docs/model.md section 11). Speeds above
    /// it are not analysed: an instability speed of +INFINITY means stable up to this speed.
    pub searched_to: f64,
    /// 1 when `searched_to` is the validity limit of the aerodynamics (below `v_max`), else 0.
    pub limited_by_validity: std::os::raw::c_int,
}

#[cfg(test)]
pub(crate) mod tests;
