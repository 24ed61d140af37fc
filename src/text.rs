//! How the commands print numbers and reports.

use serde::Serialize;
use towsteer_optim::study::Margins;

use crate::messages::num;
use crate::Failure;

/// A speed as the tables print it: "31.150 m/s", or "none below 150 m/s" when there is none
/// below the ceiling `v_max`.
pub fn speed(v: Option<f64>, v_max: f64) -> String {
    v.map_or_else(
        || format!("none below {} m/s", num(v_max)),
        |v| format!("{v:.3} m/s"),
    )
}

/// The steering radius as the tables print it.
pub fn radius(r: Option<f64>) -> String {
    r.map_or_else(
        || "straight fibres".to_string(),
        |r| format!("min radius {r:.3} m"),
    )
}

/// The flutter margins as the tables print them, two lines with `label` columns of `width`.
pub fn margins(m: &Margins, v_max: f64, width: usize) -> String {
    let hump = m.hump_margin.map_or_else(
        || "none (no branch dips below the instability speed)".to_string(),
        |h| {
            format!(
                "damping ratio {:.3e} at {:.3} m/s, {:.3} Hz",
                h.damping_ratio, h.speed, h.frequency_hz
            )
        },
    );
    let at: Vec<String> = m
        .speeds_at_damping
        .iter()
        .map(|s| format!("{}: {}", s.damping_ratio, speed(s.speed, v_max)))
        .collect();
    format!(
        "{:width$}{hump}\n{:width$}{}\n",
        "hump margin",
        "at damping",
        at.join(", ")
    )
}

/// Prints the hump-margin warning of a reported design, if any, to standard error, after
/// `what` (which design it is).
pub fn warn(m: &Margins, what: &str) {
    if let Some(w) = &m.hump_margin_warning {
        eprintln!("{what}: {w}");
    }
}

/// Serialises a report as compact JSON.
pub fn json<T: Serialize>(v: &T) -> Result<String, Failure> {
    serde_json::to_string(v).map_err(|e| Failure::run(format!("cannot write JSON: {e}")))
}

/// Writes the files `files` (name, contents) into the directory `dir`, creating it if needed,
/// each file atomically (the workspace's one atomic writer). All or nothing: when one cannot be
/// written, those written before it are removed, and the directory too if this call made it.
pub fn write_files(dir: &std::path::Path, files: &[(String, String)]) -> Result<(), Failure> {
    let existed = dir.is_dir();
    std::fs::create_dir_all(dir).map_err(|e| {
        Failure::input(format!(
            "cannot create output directory {}: {e}",
            dir.display()
        ))
    })?;
    for (k, (name, contents)) in files.iter().enumerate() {
        let path = dir.join(name);
        if let Err(e) = towsteer_optim::checkpoint::write_atomic(&path, contents.as_bytes()) {
            for (written, _) in &files[..k] {
                let _ = std::fs::remove_file(dir.join(written));
            }
            if !existed {
                let _ = std::fs::remove_dir(dir);
            }
            return Err(e.into());
        }
    }
    Ok(())
}
