//! The hump margin of the finite-state model.

use super::nep::Nep;
use crate::aero::finite_state::{ModalMatrices, UnsteadySystem};
use crate::eig::{self, EigWorkspace};
use crate::error::{Error, NumericalError};
use crate::stability::branches::AMBIGUOUS;
use crate::stability::grid::{golden_extremum, least_dip};
use crate::stability::{mag, Eigenpair, FlutterPoint, Hump, C64, ZERO};

/// Grid intervals of the hump search on (0, V_top] (as the quasi-steady [`super::hump`]).
const HUMP_GRID: usize = 96;

/// The converged oscillatory branches of the full finite-state model with the matrices `wet`
/// (frequency at most `bound_hz`) followed on a grid of [`HUMP_GRID`] intervals over (0, v_top]:
/// each grid point the dense roots of the full finite-state matrix matched to the branches'
/// predictions and polished on T.
struct Grid<'a> {
    speeds: Vec<f64>,
    /// `states[b][i]`: branch b at `speeds[i]`, `None` where it is not followed.
    states: Vec<Vec<Option<Eigenpair>>>,
    nep: Nep<'a>,
}

impl<'a> Grid<'a> {
    fn new(wet: &'a ModalMatrices, bound_hz: f64, v_top: f64) -> Result<Self, Error> {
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
        Ok(Self {
            speeds,
            states,
            nep,
        })
    }
}

/// The hump margin of the finite-state model with the matrices `wet` (in the wet modes) whose
/// instability speed at the required damping ratio `zeta_req` is `v_inst` (`None`: none below
/// `v_max`): the least damping ratio at a dip of a converged oscillatory branch (frequency at
/// most `bound_hz`), by the method of the quasi-steady grid reference ([`least_dip`]) on the
/// full model: the branches are followed on a [`Grid`] over (0, V_top], V_top = min(1.15
/// v_inst, v_max); a grid point below its predecessor and at most its successor brackets a dip,
/// refined by golden-section search on T. A dip counts when it lies below `v_inst`, or when it
/// is the instability itself and the branch recovers above `zeta_req` before V_top.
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
    let Grid {
        speeds,
        states,
        mut nep,
    } = Grid::new(wet, bound_hz, v_top)?;
    Ok(least_dip(
        states.len(),
        &speeds,
        |b, i| states[b][i].as_ref(),
        v_inst,
        zeta_req,
        |v, sigma, p| nep.root(v, sigma, &p.x, &p.y).ok(),
    ))
}

/// Golden-section steps of the refinement of a peak (as of a dip: the bracket of two grid
/// intervals shrinks by 0.618^40 ~ 4e-9).
const PEAK_ITERATIONS: usize = 40;

/// The first damping peak of every converged oscillatory branch of the finite-state model with
/// the matrices `wet` (frequency at most `bound_hz`) below `v_top` (docs/model.md section 12,
/// "Under a requirement"), each with its damping ratio: the branches on a [`Grid`] over
/// (0, v_top]; a grid point above its predecessor's damping ratio (the branch starts at
/// zeta = 0 at rest) and at least its successor's brackets a peak, refined by golden-section
/// search on T. `v_top` is the zero-damping instability speed (or the ceiling), so these peaks
/// do not depend on a requirement; [`peak_below`] picks the first that counts at one.
pub(crate) fn first_peaks(
    wet: &ModalMatrices,
    bound_hz: f64,
    v_top: f64,
) -> Result<Vec<(f64, FlutterPoint)>, Error> {
    if v_top.is_nan() || v_top <= 0.0 {
        return Ok(Vec::new());
    }
    let Grid {
        speeds,
        states,
        mut nep,
    } = Grid::new(wet, bound_hz, v_top)?;
    let mut peaks = Vec::new();
    for (b, branch) in states.iter().enumerate() {
        let zeta = |i: usize| branch[i].as_ref().map(Eigenpair::damping_ratio);
        for i in 0..speeds.len() - 1 {
            let before = if i == 0 { Some(0.0) } else { zeta(i - 1) };
            let (Some(before), Some(here), Some(after)) = (before, zeta(i), zeta(i + 1)) else {
                continue;
            };
            if here <= before || here < after {
                continue;
            }
            let p = branch[i].as_ref().expect("checked above");
            let lo = if i == 0 {
                0.5 * speeds[0]
            } else {
                speeds[i - 1]
            };
            let q = golden_extremum(
                p,
                lo,
                speeds[i + 1],
                -1.0,
                PEAK_ITERATIONS,
                &mut |v, sigma| nep.root(v, sigma, &p.x, &p.y).ok(),
            );
            let at = FlutterPoint {
                speed: q.speed,
                frequency_hz: q.frequency_hz(),
                mode: b,
            };
            peaks.push((q.damping_ratio(), at));
            // A later peak of the branch comes after its first fall below the first one.
            break;
        }
    }
    Ok(peaks)
}

/// The lowest speed at which a branch peaks at a damping ratio of at most `zeta_req`, of the
/// [`first_peaks`] `peaks`. With the falls from above `zeta_req` that the tracked search finds,
/// these are the points where a branch is at most `zeta_req` while losing damping.
pub(crate) fn peak_below(peaks: &[(f64, FlutterPoint)], zeta_req: f64) -> Option<FlutterPoint> {
    peaks
        .iter()
        .filter(|(zeta, _)| *zeta <= zeta_req)
        .map(|(_, f)| *f)
        .min_by(|a, b| a.speed.total_cmp(&b.speed))
}
