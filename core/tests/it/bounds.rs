//! The bounds that involve the design (docs/model.md section 11): thickness over chord, mass
//! ratio and the aerodynamic stiffness ratio at the ceiling, each rejected with its value and
//! the bound by every analysis, before any scan.

use towsteer_core::{AeroModel, Design, Error, PlateModel, Settings, SettingsError};

/// The first regression case of issue 17 (`oracle::regressions`): the paper's material, eight
/// plies, a 2.66 m by 0.139 m plate in air of 2.70 kg/m^3, whose first mode is at 0.0845 Hz.
fn issue_17_case() -> (Settings, Design) {
    crate::oracle::regressions().swap_remove(0)
}

/// Its ceiling of 222 m/s gives an aerodynamic stiffness ratio pi rho v_max^2 / (m omega_1^2) of
/// 6.5e6: every search rejects it and names the largest accepted ceiling, 8.69 m/s; there the
/// instability, at 7.29 m/s (a stiffness ratio of 7,040), is found.
#[test]
fn a_ceiling_past_the_stiffness_ratio_bound_is_rejected_by_every_search() {
    let (s, d) = issue_17_case();
    let model = PlateModel::new(s.clone()).unwrap();
    let ratio = |e: Error| match e {
        Error::Settings(SettingsError::StiffnessRatio { ratio, largest, .. }) => (ratio, largest),
        other => panic!("{other}"),
    };
    let (r0, largest) = ratio(model.analyse(&d).unwrap_err());
    let msg = model.analyse(&d).unwrap_err().to_string();
    assert!((r0 - 6540116.54).abs() < 0.01 && (largest - 8.688442).abs() < 1e-6);
    assert!(msg.contains("v_max at most 8.688"), "{msg}");
    // The same to round-off: the unsteady model solves for the natural frequencies apart.
    let same = |(a, b): (f64, f64)| (a - r0).abs() < 1e-9 * r0 && (b - largest).abs() < 1e-9 * b;
    assert!(same(ratio(
        model
            .analyse_with_aero(&d, AeroModel::Unsteady)
            .unwrap_err()
    )));
    let accepted = PlateModel::new(Settings {
        v_max: 8.6,
        ..s.clone()
    })
    .unwrap();
    let r = accepted.analyse(&d).unwrap();
    let v = r.instability_speed().expect("unstable below 8.6 m/s");
    assert!((v - 7.29).abs() < 0.01, "{v}");
    // The margins and the hump search of a result of the accepted model, asked of the rejected
    // one, are rejected alike.
    for aero in [AeroModel::QuasiSteady, AeroModel::Unsteady] {
        assert!(same(ratio(
            model.margins_with_aero(&d, &r, aero).unwrap_err()
        )));
        assert!(same(ratio(model.hump_with_aero(&d, &r, aero).unwrap_err())));
    }
}

/// A laminate thicker than a tenth of the chord, or lighter than five times the air's apparent
/// mass, is rejected by everything that builds the design's stiffness: the analyses under both
/// models, the system (and so its state matrix), its modal form, the unsteady system.
#[test]
fn laminates_outside_the_thin_and_heavy_plate_bounds_are_rejected_everywhere() {
    let thick = (Settings::default(), Design::new(vec![0.0; 29], 0.0, 0.0));
    let light = (
        Settings {
            air_density: 2.45,
            ..Settings::default()
        },
        Design::new(vec![0.0], 0.0, 0.0),
    );
    for ((s, d), what) in [(thick, "thickness over chord"), (light, "mass ratio")] {
        let model = PlateModel::new(s).unwrap();
        let errors = [
            model.analyse(&d).err(),
            model.analyse_with_aero(&d, AeroModel::Unsteady).err(),
            model.system(&d).err(),
            model.modal(&d).err(),
            model.unsteady_system(&d).err(),
        ];
        for e in errors {
            let e = e.expect("rejected").to_string();
            assert!(e.contains(what), "{e}");
        }
    }
    // One ply fewer in the thick half stack, or the sea-level air for the light one: accepted.
    let ok = PlateModel::new(Settings::default()).unwrap();
    assert!(ok.analyse(&Design::new(vec![0.0; 28], 0.0, 0.0)).is_ok());
    assert!(ok.analyse(&Design::new(vec![0.0], 0.0, 0.0)).is_ok());
}
