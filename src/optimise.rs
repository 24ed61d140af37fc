//! `towsteer optimise`: the optimum of the tow angles by differential evolution (paper section
//! 4), and what the study commands share: the plugin and sampling arguments, the context a
//! study runs on, and the bounds of the counts a user gives.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};
use towsteer_core::{Aerodynamics, PlateModel, Settings};
use towsteer_optim::de::{BoundHandling, DeOptions, DeStrategy};
use towsteer_optim::study::{
    CheckpointFile, Context, OptimumReport, OptimumStudy, Sampling, Search,
};
use towsteer_optim::BatchEvaluator;
use towsteer_plugin_api::Registry;

use crate::progress::{Bars, Designs};
use crate::settings::{Run, RunArgs};
use crate::text::{json, radius, speed};
use crate::Failure;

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

/// What a study command runs its study on: the evaluator of the settings on the engine of the
/// process (`--engine`), the strategies, progress bars.
pub struct Lab {
    evaluator: Box<dyn BatchEvaluator>,
    strategies: Registry,
    bars: Bars,
}

impl Lab {
    /// The lab of `settings` with `strategies` under the aerodynamic model `aero`.
    pub fn new(
        settings: Settings,
        strategies: Registry,
        aero: Aerodynamics,
    ) -> Result<Self, Failure> {
        let bars = Bars::default();
        let inner = crate::engine::evaluator(PlateModel::new(Settings { aero, ..settings })?);
        Ok(Self {
            evaluator: Box::new(Designs::new(inner, bars.running())),
            strategies,
            bars,
        })
    }

    /// The lab of a run's settings and aerodynamic model.
    pub fn of(run: &Run, strategies: Registry) -> Result<Self, Failure> {
        Self::new(run.settings.clone(), strategies, run.aero)
    }

