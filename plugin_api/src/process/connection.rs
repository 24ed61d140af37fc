//! The host side of one plugin host process: starting it, reading its `HELLO`, one request in
//! flight at a time within the timeout, and killing or reaping the child when it is gone.

use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, ExitStatus, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use super::protocol::{
    get_error, parse_created, parse_numbers, read_frame, Fields, Frame, CREATE, DESTROY, ERROR,
    HELLO, MAGIC, PROTOCOL_VERSION,
};
use super::{PluginHost, PLUGIN_HOST_VAR, PLUGIN_TIMEOUT_VAR};
use crate::{ParameterInfo, PluginError, Sense, StrategyKind};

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
        let mut f = Fields::new(payload);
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
                    let mut f = Fields::new(&payload[1..]);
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
    pub(super) fn create(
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
    pub(super) fn numbers(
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

    pub(super) fn destroy(&self, id: u64) {
        let mut link = self.lock();
        if link.dead.is_none() {
            if let Some(w) = link.stdin.as_mut() {
                let _ = w.write_all(Frame::new(DESTROY).u64(id).finish());
            }
        }
    }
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
