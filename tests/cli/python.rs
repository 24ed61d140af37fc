//! The Python package `towsteer` (python/): its pytest suite (python/tests: values against this
//! build's CLI, gradients against central differences, the studies, the OpenMDAO component and
//! example, the errors), run in a virtual environment as the FMPy tests are.
//!
//! The extension module is built once per test run by cargo, into this build's target directory
//! with its profile (`cargo build -p towsteer-python --lib`), so that it shares the library's
//! compiled crates; it is staged beside the package's Python sources in
//! `target/python-package/towsteer/` as `_towsteer.abi3.so`, which is where `pip install ./python`
//! (maturin) would put it. The environment `target/python-venv` gets NumPy, SciPy, OpenMDAO and
//! pytest from PyPI on first use. Without Python, venv or PyPI the suite is skipped with a note,
//! except when `CI` is set: then it fails.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// What the suite needs from PyPI, at the versions it was checked with.
const PACKAGES: [&str; 4] = [
    "numpy==2.4.6",
    "scipy==1.17.1",
    "openmdao==3.45.1",
    "pytest==9.2.0",
];

fn target_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("CARGO_TARGET_TMPDIR is target/tmp")
        .to_path_buf()
}

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(cmd: &mut Command, what: &str) -> Result<String, String> {
    let out = cmd
        .output()
        .map_err(|e| format!("{what}: cannot run: {e}"))?;
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if out.status.success() {
        Ok(text)
    } else {
        Err(format!("{what} failed ({}):\n{text}", out.status))
    }
}

fn has_packages(python: &Path) -> bool {
    Command::new(python)
        .args(["-c", "import numpy, scipy, openmdao, pytest"])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The venv's python with the suite's packages, creating the venv and installing them if
/// needed; the reason when that is impossible.
fn provision() -> Result<PathBuf, String> {
    let venv = target_dir().join("python-venv");
    let python = venv.join("bin").join("python");
    if has_packages(&python) {
        return Ok(python);
    }
    if !python.exists() {
        run(
            Command::new("python3").arg("-m").arg("venv").arg(&venv),
            "python3 -m venv target/python-venv",
        )?;
    }
    eprintln!("installing {} into {}", PACKAGES.join(" "), venv.display());
    run(
        Command::new(&python)
            .args(["-m", "pip", "install", "--quiet"])
            .args(PACKAGES),
        "pip install",
    )?;
    if has_packages(&python) {
        Ok(python)
    } else {
        Err("the packages installed but do not import".into())
    }
}

/// Builds the extension with this build's profile and stages the package; returns the directory
/// to put on PYTHONPATH.
fn stage_package() -> PathBuf {
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_towsteer"));
    let dir = exe.parent().expect("the binary's directory");
    // `cargo test` builds with the test profile into target/debug/, `--release` into
    // target/release/ (as tests/cli/fmu.rs builds libtowsteer.so).
    let profile = match dir.file_name().and_then(|n| n.to_str()) {
        Some("release") => "release",
        _ => "test",
    };
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let built = run(
        Command::new(cargo)
            .args([
                "build",
                "-p",
                "towsteer-python",
                "--lib",
                "--profile",
                profile,
            ])
            .arg("--target-dir")
            .arg(target_dir())
            .current_dir(workspace()),
        "cargo build -p towsteer-python",
    );
    if let Err(e) = built {
        panic!("{e}");
    }
    let library = dir.join("lib_towsteer.so");
    assert!(library.is_file(), "no {}", library.display());
    let root = target_dir().join("python-package");
    let package = root.join("towsteer");
    std::fs::create_dir_all(&package).expect("package directory");
    let sources = workspace().join("python").join("towsteer");
    for entry in std::fs::read_dir(&sources).expect("python/towsteer") {
        let path = entry.expect("entry").path();
        if path.is_file() {
            let name = path.file_name().expect("file name");
            std::fs::copy(&path, package.join(name)).expect("copy a source");
        }
    }
    // Replaced, not overwritten in place: a running interpreter may have the old one mapped.
    let staged = package.join("_towsteer.abi3.so");
    let fresh = package.join("_towsteer.abi3.so.new");
    std::fs::copy(&library, &fresh).expect("copy the extension");
    std::fs::rename(&fresh, &staged).expect("stage the extension");
    root
}

/// Says on the terminal, past the harness's capture, that a check did not run and why.
fn loud_skip(check: &str, why: &str) {
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr(),
        "\n*** SKIPPED: {check}: {why}. To run it: install Python 3 with venv and pip and allow \
         access to PyPI (set CI=1 to make this an error). ***\n"
    );
}

/// The python with the suite's packages, or None (skip) outside CI.
fn python() -> Option<PathBuf> {
    static PYTHON: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    match PYTHON.get_or_init(provision) {
        Ok(p) => Some(p.clone()),
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("the Python test environment is required when CI is set: {e}")
        }
        Err(e) => {
            loud_skip("the Python package's test suite", e);
            None
        }
    }
}

/// The pytest suite of python/tests, once, against this build's CLI.
#[test]
fn python_package_test_suite() {
    let Some(python) = python() else {
        return;
    };
    let package = stage_package();
    let tests = workspace().join("python").join("tests");
    let out = Command::new(&python)
        .args([
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "--durations=8",
        ])
        .arg(&tests)
        .env("PYTHONPATH", &package)
        .env("TOWSTEER_CLI", env!("CARGO_BIN_EXE_towsteer"))
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .current_dir(workspace())
        .output()
        .expect("run pytest");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("{text}");
    assert!(
        out.status.success(),
        "pytest failed ({}):\n{text}",
        out.status
    );
}
