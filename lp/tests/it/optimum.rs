//! The continuous optimum bounds the tow-steered designs (issue 7, "what it must show" 3).
//!
//! Reference: the best T0/T1 design of C1 = [0/-45/45]s is T0 = -13.84, T1 = 62.83 with a
//! converged instability (flutter) speed of 40.543 m/s (docs/model.md section 8, two independent
//! implementations). The lamination-parameter space contains every tow path, so its optimum
//! must be at least that; the SCP starts from that design's parameters at the stations and
//! never accepts a step that lowers the speed.

use towsteer_core::{Design, PlateModel, Settings};
use towsteer_lp::optimise::{maximise_instability_speed, ScpOptions};
use towsteer_lp::region::{contains, from_array};
use towsteer_lp::retrieve::{retrieve_ply_tow_angles, retrieve_tow_angles};
use towsteer_lp::stations::StationModel;

const DIRECT_OPTIMUM: f64 = 40.543; // docs/model.md section 8, C1 steered.

#[test]
fn continuous_optimum_is_at_least_the_best_tow_path_and_retrieval_is_analysed() {
    let plate = PlateModel::new(Settings::default()).unwrap();
    let layup = [0.0, -45.0, 45.0];
    let st = StationModel::new(&plate, &layup, 5).unwrap();
    let start = st.sample(&Design::new(layup.to_vec(), -13.84, 62.83));
    let opt = maximise_instability_speed(&st, &start, &ScpOptions::default()).unwrap();
    println!("{opt:#?}");
    assert!(opt.instability_speed >= opt.start_speed);
    // Every trust-region subproblem reached Clarabel's full accuracy.
    assert!(
        opt.warnings.iter().all(|w| !w.contains("reduced accuracy")),
        "{:?}",
        opt.warnings
    );
    assert!(
        opt.instability_speed >= DIRECT_OPTIMUM,
        "continuous optimum {} below the best T0/T1 design {DIRECT_OPTIMUM}",
        opt.instability_speed
    );
    for z in &opt.stations {
        assert!(contains(&from_array(*z), 1e-6), "station {z:?} infeasible");
    }
    // The reported speed is the core's analysis of the reported parameters.
    let lp: Vec<_> = opt.stations.iter().map(|z| from_array(*z)).collect();
    let r = st.analyse(&lp).unwrap();
    assert!((r.instability_speed().unwrap() - opt.instability_speed).abs() < 1e-9);

    let back = retrieve_tow_angles(&plate, &st, &layup, &lp).unwrap();
    println!("{back:#?}");
    let check = plate
        .analyse(&Design::new(layup.to_vec(), back.t0, back.t1))
        .unwrap();
    assert_eq!(check.instability_speed().unwrap(), back.instability_speed);

    // Per-ply tow angles match at least as well as shared ones, and are analysed too.
    let per_ply = retrieve_ply_tow_angles(&plate, &st, &layup, &lp).unwrap();
    println!("{per_ply:#?}");
    assert!(per_ply.rms_mismatch <= back.rms_mismatch + 1e-12);
    let pairs = per_ply.ply_tow.clone().unwrap();
    assert_eq!(pairs.len(), layup.len());
    let check = plate
        .analyse(&Design::with_ply_tow(layup.to_vec(), pairs))
        .unwrap();
    assert_eq!(
        check.instability_speed().unwrap(),
        per_ply.instability_speed
    );
}

#[test]
fn retrieval_recovers_a_tow_path_from_its_own_parameters() {
    let plate = PlateModel::new(Settings::default()).unwrap();
    let layup = [0.0, -45.0, 45.0];
    let st = StationModel::new(&plate, &layup, 9).unwrap();
    let lp = st.sample(&Design::new(layup.to_vec(), -13.84, 62.83));
    let back = retrieve_tow_angles(&plate, &st, &layup, &lp).unwrap();
    // Piecewise-linear interpolation between 9 stations leaves a small mismatch, so the
    // recovered angles are close, not exact.
    assert!((back.t0 + 13.84).abs() < 1.0, "{back:?}");
    assert!((back.t1 - 62.83).abs() < 1.0, "{back:?}");
}

#[test]
fn too_few_stations_are_rejected() {
    let plate = PlateModel::new(Settings::default()).unwrap();
    let err = StationModel::new(&plate, &[0.0], 1).unwrap_err();
    assert!(err.to_string().contains("stations"), "{err}");
}

/// Issue 16, item 2: under a steering-radius bound the retrieval keeps to it. The C1 optimum's
/// own parameters (R = 0.228 m) retrieved under R >= 0.5 m: both designs meet the bound and lie
/// on it (the unconstrained answer is outside, so the constrained one is on the boundary), and
/// they match worse than without the bound; a bound the unconstrained answer meets changes
/// nothing, bit for bit.
#[test]
fn retrieval_under_a_steering_radius_bound_keeps_to_it() {
    use towsteer_core::structure::laminate::min_steering_radius_of;
    use towsteer_lp::retrieve::{retrieve_ply_tow_angles_within, retrieve_tow_angles_within};
    use towsteer_optim::problem::MinRadius;

    let plate = PlateModel::new(Settings::default()).unwrap();
    let span = plate.settings().span;
    let layup = [0.0, -45.0, 45.0];
    let st = StationModel::new(&plate, &layup, 9).unwrap();
    let lp = st.sample(&Design::new(layup.to_vec(), -13.84, 62.83));
    let free = retrieve_tow_angles(&plate, &st, &layup, &lp).unwrap();
    let free_radius =
        min_steering_radius_of(&Design::new(layup.to_vec(), free.t0, free.t1), span).unwrap();
    assert!(free_radius < 0.3, "{free_radius}");

    let bound = MinRadius::new(0.5, span).unwrap();
    let shared = retrieve_tow_angles_within(&plate, &st, &layup, &lp, Some(bound)).unwrap();
    let design = Design::new(layup.to_vec(), shared.t0, shared.t1);
    assert!(bound.violation(&design) == 0.0, "{shared:?}");
    assert!(bound.active(&design, 1e-6), "{shared:?}");
    assert!(
        shared.rms_mismatch > free.rms_mismatch,
        "{shared:?} {free:?}"
    );
    assert_eq!(
        plate.analyse(&design).unwrap().instability_speed().unwrap(),
        shared.instability_speed
    );

    let own = retrieve_ply_tow_angles_within(&plate, &st, &layup, &lp, Some(bound)).unwrap();
    let pairs = own.ply_tow.clone().unwrap();
    let design = Design::with_ply_tow(layup.to_vec(), pairs);
    assert!(bound.violation(&design) == 0.0, "{own:?}");
    assert!(bound.active(&design, 1e-6), "{own:?}");
    // Freeing a pair per ply matches at least as well under the same bound.
    assert!(own.rms_mismatch <= shared.rms_mismatch + 1e-12, "{own:?}");

    let loose = MinRadius::new(0.5 * free_radius, span).unwrap();
    assert_eq!(
        retrieve_tow_angles_within(&plate, &st, &layup, &lp, Some(loose)).unwrap(),
        free
    );
}
