//! Checkpoints: optimiser states as JSON, written atomically (a temporary file in the same
//! directory, flushed to disk, then renamed over the target), so that a run killed at any moment
//! leaves either the previous checkpoint or the new one, never a torn file.

use std::fs;
use std::io::Write;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::error::OptimError;

fn fail(path: &Path, message: impl ToString) -> OptimError {
    OptimError::Checkpoint {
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

/// Writes `contents` to `path` atomically.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), OptimError> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| fail(path, "not a file path"))?
        .to_string_lossy()
        .into_owned();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(fail(path, e));
    }
    Ok(())
}

/// Saves a state as JSON, atomically.
pub fn save<T: Serialize>(path: &Path, state: &T) -> Result<(), OptimError> {
    let json = serde_json::to_vec_pretty(state).map_err(|e| fail(path, e))?;
    write_atomic(path, &json)
}

/// Loads a state saved by [`save`].
pub fn load<T: DeserializeOwned>(path: &Path) -> Result<T, OptimError> {
    let bytes = fs::read(path).map_err(|e| fail(path, e))?;
    serde_json::from_slice(&bytes)
        .map_err(|e| fail(path, format!("not a checkpoint of this run: {e}")))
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
