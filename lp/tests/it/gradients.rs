//! Eigenvalue-sensitivity gradients of the flutter and divergence speeds against central
//! finite differences of the core's full analysis (issue 7, "what it must show" 2).
//!
//! Tolerance: every component within 1e-4 of the largest gradient component (relative).
//! Steps: h = 1e-3 for flutter (speeds converged to ~1e-10, so round-off / h ~ 1e-7, and the
//! truncation error O(h^2) is ~1e-7 relative); h = 1e-5 for divergence, whose speed
//! V_d = 1 / sqrt(rho mu) is strongly curved (with h = 1e-3 the truncation error alone is
//! ~2e-3 relative) and comes from one direct eigen solve accurate to ~1e-13.
//! The designs are away from mode crossings and humps (checked: the flutter mode is the same
//! at both ends of every difference).

use towsteer_core::structure::laminate::LaminationParameters;
use towsteer_core::{Design, PlateModel, Settings};
use towsteer_lp::region::{from_array, to_array};
use towsteer_lp::stations::StationModel;

fn perturbed(lp: &[LaminationParameters], i: usize, h: f64) -> Vec<LaminationParameters> {
    let mut out = lp.to_vec();
    let mut z = to_array(&out[i / 4]);
    z[i % 4] += h;
    out[i / 4] = from_array(z);
    out
}

fn check(design: Design, stations: usize) {
    let plate = PlateModel::new(Settings::default()).unwrap();
    let st = StationModel::new(&plate, &design.layup, stations).unwrap();
    let lp = st.sample(&design);
    let ev = st.evaluate(&lp).unwrap();
    let gf = ev
        .flutter_gradient
        .clone()
        .expect("flutter below the ceiling");
    let gd = ev
        .divergence_gradient
        .clone()
        .expect("divergence below the ceiling");
    let f0 = ev.result.flutter.unwrap();
    let (hf, hd) = (1e-3, 1e-5);
    let (mut fd_f, mut fd_d) = (Vec::new(), Vec::new());
    for i in 0..st.variables() {
        let rp = st.analyse(&perturbed(&lp, i, hf)).unwrap();
        let rm = st.analyse(&perturbed(&lp, i, -hf)).unwrap();
        let (fp, fm) = (rp.flutter.unwrap(), rm.flutter.unwrap());
        assert_eq!(
            fp.mode, f0.mode,
            "mode switch at component {i}: not away from a crossing"
        );
        assert_eq!(
            fm.mode, f0.mode,
            "mode switch at component {i}: not away from a crossing"
        );
        fd_f.push((fp.speed - fm.speed) / (2.0 * hf));
        let rp = st.analyse(&perturbed(&lp, i, hd)).unwrap();
        let rm = st.analyse(&perturbed(&lp, i, -hd)).unwrap();
        fd_d.push((rp.divergence_speed.unwrap() - rm.divergence_speed.unwrap()) / (2.0 * hd));
    }
    for (name, g, fd) in [("flutter", &gf, &fd_f), ("divergence", &gd, &fd_d)] {
        let scale = fd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 1e-3, "{name}: gradient vanishes");
        let worst = g
            .iter()
            .zip(fd)
            .map(|(a, b)| (a - b).abs() / scale)
            .fold(0.0, f64::max);
        println!("{design:?} K={stations} {name}: |dV/dzeta|max {scale:.4} m/s, worst relative error {worst:.2e}");
        assert!(worst < 1e-4, "{name}: {g:?} vs {fd:?} (worst {worst:.2e})");
    }
}

#[test]
fn gradients_of_the_straight_c1_laminate() {
    // C1: flutter 31.149, divergence 75.63 m/s (docs/model.md section 8).
    check(Design::c1(), 3);
}

#[test]
fn gradients_of_a_steered_laminate() {
    check(Design::new(vec![0.0, -45.0, 45.0], -5.0, 20.0), 4);
}
