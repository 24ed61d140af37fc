//! The settings every command runs with: the design (layup, tow angles), the aerodynamic model
//! and every setting of the plate model, from their defaults, a settings file (`--settings
//! FILE`: TOML, or the JSON report of an earlier run) and the flags, each overriding the one
//! before. The whole of them, as a [`Document`], is recorded in every JSON report, so that
//! `--settings report.json` reruns a report to the same numbers.
//!
//! The keys are the fields of [`towsteer_core::Settings`] (read through serde, so that a field
//! the core gains arrives without code here) and the design keys `layup`, `t0`, `t1` and
//! `aero`; [`KEYS`] gives each its flag, unit and help. A key of the table that the core does not
//! have yet gets no flag.

mod args;
mod file;
pub mod print;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::ser::{Serialize, SerializeMap, Serializer};
use serde_json::{Map, Value};
use towsteer_core::settings::{
    limits, MAX_CHORD_TERMS, MAX_GAUSS_POINTS, MAX_TERMS, MIN_CHORD_TERMS,
};
use towsteer_core::{Aerodynamics, Design, Settings};

use crate::messages::{num, settings_error};
use crate::Failure;

pub use args::{parse_layup, SettingsArgs};

/// The design and settings flags of a command that takes its aerodynamic model from its own
/// `--aero` (`export-fmu`).
pub type DesignArgs = SettingsArgs<false>;
/// The design, aerodynamics and settings flags of a command.
pub type RunArgs = SettingsArgs<true>;

/// How the value of a key is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A number.
    Number,
    /// A whole number (a count).
    Count,
    /// A list of ply angles in degrees ("0,-45,45" on the command line).
    Layup,
    /// `quasi-steady` or `unsteady`.
    Aero,
}

/// A key of the settings: its name in files, reports and batch lines, its flag, how it is
/// written, its unit and what it means.
#[derive(Debug, Clone, Copy)]
pub struct Key {
    /// The key (a field of the core's settings, or a design key).
    pub name: &'static str,
    /// The flag without its leading dashes.
    pub long: &'static str,
    /// How its value is written.
    pub kind: Kind,
    /// Its unit ("-" for none).
    pub unit: &'static str,
    /// What it means.
    pub help: &'static str,
    /// The group it is listed under by `towsteer settings --print`.
    pub group: &'static str,
}

const fn key(
    name: &'static str,
    long: &'static str,
    kind: Kind,
    unit: &'static str,
    help: &'static str,
    group: &'static str,
) -> Key {
    Key {
        name,
        long,
        kind,
        unit,
        help,
        group,
    }
}

const DESIGN: &str = "Design";
const AERODYNAMICS: &str = "Aerodynamic model";
const GEOMETRY: &str = "Geometry";
const MATERIAL: &str = "Material";
const AIR: &str = "Air and strip theory";
const NUMERICS: &str = "Numerics";
const STABILITY: &str = "Stability";

use Kind::{Aero, Count, Layup, Number};

