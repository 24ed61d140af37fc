//! The flutter margins' former method, kept as a reference for the tests of the tracked one
//! ([`super::margins`]) and for the finite-state model: every branch of the full model followed
//! on a fixed grid of speeds, each grid minimum of a branch's damping ratio refined by
//! golden-section search.

use super::margin::converged_bound_hz;
use super::margins::Hump;
use super::qep::{Qep, Workspace};
use super::sweep::tracked;
use super::Eigenpair;
use crate::error::NumericalError;
use crate::system::ModalSystem;

/// Golden-section iterations of the refinement of a minimum: the bracket (two grid intervals)
/// shrinks by 0.618^40 ~ 4e-9.
const GOLDEN_ITERATIONS: usize = 40;

/// The hump margin of a modal system whose instability speed (at required damping ratio
/// `zeta_req`) is `v_inst` (`None`: none below `v_max`).
///
/// Method (docs/model.md section 6, "Flutter margins"): the converged oscillatory branches of
/// the full model (frequency at most [`converged_bound_hz`]) are tracked by [`super::sweep`]'s
/// tracking on a grid of `intervals` intervals (96 in the former method) over (0, V_top], V_top = min(1.15 v_inst, v_max) (the
/// 15 % speed margin of MIL-A-8870C; v_max without an instability). A grid point whose damping
/// ratio is below its predecessor's and at most its successor's brackets a local minimum, which
/// is refined by golden-section search on the branch (Rayleigh-quotient iteration on the full
/// quadratic eigenproblem from the grid point's eigenpair). A dip counts when its minimum lies
/// below `v_inst`, or when it is the instability itself (minimum at most `zeta_req`) and the
/// branch recovers above `zeta_req` before V_top: a hump that crosses and comes back. The
/// least counted minimum is returned. Dips narrower than two grid intervals are not resolved.
pub fn grid_hump(
    sys: &ModalSystem,
    intervals: usize,
    v_inst: Option<f64>,
    v_max: f64,
    zeta_req: f64,
) -> Result<Option<Hump>, NumericalError> {
    let v_top = v_inst.map_or(v_max, |v| (1.15 * v).min(v_max));
    if v_top.is_nan() || v_top <= 0.0 {
        return Ok(None);
    }
    let h = v_top / intervals as f64;
    let speeds: Vec<f64> = (1..=intervals).map(|i| i as f64 * h).collect();
    let states = tracked(sys, &speeds)?;
    let bound = converged_bound_hz(&sys.natural_frequencies_hz());
    let qep = Qep::new(sys, sys.n, 1e-6);
    let mut ws = Workspace::new(sys.n);
    let width = states.first().map_or(0, Vec::len);
    Ok(least_dip(
        width,
        &speeds,
        |b, i| states[i][b].as_ref().filter(|p| p.frequency_hz() <= bound),
        v_inst,
        zeta_req,
        |v, sigma, p| {
            qep.eigenpair(v, sigma, p.x.clone(), p.y.clone(), &mut ws)
                .ok()
        },
    ))
}

/// The least counted dip of `width` branches followed on the grid `speeds`: `state(b, i)` is
/// branch b's converged state at speeds[i] (`None` where it is not followed or not converged),
/// `root(V, sigma, p)` the full model's root near sigma from the vectors of `p`. A grid point
/// whose damping ratio is below its predecessor's and at most its successor's brackets a dip,
/// refined by [`golden_extremum`]; it counts when it lies below `v_inst`, or when it is the instability
/// itself (at most `zeta_req`) and the branch recovers above `zeta_req` later on the grid.
pub(super) fn least_dip<'s>(
    width: usize,
    speeds: &[f64],
    state: impl Fn(usize, usize) -> Option<&'s Eigenpair>,
    v_inst: Option<f64>,
    zeta_req: f64,
    mut root: impl FnMut(f64, super::C64, &Eigenpair) -> Option<Eigenpair>,
) -> Option<Hump> {
    let v_inst = v_inst.unwrap_or(f64::INFINITY);
    let mut best: Option<Hump> = None;
    for b in 0..width {
        let zeta = |i: usize| state(b, i).map(Eigenpair::damping_ratio);
        for i in 1..speeds.len() - 1 {
            let (Some(before), Some(here), Some(after)) = (zeta(i - 1), zeta(i), zeta(i + 1))
            else {
                continue;
            };
            if here >= before || here > after {
                continue;
            }
            let p = state(b, i).expect("checked above");
            let q = golden_extremum(
                p,
                speeds[i - 1],
                speeds[i + 1],
                1.0,
                GOLDEN_ITERATIONS,
                &mut |v, sigma| root(v, sigma, p),
            );
            let dip = Hump {
                damping_ratio: q.damping_ratio(),
                speed: q.speed,
                frequency_hz: q.frequency_hz(),
                mode: b,
            };
            let recovers = (i + 1..speeds.len()).any(|k| zeta(k).is_some_and(|z| z > zeta_req));
            let counts = dip.speed < v_inst || (dip.damping_ratio <= zeta_req && recovers);
            if counts && best.is_none_or(|h| dip.damping_ratio < h.damping_ratio) {
                best = Some(dip);
            }
        }
    }
    best
}

/// Golden-section search for the least `sign` * zeta of the branch through `p` on [a, c] (`sign`
/// = 1: a minimum of its damping ratio, -1: a maximum), in `steps` steps (the bracket shrinks by
/// 0.618 each), each evaluation `root(V, sigma)`: the full model's root near the first-order
/// prediction sigma, started from `p`'s vectors (`None` when it fails). An evaluation that fails
/// or lands on another root (more than a tenth of the bracket's eigenvalue change away from the
/// prediction) is skipped; `p` itself is kept when no evaluation improves on it.
pub(crate) fn golden_extremum(
    p: &Eigenpair,
    a: f64,
    c: f64,
    sign: f64,
    steps: usize,
    root: &mut dyn FnMut(f64, super::C64) -> Option<Eigenpair>,
) -> Eigenpair {
    let spread = super::mag(p.dlambda) * (c - a);
    let mut eval = |v: f64| -> Option<Eigenpair> {
        let sigma = p.lambda + (v - p.speed) * p.dlambda;
        let q = root(v, sigma)?;
        (super::mag(q.lambda - sigma) <= 0.1 * spread.max(1e-9 * super::mag(p.lambda))).then_some(q)
    };
    let z = |q: &Option<Eigenpair>| {
        q.as_ref()
            .map_or(f64::INFINITY, |q| sign * q.damping_ratio())
    };
    let mut best = p.clone();
    let keep = |q: &Eigenpair, best: &mut Eigenpair| {
        if sign * q.damping_ratio() < sign * best.damping_ratio() {
            *best = q.clone();
        }
    };
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (a, c);
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut q1, mut q2) = (eval(x1), eval(x2));
    for _ in 0..steps {
        for q in [&q1, &q2].into_iter().flatten() {
            keep(q, &mut best);
        }
        if z(&q1) <= z(&q2) {
            hi = x2;
            x2 = x1;
            q2 = q1;
            x1 = hi - g * (hi - lo);
            q1 = eval(x1);
        } else {
            lo = x1;
            x1 = x2;
            q1 = q2;
            x2 = lo + g * (hi - lo);
            q2 = eval(x2);
        }
    }
    for q in [&q1, &q2].into_iter().flatten() {
        keep(q, &mut best);
    }
    best
}
