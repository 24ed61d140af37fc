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

/// What a termination status means here: `Ok(None)` for `Solved`; `Ok(Some(warning))` for
/// `AlmostSolved` (a solution to reduced accuracy, used with a warning that says so); `Err`
/// naming the status for everything else: (almost) primal or dual infeasible (a certificate,
/// not a solution), `MaxIterations`, `MaxTime`, `NumericalError`, `InsufficientProgress`.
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
        // Clarabel's PSD cone calls the Fortran-ABI routines of towsteer-lapack.
        towsteer_lapack::link();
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statuses_are_values_warnings_or_errors_naming_the_status() {
        assert_eq!(classify("p", SolverStatus::Solved), Ok(None));
        let w = classify("p", SolverStatus::AlmostSolved).unwrap().unwrap();
        assert!(
            w.contains("AlmostSolved") && w.contains("reduced accuracy"),
            "{w}"
        );
        for (status, name) in [
            (SolverStatus::PrimalInfeasible, "PrimalInfeasible"),
            (
                SolverStatus::AlmostPrimalInfeasible,
                "AlmostPrimalInfeasible",
            ),
            (SolverStatus::DualInfeasible, "DualInfeasible"),
            (SolverStatus::MaxIterations, "MaxIterations"),
            (SolverStatus::NumericalError, "NumericalError"),
            (SolverStatus::InsufficientProgress, "InsufficientProgress"),
        ] {
            let e = classify("p", status).unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
        }
    }

    #[test]
    fn an_infeasible_problem_is_an_error_naming_the_status() {
        // x >= 1 and x <= 0: s = b - A x >= 0 with rows -x <= -1, x <= 0.
        let prob = ConicProblem {
            n: 1,
            p: vec![],
            q: vec![1.0],
            a: vec![(0, 0, -1.0), (1, 0, 1.0)],
            b: vec![-1.0, 0.0],
            cones: vec![SupportedConeT::NonnegativeConeT(2)],
        };
        let e = prob.solve("test").unwrap_err().to_string();
        assert!(e.contains("PrimalInfeasible") && e.contains("test"), "{e}");
    }
}
