//! The hump margin of the finite-state model.

use super::nep::Nep;
use crate::aero::finite_state::{ModalMatrices, UnsteadySystem};
use crate::eig::{self, EigWorkspace};
use crate::error::{Error, NumericalError};
use crate::stability::branches::AMBIGUOUS;
use crate::stability::grid::least_dip;
use crate::stability::{mag, Eigenpair, Hump, C64, ZERO};

/// Grid intervals of the hump search on (0, V_top] (as the quasi-steady [`super::hump`]).
const HUMP_GRID: usize = 96;

/// The hump margin of the finite-state model with the matrices `wet` (in the wet modes) whose
/// instability speed at the required damping ratio `zeta_req` is `v_inst` (`None`: none below
/// `v_max`): the least damping ratio at a dip of a converged oscillatory branch (frequency at
/// most `bound_hz`), by the method of the quasi-steady [`super::hump`] on the full model: the
/// branches are followed on a grid of 96 intervals over (0, V_top], V_top = min(1.15 v_inst,
/// v_max), each grid point the dense roots of the full finite-state matrix matched to the
/// branches' predictions and polished on T; a grid point below its predecessor and at most its
/// successor brackets a dip, refined by golden-section search on T. A dip counts when it lies
/// below `v_inst`, or when it is the instability itself and the branch recovers above
/// `zeta_req` before V_top.
pub(crate) fn hump(
    wet: &ModalMatrices,
    bound_hz: f64,
    v_inst: Option<f64>,
    v_max: f64,
    zeta_req: f64,
) -> Result<Option<Hump>, Error> {
    let v_top = v_inst.map_or(v_max, |v| (1.15 * v).min(v_max));
    if v_top.is_nan() || v_top <= 0.0 {
        return Ok(None);
    }
    let h = v_top / HUMP_GRID as f64;
    let speeds: Vec<f64> = (1..=HUMP_GRID).map(|i| i as f64 * h).collect();
    let sys = UnsteadySystem::scanning(wet, wet.n)?;
    let dim = sys.minimal_state_dim();
    let mut buf = vec![0.0; dim * dim];
    let mut eigs = vec![ZERO; dim];
    let mut ws = EigWorkspace::new(dim);
    let mut nep = Nep::new(wet);
    let mut dense = |v: f64| -> Result<Vec<C64>, NumericalError> {
        sys.write_minimal_state_matrix(v, &mut buf);
        eig::eigenvalues(&mut buf, dim, &mut eigs, &mut ws)?;
        let scale = eigs.iter().map(|z| mag(*z)).fold(0.0, f64::max);
        let tiny = 1e-9 * scale.max(1.0);
        Ok(eigs.iter().filter(|z| z.im > tiny).copied().collect())
    };
    let converged = |z: &C64| z.im / std::f64::consts::TAU <= bound_hz;
    // The branches at the first grid speed, by frequency.
    let mut first: Vec<C64> = dense(speeds[0])?.into_iter().filter(converged).collect();
    first.sort_by(|a, b| a.im.total_cmp(&b.im));
    let mut states: Vec<Vec<Option<Eigenpair>>> = first
        .iter()
        .map(|&z| vec![nep.root(speeds[0], z, &[], &[]).ok()])
        .collect();
    for &v in &speeds[1..] {
        let roots = dense(v)?;
        for branch in states.iter_mut() {
            let next = match branch.last().and_then(Option::as_ref) {
                Some(p) => {
                    let pred = p.lambda + p.dlambda * h;
                    let mut d: Vec<(f64, usize)> = roots
                        .iter()
                        .enumerate()
                        .map(|(j, z)| (mag(*z - pred), j))
                        .collect();
                    d.sort_by(|a, b| a.0.total_cmp(&b.0));
                    match (d.first(), d.get(1)) {
                        (Some(&(d1, j)), second)
                            if second.is_none_or(|s| d1 <= AMBIGUOUS * s.0)
                                && converged(&roots[j]) =>
                        {
                            nep.root(v, roots[j], &p.x, &p.y).ok()
                        }
                        _ => None,
                    }
                }
                None => None,
            };
            branch.push(next);
        }
    }
    Ok(least_dip(
        states.len(),
        &speeds,
        |b, i| states[b][i].as_ref(),
        v_inst,
        zeta_req,
        |v, sigma, p| nep.root(v, sigma, &p.x, &p.y).ok(),
    ))
}
