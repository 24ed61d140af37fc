//! Plugins in a robustness evaluation and on the command line: the example plugin crate
//! (`examples/plugin-rust/`, not part of the core) gives, for the same seed, the same samples
//! and the same mean effective instability speed as the built-in `lhs` and `mean-effective`, bit
//! for bit; `towsteer plugins` lists built-in and loaded strategies. Plugins run out of process
//! (`towsteer plugin-host LIBRARY`) unless `--in-process-plugins`: the same optimum either way,
//! and a plugin that segfaults or loops fails the command with a message naming it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::plugin_libs;
use serde_json::Value;
use towsteer_core::{Design, PlateModel, Settings};
use towsteer_plugin_api::{Isolation, Objective, PluginHost, Registry, Sampler, StabilitySample};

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
    // Out of process, in the CLI's own child: `towsteer plugin-host LIBRARY`.
    let host = PluginHost::new(env!("CARGO_BIN_EXE_towsteer")).arg("plugin-host");
    let reg = Registry::with_builtins().with_isolation(Isolation::OutOfProcess(host));
    let added = reg
        .load_library(plugin_libs::rust_plugin("towsteer-example-plugin"))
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

    let dir = plugin_libs::scratch("cli-plugins");
    let lib = dir.join("libtowsteer_plugin_example.so");
    std::fs::copy(plugin_libs::rust_plugin("towsteer-example-plugin"), &lib).unwrap();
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
    assert_eq!(o.status.code(), Some(1));
    let e = text(&o.stderr);
    assert!(
        e.contains("/nonexistent/plugins") && e.contains("cannot read plugin directory"),
        "{e}"
    );
    let o = towsteer(&["plugins"], Some("relative/dir"));
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("must be absolute directories, got 'relative/dir'"));
}

/// A copy of a plugin library in a directory of its own, so that its path names this test's
/// plugin host processes alone.
fn private_copy(package: &str, test: &str) -> PathBuf {
    let dir = plugin_libs::scratch(test);
    let lib = dir.join(format!("libtowsteer_plugin_{test}.so"));
    std::fs::copy(plugin_libs::rust_plugin(package), &lib).unwrap();
    lib.canonicalize().unwrap()
}

/// The processes whose command line mentions `lib` (plugin hosts of it that are still running).
fn processes_of(lib: &Path) -> Vec<String> {
    let needle = lib.to_string_lossy().into_owned();
    let mut found = Vec::new();
    for entry in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let cmdline = entry.path().join("cmdline");
        if let Ok(bytes) = std::fs::read(&cmdline) {
            let text = String::from_utf8_lossy(&bytes).replace('\0', " ");
            if text.contains(&needle) {
                found.push(format!("{}: {text}", entry.file_name().to_string_lossy()));
            }
        }
    }
    found
}

#[test]
fn the_optimum_with_a_plugin_is_the_same_in_and_out_of_process() {
    let lib = plugin_libs::rust_plugin("towsteer-example-plugin");
    let lib = lib.to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "optimise",
            "--objective",
            "example-mean-effective",
            "--sampler",
            "example-lhs",
            "--samples",
            "4",
            "--pop",
            "6",
            "--gens",
            "2",
            "--json",
            "--plugin",
            lib,
        ];
        args.extend_from_slice(extra);
        let o = towsteer(&args, None);
        assert!(o.status.success(), "{}", text(&o.stderr));
        text(&o.stdout)
    };
    let out_of_process = run(&[]);
    let in_process = run(&["--in-process-plugins"]);
    assert_eq!(out_of_process, in_process);
    let v: Value = serde_json::from_str(out_of_process.trim()).unwrap();
    assert!(v.is_object(), "{v}");
}

/// Issue 18: in process, a plugin that segfaults took towsteer down (exit 139) and one that
/// loops hung it.
#[test]
fn a_plugin_that_segfaults_or_loops_fails_the_command_with_its_name() {
    let lib = private_copy("towsteer-misbehaving-plugin", "crashing");
    let path = lib.to_str().unwrap();
    let o = towsteer(
        &[
            "robust",
            "--plugin",
            path,
            "--sampler",
            "segfault-sampler",
            "--samples",
            "4",
        ],
        None,
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert_eq!(
        text(&o.stderr).trim(),
        format!(
            "error: plugin 'segfault-sampler' in {path} died (signal 11, SIGSEGV) while sampling"
        )
    );
    assert_eq!(processes_of(&lib), Vec::<String>::new());

    let lib = private_copy("towsteer-misbehaving-plugin", "looping");
    let path = lib.to_str().unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_towsteer"));
    cmd.args([
        "optimise",
        "--plugin",
        path,
        "--objective",
        "looping-objective",
        "--pop",
        "4",
        "--gens",
        "1",
    ])
    .env_remove("TOWSTEER_PLUGIN_PATH")
    .env("TOWSTEER_PLUGIN_TIMEOUT", "1.5");
    let o = cmd.output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let e = text(&o.stderr);
    assert!(
        e.contains(&format!(
            "error: plugin 'looping-objective' in {path} did not answer within 1.5 s while evaluating; its process was killed"
        )),
        "{e}"
    );
    assert_eq!(processes_of(&lib), Vec::<String>::new());

    // A bad timeout is named.
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_towsteer"));
    cmd.args(["plugins", "--plugin", path])
        .env("TOWSTEER_PLUGIN_TIMEOUT", "soon");
    let o = cmd.output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr)
            .contains("TOWSTEER_PLUGIN_TIMEOUT: expected a number of seconds > 0, got 'soon'"),
        "{}",
        text(&o.stderr)
    );
}
