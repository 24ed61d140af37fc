//! The core's integration tests, one binary: reference values (docs/model.md section 8),
//! convergence, humps, the laminate identities, structure, generic systems, margins, sweeps.

mod common;
mod convergence;
mod generic_system;
mod hump;
mod laminate;
mod margin;
mod reference;
mod steering;
mod structure;
mod sweep;
