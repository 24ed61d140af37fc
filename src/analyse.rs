//! `towsteer analyse`: one design as a table or JSON, or a JSON-lines batch in parallel.

use std::collections::BTreeMap;
use std::io::Write;
use std::process::ExitCode;
use std::sync::{Arc, Mutex};

use rayon::prelude::*;
use serde::Serialize;
use serde_json::{Map, Value};
use towsteer_core::stability::{FlutterMargins, Hump, SpeedAtDamping};
use towsteer_core::structure::laminate::{check_ply_count, min_steering_radius_of, steering_radii};
use towsteer_core::{Aerodynamics, Design, PlateModel, Settings, StabilityResult};

use crate::text::{radius, speed};
use crate::{AnalyseArgs, Failure};

/// The JSON report of one design.
#[derive(Debug, Serialize)]
pub struct Report {
    layup: Vec<f64>,
    t0: f64,
    t1: f64,
    terms: usize,
    v_max: f64,
    /// m/s, null when none below v_max.
    flutter_speed: Option<f64>,
    flutter_frequency_hz: Option<f64>,
    divergence_speed: Option<f64>,
    instability_speed: Option<f64>,
    natural_frequencies_hz: Vec<f64>,
    /// Smallest radius of curvature of any fibre (m); null for straight fibres (infinite).
    min_steering_radius: Option<f64>,
    /// The smallest radius of each half-stack ply, outer first (m; null when straight).
    steering_radii: Vec<Option<f64>>,
    /// Present when the first instability is in a mode not converged in M (docs/model.md,
    /// "Unconverged modes"): the reported speed, which is the model's at this M.
    #[serde(skip_serializing_if = "Option::is_none")]
    unconverged_modes_unstable_below: Option<f64>,
    /// The text printed with such a result.
    #[serde(skip_serializing_if = "Option::is_none")]
    warning: Option<String>,
    /// The flutter margins (of the chosen aerodynamic model); absent with `--no-margins`.
    #[serde(flatten)]
    margins: Option<MarginReport>,
    /// `unsteady` with `--aero unsteady`; absent for the default quasi-steady model, whose
    /// report is unchanged.
    #[serde(skip_serializing_if = "Option::is_none")]
    aero_model: Option<Aerodynamics>,
}

/// The flutter margins of a report (docs/model.md section 6, "Flutter margins").
#[derive(Debug, Serialize)]
struct MarginReport {
    /// The instability speed at required damping ratios 0.005, 0.01, 0.03.
    speeds_at_damping: Vec<SpeedAtDamping>,
    /// The least damping ratio of a branch dip below the instability speed, with its speed,
    /// frequency and branch; null when none.
    hump_margin: Option<Hump>,
    /// Present when the hump margin is below 0.015 (MIL-A-8870C, g = 0.03): the text printed.
    #[serde(skip_serializing_if = "Option::is_none")]
    hump_margin_warning: Option<String>,
}

impl Report {
    fn new(
        design: &Design,
        settings: &Settings,
        r: &StabilityResult,
        margins: Option<&FlutterMargins>,
    ) -> Self {
        let radii = steering_radii(design, settings.span);
        Self {
            layup: design.layup.clone(),
            t0: design.t0,
            t1: design.t1,
            terms: settings.terms,
            v_max: settings.v_max,
            flutter_speed: r.flutter.map(|f| f.speed),
            flutter_frequency_hz: r.flutter.map(|f| f.frequency_hz),
            divergence_speed: r.divergence_speed,
            instability_speed: r.instability_speed(),
            natural_frequencies_hz: r.natural_frequencies_hz.iter().take(8).copied().collect(),
            min_steering_radius: min_steering_radius_of(design, settings.span),
            steering_radii: radii
                .into_iter()
                .map(|r| r.is_finite().then_some(r))
                .collect(),
            unconverged_modes_unstable_below: r.unconverged.map(|u| u.speed),
            warning: r.warning(),
            margins: margins.map(|m| MarginReport {
                speeds_at_damping: m.speeds_at_damping.clone(),
                hump_margin: m.hump,
                hump_margin_warning: m.warning(),
            }),
            aero_model: None,
        }
    }
}

