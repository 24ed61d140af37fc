//! Issue 31, item 2: one settings file and a flag for every setting, accepted by every command
//! (`--settings FILE`, flags over it), written back by `towsteer settings --print`, recorded
//! whole in every JSON report so that `--settings report.json` reruns it to the same numbers;
//! strategy parameters as NAME:KEY=VALUE; a flag a command does not use is an error naming it.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

use crate::common::scratch;

fn towsteer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .args(args)
        .env_remove("TOWSTEER_PLUGIN_PATH")
        .output()
        .expect("the binary runs")
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn json(o: &Output) -> Value {
    serde_json::from_str(ok(o).trim()).expect("JSON")
}

fn err(o: &Output) -> String {
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every setting away from its default (a plate of another material, span and air, at M = 8),
/// as a settings file and as flags.
const FILE: &str = "\
layup = [0.0, -45.0, 45.0]
t0 = -10.0
t1 = 50.0
aero = \"quasi-steady\"
span = 0.32
chord = 0.08
ply_thickness = 0.00014
e1 = 1.2e11
e2 = 8.5e9
g12 = 5.2e9
nu12 = 0.3
density = 1600.0
air_density = 1.1
lift_slope = 6.0
tip_loss_exponent = 2.5
eccentricity = 0.2
pitch_damping = -1.0
terms = 8
gauss_points = 48
v_max = 120.0
damping_required = 0.005
";

const FLAGS: &[&str] = &[
    "--layup",
    "0,-45,45",
    "--t0",
    "-10",
    "--t1",
    "50",
    "--aero",
    "quasi-steady",
    "--span",
    "0.32",
    "--chord",
    "0.08",
    "--ply-thickness",
    "0.00014",
    "--e1",
    "1.2e11",
    "--e2",
    "8.5e9",
    "--g12",
    "5.2e9",
    "--nu12",
    "0.3",
    "--density",
    "1600",
    "--air-density",
    "1.1",
    "--lift-slope",
    "6",
    "--tip-loss-exponent",
    "2.5",
    "--eccentricity",
    "0.2",
    "--pitch-damping",
    "-1",
    "--terms",
    "8",
    "--gauss-points",
    "48",
    "--v-max",
    "120",
    "--damping-required",
    "0.005",
];

/// The keys of the file, as TOML values read into JSON.
fn file_values() -> serde_json::Map<String, Value> {
    let table: toml::Table = toml::from_str(FILE).unwrap();
    match serde_json::to_value(table).unwrap() {
        Value::Object(m) => m,
        _ => unreachable!(),
    }
}

#[test]
fn a_settings_file_and_the_flags_set_every_setting_alike() {
    let dir = scratch("settings-every");
    let file = dir.join("plate.toml");
    std::fs::write(&file, FILE).unwrap();
    let from_file = json(&towsteer(&["analyse", "--settings", path(&file), "--json"]));
    let from_flags = json(&towsteer(&[&["analyse", "--json"], FLAGS].concat()));
    // The same numbers, and the report records every setting as given.
    assert_eq!(from_file, from_flags);
    for (k, v) in file_values() {
        assert_eq!(
            from_file["settings"][&k].as_f64(),
            v.as_f64(),
            "{k}: {}",
            from_file["settings"]
        );
    }
    assert_eq!(
        from_file["settings"]["layup"],
        serde_json::json!([0.0, -45.0, 45.0])
    );
    assert_eq!(from_file["terms"], 8);
    // Not the default plate's numbers (31.149 m/s for C1 straight).
    let vf = from_file["flutter_speed"].as_f64().unwrap();
    let default = json(&towsteer(&[
        "analyse", "--t0", "-10", "--t1", "50", "--json",
    ]));
    assert_ne!(Some(vf), default["flutter_speed"].as_f64());
    // A flag overrides the file.
    let over = json(&towsteer(&[
        "analyse",
        "--settings",
        path(&file),
        "--terms",
        "6",
        "--json",
    ]));
    assert_eq!(over["settings"]["terms"], 6);
    assert_eq!(over["settings"]["air_density"], 1.1);
}

#[test]
fn every_command_takes_the_settings_file() {
    let dir = scratch("settings-commands");
    let file = dir.join("plate.toml");
    std::fs::write(&file, FILE).unwrap();
    let f = path(&file);
    // The model settings every command records (the tow angles only where it uses them).
    let model: Vec<(String, Value)> = file_values()
        .into_iter()
        .filter(|(k, _)| k != "t0" && k != "t1")
        .collect();
    let check = |what: &str, v: &Value| {
        for (k, want) in &model {
            let got = &v["settings"][k];
            let same = match (got.as_f64(), want.as_f64()) {
                (Some(a), Some(b)) => a == b,
                _ => got == want,
            };
            assert!(same, "{what}: {k} = {got}, want {want}");
        }
    };
    let sweep = dir.join("sweep");
    check(
        "sweep",
        &json(&towsteer(&[
            "sweep",
            "--settings",
            f,
            "--step",
            "2",
            "--out",
            path(&sweep),
            "--json",
        ])),
    );
    check(
        "robust",
        &json(&towsteer(&[
            "robust",
            "--settings",
            f,
            "--samples",
            "4",
            "--json",
        ])),
    );
    check(
        "optimise",
        &json(&towsteer(&[
            "optimise",
            "--settings",
            f,
            "--pop",
            "4",
            "--gens",
            "1",
            "--json",
        ])),
    );
    let front = dir.join("front");
    check(
        "pareto",
        &json(&towsteer(&[
            "pareto",
            "--settings",
            f,
            "--pop",
            "4",
            "--gens",
            "1",
            "--samples",
            "2",
            "--out",
            path(&front),
            "--json",
        ])),
    );
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(front.join("front.json")).unwrap()).unwrap();
    check("pareto's front.json", &written);
    let o = towsteer(&["lp-optimise", "--settings", f, "--stations", "2", "--json"]);
    check("lp-optimise", &serde_json::from_str(&ok(&o)).unwrap());
    let printed = ok(&towsteer(&["settings", "--print", "--settings", f]));
    let back: toml::Table = toml::from_str(&printed).unwrap();
    for (k, want) in file_values() {
        assert_eq!(
            serde_json::to_value(&back[&k]).unwrap().as_f64(),
            want.as_f64(),
            "settings --print: {k}"
        );
    }
    // reproduce reads the file too (its study is long: a bad value in the file shows it).
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "terms = 8\nv_max = 1e300\n").unwrap();
    let e = err(&towsteer(&["reproduce", "--settings", path(&bad)]));
    assert!(
        e.contains(&format!(
            "v_max ({} line 2) must lie in [0.1, 400], got 1e300",
            path(&bad)
        )),
        "{e}"
    );
}

