//! towsteer-lp's integration tests, one binary: the feasible region and projection, gradients,
//! the continuous optimum and retrieval.

mod gradients;
mod openblas;
mod optimum;
mod region;
