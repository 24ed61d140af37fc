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

/// The largest KKT residual (primal, dual, relative gap) at which an `AlmostSolved` answer is
/// still used. Clarabel's full accuracy is 1e-8 on each; its reduced accuracy stops at about
/// 1e-4, too loose for projections the tests check to 1e-6. Between 1e-8 and 1e-6 the answer
/// is used and the report says so with the residuals.
pub(crate) const ACCEPTED_RESIDUAL: f64 = 1e-6;

/// The KKT residuals of a finished solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Residuals {
    pub primal: f64,
    pub dual: f64,
    pub gap: f64,
}

impl Residuals {
    /// Whether every residual is at most `bound` (a NaN residual is not).
    fn within(&self, bound: f64) -> bool {
        self.primal <= bound && self.dual <= bound && self.gap <= bound
    }
}

/// What a termination status means here: `Ok(None)` for `Solved`; for `AlmostSolved`, the KKT
/// residuals decide: `Ok(Some(warning))` (naming the status and the residuals) when every one is
/// below [`ACCEPTED_RESIDUAL`], an error otherwise; `Err` naming the status for everything
/// else: (almost) primal or dual infeasible (a certificate, not a solution), `MaxIterations`,
/// `MaxTime`, `NumericalError`, `InsufficientProgress`.
pub(crate) fn classify(
    problem: &'static str,
    status: SolverStatus,
    residuals: Residuals,
) -> Result<Option<String>, LpError> {
    let Residuals { primal, dual, gap } = residuals;
    match status {
        SolverStatus::Solved => Ok(None),
        SolverStatus::AlmostSolved if residuals.within(ACCEPTED_RESIDUAL) => Ok(Some(format!(
            "Clarabel solved the {problem} problem only to reduced accuracy (status AlmostSolved); \
             used because its KKT residuals are below {ACCEPTED_RESIDUAL:e}: primal {primal:.1e}, \
             dual {dual:.1e}, relative gap {gap:.1e}"
        ))),
        other => Err(LpError::SolverStatus {
            problem,
            status: format!(
                "{other:?} (KKT residuals: primal {primal:.1e}, dual {dual:.1e}, relative gap {gap:.1e})"
            ),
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
        let info = &solver.info;
        let residuals = Residuals {
            primal: info.res_primal,
            dual: info.res_dual,
            gap: info.gap_rel,
        };
        let warning = classify(problem, sol.status, residuals)?;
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
        let tight = Residuals {
            primal: 1e-9,
            dual: 2e-7,
            gap: 1e-10,
        };
        let loose = Residuals {
            dual: 3e-5,
            ..tight
        };
        assert_eq!(classify("p", SolverStatus::Solved, tight), Ok(None));
        let w = classify("p", SolverStatus::AlmostSolved, tight)
            .unwrap()
            .unwrap();
        assert!(
            w.contains("AlmostSolved") && w.contains("reduced accuracy") && w.contains("2.0e-7"),
            "{w}"
        );
        // The residuals decide: reduced accuracy beyond the bound (or NaN) is an error.
        let e = classify("p", SolverStatus::AlmostSolved, loose).unwrap_err();
        assert!(e.to_string().contains("AlmostSolved") && e.to_string().contains("3.0e-5"));
        let nan = Residuals {
            gap: f64::NAN,
            ..tight
        };
        assert!(classify("p", SolverStatus::AlmostSolved, nan).is_err());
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
            let e = classify("p", status, tight).unwrap_err().to_string();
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
