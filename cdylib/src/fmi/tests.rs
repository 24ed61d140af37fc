//! The exports called directly, as a host would. There is no C logger (a variadic callback
//! cannot be written in stable Rust): failures are read from the returned status, the
//! instance's mode shows whether it entered the error state, and `logged` what it passed to
//! the logger.
use super::instance::{Instance, Mode};
use super::snapshot::Snapshot;
use super::*;
use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::atomic::{AtomicUsize, Ordering};
use towsteer_core::{Design, Settings};
use towsteer_fmi::*;

mod fmi3;
mod me;
mod states;

/// A fresh directory holding the resources of the C1 FMU; returns (location URI, GUID).
fn resources() -> (String, CString) {
    resources_of(&FmuResources::new(Design::c1(), Settings::default()))
}

/// A fresh directory holding `res`; returns (location URI, GUID).
fn resources_of(res: &FmuResources) -> (String, CString) {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "towsteer-fmi-test-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let json = res.to_json();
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

/// A new instance of the FMU with the resources `res`, logging on or off.
fn instantiate(res: &FmuResources, logging_on: bool) -> Fmi2Component {
    let (location, guid) = resources_of(res);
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
            Fmi2Boolean::from(logging_on),
        )
    };
    assert!(!c.is_null());
    c
}

/// An instance in step mode, experiment from 0 with the stop time `stop` if given.
fn stepping(stop: Option<f64>) -> Fmi2Component {
    let c = instantiate(&FmuResources::new(Design::c1(), Settings::default()), false);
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

fn logged(c: Fmi2Component) -> Vec<(Fmi2Status, String, String)> {
    unsafe { (*c.cast::<Instance>()).logged.borrow().clone() }
}

/// The last message logged with status fmi2Error, which must name `needle`.
fn assert_logged_error(c: Fmi2Component, needle: &str) {
    let log = logged(c);
    let last = log
        .iter()
        .rev()
        .find(|(s, _, _)| *s == FMI2_ERROR)
        .unwrap_or_else(|| panic!("no error logged: {log:?}"));
    assert_eq!(last.1, "logStatusError");
    assert!(last.2.contains(needle), "{needle:?} not in {:?}", last.2);
}

fn c1() -> FmuResources {
    FmuResources::new(Design::c1(), Settings::default())
}

/// A whole co-simulation run through the exports in the order of FMI 2.0 section 4.2: the
/// values read back are the ones set, the time advances by the steps, and the transitions of
/// the state machine are the documented ones.
#[test]
fn a_run_through_the_state_machine() {
    let platform = unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) };
    assert_eq!(platform.to_str().unwrap(), "default");
    assert_eq!(
        unsafe { CStr::from_ptr(fmi2GetVersion()) }
            .to_str()
            .unwrap(),
        "2.0"
    );
    let c = instantiate(&c1(), true);
    assert_eq!(mode(c), Mode::Instantiated);
    unsafe {
        assert_eq!(fmi2SetDebugLogging(c, 1, 0, std::ptr::null()), FMI2_OK);
        assert_eq!(fmi2SetupExperiment(c, 1, 1e-6, 0.5, 1, 1.5), FMI2_OK);
        // Parameters before the initialisation; read back from initialisation mode on.
        let vrs = [VR_T0, VR_T1, VR_W0];
        let values = [-13.84, 62.83, 2e-3];
        assert_eq!(fmi2SetReal(c, vrs.as_ptr(), 3, values.as_ptr()), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(mode(c), Mode::Initialisation);
        let mut back = [0.0; 3];
        assert_eq!(fmi2GetReal(c, vrs.as_ptr(), 3, back.as_mut_ptr()), FMI2_OK);
        assert_eq!(back, values);
        // The plate starts at rest at the initial tip deflection.
        assert!((real(c, VR_TIP_DEFLECTION) - 2e-3).abs() < 1e-15);
        // The C1 optimum's flutter speed (docs/model.md section 8: 40.543 m/s).
        assert!((real(c, VR_FLUTTER) - 40.543).abs() < 0.02);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        assert_eq!(mode(c), Mode::Step);
        assert_eq!(fmi2SetReal(c, &VR_AIRSPEED, 1, &20.0), FMI2_OK);
        let mut t = 0.5;
        for _ in 0..100 {
            assert_eq!(fmi2DoStep(c, t, 1e-3, 1), FMI2_OK);
            t += 1e-3;
        }
        let mut last = 0.0;
        assert_eq!(fmi2GetRealStatus(c, 2, &mut last), FMI2_OK);
        assert!((last - 0.6).abs() < 1e-12, "{last}");
        let mut terminated = 7;
        assert_eq!(fmi2GetBooleanStatus(c, 3, &mut terminated), FMI2_OK);
        assert_eq!(terminated, 0);
        // The response moved from the initial shape, and stays finite.
        let w = real(c, VR_TIP_DEFLECTION);
        assert!(w.is_finite() && (w - 2e-3).abs() > 1e-6, "{w}");
        assert_eq!(real(c, VR_AIRSPEED), 20.0);
        assert!(real(c, VR_MIN_DAMPING) > 0.0, "stable at 20 m/s");
        // Issue 18: the margins are over the converged roots; the all-roots figures, named so,
        // are those of the top of the Ritz spectrum (slower decay, far smaller damping ratio).
        assert!(real(c, VR_ALL_MAX_GROWTH) > real(c, VR_MAX_GROWTH));
        assert!(real(c, VR_ALL_MIN_DAMPING) < real(c, VR_MIN_DAMPING));
        assert_eq!(fmi2Terminate(c), FMI2_OK);
        assert_eq!(mode(c), Mode::Terminated);
        // Outputs stay readable after the end.
        assert_eq!(real(c, VR_TIP_DEFLECTION), w);
        // fmi2Reset: back to instantiated with the start values.
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(mode(c), Mode::Instantiated);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(real(c, VR_T0), 0.0);
        assert_eq!(real(c, VR_AIRSPEED), 25.0);
        assert!((real(c, VR_TIP_DEFLECTION) - 1e-3).abs() < 1e-15);
        // With logging on, the transitions were logged as events.
        let events: Vec<String> = logged(c)
            .into_iter()
            .filter(|(s, cat, _)| *s == FMI2_OK && cat == "logEvents")
            .map(|e| e.2)
            .collect();
        for needle in ["initialised", "discretising", "terminated", "reset"] {
            assert!(
                events.iter().any(|e| e.contains(needle)),
                "{needle}: {events:?}"
            );
        }
        fmi2FreeInstance(c);
        // Freeing NULL is a no-op.
        fmi2FreeInstance(std::ptr::null_mut());
    }
}

