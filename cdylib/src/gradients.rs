//! `ts_model_gradients`: the design gradients of the current design (the core's
//! `PlateModel::gradients`, docs/model.md section 14) with respect to its tow angles.

use std::ffi::c_int;

use towsteer_core::Aerodynamics;

use crate::boundary::*;
use crate::TsModel;

/// Number of outputs of ts_model_gradients (its gradient array holds two doubles per output).
pub const TS_GRADIENT_OUTPUTS: usize = 6;

/// The outputs of ts_model_gradients, in the order of its arrays (the JSON keys of
/// `towsteer analyse --json`).
#[repr(C)]
#[allow(non_camel_case_types, clippy::upper_case_acronyms)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TsGradientOutput {
    /// Flutter speed (m/s), at the required damping ratio `damping_required`.
    TS_GRADIENT_FLUTTER_SPEED = 0,
    /// Divergence speed (m/s).
    TS_GRADIENT_DIVERGENCE_SPEED = 1,
    /// Instability speed min(flutter, divergence) (m/s).
    TS_GRADIENT_INSTABILITY_SPEED = 2,
    /// Instability speed (m/s) at the required damping ratio given to ts_model_gradients.
    TS_GRADIENT_SPEED_AT_DAMPING = 3,
    /// Hump margin: the least damping ratio of a branch dip below the instability speed.
    TS_GRADIENT_HUMP_MARGIN = 4,
    /// Smallest steering radius of any fibre (m).
    TS_GRADIENT_MIN_STEERING_RADIUS = 5,
}

/// Writes the analytic gradients of the current design's outputs (TsGradientOutput) with
/// respect to its tow angles: `out[2 o]` = d(output o) / d T0_deg and `out[2 o + 1]` =
/// d(output o) / d T1_deg, per degree (the plies share T0 and T1), 2 * TS_GRADIENT_OUTPUTS
/// doubles. `damping_ratio` (in [0, 0.5]) is the required damping ratio of
/// TS_GRADIENT_SPEED_AT_DAMPING. Both entries of an output are NAN where it is not
/// differentiable near the design: it has no value (no instability below v_max, no dip, straight
/// fibres), or, to first order, a point where it is not differentiable (the critical branch
/// switching, a hump tangency or knife edge, flutter and divergence exchanging, the steering
/// radius passing to another ply) lies within 0.05 degrees of the design (docs/model.md
/// section 14). `values`, when not NULL, receives TS_GRADIENT_OUTPUTS doubles: the outputs'
/// values, speeds +INFINITY when none below v_max (as in TsStability), the hump margin NAN when
/// no branch dips, the steering radius +INFINITY for straight fibres. The gradients are those of
/// the quasi-steady model: with `aero_model` 1 the call returns TS_ERR_INVALID_VALUE. It costs
/// about 50 ms at M = 12 (two analyses and two tracked V-g grids).
///
/// Returns TS_OK, TS_ERR_NULL_POINTER, TS_ERR_BUFFER_TOO_SMALL, TS_ERR_INVALID_VALUE (a
/// damping ratio outside [0, 0.5], or `aero_model` 1), TS_ERR_NUMERICAL (an eigenvalue
/// computation failed), TS_ERR_INVALID_VALUE or TS_ERR_NUMERICAL from a deferred rebuild that
/// fails (the values set cannot be modelled, see ts_model_set_parameter), or TS_ERR_PANIC. On
/// error `out` and `values` are not written.
///
/// # Safety
/// `model` is NULL or a live model; `out` is NULL or valid for `len` writes; `values` is NULL or
/// valid for `values_len` writes.
#[no_mangle]
pub unsafe extern "C" fn ts_model_gradients(
    model: *mut TsModel,
    damping_ratio: f64,
    out: *mut f64,
    len: usize,
    values: *mut f64,
    values_len: usize,
) -> c_int {
    status("ts_model_gradients", || {
        let m = model_mut(model)?;
        let out = out_slice(out, len, 2 * TS_GRADIENT_OUTPUTS)?;
        let mut values = if values.is_null() {
            None
        } else {
            Some(out_slice(values, values_len, TS_GRADIENT_OUTPUTS)?)
        };
        m.ensure_built()?;
        if m.settings.aero != Aerodynamics::QuasiSteady {
            return Err(Failure::invalid(
                "the design gradients are those of the quasi-steady model: set aero_model to 0",
            ));
        }
        let g = m.built.plate.gradients(&m.design, damping_ratio)?;
        for (o, (key, s)) in g.outputs().iter().enumerate() {
            let pair = s.shared.clone().unwrap_or([f64::NAN; 2]);
            out[2 * o..2 * o + 2].copy_from_slice(&pair);
            if let Some(v) = values.as_deref_mut() {
                let none = if *key == "hump_margin" {
                    f64::NAN
                } else {
                    f64::INFINITY
                };
                v[o] = s.value.unwrap_or(none);
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exports::*;
    use std::ffi::CString;
    use towsteer_core::{Design, PlateModel, Settings};

    /// The C API's gradients are the core's shared-pair gradients of the same design, and its
    /// values the core's; a bad damping ratio, a short buffer and the unsteady model are refused.
    #[test]
    fn the_gradients_are_the_cores() {
        let m = ts_model_new();
        let set = |name: &str, v: f64| unsafe {
            let n = CString::new(name).unwrap();
            ts_model_set_parameter(m, n.as_ptr(), v)
        };
        assert_eq!(set("T0_deg", -13.84), 0);
        assert_eq!(set("T1_deg", 62.83), 0);
        let mut out = [0.0; 2 * TS_GRADIENT_OUTPUTS];
        let mut values = [0.0; TS_GRADIENT_OUTPUTS];
        let rc = unsafe {
            ts_model_gradients(m, 0.01, out.as_mut_ptr(), out.len(), values.as_mut_ptr(), 6)
        };
        assert_eq!(rc, 0);
        let model = PlateModel::new(Settings::default()).unwrap();
        let g = model
            .gradients(&Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83), 0.01)
            .unwrap();
        for (o, (_, s)) in g.outputs().iter().enumerate() {
            match &s.shared {
                Ok(p) => assert_eq!(&out[2 * o..2 * o + 2], p),
                Err(_) => assert!(out[2 * o].is_nan() && out[2 * o + 1].is_nan()),
            }
            assert_eq!(values[o], s.value.unwrap_or(f64::INFINITY));
        }
        // The paper's C1 optimum: flutter 40.543 m/s, differentiable.
        assert!((values[0] - 40.543).abs() < 1e-3 && out[0].is_finite());
        let short =
            unsafe { ts_model_gradients(m, 0.01, out.as_mut_ptr(), 3, std::ptr::null_mut(), 0) };
        assert_eq!(short, crate::TsStatus::TS_ERR_BUFFER_TOO_SMALL as i32);
        let bad = unsafe {
            ts_model_gradients(m, 0.7, out.as_mut_ptr(), out.len(), std::ptr::null_mut(), 0)
        };
        assert_eq!(bad, crate::TsStatus::TS_ERR_INVALID_VALUE as i32);
        assert_eq!(set("aero_model", 1.0), 0);
        let unsteady = unsafe {
            ts_model_gradients(
                m,
                0.01,
                out.as_mut_ptr(),
                out.len(),
                std::ptr::null_mut(),
                0,
            )
        };
        assert_eq!(unsteady, crate::TsStatus::TS_ERR_INVALID_VALUE as i32);
        unsafe { ts_model_free(m) };
    }
}
