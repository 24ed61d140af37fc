//! `towsteer analyse`: one design as a table or JSON, or a JSON-lines batch in parallel.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use towsteer_core::PlateModel;

use crate::analysis::{analyse, Line, LineAnalyser};
use crate::settings::{Document, RunArgs};
use crate::Failure;

#[cfg(test)]
mod fuzz;
mod section;

/// Options of `towsteer analyse`.
#[derive(Debug, Args)]
pub struct AnalyseArgs {
    #[command(flatten)]
    settings: RunArgs,
    /// JSON-lines file of designs, e.g. {"layup":[0,-45,45],"t0":-13.84,"t1":62.83}; any setting
    /// may be given per line (a line of an earlier batch's output, with its "settings", reruns
    /// as it ran). Designs are evaluated in parallel, printed in input order.
    #[arg(long)]
    batch: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Leave out the flutter margins (hump margin, speeds at required damping ratios): about
    /// 30 ms a design on the paper's plate against 0.3 ms for the analysis itself, so a large
    /// batch that needs only the speeds runs about 100 times faster without them.
    #[arg(long)]
    no_margins: bool,
    /// Analyse a uniform wing section instead of the plate: `goland`, or a JSON file of
    /// section fields (half_span, chord, mass_per_length, inertia_per_length about the elastic
    /// axis, elastic_axis, centre_of_gravity, bending_stiffness, torsional_stiffness, ...;
    /// missing ones take the Goland values). Takes --aero and --v-max; the plate's settings do
    /// not apply.
    #[arg(long)]
    section: Option<String>,
}

/// Lines from which a batch shows a progress bar.
const BAR_LINES: usize = 100;

/// Runs the command.
pub fn run(args: &AnalyseArgs) -> Result<ExitCode, Failure> {
    if let Some(section) = &args.section {
        return section::run(section, &args.settings, args.json);
    }
    if let Some(path) = &args.batch {
        if !args.json {
            return Err(Failure::input("--batch writes JSON lines: add --json"));
        }
        args.settings.refuse(
            &["layup"],
            "analyse --batch",
            "every line gives its own layup",
        )?;
        let text = std::fs::read_to_string(path).map_err(|e| {
            Failure::input(format!("cannot read batch file {}: {e}", path.display()))
        })?;
        let base = args.settings.document()?;
        // The settings every line starts from must run themselves.
        base.run().map_err(Failure::input)?;
        return batch(&text, path, base, !args.no_margins);
    }
    let run = args.settings.run()?;
    let model = PlateModel::new(run.settings.clone())?;
    let report = analyse(&model, &run, !args.no_margins)?;
    for w in report.warnings() {
        eprintln!("{w}");
    }
    if args.json {
        println!("{}", crate::text::json(&run.record(&report))?);
    } else {
        print!("{}", crate::analysis::table(&report));
    }
    Ok(ExitCode::SUCCESS)
}

fn batch(
    text: &str,
    path: &std::path::Path,
    base: Document,
    margins: bool,
) -> Result<ExitCode, Failure> {
    if text
        .lines()
        .all(|l| l.trim_matches(['\u{feff}', ' ', '\t', '\r']).is_empty())
    {
        return Err(Failure::input(format!(
            "batch file {} holds no designs: give one JSON object a line, such as {{\"layup\":[0,-45,45],\"t0\":-13.84,\"t1\":62.83}}",
            path.display()
        )));
    }
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let stderr = std::io::stderr();
    let analyser = LineAnalyser::new(base, margins);
    let bad = batch_to(text, &analyser, &mut out, &mut stderr.lock(), true);
    Ok(if bad > 0 {
        ExitCode::from(crate::failure::EXIT_ERROR)
    } else {
        ExitCode::SUCCESS
    })
}

/// The non-empty lines of a batch with their line numbers.
fn lines(text: &str) -> Vec<(usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.trim_start_matches('\u{feff}').trim().is_empty())
        .collect()
}

