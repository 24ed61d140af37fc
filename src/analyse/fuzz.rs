//! Bounded fuzzing of the batch reader (issue 18, "In CI"): seed lines of every shape the batch
//! accepts, mutated at random (bytes flipped, inserted, deleted; keys and values replaced by
//! edge cases), run through [`batch_to`](super::batch_to) as one batch. Whatever the input, the
//! batch must answer every non-empty line in order, with a report or an error naming the line,
//! count its failures, and never panic.
//!
//! `TOWSTEER_FUZZ_LINES` sets the mutated lines (default [`LINES`]; `.ci/run` raises it); the
//! seed is fixed, so a failure reproduces; a failing line becomes a case of the unit tests.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

use crate::analysis::LineAnalyser;
use crate::settings::Document;

/// Mutated lines when `TOWSTEER_FUZZ_LINES` is not set.
const LINES: usize = 200;

/// Lines the batch accepts, the corpus the mutations start from.
const SEEDS: &[&str] = &[
    r#"{"layup":[0,-45,45],"t0":-13.84,"t1":62.83}"#,
    r#"{"layup":[0,-45,45],"t0":-13.84,"t1":62.83,"terms":8,"v_max":120}"#,
    r#"{"layup":[30],"t0":10,"t1":-20,"span":0.5,"chord":0.1,"air_density":0.9}"#,
    r#"{"layup":[0,90],"t0":45,"terms":6}"#,
    r#"{"layup":[45,-45,0,90],"damping_required":0.01,"eccentricity":0.1,"pitch_damping":-1.5}"#,
    r#"{"layup":[10,20,30],"e1":1.2e11,"e2":8e9,"g12":5e9,"nu12":0.3,"density":1600}"#,
];

/// Replacement values: edge cases of JSON numbers and types.
const EDGES: &[&str] = &[
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1e-320",
    "NaN",
    "Infinity",
    "null",
    "true",
    "\"12\"",
    "[]",
    "{}",
    "[[]]",
    "18446744073709551616",
    "-1",
    "1e999",
    "\"\\u0000\"",
    "[1,2,3]",
    "[0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0]",
];

const KEYS: &[&str] = &[
    "layup",
    "t0",
    "t1",
    "terms",
    "chord_terms",
    "v_max",
    "span",
    "chord",
    "air_density",
    "ply_tow",
    "gauss_points",
    "damping_required",
    "e1",
    "nu12",
    "layup ",
    "T0",
    "",
    "\u{feff}t0",
];

fn lines() -> usize {
    std::env::var("TOWSTEER_FUZZ_LINES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(LINES)
}

fn mutate(line: &str, rng: &mut ChaCha8Rng) -> String {
    match rng.random_range(0..9) {
        // Unmutated but for the tow angles: analyses interleaved with the refusals.
        6..=8 => {
            let mut v: Value = serde_json::from_str(line).expect("seed lines are JSON");
            v["t0"] = Value::from(rng.random_range(-90.0..=90.0));
            v["t1"] = Value::from(rng.random_range(-90.0..=90.0));
            v.to_string()
        }
        // A key set to an edge case or to a number of either sign and any magnitude (a
        // duplicate key when the text cannot be parsed as a value).
        0 | 1 => {
            let key = KEYS[rng.random_range(0..KEYS.len())];
            let text = EDGES[rng.random_range(0..EDGES.len())];
            let value = if rng.random() {
                Some(Value::from(
                    rng.random_range(-3.0..3.0) * 10f64.powi(rng.random_range(-3..4)),
                ))
            } else {
                serde_json::from_str(text).ok()
            };
            let mut v: Value = serde_json::from_str(line).expect("seed lines are JSON");
            match value {
                Some(value) => {
                    v[key] = value;
                    v.to_string()
                }
                None => format!("{},\"{key}\":{text}}}", line.trim_end_matches('}')),
            }
        }
        // Bytes flipped, inserted or deleted (kept as UTF-8 when they can be).
        2 | 3 => {
            let mut bytes = line.as_bytes().to_vec();
            for _ in 0..rng.random_range(1..4) {
                let i = rng.random_range(0..bytes.len());
                match rng.random_range(0..3) {
                    0 => bytes[i] ^= 1 << rng.random_range(0..7),
                    1 => bytes.insert(i, b"{}[],:\"0e-9 \t"[rng.random_range(0..13)]),
                    _ => {
                        bytes.remove(i);
                    }
                }
                if bytes.is_empty() {
                    break;
                }
            }
            String::from_utf8_lossy(&bytes).replace(['\n', '\r'], " ")
        }
        // Truncated.
        4 => line[..rng.random_range(0..line.len())].to_string(),
        // Two lines run together, or a duplicate key.
        _ => {
            if rng.random() {
                format!("{line}{line}")
            } else {
                line.replacen("\"layup\"", "\"t0\":1,\"t0\"", 1)
            }
        }
    }
}

#[test]
fn mutated_batch_lines_are_answered_in_order_without_panics() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xba7c_0018);
    let mut text = String::new();
    for _ in 0..lines() {
        let seed = SEEDS[rng.random_range(0..SEEDS.len())];
        text += &mutate(seed, &mut rng);
        text.push('\n');
    }
    // The lines batch_to answers: the non-empty ones after trimming
    // (a line of only a byte-order mark is empty).
    let expected: Vec<usize> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().trim_start_matches('\u{feff}').trim().is_empty())
        .map(|(i, _)| i + 1)
        .collect();
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let analyser = LineAnalyser::new(Document::default(), true);
    let bad = super::batch_to(&text, &analyser, &mut out, &mut err, false);
    let out = String::from_utf8(out).expect("UTF-8 output");
    let answers: Vec<Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).expect("every output line is JSON"))
        .collect();
    assert_eq!(answers.len(), expected.len(), "one answer per line");
    let mut errors = 0;
    for (answer, line) in answers.iter().zip(&expected) {
        if let Some(msg) = answer.get("error") {
            errors += 1;
            assert_eq!(answer["line"], *line, "an error names its line");
            assert!(msg.as_str().is_some_and(|m| !m.is_empty()));
        } else {
            assert!(answer.get("natural_frequencies_hz").is_some(), "{answer}");
        }
    }
    assert_eq!(bad, errors);
    assert!(
        errors > 0 && errors < expected.len(),
        "{errors} of {}",
        expected.len()
    );
    eprintln!(
        "fuzzed batch: {} lines, {} analysed, {errors} refused, no panic",
        expected.len(),
        expected.len() - errors
    );
}
