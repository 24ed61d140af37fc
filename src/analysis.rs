//! One design's analysis as `towsteer analyse` reports it (the JSON report and its table), and
//! the analyser of `analyse --batch` lines, which both engines run (the threads of this process
//! and the MPI workers).

use std::sync::{Arc, Mutex};

use serde_json::Value;
use towsteer_core::stability::Hump;
use towsteer_core::{Aerodynamics, PlateModel, Settings};

use crate::settings::{Document, Run, Source};
use crate::text::{radius, speed};

/// The JSON report of one design (shared with the Python package).
pub use towsteer_optim::study::AnalysisReport as Report;

/// The report as a table (its warnings are printed apart, to standard error).
pub fn table(report: &Report) -> String {
    let layup: Vec<String> = report.layup.iter().map(|a| format!("{a}")).collect();
    let discretisation = match report.chord_terms {
        Some(n) => format!("M = {}, N = {n}", report.terms),
        None => format!("M = {}", report.terms),
    };
    let mut out = format!(
        "design        [{}]s, T0 = {} deg, T1 = {} deg ({discretisation})\n",
        layup.join("/"),
        report.t0,
        report.t1,
    );
    if report.aero_model == Some(Aerodynamics::Unsteady) {
        out += "aerodynamics  unsteady (Theodorsen, finite state)\n";
    }
    let ceiling = report.searched_to();
    out += &format!("flutter       {}", speed(report.flutter_speed, ceiling));
    if let Some(f) = report.flutter_frequency_hz {
        out += &format!(" at {f:.3} Hz");
    }
    out += "\n";
    out += &format!(
        "divergence    {}\n",
        speed(report.divergence_speed, ceiling)
    );
    out += &format!(
        "instability   {}\n",
        speed(report.instability_speed, ceiling)
    );
    if let Some(limit) = &report.limited_by {
        out += &format!(
            "searched to   {} m/s, the validity limit of the aerodynamics for this design \
             (v_max {} m/s asked): {}\n",
            crate::messages::num(limit.speed),
            crate::messages::num(limit.requested_v_max),
            limit.reason
        );
    }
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
            .map(|s| format!("{}: {}", s.damping_ratio, speed(s.speed, ceiling)))
            .collect();
        out += &format!("at damping    {}\n", at.join(", "));
    }
    out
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

/// The analysis of one run: its report, with the margins when `margins` is set.
pub fn analyse(
    model: &PlateModel,
    run: &Run,
    margins: bool,
) -> Result<Report, towsteer_core::Error> {
    let r = model.analyse(&run.design)?;
    let m = if margins {
        Some(model.margins(&run.design, &r)?)
    } else {
        None
    };
    Ok(Report::new(
        &run.design,
        &run.settings,
        run.aero,
        &r,
        m.as_ref(),
    ))
}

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