/// Every key with a flag, in the order `towsteer settings --print` writes them.
pub static KEYS: &[Key] = &[
    key("layup", "layup", Layup, "deg", "Half stack, outer ply first, comma separated (the laminate is symmetric)", DESIGN),
    key("t0", "t0", Number, "deg", "Tow angle at the root T0", DESIGN),
    key("t1", "t1", Number, "deg", "Tow angle at the tip T1", DESIGN),
    key("aero", "aero", Aero, "-", "quasi-steady (the paper's strip theory) or unsteady (Theodorsen, finite state; docs/model.md section 12)", AERODYNAMICS),
    key("span", "span", Number, "m", "Semi-span s, the root clamped", GEOMETRY),
    key("chord", "chord", Number, "m", "Chord c", GEOMETRY),
    key("ply_thickness", "ply-thickness", Number, "m", "Thickness of one ply", MATERIAL),
    key("e1", "e1", Number, "Pa", "Fibre-direction Young's modulus E1", MATERIAL),
    key("e2", "e2", Number, "Pa", "Transverse Young's modulus E2", MATERIAL),
    key("g12", "g12", Number, "Pa", "In-plane shear modulus G12", MATERIAL),
    key("nu12", "nu12", Number, "-", "Major Poisson ratio nu12 (nu12^2 < E1/E2)", MATERIAL),
    key("density", "density", Number, "kg/m^3", "Material density", MATERIAL),
    key("air_density", "air-density", Number, "kg/m^3", "Air density rho", AIR),
    key("lift_slope", "lift-slope", Number, "1/rad", "Two-dimensional lift-curve slope a0", AIR),
    key("tip_loss_exponent", "tip-loss-exponent", Number, "-", "Exponent p of the tip-loss factor 1 - (x/s)^p", AIR),
    key("eccentricity", "eccentricity", Number, "chords", "Aerodynamic centre ahead of the reference axis", AIR),
    key("pitch_damping", "pitch-damping", Number, "-", "Unsteady pitch-damping derivative M_thetadot", AIR),
    key("terms", "terms", Count, "-", "Spanwise Ritz terms M (N M degrees of freedom)", NUMERICS),
    key("gauss_points", "gauss-points", Count, "-", "Gauss-Legendre points of the spanwise integrals", NUMERICS),
    key("chord_terms", "chord-terms", Count, "-", "Chordwise Ritz terms N (2: the paper's chordwise-rigid plate; more add chordwise bending, docs/model.md section 15)", NUMERICS),
    key("v_max", "v-max", Number, "m/s", "Analysis ceiling: no instability is reported above it", STABILITY),
    key("damping_required", "damping-required", Number, "-", "Required damping ratio (0: the paper's flutter definition)", STABILITY),
    key("structural_damping", "structural-damping", Number, "-", "Structural damping g of the V-g method (every mode starts at g/2)", STABILITY),
];

/// The keys of the design, which every command reads apart from the model's settings.
const DESIGN_KEYS: [&str; 3] = ["layup", "t0", "t1"];

/// The accepted range of a key, for messages, where the table of limits gives it.
pub fn range_of(name: &str) -> Option<String> {
    let r = |(a, b): (f64, f64)| Some(format!("[{}, {}]", num(a), num(b)));
    match name {
        "t0" | "t1" => r((-360.0, 360.0)),
        "span" => r(limits::SPAN),
        "chord" => r(limits::CHORD),
        "ply_thickness" => r(limits::PLY_THICKNESS),
        "e1" | "e2" | "g12" => r(limits::MODULUS),
        "nu12" => r(limits::NU12),
        "density" => r(limits::DENSITY),
        "air_density" => r(limits::AIR_DENSITY),
        "lift_slope" => r(limits::LIFT_SLOPE),
        "tip_loss_exponent" => r(limits::TIP_LOSS_EXPONENT),
        "eccentricity" => r(limits::ECCENTRICITY),
        "pitch_damping" => r(limits::PITCH_DAMPING),
        "v_max" => r(limits::V_MAX),
        "damping_required" => r(limits::DAMPING_REQUIRED),
        "terms" => Some(format!("[1, {MAX_TERMS}]")),
        "gauss_points" => Some(format!("[terms + 2, {MAX_GAUSS_POINTS}]")),
        "chord_terms" => Some(format!("[{MIN_CHORD_TERMS}, {MAX_CHORD_TERMS}]")),
        _ => None,
    }
}

/// The core's settings as JSON fields (the defaults).
fn core_defaults() -> Map<String, Value> {
    match serde_json::to_value(Settings::default()) {
        Ok(Value::Object(m)) => m,
        _ => Map::new(),
    }
}

/// The keys with a flag in this build: the design keys, `aero`, and those of the core's settings.
pub fn available() -> impl Iterator<Item = &'static Key> {
    let core = core_defaults();
    KEYS.iter().filter(move |k| {
        DESIGN_KEYS.contains(&k.name) || k.name == "aero" || core.contains_key(k.name)
    })
}

