//! The optional required damping ratio: the flutter speed becomes the lowest speed at which a
//! converged oscillatory branch's damping ratio is at most zeta_req while falling (a fall through
//! zeta_req, or the top of a peak below it), capped by the zero-damping instability speed, so
//! that a larger requirement never grants a larger speed (docs/model.md section 6).

use crate::common::unbounded;
use crate::common::{analyse, default_model};
use towsteer_core::{Aerodynamics, Design, PlateModel, Settings};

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
/// 71.46 m/s with its damping ratio below 0.159 all the way from rest. Counting only falls from
/// above reported no flutter at zeta_req (the divergence at 246.4 m/s, 3.4 times the speed at
/// zeta = 0). The branch's damping ratio peaks below the requirement at 58.89 m/s and falls
/// from there: that is where the requirement stops being met by a falling branch.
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
    assert!(f.speed <= f0.speed, "{f:?} above {f0:?}");
    assert!((f.speed - 58.894668).abs() < 1e-5, "{f:?}");
    // There the branch of the full model (faer, balanced modal S(V)) nearest the reported
    // frequency has its largest damping ratio nearby, below the requirement.
    let modal = model.system(&d).unwrap().modal().unwrap();
    let zeta_at = |v: f64| {
        let eig = modal.state_matrix(v, modal.n).eigenvalues().unwrap();
        let b = eig
            .iter()
            .filter(|l| l.im > 0.0)
            .min_by(|a, b| {
                let fa = (a.im / (2.0 * std::f64::consts::PI) - f.frequency_hz).abs();
                let fb = (b.im / (2.0 * std::f64::consts::PI) - f.frequency_hz).abs();
                fa.total_cmp(&fb)
            })
            .unwrap();
        -b.re / b.norm()
    };
    let (below, at, above) = (
        zeta_at(f.speed * (1.0 - 1e-3)),
        zeta_at(f.speed),
        zeta_at(f.speed * (1.0 + 1e-3)),
    );
    assert!(at <= s.damping_required, "{at}");
    assert!(
        at >= below && at >= above,
        "{below} {at} {above}: not a peak"
    );
    // The margins' speeds at required damping never exceed the zero-damping speed either.
    for at in zero.margins(&d, &r0).unwrap().speeds_at_damping {
        assert!(at.speed.unwrap() <= f0.speed * (1.0 + 1e-9), "{at:?}");
    }
}

/// Issue 31: the speed at a required damping ratio never rises with the ratio. The paper's C1
/// optimum (T0/T1 = -13.84/62.83) under the former definition gave 40.543 m/s at 0, 29.175 at
/// 0.03, 26.871 at 0.05, then 37.128 at 0.1 and 40.543 again from 0.15: a branch whose damping
/// ratio peaked below a large requirement was left out. Now the sequence is non-increasing,
/// under the quasi-steady and the unsteady (finite-state) aerodynamics.
#[test]
fn the_speed_at_a_requirement_of_the_c1_optimum_never_rises_with_it() {
    let d = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    for (aero, at_zero) in [
        (Aerodynamics::QuasiSteady, 40.543),
        (Aerodynamics::Unsteady, 36.050),
    ] {
        let mut last = f64::INFINITY;
        let mut speeds = Vec::new();
        for zeta in [0.0, 0.01, 0.03, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5] {
            let model = PlateModel::new(Settings {
                damping_required: zeta,
                aero,
                ..Settings::default()
            })
            .unwrap();
            let v = model.analyse(&d).unwrap().instability_speed().unwrap();
            speeds.push((zeta, v));
            assert!(v <= last, "{aero:?}: {speeds:?}");
            last = v;
        }
        println!("C1 optimum, {aero:?}, speed at a required damping ratio: {speeds:?}");
        assert!((speeds[0].1 - at_zero).abs() < 1e-3, "{speeds:?}");
    }
}

/// The speed at a required damping ratio is non-increasing in the ratio on 500 random designs
/// over the accepted range (seed 31; M = 8, 10, 12; v_max at the top of its range): the
/// analyses at 0, 0.01, 0.05, 0.15 and 0.4, and the margins' speeds at 0.005, 0.01 and 0.03 of
/// the analysis at 0. `TOWSTEER_MONOTONE_DESIGNS` sets the count.
#[test]
fn the_speed_at_a_requirement_never_rises_with_it_on_random_designs() {
    monotone_on_random_designs(Aerodynamics::QuasiSteady, "TOWSTEER_MONOTONE_DESIGNS", 500);
}

/// The same under the unsteady (finite-state) aerodynamics, on 100 random designs of the same
/// seed (`TOWSTEER_MONOTONE_UNSTEADY_DESIGNS` sets the count; 200 pass). Under the former
/// definition, which left out the peaks below the requirement, 9 of these 100 rose.
#[test]
fn the_unsteady_speed_at_a_requirement_never_rises_with_it_on_random_designs() {
    monotone_on_random_designs(
        Aerodynamics::Unsteady,
        "TOWSTEER_MONOTONE_UNSTEADY_DESIGNS",
        100,
    );
}

fn monotone_on_random_designs(aero: Aerodynamics, variable: &str, default: usize) {
    use rand::{Rng, SeedableRng};
    let count = std::env::var(variable)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
    let mut draws = Vec::with_capacity(count);
    while draws.len() < count {
        let (mut s, d) = crate::draw::draw(&mut rng, |rng| {
            *[8usize, 10, 12].get(rng.random_range(0..3)).unwrap()
        });
        s.v_max = towsteer_core::settings::limits::V_MAX.1;
        s.aero = aero;
        if crate::draw::accepted(&s, &d) {
            draws.push((s, d));
        }
    }
    let verdicts: Vec<Result<bool, String>> = crate::common::on_two_threads(&draws, |(s, d)| {
        let at = |zeta: f64| -> Result<f64, String> {
            let model = PlateModel::new(Settings {
                damping_required: zeta,
                ..s.clone()
            })
            .map_err(|e| e.to_string())?;
            let r = model.analyse(d).map_err(|e| e.to_string())?;
            Ok(r.instability_speed().unwrap_or(f64::INFINITY))
        };
        let Ok(v0) = at(0.0) else {
            return Ok(false);
        };
        let mut last = v0;
        let mut seen = vec![(0.0, v0)];
        for zeta in [0.01, 0.05, 0.15, 0.4] {
            let v = at(zeta).map_err(|e| format!("{s:?} {d:?} at {zeta}: {e}"))?;
            seen.push((zeta, v));
            if v > last {
                return Err(format!("{s:?} {d:?}: {seen:?}"));
            }
            last = v;
        }
        let model = PlateModel::new(s.clone()).map_err(|e| e.to_string())?;
        let r = model.analyse(d).map_err(|e| e.to_string())?;
        let m = model.margins(d, &r).map_err(|e| e.to_string())?;
        let mut last = v0;
        for at in m.speeds_at_damping {
            let v = at.speed.unwrap_or(f64::INFINITY);
            if v > last {
                return Err(format!("{s:?} {d:?}: margins {at:?} above {last}"));
            }
            last = v;
        }
        Ok(true)
    });
    let wrong: Vec<&String> = verdicts.iter().filter_map(|v| v.as_ref().err()).collect();
    let checked = verdicts.iter().filter(|v| v.as_ref() == Ok(&true)).count();
    println!(
        "monotone requirement, {aero:?}: {count} designs, {checked} checked, {} rising",
        wrong.len()
    );
    assert!(wrong.is_empty(), "{wrong:#?}");
    assert!(checked >= count * 9 / 10, "{checked} of {count} analysed");
}
