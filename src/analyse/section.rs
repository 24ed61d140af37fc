//! `towsteer analyse --section goland|FILE.json`: a uniform wing section (docs/model.md
//! section 12) under either aerodynamic model.

use std::process::ExitCode;

use serde::Serialize;
use towsteer_core::stability::{self, StabilityOptions};
use towsteer_core::{Aerodynamics, UnsteadySystem, WingSection};

use crate::Failure;

/// The JSON report of a section.
#[derive(Debug, Serialize)]
struct SectionReport {
    section: WingSection,
    aero_model: Aerodynamics,
    /// m/s, null when none below v_max.
    flutter_speed: Option<f64>,
    flutter_frequency_rad_s: Option<f64>,
    divergence_speed: Option<f64>,
    /// The first six coupled natural frequencies (rad/s).
    natural_frequencies_rad_s: Vec<f64>,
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

/// Runs `analyse --section`.
pub fn run(spec: &str, aero: Aerodynamics, json: bool) -> Result<ExitCode, Failure> {
    let section = load(spec)?;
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
    let tau = std::f64::consts::TAU;
    let report = SectionReport {
        flutter_speed: result.flutter.map(|f| f.speed),
        flutter_frequency_rad_s: result.flutter.map(|f| f.frequency_hz * tau),
        divergence_speed: result.divergence_speed,
        natural_frequencies_rad_s: result
            .natural_frequencies_hz
            .iter()
            .take(6)
            .map(|f| f * tau)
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
        let none = || format!("none below {} m/s", report.section.v_max);
        let model = match aero {
            Aerodynamics::QuasiSteady => "quasi-steady",
            Aerodynamics::Unsteady => "unsteady (finite state)",
        };
        println!("wing section  {spec}, {model} aerodynamics");
        match (report.flutter_speed, report.flutter_frequency_rad_s) {
            (Some(v), Some(w)) => println!("flutter       {v:.3} m/s at {w:.2} rad/s"),
            _ => println!("flutter       {}", none()),
        }
        match report.divergence_speed {
            Some(v) => println!("divergence    {v:.3} m/s"),
            None => println!("divergence    {}", none()),
        }
        let w: Vec<String> = report
            .natural_frequencies_rad_s
            .iter()
            .map(|w| format!("{w:.2}"))
            .collect();
        println!("frequencies   {} rad/s", w.join(", "));
    }
    Ok(ExitCode::SUCCESS)
}
