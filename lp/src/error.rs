//! Errors of the lamination-parameter layer.

use thiserror::Error;

/// Any failure of this crate.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LpError {
    /// The aeroelastic model failed (bad settings or design, or a numerical failure).
    #[error(transparent)]
    Core(#[from] towsteer_core::Error),
    /// Clarabel rejected the problem data before solving.
    #[error("Clarabel rejected the {problem} problem: {message}")]
    SolverSetup {
        /// Which subproblem.
        problem: &'static str,
        /// Clarabel's message.
        message: String,
    },
    /// Clarabel stopped without a solution.
    #[error("Clarabel did not solve the {problem} problem: status {status}")]
    SolverStatus {
        /// Which subproblem.
        problem: &'static str,
        /// Clarabel's termination status, e.g. `PrimalInfeasible`, `MaxIterations`, `NumericalError`.
        status: String,
    },
    /// A lamination-parameter input that is not a finite number.
    #[error("lamination parameter {name} must be finite, got {value}")]
    NotFinite {
        /// Which parameter, e.g. "zeta9 of station 2".
        name: String,
        /// The value given.
        value: f64,
    },
    /// A bad option of the optimiser or the retrieval.
    #[error("{name} must be {expected}, got {value}")]
    Option {
        /// Which option.
        name: &'static str,
        /// What was expected.
        expected: &'static str,
        /// The value given.
        value: f64,
    },
    /// The direct optimum by differential evolution failed.
    #[error(transparent)]
    Optim(#[from] towsteer_optim::OptimError),
    /// An eigenpair needed for a sensitivity was not found.
    #[error("sensitivity: {0}")]
    Sensitivity(String),
}
