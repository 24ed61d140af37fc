//! `towsteer optimise`, `towsteer robust` and `towsteer pareto`: deterministic and robust
//! optimisation of the tow angles (paper sections 4-5).

use std::fmt::Write as _;
use std::fs;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use towsteer_core::laminate::min_steering_radius_of;
use towsteer_core::{Design, PlateModel};
use towsteer_optim::de::{self, BoundHandling, Checkpointing, DeOptions, DeStrategy};
use towsteer_optim::evaluate::stability_sample;
use towsteer_optim::pareto::{self, hypervolume_2d, FrontPoint, ParetoOptions};
use towsteer_optim::problem::MinRadius;
use towsteer_optim::robust::{self, RobustOptions, RobustSummary};
use towsteer_optim::{DesignProblem, DesignSpace, OptimError, RayonEvaluator, Variable};
use towsteer_plugin_api::{Objective, Registry, Sampler, StabilitySample};

use crate::svg::{figure, Panel, Series};
use crate::sweep::write_atomic;
use crate::{DesignArgs, Failure};

impl From<OptimError> for Failure {
    fn from(e: OptimError) -> Self {
        match e {
            OptimError::Option { .. } | OptimError::Checkpoint { .. } => Self::input(e.to_string()),
            OptimError::Model(m) => m.into(),
            OptimError::Strategy(s) => Self::run(s.to_string()),
            OptimError::Write { .. } => Self::run(e.to_string()),
        }
    }
}

/// Where strategies come from.
#[derive(Debug, Clone, Args)]
pub struct PluginArgs {
    /// Directory of strategy plugins to load (the files named libtowsteer_plugin_*.so or
    /// towsteer_plugin_*.so in it); may be repeated. The directories of TOWSTEER_PLUGIN_PATH
    /// (':'-separated) are loaded too.
    #[arg(long = "plugin-dir")]
    pub plugin_dirs: Vec<PathBuf>,
    /// Plugin library to load, whatever its name; may be repeated.
    #[arg(long = "plugin")]
    pub plugin_files: Vec<PathBuf>,
    /// Load plugin libraries into this process instead of one child process per library:
    /// faster calls, but a plugin that crashes or hangs takes towsteer with it.
    #[arg(long)]
    pub in_process_plugins: bool,
}

impl PluginArgs {
    /// The built-in strategies plus those of the plugin directories and files.
    pub fn registry(&self) -> Result<Registry, Failure> {
        crate::plugins::registry(
            &self.plugin_dirs,
            &self.plugin_files,
            self.in_process_plugins,
        )
    }
}

/// The mutation scheme of differential evolution.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum StrategyArg {
    /// v = x_r1 + F (x_r2 - x_r3).
    Rand1bin,
    /// v = x_best + F (x_r1 - x_r2).
    Best1bin,
}