/// The flag of a key (`v_max` -> `--v-max`), `None` for a key without one.
pub fn flag_of(name: &str) -> Option<&'static str> {
    static FLAGS: std::sync::OnceLock<BTreeMap<&'static str, String>> = std::sync::OnceLock::new();
    FLAGS
        .get_or_init(|| {
            KEYS.iter()
                .map(|k| (k.name, format!("--{}", k.long)))
                .collect()
        })
        .get(name)
        .map(String::as_str)
}

/// The key of the table named `name`.
pub fn key_of(name: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.name == name)
}

/// Where the value of a key came from.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Source {
    /// Its default.
    Default,
    /// A settings file, at a line when it is known.
    File {
        /// The file.
        path: PathBuf,
        /// Its line (1-based).
        line: Option<usize>,
    },
    /// Its flag.
    Flag,
    /// A field of a batch line.
    Line,
}

/// The whole settings of a run, in the order of [`KEYS`] (keys the table does not know after
/// them), each with where it came from: what every JSON report records.
#[derive(Debug, Clone, PartialEq)]
pub struct Document {
    entries: Vec<(String, Value, Source)>,
}

impl Default for Document {
    /// The defaults: the paper's C1 laminate with straight fibres, quasi-steady, and the core's
    /// default settings.
    fn default() -> Self {
        let mut d = Self {
            entries: Vec::new(),
        };
        d.set(
            "layup",
            serde_json::json!([0.0, -45.0, 45.0]),
            Source::Default,
        );
        d.set("t0", Value::from(0.0), Source::Default);
        d.set("t1", Value::from(0.0), Source::Default);
        d.set("aero", Value::from("quasi-steady"), Source::Default);
        for (k, v) in core_defaults() {
            d.set(&k, v, Source::Default);
        }
        d
    }
}

impl Document {
    /// The value of `name`.
    pub fn get(&self, name: &str) -> Option<&Value> {
        self.entries.iter().find(|e| e.0 == name).map(|e| &e.1)
    }

    /// Where the value of `name` came from.
    pub fn source(&self, name: &str) -> Option<&Source> {
        self.entries.iter().find(|e| e.0 == name).map(|e| &e.2)
    }

    /// Sets `name` (keeping the order of [`KEYS`]).
    pub fn set(&mut self, name: &str, value: Value, source: Source) {
        if let Some(e) = self.entries.iter_mut().find(|e| e.0 == name) {
            e.1 = value;
            e.2 = source;
            return;
        }
        let rank = |n: &str| KEYS.iter().position(|k| k.name == n).unwrap_or(KEYS.len());
        let at = self
            .entries
            .iter()
            .position(|e| (rank(&e.0), e.0.as_str()) > (rank(name), name))
            .unwrap_or(self.entries.len());
        self.entries.insert(at, (name.to_string(), value, source));
    }

    /// The entries in order.
    pub fn entries(&self) -> impl Iterator<Item = (&str, &Value, &Source)> {
        self.entries.iter().map(|(k, v, s)| (k.as_str(), v, s))
    }

    /// Sets every field of `fields` (a settings file, a batch line), each checked against its
    /// key; `source` says where each came from. Unknown keys and values of the wrong kind are
    /// refused with `name` naming the key.
    pub fn merge(
        &mut self,
        fields: Vec<(String, Value, Source)>,
        name: &dyn Fn(&str, &Source) -> String,
    ) -> Result<(), String> {
        for (k, v, source) in fields {
            if self.get(&k).is_none() {
                let known: Vec<&str> = self.entries.iter().map(|e| e.0.as_str()).collect();
                return Err(format!(
                    "unknown setting {} (the settings are {}; `towsteer settings --print` writes them all)",
                    name(&k, &source),
                    known.join(", ")
                ));
            }
            let v = self
                .checked(&k, v)
                .map_err(|m| format!("{} {m}", name(&k, &source)))?;
            self.set(&k, v, source);
        }
        Ok(())
    }

