//! `towsteer reproduce`: the paper's results (Tables 2 and 3, Figures 5-9) from one command, on
//! the embedded default case, with every number next to the paper's.

use std::fmt::Write as _;
use std::fs;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use serde::Serialize;
use towsteer_core::{Design, PlateModel, Settings};
use towsteer_optim::de::DeOptions;
use towsteer_optim::pareto::ParetoOptions;
use towsteer_optim::robust::RobustOptions;

use crate::manufacturable::{
    trade_off_svg, Manufacturable, Study, AFP_RADIUS, LOOSE_RADIUS, TRADE_OFF_RADII,
};
use crate::optimise::{
    front, front_csv, front_svg, json, optimum, robustness, FrontMember, FrontReport,
    OptimumReport, PluginArgs, RobustReport, Search,
};
use crate::svg::{degrees, figure, Panel, Series};
use crate::sweep::{sweep_files, write_atomic};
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
    /// Sampler strategy of the perturbations.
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
}

/// One of the paper's two laminates.
struct Case {
    name: &'static str,
    layup: [f64; 3],
    paper_baseline: f64,
    paper_optimum: (f64, f64, f64),
    paper_robust: (f64, f64),
    paper_table3_det: [f64; 4],
    paper_table3_rob: [f64; 4],
}

const CASES: [Case; 2] = [
    Case {
        name: "C1",
        layup: [0.0, -45.0, 45.0],
        paper_baseline: 31.0,
        paper_optimum: (-13.84, 62.83, 41.0),
        paper_robust: (-2.005, 35.53),
        // min, max, mean, J (paper Table 3)
        paper_table3_det: [31.5, 41.2, 37.98, 0.0698],
        paper_table3_rob: [36.42, 37.86, 37.34, 0.008378],
    },
    Case {
        name: "C2",
        layup: [-45.0, 45.0, 45.0],
        paper_baseline: 40.0,
        paper_optimum: (-12.0, 13.69, 43.4),
        paper_robust: (-26.03, 29.28),
        paper_table3_det: [42.5, 43.8, 43.26, 0.0062],
        paper_table3_rob: [39.84, 40.48, 40.19, 0.02488],
    },
];

/// J at most this for the robust design picked from a front (issue 6: a C1 design with J at
/// most 0.012; the paper's robust C1: 0.0084).
const ROBUST_J_CAP: f64 = 0.012;

#[derive(Debug, Serialize)]
struct Baseline {
    case: String,
    flutter_speed: Option<f64>,
    divergence_speed: Option<f64>,
    instability_speed: f64,
    natural_frequencies_hz: Vec<f64>,
    paper_flutter_speed: f64,
}

#[derive(Debug, Serialize)]
struct CaseResults {
    case: String,
    baseline: Baseline,
    paper_optimum_converged: Baseline,
    optimum: OptimumReport,
    extended_optimum: Option<OptimumReport>,
    table3_paper_deterministic: RobustReport,
    table3_paper_robust: RobustReport,
    table3_our_optimum: RobustReport,
    front: FrontReport,
    robust_pick: Option<FrontMember>,
    robust_pick_check: Option<RobustReport>,
    /// The study under a fibre-placement limit (issue 16).
    manufacturable: Manufacturable,
}

#[derive(Debug, Serialize)]
struct Results {
    settings: Settings,
    seed: u64,
    samples: usize,
    sampler: String,
    cases: Vec<CaseResults>,
    seconds: Vec<(String, f64)>,
    total_seconds: f64,
    analyses: usize,
}

fn baseline(
    model: &PlateModel,
    case: &Case,
    design: &Design,
    paper: f64,
) -> Result<Baseline, Failure> {
    let r = model.analyse(design)?;
    Ok(Baseline {
        case: case.name.to_string(),
        flutter_speed: r.flutter.map(|f| f.speed),
        divergence_speed: r.divergence_speed,
        instability_speed: r.instability_speed().unwrap_or(r.v_max),
        natural_frequencies_hz: r.natural_frequencies_hz.iter().take(4).copied().collect(),
        paper_flutter_speed: paper,
    })
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "none".into(), |v| format!("{v:.2}"))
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
        &[Panel {
            y_label: "instability speed (m/s)".into(),
            series,
            zero_line: false,
        }],
    )
}

