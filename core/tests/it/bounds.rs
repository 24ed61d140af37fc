//! The bounds that involve the design (docs/model.md section 11). The validity limit of the
//! aerodynamics (an aerodynamic stiffness ratio pi rho V^2 / (m omega_1^2) of 1e4) bounds the
//! search, not the question: an instability below it is reported as usual, and a design stable
//! up to it is reported stable up to there. Thickness over chord and mass ratio reject a
//! laminate before any scan, unless `Settings::design_bounds` is off.

use towsteer_core::{Aerodynamics, Design, PlateModel, Settings};

/// The first regression case of issue 17 (`oracle::regressions`): the paper's material, eight
/// plies, a 2.66 m by 0.139 m plate in air of 2.70 kg/m^3, whose first mode is at 0.0845 Hz.
fn issue_17_case() -> (Settings, Design) {
    crate::oracle::regressions().swap_remove(0)
}

/// Its requested ceiling of 222 m/s is far past its validity limit, 8.688 m/s (a stiffness
/// ratio of 6.5e6 at 222 m/s): every search stops there, under both models, and finds the
/// instability below it (quasi-steady: 7.29 m/s, a stiffness ratio of 7,040), the same as an
/// analysis asked to stop at 8.688 m/s. The margins and the hump search work on that result.
#[test]
fn the_search_stops_at_the_validity_limit_and_answers_below_it() {
    let (s, d) = issue_17_case();
    for aero in [Aerodynamics::QuasiSteady, Aerodynamics::Unsteady] {
        let settings = Settings { aero, ..s.clone() };
        let model = PlateModel::new(settings.clone()).unwrap();
        let r = model.analyse(&d).unwrap();
        let limit = r.limited_by.clone().expect("the search is capped");
        assert!((limit.speed - 8.688442).abs() < 1e-5, "{limit:?}");
        assert_eq!((limit.requested_v_max, r.v_max), (s.v_max, limit.speed));
        assert!(limit.reason.contains("stiffness ratio"), "{}", limit.reason);
        let v = r.instability_speed().expect("unstable below the limit");
        if aero == Aerodynamics::QuasiSteady {
            assert!((v - 7.29).abs() < 0.01, "{v}");
        }
        assert!(v < limit.speed && r.stable_to().is_none());
        assert!(r.validity_warning().is_none());
        let at_limit = PlateModel::new(Settings {
            v_max: limit.speed,
            ..settings
        })
        .unwrap()
        .analyse(&d)
        .unwrap();
        assert!(at_limit.limited_by.is_none());
        assert_eq!(at_limit.instability_speed(), r.instability_speed());
        let m = model.margins(&d, &r).unwrap();
        assert!(m.speeds_at_damping.iter().all(|x| x.speed.is_some()));
        assert_eq!(model.hump(&d, &r).unwrap(), m.hump);
    }
}

/// Issue 31: a soft [90]s plate at the default settings (v_max 150 m/s) flutters at 3.9 m/s,
/// far below its validity limit of 60.14 m/s: it is analysed, not refused.
#[test]
fn a_soft_plate_at_default_settings_is_answered() {
    let model = PlateModel::new(Settings::default()).unwrap();
    let d = Design::new(vec![90.0], 0.0, 0.0);
    let r = model.analyse(&d).unwrap();
    let limit = r.limited_by.clone().expect("capped at its validity limit");
    assert!((limit.speed - 60.14).abs() < 0.01, "{limit:?}");
    let v = r.instability_speed().expect("flutters");
    assert!((v - 3.9).abs() < 0.1, "{v}");
    assert!(model.margins(&d, &r).is_ok());
}

/// A design with no instability below its validity limit is reported stable up to that limit,
/// with a warning that names it, and no error.
#[test]
fn a_design_stable_up_to_its_validity_limit_says_so() {
    // The aerodynamic centre behind the reference axis (and the pitch damping that keeps the
    // strip damping dissipative there): no divergence, and no flutter below the [90]s plate's
    // limit.
    let model = PlateModel::new(Settings {
        eccentricity: -0.5,
        pitch_damping: -2.0,
        v_max: 400.0,
        ..Settings::default()
    })
    .unwrap();
    let d = Design::new(vec![90.0], 0.0, 0.0);
    let r = model.analyse(&d).unwrap();
    let limit = r.limited_by.clone().expect("capped");
    assert_eq!(r.stable_to(), Some(limit.speed));
    let w = r.validity_warning().expect("a warning");
    assert!(w.contains("stable up to 60.1391 m/s"), "{w}");
    assert!(w.contains("requested v_max 400"), "{w}");
}

/// A laminate thicker than a tenth of the chord, or lighter than five times the air's apparent
/// mass, is rejected by everything that builds the design's stiffness: the analyses under both
/// models, the system (and so its state matrix), its modal form, the unsteady system. With the
/// design bounds off it is analysed.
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
        let model = PlateModel::new(s.clone()).unwrap();
        let unsteady = PlateModel::new(Settings {
            aero: Aerodynamics::Unsteady,
            ..s.clone()
        })
        .unwrap();
        let errors = [
            model.analyse(&d).err(),
            unsteady.analyse(&d).err(),
            model.system(&d).err(),
            model.modal(&d).err(),
            model.unsteady_system(&d).err(),
        ];
        for e in errors {
            let e = e.expect("rejected").to_string();
            assert!(e.contains(what), "{e}");
        }
        let unbounded = PlateModel::new(Settings {
            design_bounds: false,
            ..s
        })
        .unwrap();
        assert!(unbounded.analyse(&d).is_ok());
    }
    // One ply fewer in the thick half stack, or the sea-level air for the light one: accepted.
    let ok = PlateModel::new(Settings::default()).unwrap();
    assert!(ok.analyse(&Design::new(vec![0.0; 28], 0.0, 0.0)).is_ok());
    assert!(ok.analyse(&Design::new(vec![0.0], 0.0, 0.0)).is_ok());
}