/// Calls outside the states FMI 2.0 allows them in return fmi2Error, log why (with the way out)
/// and put the instance in the error state, from which fmi2Reset recovers; reads stay allowed
/// there, for diagnosis.
#[test]
fn calls_in_the_wrong_state_are_errors() {
    let c = instantiate(&c1(), false);
    unsafe {
        let mut v = 0.0;
        assert_eq!(fmi2GetReal(c, &VR_T0, 1, &mut v), FMI2_ERROR);
        assert_logged_error(c, "fmi2GetReal is not allowed in the state instantiated");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_ERROR);
        assert_logged_error(c, "call fmi2EnterInitializationMode");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), FMI2_ERROR);
        assert_eq!(mode(c), Mode::Error);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_ERROR);
        assert_logged_error(c, "call fmi2Reset or fmi2SetFMUstate to recover");
        assert_eq!(fmi2GetReal(c, &VR_T0, 1, &mut v), FMI2_OK);
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(mode(c), Mode::Instantiated);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), FMI2_ERROR);
        assert_logged_error(
            c,
            "fmi2SetupExperiment is not allowed in the state initialisation",
        );
        assert_eq!(fmi2Reset(c), FMI2_OK);
        fmi2FreeInstance(c);
    }
    // In step mode: fixed parameters, calculated variables and a second fmi2Terminate.
    let c = stepping(None);
    unsafe {
        assert_eq!(fmi2SetReal(c, &VR_T0, 1, &10.0), FMI2_ERROR);
        assert_logged_error(c, "T0_deg (value reference 0) is a fixed parameter");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        let c2 = stepping(None);
        assert_eq!(fmi2SetReal(c2, &VR_FLUTTER, 1, &10.0), FMI2_ERROR);
        assert_logged_error(c2, "is calculated by the FMU and cannot be set");
        let c3 = stepping(None);
        assert_eq!(fmi2Terminate(c3), FMI2_OK);
        assert_eq!(fmi2Terminate(c3), FMI2_ERROR);
        assert_eq!(fmi2DoStep(c3, 0.0, 1e-3, 1), FMI2_ERROR);
        for x in [c, c2, c3] {
            fmi2FreeInstance(x);
        }
    }
}

