//! Model Exchange through the FMI 2.0 exports (the FMI 3.0 ones share the code of `me` and
//! `derivatives`): the states and derivatives are those of the core's S(V) of paper Eq. 20,
//! integrated they follow the Co-Simulation FMU's exact step, the directional derivatives are
//! those of finite differences of the derivatives function, and the state machine refuses what
//! Model Exchange does not allow.

// The checks index the state, matrix and seed with the same subscripts, as the formulas do.
#![allow(clippy::needless_range_loop)]

use super::*;
use faer::linalg::solvers::Solve;
use towsteer_core::PlateModel;

/// C1 steered at M = 6 as an FMU with both interfaces of `version`.
pub(super) fn both(version: FmiVersion) -> FmuResources {
    let s = Settings {
        terms: 6,
        ..Settings::default()
    };
    FmuResources::new(Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83), s).with_interfaces(
        Interfaces {
            fmi_version: version,
            co_simulation: true,
            model_exchange: true,
        },
    )
}

/// An FMI 2.0 instance of `res` of type `fmu_type` (0 Model Exchange, 1 Co-Simulation).
fn instantiate_as(res: &FmuResources, fmu_type: Fmi2Type) -> Fmi2Component {
    let (location, guid) = resources_of(res);
    let location = CString::new(location).unwrap();
    let functions = callbacks();
    let c = unsafe {
        fmi2Instantiate(
            c"me".as_ptr(),
            fmu_type,
            guid.as_ptr(),
            location.as_ptr(),
            &functions,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    c
}

/// A Model Exchange instance in continuous-time mode at `airspeed` and `gust`.
fn continuous(res: &FmuResources, airspeed: f64, gust: f64) -> Fmi2Component {
    let c = instantiate_as(res, 0);
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        let vrs = [VR_AIRSPEED, VR_GUST];
        assert_eq!(
            fmi2SetReal(c, vrs.as_ptr(), 2, [airspeed, gust].as_ptr()),
            FMI2_OK
        );
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        assert_eq!(mode(c), Mode::Event);
        let mut info = std::mem::zeroed::<Fmi2EventInfo>();
        assert_eq!(fmi2NewDiscreteStates(c, &mut info), FMI2_OK);
        assert_eq!(info.new_discrete_states_needed, 0);
        assert_eq!(info.next_event_time_defined, 0);
        assert_eq!(fmi2EnterContinuousTimeMode(c), FMI2_OK);
        assert_eq!(mode(c), Mode::ContinuousTime);
    }
    c
}

fn states(c: Fmi2Component, n: usize) -> Vec<f64> {
    let mut x = vec![0.0; n];
    assert_eq!(
        unsafe { fmi2GetContinuousStates(c, x.as_mut_ptr(), n) },
        FMI2_OK
    );
    x
}

fn derivatives(c: Fmi2Component, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut d = vec![0.0; n];
    unsafe {
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), n), FMI2_OK);
        assert_eq!(fmi2GetDerivatives(c, d.as_mut_ptr(), n), FMI2_OK);
    }
    d
}

