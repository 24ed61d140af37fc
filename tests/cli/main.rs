//! The command-line tool's integration tests, one binary linking the tool's library: every
//! command as a user runs it (analyse, sweep, optimise, robust, pareto, reproduce, lp-optimise,
//! export-fmu, plugins, settings), the commands of the README against what it shows, and the
//! studies run through the library against the same commands.

mod chordwise;
mod cli;
mod common;
mod conventions;
mod dependencies;
mod docs_refs;
mod figures;
mod fmu;
mod fmu_kinds;
mod layout;
mod lp_optimise;
mod mpi;
mod optimise;
mod plugin_libs;
mod plugins;
mod python;
mod readme;
mod reproduce;
mod settings;
mod simulate;
mod study;
mod svg_check;
mod unsteady;
