//! Issue 31, item 7: the README matches the tool. Every command the README shows as
//! `$ cargo run --release -q -- ARGS` is run (in a scratch directory, so that the files it
//! writes land there), and what it prints must be the lines the README shows under it, line for
//! line; `…` in a README line stands for any text (a time, the end of a long JSON line), and a
//! line of only `…` for any lines. Output that the README shows starting with `error:` is the
//! standard error of a command that must exit 1. `$ cat FILE` shows a file the next commands
//! read: its lines are written to FILE. Any other `$` line is an error, so that every example
//! stays one this test runs.

use std::path::{Path, PathBuf};
use std::process::Command;

/// One command of the README and what it prints there.
#[derive(Debug)]
struct Example {
    /// The README line of the command (1-based).
    line: usize,
    /// What follows `$ `.
    command: String,
    /// The lines shown under it.
    shown: Vec<String>,
}

/// The `$` commands of the indented blocks of `readme`, in order.
fn examples(readme: &str) -> Vec<Example> {
    let mut out: Vec<Example> = Vec::new();
    let mut in_block = false;
    for (i, line) in readme.lines().enumerate() {
        let indented = line.strip_prefix("    ");
        match indented {
            Some(text) if text.starts_with("$ ") => {
                out.push(Example {
                    line: i + 1,
                    command: text[2..].trim().to_string(),
                    shown: Vec::new(),
                });
                in_block = true;
            }
            Some(text) if in_block && !text.trim().is_empty() => {
                if let Some(e) = out.last_mut() {
                    e.shown.push(text.trim_end().to_string());
                }
            }
            _ => in_block = false,
        }
    }
    out
}

/// Whether the printed line `got` is the README's line `shown` (`…` matching any text).
fn matches(shown: &str, got: &str) -> bool {
    let parts: Vec<&str> = shown.split('…').collect();
    if parts.len() == 1 {
        return shown == got.trim_end();
    }
    let got = got.trim_end();
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !got.starts_with(first) || got.len() < first.len() + last.len() || !got.ends_with(last) {
        return false;
    }
    let mut rest = &got[first.len()..got.len() - last.len()];
    for p in &parts[1..parts.len() - 1] {
        match rest.find(p) {
            Some(at) => rest = &rest[at + p.len()..],
            None => return false,
        }
    }
    true
}

/// Whether the printed lines are the README's, a README line of only `…` standing for any lines.
fn same_lines(shown: &[String], printed: &[&str]) -> bool {
    match shown.split_first() {
        None => printed.is_empty(),
        Some((first, rest)) if first == "…" => {
            (0..=printed.len()).any(|skip| same_lines(rest, &printed[skip..]))
        }
        Some((first, rest)) => printed
            .split_first()
            .is_some_and(|(p, more)| matches(first, p) && same_lines(rest, more)),
    }
}

fn run(dir: &Path, e: &Example) -> Result<(), String> {
    let words: Vec<&str> = e.command.split_whitespace().collect();
    if let ["cat", file] = words[..] {
        let text: String = e.shown.iter().map(|l| format!("{l}\n")).collect();
        std::fs::write(dir.join(file), text).map_err(|err| err.to_string())?;
        return Ok(());
    }
    let Some(args) = e.command.strip_prefix("cargo run --release -q -- ") else {
        return Err(format!(
            "README line {}: `$ {}` is not a command this test runs",
            e.line, e.command
        ));
    };
    let ran;
    let o = if args == "reproduce" {
        // The paper's whole study: run once, for this test and the one of what it writes.
        &crate::reproduce::paper_run().1
    } else {
        ran = Command::new(env!("CARGO_BIN_EXE_towsteer"))
            .args(args.split_whitespace())
            .current_dir(dir)
            .env_remove("TOWSTEER_PLUGIN_PATH")
            .output()
            .map_err(|err| err.to_string())?;
        &ran
    };
    let refusal = e.shown.first().is_some_and(|l| l.starts_with("error:"));
    let stdout = String::from_utf8_lossy(if refusal { &o.stderr } else { &o.stdout });
    let printed: Vec<&str> = stdout.lines().collect();
    let exit_ok = if refusal {
        o.status.code() == Some(1)
    } else {
        o.status.success()
    };
    if !exit_ok || !same_lines(&e.shown, &printed) {
        return Err(format!(
            "README line {}: `$ {}` (exit {:?}) printed\n{}\nand the README shows\n{}\n(stderr: {})",
            e.line,
            e.command,
            o.status.code(),
            stdout,
            e.shown.join("\n"),
            String::from_utf8_lossy(&o.stderr)
        ));
    }
    Ok(())
}

#[test]
fn wildcards_match_any_text() {
    assert!(matches("in … s", "in 13.1 s"));
    assert!(matches("{\"a\":1,…}", "{\"a\":1,\"b\":2}"));
    assert!(matches("a … c … e", "a b c d e"));
    assert!(!matches("a … c", "a b d"));
    assert!(!matches("exact", "exact but more"));
    let shown = |t: &[&str]| t.iter().map(|l| l.to_string()).collect::<Vec<_>>();
    assert!(same_lines(&shown(&["a", "…", "d"]), &["a", "b", "c", "d"]));
    assert!(same_lines(&shown(&["a", "…"]), &["a"]));
    assert!(!same_lines(&shown(&["a", "…", "d"]), &["a", "b"]));
}

#[test]
fn every_command_of_the_readme_prints_what_the_readme_shows() {
    let readme = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("README.md");
    let text = std::fs::read_to_string(&readme).unwrap();
    let all = examples(&text);
    assert!(all.len() >= 15, "{} examples found", all.len());
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("readme");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let failures: Vec<String> = all.iter().filter_map(|e| run(&dir, e).err()).collect();
    assert!(
        failures.is_empty(),
        "{} of {} README examples differ:\n\n{}",
        failures.len(),
        all.len(),
        failures.join("\n\n")
    );
}