/// Bad values are refused as a whole: on error none of the values of the call is set.
#[test]
fn a_refused_value_sets_none_of_the_call() {
    let c = stepping(None);
    unsafe {
        let vrs = [VR_AIRSPEED, VR_GUST, 999];
        let values = [30.0, 1.0, 0.0];
        assert_eq!(fmi2SetReal(c, vrs.as_ptr(), 3, values.as_ptr()), FMI2_ERROR);
        assert_logged_error(c, "unknown value reference 999");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(real(c, VR_AIRSPEED), 25.0);
        assert_eq!(real(c, VR_GUST), 0.0);
        for bad in [f64::NAN, f64::INFINITY, -1.0] {
            assert_eq!(fmi2SetReal(c, &VR_AIRSPEED, 1, &bad), FMI2_ERROR, "{bad}");
            assert_eq!(fmi2Reset(c), FMI2_OK);
        }
        fmi2FreeInstance(c);
    }
}

/// NULL where a pointer is required is fmi2Error (or a NULL instance), never a crash: a NULL
/// instance, NULL arrays with a length, NULL out-pointers, NULL strings.
#[test]
fn null_pointers_are_errors() {
    let null = std::ptr::null_mut::<c_void>();
    unsafe {
        let mut v = 0.0;
        let mut b = 0;
        let mut size = 0usize;
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        // A NULL instance: every function that takes one.
        assert_eq!(
            fmi2SetDebugLogging(null, 1, 0, std::ptr::null()),
            FMI2_ERROR
        );
        assert_eq!(fmi2SetupExperiment(null, 0, 0.0, 0.0, 0, 0.0), FMI2_ERROR);
        assert_eq!(fmi2EnterInitializationMode(null), FMI2_ERROR);
        assert_eq!(fmi2ExitInitializationMode(null), FMI2_ERROR);
        assert_eq!(fmi2Terminate(null), FMI2_ERROR);
        assert_eq!(fmi2Reset(null), FMI2_ERROR);
        assert_eq!(fmi2GetReal(null, &VR_T0, 1, &mut v), FMI2_ERROR);
        assert_eq!(fmi2SetReal(null, &VR_T0, 1, &v), FMI2_ERROR);
        assert_eq!(fmi2DoStep(null, 0.0, 1e-3, 1), FMI2_ERROR);
        assert_eq!(fmi2GetFMUstate(null, &mut state), FMI2_ERROR);
        assert_eq!(fmi2SetFMUstate(null, state), FMI2_ERROR);
        assert_eq!(fmi2GetRealStatus(null, 2, &mut v), FMI2_ERROR);
        assert_eq!(fmi2GetBooleanStatus(null, 3, &mut b), FMI2_ERROR);
        assert_eq!(fmi2CancelStep(null), FMI2_ERROR);

        // fmi2Instantiate: NULL callbacks, name, GUID or location give no instance.
        let (location, guid) = resources();
        let location = CString::new(location).unwrap();
        let f = callbacks();
        let inst = |name: *const c_char, g: *const c_char, l: *const c_char, f| {
            fmi2Instantiate(name, 1, g, l, f, 0, 0)
        };
        let (n, g, l) = (c"x".as_ptr(), guid.as_ptr(), location.as_ptr());
        assert!(inst(n, g, l, std::ptr::null()).is_null());
        assert!(inst(std::ptr::null(), g, l, &f).is_null());
        assert!(inst(c"".as_ptr(), g, l, &f).is_null());
        assert!(inst(n, std::ptr::null(), l, &f).is_null());
        assert!(inst(n, g, std::ptr::null(), &f).is_null());

        // An instance with NULL arrays and out-pointers.
        let c = stepping(None);
        assert_eq!(fmi2GetReal(c, std::ptr::null(), 1, &mut v), FMI2_ERROR);
        assert_logged_error(c, "vr is NULL but its length is 1");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2GetReal(c, &VR_T0, 1, std::ptr::null_mut()), FMI2_ERROR);
        assert_logged_error(c, "value is NULL but its length is 1");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        // Zero values with NULL arrays is a valid empty call.
        assert_eq!(
            fmi2SetReal(c, std::ptr::null(), 0, std::ptr::null()),
            FMI2_OK
        );
        assert_eq!(
            fmi2GetInteger(c, std::ptr::null(), 0, std::ptr::null_mut()),
            FMI2_OK
        );
        let cats = [std::ptr::null::<c_char>()];
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, cats.as_ptr()), FMI2_ERROR);
        assert_logged_error(c, "a category is NULL");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2GetFMUstate(c, std::ptr::null_mut()), FMI2_ERROR);
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2SetFMUstate(c, std::ptr::null_mut()), FMI2_ERROR);
        assert_logged_error(c, "FMUstate is NULL");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2GetFMUstate(c, &mut state), FMI2_OK);
        assert_eq!(
            fmi2SerializedFMUstateSize(c, state, std::ptr::null_mut()),
            FMI2_ERROR
        );
        assert_logged_error(c, "size is NULL");
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), FMI2_OK);
        assert_eq!(
            fmi2SerializeFMUstate(c, state, std::ptr::null_mut(), size),
            FMI2_ERROR
        );
        assert_eq!(fmi2GetRealStatus(c, 2, std::ptr::null_mut()), FMI2_ERROR);
        assert_eq!(fmi2GetBooleanStatus(c, 3, std::ptr::null_mut()), FMI2_ERROR);
        // Freeing a NULL state is a no-op; the slot itself must not be NULL.
        let mut empty: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2FreeFMUstate(c, &mut empty), FMI2_OK);
        assert_eq!(fmi2FreeFMUstate(c, std::ptr::null_mut()), FMI2_ERROR);
        assert_eq!(fmi2FreeFMUstate(c, &mut state), FMI2_OK);
        assert!(state.is_null());
        fmi2FreeInstance(c);
    }
}

