//! The FMI 2.0 co-simulation FMU of `towsteer export-fmu`, checked by FMPy (validation,
//! `simulate_fmu`, the low-level `FMU2Slave` API) and `nm -D`.
//!
//! FMPy is provisioned on first use into a virtual environment `target/fmpy-venv`
//! (`python3 -m venv` + `pip install fmpy==0.3.32`). Without it the FMPy tests are skipped with
//! a note, except when `CI` is set: then they fail.
//!
//! References: the C1 flutter speed 31.149 m/s (docs/model.md section 8); the growth rate at 35 m/s
//! is the largest real part of the eigenvalues of the physical state matrix S(V) (paper Eq. 20)
//! computed here with faer, independently of the balanced modal form the FMU steps.

use std::collections::BTreeSet;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use serde_json::Value;
use towsteer_core::{Design, PlateModel, Settings};

const FMPY: &str = "fmpy==0.3.32";

fn target_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("CARGO_TARGET_TMPDIR is target/tmp")
        .to_path_buf()
}

pub(crate) fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn has_fmpy(python: &Path) -> bool {
    Command::new(python)
        .args(["-c", "import fmpy, numpy"])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The venv's python with FMPy, creating the venv and installing FMPy if needed; the reason
/// when that is impossible.
fn provision() -> Result<PathBuf, String> {
    let venv = target_dir().join("fmpy-venv");
    let python = venv.join("bin").join("python");
    if has_fmpy(&python) {
        return Ok(python);
    }
    let run = |cmd: &mut Command, what: &str| -> Result<(), String> {
        let out = cmd
            .output()
            .map_err(|e| format!("{what}: cannot run: {e}"))?;
        if out.status.success() {
            Ok(())
        } else {
            Err(format!(
                "{what} failed ({}):\n{}{}",
                out.status,
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            ))
        }
    };
    if !python.exists() {
        run(
            Command::new("python3").arg("-m").arg("venv").arg(&venv),
            "python3 -m venv target/fmpy-venv",
        )?;
    }
    eprintln!("installing {FMPY} into {}", venv.display());
    run(
        Command::new(&python).args(["-m", "pip", "install", "--quiet", FMPY]),
        "pip install fmpy",
    )?;
    if has_fmpy(&python) {
        Ok(python)
    } else {
        Err(format!("{FMPY} installed but `import fmpy` fails"))
    }
}

/// Says on the terminal, past the test harness's capture of a passing test's output, that a
/// check did not run, why, and how to enable it.
fn loud_skip(check: &str, why: &str, enable: &str) {
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr(),
        "\n*** SKIPPED: {check}: {why}. To run it: {enable}. ***\n"
    );
}

/// The python with FMPy, or None (skip) outside CI.
pub(crate) fn python() -> Option<PathBuf> {
    static PYTHON: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    match PYTHON.get_or_init(provision) {
        Ok(p) => Some(p.clone()),
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("FMPy is required when CI is set, and could not be provisioned: {e}")
        }
        Err(e) => {
            loud_skip(
                "the FMPy checks of the FMU",
                e,
                "install Python 3 with venv and pip and allow access to PyPI (set CI=1 to make this an error)",
            );
            None
        }
    }
}

/// Builds libtowsteer.so (crate towsteer-capi, which the tool does not depend on) into the
/// directory of the `towsteer` binary of this build, with the same profile, once per test run:
/// `export-fmu` then finds it next to the executable, as after the README's
/// `cargo build --release -p towsteer-capi`. Cargo does nothing when it is up to date.
pub(crate) fn build_library() {
    static BUILT: OnceLock<()> = OnceLock::new();
    BUILT.get_or_init(|| {
        let exe = PathBuf::from(env!("CARGO_BIN_EXE_towsteer"));
        let dir = exe.parent().unwrap();
        // `cargo test` builds the tool with the test profile into target/debug/, `cargo test
        // --release` with the release profile into target/release/.
        let profile = match dir.file_name().and_then(|n| n.to_str()) {
            Some("release") => "release",
            _ => "test",
        };
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let out = Command::new(cargo)
            .args([
                "build",
                "-p",
                "towsteer-capi",
                "--lib",
                "--profile",
                profile,
            ])
            .arg("--target-dir")
            .arg(target_dir())
            .current_dir(workspace())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "cargo build -p towsteer-capi failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            dir.join("libtowsteer.so").is_file(),
            "cargo build -p towsteer-capi --profile {profile} did not write {}/libtowsteer.so",
            dir.display()
        );
    });
}

