//! The exports called directly, as a host would (no logger: failures are read from the
//! returned status; the instance's mode shows whether it entered the error state).
use super::instance::{Instance, Mode};
use super::snapshot::Snapshot;
use super::*;
use std::ffi::{c_char, CString};
use std::sync::atomic::{AtomicUsize, Ordering};
use towsteer_core::{Design, Settings};

/// A fresh directory holding the resources of the C1 FMU; returns (location URI, GUID).
fn resources() -> (String, CString) {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "towsteer-fmi-test-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let json = FmuResources::new(Design::c1(), Settings::default()).to_json();
    std::fs::write(dir.join(RESOURCE_FILE), &json).unwrap();
    (
        format!("file://{}", dir.display()),
        CString::new(guid(&json)).unwrap(),
    )
}

fn callbacks() -> Fmi2CallbackFunctions {
    Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

/// An instance in step mode, experiment from 0 with the stop time `stop` if given.
fn stepping(stop: Option<f64>) -> Fmi2Component {
    let (location, guid) = resources();
    let location = CString::new(location).unwrap();
    let functions = callbacks();
    let c = unsafe {
        fmi2Instantiate(
            c"test".as_ptr(),
            1,
            guid.as_ptr(),
            location.as_ptr(),
            &functions,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    unsafe {
        let (defined, t) = stop.map_or((0, 0.0), |t| (1, t));
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, defined, t), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
    }
    c
}

fn mode(c: Fmi2Component) -> Mode {
    unsafe { (*c.cast::<Instance>()).mode }
}

fn real(c: Fmi2Component, vr: u32) -> f64 {
    let mut v = f64::NAN;
    assert_eq!(unsafe { fmi2GetReal(c, &vr, 1, &mut v) }, FMI2_OK);
    v
}

/// Issue 18: a step past stopTime (with stopTimeDefined) returned fmi2OK; FMI 2.0 section
/// 4.2.4 requires fmi2Error.
#[test]
fn a_step_past_the_stop_time_is_an_error() {
    let c = stepping(Some(0.01));
    unsafe {
        for k in 0..10 {
            assert_eq!(
                fmi2DoStep(c, f64::from(k) * 1e-3, 1e-3, 1),
                FMI2_OK,
                "step {k}"
            );
        }
        assert_eq!(fmi2DoStep(c, 0.01, 1e-3, 1), FMI2_ERROR);
        assert_eq!(mode(c), Mode::Error);
        fmi2FreeInstance(c);
    }
    // Without a stop time, the same steps are fine.
    let c = stepping(None);
    unsafe {
        for k in 0..11 {
            assert_eq!(fmi2DoStep(c, f64::from(k) * 1e-3, 1e-3, 1), FMI2_OK);
        }
        fmi2FreeInstance(c);
    }
}

/// Issue 18: the time-match tolerance of fmi2DoStep grew with the step size, so
/// currentCommunicationPoint = 1000 s was accepted at time 0 with h = 1e12 s.
#[test]
fn the_communication_point_must_match_whatever_the_step_size() {
    let c = stepping(None);
    unsafe {
        assert_eq!(fmi2DoStep(c, 1000.0, 1e12, 1), FMI2_ERROR);
        assert_eq!(mode(c), Mode::Error);
        fmi2FreeInstance(c);
    }
    // The master's own rounding of its time is accepted.
    let c = stepping(None);
    unsafe {
        let mut t = 0.0;
        for _ in 0..1000 {
            assert_eq!(fmi2DoStep(c, t, 0.1, 1), FMI2_OK);
            t += 0.1;
        }
        assert_eq!(fmi2DoStep(c, 100.0, 0.1, 1), FMI2_OK);
        fmi2FreeInstance(c);
    }
}

/// Saves the state of `c`, changes it with `edit`, and returns the status of restoring it
/// directly and of restoring it through its serialised form (the instance is reset to step
/// mode between the two).
fn restore_edited(c: Fmi2Component, edit: impl Fn(&mut Snapshot)) -> (Fmi2Status, Fmi2Status) {
    unsafe {
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), FMI2_OK);
        let good = (*state.cast::<Snapshot>()).clone();
        edit(&mut *state.cast::<Snapshot>());
        let direct = fmi2SetFMUstate(c, state);
        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), FMI2_OK);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size),
            FMI2_OK
        );
        // Back to the good state for the second route.
        *state.cast::<Snapshot>() = good;
        assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
        let mut restored: Fmi2FmuState = std::ptr::null_mut();
        let mut via_bytes = fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut restored);
        if via_bytes == FMI2_OK {
            via_bytes = fmi2SetFMUstate(c, restored);
            fmi2FreeFMUstate(c, &mut restored);
        }
        // Recover for the next case.
        assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
        fmi2FreeFMUstate(c, &mut state);
        (direct, via_bytes)
    }
}

