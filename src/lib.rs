//! `towsteer`: flutter, divergence and V-g sweeps, optimisation and robustness of cantilevered
//! tow-steered composite plates from the command line.
//!
//! The tool as a library (its tests link it): one module per command with its arguments and its
//! `run`; [`settings`], the settings every command shares (a settings file, a flag per setting,
//! recorded in every JSON report); [`Failure`], the one failure type with the exit codes;
//! [`main`] parses the command line and runs one command.

pub mod analyse;
pub mod analysis;
pub mod budget;
pub mod engine;
pub mod failure;
mod fmu;
pub mod lp_optimise;
pub mod messages;
#[cfg(feature = "mpi")]
pub mod mpi;
pub mod optimise;
pub mod pareto;
pub mod plugins;
pub mod progress;
pub mod reproduce;
pub mod robust;
pub mod settings;
pub mod simulate;
pub mod svg;
pub mod sweep;
pub mod text;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use failure::Failure;
pub use settings::{parse_layup, DesignArgs, RunArgs};

/// Flutter, divergence and V-g sweeps of cantilevered tow-steered composite plates.
#[derive(Debug, Parser)]
#[command(
    name = "towsteer",
    version,
    about,
    long_about = None,
    after_help = "Exit codes: 0 the command answered; 1 a usage or input error, or a failure while \
                  running; 2 no answer exists (no feasible design, an empty result)."
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
    /// What evaluates the designs of optimise, robust, pareto, reproduce, lp-optimise and
    /// analyse --batch: the threads of this process, or the ranks of an MPI job
    /// (mpirun -n N towsteer --engine mpi COMMAND ...; needs the cargo feature `mpi`).
    #[arg(long, value_enum, global = true, default_value = "rayon")]
    engine: engine::EngineArg,
}

/// The commands.
#[derive(Debug, Subcommand)]
enum Command {
    /// Flutter and divergence speeds and natural frequencies of a design (or a batch of designs).
    Analyse(analyse::AnalyseArgs),
    /// V-g / V-f sweep of a design: CSV of frequency and damping per mode per speed, and an SVG plot.
    Sweep(sweep::SweepArgs),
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
    /// Lamination-parameter relaxation (a local optimum: an estimate, not a bound), the fibre
    /// angles retrieved from it with their true speed, and the direct T0/T1 optimum.
    LpOptimise(lp_optimise::LpOptimiseArgs),
    /// Time response of a design at an airspeed in a steady gust: tip deflection and twist and
    /// the root loads at every step (CSV).
    Simulate(simulate::SimulateArgs),
    /// Write an FMU of a design (PATH.fmu): FMI 2.0 or 3.0, Co-Simulation and/or Model Exchange.
    ExportFmu(fmu::ExportFmuArgs),
    /// The settings a command runs with: --print writes them as a TOML settings file.
    Settings(settings::print::SettingsCommandArgs),
    /// The child process of one plugin library (started by towsteer itself).
    #[command(hide = true)]
    PluginHost(plugins::PluginHostArgs),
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

/// Parses the command line, runs its command and returns the exit code: 0 answered, 1 a usage
/// or input error (or a failure while running), 2 no feasible design or an empty result.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version are answers; every usage error exits 1.
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(failure::EXIT_ERROR)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let session = if cli.engine == engine::EngineArg::Mpi && !cli.command.evaluates_batches() {
        Err(Failure::input(
            "--engine mpi applies to optimise, robust, pareto, reproduce, lp-optimise and analyse (--batch); this command runs in one process: leave --engine out",
        ))
    } else {
        engine::Session::start(cli.engine)
    };
    let session = match session {
        Ok(s) => s,
        Err(f) => return f.report(),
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
        Command::Settings(args) => settings::print::run(&args),
        Command::PluginHost(args) => plugins::run_host(&args),
    };
    session.end();
    match result {
        Ok(code) => code,
        Err(f) => f.report(),
    }
}