    /// The context of a study.
    pub fn context(&self) -> Context<'_> {
        Context::new(&*self.evaluator, &self.strategies).with_progress(&self.bars)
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
    settings: RunArgs,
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
    /// Smallest admissible hump margin of the optimum (a damping ratio, e.g. 0.015 from
    /// MIL-A-8870C's g = 0.03), a constraint handled feasibility-first (docs/model.md section
    /// 6, "Flutter margins"); each design's costs about 26 ms more. Default: none.
    #[arg(long, allow_hyphen_values = true)]
    min_hump_margin: Option<f64>,
    /// Objective strategy (maximised or minimised as it declares), with its parameters as
    /// NAME:KEY=VALUE,KEY=VALUE: e.g. instability-speed, mean-effective with --samples for a
    /// robust single-objective optimum, reliability:required_speed=35 (towsteer plugins lists
    /// them).
    #[arg(long, default_value = "instability-speed")]
    objective: String,
    /// Perturbed samples per design for robust objectives (0: deterministic).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    samples: i64,
    /// Sampler strategy of the perturbations, with its parameters as NAME:KEY=VALUE.
    #[arg(long, default_value = "lhs")]
    sampler: String,
    /// Perturbation amplitude (degrees) on T0 and T1.
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    amplitude: f64,
    #[command(flatten)]
    checkpoint: CheckpointArgs,
    #[command(flatten)]
    plugins: PluginArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// The checkpoint of an optimisation run.
#[derive(Debug, Clone, Args)]
pub struct CheckpointArgs {
    /// Checkpoint file, written atomically after every generation.
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Continue from --checkpoint if it exists.
    #[arg(long, requires = "checkpoint")]
    resume: bool,
}

impl CheckpointArgs {
    /// The checkpoint file of the study, if any.
    pub fn file(&self) -> Option<CheckpointFile> {
        self.checkpoint.clone().map(|path| CheckpointFile {
            path,
            resume: self.resume,
        })
    }
}

/// How the neighbourhood of a design is sampled.
#[derive(Debug, Clone, Args)]
pub struct SamplingArgs {
    /// Perturbed samples N per design.
    #[arg(long, default_value_t = 100, allow_hyphen_values = true)]
    samples: i64,
    /// Sampler strategy (built in: monte-carlo, lhs, sobol), with its parameters as
    /// NAME:KEY=VALUE (towsteer plugins lists them).
    #[arg(long, default_value = "lhs")]
    sampler: String,
    /// Perturbation amplitude a (degrees): T0 and T1 each uniform in [-a, a].
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    amplitude: f64,
    /// Seed of the sampler.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

impl SamplingArgs {
    /// The sampling, its options checked.
    pub fn sampling(&self) -> Result<Sampling, Failure> {
        let s = Sampling {
            sampler: self.sampler.clone(),
            samples: count("samples", self.samples, 1, MAX_SAMPLES)?,
            amplitude: self.amplitude,
            seed: self.seed,
        };
        s.options().validate()?;
        Ok(s)
    }
}

/// The most perturbed samples a design (the memory of a study is checked too).
pub const MAX_SAMPLES: i64 = 1_000_000;
/// The largest population.
pub const MAX_POPULATION: i64 = 100_000;
/// The most generations.
pub const MAX_GENERATIONS: i64 = 1_000_000;

/// `--field` as a whole number in `min..=max`.
pub fn count(field: &str, value: i64, min: i64, max: i64) -> Result<usize, Failure> {
    if value < min || value > max {
        return Err(Failure::input(format!(
            "--{field} must be a whole number in [{min}, {max}], got {value}"
        )));
    }
    Ok(value as usize)
}

/// Checks that a study of `population` designs a generation over `generations` generations,
/// each design with `samples` perturbed samples, fits in memory: the largest batch is a
/// generation's designs with their samples, and every generation keeps its history.
pub fn check_memory(
    population: usize,
    generations: usize,
    samples: usize,
    plies: usize,
) -> Result<(), Failure> {
    let each = crate::budget::per_design(plies);
    let batch = (population as u64).saturating_mul(1 + samples as u64);
    let subject = if samples > 0 {
        format!("--pop {population} with --samples {samples} ({batch} designs a generation)")
    } else {
        format!("--pop {population}")
    };
    crate::budget::check(
        &subject,
        batch,
        each,
        &format!("a design of {plies} plies with its result"),
    )?;
    // A generation's history: its best value and the population's objective values.
    crate::budget::check(
        &format!("--gens {generations}"),
        generations as u64,
        8.0 * (population as f64 + 2.0),
        &format!("a generation of {population}"),
    )
}

/// `--field` as two numbers "A,B".
pub fn pair(field: &str, text: &str) -> Result<(f64, f64), Failure> {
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

impl OptimiseArgs {
    /// The study the arguments describe, on the design of `run`.
    pub fn study(&self, run: &Run) -> Result<OptimumStudy, Failure> {
        let design = run.design.clone();
        let de = DeOptions {
            population: count("pop", self.pop, 4, MAX_POPULATION)?,
            generations: count("gens", self.gens, 0, MAX_GENERATIONS)?,
            f: self.de_f,
            cr: self.de_cr,
            strategy: match self.strategy {
                StrategyArg::Rand1bin => DeStrategy::Rand1Bin,
                StrategyArg::Best1bin => DeStrategy::Best1Bin,
            },
            bounds: BoundHandling::Reflect,
            jde: self.jde,
            seed: self.seed,
        };
        de.validate()?;
        let bounds = pair("bounds", &self.bounds)?;
        if bounds.0 >= bounds.1 || bounds.0 < -360.0 || bounds.1 > 360.0 {
            return Err(Failure::input(format!(
                "--bounds must be LO,HI with -360 <= LO < HI <= 360 degrees, got '{}'",
                self.bounds
            )));
        }
        Ok(OptimumStudy {
            base: design,
            de,
            search: Search {
                per_ply: self.per_ply,
                bounds,
                min_radius: self.min_radius,
                min_hump_margin: self.min_hump_margin,
            },
            objective: self.objective.clone(),
            sampling: Sampling {
                sampler: self.sampler.clone(),
                samples: count("samples", self.samples, 0, MAX_SAMPLES)?,
                amplitude: self.amplitude,
                seed: self.seed,
            },
            checkpoint: self.checkpoint.file(),
        })
    }
}

/// Refuses `--t0` and `--t1` on a command that optimises them.
pub fn refuse_tow_angles(settings: &RunArgs, command: &str) -> Result<(), Failure> {
    settings.refuse(
        &["t0", "t1"],
        command,
        "it searches T0 and T1 within --bounds (the tow angles of --settings are not used either)",
    )
}

/// `towsteer optimise`.
pub fn run(args: &OptimiseArgs) -> Result<ExitCode, Failure> {
    refuse_tow_angles(&args.settings, "optimise")?;
    let run = args.settings.run()?;
    let study = args.study(&run)?;
    let samples = study.sampling.samples;
    check_memory(
        study.de.population,
        study.de.generations,
        samples,
        run.design.layup.len(),
    )?;
    let v_max = run.settings.v_max;
    let lab = Lab::of(&run, args.plugins.registry()?)?;
    let report = study.run(&lab.context())?;
    if args.json {
        println!("{}", json(&run.record(&report))?);
    } else {
        print_optimum(&report, v_max);
    }
    crate::text::warn(&report.margins, "the optimum");
    Ok(ExitCode::SUCCESS)
}

fn print_optimum(r: &OptimumReport, v_max: f64) {
    let layup: Vec<String> = r.layup.iter().map(|a| format!("{a}")).collect();
    println!("design          [{}]s", layup.join("/"));
    if r.aero_model.is_some() {
        println!("aerodynamics    unsteady (Theodorsen, finite state)");
    }
    match &r.ply_tow {
        Some(p) => {
            for (k, t) in p.iter().enumerate() {
                println!("ply {} T0/T1     {:.3} / {:.3} deg", k + 1, t[0], t[1]);
            }
        }
        None => println!("T0 / T1         {:.3} / {:.3} deg", r.t0, r.t1),
    }
    println!("objective       {} = {:.4}", r.objective, r.objective_value);
    println!(
        "instability     {}",
        speed(Some(r.instability_speed), v_max)
    );
    println!("flutter         {}", speed(r.flutter_speed, v_max));
    println!("divergence      {}", speed(r.divergence_speed, v_max));
    println!("steering        {}", radius(r.min_steering_radius));
    print!("{}", crate::text::margins(&r.margins, v_max, 16));
    if let Some(bound) = r.min_hump_margin {
        println!(
            "constraint      hump margin >= {}",
            crate::messages::num(bound)
        );
    }
    if let (Some(bound), Some(active)) = (r.min_radius, r.min_radius_active) {
        println!(
            "constraint      min radius >= {} m: {}",
            crate::messages::num(bound),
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