/// fmi2Instantiate refuses a model exchange request, a GUID of other resources, a location that
/// is not a local file URI, and missing resources, with the reason, and returns NULL.
#[test]
fn instantiate_checks_type_guid_and_location() {
    let (location, guid) = resources();
    let loc = CString::new(location.clone()).unwrap();
    let f = callbacks();
    let inst = |t: Fmi2Type, g: &CStr, l: &CStr| unsafe {
        fmi2Instantiate(c"x".as_ptr(), t, g.as_ptr(), l.as_ptr(), &f, 0, 0)
    };
    assert!(inst(0, &guid, &loc).is_null(), "model exchange");
    assert!(inst(1, c"{00000000-0000-0000-0000-000000000000}", &loc).is_null());
    assert!(inst(1, &guid, c"http://example.invalid/resources").is_null());
    assert!(inst(1, &guid, c"file:///nonexistent/towsteer").is_null());
    let c = inst(1, &guid, &loc);
    assert!(!c.is_null());
    unsafe { fmi2FreeInstance(c) };
    // The URI forms of FMI 2.0 section 2.1 (file:///, file://localhost/, file:/), escapes
    // decoded.
    use super::instance::file_uri_path;
    for uri in [
        "file:///a/b%20c",
        "file://localhost/a/b%20c",
        "file:/a/b%20c",
    ] {
        assert_eq!(
            file_uri_path(uri).unwrap(),
            std::path::PathBuf::from("/a/b c")
        );
    }
    assert!(file_uri_path("file:///a/%zz").is_err());
    assert!(file_uri_path("/a/b").is_err());
}

