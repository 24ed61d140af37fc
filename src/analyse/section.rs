//! `towsteer analyse --section goland|FILE.json`: a uniform wing section (docs/model.md
//! section 12) under either aerodynamic model.

use std::process::ExitCode;

use serde::Serialize;
use towsteer_core::stability::{self, StabilityOptions};
use towsteer_core::{Aerodynamics, UnsteadySystem, WingSection};

use crate::messages::num;
use crate::settings::RunArgs;
use crate::Failure;

/// The JSON report of a section.
#[derive(Debug, Serialize)]
struct SectionReport {
    section: WingSection,
    aero_model: Aerodynamics,
    /// m/s, null when none below v_max.
    flutter_speed: Option<f64>,
    flutter_frequency_hz: Option<f64>,
    divergence_speed: Option<f64>,
    /// The first six coupled natural frequencies (Hz).
    natural_frequencies_hz: Vec<f64>,
}

fn load(spec: &str) -> Result<WingSection, Failure> {
    if spec == "goland" {
        return Ok(WingSection::goland());
    }
    let text = std::fs::read_to_string(spec).map_err(|e| {
        Failure::input(format!(
            "--section must be goland or a JSON file: cannot read {spec}: {e}"
        ))
    })?;
    serde_json::from_str(&text)
        .map_err(|e| Failure::input(format!("--section {spec}: not a wing section: {e}")))
}

/// Runs `analyse --section`: of the settings, only `--aero` and `--v-max` (which overrides the
/// section's ceiling) apply.
pub fn run(spec: &str, settings: &RunArgs, json: bool) -> Result<ExitCode, Failure> {
    if settings.file().is_some() {
        return Err(Failure::input(
            "analyse --section does not use --settings: a wing section takes its fields from its own JSON file",
        ));
    }
    let plate: Vec<&str> = crate::settings::KEYS
        .iter()
        .map(|k| k.name)
        .filter(|k| *k != "aero" && *k != "v_max")
        .collect();
    settings.refuse(
        &plate,
        "analyse --section",
        "a wing section takes its fields from its own JSON file (--aero and --v-max apply)",
    )?;
    let doc = settings.document()?;
    let aero = match doc.get("aero").and_then(|v| v.as_str()) {
        Some(a) => a.parse::<Aerodynamics>().map_err(Failure::input)?,
        None => Aerodynamics::QuasiSteady,
    };
    let mut section = load(spec)?;
    if settings.given().iter().any(|k| k.name == "v_max") {
        if let Some(v) = doc.get("v_max").and_then(|v| v.as_f64()) {
            section.v_max = v;
        }
    }
    section.validate().map_err(towsteer_core::Error::from)?;
    let result = match aero {
        Aerodynamics::QuasiSteady => {
            let modal = section
                .quasi_steady_system()?
                .modal()
                .map_err(towsteer_core::Error::from)?;
            let opts = StabilityOptions {
                v_max: section.v_max,
                ..StabilityOptions::default()
            };
            stability::analyse(&modal, &opts).map_err(towsteer_core::Error::from)?
        }
        Aerodynamics::Unsteady => UnsteadySystem::section(&section)?.analyse(section.v_max, 0.0)?,
    };
    let report = SectionReport {
        flutter_speed: result.flutter.map(|f| f.speed),
        flutter_frequency_hz: result.flutter.map(|f| f.frequency_hz),
        divergence_speed: result.divergence_speed,
        natural_frequencies_hz: result
            .natural_frequencies_hz
            .iter()
            .take(6)
            .copied()
            .collect(),
        section,
        aero_model: aero,
    };
    if json {
        println!(
            "{}",
            serde_json::to_string(&report).map_err(|e| Failure::run(e.to_string()))?
        );
    } else {
        let none = || format!("none below {} m/s", num(report.section.v_max));
        let model = match aero {
            Aerodynamics::QuasiSteady => "quasi-steady",
            Aerodynamics::Unsteady => "unsteady (finite state)",
        };
        println!("wing section  {spec}, {model} aerodynamics");
        match (report.flutter_speed, report.flutter_frequency_hz) {
            (Some(v), Some(f)) => println!("flutter       {v:.3} m/s at {f:.3} Hz"),
            _ => println!("flutter       {}", none()),
        }
        match report.divergence_speed {
            Some(v) => println!("divergence    {v:.3} m/s"),
            None => println!("divergence    {}", none()),
        }
        let f: Vec<String> = report
            .natural_frequencies_hz
            .iter()
            .map(|f| format!("{f:.3}"))
            .collect();
        println!("frequencies   {} Hz", f.join(", "));
    }
    Ok(ExitCode::SUCCESS)
}
