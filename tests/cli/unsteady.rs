//! `analyse --aero quasi-steady|unsteady` and `--section goland|FILE.json` (issue 15,
//! docs/model.md section 12).

use serde_json::Value;

use crate::common::towsteer;

fn json(args: &[&str]) -> Value {
    let o = towsteer(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON")
}

/// The Goland wing from the command line: unsteady 137.335 m/s at 11.037 Hz = 69.35 rad/s
/// (published 137 m/s and 70.7 rad/s), quasi-steady 105.32 m/s; a section file overrides the Goland values it names and a bad
/// value is rejected with its range.
#[test]
fn analyse_a_wing_section_under_both_models() {
    let u = json(&[
        "analyse",
        "--section",
        "goland",
        "--aero",
        "unsteady",
        "--json",
    ]);
    assert_eq!(u["aero_model"], "unsteady");
    assert!(
        (u["flutter_speed"].as_f64().unwrap() - 137.335).abs() < 5e-3,
        "{u}"
    );
    // Issue 31: Hz to users, as for the plate (69.346 rad/s).
    let hz = u["flutter_frequency_hz"].as_f64().unwrap();
    assert!((hz * std::f64::consts::TAU - 69.346).abs() < 5e-3, "{u}");
    let q = json(&["analyse", "--section", "goland", "--json"]);
    assert_eq!(q["aero_model"], "quasi-steady");
    assert!(
        (q["flutter_speed"].as_f64().unwrap() - 105.32).abs() < 0.01,
        "{q}"
    );
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let file = dir.join("section-stiff.json");
    std::fs::write(&file, r#"{"torsional_stiffness": 2.0e6}"#).unwrap();
    let stiff = json(&["analyse", "--section", file.to_str().unwrap(), "--json"]);
    assert_eq!(stiff["section"]["torsional_stiffness"], 2.0e6);
    assert_eq!(stiff["section"]["chord"], 1.8288);
    let bad = dir.join("section-bad.json");
    std::fs::write(&bad, r#"{"elastic_axis": 1.5}"#).unwrap();
    let o = towsteer(&["analyse", "--section", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("elastic_axis must lie in [0, 1], got 1.5"));
}

/// The plate under the unsteady model: C1 at 36.784 m/s; the default report carries no
/// aero_model field (unchanged), the unsteady one does, with the unsteady model's margins (the
/// instability speed at each required damping ratio, never above the one at zero damping); a
/// bad model name is rejected with the accepted ones.
#[test]
fn analyse_the_plate_under_the_unsteady_model() {
    let u = json(&["analyse", "--aero", "unsteady", "--json"]);
    assert_eq!(u["aero_model"], "unsteady");
    assert!(
        (u["flutter_speed"].as_f64().unwrap() - 36.784).abs() < 2e-3,
        "{u}"
    );
    assert!(u.get("hump_margin").is_some(), "{u}");
    let at = u["speeds_at_damping"].as_array().unwrap();
    assert_eq!(at.len(), 3, "{u}");
    let mut previous = u["instability_speed"].as_f64().unwrap();
    for s in at {
        let v = s["speed"].as_f64().unwrap();
        assert!(v <= previous, "{u}");
        previous = v;
    }
    let q = json(&["analyse", "--json", "--no-margins"]);
    assert!(q.get("aero_model").is_none());
    assert!((q["flutter_speed"].as_f64().unwrap() - 31.149).abs() < 2e-3);
    let o = towsteer(&["analyse", "--aero", "steady"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("quasi-steady or unsteady"));
}

/// `sweep --aero unsteady`: the p-k V-g / V-f curves of the eight lowest modes with Jones'
/// C(k), whose crossing is the finite-state flutter speed (C1: 36.784 m/s at 25.0 Hz); no root
/// appears twice at one speed (after the bending-torsion coalescence the p-k iteration of the
/// second mode falls onto the first mode's root, and is left out).
#[test]
fn sweep_under_the_unsteady_model_crosses_at_its_flutter_speed() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sweep-unsteady");
    let _ = std::fs::remove_dir_all(&dir);
    let o = towsteer(&[
        "sweep",
        "--layup",
        "0,-45,45",
        "--v-max",
        "60",
        "--aero",
        "unsteady",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("flutter     36.784 m/s"), "{out}");
    assert!(out.contains("(120 speeds)"), "{out}");
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let rows: Vec<(f64, usize, f64, f64)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].parse().unwrap(),
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
            )
        })
        .collect();
    assert!(rows.iter().all(|r| r.0 > 0.0 && (1..=8).contains(&r.1)));
    // The least damped root changes sign between 36.5 and 37 m/s, at about 25 Hz.
    let least = |v: f64| {
        rows.iter()
            .filter(|r| r.0 == v)
            .min_by(|a, b| a.3.total_cmp(&b.3))
            .copied()
            .unwrap()
    };
    let (below, above) = (least(36.5), least(37.0));
    assert!(below.3 > 0.0 && above.3 < 0.0, "{below:?} {above:?}");
    assert!((above.2 - 25.0).abs() < 0.5, "{above:?}");
    for v in [36.5, 37.0, 40.0] {
        let at: Vec<_> = rows.iter().filter(|r| r.0 == v).collect();
        for (i, a) in at.iter().enumerate() {
            for b in &at[..i] {
                assert!(
                    a.2 != b.2 || a.3 != b.3,
                    "a root twice at {v} m/s: {a:?} {b:?}"
                );
            }
        }
    }
}

/// Issue 15, item 5: `optimise`, `robust` and `pareto` take `--aero unsteady`. Their reports
/// name the model, carry the unsteady model's flutter margins (those `analyse --aero unsteady`
/// gives for the same design), and give its numbers; the quasi-steady reports do not change (no
/// `aero_model` key); a hump-margin bound is kept under the unsteady model.
#[test]
fn studies_take_the_unsteady_model() {
    let o = json(&[
        "optimise", "--layup", "0,-45,45", "--aero", "unsteady", "--pop", "6", "--gens", "2",
        "--json",
    ]);
    assert_eq!(o["aero_model"], "unsteady", "{o}");
    let (t0, t1) = (o["t0"].as_f64().unwrap(), o["t1"].as_f64().unwrap());
    let a = json(&[
        "analyse",
        "--layup",
        "0,-45,45",
        &format!("--t0={t0}"),
        &format!("--t1={t1}"),
        "--aero",
        "unsteady",
        "--json",
    ]);
    assert_eq!(a["instability_speed"], o["instability_speed"], "{a} {o}");
    assert_eq!(a["speeds_at_damping"], o["speeds_at_damping"], "{a} {o}");
    assert_eq!(a["hump_margin"], o["hump_margin"], "{a} {o}");
    assert_eq!(o["speeds_at_damping"].as_array().unwrap().len(), 3, "{o}");

    let r = json(&[
        "robust",
        "--layup",
        "0,-45,45",
        "--aero",
        "unsteady",
        "--samples",
        "6",
        "--json",
    ]);
    assert_eq!(r["aero_model"], "unsteady");
    // The C1 baseline under the unsteady model: 36.784 m/s (docs/model.md section 12).
    assert!(
        (r["nominal"].as_f64().unwrap() - 36.784).abs() < 1e-3,
        "{r}"
    );

    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pareto-unsteady");
    let _ = std::fs::remove_dir_all(&dir);
    let p = json(&[
        "pareto",
        "--layup",
        "0,-45,45",
        "--aero",
        "unsteady",
        "--pop",
        "6",
        "--gens",
        "1",
        "--samples",
        "4",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(p["aero_model"], "unsteady");
    for m in p["front"].as_array().unwrap() {
        assert_eq!(m["speeds_at_damping"].as_array().unwrap().len(), 3, "{m}");
    }

    let q = json(&["optimise", "--pop", "4", "--gens", "0", "--json"]);
    assert!(q.get("aero_model").is_none());

    let b = json(&[
        "optimise",
        "--layup",
        "0,-45,45",
        "--aero",
        "unsteady",
        "--min-hump-margin",
        "0.015",
        "--pop",
        "4",
        "--gens",
        "0",
        "--json",
    ]);
    assert!(
        b["hump_margin"].is_null() || b["hump_margin"]["damping_ratio"].as_f64().unwrap() >= 0.015,
        "{b}"
    );
}

/// `analyse --batch --aero unsteady`: every line under the unsteady model (C1 36.784 m/s, C2
/// at M = 10 48.705 m/s, docs/model.md section 12), in input order, named in each line.
#[test]
fn a_batch_under_the_unsteady_model() {
    let path = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("unsteady.jsonl");
    std::fs::write(
        &path,
        "{\"layup\":[0,-45,45]}\n{\"layup\":[-45,45,45],\"terms\":10}\n",
    )
    .unwrap();
    let o = towsteer(&[
        "analyse",
        "--batch",
        path.to_str().unwrap(),
        "--json",
        "--aero",
        "unsteady",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lines: Vec<Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    for (v, speed) in lines.iter().zip([36.784, 48.705]) {
        assert_eq!(v["aero_model"], "unsteady", "{v}");
        assert!(
            (v["flutter_speed"].as_f64().unwrap() - speed).abs() < 1e-3,
            "{v}"
        );
        assert_eq!(v["speeds_at_damping"].as_array().unwrap().len(), 3, "{v}");
    }
}
