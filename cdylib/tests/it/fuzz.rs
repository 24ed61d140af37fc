//! Bounded fuzzing of the C API and the FMI exports (issue 18, "In CI"): the C harnesses of
//! `tests/fuzz/` built with AddressSanitizer and UndefinedBehaviorSanitizer against the
//! `libtowsteer.so` of this build, run for a fixed number of random calls per seed.
//!
//! - The seeds of [`REGRESSION_SEEDS`] run every time (each formerly failing seed is added
//!   there, with what it found);
//! - `TOWSTEER_FUZZ_SEEDS=N` adds N more seeds after them (`.ci/run` sets it), and
//!   `TOWSTEER_FUZZ_CALLS` sets the calls per seed (default [`CALLS`]).
//!
//! The sanitizers need the compiler's runtime (gcc's libasan and libubsan, part of
//! build-essential); without it the test says so loudly and, when `CI` is set, fails.

use std::path::{Path, PathBuf};
use std::process::Command;

use towsteer_core::{Design, Settings};
use towsteer_fmi::{guid, variables, FmuResources, RESOURCE_FILE};

/// Seeds run on every test run: 1-4 are the first ones tried; the C API harness failed on 4
/// and 9 (a tip deflection of 1e308 accepted, then a NaN tip twist and an infinite state with
/// TS_OK; `tip_deflections_beyond_the_span_are_refused_and_states_stay_finite` in
/// cdylib/src/tests.rs).
const REGRESSION_SEEDS: &[u64] = &[1, 2, 3, 4, 9];

/// Random calls per seed when `TOWSTEER_FUZZ_CALLS` is not set.
const CALLS: u64 = 4000;

fn env_number(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn seeds() -> Vec<u64> {
    let extra = env_number("TOWSTEER_FUZZ_SEEDS", 0);
    let mut seeds = REGRESSION_SEEDS.to_vec();
    seeds.extend((0..extra).map(|k| 1000 + k));
    seeds
}

/// Compiles `source` with ASan and UBSan, or `None` (with a loud note) when the sanitizer
/// runtime is missing and `CI` is not set.
fn compile(source: &str, exe: &Path, lib: &Path) -> Option<()> {
    let sanitizers = [
        "-fsanitize=address,undefined",
        "-fno-sanitize-recover=all",
        "-fno-omit-frame-pointer",
    ];
    let out = crate::c_programs::compile_command("cc", "c99", &sanitizers, source, exe, lib)
        .output()
        .expect("cc runs");
    if out.status.success() {
        return Some(());
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    let missing_runtime = stderr.contains("libasan") || stderr.contains("libubsan");
    if missing_runtime && std::env::var_os("CI").is_none() {
        crate::c_programs::loud_skip(
            &format!("fuzzing {source}"),
            &format!(
                "cc has no sanitizer runtime ({})",
                stderr.lines().next().unwrap_or("")
            ),
            "install gcc's libasan and libubsan (Debian: build-essential)",
        );
        return None;
    }
    panic!("cc failed on {source}:\n{stderr}");
}

fn run(mut cmd: Command, what: &str) {
    let start = std::time::Instant::now();
    let out = cmd
        .env("LD_LIBRARY_PATH", crate::c_programs::library_dir())
        .env("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=0")
        .env("UBSAN_OPTIONS", "print_stacktrace=1")
        .output()
        .expect("the harness runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    eprintln!(
        "{what}: {:.1} s: {}",
        start.elapsed().as_secs_f64(),
        stdout.trim()
    );
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{stdout}\n{stderr}",
        out.status
    );
}

#[test]
fn the_c_api_survives_random_calls_under_asan_and_ubsan() {
    let lib = crate::c_programs::library_dir();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz");
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("fuzz_capi");
    if compile("tests/fuzz/fuzz_capi.c", &exe, &lib).is_none() {
        return;
    }
    let calls = env_number("TOWSTEER_FUZZ_CALLS", CALLS);
    for seed in seeds() {
        let mut cmd = Command::new(&exe);
        cmd.arg(seed.to_string()).arg(calls.to_string());
        run(cmd, &format!("fuzz_capi seed {seed}"));
    }
}

#[test]
fn the_fmi_exports_survive_random_calls_under_asan_and_ubsan() {
    let lib = crate::c_programs::library_dir();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz");
    let resources = dir.join("resources");
    std::fs::create_dir_all(&resources).unwrap();
    let res = FmuResources::new(Design::c1(), Settings::default());
    let json = res.to_json();
    std::fs::write(resources.join(RESOURCE_FILE), &json).unwrap();
    let n_variables = variables(&res).iter().map(|v| v.vr + 1).max().unwrap_or(1);
    let exe = dir.join("fuzz_fmi");
    if compile("tests/fuzz/fuzz_fmi.c", &exe, &lib).is_none() {
        return;
    }
    let calls = env_number("TOWSTEER_FUZZ_CALLS", CALLS);
    for seed in seeds() {
        let mut cmd = Command::new(&exe);
        cmd.arg(seed.to_string())
            .arg(calls.to_string())
            .arg(guid(&json))
            .arg(format!("file://{}", resources.display()))
            .arg(n_variables.to_string());
        if std::env::var_os("FUZZ_TRACE").is_some() {
            eprintln!("{cmd:?}");
        }
        run(cmd, &format!("fuzz_fmi seed {seed}"));
    }
}
