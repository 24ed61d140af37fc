//! `towsteer reproduce`: the paper's results (Tables 2 and 3, Figures 5-9) from one command, on
//! the embedded default case, with every number next to the paper's. The study is
//! [`towsteer_optim::study::Reproduction`]; this shell writes its report, the V-g sweeps of the
//! designs it found and the figures.

mod report;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use towsteer_core::{Aerodynamics, Design, Settings};
use towsteer_optim::study::{
    CaseResults, Manufacturable, Reproduction, ReproductionReport, RobustReport, TRADE_OFF_RADII,
};

use crate::optimise::{Lab, PluginArgs, MAX_SAMPLES};
use crate::pareto::{front_csv, front_svg};
use crate::settings::RunArgs;
use crate::svg::{degrees, figure, Panel, Series};
use crate::sweep::sweep_files;
use crate::text::{json, write_files};
use crate::Failure;

/// Options of `towsteer reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output directory (created if needed): report.md, results.json and the figures.
    #[arg(long, default_value = "reproduce")]
    out: PathBuf,
    /// Seed of every stochastic step.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Perturbed samples per design (the paper's robust budget: 100).
    #[arg(long, default_value_t = 100, allow_hyphen_values = true)]
    samples: i64,
    /// Sampler strategy of the perturbations, with its parameters as NAME:KEY=VALUE.
    #[arg(long, default_value = "lhs")]
    sampler: String,
    /// Skip the larger-budget search for optima beyond the paper's.
    #[arg(long)]
    no_extended: bool,
    #[command(flatten)]
    plugins: PluginArgs,
    /// Print the JSON behind the report instead of the summary.
    #[arg(long)]
    json: bool,
    /// The plate model's settings (the paper's by default); the laminates, tow angles and
    /// aerodynamics are the study's.
    #[command(flatten)]
    settings: RunArgs,
}

impl ReproduceArgs {
    /// The study the arguments describe.
    pub fn study(&self) -> Result<Reproduction, Failure> {
        Ok(Reproduction {
            seed: self.seed,
            samples: crate::optimise::count("samples", self.samples, 1, MAX_SAMPLES)?,
            sampler: self.sampler.clone(),
            extended: !self.no_extended,
            ..Reproduction::default()
        })
    }
}

