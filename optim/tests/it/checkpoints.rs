//! Issue 18: resuming from a checkpoint that is malformed, forged or corrupted is an error that
//! names the problem (never a panic, never an endless loop), and the checkpoint writer refuses
//! targets that are not regular files and cleans up after a killed writer.

use std::path::{Path, PathBuf};

use serde_json::Value;
use towsteer_optim::checkpoint::{self, write_atomic};
use towsteer_optim::de::{self, Checkpointing};
use towsteer_optim::pareto::{self, ParetoOptions};
use towsteer_optim::problem::FnProblem;
use towsteer_optim::{DeOptions, OptimError, Problem};
use towsteer_plugin_api::Sense;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("towsteer-ck-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub(crate) fn sphere() -> FnProblem<fn(&[f64]) -> f64> {
    fn f(x: &[f64]) -> f64 {
        x.iter().map(|v| (v - 0.3) * (v - 0.3)).sum()
    }
    FnProblem::new(vec![(-1.0, 1.0); 3], f as fn(&[f64]) -> f64)
}

pub(crate) const DE: DeOptions = DeOptions {
    population: 8,
    generations: 6,
    f: 0.7,
    cr: 0.9,
    strategy: de::DeStrategy::Rand1Bin,
    bounds: de::BoundHandling::Reflect,
    jde: false,
    seed: 3,
};

/// The state inside a checkpoint file (the envelope's `state` if there is one).
fn state_of(v: &mut Value) -> &mut Value {
    if v.get("state").is_some() {
        &mut v["state"]
    } else {
        v
    }
}

/// Rewrites the checkpoint at `path` with `edit` applied to its state, with a digest that
/// matches the edited content (so that the fields themselves are what is checked).
fn rewrite(path: &Path, edit: &dyn Fn(&mut Value)) {
    let mut v: Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    edit(state_of(&mut v));
    if v.get("digest").is_some() {
        let body = serde_json::to_vec(&v["state"]).unwrap();
        v["digest"] = Value::from(format!("{:016x}", checkpoint::fnv1a64(&body)));
    }
    std::fs::write(path, serde_json::to_vec_pretty(&v).unwrap()).unwrap();
}

fn ck<'a>(path: &'a Path, fingerprint: &'a str) -> Checkpointing<'a> {
    Checkpointing {
        path,
        resume: true,
        fingerprint,
    }
}

/// A DE checkpoint after 3 generations, and a copy of it to restore between cases.
fn de_checkpoint(dir: &Path) -> (PathBuf, Vec<u8>) {
    let path = dir.join("de.json");
    let r = de::run(&sphere(), &DE, Some(ck(&path, "sphere")), &mut |g, _, _| {
        g < 3
    })
    .unwrap();
    assert!(!r.finished);
    let bytes = std::fs::read(&path).unwrap();
    (path, bytes)
}

fn assert_invalid(r: Result<impl std::fmt::Debug, OptimError>, what: &str, needle: &str) {
    match r {
        Err(OptimError::Checkpoint { message, .. }) => {
            assert!(message.contains(needle), "{what}: {message}")
        }
        other => panic!("{what}: resumed with {other:?}"),
    }
}

