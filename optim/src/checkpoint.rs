//! Checkpoints: optimiser states as JSON, written atomically (a temporary file in the same
//! directory, flushed to disk, then renamed over the target), so that a run killed at any moment
//! leaves either the previous checkpoint or the new one, never a torn file.
//!
//! A checkpoint is the envelope `{"format": FORMAT, "digest": "<16 hex digits>", "state": ...}`
//! whose digest is the 64-bit FNV-1a hash of the compact JSON text of `state` as serde_json
//! writes it. The digest detects corruption (a changed, lost or added byte, a truncated file),
//! not deliberate forgery; the optimisers also check every field of a state they resume and
//! re-evaluate its best design before reporting it.
//!
//! [`write_atomic`] is the one atomic writer of the workspace (the CLI writes its results with
//! it too): it refuses to replace anything but a regular file, and removes the temporaries that
//! a writer killed between its write and its rename left behind.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::OptimError;

/// Where and how a run keeps its checkpoint.
#[derive(Debug, Clone, Copy)]
pub struct Checkpointing<'a> {
    /// The checkpoint file, written after every generation.
    pub path: &'a Path,
    /// Continue from the file if it exists.
    pub resume: bool,
    /// Describes the problem; resuming a checkpoint of another problem is an error.
    pub fingerprint: &'a str,
}

/// A run's resumable state, as DE and GDE3 save it after every generation.
pub(crate) trait RunState: Serialize + DeserializeOwned {
    /// The options of the run that wrote it.
    type Options: PartialEq + Copy;
    /// The caller's description of the problem.
    fn fingerprint(&self) -> &str;
    /// Whether `options` continue the run of this state: the same options in everything but
    /// the number of generations.
    fn continues(&self, options: &Self::Options) -> bool;
    /// The generator.
    fn rng(&self) -> &RngState;
}

/// The state a run continues from: the checkpoint when resuming is asked for and the file
/// exists, refused when another problem or other options wrote it and when `check` (the
/// optimiser's check of every field) finds it invalid; None for a fresh run. Either way the
/// stale temporaries of the checkpoint are removed.
pub(crate) fn resume<S: RunState>(
    checkpointing: Option<Checkpointing<'_>>,
    options: &S::Options,
    check: impl FnOnce(&S) -> Result<(), String>,
) -> Result<Option<S>, OptimError> {
    let resumed = match checkpointing {
        Some(c) if c.resume && c.path.exists() => {
            let s: S = load(c.path)?;
            if s.fingerprint() != c.fingerprint || !s.continues(options) {
                return Err(mismatch(c.path));
            }
            check(&s).map_err(|e| invalid(c.path, e))?;
            Some(s)
        }
        _ => None,
    };
    if let Some(c) = checkpointing {
        clean_stale_temporaries(c.path);
    }
    Ok(resumed)
}

/// The fingerprint a fresh run records: the checkpoint's, empty without one.
pub(crate) fn fingerprint(checkpointing: Option<Checkpointing<'_>>) -> String {
    checkpointing
        .map(|c| c.fingerprint.to_string())
        .unwrap_or_default()
}

/// The generator of `state` (errors name the checkpoint file).
pub(crate) fn generator<S: RunState>(
    state: &S,
    checkpointing: Option<Checkpointing<'_>>,
) -> Result<rand_chacha::ChaCha8Rng, OptimError> {
    let path = checkpointing
        .map(|c| c.path)
        .unwrap_or(Path::new("checkpoint"));
    state.rng().restore(path)
}

/// Saves `state` after a generation when the run keeps a checkpoint.
pub(crate) fn save_if<S: RunState>(
    checkpointing: Option<Checkpointing<'_>>,
    state: &S,
) -> Result<(), OptimError> {
    match checkpointing {
        Some(c) => save(c.path, state),
        None => Ok(()),
    }
}

/// The format tag of a checkpoint envelope.
pub const FORMAT: &str = "towsteer-checkpoint/2";

/// The largest checkpoint [`load`] reads (bytes).
pub const MAX_CHECKPOINT_BYTES: u64 = 256 << 20;

fn fail(path: &Path, message: impl ToString) -> OptimError {
    OptimError::Checkpoint {
        path: path.display().to_string(),
        message: message.to_string(),
    }
}

fn write_error(path: &Path, message: impl ToString) -> OptimError {
    OptimError::Write {
        path: path.display().to_string(),
        message: message.to_string(),
    }
}

/// The error for a checkpoint written by another problem or with other options.
pub(crate) fn mismatch(path: &Path) -> OptimError {
    fail(
        path,
        "was written by a run with other options or another problem; remove it or drop --resume",
    )
}

/// The error for a checkpoint whose content is not a state of this run.
pub(crate) fn invalid(path: &Path, message: impl std::fmt::Display) -> OptimError {
    fail(
        path,
        format!("is not a valid checkpoint of this run: {message}; remove it or drop --resume"),
    )
}

/// 64-bit FNV-1a of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Reads at most `max` bytes of the regular file `path`; a longer file, or one that is not a
/// regular file (a FIFO or a device such as /dev/zero, which never ends), is an error.
pub fn read_bounded(path: &Path, max: u64) -> Result<Vec<u8>, String> {
    let meta = fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err(format!(
            "is {}, not a regular file",
            kind(&meta.file_type())
        ));
    }
    let mut bytes = Vec::new();
    fs::File::open(path)
        .and_then(|f| f.take(max + 1).read_to_end(&mut bytes))
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > max {
        return Err(format!("is larger than the limit of {max} bytes"));
    }
    Ok(bytes)
}

