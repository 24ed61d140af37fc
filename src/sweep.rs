//! `towsteer sweep`: V-g / V-f data and plot with mode tracking (like the paper's Figure 5).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use serde::Serialize;
use towsteer_core::stability::{self, StabilityResult};
use towsteer_core::{Aerodynamics, Design, PlateModel, Settings};

use crate::settings::{Run, RunArgs};
use crate::svg::{degrees, figure, Mark, Panel, Series};
use crate::text::{speed, write_files};
use crate::Failure;

/// Modes of the unsteady (p-k) sweep.
pub const PK_MODES: usize = 8;

/// The most speeds of a sweep (its memory is checked against the machine's too).
pub const MAX_SPEEDS: usize = 100_000;

/// Options of `towsteer sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    settings: RunArgs,
    /// Speed step (m/s) of the sweep from 0 to --v-max.
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    step: f64,
    /// Output directory (created if needed): sweep.csv and vg.svg. Nothing is written when the
    /// sweep fails.
    #[arg(long)]
    out: PathBuf,
    /// Print the summary as JSON (with the settings of the run).
    #[arg(long)]
    json: bool,
}

/// The files and numbers of a sweep.
pub struct SweepFiles {
    /// Frequency and damping ratio per branch per speed.
    pub csv: String,
    /// The V-g / V-f figure.
    pub svg: String,
    /// The stability analysis of the design.
    pub result: StabilityResult,
    /// The speeds swept.
    pub speeds: usize,
    /// The branches drawn in the figure (the CSV has every branch).
    pub drawn: usize,
}

/// The branches of a sweep of `dofs` degrees of freedom that the figure draws: every branch
/// converged in M, those starting from the lower half of the Ritz spectrum (the upper half moves
/// with M; docs/model.md, "Unconverged modes").
pub fn converged_branches(dofs: usize) -> usize {
    dofs.div_ceil(2).max(1)
}

/// The sweep of `design` at `count` speeds 0, step, 2 step, ... under `aero`: the CSV of
/// frequency and damping per mode per speed, the V-g / V-f SVG, and the stability result.
/// Quasi-steady: every branch of the tracked sweep; unsteady: the [`PK_MODES`] lowest modes
/// by the p-k method with Jones' C(k) (the function the finite-state model realises), from the
/// first step on; a mode whose p-k iteration has fallen onto a lower mode's root is left out at
/// that speed. The figure marks the flutter and divergence speeds and the required damping.
pub fn sweep_files(
    settings: &Settings,
    design: &Design,
    step: f64,
    count: usize,
    aero: Aerodynamics,
) -> Result<SweepFiles, Failure> {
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
                writeln!(csv, "{},{},{:.9},{:.9}", p.speed, m + 1, f, z + 0.0)?;
            }
        }
    }
    let branches = points.first().map_or(0, |p| p.modes.len());
    let drawn = branches.min(converged_branches(model.dofs()));
    let series = |pick: fn((f64, f64)) -> f64| -> Vec<Series> {
        (0..drawn)
            .map(|m| {
                Series::line(
                    format!("mode {}", m + 1),
                    points
                        .iter()
                        .map(|p| {
                            p.modes
                                .get(m)
                                .copied()
                                .flatten()
                                .map(|v| (p.speed, pick(v)))
                        })
                        .collect(),
                )
            })
            .collect()
    };
    let mut speeds_marked = Vec::new();
    if let Some(f) = result.flutter {
        speeds_marked.push(Mark::at_x(f.speed, format!("flutter {:.3} m/s", f.speed)));
    }
    if let Some(v) = result.divergence_speed {
        speeds_marked.push(Mark::at_x(v, format!("divergence {v:.3} m/s")));
    }
    let mut damping_marks = speeds_marked;
    if settings.damping_required > 0.0 {
        damping_marks.push(Mark::at_y(
            settings.damping_required,
            format!("required damping {}", settings.damping_required),
        ));
    }
    let frequency_marks = damping_marks
        .iter()
        .filter(|m| m.vertical)
        .map(|m| Mark::at_x(m.at, m.label.clone()))
        .collect();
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
    let limit = result.instability_speed().unwrap_or(settings.v_max);
    let window = damping_window(
        points
            .iter()
            .filter(|p| p.speed <= limit)
            .flat_map(|p| p.modes.iter().take(drawn).flatten().map(|v| v.1)),
        settings.damping_required,
    );
    let svg = figure(
        &title,
        "airspeed V (m/s)",
        &[
            Panel {
                zero_line: true,
                marks: damping_marks,
                y_window: Some(window),
                ..Panel::new("damping ratio (< 0: unstable)", series(|v| v.1))
            },
            Panel {
                marks: frequency_marks,
                ..Panel::new("frequency (Hz)", series(|v| v.0))
            },
        ],
    );
    Ok(SweepFiles {
        csv,
        svg,
        result,
        speeds: points.len(),
        drawn,
    })
}

