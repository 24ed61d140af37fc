//! `towsteer lp-optimise`: the JSON report of issue 7 and clear errors for bad input.
//!
//! Reference: the best T0/T1 design of C1 = [0/-45/45]s flutters at 40.543 m/s (docs/model.md
//! section 8). The relaxation climbs from the direct optimum's lamination parameters, so at 3 to
//! 5 stations, where the interpolation follows the tow path closely, it ends above the direct
//! optimum; at 2 stations it cannot follow it and ends below (issue 31: an estimate, not a
//! bound, and printed as one).

use serde_json::Value;

use crate::common::towsteer;

#[test]
fn json_report_has_continuous_retrieved_and_direct() {
    let o = towsteer(&[
        "lp-optimise",
        "--layup",
        "0,-45,45",
        "--stations",
        "4",
        "--json",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let continuous = v["continuous"]["instability_speed"].as_f64().unwrap();
    let stations = v["continuous"]["lamination_parameters"].as_array().unwrap();
    assert_eq!(stations.len(), 4);
    for s in stations {
        for key in ["xi", "zeta9", "zeta10", "zeta11", "zeta12"] {
            assert!(s[key].is_f64(), "{key} missing in {s}");
        }
    }
    let retrieved = &v["retrieved"];
    assert_eq!(retrieved["layup"], serde_json::json!([0.0, -45.0, 45.0]));
    for key in ["t0", "t1", "instability_speed"] {
        assert!(retrieved[key].is_f64(), "retrieved.{key} missing");
    }
    let per_ply = &v["retrieved_per_ply"];
    assert_eq!(per_ply["ply_tow"].as_array().unwrap().len(), 3);
    assert!(per_ply["instability_speed"].is_f64());
    // Both retrievals carry their steering radius (docs/model.md section 3).
    let shared = towsteer_core::Design::new(
        vec![0.0, -45.0, 45.0],
        retrieved["t0"].as_f64().unwrap(),
        retrieved["t1"].as_f64().unwrap(),
    );
    assert_eq!(
        retrieved["min_steering_radius"].as_f64(),
        towsteer_core::structure::laminate::min_steering_radius_of(&shared, 0.3048)
    );
    assert!(per_ply["min_steering_radius"].as_f64().unwrap() > 0.0);
    // Issue 16, item 4: every design of the report carries its flutter margins.
    for key in ["retrieved", "retrieved_per_ply", "direct"] {
        assert_eq!(
            v[key]["speeds_at_damping"].as_array().unwrap().len(),
            3,
            "{key}"
        );
        assert!(v[key].get("hump_margin").is_some(), "{key}");
    }
    let direct = v["direct"]["instability_speed"].as_f64().unwrap();
    assert!(v["direct"]["t0"].is_f64() && v["direct"]["t1"].is_f64());
    // DE with the paper's budget lands near the reference optimum.
    assert!(direct > 39.5, "direct optimum {direct}");
    assert!(
        continuous >= direct.min(40.543) - 1e-9,
        "{continuous} < {direct}"
    );
}

#[test]
fn bad_station_count_is_rejected_with_its_value() {
    let o = towsteer(&["lp-optimise", "--stations", "1"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--stations") && err.contains('1'), "{err}");
}

#[test]
fn bad_layup_is_rejected() {
    let o = towsteer(&["lp-optimise", "--layup", "0,x"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("'x'"));
}

/// Issue 16, item 2: `--min-radius` binds the direct optimum and both retrievals; on C1 the
/// unconstrained designs turn at about 0.24 m, so under 0.5 m both retrievals lie on the bound.
#[test]
fn min_radius_binds_the_direct_and_retrieved_designs() {
    let o = towsteer(&[
        "lp-optimise",
        "--stations",
        "3",
        "--min-radius",
        "0.5",
        "--json",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["min_radius"].as_f64(), Some(0.5));
    for key in ["retrieved", "retrieved_per_ply", "direct"] {
        let r = v[key]["min_steering_radius"].as_f64().unwrap();
        assert!(r >= 0.5 * (1.0 - 1e-12), "{key}: radius {r}");
        // The retrievals start from paths that turn too tightly, so they end on the bound;
        // the direct optimum of the paper's budget need not (0.805 m at seed 1).
        let active = v[key]["min_radius_active"].as_bool().unwrap();
        assert_eq!(active, r <= 0.5 * 1.01, "{key}: radius {r}");
        if key != "direct" {
            assert!(active, "{key}: radius {r}");
        }
    }
    // The relaxation ignores the radius; at 3 stations it ends above the constrained designs.
    let continuous = v["continuous"]["instability_speed"].as_f64().unwrap();
    assert!(continuous >= v["direct"]["instability_speed"].as_f64().unwrap() - 1e-9);
    let table = towsteer(&["lp-optimise", "--stations", "3", "--min-radius", "0.5"]);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(text.contains("min radius >= 0.5 m"), "{text}");
    assert!(text.contains("on the bound"), "{text}");
    assert!(text.contains("margins of the direct optimum:"), "{text}");
}

#[test]
fn bad_min_radius_is_rejected_with_its_value() {
    for bad in ["-1", "0", "NaN", "inf"] {
        let o = towsteer(&["lp-optimise", "--min-radius", bad]);
        assert_eq!(o.status.code(), Some(1), "{bad}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("min-radius"), "{bad}: {err}");
    }
}

/// Issue 31, item 4: the relaxation's optimum is a local optimum climbed from the direct
/// optimum's lamination parameters, an estimate and not a bound: at 2 stations it lies below the
/// direct optimum (about 38.7 against 41.09 m/s), and the table says what it is and why.
#[test]
fn the_relaxation_is_printed_as_an_estimate_not_a_bound() {
    let v: Value =
        serde_json::from_slice(&towsteer(&["lp-optimise", "--stations", "2", "--json"]).stdout)
            .unwrap();
    let relaxation = v["continuous"]["instability_speed"].as_f64().unwrap();
    let start = v["continuous"]["start_speed"].as_f64().unwrap();
    let direct = v["direct"]["instability_speed"].as_f64().unwrap();
    // The climb never goes down from its start; at 2 stations the start is below the direct
    // optimum (linear D(x) between root and tip cannot follow the tow path), and so is the end.
    assert!(relaxation >= start - 1e-9, "{relaxation} < {start}");
    assert!(relaxation < direct, "{relaxation} >= {direct}");
    let o = towsteer(&["lp-optimise", "--stations", "2"]);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        !table.contains("upper bound") && !table.contains("continuous"),
        "{table}"
    );
    assert!(
        table.contains(&format!(
            "relaxation    {relaxation:.3} m/s, a local optimum of the lamination-parameter relaxation (an estimate, not a bound)"
        )),
        "{table}"
    );
    assert!(
        table.contains("note          the relaxation's optimum is below the direct T0/T1 optimum"),
        "{table}"
    );
}
