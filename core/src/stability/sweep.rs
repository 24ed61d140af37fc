//! V-g / V-f sweeps of the full model with mode tracking.

use serde::{Deserialize, Serialize};

use super::branches::{match_branches, near_real, Branch};
use super::qep::{Qep, Workspace};
use super::{Eigenpair, C64};
use crate::error::NumericalError;
use crate::linalg;
use crate::system::ModalSystem;

/// One speed of a V-g / V-f sweep: the oscillatory branches, by branch index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// Airspeed (m/s).
    pub speed: f64,
    /// For each branch (index = the in-vacuo mode it starts from), its frequency (Hz) and
    /// damping ratio, or `None` where the branch is not oscillatory.
    pub modes: Vec<Option<(f64, f64)>>,
}

/// V-g / V-f sweep of the full model at the given ascending speeds (the first must be >= 0),
/// with mode tracking: each branch keeps its identity across speeds (adaptive substeps are taken
/// between the requested speeds where the matching would be ambiguous).
pub fn sweep(sys: &ModalSystem, speeds: &[f64]) -> Result<Vec<SweepPoint>, NumericalError> {
    Ok(tracked(sys, speeds)?
        .into_iter()
        .zip(speeds)
        .map(|(states, &speed)| SweepPoint {
            speed,
            modes: states
                .iter()
                .map(|p| p.as_ref().map(|p| (p.frequency_hz(), p.damping_ratio())))
                .collect(),
        })
        .collect())
}

/// The tracking of [`sweep`]: at each requested speed, for each branch (index = the in-vacuo
/// mode it starts from, then branches born later), its eigenpair of the full model, or `None`
/// where the branch is not oscillatory.
pub(super) fn tracked(
    sys: &ModalSystem,
    speeds: &[f64],
) -> Result<Vec<Vec<Option<Eigenpair>>>, NumericalError> {
    linalg::clear_upper_vector_state();
    let n = sys.n;
    let qep = Qep::new(sys, n, 1e-6);
    let mut ws = Workspace::new(n);
    let mut branches: Vec<Branch> = qep
        .at_rest()
        .into_iter()
        .enumerate()
        .map(|(mode, p)| Branch::new(mode, p))
        .collect();
    let mut out = Vec::with_capacity(speeds.len());
    let mut v = 0.0;
    let record = |branches: &[Branch], v: f64| -> Vec<Option<Eigenpair>> {
        branches
            .iter()
            .map(|b| {
                let p = b.last();
                (p.speed == v).then(|| p.clone())
            })
            .collect()
    };
    for &target in speeds {
        let mut h = target - v;
        while v < target {
            let vb = (v + h).min(target);
            let step = vb - v;
            let count = qep.oscillatory_eigenvalues(vb, &mut ws)?;
            let found: Vec<C64> = ws.eigs[..count].to_vec();
            let alive: Vec<usize> = (0..branches.len())
                .filter(|&b| branches[b].last().speed == v)
                .collect();
            let matching = match_branches(&branches, &alive, &found, step);
            let orderly = matching
                .unmatched_branches
                .iter()
                .all(|&b| near_real(branches[b].last().lambda))
                && matching
                    .unmatched_found
                    .iter()
                    .all(|&j| near_real(found[j]));
            if !(matching.unambiguous && orderly) && step > 1e-3 {
                h = 0.5 * step;
                continue;
            }
            for &(b, j) in &matching.pairs {
                let prev = branches[b].last();
                let p = qep.eigenpair(vb, found[j], prev.x.clone(), prev.y.clone(), &mut ws)?;
                branches[b].history = vec![p];
            }
            for j in matching.unmatched_found {
                let p = qep.born(vb, found[j], &mut ws)?;
                branches.push(Branch::new(branches.len(), p));
            }
            v = vb;
            h = (2.0 * step).min(target - v).max(1e-3);
        }
        out.push(record(&branches, target));
    }
    let width = branches.len();
    for p in &mut out {
        p.resize(width, None);
    }
    Ok(out)
}
