//! The optimiser seam: one trait over differential evolution and GDE3, so that callers choose an
//! algorithm by its options value. The studies ([`crate::study`]) run their optimisers through
//! it.

use crate::de::{self, Checkpointing, DeOptions, DeResult, Observer};
use crate::error::OptimError;
use crate::pareto::{self, ParetoOptions, ParetoResult};
use crate::problem::Problem;

/// An optimisation algorithm, configured by its options value.
pub trait Optimiser {
    /// What a run returns.
    type Output;

    /// Runs on `problem`, writing a checkpoint after every generation if asked, and telling
    /// `observer` about progress (it may stop the run).
    fn optimise(
        &self,
        problem: &dyn Problem,
        checkpointing: Option<Checkpointing<'_>>,
        observer: &mut dyn Observer,
    ) -> Result<Self::Output, OptimError>;
}

impl Optimiser for DeOptions {
    type Output = DeResult;

    fn optimise(
        &self,
        problem: &dyn Problem,
        checkpointing: Option<Checkpointing<'_>>,
        observer: &mut dyn Observer,
    ) -> Result<DeResult, OptimError> {
        de::run(problem, self, checkpointing, observer)
    }
}

impl Optimiser for ParetoOptions {
    type Output = ParetoResult;

    fn optimise(
        &self,
        problem: &dyn Problem,
        checkpointing: Option<Checkpointing<'_>>,
        observer: &mut dyn Observer,
    ) -> Result<ParetoResult, OptimError> {
        pareto::run(problem, self, checkpointing, observer)
    }
}