#[test]
fn a_report_reruns_from_itself_to_the_same_numbers() {
    let dir = scratch("settings-rerun");
    let args = [
        "--layup",
        "0,-45,45",
        "--t0",
        "-13.84",
        "--t1",
        "62.83",
        "--air-density",
        "1.0",
        "--damping-required",
        "0.01",
        "--terms",
        "10",
    ];
    let first = ok(&towsteer(&[&["analyse", "--json"], &args[..]].concat()));
    let report = dir.join("report.json");
    std::fs::write(&report, &first).unwrap();
    let again = ok(&towsteer(&[
        "analyse",
        "--settings",
        path(&report),
        "--json",
    ]));
    assert_eq!(again, first, "a rerun gives the same bytes");
    // A study's report: the same settings and options give the same JSON.
    let study = ["--samples", "6", "--seed", "4", "--json"];
    let first = ok(&towsteer(&[&["robust"], &args[..], &study[..]].concat()));
    std::fs::write(&report, &first).unwrap();
    let again = ok(&towsteer(
        &[&["robust", "--settings", path(&report)], &study[..]].concat(),
    ));
    assert_eq!(again, first);
}

#[test]
fn settings_print_writes_every_setting_with_its_flag() {
    let text = ok(&towsteer(&["settings", "--print"]));
    for key in [
        "layup",
        "t0",
        "t1",
        "aero",
        "span",
        "chord",
        "ply_thickness",
        "e1",
        "e2",
        "g12",
        "nu12",
        "density",
        "air_density",
        "terms",
        "v_max",
        "damping_required",
    ] {
        assert!(
            text.lines().any(|l| l.starts_with(&format!("{key} = "))),
            "{key} missing:\n{text}"
        );
    }
    assert!(text.contains("# --v-max: Analysis ceiling"), "{text}");
    // What it prints, read back, prints the same.
    let dir = scratch("settings-print");
    let file = dir.join("s.toml");
    std::fs::write(&file, &text).unwrap();
    let again = ok(&towsteer(&[
        "settings",
        "--print",
        "--settings",
        path(&file),
    ]));
    let strip = |t: &str| -> Vec<String> {
        t.lines()
            .map(|l| l.split(" # ").next().unwrap_or("").trim_end().to_string())
            .collect()
    };
    assert_eq!(strip(&again), strip(&text));
    let e = err(&towsteer(&["settings"]));
    assert!(e.contains("--print"), "{e}");
}

