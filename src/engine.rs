//! `--engine rayon|mpi`: what evaluates a study's batches of designs. The rayon engine uses the
//! threads of this process; the MPI engine (cargo feature `mpi`, `crate::mpi`) the ranks of an
//! `mpirun` job, rank 0 running the command and the others analysing the designs it sends them.
//! Both sit behind the `BatchEvaluator` seam and give the same numbers, bit for bit.

use std::collections::BTreeMap;
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use clap::ValueEnum;
use rayon::prelude::*;
use towsteer_core::{Design, Error, PlateModel, Settings};
use towsteer_optim::{BatchEvaluator, RayonEvaluator};
use towsteer_plugin_api::StabilitySample;

use crate::analysis::{Line, LineAnalyser};
use crate::Failure;

/// The evaluation engine of a study command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum EngineArg {
    /// The threads of this process (RAYON_NUM_THREADS of them; default: one per core).
    #[default]
    Rayon,
    /// The ranks of an MPI job started as `mpirun -n N towsteer --engine mpi ...` (needs a
    /// towsteer built with `cargo build --release --features mpi`).
    Mpi,
}

/// The message when `--engine mpi` is asked of a binary built without the feature.
#[cfg_attr(feature = "mpi", allow(dead_code))]
pub const MISSING_FEATURE: &str = "--engine mpi: this towsteer was built without MPI support; \
     rebuild it with the cargo feature `mpi` (cargo build --release --features mpi, which needs \
     an MPI library such as OpenMPI and libclang) and start it with mpirun -n N towsteer --engine mpi ...";

/// The engine of this process for the length of a command: started before the command runs,
/// ended (the MPI workers stopped, MPI finalised) when dropped.
pub struct Session {
    #[cfg(feature = "mpi")]
    mpi: Option<crate::mpi::Session>,
}

impl Session {
    /// Starts `engine`. Under MPI every rank of the job gets here; [`Session::serve`] then keeps
    /// the worker ranks.
    pub fn start(engine: EngineArg) -> Result<Self, Failure> {
        match engine {
            EngineArg::Rayon => Ok(Self {
                #[cfg(feature = "mpi")]
                mpi: None,
            }),
            #[cfg(feature = "mpi")]
            EngineArg::Mpi => Ok(Self {
                mpi: Some(crate::mpi::Session::start()?),
            }),
            #[cfg(not(feature = "mpi"))]
            EngineArg::Mpi => Err(Failure::input(MISSING_FEATURE)),
        }
    }

    /// On an MPI worker rank: analyses what rank 0 sends until it says stop, and returns the
    /// exit code. On rank 0 (and with the rayon engine): `None`, run the command.
    pub fn serve(&self) -> Option<ExitCode> {
        #[cfg(feature = "mpi")]
        if let Some(s) = &self.mpi {
            return s.serve();
        }
        None
    }

    /// Ends the engine: under MPI, rank 0 stops the workers, and MPI is finalised.
    pub fn end(self) {}
}

/// The evaluator of `model`'s designs on the engine of this process, timed (see
/// `TOWSTEER_ENGINE_STATS`).
pub fn evaluator(model: PlateModel) -> Box<dyn BatchEvaluator> {
    #[cfg(feature = "mpi")]
    if let Some(cluster) = crate::mpi::cluster() {
        return Box::new(Timed::new(cluster.evaluator(model)));
    }
    Box::new(Timed::new(RayonEvaluator::new(model)))
}

/// Analyses the lines of an `analyse --batch` on the engine of this process, sending each
/// line's result with its index to `done` as it is ready (in any order).
pub fn lines(
    lines: &[&str],
    analyser: &LineAnalyser,
    done: std::sync::mpsc::Sender<(usize, Line)>,
) {
    #[cfg(feature = "mpi")]
    if let Some(cluster) = crate::mpi::cluster().filter(|c| c.workers() > 0) {
        cluster.lines(lines, analyser, &mut |i, line| {
            let _ = done.send((i, line));
        });
        return;
    }
    lines
        .par_iter()
        .enumerate()
        .for_each_with(done, |tx, (i, l)| {
            let _ = tx.send((i, analyser.run(l)));
        });
}

/// What the evaluator of a command did, printed to stderr as one JSON line at its end when
/// `TOWSTEER_ENGINE_STATS` is set (the scaling measurements of BENCHMARKS.md): the batches,
/// the designs, the time inside `evaluate`, and the time between two batches (the optimiser's
/// own work: selection, sampling, objectives, checkpoints).
#[derive(Debug, Default, Clone)]
struct Stats {
    /// How many batches of each size.
    sizes: BTreeMap<usize, usize>,
    batches: usize,
    designs: usize,
    evaluating: Duration,
    between: Duration,
    last_end: Option<Instant>,
}

/// An evaluator that keeps [`Stats`] of another.
struct Timed<E: BatchEvaluator> {
    inner: E,
    stats: Mutex<Stats>,
}

impl<E: BatchEvaluator> Timed<E> {
    fn new(inner: E) -> Self {
        Self {
            inner,
            stats: Mutex::new(Stats::default()),
        }
    }
}

impl<E: BatchEvaluator> BatchEvaluator for Timed<E> {
    fn evaluate(&self, designs: &[Design]) -> Vec<Result<StabilitySample, Error>> {
        let start = Instant::now();
        let out = self.inner.evaluate(designs);
        let end = Instant::now();
        let mut s = self.stats.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(last) = s.last_end {
            s.between += start.saturating_duration_since(last);
        }
        s.batches += 1;
        *s.sizes.entry(designs.len()).or_default() += 1;
        s.designs += designs.len();
        s.evaluating += end - start;
        s.last_end = Some(end);
        out
    }

    fn settings(&self) -> &Settings {
        self.inner.settings()
    }
}

impl<E: BatchEvaluator> Drop for Timed<E> {
    fn drop(&mut self) {
        if std::env::var_os("TOWSTEER_ENGINE_STATS").is_none() {
            return;
        }
        let s = self.stats.lock().unwrap_or_else(|p| p.into_inner()).clone();
        let secs = s.evaluating.as_secs_f64();
        eprintln!(
            "{}",
            serde_json::json!({
                "engine_stats": {
                    "batches": s.batches,
                    "designs": s.designs,
                    "evaluating_s": secs,
                    "designs_per_s": if secs > 0.0 { s.designs as f64 / secs } else { 0.0 },
                    "between_batches_s": s.between.as_secs_f64(),
                    "between_per_batch_s": s.between.as_secs_f64() / s.batches.saturating_sub(1).max(1) as f64,
                    "batch_sizes": s.sizes.iter().map(|(n, k)| [n, k]).collect::<Vec<_>>(),
                }
            })
        );
    }
}
