//! The MPI engine (`--engine mpi`, cargo feature `mpi`), on rsmpi.
//!
//! Every rank of `mpirun -n N towsteer --engine mpi COMMAND ...` parses the same command line.
//! Rank 0 runs the command: the optimiser, the samplers, the objectives (so only rank 0 loads
//! plugins), the reports and files. Ranks 1..N are workers: they print nothing, write nothing,
//! and analyse the chunks of designs rank 0 sends them until it sends stop.
//!
//! Scheduling is self-scheduling: rank 0 sends each worker two chunks (the one it analyses and
//! the next, so that it never waits for rank 0 in between), and a worker that returns a chunk's
//! results gets the next chunk, so a worker with cheap designs simply gets more chunks.
//! Results come back tagged with the index of the chunk's first design, and the batch is
//! returned in input order. Rank 0 does not analyse when it has workers: it stays free to answer
//! them at once (a busy coordinator would hold every finished worker for a chunk's time), and at
//! scale it is one rank in N. With `-n 1` it analyses everything itself, on its rayon threads.
//!
//! Messages are byte buffers in the little-endian codec the plugin hosts speak
//! ([`towsteer_plugin_api::codec`]): designs and results as the bit patterns of their `f64`s (so
//! a worker's numbers are the ones the rayon engine computes, bit for bit), the settings as JSON
//! (checked to read back to the same JSON on the worker). A worker that fails to analyse a
//! design sends the error's text; rank 0 then analyses that design itself, which gives the same
//! typed error the single-process run reports (the analysis is deterministic), so the study
//! reports it exactly as that run would.
//!
//! A waiting rank polls (a nonblocking probe, then short sleeps) instead of spinning in a
//! blocking receive, so that a rank that waits leaves its core to the ranks that compute. A
//! worker whose rank 0 dies waits until `mpirun` tears the job down, which `mpirun` does when
//! any rank dies.

use std::process::ExitCode;
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use mpi::environment::Universe;
use mpi::point_to_point::{MatchedReceiveVec, Message, Status};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Threading;
use rayon::prelude::*;
use towsteer_core::{Aerodynamics, Design, Error, PlateModel, Settings};
use towsteer_optim::evaluate::stability_sample;
use towsteer_optim::BatchEvaluator;
use towsteer_plugin_api::codec::{DecodeError, Reader, Writer};
use towsteer_plugin_api::StabilitySample;

use crate::analysis::{Line, LineAnalyser};
use crate::settings::Document;
use crate::Failure;

/// A chunk of work, rank 0 to a worker.
const TAG_WORK: i32 = 1;
/// The results of a chunk, a worker to rank 0.
const TAG_DONE: i32 = 2;
/// No more work: the worker returns.
const TAG_STOP: i32 = 3;

/// A chunk of designs to analyse with the settings in its header: [`StabilitySample`]s back.
const KIND_STABILITY: u64 = 1;
/// The same under the unsteady aerodynamic model.
const KIND_STABILITY_UNSTEADY: u64 = 3;
/// A chunk of `analyse --batch` lines with the base settings document and the margins flag in
/// its header: each line's JSON report and warnings, or its error, back.
const KIND_LINES: u64 = 2;

/// The largest chunk: 64 designs are about 20 ms of analysis, small enough to balance the load.
const MAX_CHUNK: usize = 64;

/// The chunks a worker holds at once (the one it analyses and the next).
const PIPELINE: usize = 2;

/// The rank 0 side of the job, shared by the evaluators of a command.
pub struct Cluster {
    /// Ranks 1..=workers analyse.
    workers: usize,
    /// Designs per chunk when set (`TOWSTEER_MPI_CHUNK`, for the measurements); otherwise a
    /// quarter of a batch's share per worker, at most [`MAX_CHUNK`].
    chunk: Option<usize>,
    /// Serialises the MPI calls of rank 0 (MPI initialised with `Threading::Serialized`).
    lock: Mutex<Counters>,
}

/// What rank 0 sent, for `TOWSTEER_ENGINE_STATS`.
#[derive(Debug, Default, Clone, Copy)]
struct Counters {
    chunks: usize,
    /// Rank 0's own time on the chunks (encoding, sending, receiving, decoding; not waiting):
    /// the coordinator's cost per chunk, which bounds how many chunks a second it can serve.
    busy: Duration,
    bytes_out: usize,
    bytes_in: usize,
}