/// Runs `towsteer export-fmu PATH ARGS...` (the binary of this build).
pub(crate) fn export_fmu(path: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .arg("export-fmu")
        .arg(path)
        .args(args)
        .output()
        .unwrap()
}

/// The C1 FMU, exported once per test run by the `towsteer` binary of this build, which finds
/// the libtowsteer.so next to it ([`build_library`]).
fn c1_fmu() -> PathBuf {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        build_library();
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fmu");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("c1.fmu");
        let out = export_fmu(&path, &["--layup", "0,-45,45"]);
        assert!(
            out.status.success(),
            "export-fmu failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        path
    })
    .clone()
}

/// Runs a Python script with the FMPy python and returns the JSON after its "RESULT " line.
pub(crate) fn run_python(python: &Path, args: &[&Path]) -> Value {
    let out = Command::new(python).args(args).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{args:?} failed ({}):\n{stdout}\n{stderr}",
        out.status
    );
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix("RESULT "))
        .unwrap_or_else(|| panic!("no RESULT line in:\n{stdout}\n{stderr}"));
    serde_json::from_str(line).unwrap()
}

fn checks(python: &Path, command: &str) -> Value {
    let script = workspace().join("tests/fmu/fmpy_checks.py");
    run_python(python, &[&script, Path::new(command), &c1_fmu()])
}

pub(crate) fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

pub(crate) fn unzip(fmu: &Path, name: &str) -> Vec<u8> {
    let mut archive = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut entry = archive.by_name(name).unwrap();
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes).unwrap();
    bytes
}

#[test]
fn the_archive_holds_the_fmi_files_deflated() {
    let fmu = c1_fmu();
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let names: BTreeSet<String> = archive.file_names().map(String::from).collect();
    for name in [
        "modelDescription.xml",
        "binaries/linux64/towsteer.so",
        "resources/model.json",
        "documentation/index.html",
    ] {
        assert!(names.contains(name), "{name} missing from {names:?}");
        let entry = archive.by_name(name).unwrap();
        assert_eq!(
            entry.compression(),
            zip::CompressionMethod::Deflated,
            "{name}"
        );
    }
    let xml = String::from_utf8(unzip(&fmu, "modelDescription.xml")).unwrap();
    for needle in [
        "fmiVersion=\"2.0\"",
        "modelIdentifier=\"towsteer\"",
        "canHandleVariableCommunicationStepSize=\"true\"",
        "<DefaultExperiment",
        "<Unit name=\"m/s\">",
        "name=\"ply3_deg\"",
    ] {
        assert!(
            xml.contains(needle),
            "{needle} missing from the model description"
        );
    }
    // The GUID of the description is the one the binary expects from the resources.
    let json = String::from_utf8(unzip(&fmu, "resources/model.json")).unwrap();
    let guid = towsteer_fmi::guid(&json);
    assert!(xml.contains(&format!("guid=\"{guid}\"")), "{guid}");
}

