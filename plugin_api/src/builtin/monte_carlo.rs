//! Monte Carlo sampling from a ChaCha stream.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::{ChaCha12Rng, ChaCha20Rng, ChaCha8Rng};

use crate::export::Params;
use crate::{PluginError, Sampler};

use super::{check_len, unit_f64};

/// The ChaCha variant of [`MonteCarlo`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChachaRounds {
    /// ChaCha8.
    R8,
    /// ChaCha12.
    R12,
    /// ChaCha20.
    R20,
}

/// Independent uniform points: the generator `ChaCha{8,12,20}Rng::seed_from_u64(seed)` gives,
/// point after point and coordinate after coordinate, `(next_u64() >> 11) * 2^-53`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MonteCarlo {
    /// The generator.
    pub rounds: ChachaRounds,
}

fn fill(rng: &mut impl RngCore, out: &mut [f64]) {
    for x in out {
        *x = unit_f64(rng);
    }
}

impl Sampler for MonteCarlo {
    fn sample(&self, n: usize, dims: usize, seed: u64, out: &mut [f64]) -> Result<(), PluginError> {
        check_len("monte-carlo", n, dims, out)?;
        match self.rounds {
            ChachaRounds::R8 => fill(&mut ChaCha8Rng::seed_from_u64(seed), out),
            ChachaRounds::R12 => fill(&mut ChaCha12Rng::seed_from_u64(seed), out),
            ChachaRounds::R20 => fill(&mut ChaCha20Rng::seed_from_u64(seed), out),
        }
        Ok(())
    }
}

pub(super) fn create(p: &Params) -> Result<Box<dyn Sampler>, String> {
    let rounds = match p.choice("rounds", &["8", "12", "20"])? {
        "8" => ChachaRounds::R8,
        "12" => ChachaRounds::R12,
        _ => ChachaRounds::R20,
    };
    Ok(Box::new(MonteCarlo { rounds }))
}
