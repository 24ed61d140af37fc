//! The optimum of the relaxation: station lamination parameters that maximise the instability
//! speed, by sequential convex programming: a local optimum (the iteration climbs from its
//! start), so an estimate of what the lamination parameters reach, not a bound.
//!
//! Each iteration linearises the flutter and divergence speeds at the current point x (their
//! gradients from [`crate::stations`]) and solves, with Clarabel,
//!
//! ```text
//!     maximise t  over (d, t)
//!     subject to t <= V_f(x) + g_f . d,  t <= V_d(x) + g_d . d   (the speeds below the ceiling),
//!                |d_i| <= r                                    (trust region),
//!                T(zeta_k + d_k) >= 0 for every station k      (the region, exactly).
//! ```
//!
//! The step is taken when the true instability speed (the core's full analysis) increases; the
//! radius r grows when the linear model predicted the gain well and shrinks when it did not.
//! Every iterate is feasible, and the speeds never decrease.

use clarabel::solver::SupportedConeT;
use serde::{Deserialize, Serialize};
use towsteer_core::structure::laminate::LaminationParameters;
use towsteer_optim::study::{Progress, Silent};

use crate::conic::ConicProblem;
use crate::error::LpError;
use crate::region::{contains, from_array, project, push_region_cone, to_array};
use crate::stations::{Evaluation, StationModel};

/// Options of the sequential convex programme.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScpOptions {
    /// Initial trust-region radius (lamination-parameter units, infinity norm).
    pub initial_radius: f64,
    /// Largest radius.
    pub max_radius: f64,
    /// The iteration stops when the radius falls below this.
    pub min_radius: f64,
    /// The iteration stops when the predicted gain is below this (m/s).
    pub tolerance: f64,
    /// Most iterations (subproblems solved).
    pub max_iterations: usize,
}

impl Default for ScpOptions {
    fn default() -> Self {
        Self {
            initial_radius: 0.1,
            max_radius: 0.5,
            min_radius: 1e-4,
            tolerance: 1e-4,
            max_iterations: 60,
        }
    }
}

impl ScpOptions {
    /// Rejects radii that are not positive and ordered, a negative tolerance and zero iterations.
    pub fn validate(&self) -> Result<(), LpError> {
        let positive = |name, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(LpError::Option {
                    name,
                    expected: "positive and finite",
                    value: v,
                })
            }
        };
        positive("initial_radius", self.initial_radius)?;
        positive("max_radius", self.max_radius)?;
        positive("min_radius", self.min_radius)?;
        if !(self.min_radius <= self.initial_radius && self.initial_radius <= self.max_radius) {
            return Err(LpError::Option {
                name: "initial_radius",
                expected: "between min_radius and max_radius",
                value: self.initial_radius,
            });
        }
        if !(self.tolerance >= 0.0 && self.tolerance.is_finite()) {
            return Err(LpError::Option {
                name: "tolerance",
                expected: "nonnegative and finite",
                value: self.tolerance,
            });
        }
        if self.max_iterations == 0 {
            return Err(LpError::Option {
                name: "max_iterations",
                expected: "at least 1",
                value: 0.0,
            });
        }
        Ok(())
    }
}

/// The continuous optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContinuousOptimum {
    /// Lamination parameters per station, root to tip.
    pub stations: Vec<[f64; 4]>,
    /// Instability speed (m/s); the ceiling when neither flutter nor divergence is below it.
    pub instability_speed: f64,
    /// Flutter speed (m/s), `None` above the ceiling.
    pub flutter_speed: Option<f64>,
    /// Divergence speed (m/s), `None` above the ceiling.
    pub divergence_speed: Option<f64>,
    /// Instability speed of the starting point (m/s).
    pub start_speed: f64,
    /// Subproblems solved.
    pub iterations: usize,
    /// Full analyses (with gradients).
    pub evaluations: usize,
    /// Why the iteration stopped.
    pub stop: String,
    /// Warnings (projections of the start, reduced-accuracy solves).
    pub warnings: Vec<String>,
}

fn speed(model: &StationModel, ev: &Evaluation) -> f64 {
    ev.instability_speed().unwrap_or(model.settings().v_max)
}

/// Maximises the instability speed of `model` from `start` (one set of lamination parameters
/// per station; points outside the region are first projected onto it).
pub fn maximise_instability_speed(
    model: &StationModel,
    start: &[LaminationParameters],
    opts: &ScpOptions,
) -> Result<ContinuousOptimum, LpError> {
    maximise_instability_speed_observed(model, start, opts, &Silent)
}

/// [`maximise_instability_speed`], telling `progress` about its iterations (a run of at most
/// `opts.max_iterations` steps).
pub fn maximise_instability_speed_observed(
    model: &StationModel,
    start: &[LaminationParameters],
    opts: &ScpOptions,
    progress: &dyn Progress,
) -> Result<ContinuousOptimum, LpError> {
    progress.start("relaxation", opts.max_iterations);
    let out = climb(model, start, opts, progress);
    progress.finish();
    out
}

