//! The FMI 3.0 exports called as a host would: the arrays are the core's matrices, frequencies
//! and mode shapes; Co-Simulation and Model Exchange run through their state machines; every
//! illegal call returns fmi3Error and logs why; instantiation refuses what the FMU does not
//! declare.

// The checks index the state, matrix and seed with the same subscripts, as the formulas do.
#![allow(clippy::needless_range_loop)]

use super::me::both;
use super::*;
use crate::fmi::fmi3::*;
use towsteer_core::PlateModel;

type Log = Vec<(i32, String, String)>;

/// An fmi3LogMessageCallback that appends to the `Log` behind the environment pointer.
unsafe extern "C" fn record(
    env: *mut c_void,
    status: i32,
    category: *const c_char,
    message: *const c_char,
) {
    let log = &mut *env.cast::<Log>();
    log.push((
        status,
        CStr::from_ptr(category).to_string_lossy().into_owned(),
        CStr::from_ptr(message).to_string_lossy().into_owned(),
    ));
}

/// The resources directory of `res` (a path with a trailing separator) and its token.
fn resource_path(res: &FmuResources) -> (CString, CString) {
    let (uri, guid) = resources_of(res);
    let path = uri.strip_prefix("file://").unwrap().to_string() + "/";
    (CString::new(path).unwrap(), guid)
}

