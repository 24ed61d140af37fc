//! The built-in strategies: samplers `monte-carlo`, `lhs` and `sobol`; objectives
//! `instability-speed`, `mean-effective`, `variation`, `reliability` and `mean-and-variation`.
//! The registry links them statically (`Registry::with_builtins`); the plugin library
//! `towsteer-builtin-strategies` (`plugins/builtin/`) exports the same [`STRATEGIES`] through the
//! plugin ABI.

mod lhs;
mod monte_carlo;
mod objectives;
mod sobol;

pub use lhs::LatinHypercube;
pub use monte_carlo::{ChachaRounds, MonteCarlo};
pub use objectives::{
    mean_effective, variation, InstabilitySpeed, MeanAndVariation, MeanEffective, Reliability,
    Variation,
};
pub use sobol::{Scramble, Sobol, SOBOL_MAX_DIMS};

use rand_chacha::rand_core::RngCore;

use crate::export::{Factory, ParameterDef, StrategyDef};

/// Every built-in strategy, in the order `towsteer plugins` lists them.
pub static STRATEGIES: &[StrategyDef] = &[
    StrategyDef {
        name: "monte-carlo",
        description: "Independent uniform points from a ChaCha stream seeded by the seed (portable, bit for bit on every platform).",
        parameters: &[ParameterDef {
            name: "rounds",
            default: Some("20"),
            description: "ChaCha rounds of the generator: 8, 12 or 20.",
        }],
        factory: Factory::Sampler(monte_carlo::create),
    },
    StrategyDef {
        name: "lhs",
        description: "Latin hypercube: each of the N strata of every dimension holds exactly one point; random permutations per dimension.",
        parameters: &[ParameterDef {
            name: "jitter",
            default: Some("true"),
            description: "true: a uniform random position within each stratum; false: the stratum centre.",
        }],
        factory: Factory::Sampler(lhs::create),
    },
    StrategyDef {
        name: "sobol",
        description: "Sobol low-discrepancy sequence (Joe-Kuo new-joe-kuo-6.21201 direction numbers, up to 21 dimensions), scrambled from the seed.",
        parameters: &[ParameterDef {
            name: "scramble",
            default: Some("shift"),
            description: "shift: random digital shift; lms: random linear matrix scramble and digital shift; none: the plain sequence from 0 (seed ignored).",
        }],
        factory: Factory::Sampler(sobol::create),
    },
    StrategyDef {
        name: "instability-speed",
        description: "The nominal instability speed min(flutter, divergence) in m/s, maximised; the samples are not used.",
        parameters: &[],
        factory: Factory::Objective(objectives::create_instability_speed),
    },
    StrategyDef {
        name: "mean-effective",
        description: "Mean effective instability speed f_eff (paper Eq. 22): the mean over the samples in m/s, maximised (the nominal value when there are no samples).",
        parameters: &[],
        factory: Factory::Objective(objectives::create_mean_effective),
    },
    StrategyDef {
        name: "variation",
        description: "Variation J (paper Eq. 24): the mean of |f(x + d_k) - f(x)| / f(x) over the samples, minimised (0 when there are no samples).",
        parameters: &[],
        factory: Factory::Objective(objectives::create_variation),
    },
    StrategyDef {
        name: "reliability",
        description: "Fraction of the samples whose instability speed is at least required_speed, maximised (the nominal alone when there are no samples).",
        parameters: &[ParameterDef {
            name: "required_speed",
            default: None,
            description: "Required instability speed in m/s, > 0 and at most the analysis ceiling v_max.",
        }],
        factory: Factory::Objective(objectives::create_reliability),
    },
    StrategyDef {
        name: "mean-and-variation",
        description: "Two values for Pareto fronts: f_eff (Eq. 22, maximised) and J (Eq. 24, minimised).",
        parameters: &[],
        factory: Factory::Objective(objectives::create_mean_and_variation),
    },
];

/// A uniform double in [0, 1) from the top 53 bits of one 64-bit output.
pub fn unit_f64(rng: &mut impl RngCore) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform integer in 0..bound (bound > 0), by rejection so that it is unbiased.
pub fn below(rng: &mut impl RngCore, bound: u64) -> u64 {
    let zone = u64::MAX - u64::MAX % bound;
    loop {
        let r = rng.next_u64();
        if r < zone {
            return r % bound;
        }
    }
}

/// Checks `out.len() == n * dims`.
fn check_len(strategy: &str, n: usize, dims: usize, out: &[f64]) -> Result<(), crate::PluginError> {
    if n.checked_mul(dims) != Some(out.len()) {
        return Err(crate::PluginError::Strategy {
            strategy: strategy.to_string(),
            message: format!(
                "output buffer holds {} values, expected n * dims = {n} * {dims}",
                out.len()
            ),
        });
    }
    Ok(())
}
