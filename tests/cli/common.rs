//! What the command-line tests share: running the binary of this build and a scratch folder.

use std::path::PathBuf;
use std::process::{Command, Output};

/// `towsteer ARGS...`, run to completion.
pub fn towsteer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// An empty folder `name` under the test binary's temporary directory.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