fn kind(t: &fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_symlink() {
        "a symbolic link"
    } else if t.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

fn temporary_prefix(name: &str) -> String {
    format!(".{name}.tmp-")
}

/// Removes the temporaries `.NAME.tmp-PID` of `path` whose writer (process PID) is gone: what a
/// writer killed between its write and its rename leaves behind. Only regular files are
/// removed; on systems without /proc nothing is.
pub fn clean_stale_temporaries(path: &Path) {
    let (Some(dir), Some(name)) = (parent_dir(path), path.file_name()) else {
        return;
    };
    if !Path::new("/proc/self").exists() {
        return;
    }
    let prefix = temporary_prefix(&name.to_string_lossy());
    let Ok(entries) = fs::read_dir(&dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let file = file.to_string_lossy();
        let Some(pid) = file
            .strip_prefix(&prefix)
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        let alive = Path::new(&format!("/proc/{pid}")).exists();
        let regular = entry.file_type().is_ok_and(|t| t.is_file());
        if !alive && regular && pid != std::process::id() {
            let _ = fs::remove_file(entry.path());
        }
    }
}

fn parent_dir(path: &Path) -> Option<PathBuf> {
    path.file_name()?;
    Some(match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    })
}

/// Writes `contents` to `path` atomically: a new temporary `.NAME.tmp-PID` in the same
/// directory, flushed to disk, then renamed over `path`. The target must be absent or a
/// regular file: a FIFO, a symbolic link, a device or a directory is refused, not replaced.
/// Stale temporaries of `path` are removed first ([`clean_stale_temporaries`]).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), OptimError> {
    let dir = parent_dir(path).ok_or_else(|| write_error(path, "not a file path"))?;
    match fs::symlink_metadata(path) {
        Ok(meta) if !meta.file_type().is_file() => {
            return Err(write_error(
                path,
                format!(
                    "is {}: refusing to replace it (the target must be a regular file or absent)",
                    kind(&meta.file_type())
                ),
            ))
        }
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(write_error(path, e)),
    }
    clean_stale_temporaries(path);
    let name = path
        .file_name()
        .ok_or_else(|| write_error(path, "not a file path"))?
        .to_string_lossy()
        .into_owned();
    let tmp = dir.join(format!("{}{}", temporary_prefix(&name), std::process::id()));
    let _ = fs::remove_file(&tmp);
    let result = (|| {
        let mut f = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(write_error(path, e));
    }
    Ok(())
}

#[derive(Serialize, Deserialize)]
struct Envelope {
    format: String,
    digest: String,
    state: serde_json::Value,
}

fn digest_of(state: &serde_json::Value) -> Result<String, serde_json::Error> {
    Ok(format!("{:016x}", fnv1a64(&serde_json::to_vec(state)?)))
}

/// Saves a state as JSON with its digest, atomically.
pub fn save<T: Serialize>(path: &Path, state: &T) -> Result<(), OptimError> {
    let state = serde_json::to_value(state).map_err(|e| fail(path, e))?;
    let envelope = Envelope {
        format: FORMAT.to_string(),
        digest: digest_of(&state).map_err(|e| fail(path, e))?,
        state,
    };
    let json = serde_json::to_vec_pretty(&envelope).map_err(|e| fail(path, e))?;
    write_atomic(path, &json)
}

/// Loads a state saved by [`save`], checking its format tag and digest (at most
/// [`MAX_CHECKPOINT_BYTES`] are read). The caller checks the fields.
pub fn load<T: DeserializeOwned>(path: &Path) -> Result<T, OptimError> {
    let bytes = read_bounded(path, MAX_CHECKPOINT_BYTES).map_err(|e| fail(path, e))?;
    let envelope: Envelope = serde_json::from_slice(&bytes)
        .map_err(|e| invalid(path, format!("not a checkpoint envelope: {e}")))?;
    if envelope.format != FORMAT {
        return Err(invalid(
            path,
            format!("format \"{}\", expected \"{FORMAT}\"", envelope.format),
        ));
    }
    let digest = digest_of(&envelope.state).map_err(|e| fail(path, e))?;
    if digest != envelope.digest {
        return Err(invalid(
            path,
            format!(
                "its digest {} does not match its content ({digest}): the file is corrupted",
                envelope.digest
            ),
        ));
    }
    serde_json::from_value(envelope.state).map_err(|e| invalid(path, e))
}

/// The state of a ChaCha generator as (seed, word position), which restores it exactly.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct RngState {
    /// The 32-byte seed.
    pub seed: [u8; 32],
    /// The word position, as a decimal string (it is a u128).
    pub word_pos: String,
}

impl RngState {
    /// The state of `rng`.
    pub fn of(rng: &rand_chacha::ChaCha8Rng) -> Self {
        Self {
            seed: rng.get_seed(),
            word_pos: rng.get_word_pos().to_string(),
        }
    }

    /// The generator in this state.
    pub fn restore(&self, path: &Path) -> Result<rand_chacha::ChaCha8Rng, OptimError> {
        use rand::SeedableRng;
        let pos: u128 = self
            .word_pos
            .parse()
            .map_err(|_| fail(path, format!("bad generator position '{}'", self.word_pos)))?;
        let mut rng = rand_chacha::ChaCha8Rng::from_seed(self.seed);
        rng.set_word_pos(pos);
        Ok(rng)
    }
}