/// Runs the command.
pub fn run(args: &ReproduceArgs) -> Result<ExitCode, Failure> {
    let start = Instant::now();
    let samples = usize::try_from(args.samples)
        .ok()
        .filter(|n| (1..=1_000_000).contains(n))
        .ok_or_else(|| {
            Failure::input(format!(
                "--samples must be a whole number in 1..=1000000, got {}",
                args.samples
            ))
        })?;
    let reg = args.plugins.registry()?;
    // Check the sampler before any work.
    reg.sampler(&args.sampler, &[])
        .map_err(|e| Failure::input(e.to_string()))?;
    fs::create_dir_all(&args.out).map_err(|e| {
        Failure::input(format!(
            "cannot create output directory {}: {e}",
            args.out.display()
        ))
    })?;
    let settings = Settings::default();
    let model = PlateModel::new(settings.clone())?;
    let robust = RobustOptions {
        samples,
        amplitude: 2.0,
        seed: args.seed,
    };
    // An independent sample set to re-check the designs picked from a front.
    let check = RobustOptions {
        seed: args.seed.wrapping_add(1000),
        ..robust
    };
    let mut seconds: Vec<(String, f64)> = Vec::new();
    let mut lap = Instant::now();
    let mut mark = |what: &str, lap: &mut Instant| {
        seconds.push((what.to_string(), lap.elapsed().as_secs_f64()));
        *lap = Instant::now();
    };
    let mut files: Vec<(String, String)> = Vec::new();
    let mut cases = Vec::new();
    let instability = reg
        .objective("instability-speed", &[])
        .map_err(|e| Failure::input(e.to_string()))?;
    for case in &CASES {
        let base = Design::new(case.layup.to_vec(), 0.0, 0.0);
        let lower = case.name.to_lowercase();
        // Figure 5: baseline V-g / V-f.
        let b = baseline(&model, case, &base, case.paper_baseline)?;
        let (csv, svg, _) = sweep_files(&settings, &base, 0.5, 121)?;
        files.push((format!("fig5_{lower}_baseline.svg"), svg));
        files.push((format!("fig5_{lower}_baseline.csv"), csv));
        mark(&format!("{} baseline", case.name), &mut lap);

        // Table 2 / Figure 6: deterministic optimum at the paper's budget.
        let de = DeOptions {
            seed: args.seed,
            ..DeOptions::default()
        };
        let o = optimum(
            &model,
            &base,
            &de,
            &Search::paper(),
            "instability-speed",
            instability.clone(),
            Vec::new(),
            None,
            &format!("{} optimum", case.name),
        )?;
        let od = Design::new(case.layup.to_vec(), o.t0, o.t1);
        let (csv, svg, _) = sweep_files(&settings, &od, 0.5, 121)?;
        files.push((format!("fig6_{lower}_optimum.svg"), svg));
        files.push((format!("fig6_{lower}_optimum.csv"), csv));
        let paper_opt = Design::new(
            case.layup.to_vec(),
            case.paper_optimum.0,
            case.paper_optimum.1,
        );
        let paper_conv = baseline(&model, case, &paper_opt, case.paper_optimum.2)?;
        mark(
            &format!("{} deterministic optimum (DE 20 x 20)", case.name),
            &mut lap,
        );
        let extended = if args.no_extended {
            None
        } else {
            let big = DeOptions {
                population: 40,
                generations: 60,
                jde: true,
                seed: args.seed,
                ..DeOptions::default()
            };
            let e = optimum(
                &model,
                &base,
                &big,
                &Search::paper(),
                "instability-speed",
                instability.clone(),
                Vec::new(),
                None,
                &format!("{} extended", case.name),
            )?;
            mark(
                &format!("{} extended optimum (jDE 40 x 60)", case.name),
                &mut lap,
            );
            Some(e)
        };

        // Table 3 / Figure 7: perturbation study.
        let paper_rob = Design::new(
            case.layup.to_vec(),
            case.paper_robust.0,
            case.paper_robust.1,
        );
        let t_det = robustness(&model, &reg, &paper_opt, &args.sampler, &robust)?;
        let t_rob = robustness(&model, &reg, &paper_rob, &args.sampler, &robust)?;
        let t_ours = robustness(&model, &reg, &od, &args.sampler, &robust)?;
        files.push((
            format!("fig7_{lower}_perturbed.svg"),
            quantile_svg(
                &format!(
                    "{}: instability speed under ±2° tow-angle perturbations (N = {samples})",
                    case.name
                ),
                &[
                    (
                        format!(
                            "paper det. {}/{}",
                            degrees(case.paper_optimum.0),
                            degrees(case.paper_optimum.1)
                        ),
                        &t_det,
                    ),
                    (
                        format!(
                            "paper rob. {}/{}",
                            degrees(case.paper_robust.0),
                            degrees(case.paper_robust.1)
                        ),
                        &t_rob,
                    ),
                    (
                        format!("our det. {}/{}", degrees(o.t0), degrees(o.t1)),
                        &t_ours,
                    ),
                ],
            ),
        ));
        mark(&format!("{} perturbation study", case.name), &mut lap);

        // Figure 8: robust Pareto front; Figure 9: the robust pick.
        let po = ParetoOptions {
            seed: args.seed,
            ..ParetoOptions::default()
        };
        let f = front(
            &model,
            &reg,
            &base,
            &po,
            &args.sampler,
            &robust,
            [0.0, 1.0],
            None,
            None,
            &format!("{} Pareto", case.name),
        )?;
        files.push((format!("fig8_{lower}_front.csv"), front_csv(&f)));
        mark(
            &format!("{} Pareto front (GDE3 15 x 15, N = {samples})", case.name),
            &mut lap,
        );
        let pick = f
            .front
            .iter()
            .filter(|m| m.j <= ROBUST_J_CAP)
            .max_by(|a, b| a.mean.total_cmp(&b.mean))
            .or_else(|| f.front.iter().min_by(|a, b| a.j.total_cmp(&b.j)))
            .cloned();
        let pick_check = match &pick {
            Some(m) => {
                let d = Design::new(case.layup.to_vec(), m.t0, m.t1);
                let (csv, svg, _) = sweep_files(&settings, &d, 0.5, 121)?;
                files.push((format!("fig9_{lower}_robust.svg"), svg));
                files.push((format!("fig9_{lower}_robust.csv"), csv));
                Some(robustness(&model, &reg, &d, &args.sampler, &check)?)
            }
            None => None,
        };
        mark(&format!("{} robust pick", case.name), &mut lap);
        let manufacturable = Study {
            model: &model,
            registry: &reg,
            instability: instability.clone(),
            sampler: &args.sampler,
            robust,
            j_cap: ROBUST_J_CAP,
        }
        .run(&base, case.name)?;
        mark(
            &format!(
                "{} under a minimum steering radius ({} radii, 2 fronts)",
                case.name,
                TRADE_OFF_RADII.len()
            ),
            &mut lap,
        );
        cases.push(CaseResults {
            case: case.name.to_string(),
            baseline: b,
            paper_optimum_converged: paper_conv,
            optimum: o,
            extended_optimum: extended,
            table3_paper_deterministic: t_det,
            table3_paper_robust: t_rob,
            table3_our_optimum: t_ours,
            front: f,
            robust_pick: pick,
            robust_pick_check: pick_check,
            manufacturable,
        });
    }
    let best = |c: &CaseResults| {
        c.extended_optimum
            .as_ref()
            .map_or(c.optimum.instability_speed, |e| {
                e.instability_speed.max(c.optimum.instability_speed)
            })
    };
    files.push((
        "fig10_radius_trade_off.svg".into(),
        trade_off_svg(&[
            ("C1", &cases[0].manufacturable, best(&cases[0])),
            ("C2", &cases[1].manufacturable, best(&cases[1])),
        ]),
    ));
    files.push((
        "fig8_fronts.svg".into(),
        front_svg(
            "Robust Pareto fronts (maximise mean instability speed, minimise J)",
            &[("C1", &cases[0].front), ("C2", &cases[1].front)],
        ),
    ));
    let analyses: usize = cases
        .iter()
        .map(|c| {
            c.optimum.analyses
                + c.extended_optimum.as_ref().map_or(0, |e| e.analyses)
                + c.front.analyses
                + 3 * (samples + 1)
                + c.robust_pick_check.as_ref().map_or(0, |r| r.samples + 1)
                + c.manufacturable.analyses()
                + 2
        })
        .sum();
    let results = Results {
        settings,
        seed: args.seed,
        samples,
        sampler: args.sampler.clone(),
        cases,
        seconds,
        total_seconds: start.elapsed().as_secs_f64(),
        analyses,
    };
    let report = report_md(&results);
    let mut strip = json(&results)?;
    strip.push('\n');
    for (name, contents) in &files {
        write_atomic(&args.out.join(name), contents)?;
    }
    write_atomic(&args.out.join("results.json"), &strip)?;
    write_atomic(&args.out.join("report.md"), &report)?;
    if args.json {
        print!("{strip}");
    } else {
        print!("{}", summary(&results));
        println!(
            "wrote {} (report.md, results.json, {} figure and data files) in {:.1} s",
            args.out.display(),
            files.len(),
            results.total_seconds
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn summary(r: &Results) -> String {
    let mut s = String::new();
    for c in &r.cases {
        let _ = writeln!(
            s,
            "{}: baseline flutter {} m/s (paper {}); DE optimum T0/T1 = {:.2}/{:.2}: {:.2} m/s (paper {}){}",
            c.case,
            opt(c.baseline.flutter_speed),
            c.baseline.paper_flutter_speed,
            c.optimum.t0,
            c.optimum.t1,
            c.optimum.instability_speed,
            c.paper_optimum_converged.paper_flutter_speed,
            c.extended_optimum.as_ref().map_or(String::new(), |e| format!(
                "; extended search {:.2}/{:.2}: {:.2} m/s",
                e.t0, e.t1, e.instability_speed
            ))
        );
        if let Some(p) = &c.robust_pick {
            let _ = writeln!(
                s,
                "{}: robust pick T0/T1 = {:.2}/{:.2}: mean {:.2} m/s, J {:.4} ({} designs on the front)",
                c.case,
                p.t0,
                p.t1,
                p.mean,
                p.j,
                c.front.front.len()
            );
        }
    }
    s
}

fn t3_row(s: &mut String, label: &str, r: &RobustReport, paper: Option<[f64; 4]>) {
    let p = |k: usize, digits: usize| {
        paper.map_or_else(|| "-".to_string(), |p| format!("{:.*}", digits, p[k]))
    };
    let _ = writeln!(
        s,
        "| {label} | {:.2}/{:.2} | {:.2} | {:.2} ({}) | {:.2} ({}) | {:.2} ({}) | {:.4} ({}) | {:.3} |",
        r.t0,
        r.t1,
        r.nominal,
        r.min,
        p(0, 2),
        r.max,
        p(1, 2),
        r.mean,
        p(2, 2),
        r.j,
        p(3, 4),
        r.std
    );
}

fn report_md(r: &Results) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# towsteer reproduce: the paper's results\n");
    let _ = writeln!(
        s,
        "Model: docs/model.md sections 1-6 at the default settings (M = {} Ritz terms, {} Gauss points, \
         v_max = {} m/s). Seed {}, {} perturbed samples per design by the `{}` sampler, \
         amplitude +-2 deg on T0 and T1. Paper values in parentheses. The paper's own numbers \
         are less converged (about M = 5-6, docs/model.md section 8) and within 1.5 % of converged ones.\n",
        r.settings.terms, r.settings.gauss_points, r.settings.v_max, r.seed, r.samples, r.sampler
    );
    let _ = writeln!(s, "## Baselines (Figure 5)\n");
    let _ = writeln!(
        s,
        "| case | flutter (m/s) | divergence (m/s) | f1..f4 (Hz) | figure |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- |");
    for c in &r.cases {
        let f: Vec<String> = c
            .baseline
            .natural_frequencies_hz
            .iter()
            .map(|f| format!("{f:.3}"))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} ({}) | {} | {} | fig5_{}_baseline.svg |",
            c.case,
            opt(c.baseline.flutter_speed),
            c.baseline.paper_flutter_speed,
            opt(c.baseline.divergence_speed),
            f.join(", "),
            c.case.to_lowercase()
        );
    }
    let _ = writeln!(s, "\n## Deterministic optima (Table 2, Figure 6)\n");
    let _ = writeln!(
        s,
        "Differential evolution rand/1/bin, F = 0.7, CR = 0.9, 20 individuals x 20 generations \
         (the paper's budget), maximising the instability speed min(flutter, divergence) over \
         T0, T1 in [-90, 90] deg. 'Extended': jDE, 40 x 60.\n"
    );
    let _ = writeln!(
        s,
        "| case | baseline (m/s) | paper optimum T0/T1 | paper speed | same design, converged model | our optimum T0/T1 | speed (m/s) | improvement | extended T0/T1 | speed (m/s) |"
    );
    let _ = writeln!(
        s,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for (c, case) in r.cases.iter().zip(&CASES) {
        let (et, ev) = c
            .extended_optimum
            .as_ref()
            .map_or(("-".into(), "-".into()), |e| {
                (
                    format!("{:.2}/{:.2}", e.t0, e.t1),
                    format!("{:.2}", e.instability_speed),
                )
            });
        let _ = writeln!(
            s,
            "| {} | {:.2} ({}) | {}/{} | {} | {:.2} | {:.2}/{:.2} | {:.2} | {:.0} % ({:.0} %) | {} | {} |",
            c.case,
            c.baseline.instability_speed,
            case.paper_baseline,
            case.paper_optimum.0,
            case.paper_optimum.1,
            case.paper_optimum.2,
            c.paper_optimum_converged.instability_speed,
            c.optimum.t0,
            c.optimum.t1,
            c.optimum.instability_speed,
            100.0 * (c.optimum.instability_speed / c.baseline.instability_speed - 1.0),
            100.0 * (case.paper_optimum.2 / case.paper_baseline - 1.0),
            et,
            ev
        );
    }
    let _ = writeln!(s, "\n## Perturbation study (Table 3, Figure 7)\n");
    let _ = writeln!(
        s,
        "Each design with {} perturbations of T0 and T1, uniform in +-2 deg (all plies alike), \
         seed {}. Instability speeds in m/s; J is Eq. 24.\n",
        r.samples, r.seed
    );
    let _ = writeln!(
        s,
        "| design | T0/T1 | nominal | min | max | mean | J | std |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- |");
    for (c, case) in r.cases.iter().zip(&CASES) {
        t3_row(
            &mut s,
            &format!("{} det. (paper's)", c.case),
            &c.table3_paper_deterministic,
            Some(case.paper_table3_det),
        );
        t3_row(
            &mut s,
            &format!("{} rob. (paper's)", c.case),
            &c.table3_paper_robust,
            Some(case.paper_table3_rob),
        );
        t3_row(
            &mut s,
            &format!("{} det. (ours)", c.case),
            &c.table3_our_optimum,
            None,
        );
    }
    let _ = writeln!(
        s,
        "\nThe paper's J = 0.02488 for its robust C2 design does not fit its own range \
         39.84..40.48 m/s: with a nominal speed anywhere in that range no sample deviates from \
         it by more than 0.64 / 39.84 = 1.6 %, so J < 0.016; only a nominal outside the range \
         of all its perturbed neighbours could give 0.025.\n"
    );
    let _ = writeln!(s, "## Robust Pareto fronts (Figures 8 and 9)\n");
    let _ = writeln!(
        s,
        "GDE3 (F = 0.5, CR = 0.9), 15 individuals x 15 generations, each design with the same {} \
         perturbations; maximise the mean instability speed (Eq. 22), minimise J (Eq. 24). The \
         front is the non-dominated set of every design evaluated. Robust pick: the highest mean \
         with J <= {ROBUST_J_CAP}, re-checked on an independent sample set (seed {}).\n",
        r.samples,
        r.seed.wrapping_add(1000)
    );
    for (c, case) in r.cases.iter().zip(&CASES) {
        let _ = writeln!(
            s,
            "### {}: {} designs on the front, hypervolume {:.4} (reference: mean 0 m/s, J = 1), {} designs evaluated\n",
            c.case,
            c.front.front.len(),
            c.front.hypervolume,
            c.front.evaluations
        );
        let _ = writeln!(s, "| T0 (deg) | T1 (deg) | mean (m/s) | J |");
        let _ = writeln!(s, "| --- | --- | --- | --- |");
        for m in &c.front.front {
            let _ = writeln!(
                s,
                "| {:.3} | {:.3} | {:.3} | {:.5} |",
                m.t0, m.t1, m.mean, m.j
            );
        }
        match (&c.robust_pick, &c.robust_pick_check) {
            (Some(p), Some(k)) => {
                let _ = writeln!(
                    s,
                    "\nRobust pick T0/T1 = {:.3}/{:.3}: mean {:.2} m/s, J {:.4} on the optimisation's \
                     samples; on the independent samples mean {:.2}, min {:.2}, max {:.2}, J {:.4}. \
                     The paper's robust {} design {}/{}: mean {} m/s, J {} (Table 3). Figure: fig9_{}_robust.svg.\n",
                    p.t0, p.t1, p.mean, p.j, k.mean, k.min, k.max, k.j, c.case,
                    case.paper_robust.0, case.paper_robust.1,
                    case.paper_table3_rob[2], case.paper_table3_rob[3],
                    c.case.to_lowercase()
                );
            }
            _ => {
                let _ = writeln!(s, "\nThe front is empty: no design could be evaluated.\n");
            }
        }
    }
    manufacturable_md(&mut s, r);
    let _ = writeln!(s, "## Cost\n");
    let _ = writeln!(s, "| step | seconds |");
    let _ = writeln!(s, "| --- | --- |");
    for (what, t) in &r.seconds {
        let _ = writeln!(s, "| {what} | {t:.2} |");
    }
    let _ = writeln!(
        s,
        "| total ({} plate analyses, {:.0} per second) | {:.2} |",
        r.analyses,
        r.analyses as f64 / r.total_seconds,
        r.total_seconds
    );
    s
}

/// The manufacturable study: the cost of a fibre-placement limit against the unconstrained
/// optimum, and the robust picks under it.
fn manufacturable_md(s: &mut String, r: &Results) {
    let _ = writeln!(s, "## Under a minimum steering radius (fibre placement)\n");
    let _ = writeln!(
        s,
        "The paper ignores how tightly a tow can be steered. A fibre of the linear path turns at \
         d theta/dx = (T1 - T0)/s, with radius R = s / (|T1 - T0| max |cos theta|) \
         (docs/model.md section 3). Below, the optima with the bound R >= R_min as a constraint \
         (feasibility-first jDE, 30 x 40; constrained GDE3 for the fronts); \"active\" means the \
         optimum's radius is within 1 % of the bound (at this budget the search can stop a few \
         per cent short of a binding bound). {AFP_RADIUS} m is a \
         typical automated-fibre-placement limit for 6.35 mm tows (the 25 in minimum turning \
         radius of Blom et al. 2009); {LOOSE_RADIUS} m a looser one. Figure: \
         fig10_radius_trade_off.svg.\n"
    );
    let _ = writeln!(
        s,
        "| case | R_min (m) | T0/T1 (deg) | R of the optimum (m) | active | instability (m/s) | cost vs unconstrained |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- |");
    for c in &r.cases {
        // The unconstrained optimum: the better of the paper-budget and extended searches.
        let best = c
            .extended_optimum
            .as_ref()
            .filter(|e| e.instability_speed > c.optimum.instability_speed)
            .unwrap_or(&c.optimum);
        let free = best.instability_speed;
        let _ = writeln!(
            s,
            "| {} | none | {:.2}/{:.2} | {} | - | {:.2} | - |",
            c.case,
            best.t0,
            best.t1,
            best.min_steering_radius
                .map_or("straight".into(), |r| format!("{r:.3}")),
            free
        );
        for o in &c.manufacturable.trade_off {
            let _ = writeln!(
                s,
                "| {} | {} | {:.2}/{:.2} | {} | {} | {:.2} | {:+.1} % |",
                c.case,
                o.min_radius.unwrap_or(f64::NAN),
                o.t0,
                o.t1,
                o.min_steering_radius
                    .map_or("straight".into(), |r| format!("{r:.3}")),
                if o.min_radius_active == Some(true) {
                    "yes"
                } else {
                    "no"
                },
                o.instability_speed,
                100.0 * (o.instability_speed / free - 1.0)
            );
        }
    }
    let _ = writeln!(
        s,
        "\nRobust picks (highest mean with J <= {ROBUST_J_CAP}) under the bound:\n"
    );
    let _ = writeln!(
        s,
        "| case | R_min (m) | designs on the front | T0/T1 (deg) | mean (m/s) | J |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- |");
    for c in &r.cases {
        for p in &c.manufacturable.robust {
            match &p.pick {
                Some(m) => {
                    let _ = writeln!(
                        s,
                        "| {} | {} | {} | {:.2}/{:.2} | {:.2} | {:.4} |",
                        c.case, p.min_radius, p.front_size, m.t0, m.t1, m.mean, m.j
                    );
                }
                None => {
                    let _ = writeln!(s, "| {} | {} | 0 | - | - | - |", c.case, p.min_radius);
                }
            }
        }
    }
    let _ = writeln!(s);
}
