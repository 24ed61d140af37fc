//! Latin hypercube sampling.

use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha20Rng;

use crate::export::Params;
use crate::{PluginError, Sampler};

use super::{below, check_len, unit_f64};

/// Latin hypercube of N points: in every dimension j, point i lies in stratum
/// `[p_j(i), p_j(i) + 1) / N` of a random permutation p_j, so that each of the N strata holds
/// exactly one point. The generator is `ChaCha20Rng::seed_from_u64(seed)`; dimension after
/// dimension it draws the permutation (Fisher-Yates, from the last position down) and then, with
/// jitter, the N positions within the strata.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LatinHypercube {
    /// A uniform random position within each stratum (true) or its centre (false).
    pub jitter: bool,
}

/// `(k + u) / n`, moved down by ulps if rounding put it into stratum k + 1.
pub fn in_stratum(k: usize, u: f64, n: usize) -> f64 {
    let nf = n as f64;
    let mut x = (k as f64 + u) / nf;
    while x > 0.0 && (x * nf).floor() > k as f64 {
        x = f64::from_bits(x.to_bits() - 1);
    }
    x
}

impl Sampler for LatinHypercube {
    fn sample(&self, n: usize, dims: usize, seed: u64, out: &mut [f64]) -> Result<(), PluginError> {
        check_len("lhs", n, dims, out)?;
        let mut rng = ChaCha20Rng::seed_from_u64(seed);
        let mut perm: Vec<usize> = Vec::with_capacity(n);
        for j in 0..dims {
            perm.clear();
            perm.extend(0..n);
            for i in (1..n).rev() {
                let k = below(&mut rng, i as u64 + 1) as usize;
                perm.swap(i, k);
            }
            for (i, &k) in perm.iter().enumerate() {
                let u = if self.jitter { unit_f64(&mut rng) } else { 0.5 };
                out[i * dims + j] = in_stratum(k, u, n);
            }
        }
        Ok(())
    }
}

pub(super) fn create(p: &Params) -> Result<Box<dyn Sampler>, String> {
    Ok(Box::new(LatinHypercube {
        jitter: p.bool("jitter")?,
    }))
}
