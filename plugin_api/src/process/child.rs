//! The child side: the main loop of a plugin host process (`serve_plugin_host`), which loads one
//! library in process and answers requests, and the watchdog that ends it with its parent.

use std::collections::HashMap;
use std::fs::File;
use std::io::{self, Write};
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use super::protocol::{
    numbers, put_error, read_frame, Fields, Frame, CREATE, CREATED, DESTROY, EVALUATE, HELLO,
    MAGIC, PROTOCOL_VERSION, SAMPLE,
};
use crate::host::Isolation;
use crate::{Objective, PluginError, Registry, Sampler, StrategyKind};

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
    let mut f = Fields::new(payload);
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
            if n > f.left() / 32 {
                return Err(bad(format!("{n} samples in {} bytes", f.left())));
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