fn climb(
    model: &StationModel,
    start: &[LaminationParameters],
    opts: &ScpOptions,
    progress: &dyn Progress,
) -> Result<ContinuousOptimum, LpError> {
    opts.validate()?;
    let mut warnings = Vec::new();
    let mut x = Vec::with_capacity(start.len());
    for (k, p) in start.iter().enumerate() {
        if contains(p, 1e-9) {
            x.push(*p);
        } else {
            let pr = project(p)?;
            warnings.push(format!(
                "the start of station {k} was outside the feasible region and was projected onto it"
            ));
            warnings.extend(pr.warning);
            x.push(pr.point);
        }
    }
    let mut ev = model.evaluate(&x)?;
    let mut evaluations = 1;
    let start_speed = speed(model, &ev);
    let mut r = opts.initial_radius;
    let mut iterations = 0;
    let stop;
    loop {
        let current = speed(model, &ev);
        if ev.instability_speed().is_none() {
            stop = "no flutter or divergence below the analysis ceiling".to_string();
            break;
        }
        if iterations >= opts.max_iterations {
            stop = format!("iteration limit ({})", opts.max_iterations);
            break;
        }
        if r < opts.min_radius {
            stop = format!("trust region below {}", opts.min_radius);
            break;
        }
        iterations += 1;
        progress.advance(iterations);
        let (step, predicted) = subproblem(model, &x, &ev, r, &mut warnings)?;
        if predicted - current < opts.tolerance {
            stop = format!(
                "predicted gain {:.2e} m/s below the tolerance",
                predicted - current
            );
            break;
        }
        let trial: Vec<LaminationParameters> = x
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let z = to_array(p);
                from_array(std::array::from_fn(|j| z[j] + step[4 * k + j]))
            })
            .collect();
        let trial_ev = model.evaluate(&trial)?;
        evaluations += 1;
        let actual = speed(model, &trial_ev) - current;
        let ratio = actual / (predicted - current);
        if actual > 0.0 {
            x = trial;
            ev = trial_ev;
        }
        if actual <= 0.0 || ratio < 0.25 {
            r *= 0.5;
        } else if ratio > 0.75 {
            let at_boundary = step.iter().any(|d| d.abs() > 0.99 * r);
            if at_boundary {
                r = (2.0 * r).min(opts.max_radius);
            }
        }
    }
    warnings.dedup();
    Ok(ContinuousOptimum {
        stations: x.iter().map(to_array).collect(),
        instability_speed: speed(model, &ev),
        flutter_speed: ev.result.flutter.map(|f| f.speed),
        divergence_speed: ev.result.divergence_speed,
        start_speed,
        iterations,
        evaluations,
        stop,
        warnings,
    })
}

/// The trust-region subproblem at x: the step d and the predicted instability speed t.
fn subproblem(
    model: &StationModel,
    x: &[LaminationParameters],
    ev: &Evaluation,
    r: f64,
    warnings: &mut Vec<String>,
) -> Result<(Vec<f64>, f64), LpError> {
    let nv = model.variables();
    let t = nv; // index of t
    let mut prob = ConicProblem {
        n: nv + 1,
        p: Vec::new(),
        q: (0..=nv).map(|i| if i == t { -1.0 } else { 0.0 }).collect(),
        a: Vec::new(),
        b: Vec::new(),
        cones: Vec::new(),
    };
    // t - g . d <= V for each linearised speed.
    let mut linear = Vec::new();
    if let (Some(f), Some(g)) = (ev.result.flutter, &ev.flutter_gradient) {
        linear.push((f.speed, g));
    }
    if let (Some(v), Some(g)) = (ev.result.divergence_speed, &ev.divergence_gradient) {
        linear.push((v, g));
    }
    for (v, g) in linear {
        let row = prob.b.len();
        for (i, gi) in g.iter().enumerate() {
            if *gi != 0.0 {
                prob.a.push((row, i, -gi));
            }
        }
        prob.a.push((row, t, 1.0));
        prob.b.push(v);
    }
    for i in 0..nv {
        for sign in [1.0, -1.0] {
            let row = prob.b.len();
            prob.a.push((row, i, sign));
            prob.b.push(r);
        }
    }
    prob.cones
        .push(SupportedConeT::NonnegativeConeT(prob.b.len()));
    for (k, p) in x.iter().enumerate() {
        push_region_cone(&mut prob, 4 * k, p);
    }
    let sol = prob.solve("trust-region subproblem")?;
    warnings.extend(sol.warning);
    let predicted = sol.x[t];
    Ok((sol.x[..nv].to_vec(), predicted))
}
