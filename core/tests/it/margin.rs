//! The optional required damping ratio: the flutter speed becomes the lowest speed at which an
//! oscillatory branch's damping ratio, having exceeded zeta_req, falls back to it, or at which a
//! branch that never exceeded it goes unstable.

use crate::common::unbounded;
use crate::common::{analyse, default_model};
use towsteer_core::{Design, PlateModel, Settings};

#[test]
fn required_damping_brings_the_onset_forward_and_is_met_exactly() {
    let nominal = analyse(&default_model(), &[0.0, -45.0, 45.0], 0.0, 0.0)
        .flutter
        .unwrap();
    for zeta in [0.005, 0.01, 0.03] {
        let model = PlateModel::new(Settings {
            damping_required: zeta,
            ..Settings::default()
        })
        .unwrap();
        let f = model.analyse(&Design::c1()).unwrap().flutter.unwrap();
        println!(
            "zeta_req = {zeta}: {:.4} m/s at {:.3} Hz (nominal {:.4})",
            f.speed, f.frequency_hz, nominal.speed
        );
        assert!(f.speed < nominal.speed, "{} vs {}", f.speed, nominal.speed);
        // At the reported speed a branch of the full model (faer, balanced modal S(V)) has
        // exactly the required damping ratio, at the reported frequency.
        let modal = model.system(&Design::c1()).unwrap().modal().unwrap();
        let eig = modal.state_matrix(f.speed, modal.n).eigenvalues().unwrap();
        let branch = eig
            .iter()
            .filter(|l| l.im > 0.0)
            .min_by(|a, b| {
                let fa = (a.im / (2.0 * std::f64::consts::PI) - f.frequency_hz).abs();
                let fb = (b.im / (2.0 * std::f64::consts::PI) - f.frequency_hz).abs();
                fa.total_cmp(&fb)
            })
            .unwrap();
        let damping = -branch.re / branch.norm();
        assert!(
            (damping - zeta).abs() < 1e-8,
            "damping {damping} at the reported speed"
        );
        assert!(
            (branch.im / (2.0 * std::f64::consts::PI) - f.frequency_hz).abs()
                < 1e-6 * f.frequency_hz
        );
    }
}

/// A branch that never rises above the requirement: draw 49 of a scratch oracle (seed 7; M = 8,
/// a 1.06 m plate in air of 0.024 kg/m^3, zeta_req = 0.159). A 6.95 Hz branch goes unstable at
/// 71.46 m/s with its damping ratio below 0.159 all the way from rest. Only falls to zeta_req
/// from above counted, so the analysis at zeta_req reported no flutter, and the divergence at
/// 246.4 m/s: a requirement that raised the speed 3.4 times. It now counts at its instability.
#[test]
#[allow(clippy::excessive_precision)]
fn a_requirement_never_raises_the_instability_speed() {
    let s = Settings {
        span: 1.0618422014392803,
        chord: 0.06929592962080182,
        ply_thickness: 0.0002459101210262777,
        e1: 23917708775.17462,
        e2: 22317236827.51183,
        g12: 804311800.3359791,
        nu12: 0.3599422023223977,
        density: 1096.571179625831,
        air_density: 0.023611718549622886,
        lift_slope: 2.9229231979064028,
        tip_loss_exponent: 3.123321282828303,
        eccentricity: 0.3236263867364497,
        pitch_damping: -5.563744837224505,
        terms: 8,
        v_max: 332.6685627956498,
        damping_required: 0.15926665297189707,
        ..Settings::default()
    };
    let d = Design::new(
        vec![49.379462344617195, 43.91650718397324, 7.861513207205277],
        -72.84498968279348,
        4.848517013040521,
    );
    // A draw outside the bounds that involve the design (docs/model.md section 11).
    let model = PlateModel::new(unbounded(s.clone())).unwrap();
    let zero = PlateModel::new(unbounded(Settings {
        damping_required: 0.0,
        ..s.clone()
    }))
    .unwrap();
    let r0 = zero.analyse(&d).unwrap();
    let f0 = r0.flutter.expect("flutter at zeta = 0");
    assert!((f0.speed - 71.459296).abs() < 1e-5, "{f0:?}");
    let r = model.analyse(&d).unwrap();
    assert_eq!(r.divergence_speed, r0.divergence_speed);
    let f = r.flutter.expect("flutter at zeta_req");
    assert!((f.speed - f0.speed).abs() < 1e-9 * f0.speed, "{f:?}");
    // The margins' speeds at required damping never exceed the zero-damping speed either.
    for at in zero.margins(&d, &r0).unwrap().speeds_at_damping {
        assert!(at.speed.unwrap() <= f0.speed * (1.0 + 1e-9), "{at:?}");
    }
}
