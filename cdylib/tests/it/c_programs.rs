//! Builds and runs the C99 and C++17 test programs of `tests/c/` against `include/towsteer.h`
//! and the `libtowsteer.so` that cargo built for this test run; the C program also runs under
//! valgrind (required when `CI` is set, skipped with a note otherwise when valgrind is absent).
//! It also checks, through the rlib, that `ts_model_state_matrix` returns exactly the core's
//! `AeroelasticSystem::state_matrix`.

use std::path::{Path, PathBuf};
use std::process::Command;

use towsteer_core::{Design, PlateModel, Settings};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The directory holding the `libtowsteer.so` that cargo built with this test executable: its
/// `deps/` directory (cargo does not copy the test profile's cdylib up to `target/debug/`, where
/// a stale one from `cargo build` may sit).
pub(crate) fn library_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    for dir in [deps, deps.parent().unwrap()] {
        if dir.join("libtowsteer.so").exists() {
            return dir.to_path_buf();
        }
    }
    // Not built alongside this test (unusual): build it.
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let ok = Command::new(cargo)
        .args(["build", "-p", "towsteer-capi"])
        .current_dir(workspace())
        .status()
        .unwrap()
        .success();
    assert!(ok, "cargo build -p towsteer-capi failed");
    let dir = workspace().join("target/debug");
    assert!(dir.join("libtowsteer.so").exists());
    dir
}

/// The Rust core's S(V) of the default C1 model, as the text file the programs read.
fn expected_state_matrix(dir: &Path) -> PathBuf {
    let speed = 20.0;
    let model = PlateModel::new(Settings::default()).unwrap();
    let s = model.system(&Design::c1()).unwrap().state_matrix(speed);
    let mut text = format!("{} {speed:e}\n", s.nrows());
    for i in 0..s.nrows() {
        let row: Vec<String> = (0..s.ncols()).map(|j| format!("{:e}", s[(i, j)])).collect();
        text += &row.join(" ");
        text.push('\n');
    }
    let path = dir.join("expected_state_matrix.txt");
    std::fs::write(&path, text).unwrap();
    path
}

/// The command that compiles `source` (a path from the workspace root) into `exe` against the
/// header and the `libtowsteer.so` in `lib`, with every warning an error; `extra` flags go
/// before the sources (the fuzzers add the sanitizers).
pub(crate) fn compile_command(
    compiler: &str,
    std: &str,
    extra: &[&str],
    source: &str,
    exe: &Path,
    lib: &Path,
) -> Command {
    let mut cmd = Command::new(compiler);
    cmd.arg(format!("-std={std}"))
        .args(["-Wall", "-Wextra", "-Werror", "-pedantic", "-g", "-O1"])
        .args(extra)
        .arg("-I")
        .arg(workspace().join("include"))
        .arg(workspace().join(source))
        .arg("-o")
        .arg(exe)
        .arg(format!("-L{}", lib.display()))
        .arg("-ltowsteer")
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .arg("-lm");
    cmd
}

fn compile(compiler: &str, std: &str, source: &str, exe: &Path, lib: &Path) {
    let out = compile_command(compiler, std, &[], source, exe, lib)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    assert!(
        out.status.success(),
        "{compiler} failed on {source}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn run(cmd: &mut Command, what: &str) {
    let start = std::time::Instant::now();
    // Cargo's LD_LIBRARY_PATH (which outranks the RUNPATH) may list target/debug first, where a
    // libtowsteer.so of another profile may sit: run against the one of this build only.
    let out = cmd.env("LD_LIBRARY_PATH", library_dir()).output().unwrap();
    eprintln!("{what}: {:.1} s", start.elapsed().as_secs_f64());
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{what}:\n{stdout}");
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{stdout}\n{stderr}",
        out.status
    );
}

fn have(tool: &str) -> bool {
    Command::new(tool).arg("--version").output().is_ok()
}

#[test]
fn c_and_cpp_programs_pass() {
    let lib = library_dir();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("capi");
    std::fs::create_dir_all(&dir).unwrap();
    let expected = expected_state_matrix(&dir);

    let c_exe = dir.join("capi_test_c");
    compile("cc", "c99", "tests/c/capi_test.c", &c_exe, &lib);
    run(Command::new(&c_exe).arg(&expected), "C99 program");

    let cpp_exe = dir.join("capi_test_cpp");
    compile("c++", "c++17", "tests/c/capi_test.cpp", &cpp_exe, &lib);
    run(Command::new(&cpp_exe).arg(&expected), "C++17 program");

    if have("valgrind") {
        run(
            Command::new("valgrind")
                .args([
                    "--error-exitcode=99",
                    "--leak-check=full",
                    "--errors-for-leak-kinds=definite",
                    "--quiet",
                ])
                .arg(&c_exe)
                .arg(&expected),
            "C99 program under valgrind",
        );
    } else {
        assert!(
            std::env::var_os("CI").is_none(),
            "valgrind is required in CI (.ci/run installs it)"
        );
        loud_skip(
            "the C program under valgrind",
            "valgrind is not installed",
            "apt-get install valgrind (set CI=1 to make this an error)",
        );
    }
}

#[test]
fn exported_state_matrix_is_the_cores() {
    use towsteer::*;
    let model = PlateModel::new(Settings::default()).unwrap();
    let sys = model.system(&Design::c1()).unwrap();
    unsafe {
        let m = ts_model_new();
        let n = ts_model_state_dim(m);
        let mut out = vec![0.0; n * n];
        for v in [0.0, 17.5, 40.0] {
            let rc = ts_model_state_matrix(m, v, out.as_mut_ptr(), out.len());
            assert_eq!(rc, TsStatus::TS_OK as i32);
            let s = sys.state_matrix(v);
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(out[i * n + j], s[(i, j)]);
                }
            }
        }
        let mut r = std::mem::zeroed::<TsStability>();
        assert_eq!(ts_model_evaluate(m, &mut r), 0);
        let core = model.analyse(&Design::c1()).unwrap();
        assert_eq!(r.flutter_speed, core.flutter.unwrap().speed);
        assert_eq!(r.divergence_speed, core.divergence_speed.unwrap());
        ts_model_free(m);
    }
}

/// The user example of `examples/c/` builds with its own Makefile (pointed at this build's
/// library) and prints the C1 optimum's flutter speed.
#[test]
fn c_example_builds_with_its_makefile_and_runs() {
    if !have("make") {
        assert!(std::env::var_os("CI").is_none(), "make is required in CI");
        loud_skip(
            "the build of examples/c with its Makefile",
            "make is not installed",
            "apt-get install make (set CI=1 to make this an error)",
        );
        return;
    }
    let lib = library_dir();
    let status = Command::new("make")
        .arg("-C")
        .arg(workspace().join("examples/c"))
        .arg(format!("TOWSTEER_LIB={}", lib.display()))
        .arg(format!(
            "TOWSTEER_INCLUDE={}",
            workspace().join("include").display()
        ))
        .arg("-B")
        .arg("flutter")
        .status()
        .unwrap();
    assert!(status.success(), "make -C examples/c failed");
    let built = workspace().join("examples/c/flutter");
    let out = Command::new(&built).output().unwrap();
    let _ = std::fs::remove_file(&built);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("40.54"), "unexpected output:\n{text}");
}

/// Says on the terminal, past the test harness's capture of a passing test's output, that a
/// check did not run, why, and how to enable it.
pub(crate) fn loud_skip(check: &str, why: &str, enable: &str) {
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr(),
        "\n*** SKIPPED: {check}: {why}. To run it: {enable}. ***\n"
    );
}
