//! # towsteer-capi
//!
//! The C ABI of towsteer: a shared library `libtowsteer.so` with the header
//! `include/towsteer.h`, generated from this file by cbindgen (config `cdylib/cbindgen.toml`).
//! It is a thin shell over `towsteer-core`: an opaque [`TsModel`] handle holds the settings,
//! the design, the airspeed and gust input, the cached plate model, aeroelastic system and
//! time-response model, the state and the cached discretisation.
//!
//! Every exported function runs inside a panic boundary; failures return a [`TsStatus`] code
//! and leave a message readable with [`ts_last_error_message`]. A failed call leaves the model
//! as it was.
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

use std::cell::RefCell;
use std::ffi::{c_char, c_int, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use towsteer_core::laminate::min_steering_radius_of;
use towsteer_core::response::{Discretisation, TimeResponse};
use towsteer_core::{stability, AeroelasticSystem, Design, PlateModel, Settings};

pub mod fmi;

/// Major version of the library (TOWSTEER_VERSION_MAJOR in the header).
pub const TOWSTEER_VERSION_MAJOR: u32 = 0;
/// Minor version of the library.
pub const TOWSTEER_VERSION_MINOR: u32 = 1;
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
/// there is no such instability below `v_max`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TsStability {
    /// Flutter speed (m/s), +INFINITY when none below v_max.
    pub flutter_speed: f64,
    /// Flutter frequency (Hz), NAN when there is no flutter below v_max.
    pub flutter_frequency_hz: f64,
    /// Divergence speed (m/s), +INFINITY when none below v_max.
    pub divergence_speed: f64,
    /// Instability speed min(flutter, divergence) (m/s), +INFINITY when none below v_max.
    pub instability_speed: f64,
    /// The current airspeed (m/s) at which the margin fields below are evaluated.
    pub airspeed: f64,
    /// Smallest damping ratio -Re(lambda)/|lambda| over the oscillatory roots of S(V) at the
    /// current airspeed (negative: unstable), +INFINITY when no root is oscillatory.
    pub min_damping_ratio: f64,
    /// Largest real part of any root of S(V) at the current airspeed (1/s): the asymptotic
    /// growth (positive) or decay (negative) rate of a free response.
    pub max_growth_rate: f64,
    /// Frequency Im(lambda)/2pi (Hz) of the root with the largest real part (0 if it is real).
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
}

// ---------------------------------------------------------------------------------------------
// Errors and the panic boundary.

struct Failure {
    status: TsStatus,
    message: String,
}

impl Failure {
    fn new(status: TsStatus, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
        }
    }
    fn invalid(message: impl Into<String>) -> Self {
        Self::new(TsStatus::TS_ERR_INVALID_VALUE, message)
    }
}

impl From<towsteer_core::Error> for Failure {
    fn from(e: towsteer_core::Error) -> Self {
        let status = match e {
            towsteer_core::Error::Numerical(_) => TsStatus::TS_ERR_NUMERICAL,
            _ => TsStatus::TS_ERR_INVALID_VALUE,
        };
        Self::new(status, e.to_string())
    }
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(func: &str, message: &str) {
    let text = format!("{func}: {message}").replace('\0', " ");
    let c = CString::new(text).unwrap_or_default();
    let _ = LAST_ERROR.try_with(|e| {
        if let Ok(mut slot) = e.try_borrow_mut() {
            *slot = c;
        }
    });
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// Runs `f` inside the panic boundary; returns its value, or `fallback` after recording the
/// error.
fn boundary<T>(func: &str, fallback: T, f: impl FnOnce() -> Result<T, Failure>) -> (T, c_int) {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => (v, TsStatus::TS_OK as c_int),
        Ok(Err(e)) => {
            set_last_error(func, &e.message);
            (fallback, e.status as c_int)
        }
        Err(payload) => {
            set_last_error(
                func,
                &format!("internal error (panic): {}", panic_message(&*payload)),
            );
            (fallback, TsStatus::TS_ERR_PANIC as c_int)
        }
    }
}

fn status(func: &str, f: impl FnOnce() -> Result<(), Failure>) -> c_int {
    boundary(func, (), f).1
}

fn null(what: &str) -> Failure {
    Failure::new(
        TsStatus::TS_ERR_NULL_POINTER,
        format!("{what} must not be NULL"),
    )
}

/// # Safety
/// `p` is NULL or a pointer from [`ts_model_new`] not yet freed.
unsafe fn model_ref<'a>(p: *const TsModel) -> Result<&'a TsModel, Failure> {
    p.as_ref().ok_or_else(|| null("model"))
}

/// # Safety
/// As [`model_ref`], with no other reference to the model alive.
unsafe fn model_mut<'a>(p: *mut TsModel) -> Result<&'a mut TsModel, Failure> {
    p.as_mut().ok_or_else(|| null("model"))
}

/// # Safety
/// `p` is NULL or a NUL-terminated string.
unsafe fn name_str<'a>(p: *const c_char) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(null("name"));
    }
    CStr::from_ptr(p)
        .to_str()
        .map_err(|_| Failure::new(TsStatus::TS_ERR_UNKNOWN_NAME, "name is not valid UTF-8"))
}

