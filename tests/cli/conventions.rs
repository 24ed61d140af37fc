//! Issue 31, items 4 and 5: the conventions of the command line. Counts bounded by what the
//! machine can hold; batch errors that name the field, the line and the range; messages with at
//! most six significant digits that name the flag; exit codes 0 answered, 1 usage or input
//! error, 2 no answer; nothing half-written on failure; a note on shared libraries a plugin
//! directory holds under other names; progress bars only on a terminal.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

use crate::common::scratch;

fn towsteer_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_towsteer"));
    c.args(args).env_remove("TOWSTEER_PLUGIN_PATH");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("the binary runs")
}

fn towsteer(args: &[&str]) -> Output {
    towsteer_env(args, &[])
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A refusal: exit 1, nothing on stdout, the message on stderr.
fn refused(o: &Output) -> String {
    assert_eq!(o.status.code(), Some(1), "{}", stderr(o));
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    stderr(o)
}

#[test]
fn counts_past_what_the_machine_holds_are_refused_with_the_memory_they_need() {
    // A count whose allocation alone is 962 GB.
    let e = refused(&towsteer(&["lp-optimise", "--stations", "4294967296"]));
    assert!(
        e.contains("--stations 4294967296 would need about")
            && e.contains("TB")
            && e.contains("at most"),
        "{e}"
    );
    // A count that fills a machine's memory: refused where 8 GB are to be had.
    let e = refused(&towsteer_env(
        &["lp-optimise", "--stations", "1000000"],
        &[("TOWSTEER_MEMORY_LIMIT", "8G")],
    ));
    assert!(
        e.contains("--stations 1000000 would need about 41 GB") && e.contains("8.6 GB available"),
        "{e}"
    );
    let e = refused(&towsteer_env(
        &["robust", "--samples", "1000000"],
        &[("TOWSTEER_MEMORY_LIMIT", "100M")],
    ));
    assert!(e.contains("--samples 1000000 would need about"), "{e}");
    let e = refused(&towsteer(&[
        "optimise",
        "--pop",
        "100000",
        "--samples",
        "1000000",
        "--objective",
        "mean-effective",
    ]));
    assert!(
        e.contains(
            "--pop 100000 with --samples 1000000 (100000100000 designs a generation) would need"
        ),
        "{e}"
    );
    let e = refused(&towsteer_env(
        &[
            "sweep", "--step", "0.005", "--v-max", "400", "--terms", "20", "--out", "unused",
        ],
        &[("TOWSTEER_MEMORY_LIMIT", "1M")],
    ));
    assert!(
        e.contains("--step 0.005 (80001 speeds up to --v-max 400) would need"),
        "{e}"
    );
    let e = refused(&towsteer_env(
        &["robust", "--samples", "4"],
        &[("TOWSTEER_MEMORY_LIMIT", "lots")],
    ));
    assert!(e.contains("TOWSTEER_MEMORY_LIMIT must be a size"), "{e}");
    // Within the bound, the same counts run.
    let o = towsteer_env(
        &["lp-optimise", "--stations", "2", "--json"],
        &[("TOWSTEER_MEMORY_LIMIT", "8G")],
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn batch_errors_name_the_field_the_line_and_the_range() {
    let dir = scratch("conventions-batch");
    let batch = dir.join("b.jsonl");
    std::fs::write(
        &batch,
        concat!(
            "{\"layup\":[0,-45,45],\"terms\":1e6}\n",
            "{\"layup\":[0,-45,45],\"terms\":12.5}\n",
            "{\"layup\":[0,-45,45],\"terms\":-1}\n",
            "\u{feff}{\"layup\":[0,-45,45],\"terms\":4}\n",
            "{\"layup\":[0,-45,45],\"v_max\":1e300}\n",
        ),
    )
    .unwrap();
    let o = towsteer(&["analyse", "--batch", path(&batch), "--json", "--no-margins"]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    for want in [
        "line 1: \"terms\" must lie in [1, 20], got 1000000",
        "line 2: \"terms\" must be a whole number in [1, 20], got 12.5",
        "line 3: \"terms\" must be a whole number in [1, 20], got -1",
        "line 5: \"v_max\" must lie in [0.1, 400], got 1e300",
        "4 of 5 lines failed",
    ] {
        assert!(e.contains(want), "want '{want}' in {e}");
    }
    // The line that starts with a byte-order mark is analysed.
    let lines: Vec<Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(lines[3]["flutter_speed"].is_number(), "{}", lines[3]);
    // An empty batch is an error, not an empty answer.
    let empty = dir.join("empty.jsonl");
    std::fs::write(&empty, "\n  \n\u{feff}\n").unwrap();
    let e = refused(&towsteer(&["analyse", "--batch", path(&empty), "--json"]));
    assert!(e.contains("holds no designs"), "{e}");
    // A batch takes each line's layup.
    let e = refused(&towsteer(&[
        "analyse",
        "--batch",
        path(&batch),
        "--json",
        "--layup",
        "0",
    ]));
    assert!(e.contains("does not use --layup"), "{e}");
}

#[test]
fn messages_give_at_most_six_digits_and_name_the_flag() {
    let e = refused(&towsteer(&["analyse", "--v-max", "1e300"]));
    assert!(
        e.contains("--v-max must lie in [0.1, 400], got 1e300"),
        "{e}"
    );
    assert!(e.len() < 200, "{e}");
    let e = refused(&towsteer(&["analyse", "--air-density", "10.123456789"]));
    assert!(
        e.contains("--air-density must lie in [0.001, 10], got 10.1235"),
        "{e}"
    );
    // A refusal the core words with its field names (v_max) gets the flag.
    let e = refused(&towsteer(&[
        "analyse",
        "--layup",
        "0",
        "--air-density",
        "3",
    ]));
    assert!(
        e.contains("(--density)") && e.contains("(--air-density)"),
        "{e}"
    );
    assert!(!e.contains("v_max"), "{e}");
    let long_digits = |s: &str| {
        s.split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .any(|n| n.chars().filter(char::is_ascii_digit).count() > 7)
    };
    assert!(!long_digits(&e), "{e}");
}

#[test]
fn frequencies_are_in_hz_for_the_wing_section_too() {
    let o = towsteer(&["analyse", "--section", "goland", "--aero", "unsteady"]);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!table.contains("rad/s"), "{table}");
    assert!(
        table.contains("flutter       137.335 m/s at 11.037 Hz"),
        "{table}"
    );
}

/// The validity limit bounds the search, not the question (issue 31): the soft [90]s plate at
/// the default settings is answered (flutter at 3.933 m/s, far below its limit of 60.1391 m/s),
/// and a plate with no instability below its limit is reported stable up to it, with the
/// fields `stable_to` and `limited_by` and one warning, exit 0.
#[test]
fn the_validity_limit_bounds_the_search_not_the_question() {
    let o = towsteer(&["analyse", "--layup", "90", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let flutter = v["flutter_speed"].as_f64().expect("a flutter speed");
    assert!((flutter - 3.933).abs() < 1e-3, "{v}");
    assert!(v.get("stable_to").is_none(), "{v}");
    let limit = v["limited_by"]["speed"].as_f64().expect("limited_by");
    assert!((limit - 60.1391).abs() < 1e-3, "{v}");

    let stable = [
        "analyse",
        "--layup",
        "90",
        "--eccentricity",
        "-0.5",
        "--pitch-damping",
        "-2",
        "--v-max",
        "400",
    ];
    let o = towsteer(&[&stable[..], &["--json"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["instability_speed"].is_null(), "{v}");
    let to = v["stable_to"].as_f64().expect("stable_to");
    assert!((to - 60.1391).abs() < 1e-3, "{v}");
    assert_eq!(v["limited_by"]["requested_v_max"].as_f64(), Some(400.0));
    let e = stderr(&o);
    assert_eq!(e.matches("stable up to 60.1391 m/s").count(), 1, "{e}");

    let o = towsteer(&stable);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("instability   none below 60.1391 m/s"),
        "{table}"
    );
    assert!(table.contains("searched to   60.1391 m/s"), "{table}");
    assert!(!table.contains("none below 400"), "{table}");
}

/// An empty front is no answer (`pareto --layup 90`, issue 31): exit 2 with the reason, and
/// nothing written (at the default ceiling the [90]s plate's
/// designs are refused; a model that analyses them gives a front, which must not be empty).
#[test]
fn an_empty_front_exits_2_and_says_why() {
    let dir = scratch("conventions-empty-front");
    let out = dir.join("front");
    let o = towsteer(&[
        "pareto",
        "--layup",
        "90",
        "--pop",
        "4",
        "--gens",
        "1",
        "--samples",
        "2",
        "--out",
        path(&out),
        "--json",
    ]);
    if o.status.success() {
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(!v["front"].as_array().unwrap().is_empty(), "{v}");
        return;
    }
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("the Pareto front of") && e.contains("is empty: ") && e.contains("--v-max"),
        "{e}"
    );
    assert!(!out.exists(), "files written for an empty front");
    assert!(o.stdout.is_empty());
}

#[test]
fn a_failed_command_leaves_nothing_half_written() {
    let dir = scratch("conventions-nothing-written");
    // A half stack of 29 plies is too thick for thin-plate theory: refused, and no folder.
    let thick = vec!["0"; 29].join(",");
    let out = dir.join("sweep");
    let o = towsteer(&["sweep", "--layup", &thick, "--out", path(&out)]);
    let e = refused(&o);
    assert!(e.contains("thickness over chord"), "{e}");
    assert!(!out.exists(), "a failed sweep left {}", out.display());
    // The files of a sweep are written together, or not at all: one that cannot be written
    // (a directory in its place) takes the others back.
    let out = dir.join("blocked");
    std::fs::create_dir_all(out.join("vg.svg")).unwrap();
    let o = towsteer(&["sweep", "--v-max", "20", "--out", path(&out)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!out.join("sweep.csv").exists(), "sweep.csv left behind");
}

#[test]
fn a_plugin_directory_names_the_libraries_it_does_not_load() {
    let dir = scratch("conventions-plugin-dir");
    std::fs::write(dir.join("libmyplugin.so"), b"not loaded").unwrap();
    std::fs::write(dir.join("notes.txt"), b"not a library").unwrap();
    let o = towsteer(&["plugins", "--plugin-dir", path(&dir)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("note: --plugin-dir")
            && e.contains("libmyplugin.so")
            && e.contains("libtowsteer_plugin_NAME.so")
            && !e.contains("notes.txt"),
        "{e}"
    );
    // Without such a library, no note.
    let clean = scratch("conventions-plugin-dir-clean");
    let o = towsteer(&["plugins", "--plugin-dir", path(&clean)]);
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
}

/// `script` runs a command on a pseudo-terminal (util-linux); without it the test skips with a
/// note, or fails when `CI` is set.
fn on_a_terminal(command: &str) -> Option<String> {
    let found = Command::new("script")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var_os("CI").is_none(),
            "script (util-linux) is required when CI is set"
        );
        eprintln!("\n*** SKIPPED: progress bars on a terminal: `script` not found ***\n");
        return None;
    }
    let o = Command::new("script")
        .args(["-qec", command, "/dev/null"])
        .env_remove("TOWSTEER_PLUGIN_PATH")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    Some(String::from_utf8_lossy(&o.stdout).into_owned())
}

#[test]
fn long_commands_show_progress_on_a_terminal_only() {
    let exe = env!("CARGO_BIN_EXE_towsteer");
    let dir = scratch("conventions-progress");
    let cases = [
        (format!("{exe} robust --samples 600 --terms 6"), "designs"),
        (
            format!(
                "{exe} pareto --pop 4 --gens 2 --samples 2 --terms 6 --out {}",
                path(&dir.join("front"))
            ),
            "generations",
        ),
        (
            format!("{exe} lp-optimise --stations 2 --terms 6"),
            "generations",
        ),
    ];
    for (command, unit) in &cases {
        let Some(screen) = on_a_terminal(command) else {
            return;
        };
        assert!(
            screen.contains(&format!(" {unit}, ")) && screen.contains("elapsed"),
            "{command}: no progress bar in {screen}"
        );
        // Piped: no bar.
        let words: Vec<&str> = command.split_whitespace().collect();
        let o = Command::new(words[0]).args(&words[1..]).output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(!stderr(&o).contains("elapsed"), "{}", stderr(&o));
    }
    let batch = dir.join("b.jsonl");
    let lines: String = (0..120)
        .map(|k| format!("{{\"layup\":[0,-45,45],\"t0\":{k},\"terms\":3}}\n"))
        .collect();
    std::fs::write(&batch, lines).unwrap();
    let Some(screen) = on_a_terminal(&format!(
        "{exe} analyse --batch {} --json --no-margins",
        path(&batch)
    )) else {
        return;
    };
    assert!(screen.contains(" designs, "), "{screen}");
}