/// The binary exports exactly the 44 FMI 2.0 functions (common, Co-Simulation and Model
/// Exchange) and the 75 FMI 3.0 functions of `fmi3Functions.h`, for every kind of FMU, and the
/// C API.
#[test]
fn nm_lists_the_fmi_functions() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fmu-nm");
    std::fs::create_dir_all(&dir).unwrap();
    let so = dir.join("towsteer.so");
    std::fs::write(&so, unzip(&c1_fmu(), "binaries/linux64/towsteer.so")).unwrap();
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&so)
        .output()
        .expect("nm (binutils) runs");
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let exported = |prefix: &str| -> BTreeSet<String> {
        text.lines()
            .filter_map(|l| match l.split_whitespace().collect::<Vec<_>>()[..] {
                [_, "T", name] if name.starts_with(prefix) => Some(name.to_string()),
                _ => None,
            })
            .collect()
    };
    let fmi2: BTreeSet<String> = towsteer_fmi::FMI2_EXPORTS
        .iter()
        .map(|s| s.to_string())
        .collect();
    let fmi3: BTreeSet<String> = towsteer_fmi::FMI3_EXPORTS
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!((fmi2.len(), fmi3.len()), (44, 75));
    assert_eq!(exported("fmi2"), fmi2);
    assert_eq!(exported("fmi3"), fmi3);
    // The ts_* C API is in the same library.
    assert!(text.contains(" T ts_model_step"));
}