/// Runs a batch, writing one JSON line per input line to `out` in input order, each as soon as
/// it and every line before it are done (the designs are analysed in parallel), and the errors
/// to `err`; a progress bar on standard error for long batches when `bar` is set. Returns the
/// number of lines that failed.
fn batch_to(
    text: &str,
    analyser: &LineAnalyser,
    out: &mut dyn Write,
    err: &mut dyn Write,
    bar: bool,
) -> usize {
    let lines = lines(text);
    let (tx, rx) = std::sync::mpsc::channel::<(usize, Line)>();
    let progress = (bar && lines.len() >= BAR_LINES)
        .then(|| crate::progress::bar(lines.len(), "analyse --batch", "designs"));
    let mut bad = 0;
    std::thread::scope(|scope| {
        let lines = &lines;
        scope.spawn(move || {
            let text: Vec<&str> = lines.iter().map(|(_, l)| *l).collect();
            crate::engine::lines(&text, analyser, tx);
        });
        // Print in input order: hold what finishes early until the lines before it are done.
        let mut pending: BTreeMap<usize, Line> = BTreeMap::new();
        let mut next = 0;
        for (i, result) in rx {
            pending.insert(i, result);
            while let Some(result) = pending.remove(&next) {
                let line = lines[next].0;
                match result {
                    Ok((json, warnings)) => {
                        for w in warnings {
                            let _ = writeln!(err, "line {line}: {w}");
                        }
                        let _ = writeln!(out, "{json}");
                    }
                    Err(msg) => {
                        bad += 1;
                        let _ = writeln!(err, "error: line {line}: {msg}");
                        let _ =
                            writeln!(out, "{}", serde_json::json!({ "line": line, "error": msg }));
                    }
                }
                let _ = out.flush();
                next += 1;
                if let Some(p) = &progress {
                    p.inc(1);
                }
            }
        }
    });
    if let Some(p) = progress {
        p.finish_and_clear();
    }
    if bad > 0 {
        let _ = writeln!(err, "error: {bad} of {} lines failed", lines.len());
    }
    bad
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::Value;

    fn run(text: &str) -> (Vec<Value>, String, usize) {
        let (mut out, mut err) = (Vec::new(), Vec::new());
        let analyser = LineAnalyser::new(Document::default(), true);
        let bad = batch_to(text, &analyser, &mut out, &mut err, false);
        let lines = String::from_utf8(out)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        (lines, String::from_utf8(err).unwrap(), bad)
    }

    /// Issue 18: a UTF-8 byte order mark broke line 1; issue 31: and any other line.
    #[test]
    fn a_byte_order_mark_is_not_part_of_a_line() {
        let (out, err, bad) = run(
            "\u{feff}{\"layup\":[0,-45,45],\"terms\":4}\n\u{feff}{\"layup\":[0],\"terms\":4}\n",
        );
        assert_eq!(bad, 0, "{err}");
        assert!(out[0]["flutter_speed"].is_number(), "{out:?}");
        assert_eq!(out[1]["layup"], serde_json::json!([0.0]));
    }

    /// Issue 18: duplicate keys silently took the last value.
    #[test]
    fn duplicate_keys_are_rejected_with_the_line_number() {
        let text = "{\"layup\":[0],\"terms\":4}\n{\"layup\":[0],\"t0\":1,\"terms\":4,\"t0\":2}\n";
        let (out, err, bad) = run(text);
        assert_eq!(bad, 1);
        assert!(err.contains("error: line 2: duplicate key \"t0\""), "{err}");
        assert_eq!(out[1]["line"], 2);
    }

    /// Issue 18: the batch accepted 10^6-ply layups (the C API caps at 1000): one limit.
    #[test]
    fn layups_over_the_ply_limit_are_rejected() {
        let plies = vec!["0"; towsteer_core::structure::laminate::MAX_PLIES + 1].join(",");
        let (_, err, bad) = run(&format!("{{\"layup\":[{plies}]}}\n"));
        assert_eq!(bad, 1);
        assert!(err.contains("must lie in [1, 1000], got 1001"), "{err}");
        assert!(crate::settings::parse_layup(&plies).is_err());
    }

    /// The output follows the input order, whatever order the lines finish in.
    #[test]
    fn output_lines_follow_the_input_order() {
        let text: String = (0..40)
            .map(|k| {
                format!(
                    "{{\"layup\":[0,-45,45],\"t0\":{k},\"terms\":{}}}\n",
                    2 + k % 5
                )
            })
            .collect();
        let (out, err, bad) = run(&text);
        assert_eq!(bad, 0, "{err}");
        for (k, v) in out.iter().enumerate() {
            assert_eq!(v["t0"], k as f64);
        }
    }

    /// Issue 31: a line of a batch's output (with its settings) reruns to the same report.
    #[test]
    fn an_output_line_reruns_to_itself() {
        let (out, err, bad) = run(
            "{\"layup\":[0,-45,45],\"t0\":-13.84,\"t1\":62.83,\"terms\":6,\"air_density\":1.1}\n",
        );
        assert_eq!(bad, 0, "{err}");
        let again = run(&format!("{}\n", out[0]));
        assert_eq!(again.0[0], out[0]);
        assert_eq!(out[0]["settings"]["air_density"], 1.1);
    }
}