/// The damping axis of a V-g figure: the damping ratios of the drawn branches up to the first
/// instability (where a reader looks for the crossing), zero and the required damping, with a
/// quarter of their span on either side; a branch that runs beyond (towards the damping ratio
/// of +-1 that a branch reaches where it turns non-oscillatory) is cut at the frame. Within
/// [-1, 1], the range of a damping ratio.
pub fn damping_window(damping: impl Iterator<Item = f64>, required: f64) -> (f64, f64) {
    let (lo, hi) = damping
        .filter(|z| z.is_finite())
        .chain([0.0, required])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), z| {
            (lo.min(z), hi.max(z))
        });
    let pad = (0.25 * (hi - lo)).max(0.01);
    ((lo - pad).max(-1.0), (hi + pad).min(1.0))
}

/// The JSON summary of a sweep.
#[derive(Debug, Serialize)]
struct Summary {
    flutter_speed: Option<f64>,
    flutter_frequency_hz: Option<f64>,
    divergence_speed: Option<f64>,
    speeds: usize,
    branches_drawn: usize,
    files: Vec<String>,
}

/// The speeds of a sweep up to `v_max` by `step`, checked.
fn count(run: &Run, step: f64) -> Result<usize, Failure> {
    if !(step.is_finite() && step > 0.0) {
        return Err(Failure::input(format!(
            "--step must be a positive speed increment in m/s, got {}",
            crate::messages::num(step)
        )));
    }
    let v_max = run.settings.v_max;
    let speeds = (v_max / step).floor() + 1.0;
    if speeds > MAX_SPEEDS as f64 {
        return Err(Failure::input(format!(
            "--step {} gives {} speeds up to --v-max {}: at most {MAX_SPEEDS}; use a step of at least {} m/s",
            crate::messages::num(step),
            crate::messages::num(speeds),
            crate::messages::num(v_max),
            crate::messages::num(v_max / (MAX_SPEEDS - 1) as f64)
        )));
    }
    let speeds = speeds as usize;
    // Each speed holds every branch's frequency and damping, and a CSV row of about 60 bytes.
    let dofs = run.settings.dofs();
    crate::budget::check(
        &format!(
            "--step {} ({speeds} speeds up to --v-max {})",
            crate::messages::num(step),
            crate::messages::num(v_max)
        ),
        speeds as u64,
        (dofs * (16 + 60)) as f64,
        &format!("a speed of {dofs} branches"),
    )?;
    Ok(speeds)
}

/// Runs the command.
pub fn run(args: &SweepArgs) -> Result<ExitCode, Failure> {
    let run = args.settings.run()?;
    let speeds = count(&run, args.step)?;
    let s = sweep_files(&run.settings, &run.design, args.step, speeds, run.aero)?;
    let files = vec![
        ("sweep.csv".to_string(), s.csv),
        ("vg.svg".to_string(), s.svg),
    ];
    write_files(&args.out, &files)?;
    let csv_path = args.out.join("sweep.csv");
    let svg_path = args.out.join("vg.svg");
    if args.json {
        let summary = Summary {
            flutter_speed: s.result.flutter.map(|f| f.speed),
            flutter_frequency_hz: s.result.flutter.map(|f| f.frequency_hz),
            divergence_speed: s.result.divergence_speed,
            speeds: s.speeds,
            branches_drawn: s.drawn,
            files: [&csv_path, &svg_path]
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
        };
        println!("{}", crate::text::json(&run.record(&summary))?);
        return Ok(ExitCode::SUCCESS);
    }
    let show = |v: Option<f64>| speed(v, run.settings.v_max);
    println!("flutter     {}", show(s.result.flutter.map(|f| f.speed)));
    println!("divergence  {}", show(s.result.divergence_speed));
    println!(
        "wrote {} ({} speeds) and {} ({} branches)",
        csv_path.display(),
        s.speeds,
        svg_path.display(),
        s.drawn
    );
    Ok(ExitCode::SUCCESS)
}