#[test]
fn malformed_de_checkpoints_are_errors_not_panics() {
    let dir = scratch("de-malformed");
    let (path, good) = de_checkpoint(&dir);
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "short population",
            Box::new(|s| {
                s["population"].as_array_mut().unwrap().pop();
            }),
            "population has 7 entries",
        ),
        (
            "long population",
            Box::new(|s| {
                let p = s["population"][0].clone();
                s["population"].as_array_mut().unwrap().push(p);
            }),
            "population has 9 entries",
        ),
        (
            "short values",
            Box::new(|s| {
                s["values"].as_array_mut().unwrap().pop();
            }),
            "values has 7 entries",
        ),
        (
            "long values",
            Box::new(|s| {
                s["values"].as_array_mut().unwrap().push(Value::Null);
            }),
            "values has 9 entries",
        ),
        (
            "short f",
            Box::new(|s| {
                s["f"].as_array_mut().unwrap().pop();
            }),
            "f has 7 entries",
        ),
        (
            "short cr",
            Box::new(|s| {
                s["cr"].as_array_mut().unwrap().clear();
            }),
            "cr has 0 entries",
        ),
        (
            "short point",
            Box::new(|s| {
                s["population"][2].as_array_mut().unwrap().pop();
            }),
            "2 coordinates",
        ),
        (
            "empty point",
            Box::new(|s| {
                s["population"][0] = Value::Array(vec![]);
            }),
            "0 coordinates",
        ),
        (
            "two values",
            Box::new(|s| {
                s["values"][1] = serde_json::json!([1.0, 2.0]);
            }),
            "2 objective values",
        ),
        (
            "empty values",
            Box::new(|s| {
                s["values"][1] = serde_json::json!([]);
            }),
            "0 objective values",
        ),
        (
            "short history",
            Box::new(|s| {
                s["history"].as_array_mut().unwrap().pop();
            }),
            "history has",
        ),
        (
            "out of bounds",
            Box::new(|s| {
                s["population"][4][1] = Value::from(500.0);
            }),
            "outside its bounds",
        ),
        (
            "wrapped evaluations",
            Box::new(|s| {
                s["evaluations"] = Value::from(u64::MAX);
            }),
            "evaluations is",
        ),
        (
            "huge generation",
            Box::new(|s| {
                s["generation"] = Value::from(u64::MAX);
            }),
            "generation",
        ),
        (
            "bad F",
            Box::new(|s| {
                s["f"][0] = Value::from(7.0);
            }),
            "F = 7",
        ),
    ];
    for (what, edit, needle) in cases {
        std::fs::write(&path, &good).unwrap();
        rewrite(&path, &*edit);
        let r = std::panic::catch_unwind(|| {
            de::run(&sphere(), &DE, Some(ck(&path, "sphere")), &mut |_, _, _| {
                true
            })
        });
        let r = r.unwrap_or_else(|_| panic!("{what}: resuming panicked"));
        assert_invalid(r, what, needle);
    }
    // The unedited checkpoint resumes to the uninterrupted result.
    std::fs::write(&path, &good).unwrap();
    let resumed = de::run(&sphere(), &DE, Some(ck(&path, "sphere")), &mut |_, _, _| {
        true
    })
    .unwrap();
    let whole = de::run(&sphere(), &DE, None, &mut |_, _, _| true).unwrap();
    assert_eq!(resumed, whole);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A forged objective value (a member recorded as better than anything evaluated) was
