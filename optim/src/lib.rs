//! # towsteer-optim
//!
//! Optimisation of tow-steered plates (paper sections 4-5): the design space ([`space`]),
//! batch evaluation of designs ([`evaluate`]), robustness under tow-angle perturbations
//! ([`robust`]), differential evolution with jDE self-adaptation ([`de`]), the multi-objective
//! GDE3 with non-dominated sorting, crowding and 2-D hypervolume ([`pareto`]), checkpoints
//! written atomically ([`checkpoint`]), and the studies a user runs on them, from one optimum
//! to the paper's reproduction, with their serialisable reports ([`study`]).
//!
//! Every stochastic routine takes a seed, and all random numbers are drawn on one thread in a
//! fixed order; designs are then evaluated in parallel. The same seed therefore gives the same
//! result, bit for bit, on any number of threads.
#![warn(missing_docs)]
// Kernels index several arrays with the same subscripts, as the formulas do.
#![allow(clippy::needless_range_loop)]

pub mod checkpoint;
pub mod de;
pub mod error;
pub mod evaluate;
pub mod optimiser;
pub mod pareto;
pub mod problem;
pub mod robust;
pub mod space;
pub mod study;

pub use de::{DeOptions, DeStrategy};
pub use error::OptimError;
pub use evaluate::{BatchEvaluator, RayonEvaluator};
pub use optimiser::Optimiser;
pub use problem::{DesignProblem, MinHumpMargin, Problem};
pub use robust::{RobustOptions, RobustSummary};
pub use space::{DesignSpace, Variable};
