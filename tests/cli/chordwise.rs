//! `--chord-terms N` (issue 34, docs/model.md section 15): N = 2 is the paper's chordwise-rigid
//! plate, so the flag at 2 changes nothing any command prints; more terms add chordwise bending
//! to every command; a count outside [2, 12] is refused with the flag and the range.

use serde_json::Value;

use crate::common::{scratch, towsteer};

fn json(args: &[&str]) -> Value {
    let o = towsteer(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("JSON")
}

/// The designs of the tests: the paper's C1 and C2, straight and at their optima, the soft
/// [90]s and [45]s plates (which warn), [0]s, and a steered laminate of no particular meaning.
const DESIGNS: [&[&str]; 8] = [
    &[],
    &["--t0", "-13.84", "--t1", "62.83"],
    &["--layup", "-45,45,45"],
    &["--layup", "-45,45,45", "--t0", "-12", "--t1", "13.69"],
    &["--layup", "0"],
    &["--layup", "90"],
    &["--layup", "45"],
    &[
        "--layup",
        "30,-60,10",
        "--t0",
        "20",
        "--t1",
        "-40",
        "--terms",
        "16",
    ],
];

/// `analyse --chord-terms 2` prints what `analyse` prints, table and JSON, warnings included,
/// for every design of the tests; and the unsteady model likewise for C1.
#[test]
fn two_chord_terms_print_what_the_default_prints() {
    let mut runs: Vec<Vec<&str>> = Vec::new();
    for d in DESIGNS {
        for json in [false, true] {
            let mut args = vec!["analyse"];
            args.extend_from_slice(d);
            if json {
                args.push("--json");
            }
            runs.push(args);
        }
    }
    runs.push(vec!["analyse", "--aero", "unsteady"]);
    for args in runs {
        let default = towsteer(&args);
        let mut with = args.clone();
        with.extend(["--chord-terms", "2"]);
        let two = towsteer(&with);
        assert!(default.status.success(), "{args:?}");
        assert_eq!(default.stdout, two.stdout, "{args:?}");
        assert_eq!(default.stderr, two.stderr, "{args:?}");
        assert_eq!(default.status.code(), two.status.code(), "{args:?}");
    }
}

/// With chordwise bending every command answers with the flexible plate: C1 straight flutters
/// at 29.85 m/s and diverges at 49.4 m/s with eight chordwise terms (issue 34's independent
/// calculation, to 0.2 %; 31.15 and 75.6 chordwise rigid), and the report says N.
#[test]
fn chordwise_bending_reaches_every_command() {
    let near = |v: &Value, x: f64| (v.as_f64().expect("a number") / x - 1.0).abs() < 2e-3;
    let r = json(&["analyse", "--chord-terms", "8", "--json"]);
    assert_eq!(r["chord_terms"], 8);
    assert!(near(&r["flutter_speed"], 29.85), "{r}");
    assert!(near(&r["divergence_speed"], 49.4), "{r}");
    assert!(near(&r["natural_frequencies_hz"][0], 9.896), "{r}");
    let rigid = json(&["analyse", "--json"]);
    assert!(rigid.get("chord_terms").is_none(), "{rigid}");
    let table = towsteer(&["analyse", "--chord-terms", "8"]);
    assert!(String::from_utf8_lossy(&table.stdout).contains("(M = 12, N = 8)"));

    let dir = scratch("chordwise_commands");
    let out = dir.join("sweep");
    let o = towsteer(&[
        "sweep",
        "--chord-terms",
        "6",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("(36 branches)"),
        "6 x 12 = 72 coordinates, 36 pairs: {text}"
    );
    let csv = dir.join("sim.csv");
    let o = towsteer(&[
        "simulate",
        "--chord-terms",
        "6",
        "--airspeed",
        "20",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = json(&["robust", "--chord-terms", "6", "--samples", "8", "--json"]);
    assert!(r["mean"].as_f64().expect("mean") < 31.0, "{r}");
    let u = json(&[
        "analyse",
        "--chord-terms",
        "6",
        "--aero",
        "unsteady",
        "--json",
    ]);
    assert_eq!(u["chord_terms"], 6);
    assert!(u["instability_speed"].as_f64().is_some(), "{u}");
}

/// A chordwise count outside [2, 12] is refused, naming the flag, the value and the range, and
/// nothing is written.
#[test]
fn a_chordwise_count_outside_the_range_is_refused() {
    for bad in ["1", "13", "0"] {
        let o = towsteer(&["analyse", "--chord-terms", bad]);
        assert_eq!(o.status.code(), Some(1), "{bad}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            e.contains("--chord-terms") && e.contains("[2, 12]"),
            "{bad}: {e}"
        );
        assert!(o.stdout.is_empty());
    }
}