/// The derivatives are S(V) x + [0; -rho V A^-1 G] w_g of the core's system, the states start
/// at the static tip shape, and RK4 on them lands on the Co-Simulation FMU's exact step.
#[test]
fn model_exchange_integrates_to_the_co_simulation_response() {
    let res = both(FmiVersion::Fmi2);
    let (v, w) = (30.0, 0.5);
    let c = continuous(&res, v, w);
    let n = 4 * res.settings.terms;
    let x0 = states(c, n);
    assert!((real(c, VR_TIP_DEFLECTION) - 1e-3).abs() < 1e-15);
    let mut nominal = vec![0.0; n];
    assert_eq!(
        unsafe { fmi2GetNominalsOfContinuousStates(c, nominal.as_mut_ptr(), n) },
        FMI2_OK
    );
    assert!(nominal[..n / 2].iter().all(|&x| x == NOMINAL_Q));
    assert!(nominal[n / 2..].iter().all(|&x| x == NOMINAL_QDOT));

    // The core: S(V) of paper Eq. 20 and the gust column.
    let plate = PlateModel::new(res.settings.clone()).unwrap();
    let sys = plate.system(&res.design).unwrap();
    let s = sys.state_matrix(v);
    let g = plate.gust_forcing();
    let dofs = sys.dofs();
    let ag = sys
        .mass()
        .llt(faer::Side::Lower)
        .unwrap()
        .solve(&faer::Mat::from_fn(dofs, 1, |i, _| g[i]));
    let x: Vec<f64> = x0
        .iter()
        .enumerate()
        .map(|(i, v)| v * (1.0 + 0.1 * i as f64))
        .collect();
    let d = derivatives(c, &x);
    for i in 0..n {
        let mut want: f64 = (0..n).map(|j| s[(i, j)] * x[j]).sum();
        if i >= dofs {
            want -= 1.225 * v * w * ag[(i - dofs, 0)];
        }
        let scale: f64 = (0..n).map(|j| (s[(i, j)] * x[j]).abs()).sum::<f64>() + want.abs();
        assert!(
            (d[i] - want).abs() <= 1e-10 * scale,
            "{i}: {} vs {want}",
            d[i]
        );
    }

    // RK4 with steps well inside the top mode's period, against the exact Co-Simulation step.
    let omega_max = plate
        .modal(&res.design)
        .unwrap()
        .omega2
        .last()
        .unwrap()
        .sqrt();
    let (t_end, steps) = (0.02, (0.02 * omega_max / 0.05).ceil() as usize);
    let h = t_end / steps as f64;
    let mut x = x0.clone();
    let f = |t: f64, x: &[f64]| {
        assert_eq!(unsafe { fmi2SetTime(c, t) }, FMI2_OK);
        derivatives(c, x)
    };
    let axpy = |x: &[f64], k: &[f64], a: f64| -> Vec<f64> {
        x.iter().zip(k).map(|(x, k)| x + a * k).collect()
    };
    for k in 0..steps {
        let t = k as f64 * h;
        let k1 = f(t, &x);
        let k2 = f(t + h / 2.0, &axpy(&x, &k1, h / 2.0));
        let k3 = f(t + h / 2.0, &axpy(&x, &k2, h / 2.0));
        let k4 = f(t + h, &axpy(&x, &k3, h));
        for i in 0..n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    assert_eq!(
        unsafe { fmi2SetContinuousStates(c, x.as_ptr(), n) },
        FMI2_OK
    );
    let me_tip = real(c, VR_TIP_DEFLECTION);
    let me_shear = real(c, VR_ROOT_SHEAR);
    let cs = instantiate_as(&res, 1);
    unsafe {
        assert_eq!(fmi2SetupExperiment(cs, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(cs), FMI2_OK);
        let vrs = [VR_AIRSPEED, VR_GUST];
        assert_eq!(fmi2SetReal(cs, vrs.as_ptr(), 2, [v, w].as_ptr()), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(cs), FMI2_OK);
        assert_eq!(fmi2DoStep(cs, 0.0, t_end, 1), FMI2_OK);
    }
    let cs_tip = real(cs, VR_TIP_DEFLECTION);
    let cs_shear = real(cs, VR_ROOT_SHEAR);
    println!(
        "after {steps} RK4 steps: tip {me_tip:e} vs {cs_tip:e}, shear {me_shear:e} vs {cs_shear:e}"
    );
    assert!(
        (me_tip - cs_tip).abs() < 1e-7 * cs_tip.abs(),
        "{me_tip} vs {cs_tip}"
    );
    assert!(
        (me_shear - cs_shear).abs() < 1e-6 * cs_shear.abs(),
        "{me_shear} vs {cs_shear}"
    );
    // The Co-Simulation instance reads the same states (mapped from its modal state).
    let cs_x: Vec<f64> = (0..n as u32)
        .map(|i| {
            real(
                cs,
                VR_ELEMENTS0 + FMI2_ELEMENT_STRIDE * (i / (n as u32 / 2)) + i % (n as u32 / 2),
            )
        })
        .collect();
    let scale = x.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
    for i in 0..n / 2 {
        assert!((cs_x[i] - x[i]).abs() < 1e-6 * scale, "q[{i}]");
    }
    unsafe {
        fmi2FreeInstance(c);
        fmi2FreeInstance(cs);
    }
}

/// The value references of the FMI 2.0 elements of q (part 0) and q' (part 1).
fn element(part: u32, i: usize) -> u32 {
    VR_ELEMENTS0 + FMI2_ELEMENT_STRIDE * part + i as u32
}

/// fmi2GetDirectionalDerivative against central differences of the derivatives and outputs:
/// exact (to round-off) for the linear states and the gust and for the airspeed, on which
/// the equations are quadratic; to 1e-5 for the margins, eigenvalue functions of the airspeed.
#[test]
fn directional_derivatives_are_those_of_finite_differences() {
    let res = both(FmiVersion::Fmi2);
    let (v, w) = (28.0, 0.7);
    let c = continuous(&res, v, w);
    let n = 4 * res.settings.terms;
    let half = n / 2;
    let x: Vec<f64> = states(c, n)
        .iter()
        .enumerate()
        .map(|(i, s)| s + 1e-4 * ((i as f64) * 0.7).sin())
        .collect();
    assert_eq!(
        unsafe { fmi2SetContinuousStates(c, x.as_ptr(), n) },
        FMI2_OK
    );
    let mut unknowns: Vec<u32> = (0..half)
        .map(|i| VR_ELEMENTS0 + 2 * FMI2_ELEMENT_STRIDE + i as u32)
        .collect();
    unknowns.extend((0..half).map(|i| VR_ELEMENTS0 + 3 * FMI2_ELEMENT_STRIDE + i as u32));
    let linear_outputs = [
        VR_TIP_DEFLECTION,
        VR_TIP_TWIST,
        VR_ROOT_SHEAR,
        VR_ROOT_BENDING_MOMENT,
        VR_ROOT_TORQUE,
    ];
    let margins = [
        VR_MIN_DAMPING,
        VR_MAX_GROWTH,
        VR_ALL_MIN_DAMPING,
        VR_ALL_MAX_GROWTH,
    ];
    unknowns.extend(linear_outputs);
    unknowns.extend(margins);
    let mut knowns: Vec<u32> = (0..half).map(|i| element(0, i)).collect();
    knowns.extend((0..half).map(|i| element(1, i)));
    knowns.extend([VR_AIRSPEED, VR_GUST]);
    let read = |c: Fmi2Component| -> Vec<f64> {
        let mut out = vec![0.0; unknowns.len()];
        assert_eq!(
            unsafe { fmi2GetReal(c, unknowns.as_ptr(), unknowns.len(), out.as_mut_ptr()) },
            FMI2_OK
        );
        out
    };
    // Columns of the Jacobian and of its central differences, one per known.
    let mut jac = Vec::new();
    let mut fds = Vec::new();
    for (col, &known) in knowns.iter().enumerate() {
        let mut dv = vec![0.0; unknowns.len()];
        let status = unsafe {
            fmi2GetDirectionalDerivative(
                c,
                unknowns.as_ptr(),
                unknowns.len(),
                &known,
                1,
                &1.0,
                dv.as_mut_ptr(),
            )
        };
        assert_eq!(status, FMI2_OK, "{known}");
        // Central differences: 1e-4 on a state and 0.1 m/s on the gust (linear), 0.5 m/s on
        // the airspeed (quadratic: exact), and 1e-4 m/s for the margins.
        let difference = |h: f64| -> Vec<f64> {
            let at = |sign: f64| -> Vec<f64> {
                unsafe {
                    if col < n {
                        let mut y = x.clone();
                        y[col] += sign * h;
                        assert_eq!(fmi2SetContinuousStates(c, y.as_ptr(), n), FMI2_OK);
                    } else {
                        let base = if known == VR_AIRSPEED { v } else { w };
                        assert_eq!(fmi2SetReal(c, &known, 1, &(base + sign * h)), FMI2_OK);
                    }
                }
                let r = read(c);
                unsafe {
                    assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), n), FMI2_OK);
                    let vrs = [VR_AIRSPEED, VR_GUST];
                    assert_eq!(fmi2SetReal(c, vrs.as_ptr(), 2, [v, w].as_ptr()), FMI2_OK);
                }
                r
            };
            let (p, m) = (at(1.0), at(-1.0));
            p.iter().zip(&m).map(|(p, m)| (p - m) / (2.0 * h)).collect()
        };
        let h = match known {
            VR_AIRSPEED => 0.5,
            VR_GUST => 0.1,
            _ => 1e-4,
        };
        let mut fd = difference(h);
        if known == VR_AIRSPEED {
            let fine = difference(1e-4);
            for (k, u) in unknowns.iter().enumerate() {
                if margins.contains(u) {
                    fd[k] = fine[k];
                }
            }
        }
        jac.push(dv);
        fds.push(fd);
    }
    // Each entry against the largest of its row (the sums behind the loads and accelerations
    // cancel: their round-off is relative to the row, not to the entry).
    let mut worst: f64 = 0.0;
    for (k, &u) in unknowns.iter().enumerate() {
        let margin = margins.contains(&u);
        let row = (0..knowns.len()).fold(0.0, |m: f64, col| m.max(jac[col][k].abs()));
        for (col, &known) in knowns.iter().enumerate() {
            let (got, want) = (jac[col][k], fds[col][k]);
            let e = (got - want).abs() / row.max(1e-300);
            let tol = if margin { 1e-5 } else { 1e-9 };
            if !margin {
                worst = worst.max(e);
            }
            assert!(
                e < tol,
                "d{u}/d{known}: {got} vs {want} ({e:e} of the row's {row:e})"
            );
        }
    }
    println!("worst relative difference of the directional derivatives: {worst:e}");
    unsafe { fmi2FreeInstance(c) };
}

