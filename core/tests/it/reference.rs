//! The reference values of docs/model.md section 8 (two independent implementations, M = 12,
//! 64 Gauss points, hump-safe detection) at the default setting, to 0.05 %; and the paper's
//! C1 and C2 flutter speeds (31.0 and 40.0 m/s, "Robust Optimization of the Aeroelastic
//! Behavior of Tow Steered Composite Plates", Figure 5) to 1.5 %.

use crate::common::{analyse, default_model, rel};
use towsteer_core::{PlateModel, Settings};

struct Case {
    name: &'static str,
    layup: [f64; 3],
    t0: f64,
    t1: f64,
    flutter: f64,
    divergence: Option<f64>,
    freqs: &'static [f64],
}

const CASES: &[Case] = &[
    Case {
        name: "C1",
        layup: [0.0, -45.0, 45.0],
        t0: 0.0,
        t1: 0.0,
        flutter: 31.149,
        divergence: Some(75.63),
        freqs: &[9.997, 52.454, 63.309, 163.52],
    },
    Case {
        name: "C2",
        layup: [-45.0, 45.0, 45.0],
        t0: 0.0,
        t1: 0.0,
        flutter: 39.470,
        divergence: None,
        freqs: &[6.261, 39.090, 74.288, 109.352],
    },
    Case {
        name: "C1 steered",
        layup: [0.0, -45.0, 45.0],
        t0: -13.84,
        t1: 62.83,
        flutter: 40.543,
        divergence: Some(46.43),
        freqs: &[9.620, 48.288, 63.595, 140.065],
    },
    Case {
        name: "C2 steered",
        layup: [-45.0, 45.0, 45.0],
        t0: -12.0,
        t1: 13.69,
        flutter: 43.192,
        divergence: None,
        freqs: &[6.148, 38.687, 73.028, 108.866],
    },
    Case {
        name: "[0_2/90]s",
        layup: [0.0, 0.0, 90.0],
        t0: 0.0,
        t1: 0.0,
        flutter: 23.636,
        divergence: Some(30.693),
        freqs: &[11.068, 39.592, 69.359],
    },
    Case {
        name: "[+15_2/0]s",
        layup: [15.0, 15.0, 0.0],
        t0: 0.0,
        t1: 0.0,
        flutter: 39.763,
        divergence: Some(17.886),
        freqs: &[8.964, 43.881, 64.834],
    },
];

const TOL: f64 = 5e-4;

#[test]
fn model_md_section_8_table() {
    let model = default_model();
    for c in CASES {
        let r = analyse(&model, &c.layup, c.t0, c.t1);
        let f = r
            .flutter
            .unwrap_or_else(|| panic!("{}: no flutter", c.name));
        println!(
            "{:<12} flutter {:.4} (ref {}) divergence {:?} (ref {:?}) freqs {:.4?}",
            c.name,
            f.speed,
            c.flutter,
            r.divergence_speed,
            c.divergence,
            &r.natural_frequencies_hz[..4]
        );
        assert!(
            rel(f.speed, c.flutter) < TOL,
            "{}: flutter {} vs {}",
            c.name,
            f.speed,
            c.flutter
        );
        match (r.divergence_speed, c.divergence) {
            (Some(v), Some(reference)) => {
                assert!(
                    rel(v, reference) < TOL,
                    "{}: divergence {v} vs {reference}",
                    c.name
                )
            }
            (None, None) => {}
            (got, want) => panic!("{}: divergence {got:?}, expected {want:?}", c.name),
        }
        for (k, &fr) in c.freqs.iter().enumerate() {
            let got = r.natural_frequencies_hz[k];
            assert!(rel(got, fr) < TOL, "{}: f{} = {got} vs {fr}", c.name, k + 1);
        }
        assert_eq!(
            r.instability_speed(),
            Some(f.speed.min(r.divergence_speed.unwrap_or(f64::INFINITY)))
        );
    }
}

/// C2 and the C2 optimum have no divergence below the 150 m/s ceiling; above it, the C2 optimum
/// diverges at 202.09 m/s (docs/model.md section 8), and the ceiling is a setting.
#[test]
fn divergence_above_the_ceiling_is_none_and_found_with_a_higher_ceiling() {
    let high = PlateModel::new(Settings {
        v_max: 250.0,
        ..Settings::default()
    })
    .unwrap();
    let r = analyse(&high, &[-45.0, 45.0, 45.0], -12.0, 13.69);
    let v = r.divergence_speed.expect("diverges below 250 m/s");
    assert!(rel(v, 202.09) < TOL, "{v}");
    // Straight C2 washes out: no real divergence at any speed, never a meaningless huge value.
    let r = analyse(&high, &[-45.0, 45.0, 45.0], 0.0, 0.0);
    assert_eq!(r.divergence_speed, None);
}

/// The paper's own values are less converged (M of about 5-6) and within 1.5 %.
#[test]
fn paper_flutter_speeds_within_one_and_a_half_percent() {
    let model = default_model();
    let c1 = analyse(&model, &[0.0, -45.0, 45.0], 0.0, 0.0)
        .flutter
        .unwrap()
        .speed;
    let c2 = analyse(&model, &[-45.0, 45.0, 45.0], 0.0, 0.0)
        .flutter
        .unwrap()
        .speed;
    assert!(rel(c1, 31.0) < 0.015, "C1 {c1}");
    assert!(rel(c2, 40.0) < 0.015, "C2 {c2}");
}