/// The functions this FMU does not provide return fmi2Error and leave the instance as it was;
/// the Integer, Boolean and String accessors refuse any value reference.
#[test]
fn unsupported_functions_leave_the_state_unchanged() {
    let c = stepping(None);
    unsafe {
        let vr = [VR_T0];
        let mut x = [0.0];
        let order = [1];
        let calls = [
            fmi2GetDirectionalDerivative(
                c,
                vr.as_ptr(),
                1,
                vr.as_ptr(),
                1,
                x.as_ptr(),
                x.as_mut_ptr(),
            ),
            fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), x.as_ptr()),
            fmi2GetRealOutputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), x.as_mut_ptr()),
            fmi2CancelStep(c),
            fmi2GetStatus(c, 0, std::ptr::null_mut()),
            fmi2GetIntegerStatus(c, 0, std::ptr::null_mut()),
            fmi2GetStringStatus(c, 1, std::ptr::null_mut()),
            fmi2GetRealStatus(c, 0, x.as_mut_ptr()),
        ];
        assert!(calls.iter().all(|&s| s == FMI2_ERROR), "{calls:?}");
        assert_eq!(mode(c), Mode::Step);
        assert_logged_error(c, "status kind 0 is not available from fmi2GetRealStatus");
        let mut i = 0;
        let mut b = 0;
        let mut s: *const c_char = std::ptr::null();
        assert_eq!(fmi2GetInteger(c, vr.as_ptr(), 1, &mut i), FMI2_ERROR);
        assert_logged_error(c, "this FMU has no Integer variables");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2GetBoolean(c, vr.as_ptr(), 1, &mut b), FMI2_ERROR);
        assert_eq!(fmi2GetString(c, vr.as_ptr(), 1, &mut s), FMI2_ERROR);
        assert_eq!(fmi2SetInteger(c, vr.as_ptr(), 1, &i), FMI2_ERROR);
        assert_eq!(fmi2SetBoolean(c, vr.as_ptr(), 1, &b), FMI2_ERROR);
        assert_eq!(fmi2SetString(c, vr.as_ptr(), 1, &s), FMI2_ERROR);
        let unknown = [c"logEverything".as_ptr()];
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, unknown.as_ptr()), FMI2_ERROR);
        assert_logged_error(c, "unknown log category \"logEverything\"");
        fmi2FreeInstance(c);
    }
}