impl Report {
    /// The warnings printed with the report: the unconverged-mode one, then the hump margin's.
    fn warnings(&self) -> impl Iterator<Item = &String> {
        let hump = self
            .margins
            .as_ref()
            .and_then(|m| m.hump_margin_warning.as_ref());
        self.warning.iter().chain(hump)
    }
}

/// The hump margin as the table prints it.
fn hump(h: Option<Hump>) -> String {
    h.map_or_else(
        || "none (no branch dips below the instability speed)".to_string(),
        |h| {
            format!(
                "damping ratio {:.3e} at {:.3} m/s, {:.3} Hz",
                h.damping_ratio, h.speed, h.frequency_hz
            )
        },
    )
}

fn table(report: &Report) -> String {
    let layup: Vec<String> = report.layup.iter().map(|a| format!("{a}")).collect();
    let mut out = format!(
        "design        [{}]s, T0 = {} deg, T1 = {} deg (M = {})\n",
        layup.join("/"),
        report.t0,
        report.t1,
        report.terms
    );
    if report.aero_model == Some(Aerodynamics::Unsteady) {
        out += "aerodynamics  unsteady (Theodorsen, finite state)\n";
    }
    out += &format!(
        "flutter       {}",
        speed(report.flutter_speed, report.v_max)
    );
    if let Some(f) = report.flutter_frequency_hz {
        out += &format!(" at {f:.3} Hz");
    }
    out += "\n";
    out += &format!(
        "divergence    {}\n",
        speed(report.divergence_speed, report.v_max)
    );
    out += &format!(
        "instability   {}\n",
        speed(report.instability_speed, report.v_max)
    );
    let f: Vec<String> = report
        .natural_frequencies_hz
        .iter()
        .take(6)
        .map(|f| format!("{f:.3}"))
        .collect();
    out += &format!("frequencies   {} Hz\n", f.join(", "));
    out += &format!("steering      {}\n", radius(report.min_steering_radius));
    if let Some(m) = &report.margins {
        out += &format!("hump margin   {}\n", hump(m.hump_margin));
        let at: Vec<String> = m
            .speeds_at_damping
            .iter()
            .map(|s| format!("{}: {}", s.damping_ratio, speed(s.speed, report.v_max)))
            .collect();
        out += &format!("at damping    {}\n", at.join(", "));
    }
    for w in report.warnings() {
        out += &format!("{w}\n");
    }
    out
}

/// Runs the command.
pub fn run(args: &AnalyseArgs) -> Result<ExitCode, Failure> {
    if let Some(section) = &args.section {
        return section::run(section, args.aero, args.json);
    }
    if let Some(path) = &args.batch {
        if !args.json {
            return Err(Failure::input("--batch writes JSON lines: add --json"));
        }
        let text = std::fs::read_to_string(path).map_err(|e| {
            Failure::input(format!("cannot read batch file {}: {e}", path.display()))
        })?;
        let base = args.design.settings.settings()?;
        return Ok(batch(&text, &base, !args.no_margins, args.aero));
    }
    let (mut settings, design) = args.design.resolve()?;
    settings.aero = args.aero;
    let model = PlateModel::new(settings.clone())?;
    let result = model.analyse(&design)?;
    let margins = if args.no_margins {
        None
    } else {
        Some(model.margins(&design, &result)?)
    };
    let mut report = Report::new(&design, &settings, &result, margins.as_ref());
    if settings.aero == Aerodynamics::Unsteady {
        report.aero_model = Some(settings.aero);
    }
    for w in report.warnings() {
        eprintln!("{w}");
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&report).map_err(|e| Failure::run(e.to_string()))?
        );
    } else {
        print!("{}", table(&report));
    }
    Ok(ExitCode::SUCCESS)
}

/// A batch line parsed into its design and settings, or the reason it cannot be.
type Parsed = Result<(Design, Settings), String>;

/// The top-level fields of a JSON object in their order, duplicates kept (serde_json's `Value`
/// keeps only the last of a repeated key).
struct Fields(Vec<(String, Value)>);

impl<'de> serde::Deserialize<'de> for Fields {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = Fields;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "a JSON object such as {\"layup\":[0,-45,45],\"t0\":-13.84,\"t1\":62.83}",
                )
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut m: A) -> Result<Fields, A::Error> {
                let mut out = Vec::new();
                while let Some(entry) = m.next_entry::<String, Value>()? {
                    out.push(entry);
                }
                Ok(Fields(out))
            }
        }
        d.deserialize_map(Visit)
    }
}