static CLUSTER: OnceLock<Cluster> = OnceLock::new();

/// The cluster of this process when it is rank 0 of an MPI session.
pub fn cluster() -> Option<&'static Cluster> {
    CLUSTER.get()
}

/// MPI for the length of a command: rank 0 stops the workers and every rank finalises when it
/// is dropped.
pub struct Session {
    universe: Option<Universe>,
    rank: i32,
    size: i32,
}

impl Session {
    /// Initialises MPI (every rank of the job calls this).
    pub fn start() -> Result<Self, Failure> {
        // Checked before MPI starts, so that every rank fails alike.
        let chunk = match std::env::var("TOWSTEER_MPI_CHUNK") {
            Err(_) => None,
            Ok(text) => match text.trim().parse::<usize>() {
                Ok(n) if (1..=1_000_000).contains(&n) => Some(n),
                _ => {
                    return Err(Failure::input(format!(
                        "TOWSTEER_MPI_CHUNK must be a whole number of designs in 1..=1000000, got '{text}'"
                    )))
                }
            },
        };
        let (universe, threading) = mpi::initialize_with_threading(Threading::Serialized)
            .ok_or_else(|| Failure::run("--engine mpi: MPI was already initialised"))?;
        if threading < Threading::Serialized {
            return Err(Failure::run(format!(
                "--engine mpi: the MPI library offers thread support {threading:?}, and towsteer needs Serialized (MPI_THREAD_SERIALIZED)"
            )));
        }
        let world = universe.world();
        let (rank, size) = (world.rank(), world.size());
        if rank == 0 {
            let _ = CLUSTER.set(Cluster {
                workers: (size - 1) as usize,
                chunk,
                lock: Mutex::new(Counters::default()),
            });
        }
        Ok(Self {
            universe: Some(universe),
            rank,
            size,
        })
    }

    /// On a worker rank: serves rank 0 until it says stop, and returns the exit code.
    pub fn serve(&self) -> Option<ExitCode> {
        if self.rank == 0 {
            return None;
        }
        serve(&SimpleCommunicator::world());
        Some(ExitCode::SUCCESS)
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        if self.rank == 0 {
            let world = SimpleCommunicator::world();
            for r in 1..self.size {
                world
                    .process_at_rank(r)
                    .send_with_tag(&[0u8; 0][..], TAG_STOP);
            }
            if let (Some(c), Some(_)) = (cluster(), std::env::var_os("TOWSTEER_ENGINE_STATS")) {
                let n = *c.lock.lock().unwrap_or_else(|p| p.into_inner());
                eprintln!(
                    "{}",
                    serde_json::json!({ "mpi_stats": {
                        "ranks": self.size, "workers": c.workers, "chunks": n.chunks,
                        "bytes_out": n.bytes_out, "bytes_in": n.bytes_in,
                        "rank0_busy_s": n.busy.as_secs_f64(),
                    }})
                );
            }
        }
        // MPI_Finalize.
        drop(self.universe.take());
    }
}

/// Waits for a message from `source`: nonblocking probes, yielding the core between them for the
/// first millisecond (a chunk's reply or the next chunk usually comes that soon), then every 50
/// microseconds (a blocking probe would spin a core for as long as it waits: between two
/// generations, or while rank 0 waits for chunks of many milliseconds).
fn wait<S: Source>(source: &S) -> (Message, Status) {
    let start = Instant::now();
    loop {
        if let Some(found) = source.immediate_matched_probe() {
            return found;
        }
        if start.elapsed() < Duration::from_millis(1) {
            std::thread::yield_now();
        } else {
            std::thread::sleep(Duration::from_micros(50));
        }
    }
}

impl Cluster {
    /// The evaluator of `model`'s designs on this job.
    pub fn evaluator(&'static self, model: PlateModel) -> MpiEvaluator {
        let settings = serde_json::to_vec(model.settings()).unwrap_or_default();
        MpiEvaluator {
            cluster: self,
            model,
            settings,
        }
    }

    /// The worker ranks.
    pub fn workers(&self) -> usize {
        self.workers
    }

    fn chunk_size(&self, n: usize) -> usize {
        self.chunk
            .unwrap_or_else(|| n.div_ceil(4 * self.workers.max(1)).clamp(1, MAX_CHUNK))
    }