/// The Model Exchange state machine refuses, with fmi2Error and a logged reason, what it does
/// not allow; a Co-Simulation instance of the same FMU refuses the Model Exchange functions and
/// provides no directional derivatives.
#[test]
fn model_exchange_calls_out_of_place_are_errors() {
    let res = both(FmiVersion::Fmi2);
    let n = 4 * res.settings.terms;
    let c = instantiate_as(&res, 0);
    let x = vec![0.0; n];
    let mut d = vec![0.0; n];
    unsafe {
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), n), FMI2_ERROR);
        assert_logged_error(
            c,
            "fmi2SetContinuousStates is not allowed in the state instantiated",
        );
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        // Readable from the initialisation on.
        assert_eq!(fmi2GetContinuousStates(c, d.as_mut_ptr(), n), FMI2_OK);
        let (vr, seed, mut out) = (VR_TIP_DEFLECTION, 1.0, 0.0);
        assert_eq!(
            fmi2GetDirectionalDerivative(c, &vr, 1, &VR_AIRSPEED, 1, &seed, &mut out),
            FMI2_ERROR
        );
        assert_eq!(
            mode(c),
            Mode::Initialisation,
            "unsupported here, the state unchanged"
        );
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), n), FMI2_ERROR);
        assert_logged_error(c, "not allowed in the state event mode");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2EnterContinuousTimeMode(c), FMI2_OK);
        assert_eq!(fmi2GetDerivatives(c, d.as_mut_ptr(), n - 1), FMI2_ERROR);
        assert_logged_error(c, "the FMU has 24 continuous states");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2EnterContinuousTimeMode(c), FMI2_OK);
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), FMI2_ERROR);
        assert_logged_error(
            c,
            "fmi2DoStep is not allowed in the state continuous-time mode",
        );
        assert_eq!(fmi2Reset(c), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2EnterContinuousTimeMode(c), FMI2_OK);
        let bad = [f64::NAN; 24];
        assert_eq!(fmi2SetContinuousStates(c, bad.as_ptr(), n), FMI2_ERROR);
        assert_logged_error(c, "continuous state 0 must be a finite number, got NaN");
        assert_eq!(fmi2Reset(c), FMI2_OK);
        // Setting a state as a variable is refused: it is set through fmi2SetContinuousStates.
        let q1 = element(0, 0);
        assert_eq!(fmi2SetReal(c, &q1, 1, &0.0), FMI2_ERROR);
        assert_logged_error(c, "set the states with fmi2SetContinuousStates");
        fmi2FreeInstance(c);
    }
    let cs = instantiate_as(&res, 1);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(cs), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(cs), FMI2_OK);
        let (vr, seed, mut out) = (VR_TIP_DEFLECTION, 1.0, 0.0);
        assert_eq!(
            fmi2GetDirectionalDerivative(cs, &vr, 1, &VR_AIRSPEED, 1, &seed, &mut out),
            FMI2_ERROR
        );
        assert_logged_error(cs, "providesDirectionalDerivative=\"false\"");
        assert_eq!(mode(cs), Mode::Step);
        assert_eq!(fmi2EnterEventMode(cs), FMI2_ERROR);
        assert_logged_error(cs, "no event mode");
        fmi2FreeInstance(cs);
    }
    // A Co-Simulation-only FMU refuses a Model Exchange instance, and the reverse.
    let cs_only = c1();
    let (location, guid) = resources_of(&cs_only);
    let location = CString::new(location).unwrap();
    let f = callbacks();
    let me =
        unsafe { fmi2Instantiate(c"x".as_ptr(), 0, guid.as_ptr(), location.as_ptr(), &f, 0, 0) };
    assert!(me.is_null());
}

