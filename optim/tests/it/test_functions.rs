//! Differential evolution and GDE3 on standard test functions with known optima.

use towsteer_optim::de::{self, BoundHandling, DeOptions, DeStrategy};
use towsteer_optim::pareto::{self, hypervolume_2d, ParetoOptions};
use towsteer_optim::problem::{FnProblem, Problem};
use towsteer_optim::{OptimError, Optimiser};
use towsteer_plugin_api::Sense;

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
            .sum::<f64>()
}

fn minimise(f: fn(&[f64]) -> f64, bound: f64, d: usize, options: DeOptions) -> de::DeResult {
    let p = FnProblem::new(vec![(-bound, bound); d], f);
    options.optimise(&p, None, &mut |_, _, _| true).unwrap()
}

/// Rosenbrock, minimum 0 at (1, ..., 1): jDE reaches f < 1e-8 and |x - 1| < 1e-3 in 2, 5 and
/// 10 dimensions.
#[test]
fn jde_finds_the_rosenbrock_minimum() {
    for (d, gens) in [(2, 300), (5, 1500), (10, 4000)] {
        let r = minimise(
            rosenbrock,
            5.0,
            d,
            DeOptions {
                population: 10 * d.max(4),
                generations: gens,
                jde: true,
                seed: 7,
                ..DeOptions::default()
            },
        );
        assert!(r.value < 1e-8, "d = {d}: f = {:e}", r.value);
        for v in &r.x {
            assert!((v - 1.0).abs() < 1e-3, "d = {d}: x = {:?}", r.x);
        }
    }
}

/// Rastrigin, minimum 0 at the origin among ~10^d local minima: jDE reaches f < 1e-8 in 2, 5
/// and 10 dimensions; plain rand/1/bin with CR = 0 (separable search) also does in 5.
#[test]
fn jde_finds_the_rastrigin_minimum() {
    for (d, gens) in [(2, 300), (5, 1000), (10, 2500)] {
        let r = minimise(
            rastrigin,
            5.12,
            d,
            DeOptions {
                population: 10 * d.max(4),
                generations: gens,
                jde: true,
                seed: 3,
                ..DeOptions::default()
            },
        );
        assert!(r.value < 1e-8, "d = {d}: f = {:e} at {:?}", r.value, r.x);
    }
    let r = minimise(
        rastrigin,
        5.12,
        5,
        DeOptions {
            population: 50,
            generations: 1000,
            f: 0.5,
            cr: 0.0,
            seed: 3,
            ..DeOptions::default()
        },
    );
    assert!(r.value < 1e-8, "rand/1/bin CR = 0: f = {:e}", r.value);
}

/// best/1/bin and random bound handling work too, and every point stays in the box.
#[test]
fn best1bin_and_random_bounds_stay_in_the_box() {
    let inside = |x: &[f64]| {
        assert!(
            x.iter().all(|v| (-2.0..=2.0).contains(v)),
            "{x:?} left the box"
        );
        (x[0] - 1.9).powi(2) + (x[1] + 1.9).powi(2)
    };
    let p = FnProblem::new(vec![(-2.0, 2.0); 2], inside);
    for bounds in [BoundHandling::Reflect, BoundHandling::Random] {
        let options = DeOptions {
            strategy: DeStrategy::Best1Bin,
            bounds,
            population: 12,
            generations: 150,
            ..DeOptions::default()
        };
        let r = de::run(&p, &options, None, &mut |_, _, _| true).unwrap();
        assert!(r.value < 1e-10, "{bounds:?}: {}", r.value);
        assert_eq!(r.evaluations, 12 * 151);
        // The best value never gets worse.
        assert!(r.history.windows(2).all(|w| w[1] <= w[0]));
    }
}

/// Bad options are named.
#[test]
fn bad_options_are_rejected_by_name() {
    let p = FnProblem::new(vec![(-1.0, 1.0)], |x: &[f64]| x[0] * x[0]);
    let run = |o: DeOptions| {
        de::run(&p, &o, None, &mut |_, _, _| true)
            .unwrap_err()
            .to_string()
    };
    assert!(run(DeOptions {
        population: 3,
        ..DeOptions::default()
    })
    .contains("population = 3"));
    assert!(run(DeOptions {
        f: 0.0,
        ..DeOptions::default()
    })
    .contains("F = 0"));
    assert!(run(DeOptions {
        cr: 1.5,
        ..DeOptions::default()
    })
    .contains("CR = 1.5"));
    let e = pareto::run(
        &p,
        &ParetoOptions {
            population: 2,
            ..ParetoOptions::default()
        },
        None,
        &mut |_, _, _| true,
    )
    .unwrap_err();
    assert!(matches!(
        e,
        OptimError::Option {
            field: "population",
            ..
        }
    ));
}

