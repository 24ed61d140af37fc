//! The optional required damping ratio: the flutter speed becomes the lowest speed at which an
//! oscillatory branch's damping ratio, having exceeded zeta_req, falls back to it.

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
