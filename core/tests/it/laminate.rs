//! Laminate identities (docs/model.md section 3).

use approx::assert_relative_eq;
use proptest::prelude::*;
use towsteer_core::structure::laminate::{Laminate, Ply};
use towsteer_core::{Design, Settings};

fn max_abs(d: &[f64; 6]) -> f64 {
    d.iter().fold(0.0, |m, v| m.max(v.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]
    /// D from lamination parameters equals the direct ply sum to round-off (1e-12 relative to
    /// the largest entry) for random half stacks of 1..8 plies and random tow angles, anywhere
    /// along the span.
    #[test]
    fn lamination_parameters_equal_ply_sum(
        layup in prop::collection::vec(-90.0f64..90.0, 1..8),
        t0 in -90.0f64..90.0,
        t1 in -90.0f64..90.0,
        xi in 0.0f64..=1.0,
    ) {
        let lam = Laminate::new(&Settings::default(), &Design::new(layup, t0, t1));
        let a = lam.bending_at(xi);
        let b = lam.bending_by_ply_sum(xi);
        let scale = max_abs(&b);
        for k in 0..6 {
            prop_assert!((a[k] - b[k]).abs() <= 1e-12 * scale, "D[{}]: {} vs {}", k, a[k], b[k]);
        }
    }

    /// Per-ply tow paths: D from lamination parameters equals the ply sum, and each ply follows
    /// its own path.
    #[test]
    fn per_ply_tow_paths_equal_ply_sum(
        plies in prop::collection::vec((-90.0f64..90.0, -90.0f64..90.0, -90.0f64..90.0), 1..8),
        xi in 0.0f64..=1.0,
    ) {
        let layup: Vec<f64> = plies.iter().map(|p| p.0).collect();
        let tow: Vec<[f64; 2]> = plies.iter().map(|p| [p.1, p.2]).collect();
        let lam = Laminate::new(&Settings::default(), &Design::with_ply_tow(layup, tow));
        let (a, b) = (lam.bending_at(xi), lam.bending_by_ply_sum(xi));
        let scale = max_abs(&b);
        for k in 0..6 {
            prop_assert!((a[k] - b[k]).abs() <= 1e-12 * scale, "D[{}]: {} vs {}", k, a[k], b[k]);
        }
        for (k, p) in plies.iter().enumerate() {
            let expected = p.0 + p.1 + (p.2 - p.1) * xi;
            prop_assert!((lam.ply_angle(k, xi).to_degrees() - expected).abs() < 1e-10);
        }
    }

    /// Lamination parameters of any stack lie in the unit box and satisfy zeta9^2 + zeta11^2 <= 1.
    #[test]
    fn lamination_parameters_are_bounded(
        layup in prop::collection::vec(-180.0f64..180.0, 1..8),
        t0 in -90.0f64..90.0, t1 in -90.0f64..90.0, xi in 0.0f64..=1.0,
    ) {
        let lp = Laminate::new(&Settings::default(), &Design::new(layup, t0, t1)).lamination_parameters_at(xi);
        for z in [lp.z9, lp.z10, lp.z11, lp.z12] {
            prop_assert!(z.abs() <= 1.0 + 1e-14);
        }
        prop_assert!(lp.z9 * lp.z9 + lp.z11 * lp.z11 <= 1.0 + 1e-14);
    }
}

/// Per-ply tow angles that are all equal give exactly the shared-tow laminate.
#[test]
fn equal_per_ply_tow_is_the_shared_tow() {
    let s = Settings::default();
    let shared = Laminate::new(&s, &Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83));
    let per_ply = Laminate::new(
        &s,
        &Design::with_ply_tow(vec![0.0, -45.0, 45.0], vec![[-13.84, 62.83]; 3]),
    );
    for xi in [0.0, 0.31, 1.0] {
        assert_eq!(shared.bending_at(xi), per_ply.bending_at(xi));
    }
    let different = Laminate::new(
        &s,
        &Design::with_ply_tow(
            vec![0.0, -45.0, 45.0],
            vec![[-13.84, 62.83], [0.0, 0.0], [-13.84, 62.83]],
        ),
    );
    assert_ne!(shared.bending_at(0.5), different.bending_at(0.5));
}

/// The D66 erratum of docs/model.md section 3: for 0-degree plies D66 = h^3/12 G12 (the paper's
/// Eq. 12 would give h^3/12 (G12 + 2 U3)).
#[test]
fn d66_of_unidirectional_plies_is_the_shear_modulus() {
    let s = Settings::default();
    let lam = Laminate::new(&s, &Design::new(vec![0.0; 3], 0.0, 0.0));
    let h = lam.thickness();
    let d = lam.bending_at(0.3);
    assert_relative_eq!(d[5], h.powi(3) / 12.0 * s.g12, max_relative = 1e-13);
    let q = Ply::from_settings(&s);
    assert_relative_eq!(d[0], h.powi(3) / 12.0 * q.q11, max_relative = 1e-13);
    assert!(d[3].abs() < 1e-12 * d[0]);
}

/// The tow path of paper Eq. 6: the ply angle varies linearly from T0 at the root to T1 at the tip.
#[test]
fn tow_path_is_linear() {
    let lam = Laminate::new(&Settings::default(), &Design::new(vec![0.0], 10.0, 40.0));
    assert_relative_eq!(
        lam.ply_angle(0, 0.0).to_degrees(),
        10.0,
        max_relative = 1e-14
    );
    assert_relative_eq!(
        lam.ply_angle(0, 0.5).to_degrees(),
        25.0,
        max_relative = 1e-14
    );
    assert_relative_eq!(
        lam.ply_angle(0, 1.0).to_degrees(),
        40.0,
        max_relative = 1e-14
    );
    // A steered unidirectional ply at the tip equals a straight ply at T1.
    let straight = Laminate::new(&Settings::default(), &Design::new(vec![40.0], 0.0, 0.0));
    let (a, b) = (lam.bending_at(1.0), straight.bending_at(0.7));
    for k in 0..6 {
        assert!((a[k] - b[k]).abs() <= 1e-12 * a[0]);
    }
}
