//! Plugins out of process: one child process per plugin library, which loads the library with
//! the in-process code of [`crate::Registry`] (so that every check of a plugin's tables and
//! outputs lives in one place) and answers the registry's requests over its stdin and stdout.
//!
//! A plugin that crashes or loops then takes down or holds only its child: a call that finds the
//! child dead returns [`PluginError::Process`] naming the library, the strategy and the cause
//! (`died (signal 11, SIGSEGV) while sampling`), and a call that takes longer than the timeout
//! ([`DEFAULT_PLUGIN_TIMEOUT`], or [`PLUGIN_TIMEOUT_VAR`], or [`PluginHost::with_timeout`]) kills
//! the child and returns the same kind of error. A library whose child died stays unusable.
//!
//! # Protocol
//! Frames in both directions: a `u32` little-endian payload length, then the payload, which is a
//! one-byte tag and little-endian fields (`u64` integers, `f64` as their bits, so that numbers
//! cross bit for bit, NaN included; strings as a `u32` length and UTF-8 bytes). One request, one
//! answer, in order; a batch call is one round trip whatever its length.
//!
//! - The child is started as `PROGRAM [ARGS...] LIBRARY` and first sends `HELLO` (magic,
//!   protocol version, the strategies with their parameters) or `ERROR` (the library was refused:
//!   the same message as in process) and exits.
//! - `CREATE id kind name (key value)*` → `CREATED (value-name sense)*` or `ERROR`.
//! - `SAMPLE id n dims seed` → `NUMBERS n*dims f64` or `ERROR`.
//! - `EVALUATE id nominal n (sample)*` (a sample is its four `f64`) → `NUMBERS` or `ERROR`.
//! - `DESTROY id`, no answer. End of stdin: the child exits.

use std::collections::HashMap;
use std::ffi::OsString;
use std::fs::File;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, ExitStatus, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use crate::host::{check_coordinates, check_values, Isolation};
use crate::{
    Objective, ParameterInfo, PluginError, Registry, Sampler, Sense, StabilitySample, StrategyKind,
};

/// How long one call of an out-of-process plugin may take before its process is killed: 60 s.
///
/// The built-in strategies answer a call (100 points, or an objective over 100 samples) in
/// microseconds, and a study makes one sampler call and one objective call per design, so a call
/// that takes a minute is a plugin that hangs, not one that computes; yet a minute leaves room
/// for a plugin that does real work per call (fitting a surrogate, say) on a loaded machine.
/// Loading a library (its initialisers and entry) has the same limit.
pub const DEFAULT_PLUGIN_TIMEOUT: Duration = Duration::from_secs(60);

/// The environment variable that sets the timeout of a plugin call, in seconds (a number > 0).
pub const PLUGIN_TIMEOUT_VAR: &str = "TOWSTEER_PLUGIN_TIMEOUT";

/// The environment variable naming the plugin host program (default: `towsteer-plugin-host`
/// next to the current executable).
pub const PLUGIN_HOST_VAR: &str = "TOWSTEER_PLUGIN_HOST";

/// The file name of the plugin host program of this crate (`src/bin/towsteer-plugin-host.rs`).
pub const PLUGIN_HOST_PROGRAM: &str = "towsteer-plugin-host";

const MAGIC: u32 = 0x4850_5354; // "TSPH"
const PROTOCOL_VERSION: u32 = 1;

// Requests.
const CREATE: u8 = 1;
const DESTROY: u8 = 2;
const SAMPLE: u8 = 3;
const EVALUATE: u8 = 4;
// Answers.
const HELLO: u8 = 0x81;
const ERROR: u8 = 0x82;
const CREATED: u8 = 0x83;
const NUMBERS: u8 = 0x84;

/// The program that runs one plugin library in a child process, and how long a call may take.
///
/// ```
/// use std::time::Duration;
/// use towsteer_plugin_api::{Isolation, PluginHost, Registry};
///
/// // The towsteer CLI runs itself: `towsteer plugin-host LIBRARY`.
/// let host = PluginHost::new("/usr/bin/towsteer")
///     .arg("plugin-host")
///     .with_timeout(Duration::from_secs(5));
/// let reg = Registry::with_builtins().with_isolation(Isolation::OutOfProcess(host));
/// assert!(matches!(reg.isolation(), Isolation::OutOfProcess(_)));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PluginHost {
    program: PathBuf,
    args: Vec<OsString>,
    timeout: Option<Duration>,
}

