//! `analyse --aero quasi-steady|unsteady` and `--section goland|FILE.json` (issue 15,
//! docs/model.md section 12).

use std::process::{Command, Output};

use serde_json::Value;

fn towsteer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> Value {
    let o = towsteer(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON")
}

/// The Goland wing from the command line: unsteady 137.335 m/s at 69.35 rad/s (published 137 and
/// 70.7), quasi-steady 105.32 m/s; a section file overrides the Goland values it names and a bad
/// value is rejected with its range.
#[test]
fn analyse_a_wing_section_under_both_models() {
    let u = json(&[
        "analyse",
        "--section",
        "goland",
        "--aero",
        "unsteady",
        "--json",
    ]);
    assert_eq!(u["aero_model"], "unsteady");
    assert!(
        (u["flutter_speed"].as_f64().unwrap() - 137.335).abs() < 5e-3,
        "{u}"
    );
    assert!((u["flutter_frequency_rad_s"].as_f64().unwrap() - 69.346).abs() < 5e-3);
    let q = json(&["analyse", "--section", "goland", "--json"]);
    assert_eq!(q["aero_model"], "quasi-steady");
    assert!(
        (q["flutter_speed"].as_f64().unwrap() - 105.32).abs() < 0.01,
        "{q}"
    );
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let file = dir.join("section-stiff.json");
    std::fs::write(&file, r#"{"torsional_stiffness": 2.0e6}"#).unwrap();
    let stiff = json(&["analyse", "--section", file.to_str().unwrap(), "--json"]);
    assert_eq!(stiff["section"]["torsional_stiffness"], 2.0e6);
    assert_eq!(stiff["section"]["chord"], 1.8288);
    let bad = dir.join("section-bad.json");
    std::fs::write(&bad, r#"{"elastic_axis": 1.5}"#).unwrap();
    let o = towsteer(&["analyse", "--section", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("elastic_axis must lie in [0, 1], got 1.5"));
}

/// The plate under the unsteady model: C1 at 36.784 m/s; the default report carries no
/// aero_model field (unchanged), the unsteady one does, without margins; a bad model name is
/// rejected with the accepted ones.
#[test]
fn analyse_the_plate_under_the_unsteady_model() {
    let u = json(&["analyse", "--aero", "unsteady", "--json"]);
    assert_eq!(u["aero_model"], "unsteady");
    assert!(
        (u["flutter_speed"].as_f64().unwrap() - 36.784).abs() < 2e-3,
        "{u}"
    );
    assert!(u.get("hump_margin").is_none());
    let q = json(&["analyse", "--json", "--no-margins"]);
    assert!(q.get("aero_model").is_none());
    assert!((q["flutter_speed"].as_f64().unwrap() - 31.149).abs() < 2e-3);
    let o = towsteer(&["analyse", "--aero", "steady"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("quasi-steady or unsteady"));
}
