//! Bounded fuzzing of the checkpoint reader (issue 18, "In CI"): DE and GDE3 runs resume from
//! checkpoints mutated at random, at the byte level (the digest then fails) and in their fields
//! with the digest recomputed (so that the field checks themselves are exercised). Every resume
//! must end, within a time limit, in a result or an error: never a panic, never a hang.
//!
//! `TOWSTEER_FUZZ_CASES` sets the mutations per run (default [`CASES`]; `.ci/run` raises it);
//! the seed is fixed, so a failure reproduces, and a failing mutation becomes a case of
//! `checkpoints.rs`.

use std::path::Path;
use std::sync::mpsc;
use std::time::Duration;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;
use towsteer_optim::checkpoint;
use towsteer_optim::de::{self, Checkpointing};
use towsteer_optim::pareto;
use towsteer_optim::OptimError;

use crate::checkpoints::{sphere, TwoObjectives, DE, GDE3};

/// Mutations per checkpoint kind when `TOWSTEER_FUZZ_CASES` is not set.
const CASES: usize = 150;

/// Longest a resume may take before it counts as a hang.
const LIMIT: Duration = Duration::from_secs(30);

fn cases() -> usize {
    std::env::var("TOWSTEER_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(CASES)
}

/// A random JSON value: numbers at the edges of f64 and u64, strings, nulls, booleans, and
/// arrays and objects of random length and depth.
fn random_value(rng: &mut ChaCha8Rng, depth: u32) -> Value {
    match rng.random_range(0..10) {
        0 => Value::Null,
        1 => Value::Bool(rng.random()),
        2 => Value::from(u64::MAX - rng.random_range(0..3)),
        3 => Value::from(-rng.random_range(0..1_000_000_i64)),
        4 => Value::from([0.0, -0.0, 1e308, -1e308, 5e-324, 1e-300][rng.random_range(0..6)]),
        5 => Value::from(rng.random_range(-1e3..1e3)),
        6 => Value::from(["", "x", "NaN", "inf", "0", "{}"][rng.random_range(0..6)]),
        7 if depth < 3 => {
            let n = [0, 1, 2, 3, 7, 40][rng.random_range(0..6)];
            Value::Array((0..n).map(|_| random_value(rng, depth + 1)).collect())
        }
        8 if depth < 3 => {
            let mut m = serde_json::Map::new();
            m.insert("a".into(), random_value(rng, depth + 1));
            Value::Object(m)
        }
        _ => Value::from(rng.random_range(0..100)),
    }
}

/// Every path (as pointers) to a node of `v`.
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                pointers(x, format!("{at}/{i}"), out);
            }
        }
        Value::Object(m) => {
            for (k, x) in m {
                pointers(x, format!("{at}/{k}"), out);
            }
        }
        _ => {}
    }
}

/// One mutation of a checkpoint file's bytes: a structured one on the state with the digest
/// recomputed (two cases in three), else a byte-level one.
fn mutate(good: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    if rng.random_range(0..3) > 0 {
        let mut v: Value = serde_json::from_slice(good).unwrap();
        let mut all = Vec::new();
        pointers(&v["state"], String::new(), &mut all);
        for _ in 0..rng.random_range(1..=3) {
            let at = all[rng.random_range(0..all.len())].clone();
            let replacement = random_value(rng, 0);
            if let Some(node) = v["state"].pointer_mut(&at) {
                match (node.as_array_mut(), rng.random_range(0..3)) {
                    (Some(items), 0) if !items.is_empty() => {
                        let i = rng.random_range(0..items.len());
                        items.remove(i);
                    }
                    (Some(items), 1) => items.push(replacement),
                    _ => *node = replacement,
                }
            }
        }
        let body = serde_json::to_vec(&v["state"]).unwrap();
        v["digest"] = Value::from(format!("{:016x}", checkpoint::fnv1a64(&body)));
        return serde_json::to_vec(&v).unwrap();
    }
    let mut bytes = good.to_vec();
    match rng.random_range(0..4) {
        0 => bytes.truncate(rng.random_range(0..bytes.len())),
        1 => {
            for _ in 0..rng.random_range(1..8) {
                let i = rng.random_range(0..bytes.len());
                bytes[i] ^= 1 << rng.random_range(0..8);
            }
        }
        2 => {
            let i = rng.random_range(0..bytes.len());
            bytes.insert(i, rng.random());
        }
        _ => {
            let i = rng.random_range(0..bytes.len());
            let n = rng.random_range(1..64).min(bytes.len() - i);
            bytes.drain(i..i + n);
        }
    }
    bytes
}

/// Runs `resume` on another thread: it must return (a result or an error) within [`LIMIT`]
/// and must not panic.
fn bounded(what: String, resume: impl FnOnce() -> Result<(), OptimError> + Send + 'static) {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(resume));
        let _ = tx.send(outcome.is_ok());
    });
    match rx.recv_timeout(LIMIT) {
        Ok(true) => {}
        Ok(false) => panic!("{what}: the resume panicked"),
        Err(_) => panic!("{what}: the resume did not end within {LIMIT:?}"),
    }
}

fn fuzz(kind: &str, make: fn(&Path), resume: fn(&Path) -> Result<(), OptimError>) {
    let dir = std::env::temp_dir().join(format!("towsteer-fuzz-{kind}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("checkpoint.json");
    make(&path);
    let good = std::fs::read(&path).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0x00f0_2218);
    let (mut accepted, mut refused) = (0, 0);
    for case in 0..cases() {
        let bytes = mutate(&good, &mut rng);
        let file = dir.join(format!("case-{case}.json"));
        std::fs::write(&file, &bytes).unwrap();
        let (tx, rx) = mpsc::channel();
        let f = file.clone();
        bounded(
            format!("{kind} case {case} ({})", file.display()),
            move || {
                let r = resume(&f);
                let _ = tx.send(r.is_ok());
                Ok(())
            },
        );
        if rx.recv().unwrap() {
            accepted += 1;
        } else {
            refused += 1;
        }
        let _ = std::fs::remove_file(&file);
    }
    eprintln!("fuzzed {kind} checkpoints: {accepted} resumed, {refused} refused, no panic or hang");
    assert!(
        refused > 0,
        "no mutation was refused: the fuzzer is not reaching the checks"
    );
}

#[test]
fn mutated_de_checkpoints_resume_or_fail_cleanly() {
    fuzz(
        "de",
        |path| {
            let ck = Checkpointing {
                path,
                resume: false,
                fingerprint: "sphere",
            };
            de::run(&sphere(), &DE, Some(ck), &mut |g, _, _| g < 3).unwrap();
        },
        |path| {
            let ck = Checkpointing {
                path,
                resume: true,
                fingerprint: "sphere",
            };
            de::run(&sphere(), &DE, Some(ck), &mut |_, _, _| true).map(|_| ())
        },
    );
}

#[test]
fn mutated_pareto_checkpoints_resume_or_fail_cleanly() {
    fuzz(
        "pareto",
        |path| {
            let ck = Checkpointing {
                path,
                resume: false,
                fingerprint: "two",
            };
            pareto::run(&TwoObjectives, &GDE3, Some(ck), &mut |g, _, _| g < 2).unwrap();
        },
        |path| {
            let ck = Checkpointing {
                path,
                resume: true,
                fingerprint: "two",
            };
            pareto::run(&TwoObjectives, &GDE3, Some(ck), &mut |_, _, _| true).map(|_| ())
        },
    );
}
