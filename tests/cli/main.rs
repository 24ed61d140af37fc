//! The command-line tool's integration tests, one binary: every command as a user runs it
//! (analyse, sweep, optimise, robust, pareto, reproduce, lp-optimise, export-fmu, plugins), and
//! the studies run through the library against the same commands.

// The SVG module of the tool, for its read-back check of the figures (`svg::check`).
#[allow(dead_code)]
#[path = "../../src/svg.rs"]
mod svg;

mod cli;
mod dependencies;
mod docs_refs;
mod figures;
mod fmu;
mod lp_optimise;
mod mpi;
mod optimise;
mod plugins;
mod python;
mod reproduce;
mod study;
mod unsteady;