impl PluginHost {
    /// A host program, started as `program [args...] LIBRARY`; the timeout is that of
    /// `TOWSTEER_PLUGIN_TIMEOUT` when set, else [`DEFAULT_PLUGIN_TIMEOUT`].
    pub fn new(program: impl Into<PathBuf>) -> Self {
        Self {
            program: program.into(),
            args: Vec::new(),
            timeout: None,
        }
    }

    /// The default host: the program named by `TOWSTEER_PLUGIN_HOST`, else `towsteer-plugin-host`
    /// next to the current executable (or in the parent of cargo's `deps/`, where test binaries
    /// live).
    pub fn locate() -> Self {
        if let Some(p) = std::env::var_os(PLUGIN_HOST_VAR).filter(|p| !p.is_empty()) {
            return Self::new(p);
        }
        let name = format!("{PLUGIN_HOST_PROGRAM}{}", std::env::consts::EXE_SUFFIX);
        let dir = std::env::current_exe()
            .ok()
            .and_then(|e| e.parent().map(Path::to_path_buf))
            .unwrap_or_default();
        let beside = dir.join(&name);
        if !beside.is_file() && dir.file_name().is_some_and(|d| d == "deps") {
            if let Some(up) = dir.parent() {
                return Self::new(up.join(&name));
            }
        }
        Self::new(beside)
    }

    /// One more argument before the library path.
    pub fn arg(mut self, arg: impl Into<OsString>) -> Self {
        self.args.push(arg.into());
        self
    }

    /// The timeout of one call (and of loading), overriding `TOWSTEER_PLUGIN_TIMEOUT`.
    pub fn with_timeout(mut self, timeout: Duration) -> Self {
        self.timeout = Some(timeout);
        self
    }

    /// The program.
    pub fn program(&self) -> &Path {
        &self.program
    }

    /// The timeout of one call: the one given, else `TOWSTEER_PLUGIN_TIMEOUT`, else the default.
    pub fn timeout(&self) -> Result<Duration, PluginError> {
        if let Some(t) = self.timeout {
            return Ok(t);
        }
        let Some(text) = std::env::var_os(PLUGIN_TIMEOUT_VAR) else {
            return Ok(DEFAULT_PLUGIN_TIMEOUT);
        };
        let text = text.to_string_lossy();
        text.trim()
            .parse::<f64>()
            .ok()
            .filter(|s| s.is_finite() && *s > 0.0 && *s < 1e9)
            .map(Duration::from_secs_f64)
            .ok_or_else(|| PluginError::Load {
                path: PLUGIN_TIMEOUT_VAR.to_string(),
                message: format!("expected a number of seconds > 0, got '{text}'"),
            })
    }
}

impl Default for PluginHost {
    fn default() -> Self {
        Self::locate()
    }
}

// ---------------------------------------------------------------------------------------------
// Encoding

struct Frame(Vec<u8>);

impl Frame {
    fn new(tag: u8) -> Self {
        let mut v = Vec::with_capacity(64);
        v.extend_from_slice(&[0; 4]);
        v.push(tag);
        Self(v)
    }
    fn u8(&mut self, x: u8) -> &mut Self {
        self.0.push(x);
        self
    }
    fn u32(&mut self, x: u32) -> &mut Self {
        self.0.extend_from_slice(&x.to_le_bytes());
        self
    }
    fn u64(&mut self, x: u64) -> &mut Self {
        self.0.extend_from_slice(&x.to_le_bytes());
        self
    }
    fn f64s(&mut self, xs: &[f64]) -> &mut Self {
        self.0.reserve(xs.len() * 8);
        for x in xs {
            self.0.extend_from_slice(&x.to_bits().to_le_bytes());
        }
        self
    }
    fn str(&mut self, s: &str) -> &mut Self {
        self.u32(s.len() as u32);
        self.0.extend_from_slice(s.as_bytes());
        self
    }
    fn sample(&mut self, s: &StabilitySample) -> &mut Self {
        self.f64s(&[
            s.instability_speed,
            s.flutter_speed,
            s.divergence_speed,
            s.v_max,
        ])
    }
    /// The bytes to write: the length prefix filled in.
    fn finish(&mut self) -> &[u8] {
        let len = (self.0.len() - 4) as u32;
        self.0[..4].copy_from_slice(&len.to_le_bytes());
        &self.0
    }
}

