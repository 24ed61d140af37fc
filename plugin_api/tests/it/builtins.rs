//! The built-in strategies: Latin hypercube strata, the Sobol sequence against published values,
//! Monte Carlo, and the objectives of paper Eqs. 22-24 against hand-computed values.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha20Rng;
use towsteer_plugin_api::builtin::SOBOL_MAX_DIMS;
use towsteer_plugin_api::{Registry, Sense, StabilitySample};

fn points(name: &str, params: &[(&str, &str)], n: usize, d: usize, seed: u64) -> Vec<f64> {
    let s = Registry::with_builtins().sampler(name, params).unwrap();
    let mut out = vec![0.0; n * d];
    s.sample(n, d, seed, &mut out).unwrap();
    out
}

#[test]
fn lhs_hits_every_stratum_once_in_every_dimension() {
    for jitter in ["true", "false"] {
        for (n, d, seed) in [(1, 1, 0), (2, 3, 1), (10, 2, 2), (97, 5, 3), (1000, 2, 4)] {
            let p = points("lhs", &[("jitter", jitter)], n, d, seed);
            for j in 0..d {
                let mut hits = vec![0; n];
                for i in 0..n {
                    let x = p[i * d + j];
                    assert!((0.0..1.0).contains(&x), "{x}");
                    hits[(x * n as f64).floor() as usize] += 1;
                }
                assert!(
                    hits.iter().all(|&h| h == 1),
                    "n={n} d={d} dim {j}: {hits:?}"
                );
            }
        }
    }
}

#[test]
fn lhs_is_not_the_plain_grid() {
    let (n, d) = (50, 2);
    let p = points("lhs", &[("jitter", "false")], n, d, 7);
    // The plain grid (or its diagonal) would put point i in stratum i in every dimension.
    let on_diagonal = (0..n)
        .filter(|&i| (p[i * d] * n as f64).floor() == (p[i * d + 1] * n as f64).floor())
        .count();
    assert!(
        on_diagonal < 5,
        "{on_diagonal} of {n} points on the diagonal"
    );
    let sorted = (1..n).all(|i| p[i * d] > p[(i - 1) * d]);
    assert!(!sorted, "the first coordinate must be permuted");
    // Jitter moves points off the stratum centres; another seed gives another sample.
    let jittered = points("lhs", &[], n, d, 7);
    let centred = jittered
        .iter()
        .filter(|x| ((*x * n as f64).fract() - 0.5).abs() < 1e-12)
        .count();
    assert_eq!(centred, 0);
    assert_ne!(jittered, points("lhs", &[], n, d, 8));
    assert_eq!(jittered, points("lhs", &[], n, d, 7));
}

/// x * 2^30 of the unscrambled Sobol points at indices 1000, 4095 and 4999 in 21 dimensions.
/// Source: SciPy 1.17.1, `scipy.stats.qmc.Sobol(d=21, scramble=False, bits=30).random(5000)`,
/// an independent implementation of Joe and Kuo's new-joe-kuo-6.21201 direction numbers.
const SCIPY_POINTS: [(usize, [u64; 21]); 3] = [
    (
        1000,
        [
            235929600, 103809024, 556793856, 726663168, 300941312, 974127104, 49283072, 965738496,
            537919488, 74448896, 91226112, 273678336, 173015040, 412090368, 154140672, 397410304,
            772800512, 370147328, 1064304640, 779091968, 560988160,
        ],
    ),
    (
        4095,
        [
            262144, 1010565120, 358875136, 968097792, 1009516544, 84672512, 1019478016, 419692544,
            205783040, 264503296, 611581952, 345243648, 396099584, 558104576, 591659008, 447479808,
            66846720, 654049280, 873201664, 559677440, 242483200,
        ],
    ),
    (
        4999,
        [
            144048128, 749600768, 701366272, 241565696, 402522112, 858652672, 36306944, 1050542080,
            251527168, 324665344, 317063168, 684589056, 961413120, 995491840, 332791808, 368443392,
            650510336, 408289280, 605421568, 36831232, 117047296,
        ],
    ),
];

#[test]
fn unscrambled_sobol_matches_the_published_sequence() {
    // The first 8 points in 3-D: Joe and Kuo, "Notes on generating Sobol sequences" (2008),
    // Gray-code order from 0; the same table is printed by SciPy's qmc.Sobol(3, scramble=False).
    let expected: [[f64; 3]; 8] = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.5],
        [0.75, 0.25, 0.25],
        [0.25, 0.75, 0.75],
        [0.375, 0.375, 0.625],
        [0.875, 0.875, 0.125],
        [0.625, 0.125, 0.875],
        [0.125, 0.625, 0.375],
    ];
    let p = points("sobol", &[("scramble", "none")], 8, 3, 0);
    for (i, e) in expected.iter().enumerate() {
        assert_eq!(&p[i * 3..i * 3 + 3], e, "point {i}");
    }
    let n = 5000;
    let p = points("sobol", &[("scramble", "none")], n, SOBOL_MAX_DIMS, 99);
    for (i, e) in SCIPY_POINTS {
        for j in 0..SOBOL_MAX_DIMS {
            let x = p[i * SOBOL_MAX_DIMS + j];
            assert_eq!(
                x * (1u64 << 30) as f64,
                e[j] as f64,
                "point {i} dimension {}",
                j + 1
            );
        }
    }
}

