//! The flags of the settings: `--settings FILE` and one flag for each key of [`KEYS`] that this
//! build's core has, declared from the table (so a setting is added in one place).

use std::path::{Path, PathBuf};

use clap::{Arg, ArgMatches, Args, Command, FromArgMatches};
use serde_json::Value;
use towsteer_core::{Design, Settings, SettingsError};

use super::{available, file, range_of, Document, Key, Kind, Run, Source, KEYS};
use crate::messages::settings_error;
use crate::Failure;

/// `--settings FILE` and the flags of the settings; `AERO` says whether `--aero` is one of them.
#[derive(Debug, Clone, Default)]
pub struct SettingsArgs<const AERO: bool> {
    file: Option<PathBuf>,
    given: Vec<(&'static Key, String)>,
}

/// The help of a key's flag: what it means, its unit and its accepted range.
fn help(k: &Key) -> String {
    let unit = if k.unit == "-" {
        String::new()
    } else {
        format!(" ({})", k.unit)
    };
    let range = range_of(k.name).map_or(String::new(), |r| format!(", in {r}"));
    format!("{}{unit}{range}.", k.help)
}

fn value_name(k: &Key) -> &'static str {
    match k.kind {
        Kind::Layup => "DEG,DEG,...",
        Kind::Count => "N",
        Kind::Aero => "MODEL",
        Kind::Number => "X",
    }
}

impl<const AERO: bool> SettingsArgs<AERO> {
    fn keys() -> impl Iterator<Item = &'static Key> {
        available().filter(|k| AERO || k.name != "aero")
    }

    /// The keys whose flags were given, in the order of the table.
    pub fn given(&self) -> Vec<&'static Key> {
        self.given.iter().map(|(k, _)| *k).collect()
    }

    /// The settings file, if one was given.
    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }

    /// The settings document: the defaults, the file's keys over them, the flags over those.
    pub fn document(&self) -> Result<Document, Failure> {
        let mut doc = Document::default();
        if let Some(path) = &self.file {
            let fields = file::load(path)?;
            doc.merge(fields, &|k, s| describe(k, s))
                .map_err(Failure::input)?;
        }
        let flags = self
            .given
            .iter()
            .map(|(k, raw)| Ok((k.name.to_string(), parse_flag(k, raw)?, Source::Flag)))
            .collect::<Result<Vec<_>, Failure>>()?;
        doc.merge(flags, &|k, s| describe(k, s))
            .map_err(Failure::input)?;
        Ok(doc)
    }

    /// The run of the settings: validated settings, design and aerodynamic model.
    pub fn run(&self) -> Result<Run, Failure> {
        self.document()?.run().map_err(Failure::input)
    }

    /// The validated settings and design.
    pub fn resolve(&self) -> Result<(Settings, Design), Failure> {
        let run = self.run()?;
        Ok((run.settings, run.design))
    }

    /// Refuses the given flags among `unused` (keys), saying that `command` does not use them
    /// and `why`.
    pub fn refuse(&self, unused: &[&str], command: &str, why: &str) -> Result<(), Failure> {
        super::refuse(&self.given(), unused, command, why)
    }
}

/// The name of a key in a message, by where it was set.
fn describe(key: &str, source: &Source) -> String {
    match source {
        Source::File { path, line } => super::file_name(key, path, *line),
        Source::Line => format!("\"{key}\""),
        Source::Flag | Source::Default => {
            super::flag_of(key).map_or_else(|| key.to_string(), str::to_string)
        }
    }
}

/// A number of a flag: finite (JSON has no NaN), or the core's message naming the flag.
fn finite(k: &Key, x: f64) -> Result<Value, Failure> {
    if x.is_finite() {
        Ok(Value::from(x))
    } else {
        let e = SettingsError::NotFinite {
            field: k.name,
            value: x,
        };
        Err(Failure::input(settings_error(&e, &|_| {
            format!("--{}", k.long)
        })))
    }
}

/// The value of a key's flag as the document holds it.
fn parse_flag(k: &Key, raw: &str) -> Result<Value, Failure> {
    let flag = format!("--{}", k.long);
    let range = range_of(k.name).map_or(String::new(), |r| format!(" in {r}"));
    match k.kind {
        Kind::Number => match raw.trim().parse::<f64>() {
            Ok(x) => finite(k, x),
            Err(_) => Err(Failure::input(format!(
                "{flag} must be a number{range}, got '{raw}'"
            ))),
        },
        Kind::Count => match raw.trim().parse::<u64>() {
            Ok(n) => Ok(Value::from(n)),
            Err(_) => Err(Failure::input(format!(
                "{flag} must be a whole number{range}, got {raw}"
            ))),
        },
        Kind::Layup => {
            let plies = parse_layup(raw)?;
            for &a in &plies {
                finite(k, a)?;
            }
            Ok(Value::from(plies))
        }
        Kind::Aero => match raw.parse::<towsteer_core::Aerodynamics>() {
            Ok(_) => Ok(Value::from(raw)),
            Err(e) => Err(Failure::input(format!("{flag}: {e}"))),
        },
    }
}

/// Parses "0,-45,45" into ply angles.
pub fn parse_layup(text: &str) -> Result<Vec<f64>, Failure> {
    let text = text.trim();
    if text.is_empty() {
        return Err(Failure::input(
            "--layup must list at least one ply angle in degrees, e.g. --layup 0,-45,45",
        ));
    }
    let plies: Vec<f64> = text
        .split(',')
        .map(|tok| {
            let tok = tok.trim();
            tok.parse::<f64>().map_err(|_| {
                Failure::input(format!(
                    "--layup: '{tok}' is not a ply angle in degrees (expected a comma-separated list such as 0,-45,45)"
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    towsteer_core::structure::laminate::check_ply_count(plies.len())
        .map_err(|e| Failure::input(format!("--layup: {e}")))?;
    Ok(plies)
}

impl<const AERO: bool> FromArgMatches for SettingsArgs<AERO> {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut s = Self::default();
        s.update_from_arg_matches(m)?;
        Ok(s)
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        if let Ok(Some(p)) = m.try_get_one::<PathBuf>("settings") {
            self.file = Some(p.clone());
        }
        for k in Self::keys() {
            if let Ok(Some(raw)) = m.try_get_one::<String>(k.name) {
                self.given.retain(|(g, _)| g.name != k.name);
                self.given.push((k, raw.clone()));
            }
        }
        self.given
            .sort_by_key(|(k, _)| KEYS.iter().position(|t| t.name == k.name));
        Ok(())
    }
}

impl<const AERO: bool> Args for SettingsArgs<AERO> {
    fn augment_args(cmd: Command) -> Command {
        let mut cmd = cmd.arg(
            Arg::new("settings")
                .long("settings")
                .value_name("FILE")
                .value_parser(clap::value_parser!(PathBuf))
                .help_heading("Settings")
                .help(
                    "Settings file: TOML (towsteer settings --print writes one) or the JSON report \
                     of an earlier run; each flag below overrides it.",
                ),
        );
        for k in Self::keys() {
            cmd = cmd.arg(
                Arg::new(k.name)
                    .long(k.long)
                    .value_name(value_name(k))
                    .allow_hyphen_values(true)
                    .help_heading("Settings")
                    .help(help(k)),
            );
        }
        cmd
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}