/// Issue 18: restored FMU states were not validated (airspeed -1, NaN gust, mode = Error,
/// time = inf were accepted).
#[test]
fn restored_states_are_validated() {
    let c = stepping(None);
    unsafe { assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), FMI2_OK) };
    type Edit = Box<dyn Fn(&mut Snapshot)>;
    let cases: Vec<(&str, Edit)> = vec![
        ("airspeed -1", Box::new(|s| s.airspeed = -1.0)),
        ("NaN gust", Box::new(|s| s.gust = f64::NAN)),
        ("mode = Error", Box::new(|s| s.mode = Mode::Error)),
        ("time = inf", Box::new(|s| s.time = f64::INFINITY)),
        ("time before the start", Box::new(|s| s.time = -1.0)),
        ("T0 = 500 deg", Box::new(|s| s.params.design.t0 = 500.0)),
        (
            "ply 2 = NaN",
            Box::new(|s| s.params.design.layup[1] = f64::NAN),
        ),
        ("air density 0", Box::new(|s| s.params.air_density = 0.0)),
        ("infinite state", Box::new(|s| s.z[3] = f64::INFINITY)),
        ("short state", Box::new(|s| s.z.truncate(8))),
        ("extra ply", Box::new(|s| s.params.design.layup.push(0.0))),
    ];
    for (what, edit) in cases {
        let (direct, via_bytes) = restore_edited(c, edit);
        assert_eq!(direct, FMI2_ERROR, "fmi2SetFMUstate accepted {what}");
        assert_eq!(
            via_bytes, FMI2_ERROR,
            "fmi2DeSerializeFMUstate accepted {what}"
        );
    }
    // An unedited state still restores, through both routes.
    assert_eq!(restore_edited(c, |_| {}), (FMI2_OK, FMI2_OK));
    unsafe { fmi2FreeInstance(c) };
}

/// Issue 18: 466 of 504 single-byte flips of a serialised state were accepted. Every
/// single-byte change is now rejected (a changed byte always changes the FNV-1a digest:
/// each step of it is a bijection of the 64-bit state).
#[test]
fn every_single_byte_flip_of_a_serialised_state_is_rejected() {
    let c = stepping(None);
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), FMI2_OK);
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), FMI2_OK);
        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), FMI2_OK);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size),
            FMI2_OK
        );
        let mut accepted = Vec::new();
        for k in 0..size {
            for flip in [0x01u8, 0x80, 0xff] {
                let mut b = bytes.clone();
                b[k] = (b[k] as u8 ^ flip) as c_char;
                let mut s: Fmi2FmuState = std::ptr::null_mut();
                if fmi2DeSerializeFMUstate(c, b.as_ptr(), size, &mut s) == FMI2_OK {
                    accepted.push((k, flip));
                    fmi2FreeFMUstate(c, &mut s);
                }
                // A rejected state puts the instance in the error state: recover.
                assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
            }
        }
        assert!(
            accepted.is_empty(),
            "{} of {} flips accepted: {accepted:?}",
            accepted.len(),
            3 * size
        );
        // The unchanged bytes still deserialise.
        let mut s: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut s),
            FMI2_OK
        );
        assert_eq!(fmi2SetFMUstate(c, s), FMI2_OK);
        fmi2FreeFMUstate(c, &mut s);
        fmi2FreeFMUstate(c, &mut state);
        fmi2FreeInstance(c);
    }
}

