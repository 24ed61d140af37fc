//! `towsteer`: aeroelastic tailoring of tow-steered composite plates from the command line.

mod analyse;
mod engine;
mod fmu;
mod lp_optimise;
#[cfg(feature = "mpi")]
mod mpi;
mod optimise;
mod pareto;
mod plugins;
mod progress;
mod reproduce;
mod robust;
mod simulate;
mod svg;
mod sweep;
mod text;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use towsteer_core::{Design, Settings};

/// Flutter, divergence and V-g sweeps of cantilevered tow-steered composite plates.
#[derive(Debug, Parser)]
#[command(name = "towsteer", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// What evaluates the designs of optimise, robust, pareto, reproduce, lp-optimise and
    /// analyse --batch: the threads of this process, or the ranks of an MPI job
    /// (mpirun -n N towsteer --engine mpi COMMAND ...; needs the cargo feature `mpi`).
    #[arg(long, value_enum, global = true, default_value = "rayon")]
    engine: engine::EngineArg,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Flutter and divergence speeds and natural frequencies of a design (or a batch of designs).
    Analyse(AnalyseArgs),
    /// V-g / V-f sweep of a design: CSV of frequency and damping per mode per speed, and an SVG plot.
    Sweep(SweepArgs),
    /// Tow angles that maximise the instability speed, by differential evolution.
    Optimise(optimise::OptimiseArgs),
    /// Robustness of a design under random tow-angle perturbations (mean, min, max, std, J).
    Robust(robust::RobustArgs),
    /// Robust Pareto front (maximise the mean instability speed, minimise J) by GDE3.
    Pareto(pareto::ParetoArgs),
    /// The paper's results (Tables 2-3, Figures 5-9) on the embedded default case: report.md,
    /// results.json and SVG plots.
    Reproduce(reproduce::ReproduceArgs),
    /// The objective and sampler strategies: built in, or loaded from plugin libraries.
    Plugins(plugins::PluginsArgs),
    /// Continuous lamination-parameter optimum (an upper bound), the fibre angles retrieved from
    /// it with their true speed, and the direct T0/T1 optimum.
    LpOptimise(lp_optimise::LpOptimiseArgs),
    /// Time response of a design at an airspeed in a gust: tip deflection and twist and root
    /// loads (shear, bending moment, torque) at every step, exact, as CSV.
    Simulate(simulate::SimulateArgs),
    /// Write an FMU of a design (PATH.fmu): FMI 2.0 or 3.0, Co-Simulation and/or Model Exchange.
    ExportFmu(fmu::ExportFmuArgs),
    /// The child process of one plugin library (started by towsteer itself).
    #[command(hide = true)]
    PluginHost(plugins::PluginHostArgs),
}

/// The design and the settings every command shares.
#[derive(Debug, Clone, Args)]
struct DesignArgs {
    /// Half stack in degrees, outer ply first, comma separated (the laminate is symmetric).
    #[arg(long, default_value = "0,-45,45", allow_hyphen_values = true)]
    layup: String,
    /// Tow angle at the root T0 (degrees).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    t0: f64,
    /// Tow angle at the tip T1 (degrees).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    t1: f64,
    #[command(flatten)]
    settings: SettingsArgs,
}

/// Settings that can be changed from the command line (all others keep their defaults).
#[derive(Debug, Clone, Args)]
struct SettingsArgs {
    /// Spanwise Ritz terms M (2M degrees of freedom), 1..=20.
    #[arg(long, allow_hyphen_values = true)]
    terms: Option<i64>,
    /// Gauss-Legendre points of the spanwise integrals.
    #[arg(long, allow_hyphen_values = true)]
    gauss_points: Option<i64>,
    /// Analysis ceiling (m/s).
    #[arg(long, allow_hyphen_values = true)]
    v_max: Option<f64>,
    /// Air density (kg/m^3).
    #[arg(long, allow_hyphen_values = true)]
    air_density: Option<f64>,
    /// Required damping ratio (0 = the paper's flutter definition).
    #[arg(long, allow_hyphen_values = true)]
    damping_required: Option<f64>,
}

#[derive(Debug, Args)]
struct AnalyseArgs {
    #[command(flatten)]
    design: DesignArgs,
    /// JSON-lines file of designs, e.g. {"layup":[0,-45,45],"t0":-13.84,"t1":62.83}; any setting
    /// may be given per line. Designs are evaluated in parallel, printed in input order.
    #[arg(long)]
    batch: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Leave out the flutter margins (hump margin, speeds at required damping ratios): about
    /// 30 ms a design on the paper's plate against 0.3 ms for the analysis itself, so a large
    /// batch that needs only the speeds runs about 100 times faster without them.
    #[arg(long)]
    no_margins: bool,
    /// Aerodynamic model: quasi-steady (the paper's strip theory, the default) or unsteady
    /// (Theodorsen strip theory in finite-state form, docs/model.md section 12; the flutter
    /// margins are then the unsteady model's).
    #[arg(long, default_value = "quasi-steady")]
    aero: towsteer_core::Aerodynamics,
    /// Analyse a uniform wing section instead of the plate: `goland`, or a JSON file of
    /// section fields (half_span, chord, mass_per_length, inertia_per_length about the elastic
    /// axis, elastic_axis, centre_of_gravity, bending_stiffness, torsional_stiffness, ...;
    /// missing ones take the Goland values). The plate's design and settings are then ignored.
    #[arg(long)]
    section: Option<String>,
}

