//! `towsteer settings --print`: the settings a command would run with (the defaults, a settings
//! file, the flags), written as the TOML settings file every command reads back with
//! `--settings FILE`.

use std::fmt::Write as _;
use std::process::ExitCode;

use clap::Args;
use serde_json::Value;

use super::{key_of, range_of, Document, RunArgs, Source};
use crate::Failure;

/// Arguments of `towsteer settings`.
#[derive(Debug, Args)]
pub struct SettingsCommandArgs {
    /// Print the settings as a TOML settings file.
    #[arg(long)]
    print: bool,
    /// Print the settings as JSON (the `settings` object of the reports) instead.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    settings: RunArgs,
}

/// A TOML value of the document.
fn toml_value(v: &Value) -> String {
    match v {
        Value::Number(n) if n.is_f64() => {
            // The shortest text that reads back to the same f64, with a '.' or an exponent so
            // that TOML reads it as a float.
            let x = n.as_f64().unwrap_or(f64::NAN);
            format!("{x:?}")
        }
        Value::Number(n) => n.to_string(),
        Value::String(s) => toml::Value::String(s.clone()).to_string(),
        Value::Array(a) => {
            let items: Vec<String> = a.iter().map(toml_value).collect();
            format!("[{}]", items.join(", "))
        }
        Value::Bool(b) => b.to_string(),
        other => toml::Value::String(other.to_string()).to_string(),
    }
}

/// The document as a TOML settings file, each key with its flag, unit and range.
pub fn to_toml(doc: &Document) -> String {
    let mut out = String::from(
        "# towsteer settings: every command reads this file with --settings FILE, and each flag\n\
         # overrides the value here (towsteer settings --print writes it).\n",
    );
    let mut group = "";
    for (k, v, source) in doc.entries() {
        let key = key_of(k);
        let g = key.map_or("Other settings", |k| k.group);
        if g != group {
            let _ = write!(out, "\n# {g}\n");
            group = g;
        }
        let line = format!("{k} = {}", toml_value(v));
        let mut note = match key {
            Some(key) => {
                let unit = if key.unit == "-" {
                    String::new()
                } else {
                    format!(" ({})", key.unit)
                };
                let range = range_of(k).map_or(String::new(), |r| format!(", {r}"));
                format!("--{}: {}{unit}{range}", key.long, key.help)
            }
            None => String::new(),
        };
        match source {
            Source::File { path, .. } => {
                let _ = write!(note, "; from {}", path.display());
            }
            Source::Flag => note.push_str("; from its flag"),
            Source::Default | Source::Line => {}
        }
        if note.is_empty() {
            let _ = writeln!(out, "{line}");
        } else {
            let _ = writeln!(out, "{line:<28} # {note}");
        }
    }
    out
}

/// Runs `towsteer settings`.
pub fn run(args: &SettingsCommandArgs) -> Result<ExitCode, Failure> {
    if !(args.print || args.json) {
        return Err(Failure::input(
            "towsteer settings needs --print (the settings as TOML) or --json",
        ));
    }
    let doc = args.settings.document()?;
    // Only settings that run are written.
    doc.run().map_err(Failure::input)?;
    if args.json {
        println!("{}", crate::text::json(&doc)?);
    } else {
        print!("{}", to_toml(&doc));
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_toml_reads_back_to_the_same_document() {
        let doc = Document::default();
        let text = to_toml(&doc);
        let table: toml::Table = toml::from_str(&text).unwrap();
        for (k, v, _) in doc.entries() {
            let back = serde_json::to_value(&table[k]).unwrap();
            match (v.as_f64(), back.as_f64()) {
                (Some(a), Some(b)) if v.is_f64() => assert_eq!(a.to_bits(), b.to_bits(), "{k}"),
                _ => assert_eq!(&back, v, "{k}"),
            }
        }
    }
}
