//! `towsteer reproduce`: the paper's results from one command (issue 6, items 1-3).

use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::OnceLock;

use serde_json::Value;

use crate::svg_check;

fn f(v: &Value, path: &[&str]) -> f64 {
    let mut x = v;
    for k in path {
        x = &x[*k];
    }
    x.as_f64().unwrap_or_else(|| panic!("{path:?} missing"))
}

/// `towsteer reproduce` as the README shows it, run once for this test binary (the README's
/// test compares what it prints, this one what it writes): its working directory and output.
pub fn paper_run() -> &'static (PathBuf, Output) {
    static RUN: OnceLock<(PathBuf, Output)> = OnceLock::new();
    RUN.get_or_init(|| {
        let cwd = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("paper-run");
        let _ = std::fs::remove_dir_all(&cwd);
        std::fs::create_dir_all(&cwd).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_towsteer"))
            .arg("reproduce")
            .current_dir(&cwd)
            .env_remove("TOWSTEER_PLUGIN_PATH")
            .output()
            .unwrap();
        (cwd, o)
    })
}

#[test]
fn reproduce_writes_the_report_and_meets_the_papers_numbers() {
    let (cwd, o) = paper_run();
    let dir = cwd.join("reproduce");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    // The summary printed is the file's.
    let summary = String::from_utf8_lossy(&o.stdout);
    let c1_baseline = format!(
        "C1: baseline flutter {:.2} m/s",
        f(&v["cases"][0], &["baseline", "flutter_speed"])
    );
    assert!(summary.contains(&c1_baseline), "{summary}");
    assert!(
        v["settings"]["terms"] == 12,
        "the settings of the run: {}",
        v["settings"]
    );
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    let (c1, c2) = (&cases[0], &cases[1]);
    // Baselines: docs/model.md section 8.
    assert!((f(c1, &["baseline", "flutter_speed"]) - 31.149).abs() < 0.02);
    assert!((f(c2, &["baseline", "flutter_speed"]) - 39.470).abs() < 0.02);
    // Item 1: at the paper's budget (20 x 20) at least the converged speeds of the paper's optima.
    assert_eq!(f(c1, &["optimum", "evaluations"]), 420.0);
    assert!(f(c1, &["optimum", "instability_speed"]) >= 40.543);
    assert!(f(c2, &["optimum", "instability_speed"]) >= 43.192);
    // ... and the larger budget does no worse.
    for c in cases {
        assert!(
            f(c, &["extended_optimum", "instability_speed"])
                >= f(c, &["optimum", "instability_speed"]) - 1e-9
        );
    }
    // Item 3: the C1 front holds a design with mean >= 37 m/s and J <= 0.012 (paper: 37.34,
    // 0.0084), at the paper's budget (15 x 15, N = 100).
    assert_eq!(f(c1, &["front", "samples"]), 100.0);
    assert_eq!(f(c1, &["front", "evaluations"]), 15.0 * 16.0);
    let front = c1["front"]["front"].as_array().unwrap();
    assert!(
        front
            .iter()
            .any(|m| f(m, &["mean"]) >= 37.0 && f(m, &["j"]) <= 0.012),
        "no robust C1 design on the front"
    );
    let pick = &c1["robust_pick"];
    assert!(f(pick, &["mean"]) >= 37.0 && f(pick, &["j"]) <= 0.012);
    // The pick holds on an independent sample set within sampling noise.
    assert!((f(c1, &["robust_pick_check", "mean"]) - f(pick, &["mean"])).abs() < 0.5);
    // Issue 16: the optima under a minimum steering radius meet it, cost speed as it tightens,
    // and where the C1 bound binds (its free optimum turns at 0.24 m) the optimum lies on it.
    for c in cases {
        let m = &c["manufacturable"];
        let free = f(c, &["extended_optimum", "instability_speed"]);
        let mut last = f64::INFINITY;
        for o in m["trade_off"].as_array().unwrap() {
            let bound = f(o, &["min_radius"]);
            let r = o["min_steering_radius"].as_f64().unwrap_or(f64::INFINITY);
            assert!(
                r >= bound,
                "{}: radius {r} below the bound {bound}",
                c["case"]
            );
            let v = f(o, &["instability_speed"]);
            // Within search noise: another search may land a hair above the free optimum.
            assert!(
                v <= free + 0.05 && v <= last + 0.05,
                "{}: {v} at R >= {bound}",
                c["case"]
            );
            last = v;
        }
        for p in m["robust"].as_array().unwrap() {
            let pick = &p["pick"];
            let d = towsteer_core::Design::new(
                c["optimum"]["layup"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect(),
                f(pick, &["t0"]),
                f(pick, &["t1"]),
            );
            let r = towsteer_core::structure::laminate::min_steering_radius_of(&d, 0.3048)
                .unwrap_or(f64::INFINITY);
            assert!(
                r >= f(p, &["min_radius"]),
                "robust pick below its bound: {p}"
            );
        }
    }
    let at_04 = c1["manufacturable"]["trade_off"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["min_radius"] == 0.4)
        .unwrap();
    assert_eq!(at_04["min_radius_active"], true, "{at_04}");
    assert!(f(at_04, &["min_steering_radius"]) < 0.4 * 1.01);
    // Issue 16, item 4: the optima under the damping requirement zeta >= 0.015 (MIL-A-8870C,
    // g = 0.03), at both budgets, beside the zero-damping ones. Each damped optimum keeps at
    // least the zero-damping optimum's speed at that requirement (C1: 40.75 against 29.66 at
    // the extended budget), and gives up speed at zero damping for it; its margins are there.
    for c in cases {
        let d = &c["damping_requirement"];
        assert_eq!(f(d, &["damping_ratio"]), 0.015);
        assert!(d["source"].as_str().unwrap().contains("MIL-A-8870C"));
        let budgets = d["budgets"].as_array().unwrap();
        assert_eq!(budgets.len(), 2);
        for (b, free) in budgets.iter().zip(["optimum", "extended_optimum"]) {
            let (zero, damped) = (&b["zero_damping"], &b["damped_speeds"]);
            assert_eq!(f(zero, &["t0"]), f(c, &[free, "t0"]));
            assert_eq!(
                f(zero, &["at_zero_damping"]),
                f(c, &[free, "instability_speed"])
            );
            assert_eq!(
                f(damped, &["at_required_damping"]),
                f(b, &["damped", "instability_speed"])
            );
            assert!(
                f(damped, &["at_required_damping"]) >= f(zero, &["at_required_damping"]) - 1e-9,
                "{}: {b}",
                c["case"]
            );
            assert!(f(damped, &["at_required_damping"]) <= f(damped, &["at_zero_damping"]) + 1e-9);
            assert!(f(zero, &["at_zero_damping"]) >= f(damped, &["at_zero_damping"]) - 0.05);
            assert_eq!(
                b["damped"]["speeds_at_damping"].as_array().unwrap().len(),
                3
            );
            assert!(b["damped"].get("hump_margin").is_some(), "{b}");
        }
    }
    let c1_extended = &c1["damping_requirement"]["budgets"][1];
    assert!(
        f(c1_extended, &["damped_speeds", "at_required_damping"])
            > f(c1_extended, &["zero_damping", "at_required_damping"]) + 5.0,
        "{c1_extended}"
    );
    // Issue 15: the unsteady column. The baselines under the finite-state unsteady model
    // (docs/model.md section 12: C1 36.784 m/s at 25.01 Hz, C2 48.705 at 23.93 Hz) and the
    // paper's C1 optimum, which loses speed there (36.050 against 40.543 quasi-steady).
    for (c, v, hz) in [(c1, 36.784, 25.01), (c2, 48.705, 23.93)] {
        let u = &c["unsteady"]["baseline"];
        assert!((f(u, &["flutter_speed"]) - v).abs() < 0.01, "{u}");
        assert!((f(u, &["flutter_frequency_hz"]) - hz).abs() < 0.01, "{u}");
        for key in ["paper_optimum", "optimum", "extended_optimum"] {
            assert!(f(&c["unsteady"][key], &["instability_speed"]) > 0.0);
        }
    }
    assert!((f(&c1["unsteady"]["paper_optimum"], &["instability_speed"]) - 36.050).abs() < 0.01);
    // Issue 34, item 4: what the chordwise-rigid model costs a designer, with N = 8 against
    // N = 2 (docs/model.md section 15): C1 straight 31.15 -> 29.85 m/s (divergence 75.6 ->
    // 49.4), the paper's C1 optimum 40.54 -> 37.99, C2 straight 39.47 -> 35.10, C2's paper
    // optimum 43.19 -> 36.81, [0]s unchanged to 0.2 %; C2's first-frequency error 5 to 24 %
    // over s/c = 1 to 16; the optimisation rerun on the flexible plate finds at least the
    // rigid optimum's speed there.
    let ch = &v["chordwise"];
    assert_eq!(ch["chord_terms"], 8);
    let row = |name: &str| {
        ch["designs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|d| d["name"] == name)
            .unwrap_or_else(|| panic!("no row {name}"))
            .clone()
    };
    let near = |v: f64, x: f64| (v / x - 1.0).abs() < 2e-3;
    for (name, rigid, flexible) in [
        ("C1 straight", 31.15, 29.85),
        ("C1 paper deterministic optimum", 40.54, 37.99),
        ("C2 straight", 39.47, 35.10),
        ("C2 paper deterministic optimum", 43.19, 36.81),
        ("[0]s", 4.792, 4.787),
    ] {
        let r = row(name);
        assert!(near(f(&r, &["rigid", "instability_speed"]), rigid), "{r}");
        assert!(
            near(f(&r, &["flexible", "instability_speed"]), flexible),
            "{r}"
        );
        assert_eq!(r["flexible"]["frequencies_hz"].as_array().unwrap().len(), 4);
    }
    assert!(near(
        f(&row("C1 straight"), &["flexible", "divergence_speed"]),
        49.4
    ));
    let errors: Vec<f64> = ch["slenderness"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| f(r, &["rigid_hz"]) / f(r, &["flexible_hz"]) - 1.0)
        .collect();
    for (e, issue) in errors.iter().zip([0.05, 0.10, 0.15, 0.21, 0.24]) {
        assert!((e - issue).abs() < 0.01, "{errors:?}");
    }
    for o in ch["optima"].as_array().unwrap() {
        let rigid_there = o["rigid_optimum_speeds"][1].as_f64().unwrap();
        let found = o["flexible_optimum_speeds"][1].as_f64().unwrap();
        assert!(found >= rigid_there - 0.05, "{o}");
        assert_eq!(f(o, &["flexible", "instability_speed"]), found, "{o}");
    }
    // The report and every figure are there, with the paper's numbers beside ours.
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for needle in [
        "## Baselines (Figure 5)",
        "## Deterministic optima (Table 2, Figure 6)",
        "## Perturbation study (Table 3, Figure 7)",
        "## Robust Pareto fronts (Figures 8 and 9)",
        "(37.98)",
        "(43.26)",
        "-13.84/62.83",
        "hypervolume",
        "## Under a minimum steering radius (fibre placement)",
        "## Under a damping requirement (flutter margins)",
        "| C1 | jDE 40 x 60 | zeta = 0.015 |",
        "| unsteady (m/s) |",
        "36.78 (25.0 Hz)",
        "## What the chordwise-rigid model costs a designer (chordwise bending)",
        "| C1 straight | 0.00/0.00 |",
        "| 4 | 6.2614 | 5.4317 | +15.3 % |",
    ] {
        assert!(report.contains(needle), "report.md lacks {needle}");
    }
    for fig in [
        "fig5_c1_baseline.svg",
        "fig5_c2_baseline.svg",
        "fig6_c1_optimum.svg",
        "fig6_c2_optimum.svg",
        "fig7_c1_perturbed.svg",
        "fig7_c2_perturbed.svg",
        "fig8_fronts.svg",
        "fig9_c1_robust.svg",
        "fig9_c2_robust.svg",
        "fig10_radius_trade_off.svg",
    ] {
        let svg = std::fs::read_to_string(dir.join(fig)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{fig}"
        );
        // Issue 12, item 4: tick labels, legends and text a reader can read.
        let problems = svg_check::problems(&svg);
        assert!(problems.is_empty(), "{fig}: {problems:#?}");
    }
}