fn cs(res: &FmuResources, log: &mut Log) -> Fmi3Instance {
    let (path, token) = resource_path(res);
    unsafe {
        fmi3InstantiateCoSimulation(
            c"cs".as_ptr(),
            token.as_ptr(),
            path.as_ptr(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            (log as *mut Log).cast(),
            Some(record),
            None,
        )
    }
}

fn me(res: &FmuResources, log: &mut Log) -> Fmi3Instance {
    let (path, token) = resource_path(res);
    unsafe {
        fmi3InstantiateModelExchange(
            c"me".as_ptr(),
            token.as_ptr(),
            path.as_ptr(),
            0,
            0,
            (log as *mut Log).cast(),
            Some(record),
        )
    }
}

fn get(c: Fmi3Instance, vr: u32, len: usize) -> Vec<f64> {
    let mut v = vec![f64::NAN; len];
    assert_eq!(
        unsafe { fmi3GetFloat64(c, &vr, 1, v.as_mut_ptr(), len) },
        FMI2_OK,
        "{vr}"
    );
    v
}

fn set(c: Fmi3Instance, vr: u32, value: f64) {
    assert_eq!(
        unsafe { fmi3SetFloat64(c, &vr, 1, &value, 1) },
        FMI2_OK,
        "{vr}"
    );
}

fn last_error(log: &Log) -> String {
    log.iter()
        .rev()
        .find(|(s, _, _)| *s == FMI2_ERROR)
        .map(|(_, cat, m)| {
            assert_eq!(cat, "logStatusError");
            m.clone()
        })
        .unwrap_or_default()
}

/// The status of a call: OK where `needle` is empty, else fmi3Error with `needle` in the last
/// logged error.
fn check(log: &Log, what: &str, status: Fmi3Status, needle: &str) {
    if needle.is_empty() {
        assert_eq!(status, FMI2_OK, "{what}");
    } else {
        assert_eq!(status, FMI2_ERROR, "{what}");
        let m = last_error(log);
        assert!(m.contains(needle), "{what}: {needle:?} not in {m:?}");
    }
}

/// A Co-Simulation run: the state matrix, the gust's input matrix, the natural frequencies and
/// the mode shapes are the core's; steps, saved states and the end are those of FMI 2.0.
#[test]
fn fmi3_co_simulation_gives_the_cores_arrays_and_steps() {
    let res = both(FmiVersion::Fmi3);
    let mut log = Log::new();
    let c = cs(&res, &mut log);
    assert!(!c.is_null(), "{log:?}");
    let n = 2 * res.settings.terms;
    let big = 2 * n;
    let v = 27.0;
    unsafe {
        assert_eq!(CStr::from_ptr(fmi3GetVersion()).to_str().unwrap(), "3.0");
        // Parameters and inputs are readable when instantiated; computed values are not.
        assert_eq!(get(c, VR_T0, 1), [-13.84]);
        let mut x = 0.0;
        assert_eq!(
            fmi3GetFloat64(c, &VR_TIP_DEFLECTION, 1, &mut x, 1),
            FMI2_ERROR
        );
        assert!(last_error(&log).contains("call fmi3EnterInitializationMode first"));
        assert_eq!(fmi3Reset(c), FMI2_OK);
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 1, 1.0), FMI2_OK);
        set(c, VR_AIRSPEED, v);
        assert_eq!(fmi3ExitInitializationMode(c), FMI2_OK);
    }
    let plate = PlateModel::new(res.settings.clone()).unwrap();
    let sys = plate.system(&res.design).unwrap();
    let s = sys.state_matrix(v);
    let got = get(c, VR_STATE_MATRIX, big * big);
    let scale = (0..big * big).fold(0.0, |m: f64, k| m.max(s[(k / big, k % big)].abs()));
    for k in 0..big * big {
        let want = s[(k / big, k % big)];
        assert!(
            (got[k] - want).abs() <= 1e-12 * scale,
            "S[{k}] = {} vs {want}",
            got[k]
        );
    }
    let g = get(c, VR_INPUT_MATRIX, big);
    assert!(g[..n].iter().all(|&x| x == 0.0));
    // A g = -rho V G, row by row.
    let gust = plate.gust_forcing();
    for i in 0..n {
        let ag: f64 = (0..n).map(|j| sys.mass()[(i, j)] * g[n + j]).sum();
        let want = -res.settings.air_density * v * gust[i];
        assert!(
            (ag - want).abs() < 1e-10 * want.abs().max(1e-3),
            "{i}: {ag} vs {want}"
        );
    }
    let modal = plate.modal(&res.design).unwrap();
    assert_eq!(
        get(c, VR_NATURAL_FREQUENCIES, n),
        modal.natural_frequencies_hz()
    );
    let nodes = GRID_SPAN_STATIONS * GRID_CHORD_STATIONS;
    let shapes = get(c, VR_MODE_SHAPES, n * nodes);
    let (gx, gy) = (get(c, VR_GRID_X, nodes), get(c, VR_GRID_Y, nodes));
    assert_eq!((gx[0], gx[nodes - 1]), (0.0, res.settings.span));
    assert_eq!((gy[0], gy[2]), (0.0, res.settings.chord));
    for j in 0..n {
        let row = &shapes[j * nodes..(j + 1) * nodes];
        let peak = row
            .iter()
            .fold(0.0, |m: f64, x| if x.abs() > m.abs() { *x } else { m });
        assert_eq!(peak, 1.0, "mode {j}");
        // At the clamped root every node is at rest.
        assert!(row[..GRID_CHORD_STATIONS].iter().all(|&x| x == 0.0));
    }
    // The first mode is bending: the tip's three nodes move nearly alike.
    let tip = &shapes[nodes - 3..nodes];
    assert!(tip.iter().all(|&x| x > 0.9), "{tip:?}");
    // Several variables at once, arrays and scalars concatenated; a wrong nValues is refused.
    let vrs = [VR_TIP_DEFLECTION, VR_NATURAL_FREQUENCIES, VR_AIRSPEED];
    let mut out = vec![0.0; n + 2];
    unsafe {
        assert_eq!(
            fmi3GetFloat64(c, vrs.as_ptr(), 3, out.as_mut_ptr(), n + 2),
            FMI2_OK
        );
        assert_eq!(out[n + 1], v);
        assert_eq!(
            fmi3GetFloat64(c, vrs.as_ptr(), 3, out.as_mut_ptr(), n + 1),
            FMI2_ERROR
        );
        assert!(last_error(&log).contains(&format!(
            "nValues is {} but the 3 variables have {}",
            n + 1,
            n + 2
        )));
        // fmi3Error leaves the instance terminated (after an error): reads work, steps do not.
        assert_eq!(get(c, VR_AIRSPEED, 1), [v]);
        let (mut event, mut term, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        assert_eq!(
            fmi3DoStep(c, 0.0, 1e-3, 1, &mut event, &mut term, &mut early, &mut last),
            FMI2_ERROR
        );
        assert!(last_error(&log).contains("call fmi3Reset or fmi3SetFMUState to recover"));
        assert_eq!(fmi3Reset(c), FMI2_OK);
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 1, 1.0), FMI2_OK);
        assert_eq!(fmi3ExitInitializationMode(c), FMI2_OK);
        let mut t = 0.0;
        for _ in 0..10 {
            assert_eq!(
                fmi3DoStep(c, t, 1e-3, 1, &mut event, &mut term, &mut early, &mut last),
                FMI2_OK
            );
            assert_eq!((event, term, early), (0, 0, 0));
            t += 1e-3;
            assert_eq!(last, t);
        }
        // A saved state continues bit for bit, also through its serialised form.
        let mut state: Fmi3FmuState = std::ptr::null_mut();
        assert_eq!(fmi3GetFMUState(c, &mut state), FMI2_OK);
        let mut size = 0;
        assert_eq!(fmi3SerializedFMUStateSize(c, state, &mut size), FMI2_OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(
            fmi3SerializeFMUState(c, state, bytes.as_mut_ptr(), size),
            FMI2_OK
        );
        let mut run = |c| {
            for k in 0..5 {
                let t0 = t + k as f64 * 1e-3;
                assert_eq!(
                    fmi3DoStep(c, t0, 1e-3, 1, &mut event, &mut term, &mut early, &mut last),
                    FMI2_OK
                );
            }
            get(c, VR_TIP_DEFLECTION, 1)[0]
        };
        let first = run(c);
        assert_eq!(fmi3SetFMUState(c, state), FMI2_OK);
        assert_eq!(run(c), first);
        let mut back: Fmi3FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut back),
            FMI2_OK
        );
        assert_eq!(fmi3SetFMUState(c, back), FMI2_OK);
        assert_eq!(run(c), first);
        // Past the stop time of 1 s, a step is an error.
        assert_eq!(
            fmi3DoStep(c, last, 2.0, 1, &mut event, &mut term, &mut early, &mut last),
            FMI2_ERROR
        );
        assert!(last_error(&log).contains("after the stopTime"));
        assert_eq!(fmi3FreeFMUState(c, &mut state), FMI2_OK);
        assert_eq!(fmi3FreeFMUState(c, &mut back), FMI2_OK);
        assert!(state.is_null() && back.is_null());
        fmi3FreeInstance(c);
        fmi3FreeInstance(std::ptr::null_mut());
    }
}

