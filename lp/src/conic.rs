//! A thin wrapper over Clarabel: builds the solver, runs it and turns its termination status
//! into a value (solved, solved with a warning) or an error naming the status.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use crate::error::LpError;

/// A conic problem in Clarabel's standard form: minimise 1/2 x^T P x + q^T x subject to
/// A x + s = b, s in the product of `cones`. Matrices are given as (row, column, value) triplets;
/// P by its upper triangle.
#[derive(Debug, Clone)]
pub(crate) struct ConicProblem {
    pub n: usize,
    pub p: Vec<(usize, usize, f64)>,
    pub q: Vec<f64>,
    pub a: Vec<(usize, usize, f64)>,
    pub b: Vec<f64>,
    pub cones: Vec<SupportedConeT<f64>>,
}

/// Primal x and dual z of a solved problem, with any warning.
#[derive(Debug, Clone)]
pub(crate) struct ConicSolution {
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    pub warning: Option<String>,
}

fn csc(m: usize, n: usize, t: &[(usize, usize, f64)]) -> CscMatrix<f64> {
    let (i, (j, v)): (Vec<usize>, (Vec<usize>, Vec<f64>)) =
        t.iter().map(|&(i, j, v)| (i, (j, v))).unzip();
    CscMatrix::new_from_triplets(m, n, i, j, v)
}

/// What a termination status means here: `Ok(None)` solved, `Ok(Some(warning))` solved to
/// reduced accuracy, `Err` no usable solution.
pub(crate) fn classify(
    problem: &'static str,
    status: SolverStatus,
) -> Result<Option<String>, LpError> {
    match status {
        SolverStatus::Solved => Ok(None),
        SolverStatus::AlmostSolved => Ok(Some(format!(
            "Clarabel solved the {problem} problem only to reduced accuracy (status AlmostSolved)"
        ))),
        other => Err(LpError::SolverStatus {
            problem,
            status: format!("{other:?}"),
        }),
    }
}

impl ConicProblem {
    /// Solves the problem; `problem` names it in messages.
    pub fn solve(&self, problem: &'static str) -> Result<ConicSolution, LpError> {
        let m = self.b.len();
        let p = csc(self.n, self.n, &self.p);
        let a = csc(m, self.n, &self.a);
        let settings = DefaultSettings {
            verbose: false,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&p, &self.q, &a, &self.b, &self.cones, settings)
            .map_err(|e| LpError::SolverSetup {
                problem,
                message: e.to_string(),
            })?;
        solver.solve();
        let sol = &solver.solution;
        let warning = classify(problem, sol.status)?;
        Ok(ConicSolution {
            x: sol.x.clone(),
            z: sol.z.clone(),
            warning,
        })
    }
}