#[test]
fn settings_file_errors_name_the_field_the_line_and_the_range() {
    let dir = scratch("settings-errors");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let cases = [
        (
            write("frac.toml", "v_max = 60.0\nterms = 12.5\n"),
            "terms ({} line 2) must be a whole number in [1, 20], got 12.5".to_string(),
        ),
        (
            write("neg.toml", "\nterms = -1\n"),
            "terms ({} line 2) must be a whole number in [1, 20], got -1".to_string(),
        ),
        (
            write("big.toml", "terms = 1000000\n"),
            "terms ({} line 1) must lie in [1, 20], got 1000000".to_string(),
        ),
        (
            write("unknown.toml", "wingspan = 3.0\n"),
            "unknown setting wingspan ({} line 1)".to_string(),
        ),
        (
            write("kind.toml", "# a plate\nv_max = \"fast\"\n"),
            "v_max ({} line 2) must be a number in [0.1, 400], got \"fast\"".to_string(),
        ),
        (
            write("table.toml", "[plate]\nspan = 0.3\n"),
            "[plate] is a table".to_string(),
        ),
        (write("syntax.toml", "v_max = = 3\n"), "line 1".to_string()),
    ];
    for (file, want) in cases {
        let e = err(&towsteer(&["analyse", "--settings", path(&file)]));
        let want = want.replace("{}", path(&file));
        assert!(
            e.contains(&want),
            "{}: want '{want}' in {e}",
            file.display()
        );
    }
    let e = err(&towsteer(&["analyse", "--settings", "/nonexistent/s.toml"]));
    assert!(
        e.contains("cannot read --settings /nonexistent/s.toml"),
        "{e}"
    );
}

#[test]
fn a_flag_a_command_does_not_use_is_an_error_naming_it() {
    for (args, named) in [
        (
            &["optimise", "--t0", "5", "--pop", "4", "--gens", "0"][..],
            "--t0",
        ),
        (&["pareto", "--t1", "5", "--out", "unused"][..], "--t1"),
        (
            &["pareto", "--t0", "1", "--t1", "5", "--out", "unused"][..],
            "--t0, --t1",
        ),
        (&["lp-optimise", "--t0", "5"][..], "--t0"),
        (&["reproduce", "--layup", "0"][..], "--layup"),
        (&["reproduce", "--aero", "unsteady"][..], "--aero"),
        (
            &["analyse", "--section", "goland", "--span", "0.5"][..],
            "--span",
        ),
        (&["analyse", "--section", "goland", "--t0", "3"][..], "--t0"),
    ] {
        let e = err(&towsteer(args));
        assert!(
            e.contains(&format!("does not use {named}")),
            "{args:?}: {e}"
        );
    }
    // What --section does take: --aero and --v-max (the section's ceiling).
    let v = json(&towsteer(&[
        "analyse",
        "--section",
        "goland",
        "--v-max",
        "100",
        "--json",
    ]));
    assert_eq!(v["section"]["v_max"], 100.0);
    assert!(v["flutter_speed"].is_null(), "{v}");
}

#[test]
fn strategy_parameters_are_given_as_name_key_value() {
    let o = towsteer(&[
        "optimise",
        "--objective",
        "reliability:required_speed=35",
        "--samples",
        "4",
        "--pop",
        "4",
        "--gens",
        "1",
        "--json",
    ]);
    let v = json(&o);
    assert_eq!(v["objective"], "reliability:required_speed=35");
    // A reliability in [0, 1].
    let r = v["objective_value"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&r), "{v}");
    let e = err(&towsteer(&[
        "optimise",
        "--objective",
        "reliability:required_speed",
        "--samples",
        "4",
    ]));
    assert!(e.contains("NAME:KEY=VALUE"), "{e}");
    let e = err(&towsteer(&[
        "optimise",
        "--objective",
        "reliability:speed=35",
        "--samples",
        "4",
    ]));
    assert!(e.contains("unknown parameter 'speed'"), "{e}");
    let listed = ok(&towsteer(&["plugins"]));
    assert!(
        listed.contains("use: --objective reliability:required_speed=VALUE")
            && listed.contains("use: --sampler monte-carlo:rounds=")
            && listed.contains("NAME:KEY=VALUE"),
        "{listed}"
    );
}