/// A Model Exchange run: the states are [q; q'], their derivatives those of the state matrix
/// output, the directional derivative of der(q_dot) along a state seed is S(V) times it, and the
/// root loads equal those of a Co-Simulation instance at the same state.
#[test]
fn fmi3_model_exchange_runs_with_array_states() {
    let res = both(FmiVersion::Fmi3);
    let mut log = Log::new();
    let c = me(&res, &mut log);
    assert!(!c.is_null(), "{log:?}");
    let n = 2 * res.settings.terms;
    let big = 2 * n;
    let (v, w) = (24.0, 0.3);
    unsafe {
        let mut count = 0;
        assert_eq!(fmi3GetNumberOfContinuousStates(c, &mut count), FMI2_OK);
        assert_eq!(count, big);
        assert_eq!(fmi3GetNumberOfEventIndicators(c, &mut count), FMI2_OK);
        assert_eq!(count, 0);
        assert_eq!(
            fmi3EnterInitializationMode(c, 1, 1e-8, 0.0, 0, 0.0),
            FMI2_OK
        );
        set(c, VR_AIRSPEED, v);
        set(c, VR_GUST, w);
        assert_eq!(fmi3ExitInitializationMode(c), FMI2_OK);
        let flags: [*mut u8; 5] = std::array::from_fn(|_| Box::into_raw(Box::new(9u8)));
        let mut next = f64::NAN;
        assert_eq!(
            fmi3UpdateDiscreteStates(
                c, flags[0], flags[1], flags[2], flags[3], flags[4], &mut next
            ),
            FMI2_OK
        );
        assert!(flags.iter().all(|&p| *p == 0));
        for p in flags {
            drop(Box::from_raw(p));
        }
        assert_eq!(fmi3EnterContinuousTimeMode(c), FMI2_OK);
        let mut x = vec![0.0; big];
        assert_eq!(fmi3GetContinuousStates(c, x.as_mut_ptr(), big), FMI2_OK);
        // The state arrays are the same values.
        assert_eq!(get(c, VR_Q, n), x[..n]);
        assert_eq!(get(c, VR_QDOT, n), x[n..]);
        for (i, xi) in x.iter_mut().enumerate() {
            *xi += 1e-4 * (i as f64).cos();
        }
        assert_eq!(fmi3SetTime(c, 0.1), FMI2_OK);
        assert_eq!(fmi3SetContinuousStates(c, x.as_ptr(), big), FMI2_OK);
        let mut d = vec![0.0; big];
        assert_eq!(
            fmi3GetContinuousStateDerivatives(c, d.as_mut_ptr(), big),
            FMI2_OK
        );
        assert_eq!(get(c, VR_DER_Q, n), d[..n]);
        assert_eq!(get(c, VR_DER_QDOT, n), d[n..]);
        let s = get(c, VR_STATE_MATRIX, big * big);
        let g = get(c, VR_INPUT_MATRIX, big);
        for i in 0..big {
            let want: f64 = (0..big).map(|j| s[i * big + j] * x[j]).sum::<f64>() + g[i] * w;
            let scale: f64 = (0..big).map(|j| (s[i * big + j] * x[j]).abs()).sum::<f64>() + 1e-300;
            assert!((d[i] - want).abs() <= 1e-12 * scale, "{i}");
        }
        // The directional derivative of der(q_dot) for a seed on q_dot is the lower right block.
        let seed: Vec<f64> = (0..n).map(|j| if j == 3 { 1.0 } else { 0.0 }).collect();
        let mut sens = vec![0.0; n];
        assert_eq!(
            fmi3GetDirectionalDerivative(
                c,
                &VR_DER_QDOT,
                1,
                &VR_QDOT,
                1,
                seed.as_ptr(),
                n,
                sens.as_mut_ptr(),
                n
            ),
            FMI2_OK
        );
        for i in 0..n {
            assert_eq!(sens[i], s[(n + i) * big + n + 3], "{i}");
        }
        // ... and of the state matrix along the airspeed is dS/dV: its zero upper blocks stay.
        let mut ds = vec![0.0; big * big];
        assert_eq!(
            fmi3GetDirectionalDerivative(
                c,
                &VR_STATE_MATRIX,
                1,
                &VR_AIRSPEED,
                1,
                &1.0,
                1,
                ds.as_mut_ptr(),
                big * big
            ),
            FMI2_OK
        );
        assert!(ds[..n * big].iter().all(|&x| x == 0.0));
        assert_eq!(
            fmi3GetDirectionalDerivative(
                c,
                &VR_DER_QDOT,
                1,
                &VR_QDOT,
                1,
                seed.as_ptr(),
                n,
                sens.as_mut_ptr(),
                n - 1
            ),
            FMI2_ERROR
        );
        assert!(last_error(&log).contains("nSensitivity is 11"));
        assert_eq!(fmi3Reset(c), FMI2_OK);
        // The root loads of Model Exchange and Co-Simulation at the same (initial) state.
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
        set(c, VR_AIRSPEED, v);
        set(c, VR_GUST, w);
        let mut co_log = Log::new();
        let co = cs(&res, &mut co_log);
        assert_eq!(
            fmi3EnterInitializationMode(co, 0, 0.0, 0.0, 0, 0.0),
            FMI2_OK
        );
        set(co, VR_AIRSPEED, v);
        set(co, VR_GUST, w);
        for vr in [VR_ROOT_SHEAR, VR_ROOT_BENDING_MOMENT, VR_ROOT_TORQUE] {
            let (a, b) = (get(c, vr, 1)[0], get(co, vr, 1)[0]);
            assert!((a - b).abs() < 1e-9 * b.abs(), "{vr}: {a} vs {b}");
        }
        fmi3FreeInstance(co);
        fmi3FreeInstance(c);
    }
}

