//! `towsteer lp-optimise`: the continuous lamination-parameter optimum (an upper bound on what
//! tow steering reaches), the fibre angles retrieved from it with their true speed, and the
//! direct T0/T1 optimum by differential evolution.

use std::process::ExitCode;

use clap::Args;
use serde::Serialize;
use towsteer_core::laminate::min_steering_radius_of;
use towsteer_core::{Design, PlateModel};
use towsteer_lp::optimise::{maximise_instability_speed, ContinuousOptimum, ScpOptions};
use towsteer_lp::retrieve::{retrieve_ply_tow_angles, retrieve_tow_angles, Retrieved};
use towsteer_lp::stations::StationModel;
use towsteer_lp::LpError;
use towsteer_optim::{optimise_tow_angles, DeOptions, OptimError, TowOptimum};

use crate::optimise::radius;
use crate::{parse_layup, Failure, SettingsArgs};

/// Arguments of `towsteer lp-optimise`.
#[derive(Debug, Args)]
pub struct LpOptimiseArgs {
    /// Half stack in degrees, outer ply first, comma separated (the laminate is symmetric).
    #[arg(long, default_value = "0,-45,45", allow_hyphen_values = true)]
    layup: String,
    /// Spanwise stations K (at least 2) carrying lamination parameters; D(x) is interpolated
    /// linearly between them.
    #[arg(long, default_value_t = 5, allow_hyphen_values = true)]
    stations: i64,
    /// Seed of the differential evolution of the direct T0/T1 optimum.
    #[arg(long)]
    seed: Option<u64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    settings: SettingsArgs,
}

fn lp_failure(e: LpError) -> Failure {
    match e {
        LpError::Core(core) => Failure::from(core),
        LpError::Option { .. } | LpError::NotFinite { .. } => Failure::input(e.to_string()),
        _ => Failure::run(e.to_string()),
    }
}

fn optim_failure(e: OptimError) -> Failure {
    match e {
        OptimError::Model(core) => Failure::from(core),
        OptimError::Option { .. } => Failure::input(e.to_string()),
        _ => Failure::run(e.to_string()),
    }
}

#[derive(Debug, Serialize)]
struct Station {
    xi: f64,
    zeta9: f64,
    zeta10: f64,
    zeta11: f64,
    zeta12: f64,
}

#[derive(Debug, Serialize)]
struct Continuous {
    instability_speed: f64,
    flutter_speed: Option<f64>,
    divergence_speed: Option<f64>,
    lamination_parameters: Vec<Station>,
    iterations: usize,
    stop: String,
}

#[derive(Debug, Serialize)]
struct RetrievedReport {
    layup: Vec<f64>,
    t0: f64,
    t1: f64,
    instability_speed: f64,
    flutter_speed: Option<f64>,
    divergence_speed: Option<f64>,
    rms_mismatch: f64,
    /// Smallest fibre radius of curvature (m), null when straight.
    min_steering_radius: Option<f64>,
}

#[derive(Debug, Serialize)]
struct PerPlyReport {
    layup: Vec<f64>,
    ply_tow: Vec<[f64; 2]>,
    instability_speed: f64,
    flutter_speed: Option<f64>,
    divergence_speed: Option<f64>,
    rms_mismatch: f64,
    /// Smallest fibre radius of curvature (m), null when straight.
    min_steering_radius: Option<f64>,
}

#[derive(Debug, Serialize)]
struct Direct {
    t0: f64,
    t1: f64,
    instability_speed: f64,
    flutter_speed: Option<f64>,
    divergence_speed: Option<f64>,
    evaluations: usize,
}

#[derive(Debug, Serialize)]
struct Report {
    stations: usize,
    terms: usize,
    v_max: f64,
    continuous: Continuous,
    retrieved: RetrievedReport,
    retrieved_per_ply: PerPlyReport,
    direct: Direct,
    warnings: Vec<String>,
}

fn report(
    st: &StationModel,
    opt: ContinuousOptimum,
    back: Retrieved,
    per_ply: Retrieved,
    direct: TowOptimum,
) -> Report {
    let span = st.settings().span;
    let shared = Design::new(back.layup.clone(), back.t0, back.t1);
    let own = Design::with_ply_tow(
        per_ply.layup.clone(),
        per_ply.ply_tow.clone().unwrap_or_default(),
    );
    Report {
        stations: st.stations(),
        terms: st.settings().terms,
        v_max: st.settings().v_max,
        continuous: Continuous {
            instability_speed: opt.instability_speed,
            flutter_speed: opt.flutter_speed,
            divergence_speed: opt.divergence_speed,
            lamination_parameters: opt
                .stations
                .iter()
                .enumerate()
                .map(|(k, z)| Station {
                    xi: st.station_xi(k),
                    zeta9: z[0],
                    zeta10: z[1],
                    zeta11: z[2],
                    zeta12: z[3],
                })
                .collect(),
            iterations: opt.iterations,
            stop: opt.stop,
        },
        retrieved: RetrievedReport {
            layup: back.layup,
            t0: back.t0,
            t1: back.t1,
            instability_speed: back.instability_speed,
            flutter_speed: back.flutter_speed,
            divergence_speed: back.divergence_speed,
            rms_mismatch: back.rms_mismatch,
            min_steering_radius: min_steering_radius_of(&shared, span),
        },
        retrieved_per_ply: PerPlyReport {
            layup: per_ply.layup,
            ply_tow: per_ply.ply_tow.unwrap_or_default(),
            instability_speed: per_ply.instability_speed,
            flutter_speed: per_ply.flutter_speed,
            divergence_speed: per_ply.divergence_speed,
            rms_mismatch: per_ply.rms_mismatch,
            min_steering_radius: min_steering_radius_of(&own, span),
        },
        direct: Direct {
            t0: direct.t0,
            t1: direct.t1,
            instability_speed: direct.instability_speed,
            flutter_speed: direct.flutter_speed,
            divergence_speed: direct.divergence_speed,
            evaluations: direct.evaluations,
        },
        warnings: opt.warnings,
    }
}