    /// Sends items `0..n` out in chunks of `header` + the encoded items and hands each item's
    /// reply to `decode` as it comes back (in any order). The items of a reply that does not
    /// decode are not handed over: the caller does those itself.
    fn map(
        &self,
        kind: u64,
        header: &[u8],
        n: usize,
        encode: &dyn Fn(usize, &mut Writer),
        decode: &mut dyn FnMut(usize, &mut Reader),
    ) {
        if n == 0 {
            return;
        }
        let mut counters = self.lock.lock().unwrap_or_else(|p| p.into_inner());
        let world = SimpleCommunicator::world();
        let t = Instant::now();
        let size = self.chunk_size(n);
        // Every chunk encoded up front: the immediate sends borrow them until they complete.
        let chunks: Vec<Vec<u8>> = (0..n)
            .step_by(size)
            .map(|a| {
                let b = (a + size).min(n);
                let mut w = Writer::default();
                w.u64(kind).bytes(header).u64(a as u64).u64((b - a) as u64);
                for i in a..b {
                    encode(i, &mut w);
                }
                w.into_bytes()
            })
            .collect();
        counters.chunks += chunks.len();
        counters.bytes_out += chunks.iter().map(Vec::len).sum::<usize>();
        counters.busy += t.elapsed();
        mpi::request::scope(|scope| {
            let mut sending = Vec::new();
            let mut next = 0;
            let mut out = 0;
            // Each worker holds up to PIPELINE chunks: the one it analyses and the next, so
            // that it never waits for rank 0 between two chunks.
            let t = Instant::now();
            for _ in 0..PIPELINE {
                for r in 1..=self.workers as i32 {
                    if next < chunks.len() {
                        sending.push(world.process_at_rank(r).immediate_send_with_tag(
                            scope,
                            &chunks[next][..],
                            TAG_WORK,
                        ));
                        next += 1;
                        out += 1;
                    }
                }
            }
            counters.busy += t.elapsed();
            while out > 0 {
                let found = wait(&world.any_process());
                let t = Instant::now();
                let (reply, status) = found.matched_receive_vec::<u8>();
                out -= 1;
                counters.bytes_in += reply.len();
                if status.tag() == TAG_DONE && next < chunks.len() {
                    sending.push(
                        world
                            .process_at_rank(status.source_rank())
                            .immediate_send_with_tag(scope, &chunks[next][..], TAG_WORK),
                    );
                    next += 1;
                    out += 1;
                }
                // Forget the sends that are done.
                sending = sending.into_iter().filter_map(|r| r.test().err()).collect();
                let mut r = Reader::new(&reply);
                if let (TAG_DONE, Ok(first), Ok(count)) = (status.tag(), r.usize(), r.usize()) {
                    for i in first..first.saturating_add(count).min(n) {
                        decode(i, &mut r);
                    }
                }
                counters.busy += t.elapsed();
            }
            // Every chunk was answered, so every send has completed.
            for r in sending {
                r.wait();
            }
        });
    }

    /// The lines of an `analyse --batch`, each line's result handed to `done` with its index
    /// as it comes back.
    pub fn lines(
        &self,
        lines: &[&str],
        analyser: &LineAnalyser,
        done: &mut dyn FnMut(usize, Line),
    ) {
        let mut header = Writer::default();
        header
            .bytes(analyser.base().to_wire().as_bytes())
            .u64(u64::from(analyser.margins()));
        let mut seen = vec![false; lines.len()];
        self.map(
            KIND_LINES,
            header.as_slice(),
            lines.len(),
            &|i, w| {
                w.bytes(lines[i].as_bytes());
            },
            &mut |i, r| {
                if let Ok(line) = read_line(r) {
                    seen[i] = true;
                    done(i, line);
                }
            },
        );
        // A reply that did not decode: those lines here.
        for (i, seen) in seen.iter().enumerate() {
            if !seen {
                done(i, analyser.run(lines[i]));
            }
        }
    }
}

/// Evaluates designs on the workers of the MPI job.
pub struct MpiEvaluator {
    cluster: &'static Cluster,
    model: PlateModel,
    /// The model's settings as JSON, the header of every chunk.
    settings: Vec<u8>,
}