/// Calls the FMI 3.0 state machine or this FMU does not allow: fmi3Error, each with a logged
/// reason; what the FMU has none of leaves the instance as it was.
#[test]
fn fmi3_illegal_calls_are_errors_with_a_logged_reason() {
    let res = both(FmiVersion::Fmi3);
    let mut log = Log::new();
    let c = cs(&res, &mut log);
    let (mut b, mut t) = (0u8, 0.0);
    let vr = [VR_T0];
    let mut i = 0i32;
    unsafe {
        // Each call in turn: OK where no reason is given, else fmi3Error with the reason logged.
        macro_rules! expect {
            ($what:expr, $call:expr, $needle:expr) => {{
                let status = $call;
                check(&log, $what, status, $needle);
            }};
        }
        expect!(
            "DoStep before initialisation",
            fmi3DoStep(c, 0.0, 1e-3, 1, &mut b, &mut b, &mut b, &mut t),
            "fmi3DoStep is not allowed in the state instantiated"
        );
        expect!("Reset", fmi3Reset(c), "");
        expect!(
            "ExitInitializationMode when instantiated",
            fmi3ExitInitializationMode(c),
            "fmi3ExitInitializationMode is not allowed in the state instantiated"
        );
        expect!("Reset", fmi3Reset(c), "");
        expect!(
            "GetInt32",
            fmi3GetInt32(c, vr.as_ptr(), 1, &mut i, 1),
            "this FMU has no Int32 variables"
        );
        expect!(
            "GetClock",
            fmi3GetClock(c, vr.as_ptr(), 1, &mut b),
            "this FMU has no Clock variables"
        );
        expect!(
            "GetIntervalDecimal",
            fmi3GetIntervalDecimal(c, vr.as_ptr(), 1, &mut t, &mut i),
            "this FMU has no clocks"
        );
        expect!(
            "EnterConfigurationMode",
            fmi3EnterConfigurationMode(c),
            "no structural parameters"
        );
        expect!("Reset", fmi3Reset(c), "");
        expect!(
            "EnterEventMode in Co-Simulation",
            fmi3EnterEventMode(c),
            "no event mode"
        );
        expect!("Reset", fmi3Reset(c), "");
        expect!(
            "UpdateDiscreteStates in Co-Simulation",
            fmi3UpdateDiscreteStates(c, &mut b, &mut b, &mut b, &mut b, &mut b, &mut t),
            "a Model Exchange function"
        );
        expect!("Reset", fmi3Reset(c), "");
        expect!(
            "GetAdjointDerivative",
            fmi3GetAdjointDerivative(c, vr.as_ptr(), 1, vr.as_ptr(), 1, &t, 1, &mut t, 1),
            "providesAdjointDerivatives"
        );
        expect!(
            "GetDirectionalDerivative in Co-Simulation",
            fmi3GetDirectionalDerivative(c, vr.as_ptr(), 1, vr.as_ptr(), 1, &t, 1, &mut t, 1),
            "providesDirectionalDerivatives=\"false\""
        );
        expect!(
            "GetOutputDerivatives",
            fmi3GetOutputDerivatives(c, vr.as_ptr(), 1, &i, &mut t, 1),
            "maxOutputDerivativeOrder"
        );
        expect!(
            "SetFloat64 of an output",
            fmi3SetFloat64(c, &VR_TIP_DEFLECTION, 1, &0.0, 1),
            "calculated by the FMU and cannot be set"
        );
        expect!("Reset", fmi3Reset(c), "");
        expect!(
            "SetFloat64 out of range",
            fmi3SetFloat64(c, &VR_AIR_DENSITY, 1, &20.0, 1),
            "air_density must lie in [0.001, "
        );
        expect!("Reset", fmi3Reset(c), "");
        expect!(
            "unknown value reference",
            fmi3SetFloat64(c, &999, 1, &0.0, 1),
            "unknown value reference 999"
        );
        expect!("Reset", fmi3Reset(c), "");
        expect!(
            "an fmi2 function on an fmi3 instance",
            fmi2EnterInitializationMode(c),
            "use the fmi3 functions"
        );
        // An unsupported function leaves the state: the run goes on.
        assert_eq!(fmi3Reset(c), FMI2_OK);
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
        assert_eq!(fmi3ExitInitializationMode(c), FMI2_OK);
        assert_eq!(
            fmi3GetAdjointDerivative(c, vr.as_ptr(), 1, vr.as_ptr(), 1, &t, 1, &mut t, 1),
            FMI2_ERROR
        );
        assert_eq!(
            fmi3DoStep(c, 0.0, 1e-3, 1, &mut b, &mut b, &mut b, &mut t),
            FMI2_OK
        );
        fmi3FreeInstance(c);
    }
    // Instantiation refuses what the FMU does not declare, with the reason logged.
    let mut log = Log::new();
    let cs_only = c1().with_interfaces(Interfaces {
        fmi_version: FmiVersion::Fmi3,
        co_simulation: true,
        model_exchange: false,
    });
    assert!(me(&cs_only, &mut log).is_null());
    assert!(
        last_error(&log)
            .contains("exported for FMI 3.0 Co-Simulation only, not FMI 3.0 Model Exchange"),
        "{log:?}"
    );
    assert!(me(&c1(), &mut log).is_null());
    assert!(
        last_error(&log).contains("exported for FMI 2.0 Co-Simulation only"),
        "{log:?}"
    );
    let (path, token) = resource_path(&res);
    unsafe {
        let c = fmi3InstantiateCoSimulation(
            c"x".as_ptr(),
            token.as_ptr(),
            path.as_ptr(),
            0,
            0,
            1,
            0,
            std::ptr::null(),
            0,
            (&mut log as *mut Log).cast(),
            Some(record),
            None,
        );
        assert!(c.is_null());
        assert!(last_error(&log).contains("eventModeUsed must be false"));
        let c = fmi3InstantiateModelExchange(
            c"x".as_ptr(),
            c"{00000000-0000-0000-0000-000000000000}".as_ptr(),
            path.as_ptr(),
            0,
            0,
            (&mut log as *mut Log).cast(),
            Some(record),
        );
        assert!(c.is_null());
        assert!(last_error(&log).contains("instantiationToken"));
        let c = fmi3InstantiateScheduledExecution(
            c"x".as_ptr(),
            token.as_ptr(),
            path.as_ptr(),
            0,
            0,
            (&mut log as *mut Log).cast(),
            Some(record),
            None,
            None,
            None,
        );
        assert!(c.is_null());
        assert!(last_error(&log).contains("Scheduled Execution"));
    }
}