/// # Safety
/// `out` is NULL or valid for `len` writes of f64.
unsafe fn out_slice<'a>(out: *mut f64, len: usize, need: usize) -> Result<&'a mut [f64], Failure> {
    if out.is_null() {
        return Err(null("out"));
    }
    if len < need {
        return Err(Failure::new(
            TsStatus::TS_ERR_BUFFER_TOO_SMALL,
            format!("out holds {len} doubles but {need} are needed"),
        ));
    }
    Ok(std::slice::from_raw_parts_mut(out, need))
}

fn finite(name: &str, v: f64) -> Result<f64, Failure> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Failure::invalid(format!(
            "{name} must be a finite number, got {v}"
        )))
    }
}

fn non_negative(name: &str, v: f64) -> Result<f64, Failure> {
    finite(name, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(Failure::invalid(format!(
            "{name} must be zero or positive, got {v}"
        )))
    }
}

fn count(name: &str, v: f64) -> Result<usize, Failure> {
    finite(name, v)?;
    if v.fract() != 0.0 || !(0.0..=1e6).contains(&v) {
        return Err(Failure::invalid(format!(
            "{name} must be a whole number in [0, 1000000], got {v}"
        )));
    }
    Ok(v as usize)
}

// ---------------------------------------------------------------------------------------------
// The model.

/// Everything derived from (settings, design).
struct Built {
    system: AeroelasticSystem,
    plate: PlateModel,
    response: TimeResponse,
}

impl Built {
    fn new(settings: &Settings, design: &Design) -> Result<Self, Failure> {
        Self::with_plate(PlateModel::new(settings.clone())?, design)
    }

    /// The model of `design` on the design-independent part `plate`.
    fn with_plate(plate: PlateModel, design: &Design) -> Result<Self, Failure> {
        let system = plate.system(design)?;
        let modal = plate.modal(design)?;
        let response = TimeResponse::new(&plate, &system, modal)?;
        Ok(Self {
            system,
            plate,
            response,
        })
    }
}

/// An opaque plate model with its design, airspeed, gust input and time-response state.
/// Create it with `ts_model_new`, free it with `ts_model_free`. A model may be moved between
/// threads but not used from two threads at once, not even through the functions that take a
/// `const TsModel *`: those may complete a deferred rebuild (see ts_model_set_parameter).
pub struct TsModel {
    settings: Settings,
    design: Design,
    airspeed: f64,
    gust_velocity: f64,
    /// The model of `settings` and `design` unless `stale`; then the model of the values
    /// before the last changes, the coordinates `z` is in until [`TsModel::ensure_built`].
    built: Built,
    /// `settings` or `design` changed since `built` was built.
    stale: bool,
    /// Number of times a model was built (the lazy rebuild's test and benchmark read it).
    builds: u64,
    /// State in the balanced modal coordinates of [`TimeResponse`].
    z: Vec<f64>,
    scratch: Vec<f64>,
    time: f64,
    /// Discretisation cached for (airspeed, dt).
    disc: Option<(f64, Discretisation)>,
}

impl TsModel {
    fn new() -> Result<Self, Failure> {
        Self::with(Settings::default(), Design::c1())
    }

    /// A model of `settings` and `design` (both valid), at rest, airspeed 0.
    fn with(settings: Settings, design: Design) -> Result<Self, Failure> {
        let built = Built::new(&settings, &design)?;
        let n = built.response.state_dim();
        Ok(Self {
            settings,
            design,
            airspeed: 0.0,
            gust_velocity: 0.0,
            built,
            stale: false,
            builds: 1,
            z: vec![0.0; n],
            scratch: vec![0.0; n],
            time: 0.0,
            disc: None,
        })
    }

    /// Stages validated settings and design; the model is rebuilt once, by the next call that
    /// needs it ([`TsModel::ensure_built`]), however many values change before it.
    fn stage(&mut self, settings: Settings, design: Design) {
        if settings != self.settings || design != self.design {
            self.settings = settings;
            self.design = design;
            self.stale = true;
        }
    }

    /// Builds and commits the model of the current settings and design if they changed since
    /// the last build; on error nothing changes (the values stay staged). The state is carried
    /// over in physical coordinates when its dimension is unchanged, and reset to zero (time 0)
    /// otherwise.
    fn ensure_built(&mut self) -> Result<(), Failure> {
        if self.stale {
            // A new design alone keeps the design-independent part of the model.
            let built = if self.built.plate.settings() == &self.settings {
                Built::with_plate(self.built.plate.clone(), &self.design)?
            } else {
                Built::new(&self.settings, &self.design)?
            };
            self.builds += 1;
            let n = built.response.state_dim();
            self.z = if n == self.z.len() {
                let x = self.built.response.to_physical(&self.z);
                built.response.from_physical(&x)
            } else {
                self.time = 0.0;
                vec![0.0; n]
            };
            self.scratch = vec![0.0; n];
            self.built = built;
            self.disc = None;
            self.stale = false;
        }
        Ok(())
    }

    /// Sets the settings and design and builds their model now (the FMU's parameters).
    fn rebuild(&mut self, settings: Settings, design: Design) -> Result<(), Failure> {
        let (old_settings, old_design, old_stale) =
            (self.settings.clone(), self.design.clone(), self.stale);
        self.stage(settings, design);
        if let Err(e) = self.ensure_built() {
            (self.settings, self.design, self.stale) = (old_settings, old_design, old_stale);
            return Err(e);
        }
        Ok(())
    }