fn speeds(flutter: Option<f64>, divergence: Option<f64>, v_max: f64) -> String {
    let s = |v: Option<f64>| v.map_or_else(|| format!("none below {v_max}"), |v| format!("{v:.3}"));
    format!("flutter {}, divergence {}", s(flutter), s(divergence))
}

fn table(r: &Report) -> String {
    let layup: Vec<String> = r.retrieved.layup.iter().map(|a| format!("{a}")).collect();
    let mut out = format!(
        "laminate      [{}]s, {} stations, M = {}\n",
        layup.join("/"),
        r.stations,
        r.terms
    );
    let c = &r.continuous;
    out += &format!(
        "continuous    {:.3} m/s ({}; {} SCP iterations, stopped: {})\n",
        c.instability_speed,
        speeds(c.flutter_speed, c.divergence_speed, r.v_max),
        c.iterations,
        c.stop
    );
    out += "              xi      zeta9    zeta10    zeta11    zeta12\n";
    for s in &c.lamination_parameters {
        out += &format!(
            "              {:.3} {:>9.5} {:>9.5} {:>9.5} {:>9.5}\n",
            s.xi, s.zeta9, s.zeta10, s.zeta11, s.zeta12
        );
    }
    let b = &r.retrieved;
    out += &format!(
        "retrieved     T0 = {:.2} deg, T1 = {:.2} deg: {:.3} m/s ({}; rms mismatch {:.4}; {})\n",
        b.t0,
        b.t1,
        b.instability_speed,
        speeds(b.flutter_speed, b.divergence_speed, r.v_max),
        b.rms_mismatch,
        radius(b.min_steering_radius)
    );
    let p = &r.retrieved_per_ply;
    let pairs: Vec<String> = p
        .ply_tow
        .iter()
        .map(|[a, b]| format!("{a:.2}/{b:.2}"))
        .collect();
    out += &format!(
        "per ply       T0/T1 = {} deg: {:.3} m/s ({}; rms mismatch {:.4}; {})\n",
        pairs.join(", "),
        p.instability_speed,
        speeds(p.flutter_speed, p.divergence_speed, r.v_max),
        p.rms_mismatch,
        radius(p.min_steering_radius)
    );
    let d = &r.direct;
    out += &format!(
        "direct T0/T1  T0 = {:.2} deg, T1 = {:.2} deg: {:.3} m/s ({}; {} evaluations)\n",
        d.t0,
        d.t1,
        d.instability_speed,
        speeds(d.flutter_speed, d.divergence_speed, r.v_max),
        d.evaluations
    );
    out
}

/// Runs the command.
pub fn run(args: &LpOptimiseArgs) -> Result<ExitCode, Failure> {
    let settings = args.settings.settings()?;
    let layup = parse_layup(&args.layup)?;
    Design::new(layup.clone(), 0.0, 0.0)
        .validate()
        .map_err(|e| Failure::input(e.to_string()))?;
    let stations = usize::try_from(args.stations)
        .ok()
        .filter(|&k| k >= 2)
        .ok_or_else(|| {
            Failure::input(format!(
                "--stations must be a whole number of at least 2 (root and tip), got {}",
                args.stations
            ))
        })?;
    let plate = PlateModel::new(settings)?;
    let mut de = DeOptions::default();
    if let Some(seed) = args.seed {
        de.seed = seed;
    }
    let direct = optimise_tow_angles(&plate, &layup, &de).map_err(optim_failure)?;
    let st = StationModel::new(&plate, &layup, stations).map_err(lp_failure)?;
    // The relaxation starts from the best tow path, so the bound it reports is never below it
    // by more than the interpolation between stations.
    let start = st.sample(&Design::new(layup.clone(), direct.t0, direct.t1));
    let opt =
        maximise_instability_speed(&st, &start, &ScpOptions::default()).map_err(lp_failure)?;
    let lp: Vec<_> = opt
        .stations
        .iter()
        .map(|z| towsteer_lp::region::from_array(*z))
        .collect();
    let back = retrieve_tow_angles(&plate, &st, &layup, &lp).map_err(lp_failure)?;
    let per_ply = retrieve_ply_tow_angles(&plate, &st, &layup, &lp).map_err(lp_failure)?;
    let r = report(&st, opt, back, per_ply, direct);
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    if args.json {
        let text = serde_json::to_string_pretty(&r)
            .map_err(|e| Failure::run(format!("cannot write the JSON report: {e}")))?;
        println!("{text}");
    } else {
        print!("{}", table(&r));
    }
    Ok(ExitCode::SUCCESS)
}