/// One parsed batch line: its design and settings.
fn parse_line(line: &str, base: &Settings) -> Parsed {
    let Fields(list) = serde_json::from_str(line).map_err(|e| format!("not valid JSON: {e}"))?;
    let mut fields = Map::new();
    for (key, value) in list {
        if fields.contains_key(&key) {
            return Err(format!(
                "duplicate key \"{key}\" (each setting may be given once)"
            ));
        }
        fields.insert(key, value);
    }
    let layup = fields
        .remove("layup")
        .ok_or("missing \"layup\" (the half stack in degrees)")?;
    if let Some(n) = layup.as_array().map(Vec::len) {
        check_ply_count(n).map_err(|e| format!("\"layup\": {e}"))?;
    }
    let layup: Vec<f64> = serde_json::from_value(layup)
        .map_err(|e| format!("\"layup\" must be a list of angles in degrees: {e}"))?;
    let mut angle = |key: &str| -> Result<f64, String> {
        match fields.remove(key) {
            None => Ok(0.0),
            Some(v) => v
                .as_f64()
                .ok_or_else(|| format!("\"{key}\" must be a number of degrees, got {v}")),
        }
    };
    let (t0, t1) = (angle("t0")?, angle("t1")?);
    let mut merged = match serde_json::to_value(base) {
        Ok(Value::Object(m)) => m,
        _ => Map::new(),
    };
    merged.extend(fields);
    let settings: Settings =
        serde_json::from_value(Value::Object(merged)).map_err(|e| format!("bad setting: {e}"))?;
    settings.validate().map_err(|e| e.to_string())?;
    let design = Design::new(layup, t0, t1);
    design.validate().map_err(|e| e.to_string())?;
    Ok((design, settings))
}

/// The most plate models a batch keeps (about 40 KB each): the models of the most recently
/// used settings. A batch of many distinct settings rebuilds a model that was dropped.
pub const MODEL_CACHE_CAPACITY: usize = 64;

/// A bounded cache of plate models by settings, least recently used dropped first.
struct ModelCache {
    /// (key, model or the reason it cannot be built, last use).
    entries: Vec<(String, Result<Arc<PlateModel>, String>, u64)>,
    clock: u64,
}

impl ModelCache {
    fn new() -> Self {
        Self {
            entries: Vec::new(),
            clock: 0,
        }
    }

    fn get(&mut self, key: &str) -> Option<Result<Arc<PlateModel>, String>> {
        self.clock += 1;
        let now = self.clock;
        self.entries.iter_mut().find(|e| e.0 == key).map(|e| {
            e.2 = now;
            e.1.clone()
        })
    }

    fn insert(&mut self, key: String, model: Result<Arc<PlateModel>, String>) {
        self.clock += 1;
        if self.entries.iter().any(|e| e.0 == key) {
            return;
        }
        if self.entries.len() >= MODEL_CACHE_CAPACITY {
            if let Some(oldest) = (0..self.entries.len()).min_by_key(|&i| self.entries[i].2) {
                let _evicted = self.entries.swap_remove(oldest);
            }
        }
        self.entries.push((key, model, self.clock));
    }

    #[cfg(test)]
    fn len(&self) -> usize {
        self.entries.len()
    }
}

/// The model of `settings`, from the cache or built (outside the lock) and cached.
fn model_for(cache: &Mutex<ModelCache>, settings: &Settings) -> Result<Arc<PlateModel>, String> {
    let key = serde_json::to_string(settings).map_err(|e| e.to_string())?;
    let lock = || cache.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(m) = lock().get(&key) {
        return m;
    }
    let built = PlateModel::new(settings.clone())
        .map(Arc::new)
        .map_err(|e| e.to_string());
    lock().insert(key, built.clone());
    built
}

/// The JSON line of a batch line and the warnings to print with it, or why it failed.
pub(crate) type Line = Result<(String, Vec<String>), String>;

/// Analyses batch lines, with the base settings every line starts from and a model cache.
pub(crate) struct LineAnalyser {
    cache: Mutex<ModelCache>,
    base: Settings,
    margins: bool,
}

