//! The generic entry: user-supplied A, B, C, E. Reference: the Wright & Cooper binary flexible
//! wing (Introduction to Aircraft Aeroelasticity and Loads, the binary flutter model; values of
//! docs/model.md section 8): flutter 154.35 m/s at 8.12 Hz, divergence 273.3 m/s.

use faer::Mat;
use towsteer_core::{stability, AeroelasticSystem, StabilityOptions, SystemError};

/// The binary model of Wright & Cooper: rigid flap and pitch about the flexural axis x_f of a
/// uniform wing, z = y kappa (flap at the root) and a spanwise-uniform pitch theta, with uncoupled
/// flap and pitch frequencies of 5 and 10 Hz (k = omega^2 times the diagonal inertia) and strip
/// theory with constant lift slope a and the unsteady pitch damping M_thetadot.
fn wright_cooper() -> AeroelasticSystem {
    let (s, c, m) = (7.5_f64, 2.0_f64, 100.0_f64);
    let xf = 0.48 * c;
    let e = xf / c - 0.25;
    let (a, mtd) = (2.0 * std::f64::consts::PI, -1.2);
    let a11 = m * s.powi(3) * c / 3.0;
    let a12 = m * s * s / 2.0 * (c * c / 2.0 - c * xf);
    let a22 = m * s * (c.powi(3) / 3.0 - c * c * xf + xf * xf * c);
    let wf = 2.0 * std::f64::consts::PI * 5.0;
    let wt = 2.0 * std::f64::consts::PI * 10.0;
    let mass = Mat::from_fn(2, 2, |i, j| [[a11, a12], [a12, a22]][i][j]);
    let stiff = Mat::from_fn(2, 2, |i, j| {
        [[wf * wf * a11, 0.0], [0.0, wt * wt * a22]][i][j]
    });
    let b = Mat::from_fn(2, 2, |i, j| {
        [
            [c * s.powi(3) * a / 6.0, 0.0],
            [-c * c * s * s * e * a / 4.0, -c.powi(3) * s * mtd / 8.0],
        ][i][j]
    });
    let cm = Mat::from_fn(2, 2, |i, j| {
        [[0.0, c * s * s * a / 4.0], [0.0, -c * c * s * e * a / 2.0]][i][j]
    });
    AeroelasticSystem::new(mass, b, cm, stiff, 1.225).unwrap()
}

/// Lowest speed on a `step` grid at which the 2n x 2n state matrix has an oscillatory root with
/// a positive real part (brute force with faer's eigen solver).
fn brute_force_flutter(
    sys: &AeroelasticSystem,
    from: f64,
    to: f64,
    step: f64,
) -> Option<(f64, f64)> {
    let mut v = from;
    while v <= to {
        let eig = sys.state_matrix(v).eigenvalues().unwrap();
        if let Some(l) = eig.iter().find(|l| l.im > 1e-6 && l.re > 0.0) {
            return Some((v, l.im / (2.0 * std::f64::consts::PI)));
        }
        v += step;
    }
    None
}

/// docs/model.md section 8: flutter 154.35 m/s at 8.12 Hz, divergence 273.3 m/s (tolerance 0.05 %);
/// the solver's flutter speed also agrees with an independent brute-force sweep (faer, 0.01 m/s
/// grid; numpy gives 154.36 m/s, 8.121 Hz on the same grid).
#[test]
fn wright_cooper_binary_wing() {
    let sys = wright_cooper();
    let opts = StabilityOptions {
        v_max: 400.0,
        ..StabilityOptions::default()
    };
    let r = stability::analyse(&sys.modal().unwrap(), &opts).unwrap();
    let f = r.flutter.unwrap();
    println!(
        "W&C: flutter {:.3} m/s at {:.3} Hz, divergence {:?}",
        f.speed, f.frequency_hz, r.divergence_speed
    );
    let (vb, fb) = brute_force_flutter(&sys, 140.0, 170.0, 0.01).unwrap();
    assert!(
        f.speed <= vb && f.speed > vb - 0.01,
        "{} vs brute force {vb}",
        f.speed
    );
    assert!(
        (f.frequency_hz - fb).abs() < 0.01,
        "{} vs {fb}",
        f.frequency_hz
    );
    assert!((f.speed / 154.35 - 1.0).abs() < 5e-4, "{}", f.speed);
    assert!(
        (f.frequency_hz / 8.12 - 1.0).abs() < 5e-4,
        "{}",
        f.frequency_hz
    );
    let d = r.divergence_speed.unwrap();
    assert!((d / 273.3 - 1.0).abs() < 5e-4, "{d}");
    // Divergence is det(E + rho V^2 C) = 0; C has a zero first column, so in closed form
    // V^2 = E22 / (rho c^2 s e a / 2).
    let e22 = sys.stiffness()[(1, 1)];
    let closed = (e22 / (1.225 * 4.0 * 7.5 * 0.23 * 2.0 * std::f64::consts::PI / 2.0)).sqrt();
    assert!((d - closed).abs() < 1e-9 * closed);
    // Below the ceiling only.
    let low = StabilityOptions {
        v_max: 140.0,
        ..opts
    };
    let r = stability::analyse(&sys.modal().unwrap(), &low).unwrap();
    assert!(r.flutter.is_none() && r.divergence_speed.is_none() && r.instability_speed().is_none());
}

#[test]
fn generic_entry_rejects_bad_matrices() {
    let ok = wright_cooper();
    let (a, b, c, e) = (
        ok.mass().clone(),
        ok.aero_damping().clone(),
        ok.aero_stiffness().clone(),
        ok.stiffness().clone(),
    );
    let bad_shape = Mat::<f64>::zeros(3, 3);
    assert!(matches!(
        AeroelasticSystem::new(a.clone(), bad_shape, c.clone(), e.clone(), 1.225),
        Err(SystemError::Shape { name: "B", .. })
    ));
    let mut nan = e.clone();
    nan[(0, 1)] = f64::NAN;
    let err = AeroelasticSystem::new(a.clone(), b.clone(), c.clone(), nan, 1.225).unwrap_err();
    assert!(err.to_string().contains("non-finite"), "{err}");
    let mut asym = a.clone();
    asym[(0, 1)] += 1.0;
    assert!(matches!(
        AeroelasticSystem::new(asym, b.clone(), c.clone(), e.clone(), 1.225),
        Err(SystemError::NotSymmetric { name: "A", .. })
    ));
    let neg = Mat::from_fn(2, 2, |i, j| if i == j { -1.0 } else { 0.0 });
    assert!(matches!(
        AeroelasticSystem::new(a.clone(), b.clone(), c.clone(), neg, 1.225),
        Err(SystemError::NotPositiveDefinite { name: "E", .. })
    ));
    assert!(matches!(
        AeroelasticSystem::new(a, b, c, e, -1.0),
        Err(SystemError::AirDensity(_))
    ));
}