#[test]
fn scrambled_sobol_keeps_one_point_per_dyadic_interval() {
    // The first 2^m points of a Sobol sequence, digitally shifted or matrix scrambled, still put
    // exactly one point in each interval [k, k + 1) / 2^m of every dimension.
    let m = 7;
    let n = 1 << m;
    for scramble in ["shift", "lms"] {
        let p = points("sobol", &[("scramble", scramble)], n, SOBOL_MAX_DIMS, 2024);
        for j in 0..SOBOL_MAX_DIMS {
            let mut hits = vec![0; n];
            for i in 0..n {
                hits[(p[i * SOBOL_MAX_DIMS + j] * n as f64).floor() as usize] += 1;
            }
            assert!(hits.iter().all(|&h| h == 1), "{scramble} dim {j}");
        }
        assert_ne!(p[0], 0.0, "scrambling moves the origin");
        assert_ne!(
            p,
            points("sobol", &[("scramble", scramble)], n, SOBOL_MAX_DIMS, 2025)
        );
    }
    let s = Registry::with_builtins().sampler("sobol", &[]).unwrap();
    let mut out = vec![0.0; 22];
    let e = s.sample(1, 22, 0, &mut out).unwrap_err().to_string();
    assert_eq!(
        e,
        "strategy 'sobol': dims = 22 exceeds the 21 dimensions of the built-in Joe-Kuo direction numbers"
    );
}

#[test]
fn monte_carlo_is_the_seeded_chacha_stream() {
    let p = points("monte-carlo", &[], 4, 2, 77);
    let mut rng = ChaCha20Rng::seed_from_u64(77);
    for x in &p {
        let expected = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        assert_eq!(*x, expected);
    }
    assert_ne!(p, points("monte-carlo", &[("rounds", "8")], 4, 2, 77));
    // Mean of 20 000 uniforms: 0.5 within 5 standard errors (5 * 0.2887 / sqrt(20000)).
    let p = points("monte-carlo", &[("rounds", "12")], 10_000, 2, 1);
    let mean = p.iter().sum::<f64>() / p.len() as f64;
    assert!(
        (mean - 0.5).abs() < 5.0 * 0.2887 / (p.len() as f64).sqrt(),
        "{mean}"
    );
}

fn evaluate(
    name: &str,
    params: &[(&str, &str)],
    nominal: f64,
    samples: &[StabilitySample],
) -> Vec<f64> {
    let o = Registry::with_builtins().objective(name, params).unwrap();
    let mut out = vec![0.0; o.values().len()];
    o.evaluate(
        &StabilitySample::new(Some(nominal), None, 150.0),
        samples,
        &mut out,
    )
    .unwrap();
    out
}

#[test]
fn objectives_give_the_hand_computed_values() {
    let s = |v: f64| StabilitySample::new(Some(v), None, 150.0);
    let samples = [s(38.0), s(42.0), s(41.0), s(39.0)];
    // f_eff = (38 + 42 + 41 + 39) / 4 = 40 (Eq. 22).
    assert_eq!(evaluate("mean-effective", &[], 40.0, &samples), [40.0]);
    // J = (2 + 2 + 1 + 1) / 40 / 4 = 0.0375 (Eq. 24).
    let j = evaluate("variation", &[], 40.0, &samples)[0];
    assert!((j - 0.0375).abs() < 1e-15, "{j}");
    assert_eq!(evaluate("instability-speed", &[], 40.0, &samples), [40.0]);
    // Speeds >= 40: 42 and 41, so 2 of 4.
    assert_eq!(
        evaluate("reliability", &[("required_speed", "40")], 40.0, &samples),
        [0.5]
    );
    assert_eq!(evaluate("mean-and-variation", &[], 40.0, &samples)[0], 40.0);
    // Without samples: the nominal value, no variation.
    assert_eq!(evaluate("mean-effective", &[], 40.0, &[]), [40.0]);
    assert_eq!(evaluate("variation", &[], 40.0, &[]), [0.0]);
    let reg = Registry::with_builtins();
    let senses: Vec<Sense> = reg
        .objective("mean-and-variation", &[])
        .unwrap()
        .values()
        .into_iter()
        .map(|(_, s)| s)
        .collect();
    assert_eq!(senses, [Sense::Maximise, Sense::Minimise]);
}

#[test]
fn reliability_counts_censored_samples_and_refuses_ambiguous_ones() {
    // No instability below 60 m/s: reliable for a required 50 m/s, unknown for 70 m/s.
    let censored = StabilitySample::new(None, None, 60.0);
    let unstable = StabilitySample::new(Some(45.0), Some(55.0), 60.0);
    let nominal = StabilitySample::new(Some(50.0), None, 60.0);
    let reg = Registry::with_builtins();
    let o = reg
        .objective("reliability", &[("required_speed", "50")])
        .unwrap();
    let mut v = [0.0];
    o.evaluate(&nominal, &[censored, unstable], &mut v).unwrap();
    assert_eq!(v, [0.5]);
    let o = reg
        .objective("reliability", &[("required_speed", "70")])
        .unwrap();
    let e = o
        .evaluate(&nominal, &[censored], &mut v)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("required_speed = 70 m/s is above the analysis ceiling v_max = 60 m/s"),
        "{e}"
    );
    let e = reg
        .objective("reliability", &[("required_speed", "-1")])
        .err()
        .expect("an error")
        .to_string();
    assert!(e.contains("required_speed=-1 must be a speed > 0"), "{e}");
    let bad = StabilitySample {
        instability_speed: f64::NAN,
        ..nominal
    };
    let e = reg
        .objective("mean-effective", &[])
        .unwrap()
        .evaluate(&nominal, &[nominal, bad], &mut v)
        .unwrap_err()
        .to_string();
    assert!(e.contains("sample 1 has instability speed NaN"), "{e}");
    let mut two = [0.0; 2];
    let e = reg
        .objective("variation", &[])
        .unwrap()
        .evaluate(&nominal, &[], &mut two)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("output buffer holds 2 values, expected 1"),
        "{e}"
    );
}
