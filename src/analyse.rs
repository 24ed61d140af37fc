//! `towsteer analyse`: one design as a table or JSON, or a JSON-lines batch in parallel.

use std::collections::HashMap;
use std::process::ExitCode;
use std::sync::Arc;

use rayon::prelude::*;
use serde::Serialize;
use serde_json::{Map, Value};
use towsteer_core::laminate::{min_steering_radius_of, steering_radii};
use towsteer_core::{Design, PlateModel, Settings, StabilityResult};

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
}

impl Report {
    fn new(design: &Design, settings: &Settings, r: &StabilityResult) -> Self {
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
        }
    }
}

fn speed(v: Option<f64>, v_max: f64) -> String {
    v.map_or_else(
        || format!("none below {v_max} m/s"),
        |v| format!("{v:.3} m/s"),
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
    out += &format!(
        "steering      {}\n",
        crate::optimise::radius(report.min_steering_radius)
    );
    out
}

/// Runs the command.
pub fn run(args: &AnalyseArgs) -> Result<ExitCode, Failure> {
    if let Some(path) = &args.batch {
        if !args.json {
            return Err(Failure::input("--batch writes JSON lines: add --json"));
        }
        let text = std::fs::read_to_string(path).map_err(|e| {
            Failure::input(format!("cannot read batch file {}: {e}", path.display()))
        })?;
        let base = args.design.settings.settings()?;
        return Ok(batch(&text, &base));
    }
    let (settings, design) = args.design.resolve()?;
    let model = PlateModel::new(settings.clone())?;
    let result = model.analyse(&design)?;
    let report = Report::new(&design, &settings, &result);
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

/// One parsed batch line: its design and settings.
fn parse_line(line: &str, base: &Settings) -> Parsed {
    let value: Value = serde_json::from_str(line).map_err(|e| format!("not valid JSON: {e}"))?;
    let Value::Object(mut fields) = value else {
        return Err(
            "expected a JSON object such as {\"layup\":[0,-45,45],\"t0\":-13.84,\"t1\":62.83}"
                .into(),
        );
    };
    let layup = fields
        .remove("layup")
        .ok_or("missing \"layup\" (the half stack in degrees)")?;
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

fn batch(text: &str, base: &Settings) -> ExitCode {
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty())
        .collect();
    let parsed: Vec<(usize, Parsed)> = lines
        .iter()
        .map(|&(n, l)| (n, parse_line(l, base)))
        .collect();
    // One model per distinct setting, shared by the designs that use it.
    let mut models: HashMap<String, Result<Arc<PlateModel>, String>> = HashMap::new();
    for (_, p) in &parsed {
        if let Ok((_, s)) = p {
            let key = serde_json::to_string(s).unwrap_or_default();
            models.entry(key).or_insert_with(|| {
                PlateModel::new(s.clone())
                    .map(Arc::new)
                    .map_err(|e| e.to_string())
            });
        }
    }
    let outputs: Vec<Result<String, String>> = parsed
        .par_iter()
        .map(|(_, p)| {
            let (design, settings) = p.as_ref().map_err(|e| e.clone())?;
            let key = serde_json::to_string(settings).unwrap_or_default();
            let model = models
                .get(&key)
                .ok_or("internal: model missing")?
                .as_ref()
                .map_err(|e| e.clone())?;
            let r = model.analyse(design).map_err(|e| e.to_string())?;
            serde_json::to_string(&Report::new(design, settings, &r)).map_err(|e| e.to_string())
        })
        .collect();
    let mut bad = 0;
    for ((line, _), out) in parsed.iter().zip(outputs) {
        match out {
            Ok(json) => println!("{json}"),
            Err(msg) => {
                bad += 1;
                eprintln!("error: line {line}: {msg}");
                println!("{}", serde_json::json!({ "line": line, "error": msg }));
            }
        }
    }
    if bad > 0 {
        eprintln!("error: {bad} of {} lines failed", parsed.len());
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
