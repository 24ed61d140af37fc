//! `towsteer optimise`, `robust`, `pareto`: results against the paper (docs/model.md section 8,
//! paper Table 3), determinism across thread counts, checkpoint/resume, and bad input.

use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::common::scratch;

fn towsteer_with(args: &[&str], threads: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_towsteer"));
    c.args(args).env_remove("TOWSTEER_PLUGIN_PATH");
    if let Some(t) = threads {
        c.env("RAYON_NUM_THREADS", t);
    }
    c.output().expect("the binary runs")
}

fn towsteer(args: &[&str]) -> Output {
    towsteer_with(args, None)
}

fn json(o: &Output) -> Value {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

#[test]
fn optimise_json_has_the_documented_fields() {
    let v = json(&towsteer(&[
        "optimise", "--layup", "0,-45,45", "--pop", "8", "--gens", "3", "--seed", "5", "--json",
    ]));
    for key in [
        "t0",
        "t1",
        "instability_speed",
        "flutter_speed",
        "evaluations",
    ] {
        assert!(v.get(key).is_some(), "{key} missing in {v}");
    }
    assert!(v.get("divergence_speed").is_some());
    assert_eq!(v["evaluations"], 8 * 4);
    assert!((-90.0..=90.0).contains(&f(&v, "t0")) && (-90.0..=90.0).contains(&f(&v, "t1")));
    // The reported speed is that design's: analyse it independently.
    let a = json(&towsteer(&[
        "analyse",
        "--layup",
        "0,-45,45",
        "--t0",
        &f(&v, "t0").to_string(),
        "--t1",
        &f(&v, "t1").to_string(),
        "--json",
    ]));
    assert_eq!(f(&a, "instability_speed"), f(&v, "instability_speed"));
    // And its steering radius (docs/model.md section 3), null when the optimum is straight.
    assert_eq!(a["min_steering_radius"], v["min_steering_radius"]);
}

/// Issue 6, item 4: the same seed gives identical output on 1 and 2 threads (optimise, pareto).
#[test]
fn same_seed_same_output_on_one_and_two_threads() {
    let args = [
        "optimise", "--layup", "0,-45,45", "--pop", "8", "--gens", "4", "--jde", "--seed", "9",
        "--json",
    ];
    let one = towsteer_with(&args, Some("1"));
    let two = towsteer_with(&args, Some("2"));
    assert!(one.status.success() && two.status.success());
    assert_eq!(one.stdout, two.stdout);
    let (d1, d2) = (scratch("pareto-t1"), scratch("pareto-t2"));
    let pareto = |dir: &PathBuf, t| {
        towsteer_with(
            &[
                "pareto",
                "--layup",
                "0,-45,45",
                "--pop",
                "6",
                "--gens",
                "3",
                "--samples",
                "8",
                "--seed",
                "4",
                "--out",
                dir.to_str().unwrap(),
                "--json",
            ],
            Some(t),
        )
    };
    let (a, b) = (pareto(&d1, "1"), pareto(&d2, "2"));
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    assert_eq!(a.stdout, b.stdout);
    assert_eq!(
        std::fs::read(d1.join("front.csv")).unwrap(),
        std::fs::read(d2.join("front.csv")).unwrap()
    );
}

/// Issue 6, item 4: a run killed part-way and resumed from its checkpoint prints exactly what
/// an uninterrupted run prints.
#[test]
fn killed_run_resumes_from_its_checkpoint_to_the_same_result() {
    let dir = scratch("resume");
    let ck = dir.join("run.ckpt.json");
    let args = |ck: &str| {
        vec![
            "optimise".to_string(),
            "--layup".into(),
            "0,-45,45".into(),
            "--pop".into(),
            "10".into(),
            "--gens".into(),
            "40".into(),
            "--seed".into(),
            "3".into(),
            "--json".into(),
            "--checkpoint".into(),
            ck.into(),
            "--resume".into(),
        ]
    };
    let whole_ck = dir.join("whole.ckpt.json");
    let whole = Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .args(args(whole_ck.to_str().unwrap()))
        .output()
        .unwrap();
    assert!(whole.status.success());

    let mut child = Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .args(args(ck.to_str().unwrap()))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let mut killed = false;
    loop {
        let generation = std::fs::read_to_string(&ck)
            .ok()
            .and_then(|s| serde_json::from_str::<Value>(&s).ok())
            .and_then(|v| v["state"]["generation"].as_u64());
        if generation.is_some_and(|g| g >= 3) {
            killed = child.kill().is_ok();
            break;
        }
        if child.try_wait().unwrap().is_some() || start.elapsed() > Duration::from_secs(120) {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = child.wait();
    let saved: Value = serde_json::from_str(&std::fs::read_to_string(&ck).unwrap()).unwrap();
    let at = saved["state"]["generation"].as_u64().unwrap();
    eprintln!("killed = {killed}, checkpoint at generation {at} of 40");
    assert!(at < 40 || !killed);
    let resumed = Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .args(args(ck.to_str().unwrap()))
        .output()
        .unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    assert_eq!(resumed.stdout, whole.stdout);
    // Only the checkpoints are in the directory: no temporary files left behind.
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["run.ckpt.json", "whole.ckpt.json"]);
}

/// Issue 6, item 2: paper Table 3 for its four designs, N = 100 Latin-hypercube samples, seed 1.
/// The mean must agree within three standard errors of the sampling (std / sqrt(N)) plus the
/// 1.5 % by which the paper's less-converged model differs (docs/model.md section 8). The extremes of
/// 100 samples are noisier: the paper's min must lie between our min and our 10th percentile
/// (and its max between our 90th percentile and our max), widened by the same 1.5 %, i.e.
/// where another sample set of the same size could have put it. J within 35 % where the paper's
/// J is consistent with its range.
#[test]
fn table_3_of_the_paper_within_sampling_noise() {
    // (layup, T0, T1, paper min, max, mean, J)
    let rows: [(&str, &str, &str, [f64; 4]); 4] = [
        ("0,-45,45", "-13.84", "62.83", [31.5, 41.2, 37.98, 0.0698]),
        ("-45,45,45", "-12.0", "13.69", [42.5, 43.8, 43.26, 0.0062]),
        (
            "0,-45,45",
            "-2.005",
            "35.53",
            [36.42, 37.86, 37.34, 0.008378],
        ),
        (
            "-45,45,45",
            "-26.03",
            "29.28",
            [39.84, 40.48, 40.19, f64::NAN],
        ),
    ];
    for (layup, t0, t1, paper) in rows {
        let v = json(&towsteer(&[
            "robust",
            "--layup",
            layup,
            "--t0",
            t0,
            "--t1",
            t1,
            "--samples",
            "100",
            "--sampler",
            "lhs",
            "--amplitude",
            "2",
            "--seed",
            "1",
            "--json",
        ]));
        for key in ["nominal", "mean", "min", "max", "std", "j"] {
            assert!(v[key].is_number(), "{key} missing in {v}");
        }
        let (mean, std) = (f(&v, "mean"), f(&v, "std"));
        assert!(f(&v, "min") <= mean && mean <= f(&v, "max"));
        let tol = 3.0 * std / 10.0 + 0.015 * paper[2];
        assert!(
            (mean - paper[2]).abs() <= tol,
            "{t0}/{t1}: mean {mean} vs {} (tol {tol})",
            paper[2]
        );
        let mut speeds: Vec<f64> = v["sample_speeds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(speeds.len(), 100);
        speeds.sort_by(f64::total_cmp);
        assert_eq!((speeds[0], speeds[99]), (f(&v, "min"), f(&v, "max")));
        let w = 0.015;
        let (lo, q10, q90, hi) = (speeds[0], speeds[10], speeds[89], speeds[99]);
        assert!(
            paper[0] >= lo * (1.0 - w) && paper[0] <= q10 * (1.0 + w),
            "{t0}/{t1}: paper min {} outside [{lo}, {q10}]",
            paper[0]
        );
        assert!(
            paper[1] >= q90 * (1.0 - w) && paper[1] <= hi * (1.0 + w),
            "{t0}/{t1}: paper max {} outside [{q90}, {hi}]",
            paper[1]
        );
        if paper[3].is_finite() {
            let j = f(&v, "j");
            assert!(
                (j / paper[3] - 1.0).abs() < 0.35,
                "{t0}/{t1}: J {j} vs {}",
                paper[3]
            );
        }
        // J is the mean relative deviation from the nominal: bounded by the range.
        let nominal = f(&v, "nominal");
        let bound = (f(&v, "max") - nominal)
            .abs()
            .max((nominal - f(&v, "min")).abs())
            / nominal;
        assert!(f(&v, "j") <= bound + 1e-12);
    }
}

#[test]
fn pareto_writes_the_front_and_its_plot() {
    let dir = scratch("pareto");
    let v = json(&towsteer(&[
        "pareto",
        "--layup",
        "0,-45,45",
        "--pop",
        "8",
        "--gens",
        "3",
        "--samples",
        "10",
        "--seed",
        "2",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]));
    let front = v["front"].as_array().unwrap();
    for m in front {
        // Every member carries the steering radius of its own tow path.
        let d = towsteer_core::Design::new(vec![0.0, -45.0, 45.0], f(m, "t0"), f(m, "t1"));
        let want = towsteer_core::structure::laminate::min_steering_radius_of(&d, 0.3048);
        assert_eq!(m["min_steering_radius"].as_f64(), want, "{m}");
    }
    assert!(!front.is_empty());
    let pts: Vec<(f64, f64)> = front.iter().map(|m| (f(m, "mean"), f(m, "j"))).collect();
    for a in &pts {
        for b in &pts {
            let dominated = b.0 >= a.0 && b.1 <= a.1 && (b.0 > a.0 || b.1 < a.1);
            assert!(!dominated, "{a:?} is dominated by {b:?}");
        }
    }
    assert!(f(&v, "hypervolume") > 0.0);
    assert_eq!(v["evaluations"], 8 * 4);
    assert_eq!(v["analyses"], 8 * 4 * 11);
    let csv = std::fs::read_to_string(dir.join("front.csv")).unwrap();
    assert_eq!(csv.lines().count(), pts.len() + 1);
    let svg = std::fs::read_to_string(dir.join("pareto.svg")).unwrap();
    // A circle per design and one in the legend.
    assert_eq!(svg.matches("<circle").count(), pts.len() + 1);
    let saved: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("front.json")).unwrap()).unwrap();
    assert_eq!(saved, v);
}

#[test]
fn bad_optimisation_input_is_named() {
    let cases: [(&[&str], &str); 9] = [
        (
            &["optimise", "--pop", "2"],
            "--pop must be a whole number in [4, 100000], got 2",
        ),
        (
            &["optimise", "--gens", "-1"],
            "--gens must be a whole number",
        ),
        (&["optimise", "--de-f", "0"], "--de-f 0 is not admissible"),
        (&["optimise", "--bounds", "5,1"], "--bounds must be LO,HI"),
        (
            &["optimise", "--bounds", "abc"],
            "--bounds must be two numbers",
        ),
        (
            &["optimise", "--objective", "nosuch"],
            "no objective strategy named 'nosuch'",
        ),
        (
            &["optimise", "--objective", "mean-and-variation"],
            "single-valued objective",
        ),
        (
            &["robust", "--samples", "0"],
            "--samples must be a whole number in [1, 1000000], got 0",
        ),
        (
            &["robust", "--sampler", "nosuch"],
            "no sampler strategy named 'nosuch'",
        ),
    ];
    for (args, message) in cases {
        let o = towsteer(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(err.contains(message), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?} printed a result");
    }
    let o = towsteer(&["optimise", "--resume"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--checkpoint"));
    // A checkpoint of another run is refused.
    let dir = scratch("bad-ckpt");
    let ck = dir.join("c.json");
    let ck = ck.to_str().unwrap();
    let run = |layup| {
        towsteer(&[
            "optimise",
            "--layup",
            layup,
            "--pop",
            "4",
            "--gens",
            "1",
            "--checkpoint",
            ck,
            "--resume",
            "--json",
        ])
    };
    assert!(run("0,-45,45").status.success());
    let o = run("-45,45,45");
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("other options or another problem"));
}

/// Issue 16: `--min-radius` is a real constraint. Where it binds (the unconstrained C1 optimum
/// turns its fibres at 0.228 m) the optimum lies on it, and every front member meets it.
#[test]
fn min_radius_is_honoured_and_active_where_it_binds() {
    let v = json(&towsteer(&[
        "optimise",
        "--layup",
        "0,-45,45",
        "--min-radius",
        "0.4",
        "--pop",
        "30",
        "--gens",
        "40",
        "--jde",
        "--json",
    ]));
    let r = f(&v, "min_steering_radius");
    assert!(
        (0.4..0.4 * 1.01).contains(&r),
        "radius {r} not on the bound"
    );
    assert_eq!(v["min_radius"], 0.4);
    assert_eq!(v["min_radius_active"], true);
    // The constraint costs speed against the unconstrained optimum (41.09 m/s at this budget).
    assert!(f(&v, "instability_speed") < 41.0, "{v}");

    let dir = scratch("pareto-min-radius");
    let p = json(&towsteer(&[
        "pareto",
        "--layup",
        "0,-45,45",
        "--min-radius",
        "0.5",
        "--pop",
        "16",
        "--gens",
        "20",
        "--samples",
        "10",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]));
    assert_eq!(p["min_radius"], 0.5);
    let front = p["front"].as_array().unwrap();
    for m in front {
        let r = m["min_steering_radius"].as_f64().unwrap_or(f64::INFINITY);
        assert!(r >= 0.5, "front member below the bound: {m}");
    }
    // The unconstrained front's fastest members turn at 0.25 m, so the bound binds at the
    // fast end: the member of highest mean lies near it (0.528 m at this budget; GDE3 closes
    // on a binding bound slowly, so the tolerance is 10 %, not the 1 % of "active").
    let fastest = front
        .iter()
        .max_by(|a, b| f(a, "mean").total_cmp(&f(b, "mean")))
        .unwrap();
    assert!(f(fastest, "min_steering_radius") < 0.55, "{fastest}");

    let q = json(&towsteer(&[
        "robust",
        "--layup",
        "0,-45,45",
        "--t0",
        "-13.84",
        "--t1",
        "62.83",
        "--samples",
        "8",
        "--min-radius",
        "0.2",
        "--json",
    ]));
    assert_eq!(q["min_radius"]["nominal_meets"], true);
    // Each sample's check, in the order of `sample_speeds`; the count is theirs.
    let meets: Vec<bool> = q["min_radius"]["sample_meets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_bool().unwrap())
        .collect();
    assert_eq!(meets.len(), q["sample_speeds"].as_array().unwrap().len());
    assert_eq!(
        meets.iter().filter(|&&m| m).count() as u64,
        q["min_radius"]["samples_meeting"].as_u64().unwrap()
    );
}

#[test]
fn a_bad_min_radius_is_rejected_with_its_value() {
    for bad in ["0", "-0.3", "nan", "inf"] {
        let o = towsteer(&["optimise", "--layup", "0,-45,45", "--min-radius", bad]);
        assert_eq!(o.status.code(), Some(1), "--min-radius {bad}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("min-radius") && err.contains("positive"),
            "{err}"
        );
    }
}

/// Issue 16, item 5: a constraint no design in the bounds meets is a clear error (exit 2, no
/// feasible design: issue 31), not a silent unconstrained answer, and a front writes nothing. A
/// radius of 1,000 km admits only
/// exactly straight fibres, which differential evolution does not land on; on [45/-45/0]s with
/// T0, T1 in [27, 30] degrees every design has a hump (0.0085 at 27/27, 0.021 at 30/32), so a
/// hump margin of 0.5 cannot be met.
#[test]
fn a_constraint_no_design_meets_is_reported_as_infeasible() {
    let o = towsteer(&[
        "optimise",
        "--min-radius",
        "1e6",
        "--pop",
        "8",
        "--gens",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no design within the bounds meets --min-radius 1000000 m")
            && err.contains("infeasible"),
        "{err}"
    );
    assert!(o.stdout.is_empty());

    let dir = scratch("pareto-infeasible");
    let o = towsteer(&[
        "pareto",
        "--min-radius",
        "1e6",
        "--pop",
        "6",
        "--gens",
        "2",
        "--samples",
        "4",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("meets --min-radius"), "{err}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "files written");

    let o = towsteer(&[
        "optimise",
        "--layup",
        "45,-45,0",
        "--bounds=27,30",
        "--min-hump-margin",
        "0.5",
        "--pop",
        "6",
        "--gens",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no design found within the bounds meets the minimum hump margin 0.5")
            && err.contains("the closest found has a hump margin of"),
        "{err}"
    );
    assert!(o.stdout.is_empty());
}

/// Issue 16, item 4: `pareto --min-hump-margin` binds every front member (constrained
/// domination), and the report names the bound. Seed 2 on C1: the unconstrained front has a
/// member (T0/T1 = -34.2/66.8) whose hump margin is 0.058, below the bound 0.1.
#[test]
fn pareto_honours_a_minimum_hump_margin() {
    let front = |name: &str, extra: &[&str]| {
        let dir = scratch(name);
        let args = [
            "pareto",
            "--layup",
            "0,-45,45",
            "--seed",
            "2",
            "--pop",
            "8",
            "--gens",
            "3",
            "--samples",
            "6",
            "--json",
            "--out",
        ];
        let p = json(&towsteer(
            &[&args[..], &[dir.to_str().unwrap()], extra].concat(),
        ));
        let margins: Vec<f64> = p["front"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| {
                m["hump_margin"]["damping_ratio"]
                    .as_f64()
                    .unwrap_or(f64::INFINITY)
            })
            .collect();
        (p, margins)
    };
    let (free, margins) = front("pareto-hump-free", &[]);
    assert!(free.get("min_hump_margin").is_none());
    assert!(margins.iter().any(|&h| h < 0.1), "{margins:?}");
    let (held, margins) = front("pareto-hump", &["--min-hump-margin", "0.1"]);
    assert_eq!(held["min_hump_margin"], 0.1);
    assert!(!margins.is_empty());
    assert!(margins.iter().all(|&h| h >= 0.1), "{margins:?}");
}