#[test]
fn export_fmu_errors_name_the_problem() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fmu-errors");
    let run = |args: &[&str]| export_fmu(&dir.join("x.fmu"), args);
    let o = run(&["--library", "/nonexistent/libtowsteer.so"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("/nonexistent/libtowsteer.so"), "{err}");
    let o = run(&["--library", env!("CARGO_BIN_EXE_towsteer")]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a towsteer shared library"));
    let o = run(&["--layup", "0,x"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("'x' is not a ply angle"));
    let o = run(&["--terms", "0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("terms"));
}

/// The library lookup of src/fmu.rs: without --library, the libtowsteer.so next to the
/// executable, else ../lib/; when there is none, the error names where it looked and how to
/// build it. Checked with a copy of the executable in a directory of its own.
#[test]
fn export_fmu_finds_the_library_next_to_the_executable_or_says_how_to_build_it() {
    build_library();
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fmu-lookup");
    let _ = std::fs::remove_dir_all(&root);
    let bin = root.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let exe = bin.join("towsteer");
    // A hard link, not a copy: another test thread that spawns a process while the copy is
    // open for writing would make executing it fail with ETXTBSY.
    std::fs::hard_link(env!("CARGO_BIN_EXE_towsteer"), &exe).unwrap();
    let export = || {
        Command::new(&exe)
            .arg("export-fmu")
            .arg(root.join("x.fmu"))
            .output()
            .unwrap()
    };
    let o = export();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    for needle in [
        "cannot find libtowsteer.so".to_string(),
        bin.join("libtowsteer.so").display().to_string(),
        bin.join("../lib/libtowsteer.so").display().to_string(),
        "cargo build --release -p towsteer-capi".to_string(),
        "--library PATH".to_string(),
    ] {
        assert!(err.contains(&needle), "{needle:?} not in: {err}");
    }
    let built = Path::new(env!("CARGO_BIN_EXE_towsteer"))
        .parent()
        .unwrap()
        .join("libtowsteer.so");
    // An installed layout: bin/towsteer and lib/libtowsteer.so.
    std::fs::create_dir_all(root.join("lib")).unwrap();
    std::fs::copy(&built, root.join("lib/libtowsteer.so")).unwrap();
    let o = export();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("lib/libtowsteer.so"));
    // Next to the executable comes first.
    std::fs::copy(&built, bin.join("libtowsteer.so")).unwrap();
    let o = export();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(&format!("from {}", bin.join("libtowsteer.so").display())),
        "{out}"
    );
}

/// Issue 18: `--library /dev/zero` read until memory ran out; export-fmu wrote in place (a kill
/// mid-write destroyed the previous FMU) and would replace a FIFO with a regular file.
#[test]
fn export_fmu_reads_a_bounded_library_and_writes_atomically() {
    build_library();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fmu-atomic");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let o = export_fmu(&dir.join("x.fmu"), &["--library", "/dev/zero"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("/dev/zero") && err.contains("not a regular file"),
        "{err}"
    );
    // A FIFO target is refused and left a FIFO.
    let fifo = dir.join("fifo.fmu");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let o = export_fmu(&fifo, &[]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("is a FIFO: refusing to replace it"), "{err}");
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    // A regular target is replaced through a temporary: nothing else is left in the directory.
    let fmu = dir.join("c1.fmu");
    std::fs::write(&fmu, b"previous").unwrap();
    let o = export_fmu(&fmu, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(&std::fs::read(&fmu).unwrap()[..2], b"PK");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["c1.fmu", "fifo.fmu"]);
}

#[test]
fn fmpy_validation_reports_no_problem() {
    let Some(py) = python() else { return };
    let r = checks(&py, "validate");
    assert_eq!(r["problems"], Value::Array(vec![]), "{r}");
}

/// The largest real part of the eigenvalues of S(V) of C1.
fn growth_rate(speed: f64) -> f64 {
    let model = PlateModel::new(Settings::default()).unwrap();
    // faer's eigen solver on the balanced modal state matrix, which is similar to S(V) of paper
    // Eq. 20. S(V) itself, in physical coordinates, has entries spanning about 1e8 and carries
    // about 1e-4 relative noise in this eigenvalue, which moves with the last bits of E.
    let modal = model.modal(&Design::c1()).unwrap();
    let s = modal.state_matrix(speed, modal.n);
    let balanced = max_real_part(&s);
    let physical = max_real_part(&model.system(&Design::c1()).unwrap().state_matrix(speed));
    assert!(
        (physical - balanced).abs() < 1e-3 * balanced.abs(),
        "{physical} vs {balanced}"
    );
    balanced
}

pub(crate) fn max_real_part(s: &faer::Mat<f64>) -> f64 {
    s.eigenvalues()
        .unwrap()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn fmpy_simulates_decay_growth_and_the_flutter_onset() {
    let Some(py) = python() else { return };
    let r = checks(&py, "simulate");
    println!("{r}");

    // 25 m/s, below the flutter speed: the 1 mm tip deflection decays.
    let d = &r["decay25"];
    assert!((num(&d["initial"]) - 1e-3).abs() < 1e-12, "{d}");
    assert!(
        num(&d["peak_last_0_5s"]) < 0.1 * num(&d["peak_first_0_1s"]),
        "{d}"
    );
    assert!(num(&d["log_slope"]) < 0.0, "{d}");
    // The outputs of the stability analysis: docs/model.md section 8 (C1: 31.149, 75.63 m/s).
    assert!((num(&d["flutter_speed"]) - 31.149).abs() < 0.02, "{d}");
    assert!((num(&d["divergence_speed"]) - 75.63).abs() < 0.05, "{d}");
    // Converged: the unconverged-mode variable is 0.
    assert_eq!(num(&d["unconverged_modes_unstable_below"]), 0.0, "{d}");

    // 35 m/s: growth at the rate of the unstable eigenvalue of S(V), within 1 %.
    let g = &r["grow35"];
    let sigma = growth_rate(35.0);
    assert!(sigma > 0.0);
    let slope = num(&g["log_slope"]);
    assert!(
        (slope - sigma).abs() < 0.01 * sigma,
        "envelope slope {slope} 1/s vs Re(lambda) {sigma} 1/s"
    );
    // The FMU's margin output: the core's own eigen solver on the same balanced form.
    let fmu_sigma = num(&g["max_growth_rate"]);
    assert!(
        (fmu_sigma - sigma).abs() < 1e-8 * sigma,
        "{fmu_sigma} vs {sigma}"
    );

    // Ramp 20 -> 40 m/s: the airspeed input arrives, the margin output crosses zero at the
    // flutter speed, the envelope of the tip deflection falls until after the onset and then
    // grows, and the growth rate measured from it extrapolates to zero at the onset (see
    // fmpy_checks.py); 0.3 m/s is 1 %.
    let p = &r["ramp"];
    assert!((num(&p["airspeed_first"]) - 20.0).abs() < 1e-9, "{p}");
    // The last sample holds the input of the last step, set at T - h: 40 - 0.002 m/s.
    assert!((num(&p["airspeed_last"]) - 40.0).abs() < 0.01, "{p}");
    assert!((num(&p["damping_zero_speed"]) - 31.149).abs() < 0.01, "{p}");
    assert!(num(&p["envelope_min"]) < num(&p["envelope_start"]), "{p}");
    assert!(num(&p["envelope_end"]) > num(&p["envelope_min"]), "{p}");
    let turn = num(&p["envelope_min_speed"]);
    assert!(
        (31.149..34.0).contains(&turn),
        "envelope minimum at {turn} m/s"
    );
    assert!(num(&p["peaks_fitted"]) >= 50.0, "{p}");
    let onset = num(&p["onset_speed"]);
    assert!((onset - 31.149).abs() < 0.3, "onset at {onset} m/s");
}

#[test]
fn wrong_call_sequences_give_fmi2error_with_a_logged_message() {
    let Some(py) = python() else { return };
    let r = checks(&py, "misuse");
    let cases = &r["cases"];
    let expect_error = |name: &str, needle: &str| {
        let c = &cases[name];
        assert_eq!(c["status"], 3, "{name}: {c}");
        let logged = c["messages"].as_array().unwrap();
        assert!(
            logged.iter().any(|m| m["status"] == 3
                && m["category"] == "logStatusError"
                && m["message"].as_str().unwrap().contains(needle)),
            "{name}: no logged error containing {needle:?}: {c}"
        );
    };
    let expect_ok = |name: &str| assert_eq!(cases[name]["status"], 0, "{name}: {cases}");
    expect_error(
        "doStep_before_initialisation",
        "fmi2DoStep is not allowed in the state instantiated",
    );
    expect_error("enter_initialisation_in_error_state", "call fmi2Reset");
    expect_ok("reset_after_error");
    expect_ok("doStep_after_reset");
    expect_error("unknown_value_reference", "unknown value reference 999");
    expect_error(
        "nan_input",
        "airspeed (value reference 4) must be a finite number, got NaN",
    );
    expect_error(
        "negative_step",
        "communicationStepSize must be positive and finite, got -0.001",
    );
    expect_error("wrong_communication_point", "currentCommunicationPoint 0.5");
    expect_error(
        "fixed_parameter_in_step_mode",
        "T0_deg (value reference 0) is a fixed parameter",
    );
    expect_error("negative_airspeed", "airspeed must be zero or positive");
    expect_error(
        "unsupported_directional_derivative",
        "providesDirectionalDerivative",
    );
    expect_ok("doStep_after_unsupported");
    let w = &cases["wrong_guid"];
    assert_eq!(w["instantiated"], false, "{w}");
    assert!(w["messages"][0]["message"]
        .as_str()
        .unwrap()
        .contains("does not match the GUID"));

    // Restored and deserialised states continue bit for bit.
    let s = &r["state"];
    assert_eq!(s["first"], s["again"], "{s}");
    assert_eq!(s["first"], s["via_serial"], "{s}");
    // Variable steps are exact: 0.25 s in steps of 1, 3, 2, 4 ms equals 250 steps of 1 ms.
    let v = &r["variable_step"];
    let (a, b) = (num(&v["variable"]), num(&v["uniform"]));
    assert!((a - b).abs() < 1e-10 * b.abs().max(1e-6), "{v}");
}

#[test]
fn the_python_example_runs() {
    let Some(py) = python() else { return };
    let script = workspace().join("examples/python/simulate_fmu.py");
    let out = Command::new(&py)
        .arg(&script)
        .arg(c1_fmu())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("flutter speed 31.149 m/s"), "{stdout}");
    assert!(stdout.contains("25 m/s: decays"), "{stdout}");
    assert!(stdout.contains("35 m/s: grows"), "{stdout}");
}

/// Issue 17, item 2, through the CLI and a host: a design whose first instability is in a mode
/// not converged in M (the paper's plate, [-50/35]s, T0 = 25, T1 = -75 deg, M = 3, air density
/// 0.03, v_max 400 m/s: 66.79 m/s at 112.6 Hz, 89.56 m/s at M = 7; the same case as the C API's
/// unit test). `export-fmu` prints the warning and writes it into
/// the documentation; in FMPy the variable `unconverged_modes_unstable_below` is that speed
/// (also the reported flutter speed) and the logger receives the warning.
#[test]
fn an_unconverged_instability_is_flagged_by_export_fmu_and_the_fmu() {
    build_library();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fmu-flagged");
    std::fs::create_dir_all(&dir).unwrap();
    let fmu = dir.join("flagged.fmu");
    let flags = "--layup -50,35 --t0 25 --t1 -75 --terms 3 --air-density 0.03";
    let flags: Vec<&str> = flags.split(' ').chain(["--v-max", "400"]).collect();
    let out = export_fmu(&fmu, &flags);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning: the first instability (66.79 m/s, 112.6 Hz) is in a mode that is not converged in M"),
        "{stderr}"
    );
    let html = String::from_utf8(unzip(&fmu, "documentation/index.html")).unwrap();
    assert!(html.contains("not converged in M"), "{html}");

    let Some(py) = python() else { return };
    let script = workspace().join("tests/fmu/fmpy_checks.py");
    let r = run_python(&py, &[&script, Path::new("flagged"), &fmu]);
    let v = num(&r["unconverged_modes_unstable_below"]);
    assert!((v - 66.79).abs() < 0.01, "{r}");
    assert_eq!(v, num(&r["flutter_speed"]), "{r}");
    let warnings = r["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1, "{r}");
    assert_eq!(warnings[0]["category"], "logStatusWarning", "{r}");
    assert!(
        warnings[0]["message"]
            .as_str()
            .unwrap()
            .contains("is in a mode that is not converged in M"),
        "{r}"
    );
}

/// The modelDescription.xml without its generationDateAndTime (which differs between exports).
fn without_date(xml: &str) -> String {
    xml.lines()
        .filter(|l| !l.contains("generationDateAndTime"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Issue 15, item 5: `export-fmu --aero unsteady` exports the unsteady model (its
/// modelDescription says so in the description and the calculated parameter `aero_model` = 1,
/// and declares no gust input and no flutter margins, which that model does not provide yet);
/// the default and `--aero quasi-steady` are the FMU of before (resources without an `aero`
/// key, the same description and variables). The free response of the unsteady FMU at 10 %
/// below and above the unsteady flutter speed decays and grows at the rate of the least-damped
/// eigenvalue of the augmented (8M) state matrix of the core, within 5 %.
#[test]
fn an_unsteady_fmu_decays_and_grows_at_the_rate_of_the_augmented_state_matrix() {
    use towsteer_core::Aerodynamics;
    build_library();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fmu-unsteady");
    std::fs::create_dir_all(&dir).unwrap();
    let export = |name: &str, aero: &[&str]| {
        let path = dir.join(name);
        let mut args = vec!["--layup", "0,-45,45"];
        args.extend_from_slice(aero);
        let out = export_fmu(&path, &args);
        assert!(
            out.status.success(),
            "export-fmu {args:?} failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        path
    };
    let fmu = export("c1-unsteady.fmu", &["--aero", "unsteady"]);
    let quasi = export("c1-quasi-steady.fmu", &["--aero", "quasi-steady"]);

    // The default is the quasi-steady FMU of before.
    let default_xml = String::from_utf8(unzip(&c1_fmu(), "modelDescription.xml")).unwrap();
    let quasi_xml = String::from_utf8(unzip(&quasi, "modelDescription.xml")).unwrap();
    assert_eq!(without_date(&quasi_xml), without_date(&default_xml));
    let default_json = unzip(&c1_fmu(), "resources/model.json");
    assert_eq!(unzip(&quasi, "resources/model.json"), default_json);
    let default_json = String::from_utf8(default_json).unwrap();
    assert!(!default_json.contains("aero"), "{default_json}");
    assert!(!default_xml.contains("aero_model"));
    assert!(default_xml.contains("Rayleigh-Ritz structure, strip aerodynamics, exact"));

    let xml = String::from_utf8(unzip(&fmu, "modelDescription.xml")).unwrap();
    let json = String::from_utf8(unzip(&fmu, "resources/model.json")).unwrap();
    assert!(json.contains("\"aero\": \"unsteady\""), "{json}");
    assert!(xml.contains(&format!("guid=\"{}\"", towsteer_fmi::guid(&json))));
    for needle in [
        "unsteady strip aerodynamics (aero_model = 1",
        "96 states",
        "name=\"aero_model\"",
    ] {
        assert!(xml.contains(needle), "{needle} missing from {xml}");
    }
    assert!(!xml.contains("name=\"gust_velocity\""), "{xml}");
    assert!(xml.contains("name=\"hump_margin\""), "{xml}");

    let plate = PlateModel::new(Settings {
        aero: Aerodynamics::Unsteady,
        ..Settings::default()
    })
    .unwrap();
    let design = Design::c1();
    let flutter = plate.analyse(&design).unwrap().flutter.unwrap().speed;
    let us = plate.unsteady_system(&design).unwrap();
    let n = us.state_dim();
    let least_damped = |v: f64| {
        let s = us.state_matrix(v);
        max_real_part(&faer::Mat::from_fn(n, n, |i, j| s[i * n + j]))
    };

    let Some(py) = python() else { return };
    let script = workspace().join("tests/fmu/fmpy_checks.py");
    let v = run_python(&py, &[&script, Path::new("validate"), &fmu]);
    assert_eq!(v["problems"], Value::Array(vec![]), "{v}");
    let (below, above) = (0.9 * flutter, 1.1 * flutter);
    // Steps of 0.1 ms: below the flutter speed the least-damped root is the top of the Ritz
    // spectrum (about 30 kHz, which a 1 ms output would alias to a few samples a period).
    let runs = [format!("{below}:6:1e-4"), format!("{above}:1.5:1e-4")];
    let r = run_python(
        &py,
        &[
            &script,
            Path::new("unsteady"),
            &fmu,
            Path::new(&runs[0]),
            Path::new(&runs[1]),
        ],
    );
    println!("{r}");
    assert_eq!(r["has_gust_velocity"], Value::Bool(false), "{r}");
    assert_eq!(r["has_hump_margin"], Value::Bool(true), "{r}");
    for (run, v) in r["runs"].as_array().unwrap().iter().zip([below, above]) {
        let sigma = least_damped(v);
        let slope = num(&run["log_slope"]);
        println!(
            "V = {v:.3} m/s ({:.0} % of the unsteady flutter speed {flutter:.3} m/s): envelope \
             slope {slope:.4} 1/s, least-damped Re(lambda) {sigma:.4} 1/s ({:+.2} %)",
            100.0 * v / flutter,
            100.0 * (slope - sigma) / sigma.abs()
        );
        assert_eq!(num(&run["aero_model"]), 1.0, "{run}");
        assert_eq!(num(&run["flutter_speed"]), flutter, "{run}");
        assert_eq!(sigma > 0.0, v > flutter, "V = {v}: {sigma}");
        assert!(
            (slope - sigma).abs() < 0.05 * sigma.abs(),
            "V = {v}: envelope slope {slope} 1/s vs Re(lambda) {sigma} 1/s"
        );
        // The FMU's margin output is over the same 8M roots.
        let all = num(&run["all_roots_max_growth_rate"]);
        assert!((all - sigma).abs() < 1e-6 * sigma.abs(), "{all} vs {sigma}");
    }
}