impl BatchEvaluator for MpiEvaluator {
    fn evaluate(&self, designs: &[Design]) -> Vec<Result<StabilitySample, Error>> {
        if self.cluster.workers == 0 {
            return designs
                .par_iter()
                .with_min_len(1)
                .map(|d| stability_sample(&self.model, d))
                .collect();
        }
        let kind = match self.model.settings().aero {
            Aerodynamics::QuasiSteady => KIND_STABILITY,
            Aerodynamics::Unsteady => KIND_STABILITY_UNSTEADY,
        };
        let mut out: Vec<Option<Result<StabilitySample, Error>>> = vec![None; designs.len()];
        self.cluster.map(
            kind,
            &self.settings,
            designs.len(),
            &|i, w| write_design(w, &designs[i]),
            &mut |i, r| {
                if let Ok(Some(s)) = read_sample(r) {
                    out[i] = Some(Ok(s));
                }
            },
        );
        // A design a worker could not analyse (or whose reply did not decode): analysed here,
        // for the typed error the single-process run gives.
        out.into_iter()
            .zip(designs)
            .map(|(r, d)| r.unwrap_or_else(|| stability_sample(&self.model, d)))
            .collect()
    }

    fn settings(&self) -> &Settings {
        self.model.settings()
    }
}

/// A worker rank: chunks from rank 0 until stop.
fn serve(world: &SimpleCommunicator) {
    let root = world.process_at_rank(0);
    let mut model: Option<(Vec<u8>, Result<PlateModel, String>)> = None;
    let mut analyser: Option<(Vec<u8>, LineAnalyser)> = None;
    loop {
        let (buf, status) = wait(&root).matched_receive_vec::<u8>();
        match status.tag() {
            TAG_STOP => return,
            TAG_WORK => {}
            _ => continue,
        }
        let reply = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            work(&buf, &mut model, &mut analyser)
        }))
        .ok()
        .flatten()
        // A chunk that does not decode (or a panic): an empty reply, which rank 0 takes as
        // "do these here".
        .unwrap_or_else(|| {
            let mut w = Writer::default();
            let mut r = Reader::new(&buf);
            let _kind = r.u64();
            let _header = r.bytes();
            w.u64(r.u64().unwrap_or(0)).u64(0);
            w.into_bytes()
        });
        root.send_with_tag(&reply[..], TAG_DONE);
    }
}

/// The reply to one chunk, `None` when it does not decode.
fn work(
    buf: &[u8],
    model: &mut Option<(Vec<u8>, Result<PlateModel, String>)>,
    analyser: &mut Option<(Vec<u8>, LineAnalyser)>,
) -> Option<Vec<u8>> {
    let mut r = Reader::new(buf);
    let kind = r.u64().ok()?;
    let header = r.bytes().ok()?;
    let (first, count) = (r.u64().ok()?, r.usize().ok()?);
    let mut w = Writer::default();
    w.u64(first).u64(count as u64);
    match kind {
        KIND_STABILITY | KIND_STABILITY_UNSTEADY => {
            // The settings of the header name the aerodynamics; the kind says it too.
            if model.as_ref().is_none_or(|(key, _)| key != header) {
                *model = Some((header.to_vec(), model_of(header)));
            }
            let m = model.as_ref().map(|(_, m)| m)?;
            for _ in 0..count {
                let design = read_design(&mut r).ok()?;
                match m
                    .as_ref()
                    .map_err(Clone::clone)
                    .and_then(|m| stability_sample(m, &design).map_err(|e| e.to_string()))
                {
                    Ok(s) => {
                        w.u64(0).f64s(&[
                            s.instability_speed,
                            s.flutter_speed,
                            s.divergence_speed,
                            s.v_max,
                        ]);
                    }
                    Err(e) => {
                        w.u64(1).bytes(e.as_bytes());
                    }
                }
            }
        }
        KIND_LINES => {
            if analyser.as_ref().is_none_or(|(key, _)| key != header) {
                let mut h = Reader::new(header);
                let wire = std::str::from_utf8(h.bytes().ok()?).ok()?;
                let base = Document::from_wire(wire).ok()?;
                let margins = h.u64().ok()? != 0;
                *analyser = Some((header.to_vec(), LineAnalyser::new(base, margins)));
            }
            let a = analyser.as_ref().map(|(_, a)| a)?;
            for _ in 0..count {
                let line = std::str::from_utf8(r.bytes().ok()?).ok()?;
                match a.run(line) {
                    Ok((json, warnings)) => {
                        w.u64(0).bytes(json.as_bytes()).u64(warnings.len() as u64);
                        for x in warnings {
                            w.bytes(x.as_bytes());
                        }
                    }
                    Err(e) => {
                        w.u64(1).bytes(e.as_bytes());
                    }
                }
            }
        }
        _ => return None,
    }
    Some(w.into_bytes())
}

