//! The FMI 3.0 host `tests/c/fmi3_host.c`, compiled with -Wall -Wextra -Werror -pedantic
//! against the standard's headers (`tests/c/fmi3/`, vendored from modelica/fmi-standard v3.0.2
//! with their licence) and this build's `libtowsteer.so`, run directly and under valgrind
//! (required when `CI` is set): it instantiates both interfaces, sets several variables and the
//! continuous-state array, reads the array outputs, steps, saves and restores state, makes
//! illegal calls (each fmi3Error with a logged error) and frees. The library exports every
//! function the standard's `fmi3Functions.h` declares.

use std::path::PathBuf;
use std::process::Command;

use towsteer_core::{Design, Settings};
use towsteer_fmi::{guid, FmiVersion, FmuResources, Interfaces, FMI3_EXPORTS, RESOURCE_FILE};

use crate::c_programs::{compile_command, library_dir, loud_skip};

fn headers() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/c/fmi3")
}

#[test]
fn the_exports_are_the_functions_of_the_standards_header() {
    let text = std::fs::read_to_string(headers().join("fmi3Functions.h")).unwrap();
    let declared: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("FMI3_Export fmi3"))
        .filter_map(|l| l.split_whitespace().nth(1))
        .map(|name| name.trim_end_matches(';'))
        .collect();
    assert_eq!(declared.len(), 75);
    let mut a = declared.clone();
    let mut b = FMI3_EXPORTS.to_vec();
    a.sort_unstable();
    b.sort_unstable();
    assert_eq!(a, b);
    assert!(std::fs::read_to_string(headers().join("LICENSE.txt"))
        .unwrap()
        .contains("BSD 2-Clause"));
}

#[test]
fn an_fmi3_host_compiled_from_the_standards_headers_runs_clean_under_valgrind() {
    let lib = library_dir();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fmi3-host");
    let resources = dir.join("resources");
    std::fs::create_dir_all(&resources).unwrap();
    let res = FmuResources::new(
        Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83),
        Settings {
            terms: 4,
            ..Settings::default()
        },
    )
    .with_interfaces(Interfaces {
        fmi_version: FmiVersion::Fmi3,
        co_simulation: true,
        model_exchange: true,
    });
    let json = res.to_json();
    std::fs::write(resources.join(RESOURCE_FILE), &json).unwrap();
    let exe = dir.join("fmi3_host");
    let include = format!("-I{}", headers().display());
    let out = compile_command("cc", "c99", &[&include], "tests/c/fmi3_host.c", &exe, &lib)
        .output()
        .expect("cc runs");
    assert!(
        out.status.success(),
        "cc failed on tests/c/fmi3_host.c:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let path = format!("{}/", resources.display());
    let n = (4 * res.settings.terms).to_string();
    let token = guid(&json);
    let args = [path.as_str(), token.as_str(), n.as_str()];
    let run = |cmd: &mut Command, what: &str| {
        let out = cmd.env("LD_LIBRARY_PATH", &lib).output().unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        println!("{what}:\n{stdout}");
        assert!(
            out.status.success() && stdout.contains("fmi3 host: ok"),
            "{what} failed ({}):\n{stdout}\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
    };
    run(Command::new(&exe).args(args), "FMI 3.0 host");
    if Command::new("valgrind").arg("--version").output().is_ok() {
        run(
            Command::new("valgrind")
                .args([
                    "--error-exitcode=99",
                    "--leak-check=full",
                    "--errors-for-leak-kinds=definite",
                    "--quiet",
                ])
                .arg(&exe)
                .args(args),
            "FMI 3.0 host under valgrind",
        );
    } else {
        assert!(
            std::env::var_os("CI").is_none(),
            "valgrind is required in CI (.ci/run installs it)"
        );
        loud_skip(
            "the FMI 3.0 host under valgrind",
            "valgrind is not installed",
            "apt-get install valgrind (set CI=1 to make this an error)",
        );
    }
}
