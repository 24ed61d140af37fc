//! Structural checks: mass and stiffness properties, the Euler-Bernoulli cantilever.

use crate::common::{default_model, rel};
use towsteer_core::{Design, PlateModel, Settings};

/// First bending frequency of a [0]6 plate against the Euler-Bernoulli cantilever
/// f1 = (beta1 L)^2 / (2 pi L^2) sqrt(EI / m') with EI = D11 c, m' = rho0 h c, beta1 L = 1.875104.
/// With 0-degree plies bending and torsion decouple and the chordwise-rigid plate is that beam.
#[test]
fn unidirectional_plate_bends_like_euler_bernoulli_beam() {
    let s = Settings::default();
    let model = PlateModel::new(s.clone()).unwrap();
    let design = Design::new(vec![0.0; 3], 0.0, 0.0);
    let r = model.analyse(&design).unwrap();
    let lam = towsteer_core::structure::laminate::Laminate::new(&s, &design);
    let d11 = lam.bending_at(0.0)[0];
    let rho_h = s.surface_density(6);
    let beta = 1.875_104_068_711_961_f64;
    let f_eb = beta * beta / (2.0 * std::f64::consts::PI * s.span * s.span) * (d11 / rho_h).sqrt();
    let f1 = r.natural_frequencies_hz[0];
    println!("[0]6 first bending {f1:.5} Hz, Euler-Bernoulli {f_eb:.5} Hz");
    assert!(rel(f1, f_eb) < 0.01, "{f1} vs {f_eb}");
    // The Ritz space holds the beam's exact polynomial-free mode to high accuracy, too.
    assert!(rel(f1, f_eb) < 1e-6, "{f1} vs {f_eb}");
    // Second bending: (beta2 L) = 4.694091.
    let beta2 = 4.694_091_132_974_175_f64;
    let f_eb2 =
        beta2 * beta2 / (2.0 * std::f64::consts::PI * s.span * s.span) * (d11 / rho_h).sqrt();
    assert!(r
        .natural_frequencies_hz
        .iter()
        .any(|f| rel(*f, f_eb2) < 1e-4));
}

/// Mass symmetric positive definite, stiffness symmetric, for steered designs.
#[test]
fn mass_and_stiffness_are_symmetric_positive_definite() {
    let model = default_model();
    let sys = model
        .system(&Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83))
        .unwrap();
    let (a, e) = (sys.mass(), sys.stiffness());
    let n = sys.dofs();
    for i in 0..n {
        for j in 0..n {
            assert!((a[(i, j)] - a[(j, i)]).abs() <= 1e-14 * a[(i, i)].abs().max(a[(j, j)].abs()));
            assert!((e[(i, j)] - e[(j, i)]).abs() <= 1e-12 * e[(i, i)].abs().max(e[(j, j)].abs()));
        }
    }
    let ea = a.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    let ee = e.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    assert!(ea.iter().all(|v| *v > 0.0));
    assert!(ee.iter().all(|v| *v > 0.0));
    // The shifted-Legendre basis keeps the mass well conditioned (the monomials give ~1e13 at M = 8).
    let cond = ea.last().unwrap() / ea[0];
    println!("cond(A) at M = 12: {cond:.3e}");
    assert!(cond < 1e8, "cond(A) = {cond}");
}

/// The total mass: A_00-block sum weighted by the constant mode equals rho0 h s c.
#[test]
fn mass_integrates_the_plate() {
    let s = Settings::default();
    let model = PlateModel::new(s.clone()).unwrap();
    let sys = model.system(&Design::c1()).unwrap();
    // Kinetic energy of a rigid unit plunge is not in the clamped space; check instead the
    // generalised mass of f_0 = xi^2: rho h c s int xi^4 = rho h c s / 5.
    let a00 = sys.mass()[(0, 0)];
    let expect = s.surface_density(6) * s.chord * s.span / 5.0;
    assert!(rel(a00, expect) < 1e-14, "{a00} vs {expect}");
}