/// Reads the fields of a payload; every read checks the length.
struct Fields<'a>(&'a [u8]);

impl<'a> Fields<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.0.len() < n {
            return Err(format!("a field of {n} bytes past the end of the message"));
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().unwrap_or([0; 4]),
        ))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().unwrap_or([0; 8]),
        ))
    }
    fn usize(&mut self) -> Result<usize, String> {
        usize::try_from(self.u64()?).map_err(|_| "a count that does not fit".to_string())
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn str(&mut self) -> Result<String, String> {
        let n = self.u32()? as usize;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| "a string not UTF-8".to_string())
    }
    fn sample(&mut self) -> Result<StabilitySample, String> {
        Ok(StabilitySample {
            instability_speed: self.f64()?,
            flutter_speed: self.f64()?,
            divergence_speed: self.f64()?,
            v_max: self.f64()?,
        })
    }
    /// `n` f64 into `out`.
    fn f64s_into(&mut self, out: &mut [f64]) -> Result<(), String> {
        let bytes = self.take(out.len() * 8)?;
        for (o, b) in out.iter_mut().zip(bytes.chunks_exact(8)) {
            *o = f64::from_bits(u64::from_le_bytes(b.try_into().unwrap_or([0; 8])));
        }
        Ok(())
    }
    fn end(&self) -> Result<(), String> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(format!("{} unexpected bytes at the end", self.0.len()))
        }
    }
}

fn put_error(e: &PluginError) -> Frame {
    let mut f = Frame::new(ERROR);
    match e {
        PluginError::Load { path, message } => f.u8(1).str(path).str(message),
        PluginError::Strategy { strategy, message } => f.u8(0).str(strategy).str(message),
        other => f.u8(0).str("").str(&other.to_string()),
    };
    f
}

fn get_error(f: &mut Fields) -> Result<PluginError, String> {
    let tag = f.u8()?;
    let (a, b) = (f.str()?, f.str()?);
    f.end()?;
    Ok(match tag {
        1 => PluginError::Load {
            path: a,
            message: b,
        },
        _ => PluginError::Strategy {
            strategy: a,
            message: b,
        },
    })
}

/// Reads one frame's payload; `None` at a clean end of the stream. The payload grows as bytes
/// arrive, so a lying length prefix costs no allocation.
fn read_frame(r: &mut impl Read) -> io::Result<Option<Vec<u8>>> {
    let mut len = [0u8; 4];
    match r.read_exact(&mut len) {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e),
    }
    let len = u32::from_le_bytes(len) as usize;
    let mut payload = Vec::with_capacity(len.min(1 << 20));
    r.take(len as u64).read_to_end(&mut payload)?;
    if payload.len() != len {
        return Err(io::ErrorKind::UnexpectedEof.into());
    }
    Ok(Some(payload))
}

// ---------------------------------------------------------------------------------------------
// The host side: a connection to one child

/// What a child process does not do: why calls into it fail.
fn describe(status: ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(sig) = status.signal() {
            let name = match sig {
                4 => ", SIGILL",
                6 => ", SIGABRT",
                7 => ", SIGBUS",
                8 => ", SIGFPE",
                9 => ", SIGKILL",
                11 => ", SIGSEGV",
                15 => ", SIGTERM",
                _ => "",
            };
            return format!("died (signal {sig}{name})");
        }
    }
    match status.code() {
        Some(c) => format!("exited (code {c})"),
        None => format!("ended ({status})"),
    }
}

