//! The lamination-parameter results with towsteer-lapack equal those recorded with OpenBLAS.
//!
//! Reference: `tests/data/openblas-reference.json`, recorded at commit d29eae3 (Clarabel 0.11.1
//! with `sdp-openblas`, the 6 x 6 real embedding of the region's cone) with Debian's OpenBLAS
//! 0.3.21 on an x86-64 CPU of this project's machines, by the same computations as [`record`]
//! here: 40 projections of seeded random points of [-1.5, 1.5]^4, the continuous optimum of C1
//! at K = 4 stations from the T0/T1 optimum -11.185/60.646, and both retrievals.
//!
//! Tolerances, and why not 1e-8 everywhere: both runs stop at Clarabel's default accuracy, 1e-8
//! on the duality gap and the residuals. A projection minimises the strongly convex
//! 1/2 |z - p|^2, whose optimal value both reach to that accuracy (its distance agrees to
//! 1e-7 absolute, observed 4e-8), but an objective accurate to eps fixes the point only to about
//! sqrt(2 eps) ~ 1e-4 along the boundary (observed 3e-5). The continuous optimum inherits that
//! through its subproblems: its instability speed agrees to 1e-7 relative (observed 2.6e-8),
//! its stations to 1e-5 (observed 6e-7), the retrieved angles to 1e-5 relative (observed
//! 3e-7) and their speeds to 1e-7 (observed 6e-8). Every projection here is `Solved`, and lies
//! in the region to 1e-8.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};
use towsteer_core::{Design, PlateModel, Settings};
use towsteer_lp::optimise::{maximise_instability_speed, ScpOptions};
use towsteer_lp::region::{contains, from_array, project, to_array};
use towsteer_lp::retrieve::{retrieve_ply_tow_angles, retrieve_tow_angles};
use towsteer_lp::stations::StationModel;

/// The recorded quantities, computed with this workspace's provider.
fn record() -> Value {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let projections: Vec<Value> = (0..40)
        .map(|_| {
            let p: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.5..1.5));
            let pr = project(&from_array(p)).expect("projection");
            assert!(pr.warning.is_none(), "{p:?}: {:?}", pr.warning);
            assert!(contains(&pr.point, 1e-8), "{p:?} projected outside");
            json!({"p": p, "z": to_array(&pr.point)})
        })
        .collect();
    let plate = PlateModel::new(Settings::default()).unwrap();
    let layup = vec![0.0, -45.0, 45.0];
    let st = StationModel::new(&plate, &layup, 4).unwrap();
    let start = st.sample(&Design::new(layup.clone(), -11.185, 60.646));
    let opt = maximise_instability_speed(&st, &start, &ScpOptions::default()).unwrap();
    assert!(opt.warnings.is_empty(), "{:?}", opt.warnings);
    let lp: Vec<_> = opt.stations.iter().map(|z| from_array(*z)).collect();
    let back = retrieve_tow_angles(&plate, &st, &layup, &lp).unwrap();
    let per_ply = retrieve_ply_tow_angles(&plate, &st, &layup, &lp).unwrap();
    json!({
        "projections": projections,
        "continuous": {"stations": opt.stations, "instability_speed": opt.instability_speed},
        "retrieved": {"t0": back.t0, "t1": back.t1, "speed": back.instability_speed},
        "per_ply": {"ply_tow": per_ply.ply_tow.unwrap(), "speed": per_ply.instability_speed},
    })
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .flat_map(|x| match x.as_array() {
            Some(inner) => inner.iter().map(f).collect::<Vec<_>>(),
            None => vec![f(x)],
        })
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn results_equal_the_openblas_ones() {
    let reference: Value =
        serde_json::from_str(include_str!("../data/openblas-reference.json")).unwrap();
    let now = record();

    let (old, new) = (&reference["projections"], &now["projections"]);
    assert_eq!(old.as_array().unwrap().len(), new.as_array().unwrap().len());
    for (a, b) in old.as_array().unwrap().iter().zip(new.as_array().unwrap()) {
        let p = floats(&a["p"]);
        assert_eq!(p, floats(&b["p"]), "the same points");
        let dist = |z: &[f64]| -> f64 {
            p.iter()
                .zip(z)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let (za, zb) = (floats(&a["z"]), floats(&b["z"]));
        assert!(
            (dist(&za) - dist(&zb)).abs() < 1e-7,
            "{p:?}: distance {} vs {}",
            dist(&za),
            dist(&zb)
        );
        for (x, y) in za.iter().zip(&zb) {
            assert!((x - y).abs() < 1e-4, "{p:?}: {za:?} vs {zb:?}");
        }
    }

    let speed = |v: &Value, k: &str| f(&v[k]["instability_speed"]);
    assert!(rel(speed(&now, "continuous"), speed(&reference, "continuous")) < 1e-7);
    for (x, y) in floats(&reference["continuous"]["stations"])
        .iter()
        .zip(floats(&now["continuous"]["stations"]))
    {
        assert!(
            (x - y).abs() < 1e-5,
            "station lamination parameter {x} vs {y}"
        );
    }
    for k in ["t0", "t1"] {
        let (a, b) = (f(&reference["retrieved"][k]), f(&now["retrieved"][k]));
        assert!(rel(b, a) < 1e-5, "retrieved {k}: {a} vs {b}");
    }
    for k in ["retrieved", "per_ply"] {
        let (a, b) = (f(&reference[k]["speed"]), f(&now[k]["speed"]));
        assert!(rel(b, a) < 1e-7, "{k} speed: {a} vs {b}");
    }
    for (a, b) in floats(&reference["per_ply"]["ply_tow"])
        .iter()
        .zip(floats(&now["per_ply"]["ply_tow"]))
    {
        assert!(rel(b, *a) < 1e-5, "per-ply angle {a} vs {b}");
    }
}