/// Options of `towsteer optimise`.
#[derive(Debug, Args)]
pub struct OptimiseArgs {
    #[command(flatten)]
    design: DesignArgs,
    /// Population size.
    #[arg(long, default_value_t = 20, allow_hyphen_values = true)]
    pop: i64,
    /// Generations after the initial population.
    #[arg(long, default_value_t = 20, allow_hyphen_values = true)]
    gens: i64,
    /// Seed of the run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Mutation scheme.
    #[arg(long, value_enum, default_value = "rand1bin")]
    strategy: StrategyArg,
    /// Differential weight F.
    #[arg(long = "de-f", default_value_t = 0.7, allow_hyphen_values = true)]
    de_f: f64,
    /// Crossover probability CR.
    #[arg(long = "de-cr", default_value_t = 0.9, allow_hyphen_values = true)]
    de_cr: f64,
    /// Self-adaptive F and CR (jDE).
    #[arg(long)]
    jde: bool,
    /// Optimise T0 and T1 of every ply separately (2 x plies variables) instead of one shared pair.
    #[arg(long)]
    per_ply: bool,
    /// Bounds of every tow angle, "LO,HI" in degrees.
    #[arg(long, default_value = "-90,90", allow_hyphen_values = true)]
    bounds: String,
    /// Smallest admissible steering radius of any fibre (m), a constraint handled
    /// feasibility-first (docs/model.md section 3). Default: none.
    #[arg(long, allow_hyphen_values = true)]
    min_radius: Option<f64>,
    /// Objective strategy (maximised or minimised as it declares), e.g. instability-speed, or
    /// mean-effective with --samples for a robust single-objective optimum.
    #[arg(long, default_value = "instability-speed")]
    objective: String,
    /// Perturbed samples per design for robust objectives (0: deterministic).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    samples: i64,
    /// Sampler strategy of the perturbations.
    #[arg(long, default_value = "lhs")]
    sampler: String,
    /// Perturbation amplitude (degrees) on T0 and T1.
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    amplitude: f64,
    /// Checkpoint file, written atomically after every generation.
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Continue from --checkpoint if it exists.
    #[arg(long, requires = "checkpoint")]
    resume: bool,
    #[command(flatten)]
    plugins: PluginArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Options of `towsteer robust`.
#[derive(Debug, Args)]
pub struct RobustArgs {
    #[command(flatten)]
    design: DesignArgs,
    #[command(flatten)]
    sampling: SamplingArgs,
    /// Smallest admissible steering radius (m): the report says whether the nominal design and
    /// how many samples meet it.
    #[arg(long, allow_hyphen_values = true)]
    min_radius: Option<f64>,
    #[command(flatten)]
    plugins: PluginArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// How the neighbourhood of a design is sampled.
#[derive(Debug, Clone, Args)]
pub struct SamplingArgs {
    /// Perturbed samples N per design.
    #[arg(long, default_value_t = 100, allow_hyphen_values = true)]
    samples: i64,
    /// Sampler strategy (built in: monte-carlo, lhs, sobol).
    #[arg(long, default_value = "lhs")]
    sampler: String,
    /// Perturbation amplitude a (degrees): T0 and T1 each uniform in [-a, a].
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    amplitude: f64,
    /// Seed of the sampler.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// Options of `towsteer pareto`.
#[derive(Debug, Args)]
pub struct ParetoArgs {
    #[command(flatten)]
    design: DesignArgs,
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
    /// Output directory (created if needed): front.csv, front.json, pareto.svg.
    #[arg(long)]
    out: PathBuf,
    /// Smallest admissible steering radius of any fibre (m), handled by constrained domination
    /// (docs/model.md section 3). Default: none.
    #[arg(long, allow_hyphen_values = true)]
    min_radius: Option<f64>,
    /// Checkpoint file, written atomically after every generation.
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Continue from --checkpoint if it exists.
    #[arg(long, requires = "checkpoint")]
    resume: bool,
    #[command(flatten)]
    plugins: PluginArgs,
    /// Print JSON instead of a summary.
    #[arg(long)]
    json: bool,
}

fn count(field: &str, value: i64, min: i64, max: i64) -> Result<usize, Failure> {
    if value < min || value > max {
        return Err(Failure::input(format!(
            "--{field} must be a whole number in {min}..={max}, got {value}"
        )));
    }
    Ok(value as usize)
}

fn pair(field: &str, text: &str) -> Result<(f64, f64), Failure> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let bad = || Failure::input(format!("--{field} must be two numbers 'A,B', got '{text}'"));
    if parts.len() != 2 {
        return Err(bad());
    }
    let a: f64 = parts[0].parse().map_err(|_| bad())?;
    let b: f64 = parts[1].parse().map_err(|_| bad())?;
    if !(a.is_finite() && b.is_finite()) {
        return Err(bad());
    }
    Ok((a, b))
}

/// A progress bar on stderr when it is a terminal (hidden otherwise).
pub fn progress(total: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(total as u64);
    if let Ok(style) = ProgressStyle::with_template(
        "{msg} [{bar:30}] {pos}/{len} generations, {elapsed_precise} elapsed, eta {eta}",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

impl SamplingArgs {
    fn options(&self) -> Result<RobustOptions, Failure> {
        let o = RobustOptions {
            samples: count("samples", self.samples, 1, 1_000_000)?,
            amplitude: self.amplitude,
            seed: self.seed,
        };
        o.validate()?;
        Ok(o)
    }
}

/// The sampler, and the N perturbations it gives.
fn perturbations(
    reg: &Registry,
    name: &str,
    options: &RobustOptions,
) -> Result<Vec<[f64; 2]>, Failure> {
    let sampler: Arc<dyn Sampler> = reg
        .sampler(name, &[])
        .map_err(|e| Failure::input(e.to_string()))?;
    Ok(robust::perturbations(sampler.as_ref(), options)?)
}

fn objective(reg: &Registry, name: &str) -> Result<Arc<dyn Objective>, Failure> {
    reg.objective(name, &[])
        .map_err(|e| Failure::input(e.to_string()))
}

/// The deterministic optimum of `optimise`.
#[derive(Debug, Clone, Serialize)]
pub struct OptimumReport {
    /// Half stack (degrees).
    pub layup: Vec<f64>,
    /// Root tow angle (degrees; the first ply's with --per-ply).
    pub t0: f64,
    /// Tip tow angle (degrees).
    pub t1: f64,
    /// Per-ply tow angles with --per-ply.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ply_tow: Option<Vec<[f64; 2]>>,
    /// Objective strategy and its value at the optimum.
    pub objective: String,
    /// The objective value.
    pub objective_value: f64,
    /// Nominal instability speed (m/s; v_max when none below it).
    pub instability_speed: f64,
    /// Flutter speed (m/s) or null.
    pub flutter_speed: Option<f64>,
    /// Divergence speed (m/s) or null.
    pub divergence_speed: Option<f64>,
    /// Smallest radius of curvature of any fibre of the optimum (m), null when straight.
    pub min_steering_radius: Option<f64>,
    /// The steering-radius constraint (m), null when none was given.
    pub min_radius: Option<f64>,
    /// Whether the optimum lies on the constraint (its radius within 1 % of the bound); null
    /// without a constraint.
    pub min_radius_active: Option<bool>,
    /// Designs evaluated (each robust one counts once, its samples not included).
    pub evaluations: usize,
    /// Plate analyses run (designs x (1 + samples)).
    pub analyses: usize,
    /// Population, generations, seed.
    pub population: usize,
    /// Generations.
    pub generations: usize,
    /// Seed.
    pub seed: u64,
    /// Best objective value per generation.
    pub history: Vec<f64>,
}

/// What is searched: the variables (one T0/T1 pair, or one per ply), their bounds (degrees)
/// and the steering-radius constraint.
#[derive(Debug, Clone, Copy)]
pub struct Search {
    /// A T0/T1 pair per ply instead of one shared pair.
    pub per_ply: bool,
    /// Bounds of every tow angle (degrees).
    pub bounds: (f64, f64),
    /// The constraint on the steering radius, if any.
    pub min_radius: Option<MinRadius>,
}

impl Search {
    /// One shared T0/T1 pair in [-90, 90] degrees, unconstrained: the paper's problem.
    pub fn paper() -> Self {
        Self {
            per_ply: false,
            bounds: (-90.0, 90.0),
            min_radius: None,
        }
    }
}

/// A relative margin within which a design "lies on" the steering-radius bound.
const ACTIVE: f64 = 0.01;

/// The constraint of `--min-radius`, checked (positive, finite metres), over the plate's span.
pub fn min_radius(value: Option<f64>, model: &PlateModel) -> Result<Option<MinRadius>, Failure> {
    value
        .map(|r| MinRadius::new(r, model.settings().span).map_err(Failure::from))
        .transpose()
}

/// The error when no design in the search space meets the steering-radius bound.
fn infeasible(c: &MinRadius, best: &Design) -> Failure {
    Failure::run(format!(
        "no design within the bounds meets --min-radius {} m: the closest found has a steering radius of {} m (the constraint is infeasible here; widen the bounds or lower the radius)",
        c.radius,
        min_steering_radius_of(best, c.span).map_or("infinite".into(), |r| format!("{r:.4}"))
    ))
}

/// Runs differential evolution on the tow angles of `base`.
#[allow(clippy::too_many_arguments)]
pub fn optimum(
    model: &PlateModel,
    base: &Design,
    options: &DeOptions,
    search: &Search,
    objective_name: &str,
    objective: Arc<dyn Objective>,
    perturbations: Vec<[f64; 2]>,
    checkpoint: Option<Checkpointing<'_>>,
    label: &str,
) -> Result<OptimumReport, Failure> {
    let (lo, hi) = search.bounds;
    let space = if search.per_ply {
        let vars = (0..base.layup.len())
            .flat_map(|k| [(Variable::PlyT0(k), lo, hi), (Variable::PlyT1(k), lo, hi)])
            .collect();
        DesignSpace::new(base.clone(), vars)?
    } else {
        DesignSpace::new(
            base.clone(),
            vec![(Variable::T0, lo, hi), (Variable::T1, lo, hi)],
        )?
    };
    let evaluator = RayonEvaluator::new(model.clone());
    let n_samples = perturbations.len();
    let problem = DesignProblem::new(space, &evaluator, vec![objective], perturbations)?
        .with_min_radius(search.min_radius);
    let bar = progress(options.generations, label);
    let r = de::run(&problem, options, checkpoint, &mut |done, _, _| {
        bar.set_position(done as u64);
        true
    })?;
    bar.finish_and_clear();
    let design = problem.space().design(&r.x);
    if let (Some(c), true) = (search.min_radius, r.violation > 0.0) {
        return Err(infeasible(&c, &design));
    }
    let a = model.analyse(&design)?;
    Ok(OptimumReport {
        layup: design.layup.clone(),
        t0: design.tow(0).0,
        t1: design.tow(0).1,
        ply_tow: design.ply_tow.clone(),
        objective: objective_name.to_string(),
        objective_value: r.value,
        instability_speed: a.instability_speed().unwrap_or(a.v_max),
        flutter_speed: a.flutter.map(|f| f.speed),
        divergence_speed: a.divergence_speed,
        min_steering_radius: min_steering_radius_of(&design, model.settings().span),
        min_radius: search.min_radius.map(|c| c.radius),
        min_radius_active: search.min_radius.map(|c| c.active(&design, ACTIVE)),
        evaluations: r.evaluations,
        analyses: r.evaluations * (1 + n_samples),
        population: options.population,
        generations: r.generations,
        seed: options.seed,
        history: r.history,
    })
}

/// The steering radius as the tables print it.
pub fn radius(r: Option<f64>) -> String {
    r.map_or_else(
        || "straight fibres".to_string(),
        |r| format!("min radius {r:.3} m"),
    )
}

fn show(v: Option<f64>, v_max: f64) -> String {
    v.map_or_else(
        || format!("none below {v_max} m/s"),
        |v| format!("{v:.3} m/s"),
    )
}

/// `towsteer optimise`.
pub fn run_optimise(args: &OptimiseArgs) -> Result<ExitCode, Failure> {
    let (settings, design) = args.design.resolve()?;
    let options = DeOptions {
        population: count("pop", args.pop, 4, 100_000)?,
        generations: count("gens", args.gens, 0, 1_000_000)?,
        f: args.de_f,
        cr: args.de_cr,
        strategy: match args.strategy {
            StrategyArg::Rand1bin => DeStrategy::Rand1Bin,
            StrategyArg::Best1bin => DeStrategy::Best1Bin,
        },
        bounds: BoundHandling::Reflect,
        jde: args.jde,
        seed: args.seed,
    };
    options.validate()?;
    let bounds = pair("bounds", &args.bounds)?;
    if bounds.0 >= bounds.1 || bounds.0 < -360.0 || bounds.1 > 360.0 {
        return Err(Failure::input(format!(
            "--bounds must be LO,HI with -360 <= LO < HI <= 360 degrees, got '{}'",
            args.bounds
        )));
    }
    let reg = args.plugins.registry()?;
    let samples = count("samples", args.samples, 0, 1_000_000)?;
    let perturbations = if samples > 0 {
        let o = RobustOptions {
            samples,
            amplitude: args.amplitude,
            seed: args.seed,
        };
        perturbations(&reg, &args.sampler, &o)?
    } else {
        Vec::new()
    };
    let obj = objective(&reg, &args.objective)?;
    if obj.values().len() != 1 {
        return Err(Failure::input(format!(
            "--objective {} has {} values; optimise takes a single-valued objective (use `towsteer pareto` for several)",
            args.objective,
            obj.values().len()
        )));
    }
    let model = PlateModel::new(settings.clone())?;
    let search = Search {
        per_ply: args.per_ply,
        bounds,
        min_radius: min_radius(args.min_radius, &model)?,
    };
    let fingerprint = format!(
        "optimise {:?} {:?} per_ply={} bounds={:?} objective={} samples={} sampler={} amplitude={}{}",
        design.layup,
        settings,
        args.per_ply,
        bounds,
        args.objective,
        samples,
        args.sampler,
        args.amplitude,
        args.min_radius.map_or(String::new(), |r| format!(" min_radius={r}"))
    );
    let ck = args.checkpoint.as_deref().map(|path| Checkpointing {
        path,
        resume: args.resume,
        fingerprint: &fingerprint,
    });
    let report = optimum(
        &model,
        &design,
        &options,
        &search,
        &args.objective,
        obj,
        perturbations,
        ck,
        "optimise",
    )?;
    if args.json {
        println!("{}", json(&report)?);
    } else {
        print_optimum(&report, settings.v_max);
    }
    Ok(ExitCode::SUCCESS)
}

fn print_optimum(r: &OptimumReport, v_max: f64) {
    let layup: Vec<String> = r.layup.iter().map(|a| format!("{a}")).collect();
    println!("design          [{}]s", layup.join("/"));
    match &r.ply_tow {
        Some(p) => {
            for (k, t) in p.iter().enumerate() {
                println!("ply {} T0/T1     {:.3} / {:.3} deg", k + 1, t[0], t[1]);
            }
        }
        None => println!("T0 / T1         {:.3} / {:.3} deg", r.t0, r.t1),
    }
    println!("objective       {} = {:.4}", r.objective, r.objective_value);
    println!("instability     {:.3} m/s", r.instability_speed);
    println!("flutter         {}", show(r.flutter_speed, v_max));
    println!("divergence      {}", show(r.divergence_speed, v_max));
    println!("steering        {}", radius(r.min_steering_radius));
    if let (Some(bound), Some(active)) = (r.min_radius, r.min_radius_active) {
        println!(
            "constraint      min radius >= {bound} m: {}",
            if active {
                "active at the optimum"
            } else {
                "inactive"
            }
        );
    }
    println!(
        "evaluations     {} designs ({} x {} generations + initial), {} analyses, seed {}",
        r.evaluations, r.population, r.generations, r.analyses, r.seed
    );
}

/// The robustness of one design.
#[derive(Debug, Clone, Serialize)]
pub struct RobustReport {
    /// Root tow angle (degrees).
    pub t0: f64,
    /// Tip tow angle (degrees).
    pub t1: f64,
    /// Nominal instability speed (m/s).
    pub nominal: f64,
    /// Smallest radius of curvature of any fibre of the nominal design (m), null when straight.
    pub min_steering_radius: Option<f64>,
    /// With `--min-radius`: the bound (m), whether the nominal design meets it and how many of
    /// the perturbed samples do.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_radius: Option<RadiusCheck>,
    /// Mean instability speed over the samples, f_eff of Eq. 22 (m/s).
    pub mean: f64,
    /// Smallest (m/s).
    pub min: f64,
    /// Largest (m/s).
    pub max: f64,
    /// Standard deviation (m/s, N - 1 divisor).
    pub std: f64,
    /// Variation J of Eq. 24.
    pub j: f64,
    /// Samples N.
    pub samples: usize,
    /// Sampler strategy.
    pub sampler: String,
    /// Amplitude (degrees).
    pub amplitude: f64,
    /// Seed.
    pub seed: u64,
    /// Samples with no instability below v_max (speed censored at v_max).
    pub censored: usize,
    /// The instability speed of each sample, in sample order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub sample_speeds: Vec<f64>,
}

/// Whether a design and its perturbed samples meet a steering-radius bound.
#[derive(Debug, Clone, Serialize)]
pub struct RadiusCheck {
    /// The bound (m).
    pub radius: f64,
    /// Whether the nominal design meets it.
    pub nominal_meets: bool,
    /// How many perturbed samples meet it.
    pub samples_meeting: usize,
}

/// The robustness of `design`: N perturbed analyses, mean (objective `mean-effective`) and J
/// (objective `variation`) through the strategy seam, min/max/std directly.
pub fn robustness(
    model: &PlateModel,
    reg: &Registry,
    design: &Design,
    sampler: &str,
    options: &RobustOptions,
) -> Result<RobustReport, Failure> {
    let perturbations = perturbations(reg, sampler, options)?;
    let designs: Vec<Design> = perturbations
        .iter()
        .map(|p| towsteer_optim::space::perturb(design, p[0], p[1]))
        .collect();
    let evaluator = RayonEvaluator::new(model.clone());
    let nominal = stability_sample(model, design)?;
    let samples: Vec<StabilitySample> =
        towsteer_optim::BatchEvaluator::evaluate(&evaluator, &designs)
            .into_iter()
            .collect::<Result<_, _>>()?;
    let value = |name: &str| -> Result<f64, Failure> {
        let o = objective(reg, name)?;
        let mut v = vec![f64::NAN; o.values().len()];
        o.evaluate(&nominal, &samples, &mut v)
            .map_err(|e| Failure::run(e.to_string()))?;
        Ok(v[0])
    };
    let s = RobustSummary::new(&nominal, &samples);
    Ok(RobustReport {
        t0: design.t0,
        t1: design.t1,
        nominal: s.nominal,
        min_steering_radius: min_steering_radius_of(design, model.settings().span),
        min_radius: None,
        mean: value("mean-effective")?,
        min: s.min,
        max: s.max,
        std: s.std,
        j: value("variation")?,
        samples: s.samples,
        sampler: sampler.to_string(),
        amplitude: options.amplitude,
        seed: options.seed,
        censored: s.censored,
        sample_speeds: samples.iter().map(|s| s.instability_speed).collect(),
    })
}

/// `towsteer robust`.
pub fn run_robust(args: &RobustArgs) -> Result<ExitCode, Failure> {
    let (settings, design) = args.design.resolve()?;
    let options = args.sampling.options()?;
    let reg = args.plugins.registry()?;
    let model = PlateModel::new(settings)?;
    let mut r = robustness(&model, &reg, &design, &args.sampling.sampler, &options)?;
    if let Some(c) = min_radius(args.min_radius, &model)? {
        let samples = perturbations(&reg, &args.sampling.sampler, &options)?;
        r.min_radius = Some(RadiusCheck {
            radius: c.radius,
            nominal_meets: c.violation(&design) == 0.0,
            samples_meeting: samples
                .iter()
                .filter(|p| {
                    c.violation(&towsteer_optim::space::perturb(&design, p[0], p[1])) == 0.0
                })
                .count(),
        });
    }
    if args.json {
        println!("{}", json(&r)?);
    } else {
        println!("T0 / T1     {:.3} / {:.3} deg", r.t0, r.t1);
        println!("nominal     {:.3} m/s", r.nominal);
        println!("mean        {:.3} m/s  (f_eff, Eq. 22)", r.mean);
        println!("min / max   {:.3} / {:.3} m/s", r.min, r.max);
        println!("std         {:.4} m/s", r.std);
        println!("J           {:.5}  (Eq. 24)", r.j);
        println!("steering    {}", radius(r.min_steering_radius));
        if let Some(c) = &r.min_radius {
            println!(
                "constraint  min radius >= {} m: nominal {}, {} of {} samples meet it",
                c.radius,
                if c.nominal_meets {
                    "meets it"
                } else {
                    "does not meet it"
                },
                c.samples_meeting,
                r.samples
            );
        }
        println!(
            "samples     {} by {}, amplitude +-{} deg, seed {}{}",
            r.samples,
            r.sampler,
            r.amplitude,
            r.seed,
            if r.censored > 0 {
                format!(", {} censored at v_max", r.censored)
            } else {
                String::new()
            }
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// A Pareto front of (mean instability speed, J).
#[derive(Debug, Clone, Serialize)]
pub struct FrontReport {
    /// Half stack (degrees).
    pub layup: Vec<f64>,
    /// The front, sorted by mean speed.
    pub front: Vec<FrontMember>,
    /// Hypervolume of the front with respect to `reference`.
    pub hypervolume: f64,
    /// Reference point (mean m/s, J).
    pub reference: [f64; 2],
    /// Designs evaluated.
    pub evaluations: usize,
    /// Plate analyses run.
    pub analyses: usize,
    /// Population.
    pub population: usize,
    /// Generations.
    pub generations: usize,
    /// Samples per design.
    pub samples: usize,
    /// Sampler.
    pub sampler: String,
    /// Seed.
    pub seed: u64,
    /// The steering-radius constraint (m), null when none was given.
    pub min_radius: Option<f64>,
    /// Front members on the constraint (radius within 1 % of the bound).
    pub min_radius_active_members: usize,
}

/// One member of a front.
#[derive(Debug, Clone, Serialize)]
pub struct FrontMember {
    /// Root tow angle (degrees).
    pub t0: f64,
    /// Tip tow angle (degrees).
    pub t1: f64,
    /// Mean instability speed (m/s).
    pub mean: f64,
    /// Variation J.
    pub j: f64,
    /// Smallest radius of curvature of any fibre (m), null when straight.
    pub min_steering_radius: Option<f64>,
}

/// The robust Pareto front of `base` (maximise mean-effective, minimise variation).
#[allow(clippy::too_many_arguments)]
pub fn front(
    model: &PlateModel,
    reg: &Registry,
    base: &Design,
    options: &ParetoOptions,
    sampler: &str,
    robust: &RobustOptions,
    reference: [f64; 2],
    constraint: Option<MinRadius>,
    checkpoint: Option<Checkpointing<'_>>,
    label: &str,
) -> Result<FrontReport, Failure> {
    let perturbations = perturbations(reg, sampler, robust)?;
    let evaluator = RayonEvaluator::new(model.clone());
    let problem = DesignProblem::new(
        DesignSpace::tow_angles(base.clone()),
        &evaluator,
        vec![
            objective(reg, "mean-effective")?,
            objective(reg, "variation")?,
        ],
        perturbations,
    )?
    .with_min_radius(constraint);
    let bar = progress(options.generations, label);
    let r = pareto::run(&problem, options, checkpoint, &mut |done, _, _| {
        bar.set_position(done as u64);
        true
    })?;
    bar.finish_and_clear();
    let member = |p: &FrontPoint| FrontMember {
        t0: p.x[0],
        t1: p.x[1],
        mean: p.values[0],
        j: p.values[1],
        min_steering_radius: min_steering_radius_of(
            &problem.space().design(&p.x),
            model.settings().span,
        ),
    };
    let front: Vec<FrontMember> = r.front.iter().map(member).collect();
    if let (Some(c), true) = (constraint, front.is_empty()) {
        return Err(infeasible(&c, base));
    }
    let active = r
        .front
        .iter()
        .filter(|p| constraint.is_some_and(|c| c.active(&problem.space().design(&p.x), ACTIVE)))
        .count();
    let costs: Vec<[f64; 2]> = front.iter().map(|m| [-m.mean, m.j]).collect();
    Ok(FrontReport {
        layup: base.layup.clone(),
        hypervolume: hypervolume_2d(&costs, [-reference[0], reference[1]]),
        reference,
        front,
        evaluations: r.evaluations,
        analyses: r.evaluations * (1 + robust.samples),
        population: options.population,
        generations: r.generations,
        samples: robust.samples,
        sampler: sampler.to_string(),
        seed: options.seed,
        min_radius: constraint.map(|c| c.radius),
        min_radius_active_members: active,
    })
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
        &[Panel {
            y_label: "variation J = mean |f_k - f_0| / f_0".into(),
            series,
            zero_line: false,
        }],
    )
}

/// `towsteer pareto`.
pub fn run_pareto(args: &ParetoArgs) -> Result<ExitCode, Failure> {
    let (settings, design) = args.design.resolve()?;
    let options = ParetoOptions {
        population: count("pop", args.pop, 4, 100_000)?,
        generations: count("gens", args.gens, 0, 1_000_000)?,
        seed: args.sampling.seed,
        ..ParetoOptions::default()
    };
    let robust = args.sampling.options()?;
    let (m, j) = pair("reference", &args.reference)?;
    let reg = args.plugins.registry()?;
    let model = PlateModel::new(settings.clone())?;
    fs::create_dir_all(&args.out).map_err(|e| {
        Failure::input(format!(
            "cannot create output directory {}: {e}",
            args.out.display()
        ))
    })?;
    let constraint = min_radius(args.min_radius, &model)?;
    let fingerprint = format!(
        "pareto {:?} {:?} samples={} sampler={} amplitude={}{}",
        design.layup,
        settings,
        robust.samples,
        args.sampling.sampler,
        robust.amplitude,
        args.min_radius
            .map_or(String::new(), |r| format!(" min_radius={r}"))
    );
    let ck = args.checkpoint.as_deref().map(|path| Checkpointing {
        path,
        resume: args.resume,
        fingerprint: &fingerprint,
    });
    let r = front(
        &model,
        &reg,
        &design,
        &options,
        &args.sampling.sampler,
        &robust,
        [m, j],
        constraint,
        ck,
        "pareto",
    )?;
    let layup: Vec<String> = design.layup.iter().map(|a| format!("{a}")).collect();
    let title = format!("[{}]s: robust Pareto front", layup.join("/"));
    write_atomic(&args.out.join("front.csv"), &front_csv(&r))?;
    write_atomic(&args.out.join("front.json"), &json(&r)?)?;
    write_atomic(
        &args.out.join("pareto.svg"),
        &front_svg(&title, &[("front", &r)]),
    )?;
    if args.json {
        println!("{}", json(&r)?);
    } else {
        println!("   T0 (deg)   T1 (deg)  mean (m/s)          J");
        for m in &r.front {
            println!("{:>11.3}{:>11.3}{:>12.3}{:>11.5}", m.t0, m.t1, m.mean, m.j);
        }
        println!(
            "{} designs on the front; hypervolume {:.5} w.r.t. (mean {} m/s, J {}); {} designs, {} analyses",
            r.front.len(),
            r.hypervolume,
            m,
            j,
            r.evaluations,
            r.analyses
        );
        println!(
            "wrote front.csv, front.json, pareto.svg in {}",
            args.out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Serialises a report.
pub fn json<T: Serialize>(v: &T) -> Result<String, Failure> {
    serde_json::to_string(v).map_err(|e| Failure::run(format!("cannot write JSON: {e}")))
}