/// reported as the result; the best design is now re-evaluated on resume.
#[test]
fn a_forged_best_value_is_caught_by_re_evaluation() {
    let dir = scratch("de-forged");
    let (path, _) = de_checkpoint(&dir);
    rewrite(&path, &|s| s["values"][5] = serde_json::json!([-999.0]));
    let r = de::run(&sphere(), &DE, Some(ck(&path, "sphere")), &mut |_, _, _| {
        true
    });
    assert_invalid(r, "forged value", "evaluates to");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A changed byte without a matching digest is corruption.
#[test]
fn a_corrupted_checkpoint_fails_its_digest() {
    let dir = scratch("de-corrupt");
    let (path, good) = de_checkpoint(&dir);
    let text = String::from_utf8(good).unwrap();
    let at = text.find("\"evaluations\": ").unwrap() + "\"evaluations\": ".len();
    let mut bytes = text.into_bytes();
    bytes[at] = if bytes[at] == b'3' { b'4' } else { b'3' };
    std::fs::write(&path, &bytes).unwrap();
    let r = de::run(&sphere(), &DE, Some(ck(&path, "sphere")), &mut |_, _, _| {
        true
    });
    assert_invalid(r, "corrupted", "digest");
    std::fs::remove_dir_all(&dir).unwrap();
}

pub(crate) struct TwoObjectives;

impl Problem for TwoObjectives {
    fn bounds(&self) -> &[(f64, f64)] {
        &[(-90.0, 90.0); 2]
    }
    fn objectives(&self) -> Vec<(String, Sense)> {
        vec![("a".into(), Sense::Minimise), ("b".into(), Sense::Minimise)]
    }
    fn evaluate(&self, xs: &[Vec<f64>]) -> Result<Vec<Option<Vec<f64>>>, OptimError> {
        Ok(xs
            .iter()
            .map(|x| Some(vec![x[0] * x[0], (x[0] - 10.0).powi(2) + x[1].abs()]))
            .collect())
    }
}

pub(crate) const GDE3: ParetoOptions = ParetoOptions {
    population: 6,
    generations: 5,
    f: 0.5,
    cr: 0.9,
    seed: 2,
};

fn pareto_checkpoint(dir: &Path) -> PathBuf {
    let path = dir.join("pareto.json");
    pareto::run(
        &TwoObjectives,
        &GDE3,
        Some(ck(&path, "two")),
        &mut |g, _, _| g < 2,
    )
    .unwrap();
    path
}

/// A Pareto population under 4 looped forever in the choice of distinct members; a forged
/// archive point at T0 = 500 deg became the whole front.
#[test]
fn malformed_pareto_checkpoints_are_errors_not_loops() {
    let dir = scratch("pareto");
    let path = pareto_checkpoint(&dir);
    let good = std::fs::read(&path).unwrap();
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "population of 3",
            Box::new(|s| s["population"].as_array_mut().unwrap().truncate(3)),
            "population has 3",
        ),
        (
            "empty population",
            Box::new(|s| s["population"].as_array_mut().unwrap().clear()),
            "population has 0",
        ),
        (
            "forged archive point",
            Box::new(|s| {
                s["archive"]
                    .as_array_mut()
                    .unwrap()
                    .push(serde_json::json!([[500.0, 0.0], [-1.0, -1.0]]))
            }),
            "outside its bounds",
        ),
        (
            "wrapped evaluations",
            Box::new(|s| s["evaluations"] = Value::from(u64::MAX)),
            "evaluations is",
        ),
        (
            "short point",
            Box::new(|s| {
                s["population"][0][0].as_array_mut().unwrap().pop();
            }),
            "1 coordinates",
        ),
    ];
    for (what, edit, needle) in cases {
        std::fs::write(&path, &good).unwrap();
        rewrite(&path, &*edit);
        let (tx, rx) = std::sync::mpsc::channel();
        let p = path.clone();
        std::thread::spawn(move || {
            let r = std::panic::catch_unwind(|| {
                pareto::run(
                    &TwoObjectives,
                    &GDE3,
                    Some(ck(&p, "two")),
                    &mut |_, _, _| true,
                )
                .map(|r| r.front.len())
            });
            let _ = tx.send(r.map_err(|_| ()));
        });
        let r = rx
            .recv_timeout(std::time::Duration::from_secs(20))
            .unwrap_or_else(|_| panic!("{what}: resuming did not finish in 20 s"))
            .unwrap_or_else(|_| panic!("{what}: resuming panicked"));
        assert_invalid(r, what, needle);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Writes replaced a FIFO, a symlink or a device with a regular file; now they are refused
/// and left as they were.
#[cfg(unix)]
#[test]
fn the_writer_refuses_targets_that_are_not_regular_files() {
    let dir = scratch("targets");
    let fifo = dir.join("fifo");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let target = dir.join("elsewhere.json");
    std::fs::write(&target, b"keep").unwrap();
    let link = dir.join("link.json");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let sub = dir.join("sub");
    std::fs::create_dir(&sub).unwrap();
    let mut targets = vec![
        (fifo.clone(), "is a FIFO"),
        (link.clone(), "is a symbolic link"),
        (sub.clone(), "is a directory"),
    ];
    // A device node of our own (a copy of /dev/null's numbers; needs root): never a system
    // device, which a regression run as root would replace.
    let device = dir.join("device");
    let made = std::process::Command::new("mknod")
        .arg(&device)
        .args(["c", "1", "3"])
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if made {
        targets.push((device.clone(), "is a device"));
    }
    for (path, needle) in &targets {
        match write_atomic(path, b"{}") {
            Err(OptimError::Write { message, .. }) => {
                assert!(message.contains(needle), "{}: {message}", path.display())
            }
            other => panic!("{}: {other:?}", path.display()),
        }
    }
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read(&target).unwrap(), b"keep");
    // A regular file or an absent one is written.
    write_atomic(&target, b"new").unwrap();
    assert_eq!(std::fs::read(&target).unwrap(), b"new");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A writer killed between its write and its rename left `.NAME.tmp-PID` behind; the next
/// run removes the temporaries of writers that are gone.
#[test]
fn stale_temporaries_are_removed_on_start() {
    let dir = scratch("stale");
    let path = dir.join("de.json");
    // PIDs above the kernel's maximum (4194304) belong to no process.
    let stale = dir.join(".de.json.tmp-999999999");
    std::fs::write(&stale, b"half a checkpoint").unwrap();
    let other = dir.join(".other.json.tmp-999999999");
    std::fs::write(&other, b"not ours").unwrap();
    de::run(&sphere(), &DE, Some(ck(&path, "sphere")), &mut |g, _, _| {
        g < 1
    })
    .unwrap();
    assert!(!stale.exists(), "the stale temporary is still there");
    assert!(other.exists(), "a temporary of another file was removed");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A checkpoint that never ends (a device such as /dev/zero) is refused, not read until memory
/// runs out.
#[cfg(unix)]
#[test]
fn reads_are_bounded() {
    let e = checkpoint::read_bounded(Path::new("/dev/zero"), 1 << 20).unwrap_err();
    assert!(
        e.contains("not a regular file") || e.contains("device"),
        "{e}"
    );
    let dir = scratch("bounded");
    let big = dir.join("big");
    std::fs::write(&big, vec![b' '; 2000]).unwrap();
    let e = checkpoint::read_bounded(&big, 1000).unwrap_err();
    assert!(e.contains("larger than the limit of 1000 bytes"), "{e}");
    assert_eq!(checkpoint::read_bounded(&big, 2000).unwrap().len(), 2000);
    std::fs::remove_dir_all(&dir).unwrap();
}