    /// `value` for the key `name` when it is of the key's kind (a whole number given as `12.0`
    /// becomes `12`), else what is wrong with it (after the key's name).
    fn checked(&self, name: &str, value: Value) -> Result<Value, String> {
        let range = range_of(name).map_or(String::new(), |r| format!(" in {r}"));
        let kind = match (key_of(name), self.get(name)) {
            (Some(k), _) => k.kind,
            // A setting of the core the table does not know yet: of its default's kind.
            (None, Some(Value::Number(n))) if n.is_u64() => Count,
            (None, Some(Value::Number(_))) => Number,
            (None, Some(Value::Array(_))) => Layup,
            (None, default) => {
                let same = default
                    .is_some_and(|d| std::mem::discriminant(d) == std::mem::discriminant(&value));
                return if same {
                    Ok(value)
                } else {
                    Err(format!(
                        "must be like its default {}, got {value}",
                        default.map_or_else(String::new, Value::to_string)
                    ))
                };
            }
        };
        let shown = |v: &Value| match v {
            Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), num),
            other => other.to_string(),
        };
        match kind {
            Number => match value.as_f64() {
                Some(x) => Ok(Value::from(x)),
                None => Err(format!("must be a number{range}, got {}", shown(&value))),
            },
            Count => {
                let whole = value
                    .as_u64()
                    .or_else(|| {
                        value
                            .as_f64()
                            .filter(|x| x.fract() == 0.0 && *x >= 0.0 && *x < 1.8e19)
                            .map(|x| x as u64)
                    })
                    .filter(|&n| usize::try_from(n).is_ok());
                match whole {
                    Some(n) => Ok(Value::from(n)),
                    None => Err(format!(
                        "must be a whole number{range}, got {}",
                        shown(&value)
                    )),
                }
            }
            Layup => match value.as_array() {
                Some(a) if a.iter().all(Value::is_number) => {
                    towsteer_core::structure::laminate::check_ply_count(a.len())
                        .map_err(|e| format!("({e})"))?;
                    Ok(Value::from(
                        a.iter().filter_map(Value::as_f64).collect::<Vec<f64>>(),
                    ))
                }
                _ => Err(format!(
                    "must be a list of ply angles in degrees such as [0, -45, 45], got {}",
                    shown(&value)
                )),
            },
            Aero => match value.as_str().map(str::parse::<Aerodynamics>) {
                Some(Ok(_)) => Ok(value),
                _ => Err(format!(
                    "must be \"quasi-steady\" or \"unsteady\", got {}",
                    shown(&value)
                )),
            },
        }
    }

    /// The run of this document: the core's settings, the design and the aerodynamic model,
    /// each validated; the messages name a key as [`Document::name`] does.
    pub fn run(&self) -> Result<Run, String> {
        let name = &|k: &str| self.name(k);
        let mut core = Map::new();
        let defaults = core_defaults();
        for (k, v, _) in &self.entries {
            if defaults.contains_key(k) {
                core.insert(k.clone(), v.clone());
            }
        }
        let settings: Settings = serde_json::from_value(Value::Object(core))
            .map_err(|e| format!("the settings do not read: {e}"))?;
        settings.validate().map_err(|e| settings_error(&e, name))?;
        let layup: Vec<f64> = self
            .get("layup")
            .and_then(|v| serde_json::from_value(v.clone()).ok())
            .ok_or_else(|| format!("{} must be a list of ply angles in degrees", name("layup")))?;
        let angle = |k: &str| self.get(k).and_then(Value::as_f64).unwrap_or(0.0);
        let design = Design::new(layup, angle("t0"), angle("t1"));
        design.validate().map_err(|e| settings_error(&e, name))?;
        let aero = self
            .get("aero")
            .and_then(Value::as_str)
            .map_or(Ok(Aerodynamics::QuasiSteady), str::parse)?;
        let settings = Settings { aero, ..settings };
        Ok(Run {
            settings,
            design,
            aero,
            document: self.clone(),
        })
    }

    /// The document with where each value came from, as text (the MPI engine sends it to its
    /// workers, so that their messages name each setting as rank 0's do).
    pub fn to_wire(&self) -> String {
        serde_json::to_string(&self.entries).unwrap_or_default()
    }

    /// The document of [`Document::to_wire`].
    pub fn from_wire(text: &str) -> Result<Self, String> {
        let entries = serde_json::from_str(text).map_err(|e| e.to_string())?;
        Ok(Self { entries })
    }

    /// The name of `key` in a message: its flag, or where in a file it was set.
    pub fn name(&self, key: &str) -> String {
        let flag = || flag_of(key).map_or_else(|| key.to_string(), str::to_string);
        match self.source(key) {
            Some(Source::File { path, line }) => file_name(key, path, *line),
            Some(Source::Line) => format!("\"{key}\""),
            _ => flag(),
        }
    }
}