/// ZDT1 (Zitzler, Deb & Thiele 2000), 6 variables in [0, 1]: the Pareto front is
/// f2 = 1 - sqrt(f1), hypervolume 2/3 with respect to (1, 1). GDE3 gets within 2 % of it, and
/// its front is mutually non-dominated and close to the analytic curve.
struct Zdt1;

impl Problem for Zdt1 {
    fn bounds(&self) -> &[(f64, f64)] {
        &[(0.0, 1.0); 6]
    }
    fn objectives(&self) -> Vec<(String, Sense)> {
        vec![
            ("f1".into(), Sense::Minimise),
            ("f2".into(), Sense::Minimise),
        ]
    }
    fn evaluate(&self, xs: &[Vec<f64>]) -> Result<Vec<Option<Vec<f64>>>, OptimError> {
        Ok(xs
            .iter()
            .map(|x| {
                let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64;
                let f1 = x[0];
                Some(vec![f1, g * (1.0 - (f1 / g).sqrt())])
            })
            .collect())
    }
}

#[test]
fn gde3_finds_the_zdt1_front() {
    let options = ParetoOptions {
        population: 60,
        generations: 250,
        f: 0.5,
        cr: 0.2,
        seed: 11,
    };
    let r = options.optimise(&Zdt1, None, &mut |_, _, _| true).unwrap();
    let pts: Vec<[f64; 2]> = r.front.iter().map(|p| [p.values[0], p.values[1]]).collect();
    let hv = hypervolume_2d(&pts, [1.0, 1.0]);
    assert!(hv > 0.98 * 2.0 / 3.0 && hv <= 2.0 / 3.0, "hypervolume {hv}");
    for p in &pts {
        assert!(
            (p[1] - (1.0 - p[0].sqrt())).abs() < 0.02,
            "{p:?} off the front"
        );
    }
    for a in &pts {
        for b in &pts {
            assert!(!pareto::dominates(a, b));
        }
    }
    assert_eq!(r.evaluations, 60 * 251);
}

/// Hypervolume: a staircase computed by hand, order independence, points beyond the reference.
#[test]
fn hypervolume_of_a_staircase() {
    let pts = [[3.0, 1.0], [1.0, 3.0], [2.0, 2.0], [5.0, 0.0]];
    // Reference (4, 4): strips x in [1,2): height 1; [2,3): 2; [3,4): 3 -> 6.
    assert_eq!(hypervolume_2d(&pts, [4.0, 4.0]), 6.0);
    let mut rev = pts;
    rev.reverse();
    assert_eq!(hypervolume_2d(&rev, [4.0, 4.0]), 6.0);
    assert_eq!(hypervolume_2d(&[[5.0, 5.0]], [4.0, 4.0]), 0.0);
    // A dominated point adds nothing.
    assert_eq!(hypervolume_2d(&[[1.0, 1.0], [2.0, 2.0]], [3.0, 3.0]), 4.0);
}

/// GDE3 interrupted after 5 generations and resumed from its checkpoint ends with exactly the
/// uninterrupted result.
#[test]
fn gde3_resumes_exactly() {
    let options = ParetoOptions {
        population: 20,
        generations: 12,
        seed: 5,
        ..ParetoOptions::default()
    };
    let dir = std::env::temp_dir().join(format!("towsteer-gde3-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("pareto.json");
    let ck = de::Checkpointing {
        path: &path,
        resume: true,
        fingerprint: "zdt1",
    };
    let whole = pareto::run(&Zdt1, &options, None, &mut |_, _, _| true).unwrap();
    let part = pareto::run(&Zdt1, &options, Some(ck), &mut |g, _, _| g < 5).unwrap();
    assert_eq!((part.generations, part.finished), (5, false));
    let resumed = pareto::run(&Zdt1, &options, Some(ck), &mut |_, _, _| true).unwrap();
    assert_eq!(resumed, whole);
    std::fs::remove_dir_all(&dir).unwrap();
}
