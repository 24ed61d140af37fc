//! The `ts_*` functions of the C API (the header `include/towsteer.h` is generated from their
//! declarations and doc comments).

use std::ffi::{c_char, c_int};

use towsteer_core::Design;

use crate::boundary::*;
use crate::{TsModel, TsStability, TsStatus};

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
///   a message naming it and the range. The bounds that involve the layup and the design
///   (docs/model.md section 11: laminate thickness at most 0.1 chord, mass ratio
///   4 rho_m h / (pi rho c) at least 5, and at v_max an aerodynamic stiffness ratio
///   pi rho v_max^2 / (m omega_1^2) at most 1e4, with m the mass per unit span and omega_1 the
///   first natural frequency) are checked by the call that next builds or analyses the model,
///   which then returns TS_ERR_INVALID_VALUE with the message;
/// - `damping_required`: in [0, 0.5];
/// - `terms`: spanwise terms M, a whole number in [1, 20]; `chord_terms`: chordwise terms N, a
///   whole number in [2, 12] (2, the default, is the paper's chordwise-rigid plate; more add
///   chordwise bending, docs/model.md section 15); the model has n = N M generalised
///   coordinates and the state 2n entries (4n with the unsteady model); changing either resets
///   the state to zero; `gauss_points`: a whole number in [terms + 2, 1024];
/// - `aero_model`: the aerodynamic model, 0 (the default) for the paper's quasi-steady strip
///   theory or 1 for Theodorsen's unsteady strip theory in finite-state form (R. T. Jones' two
///   lag states per generalised coordinate, docs/model.md section 12); any other value is
///   rejected. With 1: ts_model_state_dim is 4n and the state is
///   [Omega r; r'; Omega y1; Omega y2] (see ts_model_state_matrix); changing it resets the state
///   to zero; ts_model_evaluate reports the unsteady flutter, divergence and instability speeds
///   and the margin at the current airspeed over the roots of the augmented matrix; the flutter
///   margins (the hump and speed-at-damping outputs of ts_model_get_output) are the unsteady
///   model's (docs/model.md section 12); ts_model_step refuses a gust_velocity other than 0
///   (a gust input for the unsteady model is not provided yet); ts_model_matrix gives A and E
///   but refuses the quasi-steady B and C.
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
        if !(1..=towsteer_core::structure::laminate::MAX_PLIES).contains(&n_plies) {
            return Err(Failure::invalid(format!(
                "n_plies must lie in [1, {}], got {n_plies}",
                towsteer_core::structure::laminate::MAX_PLIES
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

/// Dimension 2n of the state [q; q'] (n = N M generalised coordinates, 2M for the
/// chordwise-rigid plate), or with `aero_model` 1 4n of the state
/// [Omega r; r'; Omega y1; Omega y2] with the lag states (0 if `model` is NULL).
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
/// With `aero_model` 1 it is instead the (4n)^2 finite-state matrix of the unsteady model
/// (docs/model.md section 12) for its state [Omega r; r'; Omega y1; Omega y2] (4n =
/// ts_model_state_dim): r the in-vacuo modal coordinates (q = Phi r, Phi mass-normalised),
/// Omega the diagonal of the natural circular frequencies, y1, y2 R. T. Jones' lag states of
/// each coordinate (y_j' = r - b_j V / b y_j). ts_model_step advances exactly this system and
/// ts_model_get_state returns the state in these coordinates.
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
        let s: Vec<f64> = match &m.built.unsteady {
            None => {
                let s = m.built.system.state_matrix(v);
                (0..n * n).map(|k| s[(k / n, k % n)]).collect()
            }
            Some(u) => u.state_matrix(v),
        };
        if let Some(bad) = s.iter().find(|x| !x.is_finite()) {
            return Err(Failure::invalid(format!(
                "airspeed {v:e} m/s is out of range: S(V) has the non-finite entry {bad} \
                 (rho V^2 overflows a double); out is not written"
            )));
        }
        out.copy_from_slice(&s);
        Ok(())
    })
}

/// Writes one of the matrices A, B, C, E (`which`, a TsMatrix value) of the current design to
/// `out`, row-major, n^2 doubles (n = N M: ts_model_state_dim / 2, or / 4 with `aero_model` 1).
/// B and C are the quasi-steady aerodynamic matrices: with `aero_model` 1, which does not use
/// them, TS_MATRIX_B and TS_MATRIX_C return TS_ERR_INVALID_VALUE (the unsteady aerodynamics
/// are in ts_model_state_matrix); A and E, the structure, are given with either model.
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_UNKNOWN_NAME (another `which`),
/// TS_ERR_BUFFER_TOO_SMALL, TS_ERR_INVALID_VALUE (B or C with `aero_model` 1),
/// TS_ERR_INVALID_VALUE or TS_ERR_NUMERICAL from a deferred rebuild that fails (the values set cannot be modelled, see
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
        if m.built.unsteady.is_some() && matches!(which, 1 | 2) {
            return Err(Failure::invalid(format!(
                "matrix {which} ({}) is a quasi-steady aerodynamic matrix, which aero_model 1 \
                 (unsteady) does not use: its aerodynamics are in ts_model_state_matrix",
                if which == 1 {
                    "TS_MATRIX_B"
                } else {
                    "TS_MATRIX_C"
                }
            )));
        }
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

/// Resets the time response: state at rest (q = q' = 0, and the lag states 0 with
/// `aero_model` 1), time 0.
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
/// With `aero_model` 1 the lag states start at 0.
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_INVALID_VALUE (a tip deflection that is not
/// finite or not within [-span, span], the range of the FMU's `W0`, beyond which a linear plate
/// model means nothing), TS_ERR_INVALID_VALUE or TS_ERR_NUMERICAL from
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
        let span = m.settings.span;
        if w.abs() > span {
            return Err(Failure::invalid(format!(
                "tip_deflection {w:e} m is out of range: it must lie in [-{span}, {span}] m \
                 (the span); the state is unchanged"
            )));
        }
        let z = m.built.static_tip_state(w);
        if !crate::model::within_state_limit(&z) {
            return Err(Failure::invalid(format!(
                "tip_deflection {w:e} m is out of range: the static state it scales exceeds \
                 {:e}; the state is unchanged",
                crate::model::STATE_LIMIT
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
/// decayed (subnormal numbers are about 100 times slower). With `aero_model` 1 it advances the
/// augmented state of ts_model_state_matrix, lag states included, in the same way; a gust input
/// for the unsteady model is not provided yet, so a gust_velocity other than 0 is then refused
/// (TS_ERR_INVALID_VALUE, state unchanged).
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_INVALID_VALUE (`dt` not positive and finite, or a
/// gust_velocity other than 0 with `aero_model` 1),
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
/// at the reference axis y = c/2), `tip_twist` (rad, nose up), the root loads at the current
/// state, airspeed and gust velocity, by force summation of the model's distributed lift and
/// inertial loads (docs/model.md section 13): `root_shear` (N, positive up),
/// `root_bending_moment` (N m, positive tip up) and `root_torque` (N m about the mid-chord axis,
/// positive nose up; not provided with `aero_model` 1: TS_ERR_INVALID_VALUE), `time` (s since
/// the last reset),
/// or of the design: `min_steering_radius` (m, the smallest radius of curvature of any fibre,
/// +INFINITY for straight fibres; also in TsStability), `unconverged_modes_unstable_below`
/// (m/s: when the first instability of ts_model_evaluate is in a mode not converged in M, i.e.
/// its speed moves by more than 1 % or its frequency by more than 5 %, or it vanishes, with
/// M + 4 spanwise terms, that instability speed, which is still the one reported; NAN when it
/// is converged or there is no instability below v_max; ts_model_warning gives the text), and
/// the flutter margins (docs/model.md section 6, "Flutter margins"; computed on first request,
/// about 35 ms): `hump_margin` (the least damping ratio to which a branch falls back after having
/// risen, below the instability speed; NAN when no branch has such a dip), `hump_speed` (m/s)
/// and `hump_frequency_hz` (Hz) where it occurs (NAN when none), and `speed_at_damping_0.005`,
/// `speed_at_damping_0.01`, `speed_at_damping_0.03` (m/s: the instability speed at that required
/// damping ratio; +INFINITY when none below v_max). With `aero_model` 1 the flutter margins are
/// those of the unsteady model (the same definitions on its finite-state roots, docs/model.md
/// section 12, about 90 ms); the tip outputs are those of its state.
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_UNKNOWN_NAME, TS_ERR_INVALID_VALUE (a root load
/// with `aero_model` 1), TS_ERR_INVALID_VALUE or TS_ERR_NUMERICAL from a deferred rebuild that
/// fails (the values set cannot be modelled, see ts_model_set_parameter), or TS_ERR_PANIC.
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

/// Writes the warning of the stability analysis of ts_model_evaluate, as a NUL-terminated string,
/// into `out` (capacity `len` bytes), and its size including the NUL into `*needed`: the empty
/// string when there is nothing to warn about, else a sentence that names the instability speed
/// and frequency and the speeds at both M, when the first instability is in a mode not converged
/// in M (see the output `unconverged_modes_unstable_below`). When `len` is too small, `*needed` is
/// still set, `out` is not written and TS_ERR_BUFFER_TOO_SMALL returned; 512 bytes always
/// suffice.
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_BUFFER_TOO_SMALL, TS_ERR_NUMERICAL (an eigenvalue
/// computation failed), TS_ERR_INVALID_VALUE or TS_ERR_NUMERICAL from a deferred rebuild that
/// fails (the values set cannot be modelled, see ts_model_set_parameter), or TS_ERR_PANIC.
///
/// # Safety
/// `model` is NULL or a live model; `out` is NULL or valid for `len` writes; `needed` is NULL
/// or valid for one write.
#[no_mangle]
pub unsafe extern "C" fn ts_model_warning(
    model: *const TsModel,
    out: *mut c_char,
    len: usize,
    needed: *mut usize,
) -> c_int {
    status("ts_model_warning", || {
        // The model may complete a deferred rebuild and the analysis (logically const).
        let m = model_mut(model.cast_mut())?;
        let needed = needed.as_mut().ok_or_else(|| null("needed"))?;
        let text = m
            .analysis()?
            .warning()
            .unwrap_or_default()
            .replace('\0', " ");
        *needed = text.len() + 1;
        if out.is_null() {
            return Err(null("out"));
        }
        if len < *needed {
            return Err(Failure::new(
                TsStatus::TS_ERR_BUFFER_TOO_SMALL,
                format!("out holds {len} bytes but the warning needs {}", *needed),
            ));
        }
        let out = std::slice::from_raw_parts_mut(out.cast::<u8>(), *needed);
        out[..text.len()].copy_from_slice(text.as_bytes());
        out[text.len()] = 0;
        Ok(())
    })
}

/// Writes the physical state [q; q'] of the time response (ts_model_state_dim doubles). With
/// `aero_model` 1 it writes the 4n state [Omega r; r'; Omega y1; Omega y2] in the coordinates
/// of ts_model_state_matrix (the in-vacuo modal coordinates of the unsteady model), so that
/// its derivative is that matrix times it.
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
        if m.built.unsteady.is_some() {
            out.copy_from_slice(&m.z);
        } else {
            out.copy_from_slice(&m.built.response.to_physical(&m.z));
        }
        Ok(())
    })
}
