//! The core's integration tests, one binary: reference values (docs/model.md section 8),
//! convergence, humps, the laminate identities, structure, generic systems, margins, sweeps,
//! steering radii, chordwise bending against an independent full-plate code, and the randomized
//! oracle of the flutter search against a brute-force scan.

mod architecture;
mod bounds;
mod chordwise;
mod common;
mod convergence;
mod damping;
mod draw;
mod full_plate;
mod generic_system;
mod hump;
mod laminate;
mod loads;
mod margin;
mod margins;
mod oracle;
mod reference;
mod sensitivity;
mod steering;
mod structure;
mod sweep;
mod unsteady;
mod unsteady_search;
