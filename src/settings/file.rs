//! Reading a settings file: TOML (the form `towsteer settings --print` writes), or JSON: a
//! settings object, or the JSON report of an earlier run, whose `settings` object is read.
//! Every key comes back with the line it is on, for the messages.

use std::path::Path;

use serde_json::Value;

use super::Source;
use crate::Failure;

/// The keys of the settings file `path` with their values and lines.
pub fn load(path: &Path) -> Result<Vec<(String, Value, Source)>, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("cannot read --settings {}: {e}", path.display())))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let is_json =
        path.extension().is_some_and(|e| e == "json") || text.trim_start().starts_with('{');
    let fields = if is_json {
        json_fields(path, text)?
    } else {
        toml_fields(path, text)?
    };
    Ok(fields
        .into_iter()
        .map(|(k, v, line)| {
            let source = Source::File {
                path: path.to_path_buf(),
                line,
            };
            (k, v, source)
        })
        .collect())
}

type Fields = Vec<(String, Value, Option<usize>)>;

fn toml_fields(path: &Path, text: &str) -> Result<Fields, Failure> {
    let table: toml::Table = toml::from_str(text).map_err(|e| {
        Failure::input(format!(
            "--settings {}: not a TOML settings file: {}",
            path.display(),
            e.to_string().trim_end()
        ))
    })?;
    let mut out = Vec::new();
    for (k, v) in table {
        let line = line_of_toml_key(text, &k);
        if let toml::Value::Table(_) = v {
            return Err(Failure::input(format!(
                "--settings {}{}: [{k}] is a table; the settings are flat keys such as v_max = 60 (towsteer settings --print writes them)",
                path.display(),
                line.map_or(String::new(), |l| format!(" line {l}"))
            )));
        }
        let value = serde_json::to_value(&v).map_err(|e| {
            Failure::input(format!(
                "--settings {}{}: {k} cannot be read: {e}",
                path.display(),
                line.map_or(String::new(), |l| format!(" line {l}"))
            ))
        })?;
        out.push((k, value, line));
    }
    Ok(out)
}

/// The line (1-based) of the flat TOML key `key`: the first line that assigns it.
fn line_of_toml_key(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            let rest = l
                .strip_prefix(key)
                .or_else(|| l.strip_prefix(&format!("\"{key}\"")))
                .or_else(|| l.strip_prefix(&format!("'{key}'")));
            rest.is_some_and(|r| r.trim_start().starts_with('='))
        })
        .map(|i| i + 1)
}

fn json_fields(path: &Path, text: &str) -> Result<Fields, Failure> {
    let value: Value = serde_json::from_str(text).map_err(|e| {
        Failure::input(format!(
            "--settings {}: not a JSON settings object or report: {e}",
            path.display()
        ))
    })?;
    let Value::Object(mut top) = value else {
        return Err(Failure::input(format!(
            "--settings {}: a JSON settings file holds one object (a report's \"settings\" or the settings themselves)",
            path.display()
        )));
    };
    // A report: its settings object, which is written last.
    let (object, report) = match top.remove("settings") {
        Some(Value::Object(s)) => (s, true),
        Some(_) => {
            return Err(Failure::input(format!(
                "--settings {}: its \"settings\" is not an object",
                path.display()
            )))
        }
        None => (top, false),
    };
    Ok(object
        .into_iter()
        .map(|(k, v)| {
            let needle = format!("\"{k}\"");
            let at = if report {
                text.rfind(&needle)
            } else {
                text.find(&needle)
            };
            let line = at.map(|i| text[..i].matches('\n').count() + 1);
            (k, v, line)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_keys_are_found_on_their_lines() {
        let text = "# comment\nlayup = [0, 45]\n\n  v_max = 60.0\n\"terms\" = 4\n";
        assert_eq!(line_of_toml_key(text, "layup"), Some(2));
        assert_eq!(line_of_toml_key(text, "v_max"), Some(4));
        assert_eq!(line_of_toml_key(text, "terms"), Some(5));
        assert_eq!(line_of_toml_key(text, "t0"), None);
    }
}
