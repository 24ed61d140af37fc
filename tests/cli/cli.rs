//! The `towsteer` command line: output formats, batch mode, and clear errors for bad input.

use std::process::Output;

use serde_json::Value;

use crate::common::{scratch, towsteer};

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn analyse_json_has_the_documented_fields() {
    // Negative values after flags without '=', as users type them.
    let o = towsteer(&[
        "analyse", "--layup", "0,-45,45", "--t0", "-13.84", "--t1", "62.83", "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let vf = v["flutter_speed"].as_f64().unwrap();
    assert!((vf - 40.543).abs() < 0.02, "{vf}");
    assert!((v["divergence_speed"].as_f64().unwrap() - 46.43).abs() < 0.02);
    assert_eq!(v["instability_speed"].as_f64().unwrap(), vf);
    assert!(v["flutter_frequency_hz"].as_f64().unwrap() > 0.0);
    assert_eq!(v["terms"], 12);
    let f: Vec<f64> = v["natural_frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(f.len() >= 4 && f.windows(2).all(|w| w[0] <= w[1]));
    assert!((f[0] - 9.620).abs() < 0.005);
}

/// Issue 16, item 4: the flutter margins in the table and JSON of `analyse` and in the batch,
/// with the warning on the C1 knife edge (docs/model.md section 6, "Flutter margins").
#[test]
fn analyse_reports_the_flutter_margins_and_warns_on_a_knife_edge() {
    let knife = [
        "analyse", "--layup", "0,-45,45", "--t0", "-11.0329", "--t1", "61.5508",
    ];
    let o = towsteer(&[&knife[..], &["--json"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let text = stdout(&o);
    let at = |key: &str| text.find(&format!("\"{key}\":")).unwrap();
    assert!(
        at("steering_radii") < at("speeds_at_damping")
            && at("speeds_at_damping") < at("hump_margin")
            && at("hump_margin") < at("hump_margin_warning"),
        "new fields at the end: {text}"
    );
    let h = &v["hump_margin"];
    assert!(h["damping_ratio"].as_f64().unwrap().abs() < 1e-5, "{h}");
    assert!((h["speed"].as_f64().unwrap() - 34.63).abs() < 0.02, "{h}");
    assert!(
        (h["frequency_hz"].as_f64().unwrap() - 47.1).abs() < 0.1,
        "{h}"
    );
    let at = v["speeds_at_damping"].as_array().unwrap();
    let zetas: Vec<f64> = at
        .iter()
        .map(|s| s["damping_ratio"].as_f64().unwrap())
        .collect();
    assert_eq!(zetas, [0.005, 0.01, 0.03]);
    assert!((at[1]["speed"].as_f64().unwrap() - 30.535).abs() < 0.01);
    let warning = v["hump_margin_warning"].as_str().unwrap();
    assert!(stderr(&o).contains(warning), "{}", stderr(&o));
    let o = towsteer(&knife);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    assert!(table.contains("hump margin   damping ratio 7.7"), "{table}");
    assert!(table.contains("0.01: 30.535 m/s"), "{table}");
    // Issue 31: each warning once, on standard error, not again in the table.
    assert!(!table.contains(warning), "{table}");
    assert_eq!(stderr(&o).matches(warning).count(), 1, "{}", stderr(&o));
    // Straight fibres: no hump, null, no warning.
    let o = towsteer(&["analyse", "--layup", "0,-45,45", "--json"]);
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!(v["hump_margin"].is_null() && v.get("hump_margin_warning").is_none());
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
    // The batch: the same fields on every line, the warning with the line number.
    let dir = scratch("margins_batch");
    let batch = dir.join("designs.jsonl");
    std::fs::write(
        &batch,
        "{\"layup\":[0,-45,45]}\n{\"layup\":[0,-45,45],\"t0\":-11.0329,\"t1\":61.5508}\n",
    )
    .unwrap();
    let o = towsteer(&["analyse", "--batch", batch.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(lines[0]["hump_margin"].is_null());
    assert_eq!(lines[1]["hump_margin"], v_hump(&knife));
    assert!(
        stderr(&o).contains("line 2: warning: hump margin"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("line 1"), "{}", stderr(&o));
}

/// Issue 16, item 4: the study reports carry the margins of their designs, computed in the
/// study (the library and the CLI print the same JSON, `tests/cli/study.rs`): the optimum's, the
/// robust design's (with the warning on the C1 knife edge) and every Pareto member's.
#[test]
fn study_reports_give_the_flutter_margins() {
    let o = towsteer(&[
        "robust",
        "--layup",
        "0,-45,45",
        "--t0",
        "-11.0329",
        "--t1",
        "61.5508",
        "--samples",
        "2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.find("\"sample_speeds\"").unwrap() < text.find("\"speeds_at_damping\"").unwrap());
    let v: Value = serde_json::from_str(text.trim()).unwrap();
    assert!(
        v["hump_margin"]["damping_ratio"].as_f64().unwrap().abs() < 1e-5,
        "{v}"
    );
    let w = v["hump_margin_warning"].as_str().unwrap();
    assert!(
        stderr(&o).contains(&format!("the nominal design: {w}")),
        "{}",
        stderr(&o)
    );
    let o = towsteer(&[
        "optimise", "--layup", "0,-45,45", "--pop", "6", "--gens", "1", "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.find("\"history\"").unwrap() < text.find("\"speeds_at_damping\"").unwrap());
    let v: Value = serde_json::from_str(text.trim()).unwrap();
    assert_eq!(v["speeds_at_damping"].as_array().unwrap().len(), 3);
    assert!(v.get("hump_margin").is_some());
    let dir = scratch("margins_pareto");
    let o = towsteer(&[
        "pareto",
        "--layup",
        "0,-45,45",
        "--pop",
        "6",
        "--gens",
        "1",
        "--samples",
        "2",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    for m in v["front"].as_array().unwrap() {
        assert_eq!(m["speeds_at_damping"].as_array().unwrap().len(), 3, "{m}");
        assert!(m.get("hump_margin").is_some(), "{m}");
    }
}

/// Issue 16, item 4: `--min-hump-margin` is a real constraint. The paper's DE budget (seed 1)
/// on C1 finds 41.09 m/s with a hump margin of 0.013 (warned about); with the bound 0.03 the
/// optimum meets it (0.032, 40.44 m/s), at a lower speed; bad bounds are clear errors.
#[test]
fn optimise_honours_a_minimum_hump_margin() {
    let run = |extra: &[&str]| {
        let o = towsteer(&[&["optimise", "--layup", "0,-45,45", "--json"], extra].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
        (v, stderr(&o))
    };
    let (free, err) = run(&[]);
    let free_margin = free["hump_margin"]["damping_ratio"].as_f64().unwrap();
    assert!(free_margin < 0.03, "{free}");
    assert!(free.get("min_hump_margin").is_none());
    assert_eq!(
        free_margin < 0.015,
        err.contains("the optimum: warning: hump margin"),
        "{err}"
    );
    let (held, err) = run(&["--min-hump-margin", "0.03"]);
    assert_eq!(held["min_hump_margin"], 0.03);
    let margin = held["hump_margin"]["damping_ratio"]
        .as_f64()
        .unwrap_or(f64::INFINITY);
    assert!(margin >= 0.03, "{held}");
    assert!(!err.contains("warning"), "{err}");
    let (v_free, v_held) = (
        free["instability_speed"].as_f64().unwrap(),
        held["instability_speed"].as_f64().unwrap(),
    );
    assert!(v_held < v_free, "{v_held} vs {v_free}");
    for bad in ["0", "-0.01", "NaN", "1"] {
        let o = towsteer(&["optimise", "--min-hump-margin", bad]);
        assert!(!o.status.success());
        assert!(stderr(&o).contains("min-hump-margin"), "{}", stderr(&o));
    }
}

fn v_hump(args: &[&str]) -> Value {
    let o = towsteer(&[args, &["--json"]].concat());
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    v["hump_margin"].clone()
}

/// `--no-margins` leaves out exactly the flutter margins (they cost about 100 times the
/// analysis), in the table, the JSON and the batch.
#[test]
fn no_margins_leaves_out_only_the_margins() {
    let args = [
        "analyse", "--layup", "0,-45,45", "--t0", "-13.84", "--t1", "62.83", "--json",
    ];
    let with: Value = serde_json::from_str(stdout(&towsteer(&args)).trim()).unwrap();
    let o = towsteer(&[&args[..], &["--no-margins"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let without: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let mut stripped = with.as_object().unwrap().clone();
    for key in ["speeds_at_damping", "hump_margin", "hump_margin_warning"] {
        stripped.remove(key);
    }
    assert!(with.get("hump_margin").is_some());
    assert_eq!(Value::Object(stripped), without);
    let table = stdout(&towsteer(&[&args[..7], &["--no-margins"]].concat()));
    assert!(
        table.contains("flutter") && !table.contains("hump margin"),
        "{table}"
    );
    let dir = scratch("no-margins");
    let batch = dir.join("b.jsonl");
    std::fs::write(
        &batch,
        "{\"layup\":[0,-45,45],\"t0\":-13.84,\"t1\":62.83}\n",
    )
    .unwrap();
    let path = batch.to_str().unwrap();
    let o = towsteer(&["analyse", "--batch", path, "--json", "--no-margins"]);
    let line: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!(line.get("hump_margin").is_none() && line.get("flutter_speed").is_some());
}

#[test]
fn every_report_gives_the_steering_radius() {
    // The C1 optimum passes through 0 degrees in its first ply: R = s / |T1 - T0| (docs/model.md
    // section 3), 0.3048 m / 76.67 deg = 0.2278 m; the per-ply radii follow each ply's path.
    let want = 0.3048 / 76.67f64.to_radians();
    let o = towsteer(&[
        "analyse", "--layup", "0,-45,45", "--t0", "-13.84", "--t1", "62.83", "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let r = v["min_steering_radius"].as_f64().unwrap();
    assert!((r - want).abs() < 1e-12, "{r}");
    let per_ply = v["steering_radii"].as_array().unwrap();
    assert_eq!(per_ply.len(), 3);
    assert!(per_ply.iter().all(|p| p.as_f64().unwrap() >= r));
    // Straight fibres: null (an infinite radius), in JSON and in the table.
    let o = towsteer(&["analyse", "--layup", "0,-45,45", "--json"]);
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!(v["min_steering_radius"].is_null());
    let o = towsteer(&[
        "analyse", "--layup", "0,-45,45", "--t0", "-13.84", "--t1", "62.83",
    ]);
    assert!(
        stdout(&o).contains("steering      min radius 0.228 m"),
        "{}",
        stdout(&o)
    );
    // robust reports the nominal design's.
    let o = towsteer(&[
        "robust",
        "--layup",
        "0,-45,45",
        "--t0",
        "-13.84",
        "--t1",
        "62.83",
        "--samples",
        "4",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!((v["min_steering_radius"].as_f64().unwrap() - want).abs() < 1e-12);
}

#[test]
fn analyse_reports_null_when_no_instability_below_the_ceiling() {
    let o = towsteer(&[
        "analyse",
        "--layup",
        "-45,45,45",
        "--t0",
        "-12",
        "--t1",
        "13.69",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!(v["divergence_speed"].is_null());
    let o = towsteer(&[
        "analyse",
        "--layup",
        "-45,45,45",
        "--v-max",
        "30",
        "--json",
        "--terms",
        "10",
    ]);
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!(
        v["flutter_speed"].is_null()
            && v["instability_speed"].is_null()
            && v["flutter_frequency_hz"].is_null()
    );
    assert_eq!(v["terms"], 10);
}

#[test]
fn analyse_table_is_readable() {
    let o = towsteer(&["analyse"]);
    assert!(o.status.success());
    let out = stdout(&o);
    assert!(out.contains("flutter       31.149 m/s"), "{out}");
    assert!(out.contains("divergence    75.62"), "{out}");
}

#[test]
fn batch_evaluates_every_good_line_in_order_and_reports_bad_ones() {
    let dir = scratch("batch");
    let file = dir.join("designs.jsonl");
    std::fs::write(
        &file,
        concat!(
            "{\"layup\":[0,-45,45],\"t0\":-13.84,\"t1\":62.83}\n",
            "{\"layup\":[-45,45,45]}\n",
            "{\"layup\":[0,-45,45],\"terms\":0}\n",
            "\n",
            "not json\n",
            "{\"layup\":[0,-45,45],\"t0\":-11.062,\"t1\":61.581,\"v_max\":100}\n",
            "{\"layup\":[0,-45,45],\"wingspan\":3}\n",
        ),
    )
    .unwrap();
    let o = towsteer(&["analyse", "--batch", file.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(1), "bad lines give a non-zero exit");
    let lines: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 6, "one output per non-empty input line");
    assert!((lines[0]["flutter_speed"].as_f64().unwrap() - 40.543).abs() < 0.02);
    assert!((lines[1]["flutter_speed"].as_f64().unwrap() - 39.470).abs() < 0.02);
    assert_eq!(lines[2]["line"], 3);
    assert!(lines[2]["error"].as_str().unwrap().contains("terms"));
    assert_eq!(lines[3]["line"], 5);
    assert!((lines[4]["flutter_speed"].as_f64().unwrap() - 34.40).abs() < 0.01);
    assert_eq!(lines[4]["v_max"], 100.0);
    assert_eq!(lines[5]["line"], 7);
    assert!(lines[5]["error"].as_str().unwrap().contains("wingspan"));
    let err = stderr(&o);
    assert!(
        err.contains("line 3") && err.contains("line 5") && err.contains("line 7"),
        "{err}"
    );
}

/// Each kind of bad setting: a clear message naming the field and value, a non-zero exit, no panic.
/// Issue 17, item 2: an instability in a mode that is not converged in M is reported with a flag
/// and a warning in every output (a [-50/35]s plate at M = 3 in thin air, the C API's flagged
/// case; the oracle's design 5438, this test's case before the bounds of docs/model.md section
/// 11, lies outside them); the paper's plate carries neither.
#[test]
fn an_unconverged_first_instability_is_flagged_and_warned_about() {
    let dir = scratch("unconverged");
    let batch = dir.join("batch.jsonl");
    std::fs::write(
        &batch,
        concat!(
            r#"{"layup":[-50,35],"t0":25,"t1":-75,"terms":3,"air_density":0.03,"v_max":400}"#,
            "\n",
            r#"{"layup":[0,-45,45],"t0":-13.84,"t1":62.83}"#,
            "\n"
        ),
    )
    .unwrap();
    let o = towsteer(&["analyse", "--batch", batch.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let flagged = lines[0]["unconverged_modes_unstable_below"]
        .as_f64()
        .unwrap();
    assert!((flagged - 66.79).abs() < 0.01, "{flagged}");
    assert_eq!(lines[0]["instability_speed"].as_f64(), Some(flagged));
    let warning = lines[0]["warning"].as_str().unwrap();
    assert!(warning.contains("not converged in M") && warning.contains("M = 7"));
    assert!(
        stderr(&o).contains(&format!("line 1: {warning}")),
        "{}",
        stderr(&o)
    );
    let plate = lines[1].as_object().unwrap();
    assert!(
        !plate.contains_key("unconverged_modes_unstable_below") && !plate.contains_key("warning")
    );
    assert!(!stderr(&o).contains("line 2"), "{}", stderr(&o));
}

#[test]
fn bad_input_gives_clear_errors_and_nonzero_exit() {
    // A half stack of 29 plies: 7.8 mm on the 76.2 mm chord.
    let thick = vec!["0"; 29].join(",");
    let cases: &[(&[&str], &str)] = &[
        (
            &["analyse", "--terms", "0"],
            "--terms must lie in [1, 20], got 0",
        ),
        (
            &["analyse", "--terms", "21"],
            "--terms must lie in [1, 20], got 21",
        ),
        (
            &["analyse", "--terms", "-3"],
            "--terms must be a whole number in [1, 20], got -3",
        ),
        (
            &["analyse", "--v-max", "-5"],
            "--v-max must be positive, got -5",
        ),
        (
            &["analyse", "--v-max", "NaN"],
            "--v-max must be a finite number, got NaN",
        ),
        (
            &["analyse", "--v-max", "inf"],
            "--v-max must be a finite number, got inf",
        ),
        (
            &["analyse", "--air-density", "0"],
            "--air-density must be positive, got 0",
        ),
        (
            &["analyse", "--layup", "0", "--air-density", "3"],
            "mass ratio mu = 4 rho_m h / (pi rho c) = 2.2688",
        ),
        (
            &["analyse", "--layup", &thick],
            "thickness over chord must be at most 0.1",
        ),
        (
            &["analyse", "--damping-required", "0.9"],
            "--damping-required must lie in [0, 0.5], got 0.9",
        ),
        (
            &["analyse", "--gauss-points", "5"],
            "--gauss-points must lie in [14, 1024], got 5",
        ),
        (
            &["analyse", "--layup", ""],
            "--layup must list at least one ply angle",
        ),
        (
            &["analyse", "--layup", "0,abc,45"],
            "'abc' is not a ply angle",
        ),
        (
            &["analyse", "--layup", "0,nan"],
            "--layup must be a finite number, got NaN",
        ),
        (
            &["analyse", "--t0", "1e9"],
            "--t0 must lie in [-360, 360], got 1e9",
        ),
        (
            &["analyse", "--batch", "/nonexistent/file.jsonl", "--json"],
            "cannot read batch file",
        ),
        (
            &["sweep", "--out", "/tmp/x", "--step", "0"],
            "--step must be a positive speed increment",
        ),
        (&["analyse", "--t0"], "a value is required"),
        (&["frobnicate"], "unrecognized subcommand"),
    ];
    for (args, expected) in cases {
        let o = towsteer(args);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert_ne!(o.status.code(), Some(101), "{args:?} panicked: {err}");
        // Issue 31: a usage or input error exits 1 (clap's own usage errors too).
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(expected),
            "{args:?}: expected '{expected}' in:\n{err}"
        );
        assert!(stdout(&o).is_empty(), "{args:?} printed to stdout");
    }
}

#[test]
fn sweep_writes_csv_and_svg() {
    let dir = scratch("sweep");
    let o = towsteer(&[
        "sweep",
        "--layup",
        "0,-45,45",
        "--v-max",
        "60",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("flutter     31.149 m/s"));
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("speed_mps,mode,frequency_hz,damping_ratio")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    // 121 speeds (0..=60 by 0.5) x 24 branches at rest.
    assert_eq!(rows.iter().filter(|r| r[0] == 0.0).count(), 24);
    assert_eq!(
        rows.iter()
            .map(|r| r[0].to_bits())
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        121
    );
    // Mode 2 (the flutter branch of C1) changes sign between 31 and 31.5 m/s.
    let z = |v: f64| rows.iter().find(|r| r[0] == v && r[1] == 2.0).unwrap()[3];
    assert!(z(31.0) > 0.0 && z(31.5) < 0.0);
    let svg = std::fs::read_to_string(dir.join("vg.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("damping ratio") && svg.contains("frequency (Hz)"));
    assert!(!dir.join("sweep.tmp").exists());
}