/// Issue 17, item 2: the FMU's calculated parameter `unconverged_modes_unstable_below` is the
/// flagged speed (the flutter speed the FMU reports, the model's at M), 0 when not flagged, and
/// the warning goes to the logger (fmi2Warning, logStatusWarning) when logging is on.
#[test]
fn the_unconverged_mode_flag_is_a_variable_and_a_logged_warning() {
    let (settings, design) = crate::tests::flagged_case();
    let core = towsteer_core::PlateModel::new(settings.clone())
        .unwrap()
        .analyse(&design)
        .unwrap();
    let flag = core.unconverged.expect("the case is flagged by the core");
    let res = FmuResources::new(design, settings);
    let warnings = |c| -> Vec<(String, String)> {
        logged(c)
            .into_iter()
            .filter(|(s, _, _)| *s == FMI2_WARNING)
            .map(|(_, cat, m)| (cat, m))
            .collect()
    };
    for logging_on in [true, false] {
        let c = instantiate(&res, logging_on);
        unsafe {
            assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
            assert_eq!(real(c, VR_UNCONVERGED), flag.speed);
            assert_eq!(real(c, VR_FLUTTER), flag.speed);
            let logged = warnings(c);
            if logging_on {
                assert_eq!(
                    logged,
                    [("logStatusWarning".to_string(), core.warning().unwrap())]
                );
            } else {
                assert!(logged.is_empty(), "{logged:?}");
                // Switched on for the category, it is logged at the next analysis.
                let cat = [c"logStatusWarning".as_ptr()];
                assert_eq!(fmi2SetDebugLogging(c, 1, 1, cat.as_ptr()), FMI2_OK);
                assert_eq!(fmi2SetReal(c, &VR_T0, 1, &26.0), FMI2_OK);
                assert!(real(c, VR_UNCONVERGED) >= 0.0);
                assert_eq!(fmi2SetReal(c, &VR_T0, 1, &25.0), FMI2_OK);
                assert_eq!(real(c, VR_UNCONVERGED), flag.speed);
                assert!(!warnings(c).is_empty());
            }
            fmi2FreeInstance(c);
        }
    }
    // The paper's plate: converged, 0 and no warning.
    let c = instantiate(&c1(), true);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(real(c, VR_UNCONVERGED), 0.0);
        assert!((real(c, VR_FLUTTER) - 31.149).abs() < 0.02);
        assert!(warnings(c).is_empty());
        fmi2FreeInstance(c);
    }
    // The model description declares it as a calculated parameter.
    let xml = model_description(&res, "2026-01-01T00:00:00Z");
    let at = xml
        .find("name=\"unconverged_modes_unstable_below\"")
        .unwrap();
    let e = &xml[at..at + xml[at..].find("</ScalarVariable>").unwrap()];
    assert!(e.contains("causality=\"calculatedParameter\""), "{e}");
    assert!(e.contains("unit=\"m/s\""), "{e}");
    assert!(xml.contains("<Category name=\"logStatusWarning\""));
}

/// Issue 16, item 4: the flutter margins are calculated parameters (finite when there is no
/// hump: margin 1, speed 0), equal to the C API's outputs, and a hump margin below 0.015 logs a
/// warning: the C1 knife edge, and the paper's C1 with straight fibres.
#[test]
fn the_flutter_margins_are_calculated_parameters() {
    let c = instantiate(&c1(), true);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(real(c, VR_HUMP_MARGIN), 1.0);
        assert_eq!(real(c, VR_HUMP_SPEED), 0.0);
        assert!((real(c, VR_SPEEDS_AT_DAMPING[1]) - 30.821).abs() < 0.01);
        assert!(logged(c).iter().all(|(s, _, _)| *s != FMI2_WARNING));
        fmi2FreeInstance(c);
    }
    let design = Design::new(vec![0.0, -45.0, 45.0], -11.0329, 61.5508);
    let plate = towsteer_core::PlateModel::new(Settings::default()).unwrap();
    let core = plate
        .margins(&design, &plate.analyse(&design).unwrap())
        .unwrap();
    let hump = core.hump.unwrap();
    let c = instantiate(&FmuResources::new(design, Settings::default()), true);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(real(c, VR_HUMP_MARGIN), hump.damping_ratio);
        assert_eq!(real(c, VR_HUMP_SPEED), hump.speed);
        for (vr, s) in VR_SPEEDS_AT_DAMPING.iter().zip(&core.speeds_at_damping) {
            assert_eq!(real(c, *vr), s.speed.unwrap());
        }
        let warned: Vec<_> = logged(c)
            .into_iter()
            .filter(|(s, cat, m)| {
                *s == FMI2_WARNING && cat == "logStatusWarning" && m.contains("hump margin")
            })
            .collect();
        assert_eq!(warned.len(), 1, "{warned:?}");
        fmi2FreeInstance(c);
    }
}

