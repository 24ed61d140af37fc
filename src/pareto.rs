//! `towsteer pareto`: the robust Pareto front of the tow angles (maximise the mean instability
//! speed, minimise J) by GDE3, written as CSV, JSON and a plot like the paper's Figure 8.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use towsteer_optim::pareto::ParetoOptions;
use towsteer_optim::study::{FrontReport, FrontStudy};

use crate::messages::num;
use crate::optimise::{
    check_memory, count, pair, refuse_tow_angles, CheckpointArgs, Lab, PluginArgs, SamplingArgs,
    MAX_GENERATIONS, MAX_POPULATION,
};
use crate::settings::{Run, RunArgs};
use crate::svg::{figure, Panel, Series};
use crate::text::{json, write_files};
use crate::Failure;

/// Options of `towsteer pareto`.
#[derive(Debug, Args)]
pub struct ParetoArgs {
    #[command(flatten)]
    settings: RunArgs,
    /// Population size.
    #[arg(long, default_value_t = 15, allow_hyphen_values = true)]
    pop: i64,
    /// Generations after the initial population.
    #[arg(long, default_value_t = 15, allow_hyphen_values = true)]
    gens: i64,
    #[command(flatten)]
    sampling: SamplingArgs,
    /// Reference point of the hypervolume: "MEAN,J" (mean instability speed in m/s, variation J).
    #[arg(long, default_value = "0,1", allow_hyphen_values = true)]
    reference: String,
    /// Output directory (created if needed): front.csv, front.json, pareto.svg; nothing is
    /// written when the study fails or the front is empty.
    #[arg(long)]
    out: PathBuf,
    /// Smallest admissible steering radius of any fibre (m), handled by constrained domination
    /// (docs/model.md section 3). Default: none.
    #[arg(long, allow_hyphen_values = true)]
    min_radius: Option<f64>,
    /// Smallest admissible hump margin of every member's nominal design (a damping ratio, e.g.
    /// 0.015 from MIL-A-8870C's g = 0.03), handled by constrained domination (docs/model.md
    /// section 6, "Flutter margins"); each design costs about 26 ms more. Default: none.
    #[arg(long, allow_hyphen_values = true)]
    min_hump_margin: Option<f64>,
    #[command(flatten)]
    checkpoint: CheckpointArgs,
    #[command(flatten)]
    plugins: PluginArgs,
    /// Print JSON instead of a summary.
    #[arg(long)]
    json: bool,
}

impl ParetoArgs {
    /// The study the arguments describe, on the design of `run`.
    pub fn study(&self, run: &Run) -> Result<FrontStudy, Failure> {
        let design = run.design.clone();
        let sampling = self.sampling.sampling()?;
        let (m, j) = pair("reference", &self.reference)?;
        Ok(FrontStudy {
            gde3: ParetoOptions {
                population: count("pop", self.pop, 4, MAX_POPULATION)?,
                generations: count("gens", self.gens, 0, MAX_GENERATIONS)?,
                seed: sampling.seed,
                ..ParetoOptions::default()
            },
            reference: [m, j],
            min_radius: self.min_radius,
            min_hump_margin: self.min_hump_margin,
            checkpoint: self.checkpoint.file(),
            ..FrontStudy::new(design, sampling)
        })
    }
}

/// The front as CSV.
pub fn front_csv(r: &FrontReport) -> String {
    let mut csv = String::from("t0_deg,t1_deg,mean_instability_speed_mps,variation_j\n");
    for m in &r.front {
        let _ = writeln!(csv, "{:.6},{:.6},{:.6},{:.8}", m.t0, m.t1, m.mean, m.j);
    }
    csv
}

/// A plot of fronts like the paper's Figure 8 (J against the mean instability speed).
pub fn front_svg(title: &str, fronts: &[(&str, &FrontReport)]) -> String {
    let series = fronts
        .iter()
        .map(|(label, f)| Series::scatter(*label, f.front.iter().map(|m| (m.mean, m.j)).collect()))
        .collect();
    figure(
        title,
        "mean instability speed f_eff (m/s)",
        &[Panel::new("variation J = mean |f_k - f_0| / f_0", series)],
    )
}

/// Why a front of `evaluations` designs is empty: the analysis of the laminate's straight-fibre
/// design when it is refused, else that no design gave a finite mean speed and variation.
fn empty_front(run: &Run, evaluations: usize) -> String {
    let why = match towsteer_core::PlateModel::new(run.settings.clone())
        .and_then(|m| m.analyse(&run.design))
    {
        Err(e) => format!(
            "the analysis of the laminate refuses it: {}",
            Failure::from(e)
        ),
        Ok(_) => format!(
            "no design gave a finite mean instability speed and variation J below --v-max {} m/s",
            num(run.settings.v_max)
        ),
    };
    format!("the Pareto front of {evaluations} designs is empty: {why}. Nothing was written.")
}

/// `towsteer pareto`.
pub fn run(args: &ParetoArgs) -> Result<ExitCode, Failure> {
    refuse_tow_angles(&args.settings, "pareto")?;
    let run = args.settings.run()?;
    let study = args.study(&run)?;
    check_memory(
        study.gde3.population,
        study.gde3.generations,
        study.sampling.samples,
        run.design.layup.len(),
    )?;
    let lab = Lab::of(&run, args.plugins.registry()?)?;
    let r = study.run(&lab.context())?;
    if r.front.is_empty() {
        return Err(Failure::no_answer(empty_front(&run, r.evaluations)));
    }
    let layup: Vec<String> = run.design.layup.iter().map(|a| format!("{a}")).collect();
    let title = format!("[{}]s: robust Pareto front", layup.join("/"));
    let recorded = json(&run.record(&r))?;
    write_files(
        &args.out,
        &[
            ("front.csv".into(), front_csv(&r)),
            ("front.json".into(), recorded.clone()),
            ("pareto.svg".into(), front_svg(&title, &[("front", &r)])),
        ],
    )?;
    for m in &r.front {
        crate::text::warn(
            &m.margins,
            &format!("front member T0/T1 = {:.3}/{:.3}", m.t0, m.t1),
        );
    }
    if args.json {
        println!("{recorded}");
    } else {
        println!("   T0 (deg)   T1 (deg)  mean (m/s)          J");
        for m in &r.front {
            println!("{:>11.3}{:>11.3}{:>12.3}{:>11.5}", m.t0, m.t1, m.mean, m.j);
        }
        let [m, j] = r.reference;
        println!(
            "{} designs on the front; hypervolume {:.5} w.r.t. (mean {} m/s, J {}); {} designs, {} analyses",
            r.front.len(),
            r.hypervolume,
            num(m),
            num(j),
            r.evaluations,
            r.analyses
        );
        if r.aero_model.is_some() {
            println!("aerodynamics: unsteady (Theodorsen, finite state)");
        }
        if let Some(bound) = r.min_radius {
            println!(
                "constraint: min radius >= {} m ({} members on the bound)",
                num(bound),
                r.min_radius_active_members
            );
        }
        if let Some(bound) = r.min_hump_margin {
            println!("constraint: hump margin >= {} (every member)", num(bound));
        }
        println!(
            "wrote front.csv, front.json, pareto.svg in {}",
            args.out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
