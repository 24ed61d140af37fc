//! The four kinds of FMU of `towsteer export-fmu --fmi 2|3 --kind cs|me|both` checked by FMPy
//! (issue 33): validation and simulation of each; the Model Exchange FMU integrated by FMPy's
//! CVode and by an explicit Dormand-Prince 5(4) against the Co-Simulation FMU's exact step; the
//! FMI 3.0 arrays against the core; FMI 3.0 illegal calls; the `.fmu` extension (issue 31).
//!
//! The Model Exchange runs use few Ritz terms (M = 3 to 6): at the default M = 12 the top of the
//! Ritz spectrum (lightly damped modes up to about 30 kHz, which the Co-Simulation FMU's exact
//! step handles at no cost) holds a variable-step integrator to steps of a fraction of a
//! microsecond at tight tolerances (README, "Which FMU for which host").

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use serde_json::Value;
use towsteer_core::{Design, PlateModel, Settings};

use crate::fmu::{build_library, export_fmu, num, python, run_python, unzip, workspace};

fn dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fmu-kinds");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `towsteer export-fmu NAME.fmu --layup 0,-45,45 ARGS...`, which must succeed.
fn export(name: &str, args: &[&str]) -> PathBuf {
    build_library();
    let path = dir().join(name);
    let mut all = vec!["--layup", "0,-45,45"];
    all.extend_from_slice(args);
    let out = export_fmu(&path, &all);
    assert!(
        out.status.success(),
        "export-fmu {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    path
}

/// The four FMUs 2.0/3.0 x CS/ME at M = 6, exported once per test run.
fn four() -> &'static [(String, PathBuf); 4] {
    static FOUR: OnceLock<[(String, PathBuf); 4]> = OnceLock::new();
    FOUR.get_or_init(|| {
        [("2", "cs"), ("2", "me"), ("3", "cs"), ("3", "me")].map(|(v, k)| {
            let kind = if k == "cs" {
                "CoSimulation"
            } else {
                "ModelExchange"
            };
            let path = export(
                &format!("c1-fmi{v}-{k}.fmu"),
                &["--fmi", v, "--kind", k, "--terms", "6"],
            );
            (kind.to_string(), path)
        })
    })
}

fn checks(py: &Path, command: &str, args: &[PathBuf]) -> Value {
    let script = workspace().join("tests/fmu/fmpy_checks.py");
    let mut all: Vec<&Path> = vec![&script, Path::new(command)];
    all.extend(args.iter().map(PathBuf::as_path));
    run_python(py, &all)
}

#[test]
fn every_kind_is_declared_as_exported() {
    let [cs2, me2, cs3, me3] = four();
    let xml = |p: &Path| String::from_utf8(unzip(p, "modelDescription.xml")).unwrap();
    for (path, version, element, other) in [
        (&cs2.1, "2.0", "<CoSimulation", "<ModelExchange"),
        (&me2.1, "2.0", "<ModelExchange", "<CoSimulation"),
        (&cs3.1, "3.0", "<CoSimulation", "<ModelExchange"),
        (&me3.1, "3.0", "<ModelExchange", "<CoSimulation"),
    ] {
        let x = xml(path);
        assert!(
            x.contains(&format!("fmiVersion=\"{version}\"")),
            "{}",
            path.display()
        );
        assert!(
            x.contains(element) && !x.contains(other),
            "{}",
            path.display()
        );
        // The root loads are outputs of every kind; the air density's range is the model's.
        for name in ["root_shear", "root_bending_moment", "root_torque"] {
            assert!(x.contains(&format!("name=\"{name}\"")), "{name}");
        }
        assert!(x.contains("min=\"1e-3\""), "air_density's lower bound");
    }
    // The interfaces are in the resources (and so in the GUID), except for FMI 2.0
    // Co-Simulation, the default, whose resources and GUID are those of before.
    let json = |p: &Path| String::from_utf8(unzip(p, "resources/model.json")).unwrap();
    assert!(!json(&cs2.1).contains("interfaces"));
    assert!(json(&me3.1).contains("\"fmi_version\": \"3.0\""));
    // FMI 3.0 binaries under the platform tuple, FMI 2.0 under linux64; the same library.
    assert_eq!(
        unzip(&cs3.1, "binaries/x86_64-linux/towsteer.so"),
        unzip(&cs2.1, "binaries/linux64/towsteer.so")
    );
    // Model Exchange: the states and derivatives with nominal values, and the directional
    // derivatives provided.
    let x = xml(&me2.1);
    assert!(x.contains("providesDirectionalDerivative=\"true\""));
    assert!(x.contains("name=\"q[1]\"") && x.contains("name=\"der(q_dot[12])\""));
    assert!(x.contains("nominal=\"1e-3\""));
    let x = xml(&me3.1);
    assert!(x.contains("providesDirectionalDerivatives=\"true\""));
    assert!(x.contains("<ContinuousStateDerivative valueReference=\"35\""));
    let x = xml(&cs3.1);
    assert!(x.contains("name=\"state_matrix\""), "{x}");
    assert!(x.contains("<Dimension start=\"24\"/>\n      <Dimension start=\"24\"/>"));
}