/// Issue 15, item 5: an FMU exported with the unsteady model steps the 8M-state finite-state
/// system (its state is that of the C API with aero_model 1, bit for bit), declares aero_model
/// = 1 and no gust input or flutter margins (those value references are unknown), reports the
/// unsteady flutter speed, and its saved states hold the 8M entries. The quasi-steady
/// resources and description have no trace of it.
#[test]
fn an_unsteady_fmu_steps_the_augmented_system() {
    use towsteer_core::Aerodynamics;
    let quasi = c1();
    assert!(!quasi.to_json().contains("aero"));
    assert!(!model_description(&quasi, "2026-01-01T00:00:00Z").contains("aero_model"));
    let mut res = c1();
    res.settings.aero = Aerodynamics::Unsteady;
    assert!(res.to_json().contains("\"aero\": \"unsteady\""));
    let back: FmuResources = serde_json::from_str(&res.to_json()).unwrap();
    assert_eq!(back, res);
    let xml = model_description(&res, "2026-01-01T00:00:00Z");
    assert!(
        xml.contains("unsteady strip aerodynamics (aero_model = 1"),
        "{xml}"
    );
    let names: Vec<String> = variables(&res).into_iter().map(|v| v.name).collect();
    assert!(names.iter().any(|n| n == "aero_model"));
    assert!(!names.iter().any(|n| n == "gust_velocity"));
    // The flutter margins are the unsteady model's.
    for present in ["hump_margin", "instability_speed_at_damping_0_01"] {
        assert!(names.iter().any(|n| n == present), "{present}");
    }

    let c = instantiate(&res, false);
    // The reference: the C API with aero_model 1, at rest at 1 mm, at 25 m/s.
    let m = crate::ts_model_new();
    let name = CString::new("aero_model").unwrap();
    let speed = CString::new("airspeed").unwrap();
    unsafe {
        assert_eq!(crate::ts_model_set_parameter(m, name.as_ptr(), 1.0), 0);
        assert_eq!(crate::ts_model_set_parameter(m, speed.as_ptr(), 25.0), 0);
        assert_eq!(crate::ts_model_reset_tip_deflection(m, 1e-3), 0);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(real(c, VR_AERO_MODEL), 1.0);
        let mut st = std::mem::zeroed::<crate::TsStability>();
        assert_eq!(crate::ts_model_evaluate(m, &mut st), 0);
        assert_eq!(real(c, VR_FLUTTER), st.flutter_speed);
        assert_eq!(real(c, VR_DIVERGENCE), st.divergence_speed);
        for vr in VR_NOT_UNSTEADY {
            let mut v = 0.0;
            assert_eq!(fmi2GetReal(c, &vr, 1, &mut v), FMI2_ERROR, "{vr}");
            assert_eq!(fmi2Reset(c), FMI2_OK);
            assert_eq!(fmi2SetReal(c, &vr, 1, &0.0), FMI2_ERROR, "{vr}");
            assert_eq!(fmi2Reset(c), FMI2_OK);
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
            assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        }
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        let mut t = 0.0;
        for _ in 0..50 {
            assert_eq!(fmi2DoStep(c, t, 1e-3, 1), FMI2_OK);
            assert_eq!(crate::ts_model_step(m, 1e-3), 0);
            t += 1e-3;
        }
        let inst = &*c.cast::<Instance>();
        assert_eq!(inst.model.z.len(), 96);
        assert_eq!(inst.model.z, (*m).z);
        let tip = CString::new("tip_deflection").unwrap();
        let mut w = 0.0;
        assert_eq!(crate::ts_model_get_output(m, tip.as_ptr(), &mut w), 0);
        assert_eq!(real(c, VR_TIP_DEFLECTION), w);
        assert_eq!(real(c, VR_MAX_GROWTH), st.max_growth_rate);
        assert!(real(c, VR_MAX_GROWTH) < 0.0, "stable at 25 m/s");
        // A saved state holds the 8M entries and continues the same way.
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), FMI2_OK);
        assert_eq!(fmi2DoStep(c, t, 1e-3, 1), FMI2_OK);
        let after = (*c.cast::<Instance>()).model.z.clone();
        assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
        assert_eq!(fmi2DoStep(c, t, 1e-3, 1), FMI2_OK);
        assert_eq!((*c.cast::<Instance>()).model.z, after);
        assert_eq!(fmi2FreeFMUstate(c, &mut state), FMI2_OK);
        fmi2FreeInstance(c);
        crate::ts_model_free(m);
    }
}
