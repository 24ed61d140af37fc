//! One eigenpair of the full quadratic eigenproblem at a given speed, for the callers outside the
//! search that need the vectors of a root the search reports (the design sensitivities of
//! `crate::sensitivity`).

use super::eigenpair::{Eigenpair, C64};
use super::qep::{Qep, Workspace};
use crate::error::NumericalError;
use crate::system::ModalSystem;

/// The root of the full quadratic eigenproblem Q(lambda) = lambda^2 I + lambda rho V Bt +
/// rho V^2 Ct + Omega^2 of `sys` at speed `v` that two-sided Rayleigh-quotient iteration reaches
/// from `sigma`, with its right and left eigenvectors (modal coordinates, unit norm; y^H Q = 0)
/// and dlambda/dV. Started from the vector of ones on both sides, so `sigma` must be much nearer
/// the wanted root than any other, as a reported flutter point (speed and frequency) or a root
/// of a dense solve is. The iteration is repeated once from its own result, so that the vectors
/// belong to the converged eigenvalue (not to the previous shift) and dlambda/dV, and any
/// derivative taken with them, is exact to round-off.
///
/// ```
/// use num_complex::Complex64;
/// use towsteer_core::{stability, Design, PlateModel, Settings};
/// let model = PlateModel::new(Settings::default()).unwrap();
/// let modal = model.modal(&Design::c1()).unwrap();
/// let f = model.analyse(&Design::c1()).unwrap().flutter.unwrap();
/// let sigma = Complex64::new(0.0, std::f64::consts::TAU * f.frequency_hz);
/// let p = stability::eigenpair_near(&modal, f.speed, sigma).unwrap();
/// assert!(p.lambda.re.abs() < 1e-8 * p.lambda.norm()); // on the boundary at the flutter speed
/// assert!(p.dlambda.re > 0.0); // and crossing it from below
/// ```
pub fn eigenpair_near(sys: &ModalSystem, v: f64, sigma: C64) -> Result<Eigenpair, NumericalError> {
    let qep = Qep::new(sys, sys.n, 1e-6);
    let mut ws = Workspace::new(sys.n);
    let first = qep.born(v, sigma, &mut ws)?;
    qep.eigenpair(v, first.lambda, first.x, first.y, &mut ws)
}