impl LineAnalyser {
    /// The analyser of lines over `base` under `aero` (a line may set its own), with the flutter
    /// margins (of that model) when `margins` is set.
    pub(crate) fn new(base: Settings, margins: bool, aero: Aerodynamics) -> Self {
        Self {
            cache: Mutex::new(ModelCache::new()),
            base: Settings { aero, ..base },
            margins,
        }
    }

    /// One line's JSON report and warnings.
    pub(crate) fn run(&self, line: &str) -> Line {
        let (design, settings) = parse_line(line, &self.base)?;
        let model = model_for(&self.cache, &settings)?;
        let r = model.analyse(&design).map_err(|e| e.to_string())?;
        let m = if self.margins {
            Some(model.margins(&design, &r).map_err(|e| e.to_string())?)
        } else {
            None
        };
        let mut report = Report::new(&design, &settings, &r, m.as_ref());
        if settings.aero == Aerodynamics::Unsteady {
            report.aero_model = Some(settings.aero);
        }
        let json = serde_json::to_string(&report).map_err(|e| e.to_string())?;
        Ok((json, report.warnings().cloned().collect()))
    }
}

fn batch(text: &str, base: &Settings, margins: bool, aero: Aerodynamics) -> ExitCode {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let stderr = std::io::stderr();
    let bad = batch_to(text, base, margins, aero, &mut out, &mut stderr.lock());
    if bad > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Runs a batch, writing one JSON line per input line to `out` in input order, each as soon as
/// it and every line before it are done (the designs are analysed in parallel), and the errors
/// to `err`, with the flutter margins of each design when `margins` is set. Returns the number of
/// lines that failed.
fn batch_to(
    text: &str,
    base: &Settings,
    margins: bool,
    aero: Aerodynamics,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> usize {
    // A UTF-8 byte order mark at the start is not part of line 1.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty())
        .collect();
    let (tx, rx) = std::sync::mpsc::channel::<(usize, Line)>();
    let mut bad = 0;
    std::thread::scope(|scope| {
        let lines = &lines;
        scope.spawn(move || {
            let text: Vec<&str> = lines.iter().map(|(_, l)| *l).collect();
            #[cfg(feature = "mpi")]
            if let Some(cluster) = crate::mpi::cluster().filter(|c| c.workers() > 0) {
                cluster.lines(&text, base, margins, aero, &mut |i, line| {
                    let _ = tx.send((i, line));
                });
                return;
            }
            let analyser = LineAnalyser::new(base.clone(), margins, aero);
            text.par_iter().enumerate().for_each_with(tx, |tx, (i, l)| {
                let _ = tx.send((i, analyser.run(l)));
            });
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
            }
        }
    });
    if bad > 0 {
        let _ = writeln!(err, "error: {bad} of {} lines failed", lines.len());
    }
    bad
}

#[cfg(test)]
mod fuzz;
mod section;

#[cfg(test)]
mod tests {
    use super::*;

    fn run(text: &str) -> (Vec<Value>, String, usize) {
        let (mut out, mut err) = (Vec::new(), Vec::new());
        let bad = batch_to(
            text,
            &Settings::default(),
            true,
            Aerodynamics::QuasiSteady,
            &mut out,
            &mut err,
        );
        let lines = String::from_utf8(out)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        (lines, String::from_utf8(err).unwrap(), bad)
    }

    /// Issue 18: a UTF-8 byte order mark broke line 1.
    #[test]
    fn a_byte_order_mark_is_not_part_of_line_1() {
        let (out, err, bad) = run("\u{feff}{\"layup\":[0,-45,45],\"terms\":4}\n");
        assert_eq!(bad, 0, "{err}");
        assert!(out[0]["flutter_speed"].is_number(), "{out:?}");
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
        assert!(crate::parse_layup(&plies).is_err());
    }

    /// Issue 18: memory grew about 40 KB per distinct setting (795 MB at 20k lines).
    #[test]
    fn the_model_cache_is_bounded() {
        let cache = Mutex::new(ModelCache::new());
        for k in 0..3 * MODEL_CACHE_CAPACITY {
            let s = Settings {
                terms: 2,
                gauss_points: 8,
                v_max: 100.0 + k as f64,
                ..Settings::default()
            };
            model_for(&cache, &s).unwrap();
            assert!(cache.lock().unwrap().len() <= MODEL_CACHE_CAPACITY);
        }
        assert_eq!(cache.lock().unwrap().len(), MODEL_CACHE_CAPACITY);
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
}
