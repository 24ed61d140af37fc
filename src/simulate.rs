//! `towsteer simulate`: the time response of a design at an airspeed in a steady upward gust,
//! from rest in the static shape of a tip load (the FMU's initial state): tip deflection and
//! twist and the root loads (shear, bending moment, torque by force summation, docs/model.md
//! section 13) at every step, by the exact zero-order-hold discretisation of the quasi-steady
//! state equation (`core/src/response.rs`), as CSV.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use towsteer_core::loads::{RootLoad, RootLoads};
use towsteer_core::response::TimeResponse;
use towsteer_core::PlateModel;

use crate::text::write_files;
use crate::{DesignArgs, Failure};

/// The most steps one run may take (the CSV holds a line per step).
pub const MAX_STEPS: f64 = 1e7;

/// Arguments of `towsteer simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    design: DesignArgs,
    /// Airspeed (m/s, >= 0), constant over the run.
    #[arg(long, allow_hyphen_values = true)]
    airspeed: f64,
    /// Upward gust velocity (m/s), constant over the run.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    gust: f64,
    /// Tip deflection (m, positive down, at most the span in magnitude) of the static tip-load
    /// shape the plate starts from, at rest.
    #[arg(long, default_value_t = 1e-3, allow_hyphen_values = true)]
    initial_tip_deflection: f64,
    /// Duration of the run (s).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    duration: f64,
    /// Time step (s): the response is exact at every step, whatever its size.
    #[arg(long, default_value_t = 1e-3, allow_hyphen_values = true)]
    step: f64,
    /// Write the CSV to this file instead of the standard output.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print a JSON summary (final values and peaks) instead of the CSV's summary line.
    #[arg(long)]
    json: bool,
}

/// One line of the response.
struct Sample {
    t: f64,
    tip_deflection: f64,
    tip_twist: f64,
    loads: RootLoad,
}

/// `value` when `ok`, otherwise an input error naming `--name`, the value and what it must be.
fn checked(name: &str, value: f64, ok: bool, must: &str) -> Result<f64, Failure> {
    if ok && value.is_finite() {
        Ok(value)
    } else {
        Err(Failure::input(format!("--{name} must {must}, got {value}")))
    }
}

/// The response at every step of the run.
fn respond(args: &SimulateArgs) -> Result<Vec<Sample>, Failure> {
    let (settings, design) = args.design.resolve()?;
    let v = checked(
        "airspeed",
        args.airspeed,
        args.airspeed >= 0.0,
        "be finite and >= 0 (m/s)",
    )?;
    let gust = checked("gust", args.gust, true, "be finite (m/s)")?;
    let span = settings.span;
    let w0 = checked(
        "initial-tip-deflection",
        args.initial_tip_deflection,
        args.initial_tip_deflection.abs() <= span,
        &format!("lie in [-{span}, {span}] m (the span)"),
    )?;
    let step = checked(
        "step",
        args.step,
        args.step > 0.0,
        "be positive and finite (s)",
    )?;
    let duration = checked(
        "duration",
        args.duration,
        args.duration >= step,
        &format!("be at least --step ({step} s)"),
    )?;
    let steps = (duration / step).round();
    if steps > MAX_STEPS {
        return Err(Failure::input(format!(
            "--duration {duration} s in steps of --step {step} s is {steps:e} steps, more than \
             {MAX_STEPS:e}: take a longer step or a shorter run"
        )));
    }
    let model = PlateModel::new(settings)?;
    let system = model.system(&design)?;
    let response = TimeResponse::new(&model, &system, model.modal(&design)?)?;
    let loads = RootLoads::new(&model, &design)?;
    let disc = response
        .discretise(v, step)
        .map_err(|e| Failure::run(e.to_string()))?;
    let s = response.state_matrix(v);
    let g = response.gust_input(v);
    let dim = response.state_dim();
    let n = dim / 2;
    let sample = |t: f64, z: &[f64]| {
        // q, q' and q'' of the state: z' = S_z z + g w_g, mapped to the generalised coordinates.
        let zdot: Vec<f64> = (0..dim)
            .map(|i| dot(&s[i * dim..(i + 1) * dim], z) + g[i] * gust)
            .collect();
        let (x, xdot) = (response.to_physical(z), response.to_physical(&zdot));
        Sample {
            t,
            tip_deflection: response.tip_deflection(z),
            tip_twist: response.tip_twist(z),
            loads: loads.of_motion(v, gust, &x[..n], &x[n..], &xdot[n..]),
        }
    };
    let mut z = response.static_tip_state(w0);
    let mut next = vec![0.0; dim];
    let mut out = vec![sample(0.0, &z)];
    for k in 1..=steps as usize {
        disc.step(&z, gust, &mut next);
        std::mem::swap(&mut z, &mut next);
        if z.iter().any(|v| !v.is_finite() || v.abs() > 1e100) {
            return Err(Failure::run(format!(
                "the response overflows at t = {} s (V = {v} m/s is far above the instability \
                 speed): take a shorter run",
                k as f64 * step
            )));
        }
        out.push(sample(k as f64 * step, &z));
    }
    Ok(out)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Writes the CSV to `path` atomically, creating its directory if needed.
fn write_csv(path: &std::path::Path, csv: &str) -> Result<(), Failure> {
    let name = path
        .file_name()
        .ok_or_else(|| Failure::input(format!("--out {} names no file", path.display())))?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    write_files(
        dir,
        &[(name.to_string_lossy().into_owned(), csv.to_string())],
    )
}

/// Runs the command.
pub fn run(args: &SimulateArgs) -> Result<ExitCode, Failure> {
    let samples = respond(args)?;
    let mut csv = String::from(
        "time_s,tip_deflection_m,tip_twist_rad,root_shear_n,root_bending_moment_nm,root_torque_nm\n",
    );
    for s in &samples {
        let _ = writeln!(
            csv,
            "{},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}",
            s.t,
            s.tip_deflection,
            s.tip_twist,
            s.loads.shear,
            s.loads.bending_moment,
            s.loads.torque
        );
    }
    let peak = |f: fn(&Sample) -> f64| samples.iter().map(f).fold(0.0, |m: f64, x| m.max(x.abs()));
    let last = &samples[samples.len() - 1];
    if args.json {
        let summary = serde_json::json!({
            "airspeed": args.airspeed,
            "gust_velocity": args.gust,
            "steps": samples.len() - 1,
            "final": {
                "time": last.t,
                "tip_deflection": last.tip_deflection,
                "tip_twist": last.tip_twist,
                "root_shear": last.loads.shear,
                "root_bending_moment": last.loads.bending_moment,
                "root_torque": last.loads.torque,
            },
            "peak": {
                "tip_deflection": peak(|s| s.tip_deflection),
                "root_shear": peak(|s| s.loads.shear),
                "root_bending_moment": peak(|s| s.loads.bending_moment),
                "root_torque": peak(|s| s.loads.torque),
            },
        });
        if let Some(path) = &args.out {
            write_csv(path, &csv)?;
        }
        println!("{summary:#}");
        return Ok(ExitCode::SUCCESS);
    }
    match &args.out {
        Some(path) => {
            write_csv(path, &csv)?;
            println!(
                "wrote {} ({} steps); at t = {} s: tip {:.4e} m, root shear {:.4e} N, bending \
                 moment {:.4e} N m, torque {:.4e} N m",
                path.display(),
                samples.len() - 1,
                last.t,
                last.tip_deflection,
                last.loads.shear,
                last.loads.bending_moment,
                last.loads.torque
            );
        }
        None => print!("{csv}"),
    }
    Ok(ExitCode::SUCCESS)
}