    /// Dimension of the state of the current settings (4M, built or not).
    fn state_dim(&self) -> usize {
        2 * 2 * self.settings.terms
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), Failure> {
        let mut s = self.settings.clone();
        let mut d = self.design.clone();
        let f = |v: f64| finite(name, v);
        match name {
            "airspeed" => {
                self.airspeed = non_negative(name, value)?;
                return Ok(());
            }
            "gust_velocity" => {
                self.gust_velocity = f(value)?;
                return Ok(());
            }
            "T0_deg" => d.t0 = f(value)?,
            "T1_deg" => d.t1 = f(value)?,
            "air_density" => s.air_density = f(value)?,
            "terms" => s.terms = count(name, value)?,
            "gauss_points" => s.gauss_points = count(name, value)?,
            "v_max" => s.v_max = f(value)?,
            "span" => s.span = f(value)?,
            "chord" => s.chord = f(value)?,
            "ply_thickness" => s.ply_thickness = f(value)?,
            "E1" => s.e1 = f(value)?,
            "E2" => s.e2 = f(value)?,
            "G12" => s.g12 = f(value)?,
            "nu12" => s.nu12 = f(value)?,
            "density" => s.density = f(value)?,
            "damping_required" => s.damping_required = f(value)?,
            "lift_slope" => s.lift_slope = f(value)?,
            "tip_loss_exponent" => s.tip_loss_exponent = f(value)?,
            "eccentricity" => s.eccentricity = f(value)?,
            "pitch_damping" => s.pitch_damping = f(value)?,
            _ => return Err(unknown_parameter(name)),
        }
        s.validate().map_err(|e| Failure::invalid(e.to_string()))?;
        d.validate().map_err(|e| Failure::invalid(e.to_string()))?;
        self.stage(s, d);
        Ok(())
    }

    fn get_parameter(&self, name: &str) -> Result<f64, Failure> {
        let s = &self.settings;
        Ok(match name {
            "airspeed" => self.airspeed,
            "gust_velocity" => self.gust_velocity,
            "T0_deg" => self.design.t0,
            "T1_deg" => self.design.t1,
            "air_density" => s.air_density,
            "terms" => s.terms as f64,
            "gauss_points" => s.gauss_points as f64,
            "v_max" => s.v_max,
            "span" => s.span,
            "chord" => s.chord,
            "ply_thickness" => s.ply_thickness,
            "E1" => s.e1,
            "E2" => s.e2,
            "G12" => s.g12,
            "nu12" => s.nu12,
            "density" => s.density,
            "damping_required" => s.damping_required,
            "lift_slope" => s.lift_slope,
            "tip_loss_exponent" => s.tip_loss_exponent,
            "eccentricity" => s.eccentricity,
            "pitch_damping" => s.pitch_damping,
            _ => return Err(unknown_parameter(name)),
        })
    }

    fn evaluate(&mut self) -> Result<TsStability, Failure> {
        self.ensure_built()?;
        // The same route as the core's `PlateModel::analyse`, so both report the same digits.
        let r = self
            .built
            .plate
            .analyse(&self.design)
            .map_err(|e| match e {
                towsteer_core::Error::Numerical(e) => {
                    Failure::new(TsStatus::TS_ERR_NUMERICAL, e.to_string())
                }
                other => Failure::from(other),
            })?;
        let inf = f64::INFINITY;
        let mut out = TsStability {
            flutter_speed: r.flutter.map_or(inf, |f| f.speed),
            flutter_frequency_hz: r.flutter.map_or(f64::NAN, |f| f.frequency_hz),
            divergence_speed: r.divergence_speed.unwrap_or(inf),
            instability_speed: r.instability_speed().unwrap_or(inf),
            airspeed: self.airspeed,
            min_damping_ratio: inf,
            max_growth_rate: -inf,
            dominant_frequency_hz: 0.0,
            n_frequencies: 0,
            frequencies_hz: [0.0; TS_MAX_MODES],
            n_natural_frequencies: 0,
            natural_frequencies_hz: [0.0; TS_MAX_MODES],
            min_steering_radius: min_steering_radius_of(&self.design, self.settings.span)
                .unwrap_or(inf),
        };
        for (slot, f) in out
            .natural_frequencies_hz
            .iter_mut()
            .zip(&r.natural_frequencies_hz)
        {
            *slot = *f;
            out.n_natural_frequencies += 1;
        }
        // The margin at the current airspeed: every root of the full model.
        let m = stability::margin(self.built.response.modal(), self.airspeed)
            .map_err(|e| Failure::new(TsStatus::TS_ERR_NUMERICAL, e.to_string()))?;
        out.min_damping_ratio = m.min_damping_ratio;
        out.max_growth_rate = m.max_growth_rate;
        out.dominant_frequency_hz = m.dominant_frequency_hz;
        for (slot, f) in out.frequencies_hz.iter_mut().zip(&m.frequencies_hz) {
            *slot = *f;
            out.n_frequencies += 1;
        }
        Ok(out)
    }