/// The model of the settings JSON of a chunk header; the settings must read back to the same
/// JSON, so that the worker's model is rank 0's.
fn model_of(json: &[u8]) -> Result<PlateModel, String> {
    let settings: Settings =
        serde_json::from_slice(json).map_err(|e| format!("settings from rank 0: {e}"))?;
    if serde_json::to_vec(&settings).ok().as_deref() != Some(json) {
        return Err("the settings from rank 0 do not read back to the same values".into());
    }
    PlateModel::new(settings).map_err(|e| e.to_string())
}

fn write_design(w: &mut Writer, d: &Design) {
    w.u64(d.layup.len() as u64)
        .f64s(&d.layup)
        .f64(d.t0)
        .f64(d.t1);
    match &d.ply_tow {
        None => {
            w.u64(0);
        }
        Some(p) => {
            w.u64(1 + p.len() as u64);
            for [a, b] in p {
                w.f64(*a).f64(*b);
            }
        }
    }
}

fn read_design(r: &mut Reader) -> Result<Design, DecodeError> {
    let plies = r.usize()?;
    let layup = (0..plies).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
    let (t0, t1) = (r.f64()?, r.f64()?);
    let ply_tow = match r.usize()? {
        0 => None,
        n => Some(
            (1..n)
                .map(|_| Ok([r.f64()?, r.f64()?]))
                .collect::<Result<Vec<_>, DecodeError>>()?,
        ),
    };
    Ok(Design {
        layup,
        t0,
        t1,
        ply_tow,
    })
}

/// One design's reply: its sample, or `None` when the worker failed.
fn read_sample(r: &mut Reader) -> Result<Option<StabilitySample>, DecodeError> {
    match r.u64()? {
        0 => Ok(Some(StabilitySample {
            instability_speed: r.f64()?,
            flutter_speed: r.f64()?,
            divergence_speed: r.f64()?,
            v_max: r.f64()?,
        })),
        _ => {
            let _message = r.bytes()?;
            Ok(None)
        }
    }
}

/// One line's reply.
fn read_line(r: &mut Reader) -> Result<Line, DecodeError> {
    let text = |r: &mut Reader| -> Result<String, DecodeError> {
        Ok(String::from_utf8_lossy(r.bytes()?).into_owned())
    };
    match r.u64()? {
        0 => {
            let json = text(r)?;
            let n = r.usize()?;
            let warnings = (0..n).map(|_| text(r)).collect::<Result<Vec<_>, _>>()?;
            Ok(Ok((json, warnings)))
        }
        _ => Ok(Err(text(r)?)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn designs_and_samples_round_trip_bit_for_bit() {
        let designs = [
            Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83),
            Design {
                ply_tow: Some(vec![[1.0 / 3.0, -0.1], [f64::MIN_POSITIVE, 7e-300]]),
                ..Design::new(vec![90.0, 0.1], 0.0, -0.0)
            },
        ];
        let mut w = Writer::default();
        for d in &designs {
            write_design(&mut w, d);
        }
        let bytes = w.into_bytes();
        let mut r = Reader::new(&bytes);
        for d in &designs {
            let back = read_design(&mut r).unwrap();
            assert_eq!(format!("{back:?}"), format!("{d:?}"));
            assert_eq!(back.t1.to_bits(), d.t1.to_bits());
        }
        assert!(read_design(&mut r).is_err(), "nothing left");
        // A cut message reads as an error, never a panic.
        for cut in 0..bytes.len() {
            let mut r = Reader::new(&bytes[..cut]);
            let _ = read_design(&mut r);
        }
    }

    #[test]
    fn settings_json_reads_back_to_the_same_model() {
        let s = Settings {
            v_max: 123.456_789_012_345_67,
            air_density: 1.0 / 3.0,
            ..Settings::default()
        };
        let json = serde_json::to_vec(&s).unwrap();
        let m = model_of(&json).unwrap();
        assert_eq!(m.settings().v_max.to_bits(), s.v_max.to_bits());
        assert!(model_of(b"{\"terms\": -1}").is_err());
    }
}