/// Waits for a child that is ending: up to `grace`, then kills it. Never leaves a zombie.
fn reap(child: &mut Child, grace: Duration) -> String {
    let start = Instant::now();
    let mut pause = Duration::from_micros(100);
    loop {
        match child.try_wait() {
            Ok(Some(status)) => return describe(status),
            Ok(None) if start.elapsed() < grace => {
                std::thread::sleep(pause);
                pause = (pause * 2).min(Duration::from_millis(20));
            }
            _ => {
                let _ = child.kill();
                return child
                    .wait()
                    .map(describe)
                    .unwrap_or_else(|e| format!("could not be waited for ({e})"));
            }
        }
    }
}

struct Link {
    child: Child,
    stdin: Option<ChildStdin>,
    /// The answers, read by a thread of their own so that waiting for one can time out. The
    /// thread ends when the child's stdout closes; it is not joined, since a process the plugin
    /// started could hold that pipe open.
    frames: Receiver<io::Result<Vec<u8>>>,
    /// Set once the child is gone: what happened, for the calls that come after.
    dead: Option<String>,
    next_id: u64,
}

/// One child process running one plugin library. Calls are serialised (one request in flight).
pub(crate) struct Connection {
    path: PathBuf,
    pid: u32,
    timeout: Duration,
    link: Mutex<Link>,
}

/// A failed exchange: the child is gone (`Gone`) or it answered with an error (`Answer`).
enum CallError {
    Gone(String),
    Answer(PluginError),
}