    fn step(&mut self, dt: f64) -> Result<(), Failure> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Failure::invalid(format!(
                "dt must be positive and finite, got {dt}"
            )));
        }
        self.ensure_built()?;
        let fresh = matches!(&self.disc, Some((v, d)) if *v == self.airspeed && d.dt == dt);
        if !fresh {
            let d = self
                .built
                .response
                .discretise(self.airspeed, dt)
                .map_err(|e| Failure::new(TsStatus::TS_ERR_NUMERICAL, e.to_string()))?;
            self.disc = Some((self.airspeed, d));
        }
        let Some((_, d)) = &self.disc else {
            unreachable!("the discretisation was just cached")
        };
        d.step(&self.z, self.gust_velocity, &mut self.scratch);
        if !self.scratch.iter().all(|v| v.is_finite()) {
            return Err(Failure::new(
                TsStatus::TS_ERR_NUMERICAL,
                format!(
                    "the response overflows at t = {} s (V = {} m/s); state left unchanged",
                    self.time + dt,
                    self.airspeed
                ),
            ));
        }
        std::mem::swap(&mut self.z, &mut self.scratch);
        self.time += dt;
        Ok(())
    }

    fn output(&mut self, name: &str) -> Result<f64, Failure> {
        self.ensure_built()?;
        let r = &self.built.response;
        match name {
            "tip_deflection" => Ok(r.tip_deflection(&self.z)),
            "tip_twist" => Ok(r.tip_twist(&self.z)),
            "time" => Ok(self.time),
            "min_steering_radius" => {
                Ok(min_steering_radius_of(&self.design, self.settings.span)
                    .unwrap_or(f64::INFINITY))
            }
            _ => Err(Failure::new(
                TsStatus::TS_ERR_UNKNOWN_NAME,
                format!(
                    "unknown output \"{name}\" (known: tip_deflection, tip_twist, time, \
                     min_steering_radius)"
                ),
            )),
        }
    }
}

const PARAMETER_NAMES: &str = "T0_deg, T1_deg, airspeed, air_density, terms, gauss_points, \
     v_max, span, chord, ply_thickness, E1, E2, G12, nu12, density, damping_required, \
     gust_velocity, lift_slope, tip_loss_exponent, eccentricity, pitch_damping";

fn unknown_parameter(name: &str) -> Failure {
    Failure::new(
        TsStatus::TS_ERR_UNKNOWN_NAME,
        format!("unknown parameter \"{name}\" (known: {PARAMETER_NAMES})"),
    )
}

// ---------------------------------------------------------------------------------------------
// Exports.

/// The library version as a static NUL-terminated string "MAJOR.MINOR.PATCH"; never NULL.
#[no_mangle]
pub extern "C" fn ts_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// The message of the most recent failed call on the calling thread ("" if none), as a
/// NUL-terminated string owned by the library. Successful calls do not clear it. The pointer
/// stays valid until the next failing call on the same thread; copy it to keep it. Never NULL.
#[no_mangle]
pub extern "C" fn ts_last_error_message() -> *const c_char {
    static EMPTY: &[u8] = b"\0";
    LAST_ERROR
        .try_with(|e| e.try_borrow().map(|s| s.as_ptr()).ok())
        .ok()
        .flatten()
        .unwrap_or(EMPTY.as_ptr().cast())
}

/// A new model: the paper's plate (docs/model.md section 1) with the C1 layup [0/-45/45]s,
/// T0 = T1 = 0, default settings (12 spanwise terms, 64 Gauss points, v_max 150 m/s), airspeed 0,
/// gust velocity 0 and the state at rest. Returns NULL on failure (see ts_last_error_message).
/// Free it with ts_model_free.
#[no_mangle]
pub extern "C" fn ts_model_new() -> *mut TsModel {
    boundary("ts_model_new", std::ptr::null_mut(), || {
        Ok(Box::into_raw(Box::new(TsModel::new()?)))
    })
    .0
}

/// Frees a model; NULL is a no-op.
///
/// # Safety
/// `model` is NULL or a pointer from ts_model_new that has not been freed.
#[no_mangle]
pub unsafe extern "C" fn ts_model_free(model: *mut TsModel) {
    let _ = boundary("ts_model_free", (), || {
        if !model.is_null() {
            drop(Box::from_raw(model));
        }
        Ok(())
    });
}

/// Sets a named parameter. Names, units and admissible values:
///
/// - `T0_deg`, `T1_deg`: tow angles at root and tip (deg), in [-360, 360];
/// - `airspeed`: current airspeed V (m/s), >= 0 (used by ts_model_step and the margin);
/// - `gust_velocity`: upward vertical gust velocity w_g (m/s) held over each step, finite;
/// - `air_density` (kg/m^3), `span`, `chord`, `ply_thickness` (m), `E1`, `E2`, `G12` (Pa),
///   `density` (kg/m^3), `lift_slope` (1/rad), `tip_loss_exponent`, `v_max` (analysis ceiling,
///   m/s), `nu12` (with nu12^2 < E1/E2), `eccentricity` (chords), `pitch_damping`: each within
///   the accepted range of the model (docs/model.md section 11, for example span in [0.05, 10] m,
///   air_density in [1e-3, 10] kg/m^3, v_max in [0.1, 400] m/s); a value outside is rejected with
///   a message naming it and the range;
/// - `damping_required`: in [0, 0.5];
/// - `terms`: spanwise terms M, a whole number in [1, 30] (the state has 4M entries; changing it
///   resets the state to zero); `gauss_points`: a whole number in [terms + 2, 1024].
///
/// Each value is checked against its range at once. Changing anything but airspeed and
/// gust_velocity marks the model for a rebuild, done once by the next call that needs it
/// (ts_model_evaluate, ts_model_step, ts_model_state_matrix, ts_model_matrix,
/// ts_model_reset_tip_deflection, ts_model_get_output, ts_model_get_state), however many values
/// were set before it; the state is kept (in physical coordinates). If the values in range
/// cannot be modelled together, that call returns TS_ERR_INVALID_VALUE or TS_ERR_NUMERICAL and
/// the values stay set: set them back to recover.
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_UNKNOWN_NAME, TS_ERR_INVALID_VALUE or
/// TS_ERR_PANIC; on error the model is unchanged.
///
/// # Safety
/// `model` is NULL or a live model; `name` is NULL or a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn ts_model_set_parameter(
    model: *mut TsModel,
    name: *const c_char,
    value: f64,
) -> c_int {
    status("ts_model_set_parameter", || {
        let m = model_mut(model)?;
        let name = name_str(name)?;
        m.set_parameter(name, value)
    })
}