/// Issue 18: flutter_speed and divergence_speed depend only on fixed parameters: they are
/// calculated parameters (FMI 2.0 section 2.2.7: variability fixed or tunable, initial
/// calculated, no start; listed in InitialUnknowns, not in Outputs). And the model
/// description declares the min and max that fmi2SetReal enforces.
#[test]
fn the_model_description_declares_what_the_fmu_does() {
    let res = FmuResources::new(Design::c1(), Settings::default());
    let xml = model_description(&res, "2026-01-01T00:00:00Z");
    let element = |name: &str| -> String {
        let at = xml
            .find(&format!("name=\"{name}\""))
            .unwrap_or_else(|| panic!("{name} missing"));
        xml[at..at + xml[at..].find("</ScalarVariable>").unwrap()].to_string()
    };
    for name in ["flutter_speed", "divergence_speed"] {
        let e = element(name);
        assert!(e.contains("causality=\"calculatedParameter\""), "{e}");
        assert!(e.contains("variability=\"fixed\""), "{e}");
        assert!(e.contains("initial=\"calculated\""), "{e}");
        assert!(!e.contains("start="), "{e}");
    }
    let vars = variables(&res);
    let index = |name: &str| vars.iter().position(|v| v.name == name).unwrap() + 1;
    let outputs = &xml[xml.find("<Outputs>").unwrap()..xml.find("</Outputs>").unwrap()];
    let initial =
        &xml[xml.find("<InitialUnknowns>").unwrap()..xml.find("</InitialUnknowns>").unwrap()];
    for name in ["flutter_speed", "divergence_speed"] {
        let tag = format!("<Unknown index=\"{}\"", index(name));
        assert!(!outputs.contains(&tag), "{name} listed as an output");
        assert!(initial.contains(&tag), "{name} not an initial unknown");
    }
    assert!(outputs.contains(&format!("<Unknown index=\"{}\"", index("tip_deflection"))));
    let t0 = element("T0_deg");
    assert!(
        t0.contains("min=\"-3.6e2\"") && t0.contains("max=\"3.6e2\""),
        "{t0}"
    );
    assert!(element("airspeed").contains("min=\"0e0\""));
    assert!(element("air_density").contains("min=\""));
    assert!(element("ply1_deg").contains("max=\"3.6e2\""));
    let w0 = element("initial_tip_deflection");
    assert!(
        w0.contains(&format!("max=\"{:e}\"", res.settings.span)),
        "{w0}"
    );

    // Each declared bound is enforced, and a value on it is accepted.
    let c = stepping(None);
    unsafe { fmi2Reset(c) };
    for v in &vars {
        let settable = matches!(v.causality, Causality::Parameter | Causality::Input);
        for (bound, step) in [(v.min, -1.0), (v.max, 1.0)] {
            let Some(b) = bound else { continue };
            assert!(settable, "{} declares a bound but cannot be set", v.name);
            let outside = if b == 0.0 {
                step * 1e-300
            } else {
                b + step * b.abs() * 1e-9
            };
            let outside = if b == f64::MIN_POSITIVE { 0.0 } else { outside };
            let status = unsafe { fmi2SetReal(c, &v.vr, 1, &outside) };
            assert_eq!(status, FMI2_ERROR, "{} = {outside} accepted", v.name);
            unsafe { fmi2Reset(c) };
            assert_eq!(
                unsafe { fmi2SetReal(c, &v.vr, 1, &b) },
                FMI2_OK,
                "{} = {b}",
                v.name
            );
            unsafe { fmi2Reset(c) };
        }
    }
    // The calculated parameters are read like any other variable.
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert!((real(c, VR_FLUTTER) - 31.149).abs() < 0.02);
        // Straight fibres; steered, the C1 optimum's R = s / |T1 - T0| (docs/model.md s. 3).
        assert_eq!(real(c, VR_MIN_RADIUS), f64::INFINITY);
        assert_eq!(fmi2Reset(c), FMI2_OK);
        for (vr, deg) in [(VR_T0, -13.84), (VR_T1, 62.83)] {
            assert_eq!(fmi2SetReal(c, &vr, 1, &deg), FMI2_OK);
        }
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        let want = 0.3048 / 76.67f64.to_radians();
        assert!((real(c, VR_MIN_RADIUS) - want).abs() < 1e-12);
        fmi2FreeInstance(c);
    }
}