/// One batch line's run: the base document with the line's fields over it. A line that holds a
/// `settings` object (a line of an earlier batch's output) is that object's run. A byte-order
/// mark at the start of the line is not part of it.
pub fn parse_line(line: &str, base: &Document) -> Result<Run, String> {
    let line = line.strip_prefix('\u{feff}').unwrap_or(line).trim();
    let Fields(mut list) =
        serde_json::from_str(line).map_err(|e| format!("not valid JSON: {e}"))?;
    for (i, (key, _)) in list.iter().enumerate() {
        if list[..i].iter().any(|(k, _)| k == key) {
            return Err(format!(
                "duplicate key \"{key}\" (each setting may be given once)"
            ));
        }
    }
    let fields: Vec<(String, Value)> = match list.iter().position(|(k, _)| k == "settings") {
        Some(i) => match list.swap_remove(i).1 {
            Value::Object(s) => s.into_iter().collect(),
            _ => return Err("\"settings\" must be an object of settings".into()),
        },
        None => list,
    };
    if !fields.iter().any(|(k, _)| k == "layup") {
        return Err("missing \"layup\" (the half stack in degrees)".into());
    }
    let mut doc = base.clone();
    doc.merge(
        fields
            .into_iter()
            .map(|(k, v)| (k, v, Source::Line))
            .collect(),
        &|k, _| format!("\"{k}\""),
    )?;
    doc.run()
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

/// The model of `settings`, from the cache or built (outside the lock) and cached; a model that
/// cannot be built gives the message of its first bad setting, named by `doc`.
fn model_for(
    cache: &Mutex<ModelCache>,
    settings: &Settings,
    doc: &Document,
) -> Result<Arc<PlateModel>, String> {
    let key = serde_json::to_string(settings).map_err(|e| e.to_string())?;
    let lock = || cache.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(m) = lock().get(&key) {
        return m;
    }
    let built = PlateModel::new(settings.clone())
        .map(Arc::new)
        .map_err(|e| core_message(&e, doc));
    lock().insert(key, built.clone());
    built
}

/// A core error with each setting named as `doc` names it.
fn core_message(e: &towsteer_core::Error, doc: &Document) -> String {
    match e {
        towsteer_core::Error::Settings(s) => crate::messages::settings_error(s, &|k| doc.name(k)),
        other => other.to_string(),
    }
}

/// The JSON line of a batch line and the warnings to print with it, or why it failed.
pub type Line = Result<(String, Vec<String>), String>;

/// Analyses batch lines, with the base settings every line starts from and a model cache.
pub struct LineAnalyser {
    cache: Mutex<ModelCache>,
    base: Document,
    margins: bool,
}

impl LineAnalyser {
    /// The analyser of lines over `base`, with the flutter margins when `margins` is set.
    pub fn new(base: Document, margins: bool) -> Self {
        Self {
            cache: Mutex::new(ModelCache::new()),
            base,
            margins,
        }
    }

    /// The base settings of the lines.
    pub fn base(&self) -> &Document {
        &self.base
    }

    /// Whether the lines get their flutter margins.
    pub fn margins(&self) -> bool {
        self.margins
    }

    /// One line's JSON report (with its settings) and warnings.
    pub fn run(&self, line: &str) -> Line {
        let run = parse_line(line, &self.base)?;
        let model = model_for(&self.cache, &run.settings, &run.document)?;
        let report =
            analyse(&model, &run, self.margins).map_err(|e| core_message(&e, &run.document))?;
        let json = serde_json::to_string(&run.record(&report)).map_err(|e| e.to_string())?;
        Ok((json, report.warnings().cloned().collect()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 18: memory grew about 40 KB per distinct setting (795 MB at 20k lines).
    #[test]
    fn the_model_cache_is_bounded() {
        let cache = Mutex::new(ModelCache::new());
        let doc = Document::default();
        for k in 0..3 * MODEL_CACHE_CAPACITY {
            let s = Settings {
                terms: 2,
                gauss_points: 8,
                v_max: 100.0 + k as f64,
                ..Settings::default()
            };
            model_for(&cache, &s, &doc).unwrap();
            assert!(cache.lock().unwrap().len() <= MODEL_CACHE_CAPACITY);
        }
        assert_eq!(cache.lock().unwrap().len(), MODEL_CACHE_CAPACITY);
    }

    /// Issue 31: a byte-order mark at the start of any line (files joined with cat) is not
    /// part of the line.
    #[test]
    fn a_byte_order_mark_starts_no_line() {
        let base = Document::default();
        let run = parse_line("\u{feff}{\"layup\":[0,-45,45],\"terms\":4}", &base).unwrap();
        assert_eq!(run.settings.terms, 4);
    }

    /// Issue 31: a batch field of the wrong kind names the field and its range.
    #[test]
    fn batch_fields_name_the_field_and_the_range() {
        let base = Document::default();
        for (line, want) in [
            (
                r#"{"layup":[0],"terms":1e6}"#,
                "\"terms\" must lie in [1, 20], got 1000000",
            ),
            (
                r#"{"layup":[0],"terms":12.5}"#,
                "\"terms\" must be a whole number in [1, 20], got 12.5",
            ),
            (
                r#"{"layup":[0],"terms":-1}"#,
                "\"terms\" must be a whole number in [1, 20], got -1",
            ),
            (
                r#"{"layup":[0],"v_max":"fast"}"#,
                "\"v_max\" must be a number in [0.1, 400], got \"fast\"",
            ),
            (
                r#"{"layup":[0],"v_max":1e300}"#,
                "\"v_max\" must lie in [0.1, 400], got 1e300",
            ),
        ] {
            let e = parse_line(line, &base).unwrap_err();
            assert_eq!(e, want, "{line}");
        }
    }
}
