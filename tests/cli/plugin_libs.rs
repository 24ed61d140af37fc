//! The plugin libraries the CLI's tests load, built with cargo into the workspace's target
//! directory once per test binary.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The workspace root (this package's directory).
fn workspace() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The cdylib of the workspace plugin crate `package`, built by `cargo build -p ...`.
pub fn rust_plugin(package: &str) -> PathBuf {
    static BUILT: OnceLock<HashMap<String, PathBuf>> = OnceLock::new();
    let built = BUILT.get_or_init(|| {
        // Each package and the name of its library target.
        let packages = [
            ("towsteer-example-plugin", "towsteer_plugin_example"),
            ("towsteer-misbehaving-plugin", "towsteer_misbehaving_plugin"),
            ("towsteer-builtin-strategies", "towsteer_plugin_builtin"),
        ];
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.arg("build")
            .arg("--message-format=json-render-diagnostics");
        for (p, _) in packages {
            cmd.args(["-p", p]);
        }
        let out = cmd.current_dir(workspace()).output().expect("cargo runs");
        assert!(
            out.status.success(),
            "cargo build of the plugin crates failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut map = HashMap::new();
        for line in String::from_utf8_lossy(&out.stdout).lines() {
            let Ok(msg) = serde_json::from_str::<serde_json::Value>(line) else {
                continue;
            };
            if msg["reason"] != "compiler-artifact" {
                continue;
            }
            let target = msg["target"]["name"].as_str().unwrap_or_default();
            let Some((name, _)) = packages.iter().find(|(_, t)| *t == target) else {
                continue;
            };
            for f in msg["filenames"].as_array().into_iter().flatten() {
                if let Some(f) = f
                    .as_str()
                    .filter(|f| f.ends_with(std::env::consts::DLL_SUFFIX))
                {
                    map.insert(name.to_string(), PathBuf::from(f));
                }
            }
        }
        map
    });
    built
        .get(package)
        .unwrap_or_else(|| panic!("cargo reported no shared library for {package}: {built:?}"))
        .clone()
}

/// A scratch directory for this test binary.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