/// A Model Exchange state saved and restored continues bit for bit, directly and through its
/// serialised form; it cannot be restored into a Co-Simulation instance.
#[test]
fn model_exchange_states_are_saved_and_restored() {
    let res = both(FmiVersion::Fmi2);
    let n = 4 * res.settings.terms;
    let c = continuous(&res, 20.0, 0.0);
    let x: Vec<f64> = states(c, n).iter().map(|v| 2.0 * v).collect();
    unsafe {
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), n), FMI2_OK);
        assert_eq!(fmi2SetTime(c, 0.25), FMI2_OK);
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), FMI2_OK);
        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), FMI2_OK);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size),
            FMI2_OK
        );
        let d0 = derivatives(c, &x);
        let y = vec![1e-3; n];
        assert_eq!(fmi2SetContinuousStates(c, y.as_ptr(), n), FMI2_OK);
        assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
        assert_eq!(mode(c), Mode::ContinuousTime);
        assert_eq!(states(c, n), x);
        let mut back: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut back),
            FMI2_OK
        );
        assert_eq!(fmi2SetContinuousStates(c, y.as_ptr(), n), FMI2_OK);
        assert_eq!(fmi2SetFMUstate(c, back), FMI2_OK);
        let mut d = vec![0.0; n];
        assert_eq!(fmi2GetDerivatives(c, d.as_mut_ptr(), n), FMI2_OK);
        assert_eq!(d, d0);
        assert_eq!((*c.cast::<Instance>()).time, 0.25);
        let cs = instantiate_as(&res, 1);
        assert_eq!(fmi2SetFMUstate(cs, state), FMI2_ERROR);
        assert_logged_error(cs, "it is the state of a Model Exchange instance");
        assert_eq!(fmi2FreeFMUstate(c, &mut state), FMI2_OK);
        assert_eq!(fmi2FreeFMUstate(c, &mut back), FMI2_OK);
        fmi2FreeInstance(c);
        fmi2FreeInstance(cs);
    }
}
