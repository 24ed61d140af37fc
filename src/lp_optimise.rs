//! `towsteer lp-optimise`: the lamination-parameter relaxation's optimum (a local optimum
//! climbed from the direct T0/T1 optimum: an estimate of what tow steering reaches, not a
//! bound), the fibre angles retrieved from it with their true speed, and the direct T0/T1
//! optimum by differential evolution. The study is [`towsteer_lp::study::LpStudy`].

use std::process::ExitCode;

use clap::Args;
use towsteer_core::Aerodynamics;
use towsteer_lp::study::{LpReport, LpStudy};
use towsteer_plugin_api::Registry;

use crate::messages::num;
use crate::optimise::Lab;
use crate::settings::{Run, RunArgs};
use crate::text::radius;
use crate::Failure;

/// Arguments of `towsteer lp-optimise`.
#[derive(Debug, Args)]
pub struct LpOptimiseArgs {
    /// Spanwise stations K (at least 2) carrying lamination parameters; D(x) is interpolated
    /// linearly between them (the memory it needs is checked against the machine's).
    #[arg(long, default_value_t = 5, allow_hyphen_values = true)]
    stations: i64,
    /// Seed of the differential evolution of the direct T0/T1 optimum.
    #[arg(long)]
    seed: Option<u64>,
    /// Smallest admissible steering radius of any fibre (m), kept by the direct optimum
    /// (feasibility-first) and by both retrievals (docs/model.md section 3); the relaxation
    /// ignores it. Default: none.
    #[arg(long, allow_hyphen_values = true)]
    min_radius: Option<f64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    settings: RunArgs,
}

/// The memory of a station of the relaxation with `dofs` degrees of freedom (bytes): the four
/// stiffness matrices of its lamination parameters (dofs x dofs each), twice for the
/// sensitivities' work, and its share of the conic programme: 41 KB at M = 12, above the 28 KB a
/// station measured (peak resident memory of 50 and 1,600 stations at M = 12).
pub fn station_bytes(dofs: usize) -> f64 {
    2.0 * 4.0 * (dofs * dofs * 8) as f64 + 4096.0
}

impl LpOptimiseArgs {
    /// The study the arguments describe, on the laminate of `run`.
    pub fn study(&self, run: &Run) -> Result<LpStudy, Failure> {
        let layup = run.design.layup.clone();
        let stations = usize::try_from(self.stations)
            .ok()
            .filter(|&k| k >= 2)
            .ok_or_else(|| {
                Failure::input(format!(
                    "--stations must be a whole number of at least 2 (root and tip), got {}",
                    self.stations
                ))
            })?;
        let dofs = run.settings.dofs();
        crate::budget::check(
            &format!("--stations {stations}"),
            stations as u64,
            station_bytes(dofs),
            &format!("a station at M = {}", run.settings.terms),
        )?;
        let mut study = LpStudy::new(layup, stations);
        if let Some(seed) = self.seed {
            study.de.seed = seed;
        }
        study.min_radius = self.min_radius;
        Ok(study)
    }
}

fn speeds(flutter: Option<f64>, divergence: Option<f64>, v_max: f64) -> String {
    let s = |v: Option<f64>| {
        v.map_or_else(
            || format!("none below {}", num(v_max)),
            |v| format!("{v:.3}"),
        )
    };
    format!("flutter {}, divergence {}", s(flutter), s(divergence))
}

/// The steering radius of a design, and whether it lies on the bound when there is one.
fn steering(min_steering_radius: Option<f64>, active: Option<bool>) -> String {
    match active {
        Some(true) => format!("{}, on the bound", radius(min_steering_radius)),
        _ => radius(min_steering_radius),
    }
}

fn table(r: &LpReport) -> String {
    let layup: Vec<String> = r.retrieved.layup.iter().map(|a| format!("{a}")).collect();
    let mut out = format!(
        "laminate      [{}]s, {} stations, M = {}\n",
        layup.join("/"),
        r.stations,
        r.terms
    );
    let c = &r.continuous;
    out += &format!(
        "relaxation    {:.3} m/s, a local optimum of the lamination-parameter relaxation (an estimate, not a bound), climbed from {:.3} m/s at the direct optimum's parameters ({}; {} SCP iterations, stopped: {})\n",
        c.instability_speed,
        c.start_speed,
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
        steering(b.min_steering_radius, b.min_radius_active)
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
        steering(p.min_steering_radius, p.min_radius_active)
    );
    let d = &r.direct;
    out += &format!(
        "direct T0/T1  T0 = {:.2} deg, T1 = {:.2} deg: {:.3} m/s ({}; {}; {} evaluations)\n",
        d.t0,
        d.t1,
        d.instability_speed,
        speeds(d.flutter_speed, d.divergence_speed, r.v_max),
        steering(d.min_steering_radius, d.min_radius_active),
        d.evaluations
    );
    for (label, m) in [
        ("retrieved design", &b.margins),
        ("per-ply design", &p.margins),
        ("direct optimum", &d.margins),
    ] {
        out += &format!("margins of the {label}:\n");
        out += &crate::text::margins(m, r.v_max, 16);
    }
    if c.instability_speed < d.instability_speed {
        out += &format!(
            "note          the relaxation's optimum is below the direct T0/T1 optimum: with {} stations D(x), interpolated linearly between them, cannot follow the tow path ({:.3} m/s at the direct optimum's parameters against its {:.3}); more --stations follow it closer\n",
            r.stations, c.start_speed, d.instability_speed
        );
    }
    if let Some(bound) = r.min_radius {
        out += &format!(
            "constraint    min radius >= {} m (retrieved and direct designs; the relaxation ignores it)\n",
            num(bound)
        );
    }
    out
}

/// Runs the command.
pub fn run(args: &LpOptimiseArgs) -> Result<ExitCode, Failure> {
    args.settings.refuse(
        &["t0", "t1"],
        "lp-optimise",
        "its direct optimum searches T0 and T1, and the relaxation the lamination parameters",
    )?;
    let run = args.settings.run()?;
    if run.aero != Aerodynamics::QuasiSteady {
        return Err(Failure::input(format!(
            "lp-optimise takes the quasi-steady aerodynamics only (its sensitivities are those of the quasi-steady model), got {} from {}",
            serde_json::to_string(&run.aero).unwrap_or_default(),
            run.document.name("aero")
        )));
    }
    let study = args.study(&run)?;
    // The study names only built-in strategies.
    let lab = Lab::of(&run, Registry::with_builtins())?;
    let r = study.run(&lab.context())?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    crate::text::warn(&r.retrieved.margins, "the retrieved design");
    crate::text::warn(&r.retrieved_per_ply.margins, "the per-ply design");
    crate::text::warn(&r.direct.margins, "the direct optimum");
    if args.json {
        let text = serde_json::to_string_pretty(&run.record(&r))
            .map_err(|e| Failure::run(format!("cannot write the JSON report: {e}")))?;
        println!("{text}");
    } else {
        print!("{}", table(&r));
    }
    Ok(ExitCode::SUCCESS)
}
