//! Divergence: the lowest V with det(Omega^2 + rho V^2 Ct) = 0, from one eigen solve.

use super::qep::{grown, Workspace};
use super::C64;
use crate::eig;
use crate::error::NumericalError;
use crate::linalg;
use crate::system::ModalSystem;

/// Divergence speed below `v_max`: the lowest V with det(Omega^2 + rho V^2 Ct) = 0.
pub fn divergence_speed(sys: &ModalSystem, v_max: f64) -> Result<Option<f64>, NumericalError> {
    linalg::clear_upper_vector_state();
    divergence(sys, v_max, &mut Workspace::new(sys.n))
}

pub(super) fn divergence(
    sys: &ModalSystem,
    v_max: f64,
    ws: &mut Workspace,
) -> Result<Option<f64>, NumericalError> {
    let n = sys.n;
    let w = sys.balancing();
    let m = grown(&mut ws.state, n * n);
    for i in 0..n {
        for j in 0..n {
            m[i * n + j] = -sys.c[i * n + j] / (w[i] * w[j]);
        }
    }
    eig::eigenvalues(m, n, &mut ws.eigs[..n], &mut ws.eig)?;
    Ok(divergence_from_eigenvalues(&ws.eigs[..n], sys.rho, v_max))
}

/// The divergence speed below `v_max` from the eigenvalues mu = 1 / (rho V^2) of the divergence
/// problem: V_div = 1 / sqrt(rho max mu) over the real positive mu.
pub(crate) fn divergence_from_eigenvalues(mu: &[C64], rho: f64, v_max: f64) -> Option<f64> {
    let scale = mu.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let mu_max = mu
        .iter()
        .filter(|z| z.im.abs() <= 1e-9 * scale && z.re > 0.0)
        .map(|z| z.re)
        .fold(0.0, f64::max);
    if mu_max <= 0.0 {
        return None;
    }
    let v = 1.0 / (rho * mu_max).sqrt();
    (v <= v_max).then_some(v)
}