/// Reads a named parameter (the names of ts_model_set_parameter) into `*out`.
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_UNKNOWN_NAME or TS_ERR_PANIC.
///
/// # Safety
/// `model` is NULL or a live model; `name` is NULL or a NUL-terminated string; `out` is NULL or
/// valid for one write.
#[no_mangle]
pub unsafe extern "C" fn ts_model_get_parameter(
    model: *const TsModel,
    name: *const c_char,
    out: *mut f64,
) -> c_int {
    status("ts_model_get_parameter", || {
        let m = model_ref(model)?;
        let name = name_str(name)?;
        let out = out_slice(out, 1, 1)?;
        out[0] = m.get_parameter(name)?;
        Ok(())
    })
}

/// Sets the layup: the symmetric laminate's half stack, `n_plies` ply angles in degrees from the
/// outer ply to the mid-plane (each in [-360, 360], 1 to 1000 plies). The tow angles T0, T1 are
/// kept. The model is rebuilt when next needed, as after ts_model_set_parameter.
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_INVALID_VALUE or TS_ERR_PANIC; on error the
/// model is unchanged.
///
/// # Safety
/// `model` is NULL or a live model; `half_stack_deg` is NULL or valid for `n_plies` reads.
#[no_mangle]
pub unsafe extern "C" fn ts_model_set_layup(
    model: *mut TsModel,
    half_stack_deg: *const f64,
    n_plies: usize,
) -> c_int {
    status("ts_model_set_layup", || {
        let m = model_mut(model)?;
        if half_stack_deg.is_null() {
            return Err(null("half_stack_deg"));
        }
        if !(1..=towsteer_core::laminate::MAX_PLIES).contains(&n_plies) {
            return Err(Failure::invalid(format!(
                "n_plies must lie in [1, {}], got {n_plies}",
                towsteer_core::laminate::MAX_PLIES
            )));
        }
        let plies = std::slice::from_raw_parts(half_stack_deg, n_plies).to_vec();
        let d = Design::new(plies, m.design.t0, m.design.t1);
        d.validate().map_err(|e| Failure::invalid(e.to_string()))?;
        m.stage(m.settings.clone(), d);
        Ok(())
    })
}

/// Copies the half stack (deg) into `out` (capacity `len`) and its length into `*n_plies`.
/// When `len` is too small, `*n_plies` is still set and TS_ERR_BUFFER_TOO_SMALL returned.
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_BUFFER_TOO_SMALL or TS_ERR_PANIC.
///
/// # Safety
/// `model` is NULL or a live model; `out` is NULL or valid for `len` writes; `n_plies` is NULL or
/// valid for one write.
#[no_mangle]
pub unsafe extern "C" fn ts_model_get_layup(
    model: *const TsModel,
    out: *mut f64,
    len: usize,
    n_plies: *mut usize,
) -> c_int {
    status("ts_model_get_layup", || {
        let m = model_ref(model)?;
        let n_plies = n_plies.as_mut().ok_or_else(|| null("n_plies"))?;
        let layup = &m.design.layup;
        *n_plies = layup.len();
        out_slice(out, len, layup.len())?.copy_from_slice(layup);
        Ok(())
    })
}

/// Dimension 2n = 4M of the state [q; q'] (0 if `model` is NULL).
///
/// # Safety
/// `model` is NULL or a live model.
#[no_mangle]
pub unsafe extern "C" fn ts_model_state_dim(model: *const TsModel) -> usize {
    boundary(
        "ts_model_state_dim",
        0,
        || Ok(model_ref(model)?.state_dim()),
    )
    .0
}

