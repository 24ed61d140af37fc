//! Plugins in a robustness evaluation and on the command line: the example plugin crate
//! (`examples/plugin-rust/`, not part of the core) gives, for the same seed, the same samples
//! and the same mean effective instability speed as the built-in `lhs` and `mean-effective`, bit
//! for bit; `towsteer plugins` lists built-in and loaded strategies.

#[path = "../../plugin_api/tests/it/support.rs"]
mod support;

use std::process::{Command, Output};

use serde_json::Value;
use towsteer_core::{Design, PlateModel, Settings};
use towsteer_plugin_api::{Objective, Registry, Sampler, StabilitySample};

/// The robustness evaluation of docs/model.md section 7: `n` points of `sampler` in [0, 1)^2 mapped
/// to T0 and T1 +- 2 degrees around the design, each analysed, and `objective` over the results.
/// Returns the points and the objective values.
fn robustness(
    model: &PlateModel,
    design: &Design,
    sampler: &dyn Sampler,
    objective: &dyn Objective,
    n: usize,
    seed: u64,
) -> (Vec<f64>, Vec<f64>) {
    let amplitude = 2.0;
    let stability = |d: &Design| {
        let r = model.analyse(d).unwrap();
        StabilitySample::new(r.flutter.map(|f| f.speed), r.divergence_speed, r.v_max)
    };
    let mut points = vec![0.0; n * 2];
    sampler.sample(n, 2, seed, &mut points).unwrap();
    let samples: Vec<StabilitySample> = points
        .chunks(2)
        .map(|x| {
            let mut d = design.clone();
            d.t0 += amplitude * (2.0 * x[0] - 1.0);
            d.t1 += amplitude * (2.0 * x[1] - 1.0);
            stability(&d)
        })
        .collect();
    let mut values = vec![0.0; objective.values().len()];
    objective
        .evaluate(&stability(design), &samples, &mut values)
        .unwrap();
    (points, values)
}

#[test]
fn an_external_plugin_equals_the_builtins_bit_for_bit_in_a_robustness_evaluation() {
    let reg = Registry::with_builtins();
    let added = reg
        .load_library(support::rust_plugin("towsteer-example-plugin"))
        .unwrap();
    assert_eq!(added, ["example-lhs", "example-mean-effective"]);
    let model = PlateModel::new(Settings::default()).unwrap();
    // The paper's deterministic optimum of C1 (flutter 40.54 m/s), where robustness matters.
    let design = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    let (n, seed) = (6, 2024);
    let (p_builtin, v_builtin) = robustness(
        &model,
        &design,
        &*reg.sampler("lhs", &[]).unwrap(),
        &*reg.objective("mean-effective", &[]).unwrap(),
        n,
        seed,
    );
    let (p_plugin, v_plugin) = robustness(
        &model,
        &design,
        &*reg.sampler("example-lhs", &[]).unwrap(),
        &*reg.objective("example-mean-effective", &[]).unwrap(),
        n,
        seed,
    );
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&p_plugin), bits(&p_builtin));
    assert_eq!(bits(&v_plugin), bits(&v_builtin));
    // A real evaluation: a speed near the nominal 40.5 m/s, different from it.
    assert!((30.0..50.0).contains(&v_builtin[0]), "{v_builtin:?}");
    // Another seed gives other samples.
    let (p_other, _) = robustness(
        &model,
        &design,
        &*reg.sampler("example-lhs", &[]).unwrap(),
        &*reg.objective("example-mean-effective", &[]).unwrap(),
        n,
        seed + 1,
    );
    assert_ne!(p_other, p_plugin);
}

fn towsteer(args: &[&str], plugin_path: Option<&str>) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_towsteer"));
    cmd.args(args).env_remove("TOWSTEER_PLUGIN_PATH");
    if let Some(p) = plugin_path {
        cmd.env("TOWSTEER_PLUGIN_PATH", p);
    }
    cmd.output().expect("the binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn towsteer_plugins_lists_builtin_and_loaded_strategies() {
    let o = towsteer(&["plugins"], None);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    for name in [
        "monte-carlo",
        "lhs",
        "sobol",
        "instability-speed",
        "mean-effective",
        "variation",
        "reliability",
        "mean-and-variation",
    ] {
        assert!(out.contains(name), "{name} missing from\n{out}");
    }
    assert!(out.contains("required_speed=... (required)"), "{out}");

    let dir = support::scratch("cli-plugins");
    let lib = dir.join("libexample.so");
    std::fs::copy(support::rust_plugin("towsteer-example-plugin"), &lib).unwrap();
    let o = towsteer(
        &["plugins", "--json", "--plugin-dir", dir.to_str().unwrap()],
        None,
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: Value = serde_json::from_str(text(&o.stdout).trim()).unwrap();
    let all = v.as_array().unwrap();
    assert_eq!(all.len(), 10);
    let lhs = all.iter().find(|s| s["name"] == "lhs").unwrap();
    assert_eq!(lhs["kind"], "sampler");
    assert_eq!(lhs["origin"], "built-in");
    assert_eq!(lhs["parameters"][0]["name"], "jitter");
    assert_eq!(lhs["parameters"][0]["default"], "true");
    let ex = all
        .iter()
        .find(|s| s["name"] == "example-mean-effective")
        .unwrap();
    assert_eq!(ex["kind"], "objective");
    assert_eq!(
        ex["origin"].as_str().unwrap(),
        lib.canonicalize().unwrap().to_str().unwrap()
    );
    let reliability = all.iter().find(|s| s["name"] == "reliability").unwrap();
    assert!(reliability["parameters"][0]["default"].is_null());

    // The same through TOWSTEER_PLUGIN_PATH.
    let path = format!("{}:", dir.display());
    let o = towsteer(&["plugins"], Some(&path));
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("example-lhs"));
}

#[test]
fn towsteer_plugins_reports_bad_plugin_locations() {
    let o = towsteer(&["plugins", "--plugin-dir", "/nonexistent/plugins"], None);
    assert_eq!(o.status.code(), Some(2));
    let e = text(&o.stderr);
    assert!(
        e.contains("/nonexistent/plugins") && e.contains("cannot read plugin directory"),
        "{e}"
    );
    let o = towsteer(&["plugins"], Some("relative/dir"));
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("must be absolute directories, got 'relative/dir'"));
}