impl Connection {
    /// Starts the host program on `path` and reads the library's strategies.
    pub(crate) fn open(
        host: &PluginHost,
        path: &Path,
    ) -> Result<(Arc<Self>, Vec<crate::StrategyInfo>), PluginError> {
        let fail = |m: String| PluginError::Load {
            path: path.display().to_string(),
            message: m,
        };
        let timeout = host.timeout()?;
        let mut child = Command::new(&host.program)
            .args(&host.args)
            .arg(path)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| {
                fail(format!(
                    "cannot start the plugin host {}: {e} (build it, set {PLUGIN_HOST_VAR} to it, \
                     or load plugins in process)",
                    host.program.display()
                ))
            })?;
        let (stdin, stdout) = (child.stdin.take(), child.stdout.take());
        let (tx, frames) = mpsc::channel();
        let reader = stdout.map(|mut out| {
            std::thread::Builder::new()
                .name("plugin-host-reader".into())
                .spawn(move || loop {
                    let frame = read_frame(&mut out).transpose();
                    let Some(frame) = frame else { break };
                    let stop = frame.is_err();
                    if tx.send(frame).is_err() || stop {
                        break;
                    }
                })
        });
        if let Err(e) = reader.transpose() {
            reap(&mut child, Duration::ZERO);
            return Err(fail(format!("cannot start a reader thread: {e}")));
        }
        let conn = Arc::new(Self {
            path: path.to_path_buf(),
            pid: child.id(),
            timeout,
            link: Mutex::new(Link {
                child,
                stdin,
                frames,
                dead: None,
                next_id: 0,
            }),
        });
        let hello = {
            let mut link = conn.lock();
            conn.receive(&mut link, "loading the library")
        };
        let strategies = match hello {
            Ok(payload) => conn.hello(&payload).map_err(fail)?,
            Err(CallError::Answer(e)) => return Err(e),
            Err(CallError::Gone(why)) => {
                return Err(fail(format!(
                    "its plugin host {} {why}",
                    host.program.display()
                )))
            }
        };
        Ok((conn, strategies))
    }

    fn hello(&self, payload: &[u8]) -> Result<Vec<crate::StrategyInfo>, String> {
        let mut f = Fields(payload);
        if f.u8()? != HELLO || f.u32()? != MAGIC {
            return Err("the plugin host did not answer as a towsteer plugin host".into());
        }
        let version = f.u32()?;
        if version != PROTOCOL_VERSION {
            return Err(format!(
                "the plugin host speaks protocol {version}, expected {PROTOCOL_VERSION} (it is from another build of towsteer)"
            ));
        }
        let n = f.u32()?;
        let mut out = Vec::new();
        for _ in 0..n {
            let kind = match f.u8()? {
                0 => StrategyKind::Sampler,
                _ => StrategyKind::Objective,
            };
            let (name, description) = (f.str()?, f.str()?);
            let np = f.u32()?;
            let mut parameters = Vec::new();
            for _ in 0..np {
                let pname = f.str()?;
                let default = match f.u8()? {
                    0 => None,
                    _ => Some(f.str()?),
                };
                parameters.push(ParameterInfo {
                    name: pname,
                    default,
                    description: f.str()?,
                });
            }
            out.push(crate::StrategyInfo {
                kind,
                name,
                description,
                parameters,
                origin: crate::Origin::Library(self.path.clone()),
            });
        }
        f.end()?;
        Ok(out)
    }

    /// The child's process id.
    pub(crate) fn pid(&self) -> u32 {
        self.pid
    }

    /// The library.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    fn lock(&self) -> MutexGuard<'_, Link> {
        self.link.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Marks the child gone (reaping or killing it) and returns why.
    fn bury(&self, link: &mut Link, why: String) -> CallError {
        link.stdin = None;
        link.dead = Some(why.clone());
        CallError::Gone(why)
    }

    /// Waits for the next answer, within the timeout.
    fn receive(&self, link: &mut Link, doing: &str) -> Result<Vec<u8>, CallError> {
        match link.frames.recv_timeout(self.timeout) {
            Ok(Ok(payload)) => {
                if payload.first() == Some(&ERROR) {
                    let mut f = Fields(&payload[1..]);
                    return Err(match get_error(&mut f) {
                        Ok(e) => CallError::Answer(e),
                        Err(m) => self.malformed(link, &m, doing),
                    });
                }
                Ok(payload)
            }
            Err(RecvTimeoutError::Timeout) => {
                let _ = link.child.kill();
                let _ = link.child.wait();
                let secs = self.timeout.as_secs_f64();
                Err(self.bury(
                    link,
                    format!(
                        "did not answer within {secs} s while {doing}; its process was killed \
                         ({PLUGIN_TIMEOUT_VAR} sets the limit)"
                    ),
                ))
            }
            Ok(Err(_)) | Err(RecvTimeoutError::Disconnected) => {
                let status = reap(&mut link.child, Duration::from_secs(2));
                Err(self.bury(link, format!("{status} while {doing}")))
            }
        }
    }

    fn malformed(&self, link: &mut Link, what: &str, doing: &str) -> CallError {
        let _ = link.child.kill();
        let _ = link.child.wait();
        self.bury(
            link,
            format!("sent a malformed answer ({what}) while {doing}; its process was killed"),
        )
    }

    fn exchange(
        &self,
        link: &mut Link,
        request: &mut Frame,
        doing: &str,
    ) -> Result<Vec<u8>, CallError> {
        if let Some(why) = &link.dead {
            return Err(CallError::Gone(format!(
                "cannot be called: its process {why}"
            )));
        }
        let sent = match link.stdin.as_mut() {
            Some(w) => w.write_all(request.finish()),
            None => Err(io::ErrorKind::BrokenPipe.into()),
        };
        if sent.is_err() {
            // The child is gone; the reader thread reports its end.
            link.stdin = None;
        }
        self.receive(link, doing)
    }

    fn error(&self, strategy: &str, e: CallError) -> PluginError {
        match e {
            CallError::Answer(e) => e,
            CallError::Gone(failure) => PluginError::Process {
                path: self.path.display().to_string(),
                strategy: strategy.to_string(),
                failure,
            },
        }
    }

    /// Makes an instance in the child; its id and, for an objective, its values.
    fn create(
        &self,
        kind: StrategyKind,
        name: &str,
        params: &[(String, String)],
    ) -> Result<(u64, Vec<(String, Sense)>), PluginError> {
        let mut link = self.lock();
        let id = link.next_id;
        link.next_id += 1;
        let mut req = Frame::new(CREATE);
        req.u64(id)
            .u8(kind as u8)
            .str(name)
            .u32(params.len() as u32);
        for (k, v) in params {
            req.str(k).str(v);
        }
        let doing = format!("creating the {kind}");
        let payload = self
            .exchange(&mut link, &mut req, &doing)
            .map_err(|e| self.error(name, e))?;
        match parse_created(&payload) {
            Ok(values) => Ok((id, values)),
            Err(m) => Err(self.error(name, self.malformed(&mut link, &m, &doing))),
        }
    }

    /// The numbers of a `NUMBERS` answer into `out`.
    fn numbers(
        &self,
        strategy: &str,
        request: &mut Frame,
        doing: &str,
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        let mut link = self.lock();
        let payload = self
            .exchange(&mut link, request, doing)
            .map_err(|e| self.error(strategy, e))?;
        parse_numbers(&payload, out)
            .map_err(|m| self.error(strategy, self.malformed(&mut link, &m, doing)))
    }

    fn destroy(&self, id: u64) {
        let mut link = self.lock();
        if link.dead.is_none() {
            if let Some(w) = link.stdin.as_mut() {
                let _ = w.write_all(Frame::new(DESTROY).u64(id).finish());
            }
        }
    }
}