#[test]
fn fmpy_validates_and_simulates_the_four_kinds() {
    let Some(py) = python() else { return };
    let four = four();
    let args: Vec<PathBuf> = std::iter::once(four[0].1.clone())
        .chain(
            four.iter()
                .map(|(k, p)| PathBuf::from(format!("{k}:{}", p.display()))),
        )
        .collect();
    let r = checks(&py, "kinds", &args);
    println!("{r}");
    for (kind, path) in four {
        let run = &r[format!("{kind}:{}", path.display())];
        assert_eq!(
            run["problems"],
            Value::Array(vec![]),
            "{}: {run}",
            path.display()
        );
        assert_eq!(run["samples"], 101, "{run}");
    }
    let at = |k: usize, what: &str, name: &str| {
        num(&r[format!("{}:{}", four[k].0, four[k].1.display())][what][name])
    };
    for (name, tol) in [
        ("tip_deflection", 1e-6),
        ("root_shear", 1e-4),
        ("root_bending_moment", 1e-5),
        ("root_torque", 1e-4),
    ] {
        // FMI 2.0 and 3.0 Co-Simulation: the same binary, steps and values, bit for bit.
        assert_eq!(at(0, "final", name), at(2, "final", name), "{name}");
        // Model Exchange by CVode at 1e-8 on the Co-Simulation FMU's exact step, relative to
        // the largest magnitude over the run (the root loads carry the accelerations of the
        // top of the Ritz spectrum, which CVode resolves less closely than the deflection).
        for me in [1, 3] {
            let (a, b) = (at(me, "final", name), at(0, "final", name));
            let peak = at(0, "peak", name);
            assert!(
                (a - b).abs() < tol * peak,
                "{name}: {a} vs {b} (peak {peak})"
            );
        }
    }
}

/// FMUs with chordwise bending (`--chord-terms 4`, docs/model.md section 15): the FMI 2.0
/// Model Exchange unit declares the N M = 24 coordinates' 48 states and FMI 3.0 its arrays of
/// 24; FMPy validates and simulates the 2.0 Co-Simulation and Model Exchange units, and CVode's
/// Model Exchange run equals the exact step.
#[test]
fn fmus_with_chordwise_bending_validate_and_agree() {
    let cs = export("c1-n4-cs.fmu", &["--terms", "6", "--chord-terms", "4"]);
    let me = export(
        "c1-n4-me.fmu",
        &["--kind", "me", "--terms", "6", "--chord-terms", "4"],
    );
    let xml = String::from_utf8(unzip(&me, "modelDescription.xml")).unwrap();
    assert!(
        xml.contains("(M = 6, N = 4)"),
        "description names the discretisation"
    );
    assert_eq!(
        xml.matches("derivative=").count(),
        48,
        "2 N M continuous states"
    );
    let me3 = export(
        "c1-n4-me3.fmu",
        &[
            "--fmi",
            "3",
            "--kind",
            "me",
            "--terms",
            "6",
            "--chord-terms",
            "4",
        ],
    );
    let xml = String::from_utf8(unzip(&me3, "modelDescription.xml")).unwrap();
    assert_eq!(xml.matches("derivative=").count(), 2, "der(q), der(q_dot)");
    assert!(
        xml.matches("<Dimension start=\"24\"/>").count() >= 4,
        "arrays of N M"
    );
    let Some(py) = python() else { return };
    let args = [
        cs.clone(),
        PathBuf::from(format!("CoSimulation:{}", cs.display())),
        PathBuf::from(format!("ModelExchange:{}", me.display())),
    ];
    let r = checks(&py, "kinds", &args);
    let run = |k: &str, p: &Path| r[format!("{k}:{}", p.display())].clone();
    let (a, b) = (run("CoSimulation", &cs), run("ModelExchange", &me));
    for x in [&a, &b] {
        assert_eq!(x["problems"], Value::Array(vec![]), "{x}");
        assert_eq!(x["samples"], 101, "{x}");
    }
    let (u, v) = (
        num(&a["final"]["tip_deflection"]),
        num(&b["final"]["tip_deflection"]),
    );
    let peak = num(&a["peak"]["tip_deflection"]);
    assert!((u - v).abs() < 1e-6 * peak, "{u} vs {v} (peak {peak})");
}

