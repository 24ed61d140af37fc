//! Unit tests of the C API through its exports.

use std::ffi::{c_char, c_int, CStr, CString};

use towsteer_core::{Design, PlateModel, Settings};

use crate::boundary::status;
use crate::*;

#[test]
fn version_macros_match_the_package_version() {
    let v = format!("{TOWSTEER_VERSION_MAJOR}.{TOWSTEER_VERSION_MINOR}.{TOWSTEER_VERSION_PATCH}");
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

/// Found by the C API fuzzer (tests/fuzz/fuzz_capi.c, seeds 4 and 9): on a one-ply [30]s
/// plate, ts_model_reset_tip_deflection(1e308) gave finite modal entries, so it was accepted,
/// but a physical state and a tip twist that overflow (ts_model_get_state: inf, tip_twist: NaN,
/// both with TS_OK, and again after a rebuild carried the state over). A tip deflection must now
/// lie within the span, as the FMU's W0 does, and no state exceeds the state limit.
#[test]
fn tip_deflections_beyond_the_span_are_refused_and_states_stay_finite() {
    let m = ts_model_new();
    let layup = [30.0];
    assert_eq!(unsafe { ts_model_set_layup(m, layup.as_ptr(), 1) }, 0);
    for w in [1e308, 1e3, 0.305] {
        let code = unsafe { ts_model_reset_tip_deflection(m, w) };
        assert_eq!(code, TsStatus::TS_ERR_INVALID_VALUE as c_int, "{w}");
        assert!(
            last_error().contains("must lie in [-0.3048, 0.3048] m"),
            "{}",
            last_error()
        );
    }
    assert_eq!(unsafe { ts_model_reset_tip_deflection(m, -0.3048) }, 0);
    assert_eq!(set(m, "T1_deg", -79.4), 0);
    let n = unsafe { ts_model_state_dim(m) };
    let mut x = vec![0.0; n];
    assert_eq!(unsafe { ts_model_get_state(m, x.as_mut_ptr(), n) }, 0);
    assert!(x.iter().all(|v| v.is_finite()), "{x:?}");
    for name in ["tip_deflection", "tip_twist"] {
        assert!(output(m, name).is_finite(), "{name}");
    }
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

/// The parameter table is the one list of names: each parameter reads back what is set, the
/// unknown-name message lists exactly the table, and the header documents exactly the table's
/// names (the backquoted names of ts_model_set_parameter's documentation).
#[test]
fn the_parameter_table_is_the_one_list_of_names() {
    use crate::parameters::PARAMETERS;
    let m = ts_model_new();
    for p in PARAMETERS {
        let name = CString::new(p.name).unwrap();
        let mut v = f64::NAN;
        assert_eq!(
            unsafe { ts_model_get_parameter(m, name.as_ptr(), &mut v) },
            0,
            "{}",
            p.name
        );
        // Setting the value read back is accepted and leaves it unchanged.
        assert_eq!(set(m, p.name, v), 0, "{}: {}", p.name, last_error());
        let mut again = f64::NAN;
        unsafe { ts_model_get_parameter(m, name.as_ptr(), &mut again) };
        assert_eq!(again, v, "{}", p.name);
    }
    assert_eq!(
        set(m, "no_such_name", 1.0),
        TsStatus::TS_ERR_UNKNOWN_NAME as c_int
    );
    let names: Vec<&str> = PARAMETERS.iter().map(|p| p.name).collect();
    assert!(
        last_error().ends_with(&format!("(known: {})", names.join(", "))),
        "{}",
        last_error()
    );
    unsafe { ts_model_free(m) };

    let header = include_str!("../../include/towsteer.h");
    let end = header
        .find("int ts_model_set_parameter(")
        .expect("ts_model_set_parameter in the header");
    let start = header[..end].rfind("\n\n").unwrap();
    let doc = &header[start..end];
    let doc = &doc[..doc.find("Each value is checked").unwrap()];
    let mut documented: Vec<&str> = doc.split('`').skip(1).step_by(2).collect();
    documented.sort_unstable();
    let mut table = names.clone();
    table.sort_unstable();
    assert_eq!(documented, table);
}

/// A design whose first instability is in a mode not converged in M (issue 17, item 2): the
/// paper's plate with the layup [-50/35]s, T0 = 25, T1 = -75 deg, M = 3, air density 0.03 kg/m^3
/// and v_max 400 m/s. Its first instability, at 66.79 m/s and 112.6 Hz, is in the fifth of its
/// six Ritz modes, and with M = 7 it is at 89.56 m/s. Found by drawing designs on the paper's
/// plate over the settings the CLI accepts (no random design of the core's oracle raises the
/// flag). The case of before (M = 8, zeta_req = 0.15) was flagged only because the search at a
/// damping requirement skipped a branch that never rose above it: that design flutters at
/// 10.55 m/s at any requirement (`core/tests/it/damping.rs`).
pub(crate) fn flagged_case() -> (Settings, Design) {
    let settings = Settings {
        terms: 3,
        air_density: 0.03,
        v_max: 400.0,
        ..Settings::default()
    };
    (settings, Design::new(vec![-50.0, 35.0], 25.0, -75.0))
}

fn warning(m: *mut TsModel) -> (c_int, String, usize) {
    let mut buf = vec![b'#' as c_char; 512];
    let mut needed = 0;
    let code = unsafe { ts_model_warning(m, buf.as_mut_ptr(), buf.len(), &mut needed) };
    let text = unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_string_lossy()
        .into_owned();
    (code, text, needed)
}

/// Issue 17, item 2: the C API reports the unconverged-mode flag as the output
/// `unconverged_modes_unstable_below` (NAN when not flagged) and its warning through
/// ts_model_warning, with the API's buffer convention; the reported flutter speed stays the
/// model's own at M, as in the core.
#[test]
fn the_unconverged_mode_flag_is_an_output_and_a_warning() {
    let m = ts_model_new();
    // The paper's plate: converged, no warning.
    assert!(output(m, "unconverged_modes_unstable_below").is_nan());
    assert_eq!(warning(m), (0, String::new(), 1));

    let (settings, design) = flagged_case();
    for (name, v) in [
        ("terms", 3.0),
        ("air_density", 0.03),
        ("v_max", 400.0),
        ("T0_deg", 25.0),
        ("T1_deg", -75.0),
    ] {
        assert_eq!(set(m, name, v), 0, "{name}");
    }
    assert_eq!(
        unsafe { ts_model_set_layup(m, [-50.0, 35.0].as_ptr(), 2) },
        0
    );
    let core = PlateModel::new(settings).unwrap().analyse(&design).unwrap();
    let flag = core.unconverged.expect("the case is flagged by the core");
    assert!((flag.speed - 66.79).abs() < 0.01, "{flag:?}");
    assert_eq!(output(m, "unconverged_modes_unstable_below"), flag.speed);
    let mut s = unsafe { std::mem::zeroed::<TsStability>() };
    assert_eq!(unsafe { ts_model_evaluate(m, &mut s) }, 0);
    assert_eq!(s.flutter_speed, flag.speed);
    let (code, text, needed) = warning(m);
    assert_eq!(code, 0);
    assert_eq!(text, core.warning().unwrap());
    assert!(text.contains("not converged in M"), "{text}");
    assert_eq!(needed, text.len() + 1);

    // Too small a buffer: the size is still given and the buffer not written.
    let mut small = [b'#' as c_char; 8];
    let mut needed = 0;
    let code = unsafe { ts_model_warning(m, small.as_mut_ptr(), small.len(), &mut needed) };
    assert_eq!(code, TsStatus::TS_ERR_BUFFER_TOO_SMALL as c_int);
    assert_eq!(needed, text.len() + 1);
    assert!(small.iter().all(|&c| c == b'#' as c_char));
    // NULL pointers.
    let code = unsafe { ts_model_warning(m, std::ptr::null_mut(), 0, &mut needed) };
    assert_eq!(code, TsStatus::TS_ERR_NULL_POINTER as c_int);
    let code = unsafe { ts_model_warning(m, small.as_mut_ptr(), 8, std::ptr::null_mut()) };
    assert_eq!(code, TsStatus::TS_ERR_NULL_POINTER as c_int);
    let code = unsafe { ts_model_warning(std::ptr::null(), small.as_mut_ptr(), 8, &mut needed) };
    assert_eq!(code, TsStatus::TS_ERR_NULL_POINTER as c_int);

    // A change of design drops the cached analysis: back to C1, no flag.
    assert_eq!(set(m, "terms", 12.0), 0);
    assert_eq!(
        unsafe { ts_model_set_layup(m, [0.0, -45.0, 45.0].as_ptr(), 3) },
        0
    );
    assert_eq!(set(m, "T0_deg", 0.0), 0);
    assert_eq!(set(m, "T1_deg", 0.0), 0);
    for (name, v) in [
        ("air_density", 1.225),
        ("damping_required", 0.0),
        ("v_max", 150.0),
    ] {
        assert_eq!(set(m, name, v), 0, "{name}");
    }
    assert!(output(m, "unconverged_modes_unstable_below").is_nan());
    assert_eq!(warning(m).1, "");
    unsafe { ts_model_free(m) };
}

/// Issue 16, item 4: the flutter margins are outputs, equal to the core's: the C1 knife edge
/// (a hump margin below 1e-5 at 34.63 m/s), the paper's C1 with straight fibres (no hump: NAN).
#[test]
fn the_flutter_margins_are_outputs() {
    let m = ts_model_new();
    assert!(output(m, "hump_margin").is_nan() && output(m, "hump_speed").is_nan());
    let straight = output(m, "speed_at_damping_0.01");
    assert!((straight - 30.821).abs() < 0.01, "{straight}");
    assert_eq!(set(m, "T0_deg", -11.0329), 0);
    assert_eq!(set(m, "T1_deg", 61.5508), 0);
    let design = Design::new(vec![0.0, -45.0, 45.0], -11.0329, 61.5508);
    let plate = PlateModel::new(Settings::default()).unwrap();
    let core = plate
        .margins(&design, &plate.analyse(&design).unwrap())
        .unwrap();
    let hump = core.hump.unwrap();
    assert_eq!(output(m, "hump_margin"), hump.damping_ratio);
    assert_eq!(output(m, "hump_speed"), hump.speed);
    assert_eq!(output(m, "hump_frequency_hz"), hump.frequency_hz);
    assert!(hump.damping_ratio.abs() < 1e-5 && (hump.speed - 34.63).abs() < 0.02);
    for (name, s) in [
        "speed_at_damping_0.005",
        "speed_at_damping_0.01",
        "speed_at_damping_0.03",
    ]
    .into_iter()
    .zip(&core.speeds_at_damping)
    {
        assert_eq!(output(m, name), s.speed.unwrap(), "{name}");
    }
    let name = CString::new("speed_at_damping_0.02").unwrap();
    let mut v = 0.0;
    assert_eq!(
        unsafe { ts_model_get_output(m, name.as_ptr(), &mut v) },
        TsStatus::TS_ERR_UNKNOWN_NAME as c_int
    );
    unsafe { ts_model_free(m) };
}

fn get(m: *mut TsModel, name: &str) -> f64 {
    let name = CString::new(name).unwrap();
    let mut v = f64::NAN;
    assert_eq!(
        unsafe { ts_model_get_parameter(m, name.as_ptr(), &mut v) },
        0
    );
    v
}

fn evaluate(m: *mut TsModel) -> TsStability {
    let mut st = unsafe { std::mem::zeroed::<TsStability>() };
    assert_eq!(
        unsafe { ts_model_evaluate(m, &mut st) },
        0,
        "{}",
        last_error()
    );
    st
}

fn state_matrix(m: *mut TsModel, v: f64) -> Vec<f64> {
    let n = unsafe { ts_model_state_dim(m) };
    let mut s = vec![0.0; n * n];
    assert_eq!(
        unsafe { ts_model_state_matrix(m, v, s.as_mut_ptr(), s.len()) },
        0,
        "{}",
        last_error()
    );
    s
}

/// Issue 15, item 5: `aero_model` is 0 by default, reads back what is set, and any value but
/// 0 and 1 is refused with a message naming it and the accepted set, leaving the model as it
/// was; the state dimension is 4M quasi-steady and 8M unsteady, and going back to 0 gives the
/// quasi-steady answer to the last digit.
#[test]
fn aero_model_is_a_parameter_with_two_values() {
    let m = ts_model_new();
    let quasi = evaluate(m);
    assert_eq!(get(m, "aero_model"), 0.0);
    assert_eq!(unsafe { ts_model_state_dim(m) }, 48);
    for bad in [0.5, 2.0, -1.0, f64::NAN, f64::INFINITY, 1.0 + 1e-15] {
        assert_eq!(
            set(m, "aero_model", bad),
            TsStatus::TS_ERR_INVALID_VALUE as c_int,
            "{bad}"
        );
        let msg = last_error();
        assert!(
            msg.contains(&format!("got {bad}"))
                && msg.contains("aero_model must be 0 (quasi-steady) or 1 (unsteady)"),
            "{msg}"
        );
        assert_eq!(get(m, "aero_model"), 0.0);
    }
    assert_eq!(set(m, "aero_model", 1.0), 0);
    assert_eq!(get(m, "aero_model"), 1.0);
    assert_eq!(unsafe { ts_model_state_dim(m) }, 96);
    assert_eq!(set(m, "terms", 6.0), 0);
    assert_eq!(unsafe { ts_model_state_dim(m) }, 48);
    assert_eq!(set(m, "terms", 12.0), 0);
    assert_eq!(set(m, "aero_model", 0.0), 0);
    assert_eq!(unsafe { ts_model_state_dim(m) }, 48);
    let again = evaluate(m);
    assert_eq!(again.flutter_speed, quasi.flutter_speed);
    assert_eq!(again.flutter_frequency_hz, quasi.flutter_frequency_hz);
    assert_eq!(again.min_damping_ratio, quasi.min_damping_ratio);
    assert!((quasi.flutter_speed - 31.149).abs() < 0.02);
    unsafe { ts_model_free(m) };
}

/// With `aero_model` 1 the evaluation is the core's `analyse` under the unsteady aerodynamics, the state
/// matrix is the core's `unsteady_system(..).state_matrix(V)`, the margin at the current
/// airspeed is over the roots of that matrix, and the quasi-steady-only outputs are NAN or
/// refused.
#[test]
fn the_unsteady_model_is_the_cores() {
    let m = ts_model_new();
    assert_eq!(set(m, "aero_model", 1.0), 0);
    assert_eq!(set(m, "T0_deg", -11.0329), 0);
    assert_eq!(set(m, "T1_deg", 61.5508), 0);
    let design = Design::new(vec![0.0, -45.0, 45.0], -11.0329, 61.5508);
    let plate = PlateModel::new(Settings {
        aero: towsteer_core::Aerodynamics::Unsteady,
        ..Settings::default()
    })
    .unwrap();
    let core = plate.analyse(&design).unwrap();
    let st = evaluate(m);
    let f = core.flutter.unwrap();
    assert_eq!(st.flutter_speed, f.speed);
    assert_eq!(st.flutter_frequency_hz, f.frequency_hz);
    assert_eq!(
        st.divergence_speed,
        core.divergence_speed.unwrap_or(f64::INFINITY)
    );
    assert_eq!(
        st.instability_speed,
        core.instability_speed().unwrap_or(f64::INFINITY)
    );
    let quasi = PlateModel::new(Settings::default())
        .unwrap()
        .analyse(&design)
        .unwrap()
        .flutter
        .unwrap()
        .speed;
    assert!(
        (st.flutter_speed - quasi).abs() > 1e-6 * quasi,
        "{} {quasi}",
        st.flutter_speed
    );

    let us = plate.unsteady_system(&design).unwrap();
    for v in [0.0, 20.0, f.speed] {
        assert_eq!(state_matrix(m, v), us.state_matrix(v), "V = {v}");
    }

    // The margin at 0.9 and 1.1 times the flutter speed: over the roots of the 4n matrix.
    for k in [0.9, 1.1] {
        let v = k * f.speed;
        assert_eq!(set(m, "airspeed", v), 0);
        let st = evaluate(m);
        let n = us.state_dim();
        let s = us.state_matrix(v);
        let eigs = faer::Mat::from_fn(n, n, |i, j| s[i * n + j])
            .eigenvalues()
            .unwrap();
        let top = eigs.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(st.all_roots_max_growth_rate, top);
        assert!(st.max_growth_rate <= top);
        assert_eq!(st.max_growth_rate > 0.0, k > 1.0, "V = {v}: {st:?}");
        assert_eq!(st.min_damping_ratio < 0.0, k > 1.0, "V = {v}: {st:?}");
    }

    // The flutter margins are the unsteady model's, bit for bit.
    let margins = plate.margins(&design, &core).unwrap();
    let hump =
        |f: fn(&towsteer_core::stability::Hump) -> f64| margins.hump.as_ref().map_or(f64::NAN, f);
    for (name, want) in [
        ("hump_margin", hump(|h| h.damping_ratio)),
        ("hump_speed", hump(|h| h.speed)),
        ("hump_frequency_hz", hump(|h| h.frequency_hz)),
    ] {
        let got = output(m, name);
        assert!(
            got == want || (got.is_nan() && want.is_nan()),
            "{name}: {got} {want}"
        );
    }
    for s in &margins.speeds_at_damping {
        let got = output(m, &format!("speed_at_damping_{}", s.damping_ratio));
        assert_eq!(got, s.speed.unwrap_or(f64::INFINITY));
        assert!(got <= st.instability_speed, "{got}");
    }
    let name = CString::new("speed_at_damping_0.02").unwrap();
    let mut v = 0.0;
    assert_eq!(
        unsafe { ts_model_get_output(m, name.as_ptr(), &mut v) },
        TsStatus::TS_ERR_UNKNOWN_NAME as c_int
    );
    let dofs = us.dofs();
    let mut mat = vec![0.0; dofs * dofs];
    for which in [TsMatrix::TS_MATRIX_B, TsMatrix::TS_MATRIX_C] {
        let code = unsafe { ts_model_matrix(m, which as c_int, mat.as_mut_ptr(), mat.len()) };
        assert_eq!(code, TsStatus::TS_ERR_INVALID_VALUE as c_int);
        assert!(last_error().contains("quasi-steady"), "{}", last_error());
    }
    for which in [TsMatrix::TS_MATRIX_A, TsMatrix::TS_MATRIX_E] {
        let code = unsafe { ts_model_matrix(m, which as c_int, mat.as_mut_ptr(), mat.len()) };
        assert_eq!(code, 0);
    }
    unsafe { ts_model_free(m) };
}

/// With `aero_model` 1, ts_model_step advances the augmented state exactly: one step from the
/// state read by ts_model_get_state is exp(S dt) times it (S from ts_model_state_matrix); the
/// lag states start at 0; a gust velocity other than 0 is refused, the state unchanged; and a
/// free response at 10 % above and below the flutter speed grows and decays at the rate of the
/// least-damped root of S (C1, M = 12: flutter at 36.78 m/s; at 0.9 of it that root is the top
/// of the Ritz spectrum, -0.46 1/s at 30 kHz, which the all-roots margin names; at 1.1 the
/// flutter mode, +34.09 1/s at 23 Hz).
#[test]
fn the_unsteady_time_response_is_the_augmented_system() {
    let m = ts_model_new();
    assert_eq!(set(m, "aero_model", 1.0), 0);
    let flutter = evaluate(m).flutter_speed;
    let n = unsafe { ts_model_state_dim(m) };
    assert_eq!(n, 96);
    assert_eq!(unsafe { ts_model_reset_tip_deflection(m, 1e-3) }, 0);
    let mut x0 = vec![0.0; n];
    assert_eq!(unsafe { ts_model_get_state(m, x0.as_mut_ptr(), n) }, 0);
    assert!(x0[n / 2..].iter().all(|&v| v == 0.0));
    assert!((output(m, "tip_deflection") - 1e-3).abs() < 1e-15);

    let v = 20.0;
    let dt = 1e-3;
    assert_eq!(set(m, "airspeed", v), 0);
    assert_eq!(set(m, "gust_velocity", 1.0), 0);
    let code = unsafe { ts_model_step(m, dt) };
    assert_eq!(code, TsStatus::TS_ERR_INVALID_VALUE as c_int);
    assert!(
        last_error().contains("a gust input for the unsteady model is not provided yet"),
        "{}",
        last_error()
    );
    assert_eq!(set(m, "gust_velocity", 0.0), 0);
    assert_eq!(unsafe { ts_model_step(m, dt) }, 0);
    let mut x1 = vec![0.0; n];
    assert_eq!(unsafe { ts_model_get_state(m, x1.as_mut_ptr(), n) }, 0);
    let s = state_matrix(m, v);
    let d =
        towsteer_core::response::Discretisation::zero_order_hold(&s, &vec![0.0; n], n, dt).unwrap();
    let mut want = vec![0.0; n];
    d.step(&x0, 0.0, &mut want);
    assert_eq!(x1, want);
    assert!(x1[n / 2..].iter().any(|&v| v != 0.0), "the lag states move");

    for k in [0.9, 1.1] {
        let v = k * flutter;
        let s = state_matrix(m, v);
        let top = faer::Mat::from_fn(n, n, |i, j| s[i * n + j])
            .eigenvalues()
            .unwrap()
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        let rate = free_response_rate(m, v);
        println!(
            "V = {v:.4} m/s ({k} x flutter {flutter:.4}): state-norm slope {rate:.5} 1/s, \
             least-damped Re(lambda) {top:.5} 1/s ({:+.3} %)",
            100.0 * (rate - top) / top.abs()
        );
        assert!(
            (rate - top).abs() <= 0.05 * top.abs(),
            "V = {v}: measured {rate} 1/s, least-damped root {top} 1/s"
        );
        assert_eq!(rate > 0.0, k > 1.0);
    }
    unsafe { ts_model_free(m) };
}

/// The growth rate (1/s) of the free response from a 1 mm static tip deflection at airspeed
/// `v`: the slope of the log of the state norm (in the coordinates of ts_model_get_state) over
/// its second half, a window long enough for the other roots to have died out.
fn free_response_rate(m: *mut TsModel, v: f64) -> f64 {
    let n = unsafe { ts_model_state_dim(m) };
    assert_eq!(set(m, "airspeed", v), 0);
    assert_eq!(unsafe { ts_model_reset_tip_deflection(m, 1e-3) }, 0);
    let (dt, steps) = (1e-3, 4000);
    let mut x = vec![0.0; n];
    let mut log_norm = Vec::with_capacity(steps);
    for _ in 0..steps {
        assert_eq!(unsafe { ts_model_step(m, dt) }, 0, "{}", last_error());
        assert_eq!(unsafe { ts_model_get_state(m, x.as_mut_ptr(), n) }, 0);
        log_norm.push(x.iter().map(|v| v * v).sum::<f64>().sqrt().ln());
    }
    // Least squares over the second half: the envelope's slope (the oscillation averages out
    // over the many periods of the window).
    let pts: Vec<(f64, f64)> = (steps / 2..steps)
        .map(|i| ((i + 1) as f64 * dt, log_norm[i]))
        .collect();
    let k = pts.len() as f64;
    let (mt, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / k,
        pts.iter().map(|p| p.1).sum::<f64>() / k,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
    sxy / sxx
}

/// The bounds that involve the design (docs/model.md section 11) through the C API: a [90]s
/// laminate of the paper's material at the default v_max = 150 m/s is searched up to its
/// validity limit, 60.14 m/s, and its flutter at 3.93 m/s reported (issue 31); with
/// v_max = 60 the search runs to 60. A 58-ply laminate is too thick: the rebuild that
/// ts_model_step needs fails, and setting the layup back recovers.
#[test]
fn designs_outside_the_design_bounds_are_rejected_with_the_bound() {
    let m = ts_model_new();
    let mut s = unsafe { std::mem::zeroed::<TsStability>() };
    assert_eq!(unsafe { ts_model_set_layup(m, [90.0].as_ptr(), 1) }, 0);
    assert_eq!(unsafe { ts_model_evaluate(m, &mut s) }, 0);
    assert!((s.searched_to - 60.1391).abs() < 1e-3, "{}", s.searched_to);
    assert_eq!(s.limited_by_validity, 1);
    assert!(
        (s.instability_speed - 3.933).abs() < 1e-3,
        "{}",
        s.instability_speed
    );
    assert_eq!(set(m, "v_max", 60.0), 0);
    assert_eq!(unsafe { ts_model_evaluate(m, &mut s) }, 0);
    assert_eq!((s.searched_to, s.limited_by_validity), (60.0, 0));
    assert!(s.instability_speed < 60.0, "{}", s.instability_speed);

    assert_eq!(unsafe { ts_model_set_layup(m, [0.0; 29].as_ptr(), 29) }, 0);
    assert_eq!(
        unsafe { ts_model_step(m, 1e-3) },
        TsStatus::TS_ERR_INVALID_VALUE as c_int
    );
    let e = last_error();
    assert!(
        e.contains("thickness over chord must be at most 0.1"),
        "{e}"
    );
    assert_eq!(
        unsafe { ts_model_set_layup(m, [0.0, -45.0, 45.0].as_ptr(), 3) },
        0
    );
    assert_eq!(unsafe { ts_model_step(m, 1e-3) }, 0);
    unsafe { ts_model_free(m) };
}

/// Issue 33: the root loads of the C API are the core's force summation (`RootLoads`) of its
/// state, with the accelerations of A q'' = -rho V B q' - (rho V^2 C + E) q - rho V w_g G solved
/// here; with aero_model 1 they are refused with the reason.
#[test]
fn the_root_loads_are_the_force_summation_of_the_state() {
    use faer::linalg::solvers::Solve;
    use towsteer_core::loads::RootLoads;
    let m = ts_model_new();
    let (v, w) = (28.0, -0.6);
    assert_eq!(set(m, "airspeed", v), 0);
    assert_eq!(set(m, "gust_velocity", w), 0);
    assert_eq!(unsafe { ts_model_reset_tip_deflection(m, 2e-3) }, 0);
    for _ in 0..37 {
        assert_eq!(unsafe { ts_model_step(m, 1e-3) }, 0);
    }
    let plate = PlateModel::new(Settings::default()).unwrap();
    let design = Design::c1();
    let sys = plate.system(&design).unwrap();
    let n = sys.dofs();
    let mut x = vec![0.0; 2 * n];
    assert_eq!(unsafe { ts_model_get_state(m, x.as_mut_ptr(), 2 * n) }, 0);
    let (q, qd) = x.split_at(n);
    let g = plate.gust_forcing();
    let rho = 1.225;
    let rhs = faer::Mat::from_fn(n, 1, |i, _| {
        -rho * v * w * g[i]
            - (0..n)
                .map(|j| {
                    rho * v * sys.aero_damping()[(i, j)] * qd[j]
                        + (rho * v * v * sys.aero_stiffness()[(i, j)] + sys.stiffness()[(i, j)])
                            * q[j]
                })
                .sum::<f64>()
    });
    let a = sys.mass().llt(faer::Side::Lower).unwrap().solve(&rhs);
    let qdd: Vec<f64> = (0..n).map(|i| a[(i, 0)]).collect();
    let want = RootLoads::new(&plate, &design)
        .unwrap()
        .of_motion(v, w, q, qd, &qdd);
    for (name, want) in [
        ("root_shear", want.shear),
        ("root_bending_moment", want.bending_moment),
        ("root_torque", want.torque),
    ] {
        let got = output(m, name);
        assert!(
            (got - want).abs() < 1e-8 * want.abs(),
            "{name}: {got} vs {want}"
        );
    }
    assert_eq!(set(m, "aero_model", 1.0), 0);
    let name = CString::new("root_shear").unwrap();
    let mut out = 0.0;
    let rc = unsafe { ts_model_get_output(m, name.as_ptr(), &mut out) };
    assert_eq!(rc, TsStatus::TS_ERR_INVALID_VALUE as c_int);
    assert!(
        last_error().contains("not provided with aero_model 1"),
        "{}",
        last_error()
    );
    unsafe { ts_model_free(m) };
}

/// `chord_terms` (docs/model.md section 15): eight chordwise terms give C1's chordwise-bending
/// flutter speed 29.85 m/s (31.149 chordwise rigid), the state grows to 2 N M = 192 and starts
/// at zero, the matrices are N M square, the value is read back, and 1 or 13 are refused with
/// the range; back at 2 the chordwise-rigid model returns to the last digit.
#[test]
fn chord_terms_add_chordwise_bending() {
    let m = ts_model_new();
    let mut rigid = unsafe { std::mem::zeroed::<TsStability>() };
    assert_eq!(unsafe { ts_model_evaluate(m, &mut rigid) }, 0);
    assert_eq!(unsafe { ts_model_reset_tip_deflection(m, 1e-3) }, 0);
    assert_eq!(set(m, "chord_terms", 8.0), 0);
    assert_eq!(unsafe { ts_model_state_dim(m) }, 192);
    assert_eq!(output(m, "tip_deflection"), 0.0);
    let name = CString::new("chord_terms").unwrap();
    let mut v = 0.0;
    assert_eq!(
        unsafe { ts_model_get_parameter(m, name.as_ptr(), &mut v) },
        0
    );
    assert_eq!(v, 8.0);
    let mut st = unsafe { std::mem::zeroed::<TsStability>() };
    assert_eq!(unsafe { ts_model_evaluate(m, &mut st) }, 0);
    assert!(
        (st.flutter_speed / 29.85 - 1.0).abs() < 2e-3,
        "{}",
        st.flutter_speed
    );
    let mut e = vec![0.0; 96 * 96];
    let code =
        unsafe { ts_model_matrix(m, TsMatrix::TS_MATRIX_E as c_int, e.as_mut_ptr(), e.len()) };
    assert_eq!(code, 0);
    for bad in [1.0, 13.0] {
        assert_eq!(
            set(m, "chord_terms", bad),
            TsStatus::TS_ERR_INVALID_VALUE as c_int
        );
        assert!(last_error().contains("chord_terms"), "{}", last_error());
    }
    assert_eq!(set(m, "chord_terms", 2.0), 0);
    assert_eq!(unsafe { ts_model_state_dim(m) }, 48);
    let mut back = unsafe { std::mem::zeroed::<TsStability>() };
    assert_eq!(unsafe { ts_model_evaluate(m, &mut back) }, 0);
    assert_eq!(back.flutter_speed, rigid.flutter_speed);
    assert_eq!(back.divergence_speed, rigid.divergence_speed);
    unsafe { ts_model_free(m) };
}
