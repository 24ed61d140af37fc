//! Hump safety (docs/model.md section 6).

use crate::common::default_model;
use crate::common::unbounded;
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

/// Three designs of `time_wide` (seed 18, 3,000 draws, from before the bounds of docs/model.md
/// section 11) whose reduced scans fail their checks several times: draw 1698, a heavy, lightly
/// damped ribbon (mu = 289, stable to v_max), whose scans at M = 30 on 8, 14, 18, 22, 27, 33 and
/// 41 modes each failed on a left-out mode coupled to the last scanned one; draw 550 at M = 20
/// (mu = 1.7), unstable at 0.0785 m/s after five failed scans; draw 2943 (mu = 8.0), which
/// fluttered at 2.467 m/s at M = 24 after its 8-mode scan failed. Since M is at most 20 all three
/// are taken at M = 20 (180, 66 and 78 scan speeds against the whole model's 132, 72 and 42;
/// draw 2943 flutters at 2.2408 m/s, branch of mode 6). Each repeated scan takes over at the
/// last speed where the failed one's checks passed, on the failing modes added (docs/model.md
/// section 10, step 5): the answer must be the whole-model scan's.
#[test]
#[allow(clippy::excessive_precision)]
fn a_repeated_scan_that_takes_over_gives_the_whole_model_answer() {
    use towsteer_core::{PlateModel, Settings};
    let heavy = Settings {
        span: 0.916542381092837,
        chord: 0.030547112596574305,
        ply_thickness: 1.3933541070271122e-5,
        e1: 249082614.28984675,
        e2: 122380605803.40823,
        g12: 3596959211.579448,
        nu12: 0.02858727195971795,
        density: 3166.2833434332233,
        air_density: 0.019062979759365932,
        lift_slope: 9.80543893753031,
        tip_loss_exponent: 1.4031030282451606,
        eccentricity: -0.44909202649748736,
        pitch_damping: -4.456543396118027,
        terms: 20,
        gauss_points: 64,
        v_max: 58.87186019316806,
        ..Settings::default()
    };
    let heavy_design = Design::new(
        vec![54.48711755995325, 12.930443422719321, -0.019754002103553603],
        47.891243851084965,
        20.537769012175104,
    );
    let light = Settings {
        span: 1.9475239266192705,
        chord: 0.2793601457327559,
        ply_thickness: 2.4130057081963414e-5,
        e1: 368642359.4592685,
        e2: 1216328618.1907308,
        g12: 229763390.96637797,
        nu12: 0.08233517345780288,
        density: 5409.071551920809,
        air_density: 0.3427010434485236,
        lift_slope: 0.21313216878464197,
        tip_loss_exponent: 0.8299311105408792,
        eccentricity: -0.47410716690615495,
        pitch_damping: -8.773746231611161,
        terms: 20,
        gauss_points: 64,
        v_max: 119.05126202282356,
        ..Settings::default()
    };
    let light_design = Design::new(vec![88.5225414579674], 21.36273213987451, 48.33876854982444);
    let fluttering = Settings {
        span: 2.3550292091242766,
        chord: 0.06177517200102677,
        ply_thickness: 1.960889212777902e-5,
        e1: 4337881719.208697,
        e2: 597876416945.6348,
        g12: 3519410691.703318,
        nu12: 0.02694517063706394,
        density: 4411.346005648588,
        air_density: 0.22399347113527518,
        lift_slope: 3.9927258613997694,
        tip_loss_exponent: 1.4257536144478744,
        eccentricity: -0.3423721754406439,
        pitch_damping: -3.4998622796844634,
        terms: 20,
        gauss_points: 64,
        v_max: 263.5365238465991,
        ..Settings::default()
    };
    let fluttering_design = Design::new(
        vec![9.831683795944045],
        14.061994567750745,
        -40.69936023691994,
    );
    let mut flutters = 0;
    for (settings, design) in [
        (heavy, heavy_design),
        (light, light_design),
        (fluttering, fluttering_design),
    ] {
        // A draw outside the bounds that involve the design (docs/model.md section 11).
        let model = PlateModel::new(unbounded(settings)).unwrap();
        let modal = model.modal(&design).unwrap();
        let opts = model.stability_options();
        let all = towsteer_core::StabilityOptions {
            scan_modes: 0,
            ..opts
        };
        let reduced = stability::analyse(&modal, &opts).unwrap();
        let full = stability::analyse(&modal, &all).unwrap();
        println!(
            "M = {}: {:?} / {:?} after {} scan speeds; whole model {:?} / {:?} after {}",
            modal.n / 2,
            reduced.flutter,
            reduced.divergence_speed,
            reduced.scan_speeds,
            full.flutter,
            full.divergence_speed,
            full.scan_speeds
        );
        match (reduced.flutter, full.flutter) {
            (Some(a), Some(b)) => {
                assert!(
                    (a.speed - b.speed).abs() <= 1e-8 * b.speed,
                    "{a:?} vs {b:?}"
                );
                assert_eq!(a.mode, b.mode);
                flutters += 1;
            }
            (None, None) => {}
            other => panic!("{other:?}"),
        }
        assert_eq!(reduced.divergence_speed, full.divergence_speed);
    }
    assert_eq!(flutters, 1);
}
