//! `towsteer simulate`, the CLI's time response with the root loads (issue 33): in a steady
//! gust at 25 m/s (below C1's flutter speed, 31.149 m/s) the response settles on the static
//! aeroelastic equilibrium (rho V^2 C + E) q = -rho V w_g G of the core, whose root loads are
//! the force summation of its lift alone; the CSV holds every step; bad values are refused,
//! naming the flag.

use std::process::Command;

use serde_json::Value;
use towsteer_core::loads::RootLoads;
use towsteer_core::{Design, PlateModel, Settings};

fn simulate(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .arg("simulate")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn a_steady_gust_settles_on_the_static_equilibrium_and_its_root_loads() {
    let (v, w) = (25.0, 1.0);
    let out = simulate(&[
        "--layup",
        "0,-45,45",
        "--airspeed",
        "25",
        "--gust",
        "1",
        "--duration",
        "3",
        "--step",
        "2e-3",
        "--initial-tip-deflection",
        "0",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["steps"], 1500);
    let model = PlateModel::new(Settings::default()).unwrap();
    let design = Design::c1();
    let sys = model.system(&design).unwrap();
    let n = sys.dofs();
    let rho = model.settings().air_density;
    let g = model.gust_forcing();
    use faer::linalg::solvers::Solve;
    let k = faer::Mat::from_fn(n, n, |i, j| {
        rho * v * v * sys.aero_stiffness()[(i, j)] + sys.stiffness()[(i, j)]
    });
    let q = k
        .partial_piv_lu()
        .solve(&faer::Mat::from_fn(n, 1, |i, _| -rho * v * w * g[i]));
    let q: Vec<f64> = (0..n).map(|i| q[(i, 0)]).collect();
    let zero = vec![0.0; n];
    let steady = RootLoads::new(&model, &design)
        .unwrap()
        .of_motion(v, w, &q, &zero, &zero);
    let (hw, _) = model.tip_rows();
    let tip: f64 = hw.iter().zip(&q).map(|(a, b)| a * b).sum();
    let f = &r["final"];
    let num = |v: &Value| v.as_f64().unwrap();
    for (name, want) in [
        ("tip_deflection", tip),
        ("root_shear", steady.shear),
        ("root_bending_moment", steady.bending_moment),
        ("root_torque", steady.torque),
    ] {
        let got = num(&f[name]);
        assert!(
            (got - want).abs() < 1e-6 * want.abs(),
            "{name}: {got} vs {want}"
        );
    }
    // Up: the gust lifts the tip (w positive down) and the plate pulls its root up.
    assert!(tip < 0.0 && steady.shear > 0.0 && steady.bending_moment > 0.0);
}

#[test]
fn the_csv_holds_every_step_and_bad_values_are_refused() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("simulate");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("c1.csv");
    let out = simulate(&[
        "--airspeed",
        "20",
        "--duration",
        "0.01",
        "--step",
        "1e-3",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("(10 steps)"));
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "time_s,tip_deflection_m,tip_twist_rad,root_shear_n,root_bending_moment_nm,root_torque_nm"
    );
    assert_eq!(lines.len(), 12);
    let first: Vec<f64> = lines[1].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(first[0], 0.0);
    assert!((first[1] - 1e-3).abs() < 1e-12, "{first:?}");
    // Released from the tip-load shape at rest, the plate accelerates upward: its inertial
    // load pulls the root down.
    assert!(first[3] < 0.0, "{first:?}");
    for (args, needle) in [
        (
            &["--airspeed", "-1"][..],
            "--airspeed must be finite and >= 0 (m/s), got -1",
        ),
        (
            &["--airspeed", "20", "--step", "0"][..],
            "--step must be positive and finite (s), got 0",
        ),
        (
            &["--airspeed", "20", "--duration", "1e9", "--step", "1e-3"][..],
            "more than 1e7",
        ),
        (
            &["--airspeed", "20", "--initial-tip-deflection", "1"][..],
            "--initial-tip-deflection must lie in [-0.3048, 0.3048] m (the span), got 1",
        ),
    ] {
        let out = simulate(args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