/// The value names and senses of a `CREATED` answer.
fn parse_created(payload: &[u8]) -> Result<Vec<(String, Sense)>, String> {
    let mut f = Fields(payload);
    if f.u8()? != CREATED {
        return Err("not CREATED".to_string());
    }
    let n = f.u32()?;
    let mut values = Vec::new();
    for _ in 0..n {
        let v = f.str()?;
        let sense = if f.u8()? == 0 {
            Sense::Maximise
        } else {
            Sense::Minimise
        };
        values.push((v, sense));
    }
    f.end()?;
    Ok(values)
}

/// The numbers of a `NUMBERS` answer into `out`, which must hold exactly as many.
fn parse_numbers(payload: &[u8], out: &mut [f64]) -> Result<(), String> {
    let mut f = Fields(payload);
    if f.u8()? != NUMBERS {
        return Err("not NUMBERS".to_string());
    }
    let n = f.usize()?;
    if n != out.len() {
        return Err(format!("{n} numbers, expected {}", out.len()));
    }
    f.f64s_into(out)?;
    f.end()
}

impl Drop for Connection {
    fn drop(&mut self) {
        let link = self.link.get_mut().unwrap_or_else(|e| e.into_inner());
        // End of stdin: the child leaves its loop and exits.
        link.stdin = None;
        if link.dead.is_none() {
            reap(&mut link.child, Duration::from_millis(500));
        }
    }
}

/// A sampler running in a plugin host process. Its output is checked again on this side.
pub(crate) struct RemoteSampler {
    conn: Arc<Connection>,
    name: String,
    id: u64,
}

impl RemoteSampler {
    pub(crate) fn create(
        conn: Arc<Connection>,
        name: &str,
        params: &[(String, String)],
    ) -> Result<Self, PluginError> {
        let (id, _) = conn.create(StrategyKind::Sampler, name, params)?;
        Ok(Self {
            conn,
            name: name.to_string(),
            id,
        })
    }
}

impl Drop for RemoteSampler {
    fn drop(&mut self) {
        self.conn.destroy(self.id);
    }
}

impl Sampler for RemoteSampler {
    fn sample(&self, n: usize, dims: usize, seed: u64, out: &mut [f64]) -> Result<(), PluginError> {
        crate::host::check_sample_buffer(&self.name, n, dims, out.len())?;
        let mut req = Frame::new(SAMPLE);
        req.u64(self.id).u64(n as u64).u64(dims as u64).u64(seed);
        self.conn.numbers(&self.name, &mut req, "sampling", out)?;
        check_coordinates(&self.name, out, dims)
    }
}

/// An objective running in a plugin host process. Its values are checked again on this side.
pub(crate) struct RemoteObjective {
    conn: Arc<Connection>,
    name: String,
    id: u64,
    values: Vec<(String, Sense)>,
}

impl RemoteObjective {
    pub(crate) fn create(
        conn: Arc<Connection>,
        name: &str,
        params: &[(String, String)],
    ) -> Result<Self, PluginError> {
        let (id, values) = conn.create(StrategyKind::Objective, name, params)?;
        Ok(Self {
            conn,
            name: name.to_string(),
            id,
            values,
        })
    }
}

impl Drop for RemoteObjective {
    fn drop(&mut self) {
        self.conn.destroy(self.id);
    }
}

