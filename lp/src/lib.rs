//! # towsteer-lp
//!
//! Lamination-parameter subproblems of the tow-steered plate, solved with the Clarabel conic
//! solver:
//!
//! * [`region`]: the exact feasible region of the bending lamination parameters
//!   (zeta9..zeta12) as a positive-semidefinite cone, and the projection onto it;
//! * [`stations`]: D(x) interpolated between lamination parameters at K spanwise stations (E
//!   affine in them), with flutter and divergence speeds and their gradients from eigenvalue
//!   sensitivities;
//! * [`optimise`]: the continuous optimum of the instability speed by sequential convex
//!   programming (trust-region subproblems solved by Clarabel);
//! * [`retrieve`]: the fibre angles whose lamination parameters best match a continuous optimum;
//! * [`study`]: all of it as the one study of `towsteer lp-optimise`, beside the direct T0/T1
//!   optimum of `towsteer-optim`.
//!
//! Clarabel's PSD cone calls eight BLAS/LAPACK routines through the Fortran ABI; the workspace
//! crate `towsteer-lapack` provides them in pure Rust, so nothing links a system library.
#![warn(missing_docs)]
#![allow(clippy::needless_range_loop)]

mod conic;
pub mod error;
pub mod optimise;
pub mod region;
pub mod retrieve;
pub mod stations;
pub mod study;

pub use error::LpError;