#[derive(Debug, Args)]
struct SweepArgs {
    #[command(flatten)]
    design: DesignArgs,
    /// Speed step (m/s) of the sweep from 0 to --v-max.
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    step: f64,
    /// Output directory (created if needed): sweep.csv and vg.svg.
    #[arg(long)]
    out: PathBuf,
    /// Aerodynamic model: quasi-steady (the default) or unsteady (the V-g / V-f curves of the
    /// eight lowest modes by the p-k method with Jones' C(k), whose crossings are the
    /// finite-state model's; docs/model.md section 12).
    #[arg(long, default_value = "quasi-steady")]
    aero: towsteer_core::Aerodynamics,
}

/// A failure of a command: the message for the user and the exit code.
#[derive(Debug)]
pub struct Failure {
    message: String,
    code: u8,
}

impl Failure {
    /// Bad input (exit code 2).
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            code: 2,
        }
    }

    /// A failure while running (exit code 1).
    pub fn run(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            code: 1,
        }
    }
}

impl From<towsteer_core::Error> for Failure {
    fn from(e: towsteer_core::Error) -> Self {
        match e {
            towsteer_core::Error::Settings(_) | towsteer_core::Error::System(_) => {
                Self::input(e.to_string())
            }
            towsteer_core::Error::Numerical(_) => Self::run(e.to_string()),
        }
    }
}

/// Parses "0,-45,45" into ply angles.
pub fn parse_layup(text: &str) -> Result<Vec<f64>, Failure> {
    let text = text.trim();
    if text.is_empty() {
        return Err(Failure::input(
            "--layup must list at least one ply angle in degrees, e.g. --layup 0,-45,45",
        ));
    }
    let plies: Vec<f64> = text
        .split(',')
        .map(|tok| {
            let tok = tok.trim();
            tok.parse::<f64>().map_err(|_| {
                Failure::input(format!(
                    "--layup: '{tok}' is not a ply angle in degrees (expected a comma-separated list such as 0,-45,45)"
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    towsteer_core::structure::laminate::check_ply_count(plies.len())
        .map_err(|e| Failure::input(format!("--layup: {e}")))?;
    Ok(plies)
}

fn nonnegative_count(field: &str, value: i64) -> Result<usize, Failure> {
    usize::try_from(value).map_err(|_| {
        Failure::input(format!(
            "{field} must be a positive whole number, got {value}"
        ))
    })
}

impl SettingsArgs {
    /// The default settings with the command-line overrides, validated.
    fn settings(&self) -> Result<Settings, Failure> {
        let mut s = Settings::default();
        if let Some(t) = self.terms {
            s.terms = nonnegative_count("terms", t)?;
        }
        if let Some(g) = self.gauss_points {
            s.gauss_points = nonnegative_count("gauss_points", g)?;
        }
        if let Some(v) = self.v_max {
            s.v_max = v;
        }
        if let Some(r) = self.air_density {
            s.air_density = r;
        }
        if let Some(z) = self.damping_required {
            s.damping_required = z;
        }
        s.validate().map_err(|e| Failure::input(e.to_string()))?;
        Ok(s)
    }
}

impl DesignArgs {
    fn resolve(&self) -> Result<(Settings, Design), Failure> {
        let settings = self.settings.settings()?;
        let design = Design::new(parse_layup(&self.layup)?, self.t0, self.t1);
        design
            .validate()
            .map_err(|e| Failure::input(e.to_string()))?;
        Ok((settings, design))
    }
}

impl Command {
    /// Whether the command evaluates batches of designs (and so can run on `--engine mpi`).
    fn evaluates_batches(&self) -> bool {
        matches!(
            self,
            Self::Analyse(_)
                | Self::Optimise(_)
                | Self::Robust(_)
                | Self::Pareto(_)
                | Self::Reproduce(_)
                | Self::LpOptimise(_)
        )
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let session = if cli.engine == engine::EngineArg::Mpi && !cli.command.evaluates_batches() {
        Err(Failure::input(
            "--engine mpi applies to optimise, robust, pareto, reproduce, lp-optimise and analyse (--batch); this command runs in one process: leave --engine out",
        ))
    } else {
        engine::Session::start(cli.engine)
    };
    let session = match session {
        Ok(s) => s,
        Err(f) => return fail(&f),
    };
    // An MPI worker rank analyses what rank 0 sends it, and only that.
    if let Some(code) = session.serve() {
        return code;
    }
    let result = match cli.command {
        Command::Analyse(args) => analyse::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Optimise(args) => optimise::run(&args),
        Command::Robust(args) => robust::run(&args),
        Command::Pareto(args) => pareto::run(&args),
        Command::Reproduce(args) => reproduce::run(&args),
        Command::Plugins(args) => plugins::run(&args),
        Command::LpOptimise(args) => lp_optimise::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::ExportFmu(args) => fmu::run(&args),
        Command::PluginHost(args) => plugins::run_host(&args),
    };
    session.end();
    match result {
        Ok(code) => code,
        Err(f) => fail(&f),
    }
}

fn fail(f: &Failure) -> ExitCode {
    eprintln!("error: {}", f.message);
    ExitCode::from(f.code)
}
