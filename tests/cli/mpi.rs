//! `--engine mpi` (issue 14): the same study on one process or on the ranks of an MPI job gives
//! the same bytes, and a run whose worker rank is killed resumes to the uninterrupted result.
//!
//! The mpirun tests are built with the cargo feature `mpi` only (`.ci/run` runs them with
//! `cargo test -p towsteer-cli --features mpi --test cli mpi`); they need `mpirun` (OpenMPI),
//! and skip with a note when it is missing, except when `CI` is set: then they fail.

use std::process::Command;

/// A binary built without the feature says which feature it lacks, with exit code 1 (a usage
/// error).
#[cfg(not(feature = "mpi"))]
#[test]
fn engine_mpi_without_the_feature_names_the_feature() {
    let o = Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .args(["--engine", "mpi", "optimise", "--pop", "4", "--gens", "0"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(o.stdout.is_empty());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("the cargo feature `mpi`")
            && err.contains("cargo build --release --features mpi"),
        "{err}"
    );
}

/// `--engine mpi` on a command that evaluates no batch is refused before MPI starts.
#[test]
fn engine_mpi_on_a_single_process_command_is_refused() {
    let o = Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .args(["--engine", "mpi", "sweep", "--out", "unused"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--engine mpi applies to optimise"), "{err}");
}

#[cfg(feature = "mpi")]
mod under_mpirun {
    use std::path::{Path, PathBuf};
    use std::process::{Command, Output, Stdio};
    use std::time::{Duration, Instant};

    use serde_json::Value;

    /// `mpirun`, or None (skip, with a note) outside CI.
    fn mpirun() -> Option<&'static str> {
        let found = Command::new("mpirun")
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success());
        if found {
            return Some("mpirun");
        }
        if std::env::var_os("CI").is_some() {
            panic!(
                "mpirun is required when CI is set (apt-get install openmpi-bin libopenmpi-dev)"
            );
        }
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "\n*** SKIPPED: the MPI engine's tests: mpirun not found. To run them: apt-get install openmpi-bin libopenmpi-dev (set CI=1 to make this an error). ***\n"
        );
        None
    }

    /// `mpirun -n N towsteer --engine mpi ARGS` (OpenMPI's `--oversubscribe`: more ranks than
    /// cores), as a command to run or spawn.
    fn mpi_command(mpirun: &str, ranks: usize, args: &[&str]) -> Command {
        let mut c = Command::new(mpirun);
        c.args(["-n", &ranks.to_string(), "--oversubscribe"])
            .arg(env!("CARGO_BIN_EXE_towsteer"))
            .args(["--engine", "mpi"])
            .args(args)
            .env_remove("TOWSTEER_PLUGIN_PATH")
            // OpenMPI refuses to run as root (CI runs as root) unless told twice.
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
        c
    }

    fn single(args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_towsteer"))
            .args(args)
            .env_remove("TOWSTEER_PLUGIN_PATH")
            .output()
            .unwrap()
    }

    fn ok(o: &Output) -> &[u8] {
        assert!(
            o.status.success(),
            "exit {:?}: {}",
            o.status,
            String::from_utf8_lossy(&o.stderr)
        );
        &o.stdout
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// `args` on 1, 2 and 3 ranks print the bytes the single-process rayon run prints; `files`
    /// in the `--out` directory (when given) are the same too.
    fn same_on_1_2_3_ranks(mpirun: &str, args: &[&str], out: Option<(&Path, &[&str])>) {
        let reference = single(args);
        let want = ok(&reference).to_vec();
        let files = |dir: &Path, names: &[&str]| -> Vec<Vec<u8>> {
            names
                .iter()
                .map(|n| std::fs::read(dir.join(n)).unwrap())
                .collect()
        };
        let want_files = out.map(|(dir, names)| files(dir, names));
        for ranks in [1, 2, 3] {
            if let Some((dir, _)) = out {
                std::fs::remove_dir_all(dir).unwrap();
            }
            let got = mpi_command(mpirun, ranks, args).output().unwrap();
            assert_eq!(
                ok(&got),
                &want[..],
                "{} on {ranks} ranks: {}",
                args[0],
                String::from_utf8_lossy(&got.stdout)
            );
            if let (Some((dir, names)), Some(want)) = (out, &want_files) {
                assert_eq!(
                    &files(dir, names),
                    want,
                    "{} files on {ranks} ranks",
                    args[0]
                );
            }
        }
    }

    /// Issue 14, item 3: optimise (per-ply, robust objective), robust and pareto give
    /// byte-identical JSON on 1, 2 and 3 ranks and in one process.
    #[test]
    fn studies_give_the_same_json_on_1_2_and_3_ranks_as_in_one_process() {
        let Some(mpirun) = mpirun() else { return };
        let t = std::time::Instant::now();
        same_on_1_2_3_ranks(
            mpirun,
            &[
                "optimise",
                "--pop",
                "8",
                "--gens",
                "3",
                "--per-ply",
                "--objective",
                "mean-effective",
                "--samples",
                "4",
                "--seed",
                "7",
                "--json",
            ],
            None,
        );
        same_on_1_2_3_ranks(
            mpirun,
            &[
                "robust",
                "--t0",
                "-13.84",
                "--t1",
                "62.83",
                "--samples",
                "40",
                "--seed",
                "2",
                "--json",
            ],
            None,
        );
        let dir = scratch("mpi-pareto");
        let d = dir.to_str().unwrap();
        same_on_1_2_3_ranks(
            mpirun,
            &[
                "pareto",
                "--pop",
                "6",
                "--gens",
                "2",
                "--samples",
                "8",
                "--seed",
                "4",
                "--out",
                d,
                "--json",
            ],
            Some((&dir, &["front.csv", "front.json", "pareto.svg"])),
        );
        eprintln!(
            "9 mpirun runs and 3 single runs in {:.1} s",
            t.elapsed().as_secs_f64()
        );
    }

    /// `analyse --batch` on 3 ranks: the same lines and messages, a bad line reported as the
    /// single process reports it (and exit code 1).
    #[test]
    fn a_batch_gives_the_same_lines_and_errors_on_3_ranks() {
        let Some(mpirun) = mpirun() else { return };
        let dir = scratch("mpi-batch");
        let batch = dir.join("designs.jsonl");
        let mut text: String = (0..12)
            .map(|k| {
                format!(
                    "{{\"layup\":[0,-45,45],\"t0\":{},\"t1\":{}}}\n",
                    5 * k,
                    7 * k
                )
            })
            .collect();
        text.push_str("{\"layup\":[0],\"terms\":-3}\n{\"layup\":[0,90],\"terms\":4}\n");
        std::fs::write(&batch, text).unwrap();
        let args = [
            "analyse",
            "--batch",
            batch.to_str().unwrap(),
            "--json",
            "--no-margins",
        ];
        let one = single(&args);
        let three = mpi_command(mpirun, 3, &args).output().unwrap();
        assert_eq!(one.status.code(), Some(1));
        assert!(!three.status.success());
        assert_eq!(one.stdout, three.stdout);
        let err = String::from_utf8_lossy(&three.stderr);
        assert!(
            err.contains("error: line 13: \"terms\" must be a whole number in [1, 20], got -3")
                && err.contains("error: 1 of 14 lines failed"),
            "{err}"
        );
    }

    /// The pid of the rank-`rank` child of `mpirun` (OpenMPI starts the local ranks as its
    /// children, with OMPI_COMM_WORLD_RANK in their environment).
    fn rank_pid(mpirun_pid: u32, rank: u32) -> Option<u32> {
        let want = format!("OMPI_COMM_WORLD_RANK={rank}");
        std::fs::read_dir("/proc").ok()?.flatten().find_map(|e| {
            let pid: u32 = e.file_name().to_str()?.parse().ok()?;
            let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
            // "pid (comm) state ppid ...": the comm may hold spaces, so split after ')'.
            let ppid: u32 = stat
                .rsplit(')')
                .next()?
                .split_whitespace()
                .nth(1)?
                .parse()
                .ok()?;
            let env = std::fs::read(format!("/proc/{pid}/environ")).ok()?;
            (ppid == mpirun_pid && env.split(|&b| b == 0).any(|v| v == want.as_bytes()))
                .then_some(pid)
        })
    }

    /// Issue 14, item 3: a run whose worker rank is killed (SIGKILL) mid-generation stops (mpirun
    /// tears the job down), and restarted with --resume it prints what an uninterrupted
    /// single-process run prints.
    #[test]
    fn a_run_whose_worker_is_killed_resumes_to_the_uninterrupted_result() {
        let Some(mpirun) = mpirun() else { return };
        let dir = scratch("mpi-resume");
        let ck = dir.join("run.ckpt.json");
        let whole_ck = dir.join("whole.ckpt.json");
        let args = |ck: &Path| -> Vec<String> {
            [
                "optimise",
                "--pop",
                "10",
                "--gens",
                "40",
                "--objective",
                "mean-effective",
                "--samples",
                "16",
                "--seed",
                "3",
                "--json",
                "--checkpoint",
                ck.to_str().unwrap(),
                "--resume",
            ]
            .map(String::from)
            .to_vec()
        };
        let whole_args = args(&whole_ck);
        let whole_args: Vec<&str> = whole_args.iter().map(String::as_str).collect();
        let whole = single(&whole_args);
        ok(&whole);

        let run_args = args(&ck);
        let run_args: Vec<&str> = run_args.iter().map(String::as_str).collect();
        let mut job = mpi_command(mpirun, 3, &run_args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        let mut killed = None;
        while killed.is_none() && start.elapsed() < Duration::from_secs(120) {
            let generation = std::fs::read_to_string(&ck)
                .ok()
                .and_then(|s| serde_json::from_str::<Value>(&s).ok())
                .and_then(|v| v["state"]["generation"].as_u64());
            if generation.is_some_and(|g| g >= 3) {
                let pid = rank_pid(job.id(), 1).expect("rank 1 is a child of mpirun");
                let status = Command::new("kill")
                    .args(["-KILL", &pid.to_string()])
                    .status()
                    .unwrap();
                assert!(status.success());
                killed = Some(pid);
            }
            if job.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        assert!(
            killed.is_some(),
            "the worker was not killed: the run ended first or never checkpointed"
        );
        // mpirun ends the job when a rank dies; it must not hang.
        let deadline = Instant::now() + Duration::from_secs(60);
        let status = loop {
            if let Some(s) = job.try_wait().unwrap() {
                break s;
            }
            if Instant::now() > deadline {
                let _ = job.kill();
                panic!("mpirun did not end the job within 60 s of its worker's death");
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        assert!(
            !status.success(),
            "a job whose worker was killed reported success"
        );
        let saved: Value = serde_json::from_str(&std::fs::read_to_string(&ck).unwrap()).unwrap();
        let at = saved["state"]["generation"].as_u64().unwrap();
        eprintln!("worker killed, checkpoint at generation {at} of 40");
        assert!(at < 40, "the run finished before its worker was killed");

        let resumed = mpi_command(mpirun, 3, &run_args).output().unwrap();
        assert_eq!(ok(&resumed), ok(&whole));
    }
}