/// A key set in a settings file, for a message: "v_max in s.toml line 3".
fn file_name(key: &str, path: &Path, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("{key} ({} line {l})", path.display()),
        None => format!("{key} ({})", path.display()),
    }
}

impl Serialize for Document {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.entries.len()))?;
        for (k, v, _) in &self.entries {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

/// What a command runs: the plate model's settings, the design and the aerodynamic model, and
/// the document they were read from.
#[derive(Debug, Clone)]
pub struct Run {
    /// The plate model's settings, validated (the aerodynamic model included).
    pub settings: Settings,
    /// The design, validated.
    pub design: Design,
    /// The aerodynamic model (that of `settings`).
    pub aero: Aerodynamics,
    /// The whole settings, as the reports record them.
    pub document: Document,
}

/// A report with the settings of its run, as every JSON report is printed: the report's fields,
/// then `settings`.
#[derive(Debug, serde::Serialize)]
pub struct Recorded<'a, T: serde::Serialize> {
    /// The report.
    #[serde(flatten)]
    pub report: &'a T,
    /// The settings that produced it.
    pub settings: &'a Document,
}

impl Run {
    /// `report` with the settings of this run.
    pub fn record<'a, T: serde::Serialize>(&'a self, report: &'a T) -> Recorded<'a, T> {
        Recorded {
            report,
            settings: &self.document,
        }
    }
}

/// Refuses the flags of `given` whose keys are in `unused`, naming them and saying why.
pub fn refuse(
    given: &[&'static Key],
    unused: &[&str],
    command: &str,
    why: &str,
) -> Result<(), Failure> {
    let named: Vec<String> = given
        .iter()
        .filter(|k| unused.contains(&k.name))
        .map(|k| format!("--{}", k.long))
        .collect();
    match named.as_slice() {
        [] => Ok(()),
        [one] => Err(Failure::input(format!(
            "{command} does not use {one}: {why}"
        ))),
        many => Err(Failure::input(format!(
            "{command} does not use {}: {why}",
            many.join(", ")
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_core_setting_has_a_key_with_a_flag() {
        for k in core_defaults().keys() {
            assert!(key_of(k).is_some(), "{k} has no flag");
        }
        assert_eq!(flag_of("v_max"), Some("--v-max"));
    }

    #[test]
    fn the_default_document_runs_the_defaults() {
        let run = Document::default().run().unwrap();
        assert_eq!(run.settings, Settings::default());
        assert_eq!(run.design, Design::c1());
        assert_eq!(run.aero, Aerodynamics::QuasiSteady);
    }

    #[test]
    fn counts_name_the_key_and_the_range() {
        let mut d = Document::default();
        let name = |k: &str, _: &Source| format!("\"{k}\"");
        for (v, shown) in [
            (serde_json::json!(12.5), "12.5"),
            (serde_json::json!(-1), "-1"),
            (serde_json::json!("12"), "\"12\""),
        ] {
            let e = d
                .merge(vec![("terms".into(), v, Source::Line)], &name)
                .unwrap_err();
            assert_eq!(
                e,
                format!("\"terms\" must be a whole number in [1, 20], got {shown}")
            );
        }
        // 1e6 is a whole number: the range check of the core names it.
        d.merge(
            vec![("terms".into(), serde_json::json!(1e6), Source::Line)],
            &name,
        )
        .unwrap();
        let e = d.run().unwrap_err();
        assert_eq!(e, "\"terms\" must lie in [1, 20], got 1000000");
    }
}
