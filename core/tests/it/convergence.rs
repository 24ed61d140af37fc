//! Convergence in the number M of spanwise terms (docs/model.md section 4): M = 10, 12 and 16 agree
//! to 1e-4 relative on C1 and C2, and large M gives no spurious roots.

use crate::common::rel;
use towsteer_core::{Design, PlateModel, Settings};

fn speeds(terms: usize, design: &Design) -> (f64, Option<f64>, Vec<f64>) {
    let model = PlateModel::new(Settings {
        terms,
        ..Settings::default()
    })
    .unwrap();
    let r = model.analyse(design).unwrap();
    (
        r.flutter.unwrap().speed,
        r.divergence_speed,
        r.natural_frequencies_hz,
    )
}

#[test]
fn flutter_and_divergence_converge_in_m() {
    for design in [
        Design::c1(),
        Design::c2(),
        Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83),
    ] {
        let (v12, d12, f12) = speeds(12, &design);
        let mut previous_f1 = f64::INFINITY;
        for terms in [6, 8, 10, 16] {
            let (v, d, f) = speeds(terms, &design);
            println!(
                "{:?} M = {terms}: flutter {v:.6} divergence {d:?} f1 {:.6}",
                design.layup, f[0]
            );
            if terms >= 10 {
                assert!(rel(v, v12) < 1e-4, "M = {terms}: {v} vs {v12}");
                match (d, d12) {
                    (Some(a), Some(b)) => assert!(rel(a, b) < 1e-4, "M = {terms}: {a} vs {b}"),
                    (None, None) => {}
                    other => panic!("divergence differs at M = {terms}: {other:?}"),
                }
                for k in 0..4 {
                    assert!(rel(f[k], f12[k]) < 1e-4);
                }
            }
            // Rayleigh-Ritz: frequencies decrease monotonically as the space grows.
            assert!(f[0] <= previous_f1 + 1e-9);
            previous_f1 = f[0];
        }
    }
}

/// For M = 16 .. 20 (the top of the accepted range) the mass stays positive definite, every
/// in-vacuo frequency is real and positive, the flutter speed is unchanged, and below the
/// flutter speed no eigenvalue of the full state matrix has a positive real part. The
/// eigenvalues are computed independently by faer, on the balanced modal state matrix (similar
/// to S(V) of paper Eq. 20) and on the raw physical-coordinate S(V) (beyond M = 20, where the
/// range once reached, A^-1 E spans so many orders of magnitude that a double-precision eigen
/// solver returns noise roots on the raw matrix, not on the balanced one).
#[test]
fn large_m_gives_no_spurious_roots() {
    let (v12, _, _) = speeds(12, &Design::c1());
    for terms in [16, 18, 20] {
        let model = PlateModel::new(Settings {
            terms,
            ..Settings::default()
        })
        .unwrap();
        let design = Design::c1();
        let r = model.analyse(&design).unwrap();
        assert!(r
            .natural_frequencies_hz
            .iter()
            .all(|f| f.is_finite() && *f > 0.0));
        let v = r.flutter.unwrap().speed;
        assert!(rel(v, v12) < 1e-4, "M = {terms}: {v} vs {v12}");
        let sys = model.system(&design).unwrap();
        let modal = sys.modal().unwrap();
        for speed in [5.0, 15.0, 25.0, 30.0] {
            let eig = modal.state_matrix(speed, modal.n).eigenvalues().unwrap();
            let worst = eig.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
            assert!(
                worst < 0.0,
                "M = {terms}, V = {speed}: spurious root with Re = {worst}"
            );
            let raw = sys.state_matrix(speed).eigenvalues().unwrap();
            let worst = raw.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
            assert!(
                worst < 0.0,
                "raw S(V), M = {terms}, V = {speed}: Re = {worst}"
            );
        }
        // Just above flutter exactly one pair is unstable.
        let eig = modal
            .state_matrix(v * 1.001, modal.n)
            .eigenvalues()
            .unwrap();
        let unstable = eig.iter().filter(|l| l.re > 0.0).count();
        assert_eq!(unstable, 2, "M = {terms}");
    }
}
