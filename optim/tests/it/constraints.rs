//! Constraints handled feasibility-first (Deb 2000) in differential evolution and by
//! constrained domination in GDE3, on problems whose constrained optima are known in closed
//! form, and the plate's steering-radius constraint (docs/model.md section 3).

use towsteer_core::structure::laminate::min_steering_radius_of;
use towsteer_core::Design;
use towsteer_optim::de::{self, DeOptions};
use towsteer_optim::pareto::{self, ParetoOptions};
use towsteer_optim::problem::{MinRadius, Problem};
use towsteer_optim::OptimError;
use towsteer_plugin_api::Sense;

/// Minimise the objectives `f` over [0, 1]^2 subject to x0 + x1 >= 1.
struct HalfPlane {
    bounds: Vec<(f64, f64)>,
    f: fn(&[f64]) -> Vec<f64>,
    senses: Vec<Sense>,
}

impl Problem for HalfPlane {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }
    fn objectives(&self) -> Vec<(String, Sense)> {
        self.senses.iter().map(|&s| ("f".to_string(), s)).collect()
    }
    fn evaluate(&self, xs: &[Vec<f64>]) -> Result<Vec<Option<Vec<f64>>>, OptimError> {
        Ok(xs.iter().map(|x| Some((self.f)(x))).collect())
    }
    fn violation(&self, x: &[f64]) -> f64 {
        (1.0 - x[0] - x[1]).max(0.0)
    }
}

/// min x0^2 + x1^2 s.t. x0 + x1 >= 1: the unconstrained minimum (0, 0) is infeasible, the
/// constrained one is (1/2, 1/2) on the boundary, value 1/2.
#[test]
fn de_finds_the_constrained_minimum_on_the_boundary() {
    let p = HalfPlane {
        bounds: vec![(0.0, 1.0); 2],
        f: |x| vec![x[0] * x[0] + x[1] * x[1]],
        senses: vec![Sense::Minimise],
    };
    let options = DeOptions {
        population: 20,
        generations: 150,
        seed: 3,
        ..DeOptions::default()
    };
    let r = de::run(&p, &options, None, &mut |_, _, _| true).unwrap();
    assert_eq!(r.violation, 0.0, "{:?}", r.x);
    assert!((r.value - 0.5).abs() < 1e-6, "{r:?}");
    assert!(
        (r.x[0] - 0.5).abs() < 1e-3 && (r.x[1] - 0.5).abs() < 1e-3,
        "{:?}",
        r.x
    );
    assert!(
        r.x[0] + r.x[1] >= 1.0 && r.x[0] + r.x[1] < 1.0 + 1e-6,
        "on the boundary"
    );
}

/// Minimise (x0, x1) s.t. x0 + x1 >= 1: every unconstrained point is weakly dominated by
/// (0, 0); the constrained front is the segment x0 + x1 = 1.
#[test]
fn gde3_front_is_feasible_and_on_the_constraint() {
    let p = HalfPlane {
        bounds: vec![(0.0, 1.0); 2],
        f: |x| vec![x[0], x[1]],
        senses: vec![Sense::Minimise, Sense::Minimise],
    };
    let options = ParetoOptions {
        population: 24,
        generations: 80,
        seed: 4,
        ..ParetoOptions::default()
    };
    let r = pareto::run(&p, &options, None, &mut |_, _, _| true).unwrap();
    assert!(r.front.len() >= 10, "{} points", r.front.len());
    let mut gap = 0.0;
    for q in &r.front {
        let s = q.x[0] + q.x[1];
        assert!(s >= 1.0, "infeasible front point {:?}", q.x);
        assert!(s < 1.05, "front point {:?} far off the boundary", q.x);
        gap += (s - 1.0) / r.front.len() as f64;
    }
    assert!(gap < 1e-2, "mean distance {gap} from the boundary");
}

#[test]
fn the_steering_radius_constraint_measures_its_violation() {
    let c = MinRadius::new(0.4, 0.3048).unwrap();
    // The C1 optimum: 0.228 m, a relative violation 1 - 0.228 / 0.4.
    let tight = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    let r = min_steering_radius_of(&tight, 0.3048).unwrap();
    assert!((c.violation(&tight) - (1.0 - r / 0.4)).abs() < 1e-15);
    // Straight fibres always meet it.
    assert_eq!(c.violation(&Design::c1()), 0.0);
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = MinRadius::new(bad, 0.3048).unwrap_err().to_string();
        assert!(e.contains("min-radius"), "{e}");
    }
}
