//! One design's analysis as `towsteer analyse` reports it (the JSON report and its table), and
//! the analyser of `analyse --batch` lines, which both engines run (the threads of this process
//! and the MPI workers).

use std::sync::{Arc, Mutex};

use serde::Serialize;
use serde_json::Value;
use towsteer_core::stability::{FlutterMargins, Hump, SpeedAtDamping, ValidityLimit};
use towsteer_core::structure::laminate::{min_steering_radius_of, steering_radii};
use towsteer_core::{Aerodynamics, Design, PlateModel, Settings, StabilityResult};

use crate::settings::{Document, Run, Source};
use crate::text::{radius, speed};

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
    /// Present when the search stopped at the validity limit of the aerodynamics, below
    /// `v_max`, with no instability below it: the speed (m/s) up to which the design is proven
    /// stable (docs/model.md, "Validity limits").
    #[serde(skip_serializing_if = "Option::is_none")]
    stable_to: Option<f64>,
    /// Present when the search stopped at the validity limit of the aerodynamics: where, the
    /// `v_max` asked for, and why.
    #[serde(skip_serializing_if = "Option::is_none")]
    limited_by: Option<ValidityLimit>,
    /// The warning printed with a result that is stable up to the validity limit.
    #[serde(skip)]
    validity_warning: Option<String>,
    /// The flutter margins (of the chosen aerodynamic model); absent with `--no-margins`.
    #[serde(flatten)]
    margins: Option<MarginReport>,
    /// `unsteady` under the unsteady model; absent for the default quasi-steady model.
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
    /// The report of `design` under `settings` and `aero`, with its margins when given.
    pub fn new(
        design: &Design,
        settings: &Settings,
        aero: Aerodynamics,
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
            stable_to: r.limited_by.as_ref().and(r.stable_to()),
            limited_by: r.limited_by.clone(),
            validity_warning: r.validity_warning(),
            margins: margins.map(|m| MarginReport {
                speeds_at_damping: m.speeds_at_damping.clone(),
                hump_margin: m.hump,
                hump_margin_warning: m.warning(),
            }),
            aero_model: (aero == Aerodynamics::Unsteady).then_some(aero),
        }
    }

    /// The warnings of the report: the unconverged-mode one, the validity limit's, then the
    /// hump margin's. Each is printed once, to standard error.
    pub fn warnings(&self) -> impl Iterator<Item = &String> {
        let hump = self
            .margins
            .as_ref()
            .and_then(|m| m.hump_margin_warning.as_ref());
        self.warning
            .iter()
            .chain(self.validity_warning.iter())
            .chain(hump)
    }

    /// The speed the search ran to: `v_max`, or the validity limit when that is lower.
    fn searched_to(&self) -> f64 {
        self.limited_by.as_ref().map_or(self.v_max, |l| l.speed)
    }

    /// The report as a table (its warnings are printed apart, to standard error).
    pub fn table(&self) -> String {
        let layup: Vec<String> = self.layup.iter().map(|a| format!("{a}")).collect();
        let mut out = format!(
            "design        [{}]s, T0 = {} deg, T1 = {} deg (M = {})\n",
            layup.join("/"),
            self.t0,
            self.t1,
            self.terms
        );
        if self.aero_model == Some(Aerodynamics::Unsteady) {
            out += "aerodynamics  unsteady (Theodorsen, finite state)\n";
        }
        let ceiling = self.searched_to();
        out += &format!("flutter       {}", speed(self.flutter_speed, ceiling));
        if let Some(f) = self.flutter_frequency_hz {
            out += &format!(" at {f:.3} Hz");
        }
        out += "\n";
        out += &format!("divergence    {}\n", speed(self.divergence_speed, ceiling));
        out += &format!("instability   {}\n", speed(self.instability_speed, ceiling));
        if let Some(limit) = &self.limited_by {
            out += &format!(
                "searched to   {} m/s, the validity limit of the aerodynamics for this design \
                 (v_max {} m/s asked): {}\n",
                crate::messages::num(limit.speed),
                crate::messages::num(limit.requested_v_max),
                limit.reason
            );
        }
        let f: Vec<String> = self
            .natural_frequencies_hz
            .iter()
            .take(6)
            .map(|f| format!("{f:.3}"))
            .collect();
        out += &format!("frequencies   {} Hz\n", f.join(", "));
        out += &format!("steering      {}\n", radius(self.min_steering_radius));
        if let Some(m) = &self.margins {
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
