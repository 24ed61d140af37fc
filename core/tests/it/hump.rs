//! Hump safety (docs/model.md section 6).

use crate::common::default_model;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use towsteer_core::{stability, Design};

/// [0/-45/45]s with T0 = -11.062, T1 = 61.581: Re(lambda) > 0 only on 34.40..34.95 m/s
/// (docs/model.md section 6); a sampled sweep that steps over that window reports 41.5 m/s.
#[test]
fn hump_case_gives_34_40() {
    let model = default_model();
    let design = Design::new(vec![0.0, -45.0, 45.0], -11.062, 61.581);
    let r = model.analyse(&design).unwrap();
    let f = r.flutter.unwrap();
    println!(
        "hump case: flutter {:.5} m/s at {:.3} Hz (mode {})",
        f.speed, f.frequency_hz, f.mode
    );
    assert!((f.speed - 34.40).abs() < 0.01, "{}", f.speed);
    let sys = model.system(&design).unwrap();
    // The window is real: unstable at its middle, stable just after it ...
    assert!(max_oscillatory_re(&sys, 34.6) > 0.0);
    assert!(max_oscillatory_re(&sys, 35.0) < 0.0);
    // ... and a 1 m/s grid steps over it: stable at every grid point from 1 to 41 m/s.
    for v in 1..=41 {
        assert!(
            max_oscillatory_re(&sys, v as f64) < 0.0,
            "grid point {v} is unstable"
        );
    }
    assert!(max_oscillatory_re(&sys, 42.0) > 0.0);
    // Just past the reported speed the full model has an unstable oscillatory pair.
    assert!(max_oscillatory_re(&sys, f.speed + 1e-4) > 0.0);
    assert!(max_oscillatory_re(&sys, f.speed - 1e-4) < 0.0);
}

/// Max real part of the oscillatory roots at speed `v`, by faer's eigen solver on the balanced
/// modal state matrix (similar to S(V); the raw physical-coordinate S(V) has entries spanning
/// ~1e8 and carries ~1e-4 absolute noise in Re lambda, too much for checks this close to zero).
fn max_oscillatory_re(sys: &towsteer_core::AeroelasticSystem, v: f64) -> f64 {
    let modal = sys.modal().unwrap();
    modal
        .state_matrix(v, modal.n)
        .eigenvalues()
        .unwrap()
        .iter()
        .filter(|l| l.im.abs() > 1e-6 * l.norm())
        .map(|l| l.re)
        .fold(f64::MIN, f64::max)
}

/// For random steered designs, every reported flutter speed is a genuine crossing of the full
/// model (checked with faer's eigen solver on S(V) on both sides), and no grid point of a
/// 0.25 m/s sweep below it is unstable.
#[test]
fn reported_flutter_is_a_genuine_lowest_crossing() {
    let model = default_model();
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    for case in 0..24 {
        let layup = if case % 2 == 0 {
            vec![0.0, -45.0, 45.0]
        } else {
            vec![-45.0, 45.0, 45.0]
        };
        let design = Design::new(
            layup,
            rng.random_range(-60.0..60.0),
            rng.random_range(-60.0..80.0),
        );
        let r = model.analyse(&design).unwrap();
        let sys = model.system(&design).unwrap();
        let top = r.flutter.map_or(model.settings().v_max, |f| f.speed);
        let mut v = 0.25;
        while v < top - 1e-3 {
            assert!(
                max_oscillatory_re(&sys, v) < 0.0,
                "{design:?}: unstable at {v} below reported {top}"
            );
            v += 0.25;
        }
        if let Some(f) = r.flutter {
            let eps = 1e-5 * f.speed;
            assert!(max_oscillatory_re(&sys, f.speed - eps) < 0.0, "{design:?}");
            assert!(max_oscillatory_re(&sys, f.speed + eps) > 0.0, "{design:?}");
        }
        // The sweep entry agrees with the analysis on the branch frequencies at rest.
        let sweep = stability::sweep(&sys.modal().unwrap(), &[0.0]).unwrap();
        let f0 = sweep[0].modes[0].unwrap().0;
        assert!((f0 - r.natural_frequencies_hz[0]).abs() < 1e-9 * f0);
    }
}

/// The scan runs on an 8-mode Galerkin model only to locate candidates: the answer equals the one
/// obtained by scanning the full model itself, for random designs.
#[test]
fn reduced_scan_gives_the_full_model_answer() {
    let model = default_model();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let opts = model.stability_options();
    let all = towsteer_core::StabilityOptions {
        scan_modes: 0,
        ..opts
    };
    for case in 0..30 {
        let layup = match case % 3 {
            0 => vec![0.0, -45.0, 45.0],
            1 => vec![-45.0, 45.0, 45.0],
            _ => vec![0.0, 0.0, 90.0],
        };
        let design = Design::new(
            layup,
            rng.random_range(-90.0..90.0),
            rng.random_range(-90.0..90.0),
        );
        let modal = model.modal(&design).unwrap();
        let reduced = stability::analyse(&modal, &opts).unwrap();
        let full = stability::analyse(&modal, &all).unwrap();
        match (reduced.flutter, full.flutter) {
            (Some(a), Some(b)) => assert!(
                (a.speed - b.speed).abs() <= 1e-8 * b.speed,
                "{design:?}: {} vs {}",
                a.speed,
                b.speed
            ),
            (None, None) => {}
            other => panic!("{design:?}: {other:?}"),
        }
        assert_eq!(reduced.divergence_speed, full.divergence_speed);
    }
}
