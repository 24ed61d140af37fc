//! `towsteer sweep`: V-g / V-f data and plot with mode tracking (like the paper's Figure 5).

use std::fmt::Write as _;
use std::process::ExitCode;

use towsteer_core::stability::{self, StabilityResult};
use towsteer_core::{Aerodynamics, Design, PlateModel, Settings};

use crate::svg::{degrees, figure, Panel, Series};
use crate::text::{out_dir, speed, write};
use crate::{Failure, SweepArgs};

/// Modes of the unsteady (p-k) sweep.
const PK_MODES: usize = 8;

/// The sweep of `design` at `count` speeds 0, step, 2 step, ... under `aero`: the CSV of
/// frequency and damping per mode per speed, the V-g / V-f SVG, and the stability result.
/// Quasi-steady: every branch of the tracked sweep; unsteady: the [`PK_MODES`] lowest modes
/// by the p-k method with Jones' C(k) (the function the finite-state model realises), from the
/// first step on; a mode whose p-k iteration has fallen onto a lower mode's root is left out at
/// that speed.
pub fn sweep_files(
    settings: &Settings,
    design: &Design,
    step: f64,
    count: usize,
    aero: Aerodynamics,
) -> Result<(String, String, StabilityResult), Failure> {
    let model = PlateModel::new(Settings {
        aero,
        ..settings.clone()
    })?;
    let result = model.analyse(design)?;
    let speeds: Vec<f64> = (0..count).map(|i| i as f64 * step).collect();
    let points = match aero {
        Aerodynamics::QuasiSteady => stability::sweep(&model.modal(design)?, &speeds)
            .map_err(|e| Failure::run(e.to_string()))?,
        // The p-k method starts above V = 0 (the reduced frequency is omega b / V).
        Aerodynamics::Unsteady => {
            let mut points = model.unsteady_system(design)?.pk_sweep(
                &towsteer_core::aero::theodorsen::jones,
                PK_MODES,
                &speeds[1..],
            )?;
            // Past a coalescence (bending-torsion flutter) the p-k iteration of both modes
            // can converge to the same root: keep it once, so no curve is drawn twice and the
            // lost partner shows as a gap rather than as a copy.
            for p in &mut points {
                for m in 1..p.modes.len() {
                    if let Some(a) = p.modes[m] {
                        let same = |b: &Option<(f64, f64)>| {
                            b.is_some_and(|b| {
                                (a.0 - b.0).abs() <= 1e-9 * a.0 && (a.1 - b.1).abs() <= 1e-9
                            })
                        };
                        if p.modes[..m].iter().any(same) {
                            p.modes[m] = None;
                        }
                    }
                }
            }
            points
        }
    };
    let mut csv = String::from("speed_mps,mode,frequency_hz,damping_ratio\n");
    for p in &points {
        for (m, v) in p.modes.iter().enumerate() {
            if let Some((f, z)) = v {
                let _ = writeln!(csv, "{},{},{:.9},{:.9}", p.speed, m + 1, f, z + 0.0);
            }
        }
    }
    // Plot the branches that start among the six lowest modes.
    let shown = 6.min(points.first().map_or(0, |p| p.modes.len()));
    let series = |pick: fn((f64, f64)) -> f64| -> Vec<Series> {
        (0..shown)
            .map(|m| {
                Series::line(
                    format!("mode {}", m + 1),
                    points
                        .iter()
                        .map(|p| p.modes[m].map(|v| (p.speed, pick(v))))
                        .collect(),
                )
            })
            .collect()
    };
    let layup: Vec<String> = design.layup.iter().map(|a| format!("{a}")).collect();
    let title = format!(
        "[{}]s, T0 = {}, T1 = {}: V-g and V-f{}",
        layup.join("/"),
        degrees(design.t0),
        degrees(design.t1),
        match aero {
            Aerodynamics::QuasiSteady => "",
            Aerodynamics::Unsteady => " (unsteady, p-k)",
        }
    );
    let svg = figure(
        &title,
        "airspeed V (m/s)",
        &[
            Panel {
                y_label: "damping ratio (< 0: unstable)".into(),
                series: series(|v| v.1),
                zero_line: true,
            },
            Panel {
                y_label: "frequency (Hz)".into(),
                series: series(|v| v.0),
                zero_line: false,
            },
        ],
    );
    Ok((csv, svg, result))
}

/// Runs the command.
pub fn run(args: &SweepArgs) -> Result<ExitCode, Failure> {
    let (settings, design) = args.design.resolve()?;
    if !(args.step.is_finite() && args.step > 0.0) {
        return Err(Failure::input(format!(
            "--step must be a positive speed increment in m/s, got {}",
            args.step
        )));
    }
    let count = (settings.v_max / args.step).floor() as usize;
    if count > 100_000 {
        return Err(Failure::input(format!(
            "--step {} gives {count} speeds up to --v-max {}: use a step of at least {:.3e} m/s",
            args.step,
            settings.v_max,
            settings.v_max / 100_000.0
        )));
    }
    out_dir(&args.out)?;
    let count = count + 1;
    let (csv, svg, result) = sweep_files(&settings, &design, args.step, count, args.aero)?;
    let csv_path = args.out.join("sweep.csv");
    let svg_path = args.out.join("vg.svg");
    write(&csv_path, &csv)?;
    write(&svg_path, &svg)?;
    let show = |v: Option<f64>| speed(v, settings.v_max);
    println!("flutter     {}", show(result.flutter.map(|f| f.speed)));
    println!("divergence  {}", show(result.divergence_speed));
    println!(
        "wrote {} ({} speeds) and {}",
        csv_path.display(),
        // The unsteady sweep starts at the first step.
        count - usize::from(args.aero == Aerodynamics::Unsteady),
        svg_path.display()
    );
    Ok(ExitCode::SUCCESS)
}