impl Objective for RemoteObjective {
    fn values(&self) -> Vec<(String, Sense)> {
        self.values.clone()
    }

    fn evaluate(
        &self,
        nominal: &StabilitySample,
        samples: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        crate::host::check_value_buffer(&self.name, self.values.len(), out.len())?;
        let mut req = Frame::new(EVALUATE);
        req.u64(self.id).sample(nominal).u64(samples.len() as u64);
        for s in samples {
            req.sample(s);
        }
        self.conn.numbers(&self.name, &mut req, "evaluating", out)?;
        check_values(&self.name, out, &self.values)
    }
}

// ---------------------------------------------------------------------------------------------
// The child side

/// The protocol's input and output: the process's stdin and stdout as they were at start. Then
/// fd 1 is pointed at stderr and fd 0 at /dev/null, so that what a plugin prints, or reads,
/// does not mix with the protocol.
#[cfg(unix)]
fn protocol_streams() -> io::Result<(File, File)> {
    use std::os::fd::{AsFd, AsRawFd};
    use std::os::raw::c_int;
    extern "C" {
        fn dup2(old: c_int, new: c_int) -> c_int;
    }
    let input = File::from(io::stdin().as_fd().try_clone_to_owned()?);
    let output = File::from(io::stdout().as_fd().try_clone_to_owned()?);
    let null = File::open("/dev/null")?;
    // SAFETY: dup2 on descriptors this process owns; 0, 1 and 2 stay open.
    let ok = unsafe { dup2(2, 1) >= 0 && dup2(null.as_raw_fd(), 0) >= 0 };
    if !ok {
        return Err(io::Error::last_os_error());
    }
    Ok((input, output))
}

#[cfg(not(unix))]
fn protocol_streams() -> io::Result<(File, File)> {
    Err(io::Error::other(
        "out-of-process plugins need a Unix system",
    ))
}

/// Exits when the parent does (it was killed, say), even while a plugin call loops: a thread
/// polls the parent's id, which changes when the child is orphaned.
#[cfg(unix)]
fn exit_with_parent() {
    use std::os::raw::c_int;
    extern "C" {
        fn _exit(status: c_int) -> !;
    }
    let parent = std::os::unix::process::parent_id();
    let _ = std::thread::Builder::new()
        .name("parent-watch".into())
        .spawn(move || loop {
            std::thread::sleep(Duration::from_millis(500));
            if std::os::unix::process::parent_id() != parent {
                // SAFETY: ends the process at once, without running the plugin's destructors
                // (its other thread may be anywhere).
                unsafe { _exit(3) };
            }
        });
}

#[cfg(not(unix))]
fn exit_with_parent() {}

enum Made {
    Sampler(Arc<dyn Sampler>),
    Objective(Arc<dyn Objective>, usize),
}

/// The main of a plugin host process (`towsteer plugin-host LIBRARY`, `towsteer-plugin-host
/// LIBRARY`): loads `library` in process, then answers the requests that arrive on stdin until
/// it closes. Returns the process's exit code: 0 at the end of stdin, 1 when the protocol
/// streams fail. Not meant to be called otherwise: it takes over stdin and stdout.
pub fn serve_plugin_host(library: &Path) -> std::process::ExitCode {
    use std::process::ExitCode;
    let (mut input, mut output) = match protocol_streams() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("towsteer plugin host: {e}");
            return ExitCode::FAILURE;
        }
    };
    exit_with_parent();
    let reg = Registry::new().with_isolation(Isolation::InProcess);
    let mut send = |f: &mut Frame| output.write_all(f.finish());
    if let Err(e) = reg.load_library(library) {
        let _ = send(&mut put_error(&e));
        return ExitCode::SUCCESS;
    }
    let strategies = reg.strategies();
    let mut hello = Frame::new(HELLO);
    hello
        .u32(MAGIC)
        .u32(PROTOCOL_VERSION)
        .u32(strategies.len() as u32);
    for s in &strategies {
        hello
            .u8(match s.kind {
                StrategyKind::Sampler => 0,
                StrategyKind::Objective => 1,
            })
            .str(&s.name)
            .str(&s.description)
            .u32(s.parameters.len() as u32);
        for p in &s.parameters {
            hello.str(&p.name);
            match &p.default {
                Some(d) => hello.u8(1).str(d),
                None => hello.u8(0),
            };
            hello.str(&p.description);
        }
    }
    if send(&mut hello).is_err() {
        return ExitCode::FAILURE;
    }
    let mut made: HashMap<u64, Made> = HashMap::new();
    let mut buffer = Vec::new();
    loop {
        let payload = match read_frame(&mut input) {
            Ok(Some(p)) => p,
            Ok(None) => return ExitCode::SUCCESS,
            Err(_) => return ExitCode::FAILURE,
        };
        let answer = answer(&reg, &mut made, &mut buffer, &payload);
        let mut frame = match answer {
            Ok(Some(f)) => f,
            Ok(None) => continue,
            Err(e) => put_error(&e),
        };
        if send(&mut frame).is_err() {
            return ExitCode::FAILURE;
        }
    }
}