/// Issue 33's check of Model Exchange: the tip response (and the root loads) of the ME FMU
/// integrated by FMPy's CVode and by an explicit Dormand-Prince 5(4), both at relative tolerance
/// 1e-10, equal the Co-Simulation FMU's exact zero-order-hold step to 1e-6 relative (of the
/// largest magnitude over 0.1 s in a gust), for FMI 2.0 and 3.0; one FMU with both interfaces
/// each (M = 3).
#[test]
fn model_exchange_integrated_by_cvode_and_dormand_prince_equals_the_exact_step() {
    let both2 = export(
        "both2.fmu",
        &["--fmi", "2", "--kind", "both", "--terms", "3"],
    );
    let both3 = export(
        "both3.fmu",
        &["--fmi", "3", "--kind", "both", "--terms", "3"],
    );
    let Some(py) = python() else { return };
    for fmu in [both2, both3] {
        let r = checks(&py, "me_vs_cs", &[fmu.clone(), fmu.clone()]);
        println!("{}: {r}", fmu.display());
        assert!(num(&r["dp5_steps"]) > 100.0, "{r}");
        for name in [
            "tip_deflection",
            "tip_twist",
            "root_shear",
            "root_bending_moment",
            "root_torque",
        ] {
            for solver in ["cvode", "dormand_prince"] {
                let e = num(&r[name][solver]);
                assert!(
                    e < 1e-6,
                    "{}: {name} by {solver} differs by {e:e}",
                    fmu.display()
                );
            }
        }
    }
}

/// FMPy reads the FMI 3.0 arrays with their declared dimensions, and they are the core's: S(V)
/// of paper Eq. 20 at the current airspeed, the gust's input column, the natural frequencies
/// (docs/model.md section 8 for C1); illegal calls return fmi3Error and log why.
#[test]
fn fmi3_arrays_are_the_cores_and_illegal_calls_are_errors() {
    let fmu = export("c1-fmi3-cs-m12.fmu", &["--fmi", "3"]);
    let Some(py) = python() else { return };
    let r = checks(&py, "fmi3", &[fmu]);
    let shapes = &r["shapes"];
    let dims = |name: &str| -> Vec<u64> {
        shapes[name]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect()
    };
    assert_eq!(dims("state_matrix"), [48, 48]);
    assert_eq!(dims("input_matrix"), [48, 1]);
    assert_eq!(dims("natural_frequencies_hz"), [24]);
    assert_eq!(dims("mode_shapes"), [24, 33]);
    assert_eq!(dims("grid_x"), [33]);
    let model = PlateModel::new(Settings::default()).unwrap();
    let s = model.system(&Design::c1()).unwrap().state_matrix(30.0);
    let rows = r["arrays"]["state_matrix"].as_array().unwrap();
    let scale = (0..48 * 48).fold(0.0, |m: f64, k| m.max(s[(k / 48, k % 48)].abs()));
    for (i, row) in rows.iter().enumerate() {
        for (j, v) in row.as_array().unwrap().iter().enumerate() {
            assert!((num(v) - s[(i, j)]).abs() <= 1e-12 * scale, "S[{i}][{j}]");
        }
    }
    let f = r["arrays"]["natural_frequencies_hz"].as_array().unwrap();
    for (got, want) in f.iter().zip([9.997, 52.454, 63.309, 163.52]) {
        assert!((num(got) - want).abs() < 5e-3 * want, "{got} vs {want}");
    }
    let cases = &r["cases"];
    for (name, needle) in [
        (
            "doStep_before_initialisation",
            "fmi3DoStep is not allowed in the state instantiated",
        ),
        (
            "wrong_nValues",
            "nValues is 3 but the 1 variables have 2304 values",
        ),
        ("enterEventMode", "no event mode"),
    ] {
        let c = &cases[name];
        assert_eq!(c["status"], 3, "{name}: {c}");
        let logged = c["messages"].as_array().unwrap();
        assert!(
            logged.iter().any(|m| m["status"] == 3
                && m["category"] == "logStatusError"
                && m["message"].as_str().unwrap().contains(needle)),
            "{name}: no logged error containing {needle:?}: {c}"
        );
    }
    assert_eq!(cases["reset"]["status"], 0);
}

/// Issue 31: `export-fmu out` writes out.fmu; another extension is refused, naming it; an
/// unsteady Model Exchange FMU is refused with the reason (its state is not q, q').
#[test]
fn export_fmu_adds_or_requires_the_fmu_extension() {
    build_library();
    let d = dir();
    let _ = std::fs::remove_file(d.join("plain.fmu"));
    let out = export_fmu(&d.join("plain"), &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(d.join("plain.fmu").is_file());
    assert!(!d.join("plain").exists());
    assert!(String::from_utf8_lossy(&out.stdout).contains("plain.fmu"));
    let out = export_fmu(&d.join("wrong.zip"), &[]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("must end in .fmu, not .zip"), "{err}");
    assert!(!d.join("wrong.zip").exists());
    let out = export_fmu(&d.join("u.fmu"), &["--aero", "unsteady", "--kind", "me"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("Model Exchange is not provided for the unsteady model"),
        "{err}"
    );
}
