//! An example towsteer plugin, built as `libtowsteer_plugin_example.so` (a plugin directory opens
//! only files named `libtowsteer_plugin_*.so`, see `Registry::load_dir`).
//!
//! It provides the sampler `example-lhs` and the objective `example-mean-effective`, written
//! here from their definitions (not taken from the built-ins) so that a test can check that a
//! plugin's robustness evaluation equals the built-in `lhs` and `mean-effective` bit for bit:
//! the same generator (`ChaCha20Rng::seed_from_u64(seed)`), drawn in the same order, and the
//! same summation order.
//!
//! Load it with `towsteer plugins --plugin-dir DIR`, `--plugin PATH` or `Registry::load_library`.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha20Rng;
use towsteer_plugin_api::export::{Factory, ParameterDef, Params, StrategyDef};
use towsteer_plugin_api::{Objective, PluginError, Sampler, Sense, StabilitySample};

/// Latin hypercube: for each dimension, a Fisher-Yates permutation of the strata drawn from the
/// last position down (unbiased integers by rejection), then a position within each stratum.
struct ExampleLhs {
    jitter: bool,
}

/// 53 random bits as a double in [0, 1).
fn uniform(rng: &mut ChaCha20Rng) -> f64 {
    let bits = rng.next_u64() >> 11;
    bits as f64 / 9_007_199_254_740_992.0 // 2^53
}

/// An integer uniform in [0, bound).
fn uniform_below(rng: &mut ChaCha20Rng, bound: u64) -> u64 {
    // Reject the top partial block of u64 values so that every residue is equally likely.
    let accepted = u64::MAX - u64::MAX % bound;
    loop {
        let r = rng.next_u64();
        if r < accepted {
            return r % bound;
        }
    }
}

impl Sampler for ExampleLhs {
    fn sample(&self, n: usize, dims: usize, seed: u64, out: &mut [f64]) -> Result<(), PluginError> {
        if out.len() != n * dims {
            return Err(PluginError::Strategy {
                strategy: "example-lhs".into(),
                message: format!("buffer of {} values for {n} points of {dims}", out.len()),
            });
        }
        let mut rng = ChaCha20Rng::seed_from_u64(seed);
        let width = n as f64;
        for d in 0..dims {
            let mut strata: Vec<usize> = (0..n).collect();
            let mut i = n;
            while i > 1 {
                i -= 1;
                let j = uniform_below(&mut rng, i as u64 + 1) as usize;
                strata.swap(i, j);
            }
            for (point, stratum) in strata.into_iter().enumerate() {
                let offset = if self.jitter { uniform(&mut rng) } else { 0.5 };
                let mut x = (stratum as f64 + offset) / width;
                // Rounding must not carry the point into the next stratum.
                while x > 0.0 && (x * width).floor() > stratum as f64 {
                    x = f64::from_bits(x.to_bits() - 1);
                }
                out[point * dims + d] = x;
            }
        }
        Ok(())
    }
}

/// The mean of the samples' instability speeds (paper Eq. 22), the nominal one without samples.
struct ExampleMean;

impl Objective for ExampleMean {
    fn values(&self) -> Vec<(String, Sense)> {
        vec![("mean_instability_speed".into(), Sense::Maximise)]
    }

    fn evaluate(
        &self,
        nominal: &StabilitySample,
        samples: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        let [value] = out else {
            return Err(PluginError::Strategy {
                strategy: "example-mean-effective".into(),
                message: format!("expected 1 output value, got {}", out.len()),
            });
        };
        *value = if samples.is_empty() {
            nominal.instability_speed
        } else {
            let mut total = 0.0;
            for s in samples {
                total += s.instability_speed;
            }
            total / samples.len() as f64
        };
        Ok(())
    }
}

fn make_lhs(p: &Params) -> Result<Box<dyn Sampler>, String> {
    Ok(Box::new(ExampleLhs {
        jitter: p.bool("jitter")?,
    }))
}

fn make_mean(_: &Params) -> Result<Box<dyn Objective>, String> {
    Ok(Box::new(ExampleMean))
}

static STRATEGIES: &[StrategyDef] = &[
    StrategyDef {
        name: "example-lhs",
        description:
            "Latin hypercube sampler of the example plugin (same stream as the built-in lhs).",
        parameters: &[ParameterDef {
            name: "jitter",
            default: Some("true"),
            description: "true: random position within each stratum; false: its centre.",
        }],
        factory: Factory::Sampler(make_lhs),
    },
    StrategyDef {
        name: "example-mean-effective",
        description:
            "Mean instability speed over the samples (paper Eq. 22), of the example plugin.",
        parameters: &[],
        factory: Factory::Objective(make_mean),
    },
];

towsteer_plugin_api::export_plugin!(name: "towsteer-example-plugin", strategies: STRATEGIES);
