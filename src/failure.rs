//! The one failure type of the command-line tool: the message for the user and the exit code.
//!
//! Exit codes (README, "Exit codes"): 0 the command answered; 1 a usage or input error, or a
//! failure while running (the message says which); 2 no answer exists: no feasible design, or an
//! empty result.

use std::process::ExitCode;

use thiserror::Error;
use towsteer_lp::LpError;
use towsteer_optim::OptimError;

use crate::messages;

/// Exit code of a usage or input error, or of a failure while running.
pub const EXIT_ERROR: u8 = 1;
/// Exit code when no answer exists: no feasible design, or an empty result.
pub const EXIT_NO_ANSWER: u8 = 2;

/// A failure of a command: the message for the user and the exit code.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{message}")]
pub struct Failure {
    message: String,
    code: u8,
}

impl Failure {
    /// Bad input: a usage error, a bad value, a file that cannot be read (exit code 1).
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            code: EXIT_ERROR,
        }
    }

    /// A failure while running: a numerical failure, a plugin that died, a file that cannot be
    /// written (exit code 1).
    pub fn run(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            code: EXIT_ERROR,
        }
    }

    /// No answer exists: no design meets the constraints, or the result is empty (exit code 2).
    pub fn no_answer(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            code: EXIT_NO_ANSWER,
        }
    }

    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }

    /// The exit code.
    pub fn code(&self) -> u8 {
        self.code
    }

    /// Prints the message to standard error and returns the exit code.
    pub fn report(&self) -> ExitCode {
        eprintln!("error: {}", self.message);
        ExitCode::from(self.code)
    }
}

impl From<towsteer_core::Error> for Failure {
    fn from(e: towsteer_core::Error) -> Self {
        match &e {
            towsteer_core::Error::Settings(s) => Self::input(messages::settings_error(s, &flag)),
            towsteer_core::Error::System(_) => Self::input(e.to_string()),
            towsteer_core::Error::Numerical(_) => Self::run(e.to_string()),
        }
    }
}

/// The flag of a setting or design key (`v_max` -> `--v-max`), for messages.
pub fn flag(key: &str) -> String {
    crate::settings::flag_of(key).map_or_else(|| key.to_string(), str::to_string)
}

impl From<OptimError> for Failure {
    fn from(e: OptimError) -> Self {
        match e {
            OptimError::Option {
                field,
                value,
                expected,
            } => Self::input(format!(
                "{} {value} is not admissible: {expected}",
                option_flag(field)
            )),
            OptimError::Checkpoint { .. } | OptimError::Lookup(_) => Self::input(e.to_string()),
            OptimError::Model(m) => m.into(),
            OptimError::Infeasible { radius, closest } => Self::no_answer(format!(
                "no design within the bounds meets --min-radius {} m: the closest found has a steering radius of {} (the constraint is infeasible here; widen the bounds or lower the radius)",
                messages::num(radius),
                closest.map_or("infinite".into(), |r| format!("{} m", messages::num(r)))
            )),
            OptimError::InfeasibleHumpMargin { .. } => Self::no_answer(e.to_string()),
            OptimError::Strategy(_) | OptimError::Write { .. } => Self::run(e.to_string()),
        }
    }
}

/// The flag of an option of the optimisation layer (its field name in `OptimError::Option`).
fn option_flag(field: &str) -> String {
    let flag = match field {
        "F" => "--de-f",
        "CR" => "--de-cr",
        "population" => "--pop",
        "generations" => "--gens",
        "amplitude" => "--amplitude",
        "bounds" => "--bounds",
        "min-radius" => "--min-radius",
        "min-hump-margin" => "--min-hump-margin",
        "samples" => "--samples",
        "objective" | "objectives" => "--objective",
        "sampler" => "--sampler",
        other => return other.to_string(),
    };
    flag.to_string()
}

impl From<LpError> for Failure {
    fn from(e: LpError) -> Self {
        match e {
            LpError::Core(core) => Self::from(core),
            LpError::Optim(optim) => Self::from(optim),
            LpError::Option { .. } | LpError::NotFinite { .. } => Self::input(e.to_string()),
            _ => Self::run(e.to_string()),
        }
    }
}

impl From<std::fmt::Error> for Failure {
    fn from(e: std::fmt::Error) -> Self {
        Self::run(format!("cannot format the output: {e}"))
    }
}