fn answer(
    reg: &Registry,
    made: &mut HashMap<u64, Made>,
    buffer: &mut Vec<f64>,
    payload: &[u8],
) -> Result<Option<Frame>, PluginError> {
    let bad = |m: String| PluginError::Strategy {
        strategy: String::new(),
        message: format!("plugin host: malformed request ({m})"),
    };
    let mut f = Fields(payload);
    let tag = f.u8().map_err(bad)?;
    let id = f.u64().map_err(bad)?;
    match tag {
        CREATE => {
            let kind = f.u8().map_err(bad)?;
            let name = f.str().map_err(bad)?;
            let n = f.u32().map_err(bad)?;
            let mut params = Vec::new();
            for _ in 0..n {
                params.push((f.str().map_err(bad)?, f.str().map_err(bad)?));
            }
            f.end().map_err(bad)?;
            let given: Vec<(&str, &str)> = params
                .iter()
                .map(|(k, v)| (k.as_str(), v.as_str()))
                .collect();
            let mut frame = Frame::new(CREATED);
            if kind == StrategyKind::Sampler as u8 {
                made.insert(id, Made::Sampler(reg.sampler(&name, &given)?));
                frame.u32(0);
            } else {
                let o = reg.objective(&name, &given)?;
                let values = o.values();
                frame.u32(values.len() as u32);
                for (v, s) in &values {
                    frame.str(v).u8(*s as u8);
                }
                made.insert(id, Made::Objective(o, values.len()));
            }
            Ok(Some(frame))
        }
        DESTROY => {
            made.remove(&id);
            Ok(None)
        }
        SAMPLE => {
            let (n, dims, seed) = (
                f.usize().map_err(bad)?,
                f.usize().map_err(bad)?,
                f.u64().map_err(bad)?,
            );
            f.end().map_err(bad)?;
            let Some(Made::Sampler(s)) = made.get(&id) else {
                return Err(bad(format!("no sampler {id}")));
            };
            let len = n
                .checked_mul(dims)
                .ok_or_else(|| bad("n * dims overflows".into()))?;
            buffer.clear();
            buffer.resize(len, 0.0);
            s.sample(n, dims, seed, buffer)?;
            Ok(Some(numbers(buffer)))
        }
        EVALUATE => {
            let nominal = f.sample().map_err(bad)?;
            let n = f.usize().map_err(bad)?;
            if n > f.0.len() / 32 {
                return Err(bad(format!("{n} samples in {} bytes", f.0.len())));
            }
            let samples = (0..n)
                .map(|_| f.sample())
                .collect::<Result<Vec<_>, _>>()
                .map_err(bad)?;
            f.end().map_err(bad)?;
            let Some(Made::Objective(o, count)) = made.get(&id) else {
                return Err(bad(format!("no objective {id}")));
            };
            buffer.clear();
            buffer.resize(*count, 0.0);
            o.evaluate(&nominal, &samples, buffer)?;
            Ok(Some(numbers(buffer)))
        }
        other => Err(bad(format!("unknown request {other}"))),
    }
}

fn numbers(xs: &[f64]) -> Frame {
    let mut f = Frame::new(NUMBERS);
    f.u64(xs.len() as u64).f64s(xs);
    f
}