/// An FMI 3.0 Co-Simulation FMU of the unsteady model: its state matrix is the 8M x 8M
/// finite-state matrix of the core, it has no gust input, no input matrix and no root loads,
/// and it steps as the FMI 2.0 one does.
#[test]
fn fmi3_unsteady_co_simulation_gives_the_finite_state_matrix() {
    let mut unsteady = c1();
    unsteady.settings.aero = towsteer_core::Aerodynamics::Unsteady;
    let res = unsteady.with_interfaces(Interfaces {
        fmi_version: FmiVersion::Fmi3,
        co_simulation: true,
        model_exchange: false,
    });
    let mut log = Log::new();
    let c = cs(&res, &mut log);
    assert!(!c.is_null(), "{log:?}");
    let big = 8 * res.settings.terms;
    let v = 20.0;
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
        set(c, VR_AIRSPEED, v);
        assert_eq!(fmi3ExitInitializationMode(c), FMI2_OK);
        let plate = PlateModel::new(res.settings.clone()).unwrap();
        let want = plate.unsteady_system(&res.design).unwrap().state_matrix(v);
        assert_eq!(get(c, VR_STATE_MATRIX, big * big), want);
        for vr in [VR_GUST, VR_INPUT_MATRIX, VR_ROOT_SHEAR] {
            let mut x = [0.0; 1];
            assert_eq!(
                fmi3GetFloat64(c, &vr, 1, x.as_mut_ptr(), 1),
                FMI2_ERROR,
                "{vr}"
            );
            assert!(last_error(&log).contains("no gust input and no root loads"));
            assert_eq!(fmi3Reset(c), FMI2_OK);
            assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
            set(c, VR_AIRSPEED, v);
            assert_eq!(fmi3ExitInitializationMode(c), FMI2_OK);
        }
        let (mut b, mut t) = (0u8, 0.0);
        assert_eq!(
            fmi3DoStep(c, 0.0, 1e-3, 1, &mut b, &mut b, &mut b, &mut t),
            FMI2_OK
        );
        assert!(get(c, VR_TIP_DEFLECTION, 1)[0].is_finite());
        fmi3FreeInstance(c);
    }
}
