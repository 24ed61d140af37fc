//! The command-line tool's integration tests, one binary: every command as a user runs it
//! (analyse, sweep, optimise, robust, pareto, reproduce, lp-optimise, export-fmu, plugins).

mod cli;
mod fmu;
mod lp_optimise;
mod optimise;
mod plugins;
mod reproduce;