/// Writes the state matrix S(V) = [0, I; -A^-1 (rho V^2 C + E), -rho V A^-1 B] (paper Eq. 20)
/// of the state [q; q'] at `airspeed` (m/s, >= 0) to `out`, row-major, (2n)^2 doubles
/// (2n = ts_model_state_dim). Does not change the model's current airspeed.
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_BUFFER_TOO_SMALL, TS_ERR_INVALID_VALUE (an
/// airspeed that is negative or not finite, or so large that S(V) overflows: about 1e150 m/s
/// and above), TS_ERR_INVALID_VALUE or TS_ERR_NUMERICAL from a deferred rebuild that fails (the values set cannot be modelled, see
/// ts_model_set_parameter), or
/// TS_ERR_PANIC. On error `out` is not written.
///
/// # Safety
/// `model` is NULL or a live model; `out` is NULL or valid for `len` writes.
#[no_mangle]
pub unsafe extern "C" fn ts_model_state_matrix(
    model: *mut TsModel,
    airspeed: f64,
    out: *mut f64,
    len: usize,
) -> c_int {
    status("ts_model_state_matrix", || {
        let m = model_mut(model)?;
        let v = non_negative("airspeed", airspeed)?;
        let n = m.state_dim();
        let out = out_slice(out, len, n * n)?;
        m.ensure_built()?;
        let s = m.built.system.state_matrix(v);
        if let Some(bad) = (0..n * n)
            .map(|k| s[(k / n, k % n)])
            .find(|x| !x.is_finite())
        {
            return Err(Failure::invalid(format!(
                "airspeed {v:e} m/s is out of range: S(V) has the non-finite entry {bad} \
                 (rho V^2 overflows a double); out is not written"
            )));
        }
        for i in 0..n {
            for j in 0..n {
                out[i * n + j] = s[(i, j)];
            }
        }
        Ok(())
    })
}

/// Writes one of the matrices A, B, C, E (`which`, a TsMatrix value) of the current design to
/// `out`, row-major, n^2 doubles (n = ts_model_state_dim / 2).
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_UNKNOWN_NAME (another `which`),
/// TS_ERR_BUFFER_TOO_SMALL, TS_ERR_INVALID_VALUE or TS_ERR_NUMERICAL from a deferred rebuild that fails (the values set cannot be modelled, see
/// ts_model_set_parameter), or
/// TS_ERR_PANIC.
///
/// # Safety
/// `model` is NULL or a live model; `out` is NULL or valid for `len` writes.
#[no_mangle]
pub unsafe extern "C" fn ts_model_matrix(
    model: *const TsModel,
    which: c_int,
    out: *mut f64,
    len: usize,
) -> c_int {
    status("ts_model_matrix", || {
        // The model may complete a deferred rebuild (logically const; see TsModel).
        let m = model_mut(model.cast_mut())?;
        m.ensure_built()?;
        let sys = &m.built.system;
        let mat = match which {
            0 => sys.mass(),
            1 => sys.aero_damping(),
            2 => sys.aero_stiffness(),
            3 => sys.stiffness(),
            _ => {
                return Err(Failure::new(
                    TsStatus::TS_ERR_UNKNOWN_NAME,
                    format!("unknown matrix {which} (known: TS_MATRIX_A .. TS_MATRIX_E = 0..3)"),
                ))
            }
        };
        let n = sys.dofs();
        let out = out_slice(out, len, n * n)?;
        for i in 0..n {
            for j in 0..n {
                out[i * n + j] = mat[(i, j)];
            }
        }
        Ok(())
    })
}

/// Flutter speed and frequency, divergence and instability speeds below v_max, and at the
/// current airspeed the stability margin (smallest damping ratio, growth rate, frequencies of
/// the roots of S(V)); see TsStability.
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_NUMERICAL (an eigenvalue computation failed),
/// TS_ERR_INVALID_VALUE or TS_ERR_NUMERICAL from a deferred rebuild that fails (the values set cannot be modelled, see
/// ts_model_set_parameter), or TS_ERR_PANIC. On error
/// `*out` is not written.
///
/// # Safety
/// `model` is NULL or a live model; `out` is NULL or valid for one write.
#[no_mangle]
pub unsafe extern "C" fn ts_model_evaluate(model: *mut TsModel, out: *mut TsStability) -> c_int {
    status("ts_model_evaluate", || {
        let m = model_mut(model)?;
        if out.is_null() {
            return Err(null("out"));
        }
        let r = m.evaluate()?;
        out.write(r);
        Ok(())
    })
}

/// Resets the time response: state at rest (q = q' = 0), time 0.
///
/// Returns TS_OK, TS_ERR_NULL_POINTER or TS_ERR_PANIC.
///
/// # Safety
/// `model` is NULL or a live model.
#[no_mangle]
pub unsafe extern "C" fn ts_model_reset(model: *mut TsModel) -> c_int {
    status("ts_model_reset", || {
        let m = model_mut(model)?;
        m.z.iter_mut().for_each(|v| *v = 0.0);
        m.time = 0.0;
        Ok(())
    })
}

/// Resets the time response to rest (q' = 0, time 0) in the static shape of a point load at the
/// tip, on the reference axis, scaled to give the tip deflection `tip_deflection` (m, positive
/// down): q = w_tip E^-1 F / (F^T E^-1 F). The shape includes the bend-twist coupling twist.
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_INVALID_VALUE (a tip deflection that is not
/// finite, or so large that the state overflows), TS_ERR_INVALID_VALUE or TS_ERR_NUMERICAL from
/// a deferred rebuild that fails (the values set cannot be modelled, see
/// ts_model_set_parameter), or TS_ERR_PANIC. On error the state is unchanged.
///
/// # Safety
/// `model` is NULL or a live model.
#[no_mangle]
pub unsafe extern "C" fn ts_model_reset_tip_deflection(
    model: *mut TsModel,
    tip_deflection: f64,
) -> c_int {
    status("ts_model_reset_tip_deflection", || {
        let m = model_mut(model)?;
        let w = finite("tip_deflection", tip_deflection)?;
        m.ensure_built()?;
        let z = m.built.response.static_tip_state(w);
        if let Some(bad) = z.iter().find(|x| !x.is_finite()) {
            return Err(Failure::invalid(format!(
                "tip_deflection {w:e} m is out of range: the static state it scales has the \
                 non-finite entry {bad}; the state is unchanged"
            )));
        }
        m.z = z;
        m.time = 0.0;
        Ok(())
    })
}

/// Advances the time response by `dt` (s, positive) at the current airspeed with the gust
/// velocity held constant over the step. Exact for the linear system (zero-order hold: one
/// matrix exponential, recomputed only when the airspeed, dt or the model change; then one
/// dense mat-vec per step, no allocation). State components below 1e-150 (in the balanced
/// modal coordinates, of the order of m/s) are flushed to zero after each step: far below any
/// physical motion, and it keeps the cost of a step independent of how far a free response has
/// decayed (subnormal numbers are about 100 times slower).
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_INVALID_VALUE (`dt` not positive and finite),
/// TS_ERR_NUMERICAL (the discretisation or the response overflows; the state is then
/// unchanged), TS_ERR_INVALID_VALUE or TS_ERR_NUMERICAL from a deferred rebuild that fails (the values set cannot be modelled, see
/// ts_model_set_parameter), or TS_ERR_PANIC.
///
/// # Safety
/// `model` is NULL or a live model.
#[no_mangle]
pub unsafe extern "C" fn ts_model_step(model: *mut TsModel, dt: f64) -> c_int {
    status("ts_model_step", || model_mut(model)?.step(dt))
}

/// Reads a named output of the time response into `*out`: `tip_deflection` (m, positive down,
/// at the reference axis y = c/2), `tip_twist` (rad, nose up), `time` (s since the last reset),
/// or of the design: `min_steering_radius` (m, the smallest radius of curvature of any fibre,
/// +INFINITY for straight fibres; also in TsStability).
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_UNKNOWN_NAME, TS_ERR_INVALID_VALUE or
/// TS_ERR_NUMERICAL from a deferred rebuild that fails (the values set cannot be modelled, see
/// ts_model_set_parameter), or TS_ERR_PANIC.
///
/// # Safety
/// `model` is NULL or a live model; `name` is NULL or a NUL-terminated string; `out` is NULL or
/// valid for one write.
#[no_mangle]
pub unsafe extern "C" fn ts_model_get_output(
    model: *const TsModel,
    name: *const c_char,
    out: *mut f64,
) -> c_int {
    status("ts_model_get_output", || {
        let m = model_mut(model.cast_mut())?;
        let name = name_str(name)?;
        let out = out_slice(out, 1, 1)?;
        out[0] = m.output(name)?;
        Ok(())
    })
}

/// Writes the physical state [q; q'] of the time response (ts_model_state_dim doubles).
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_BUFFER_TOO_SMALL, TS_ERR_INVALID_VALUE or
/// TS_ERR_NUMERICAL from a deferred rebuild that fails (the values set cannot be modelled, see
/// ts_model_set_parameter), or TS_ERR_PANIC.
///
/// # Safety
/// `model` is NULL or a live model; `out` is NULL or valid for `len` writes.
#[no_mangle]
pub unsafe extern "C" fn ts_model_get_state(
    model: *const TsModel,
    out: *mut f64,
    len: usize,
) -> c_int {
    status("ts_model_get_state", || {
        let m = model_mut(model.cast_mut())?;
        m.ensure_built()?;
        let out = out_slice(out, len, m.z.len())?;
        out.copy_from_slice(&m.built.response.to_physical(&m.z));
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use towsteer_core::PlateModel;

    #[test]
    fn version_macros_match_the_package_version() {
        let v =
            format!("{TOWSTEER_VERSION_MAJOR}.{TOWSTEER_VERSION_MINOR}.{TOWSTEER_VERSION_PATCH}");
        assert_eq!(v, env!("CARGO_PKG_VERSION"));
        let c = unsafe { CStr::from_ptr(ts_version()) };
        assert_eq!(c.to_str().unwrap(), v);
    }

    fn set(m: *mut TsModel, name: &str, v: f64) -> c_int {
        let name = CString::new(name).unwrap();
        unsafe { ts_model_set_parameter(m, name.as_ptr(), v) }
    }

    fn output(m: *mut TsModel, name: &str) -> f64 {
        let name = CString::new(name).unwrap();
        let mut v = f64::NAN;
        assert_eq!(unsafe { ts_model_get_output(m, name.as_ptr(), &mut v) }, 0);
        v
    }

    fn last_error() -> String {
        unsafe { CStr::from_ptr(ts_last_error_message()) }
            .to_string_lossy()
            .into_owned()
    }

    /// Issue 18: S(V) at V >= 1e154 overflowed (rho V^2) and was returned with TS_OK.
    #[test]
    fn state_matrix_rejects_an_airspeed_whose_matrix_overflows() {
        let m = ts_model_new();
        let n = unsafe { ts_model_state_dim(m) };
        let mut out = vec![0.5; n * n];
        let code = unsafe { ts_model_state_matrix(m, 1e154, out.as_mut_ptr(), out.len()) };
        assert_eq!(code, TsStatus::TS_ERR_INVALID_VALUE as c_int);
        let msg = last_error();
        assert!(msg.contains("airspeed 1e154 m/s is out of range"), "{msg}");
        assert!(out.iter().all(|&v| v == 0.5), "out was written on error");
        let code = unsafe { ts_model_state_matrix(m, 100.0, out.as_mut_ptr(), out.len()) };
        assert_eq!(code, 0);
        assert!(out.iter().all(|v| v.is_finite()));
        unsafe { ts_model_free(m) };
    }

    /// Issue 18: ts_model_reset_tip_deflection(1e308) returned TS_OK with an infinite state.
    #[test]
    fn reset_tip_deflection_rejects_a_value_whose_state_overflows() {
        let m = ts_model_new();
        assert_eq!(unsafe { ts_model_reset_tip_deflection(m, 1e-3) }, 0);
        let code = unsafe { ts_model_reset_tip_deflection(m, 1e308) };
        assert_eq!(code, TsStatus::TS_ERR_INVALID_VALUE as c_int);
        let msg = last_error();
        assert!(
            msg.contains("tip_deflection 1e308 m is out of range"),
            "{msg}"
        );
        assert!((output(m, "tip_deflection") - 1e-3).abs() < 1e-15);
        let n = unsafe { ts_model_state_dim(m) };
        let mut x = vec![0.0; n];
        assert_eq!(unsafe { ts_model_get_state(m, x.as_mut_ptr(), n) }, 0);
        assert!(x.iter().all(|v| v.is_finite()));
        unsafe { ts_model_free(m) };
    }

    /// Issue 18: each set_parameter rebuilt the whole model, so T0 then T1 built it twice.
    #[test]
    fn setting_several_parameters_builds_the_model_once() {
        let m = ts_model_new();
        let before = unsafe { (*m).builds };
        assert_eq!(set(m, "T0_deg", -13.84), 0);
        assert_eq!(set(m, "T1_deg", 62.83), 0);
        assert_eq!(set(m, "airspeed", 30.0), 0);
        assert_eq!(
            unsafe { (*m).builds },
            before,
            "set_parameter built the model"
        );
        let mut s = unsafe { std::mem::zeroed::<TsStability>() };
        assert_eq!(unsafe { ts_model_evaluate(m, &mut s) }, 0);
        assert_eq!(unsafe { (*m).builds }, before + 1);
        assert_eq!(unsafe { ts_model_evaluate(m, &mut s) }, 0);
        assert_eq!(unsafe { (*m).builds }, before + 1);
        // The same digits as an eager build of the same design.
        let core = PlateModel::new(Settings::default())
            .unwrap()
            .analyse(&Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83))
            .unwrap();
        assert_eq!(
            s.flutter_speed,
            core.flutter.map_or(f64::INFINITY, |f| f.speed)
        );
        // A rejected value is still rejected at once, and changes nothing.
        assert_eq!(
            set(m, "span", -1.0),
            TsStatus::TS_ERR_INVALID_VALUE as c_int
        );
        assert_eq!(unsafe { (*m).builds }, before + 1);
        unsafe { ts_model_free(m) };
    }

    /// The deferred rebuild carries the state over in physical coordinates, as the eager one
    /// did, and a change of `terms` resets it (and the dimension follows at once).
    #[test]
    fn deferred_rebuild_keeps_the_physical_state() {
        let m = ts_model_new();
        assert_eq!(unsafe { ts_model_reset_tip_deflection(m, 2e-3) }, 0);
        let n = unsafe { ts_model_state_dim(m) };
        let mut x0 = vec![0.0; n];
        assert_eq!(unsafe { ts_model_get_state(m, x0.as_mut_ptr(), n) }, 0);
        assert_eq!(set(m, "T0_deg", 10.0), 0);
        let mut x1 = vec![0.0; n];
        assert_eq!(unsafe { ts_model_get_state(m, x1.as_mut_ptr(), n) }, 0);
        let scale = x0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in x0.iter().zip(&x1) {
            assert!((a - b).abs() <= 1e-8 * scale, "{a} {b}");
        }
        assert_eq!(set(m, "terms", 6.0), 0);
        assert_eq!(unsafe { ts_model_state_dim(m) }, 24);
        assert_eq!(output(m, "tip_deflection"), 0.0);
        unsafe { ts_model_free(m) };
    }

    /// Issue 18: set_parameter returned TS_ERR_NUMERICAL (density 1e-300 passed its check and
    /// the modal problem failed), a code its documentation did not list. It now only checks
    /// values, against the model's accepted ranges (docs/model.md section 11), and answers with
    /// the codes it documents; the build is left to the call that needs it.
    #[test]
    fn set_parameter_returns_only_the_codes_it_documents() {
        let m = ts_model_new();
        let code = set(m, "density", 1e-300);
        assert_eq!(code, TsStatus::TS_ERR_INVALID_VALUE as c_int);
        assert!(last_error().contains("density"), "{}", last_error());
        // The value was refused, so the model is the one before.
        let mut st = unsafe { std::mem::zeroed::<TsStability>() };
        assert_eq!(unsafe { ts_model_evaluate(m, &mut st) }, 0);
        assert!((st.flutter_speed - 31.149).abs() < 0.02);
        unsafe { ts_model_free(m) };
    }

    #[test]
    fn a_panic_becomes_a_status_and_a_message() {
        let code = status("ts_test", || panic!("boom"));
        assert_eq!(code, TsStatus::TS_ERR_PANIC as c_int);
        let msg = unsafe { CStr::from_ptr(ts_last_error_message()) };
        assert_eq!(
            msg.to_str().unwrap(),
            "ts_test: internal error (panic): boom"
        );
    }
}