/// Runs the command.
pub fn run(args: &ReproduceArgs) -> Result<ExitCode, Failure> {
    args.settings.refuse(
        &["layup", "t0", "t1", "aero"],
        "reproduce",
        "it runs the paper's laminates C1 and C2 and their tow angles, quasi-steady (its unsteady column beside)",
    )?;
    let run = args.settings.run()?;
    let study = args.study()?;
    // The fronts: 15 designs a generation, each with its samples.
    crate::optimise::check_memory(15, 15, study.samples, 3)?;
    let settings = run.settings.clone();
    let lab = Lab::new(
        settings.clone(),
        args.plugins.registry()?,
        Aerodynamics::QuasiSteady,
    )?;
    // Check the sampler before any work.
    lab.context().sampler(&study.sampler)?;
    let results = study.run(&lab.context())?;
    let mut files = figures(&settings, &results)?;
    let report = report::report_md(&study, &results);
    let mut strip = json(&run.record(&results))?;
    strip.push('\n');
    let figures = files.len();
    files.push(("results.json".into(), strip.clone()));
    files.push(("report.md".into(), report));
    write_files(&args.out, &files)?;
    if args.json {
        print!("{strip}");
    } else {
        print!("{}", report::summary(&results));
        println!(
            "wrote {} (report.md, results.json, {figures} figure and data files) in {:.1} s",
            args.out.display(),
            results.total_seconds
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The figures and their data, by file name: the V-g sweeps of each case's baseline, optimum
/// and robust pick (Figures 5, 6 and 9), the perturbed speeds (7), the fronts (8) and the
/// radius trade-off (10).
fn figures(settings: &Settings, r: &ReproductionReport) -> Result<Vec<(String, String)>, Failure> {
    let mut files = Vec::new();
    for c in &r.cases {
        let lower = c.case.to_lowercase();
        let layup = &c.optimum.layup;
        let mut sweep = |fig: &str, what: &str, t0: f64, t1: f64| -> Result<(), Failure> {
            let d = Design::new(layup.clone(), t0, t1);
            let s = sweep_files(settings, &d, 0.5, 121, Aerodynamics::QuasiSteady)?;
            files.push((format!("{fig}_{lower}_{what}.svg"), s.svg));
            files.push((format!("{fig}_{lower}_{what}.csv"), s.csv));
            Ok(())
        };
        sweep("fig5", "baseline", 0.0, 0.0)?;
        sweep("fig6", "optimum", c.optimum.t0, c.optimum.t1)?;
        if let Some(m) = &c.robust_pick {
            sweep("fig9", "robust", m.t0, m.t1)?;
        }
        files.push((format!("fig7_{lower}_perturbed.svg"), perturbed_svg(c, r)));
        files.push((format!("fig8_{lower}_front.csv"), front_csv(&c.front)));
    }
    let best = |c: &CaseResults| {
        c.extended_optimum
            .as_ref()
            .map_or(c.optimum.instability_speed, |e| {
                e.instability_speed.max(c.optimum.instability_speed)
            })
    };
    let cases: Vec<(&str, &Manufacturable, f64)> = r
        .cases
        .iter()
        .map(|c| (c.case.as_str(), &c.manufacturable, best(c)))
        .collect();
    files.push(("fig10_radius_trade_off.svg".into(), trade_off_svg(&cases)));
    let fronts: Vec<(&str, _)> = r
        .cases
        .iter()
        .map(|c| (c.case.as_str(), &c.front))
        .collect();
    files.push((
        "fig8_fronts.svg".into(),
        front_svg(
            "Robust Pareto fronts (maximise mean instability speed, minimise J)",
            &fronts,
        ),
    ));
    Ok(files)
}

/// Figure 7 of a case: the instability speeds of the paper's two designs and ours under the
/// perturbations.
fn perturbed_svg(c: &CaseResults, r: &ReproductionReport) -> String {
    let label =
        |what: &str, t: &RobustReport| format!("{what} {}/{}", degrees(t.t0), degrees(t.t1));
    quantile_svg(
        &format!(
            "{}: instability speed under ±2° tow-angle perturbations (N = {})",
            c.case, r.samples
        ),
        &[
            (
                label("paper det.", &c.table3_paper_deterministic),
                &c.table3_paper_deterministic,
            ),
            (
                label("paper rob.", &c.table3_paper_robust),
                &c.table3_paper_robust,
            ),
            (
                label("our det.", &c.table3_our_optimum),
                &c.table3_our_optimum,
            ),
        ],
    )
}

/// Sorted sample speeds of each design as quantile curves (the distribution of Figure 7).
fn quantile_svg(title: &str, curves: &[(String, &RobustReport)]) -> String {
    let series = curves
        .iter()
        .map(|(label, r)| {
            let mut v = r.sample_speeds.clone();
            v.sort_by(f64::total_cmp);
            let n = v.len() as f64;
            Series::line(
                label.clone(),
                v.iter()
                    .enumerate()
                    .map(|(i, &s)| Some(((i as f64 + 0.5) / n, s)))
                    .collect(),
            )
        })
        .collect();
    figure(
        title,
        "cumulative fraction of perturbed samples",
        &[Panel::new("instability speed (m/s)", series)],
    )
}

/// The trade-off figure: the constrained optimum's instability speed against the bound, one
/// curve per laminate, with the unconstrained optimum as a level line.
fn trade_off_svg(cases: &[(&str, &Manufacturable, f64)]) -> String {
    let mut series = Vec::new();
    for (name, m, unconstrained) in cases {
        series.push(Series::line(
            format!("{name} optimum under the bound"),
            m.trade_off
                .iter()
                .map(|o| o.min_radius.map(|r| (r, o.instability_speed)))
                .collect(),
        ));
        let (lo, hi) = (
            TRADE_OFF_RADII[0],
            TRADE_OFF_RADII[TRADE_OFF_RADII.len() - 1],
        );
        series.push(Series::line(
            format!("{name} unconstrained"),
            vec![Some((lo, *unconstrained)), Some((hi, *unconstrained))],
        ));
    }
    figure(
        "Instability speed of the optimum against the minimum steering radius",
        "minimum steering radius (m)",
        &[Panel::new("instability speed (m/s)", series)],
    )
}
