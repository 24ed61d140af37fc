//! Flutter margins of a design (docs/model.md section 6, "Flutter margins"): the instability
//! speed at a few required damping ratios, and the hump margin, the least damping ratio to which
//! an oscillatory branch falls back after having risen, below the instability speed.

use serde::{Deserialize, Serialize};

use super::qep::{Qep, Workspace};
use super::sweep::tracked;
use super::{converged_bound_hz, Eigenpair};
use crate::error::NumericalError;
use crate::system::ModalSystem;

/// The required damping ratios at which every report gives the instability speed: 0.005 and
/// 0.01 bracket the usual flight-test damping requirements, 0.03 is the structural damping
/// coefficient g = 0.03 of MIL-A-8870C read as a damping ratio (conservatively: g = 2 zeta).
pub const MARGIN_DAMPING_RATIOS: [f64; 3] = [0.005, 0.01, 0.03];

/// The hump margin below which a report warns: MIL-A-8870C requires a structural damping
/// coefficient g >= 0.03 on every mode within the flight envelope, i.e. a damping ratio
/// zeta = g / 2 >= 0.015.
pub const HUMP_MARGIN_WARNING: f64 = 0.015;

/// Intervals of the coarse V-g grid on (0, V_top].
const GRID_INTERVALS: usize = 96;
/// Golden-section iterations of the refinement of a minimum: the bracket (two grid intervals)
/// shrinks by 0.618^40 ~ 4e-9.
const GOLDEN_ITERATIONS: usize = 40;

/// The instability speed at one required damping ratio.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeedAtDamping {
    /// The required damping ratio zeta_req.
    pub damping_ratio: f64,
    /// The instability speed (m/s) at that requirement, `None` when none below the ceiling.
    pub speed: Option<f64>,
}

/// A dip of a branch's damping ratio: an interior local minimum of zeta_j(V).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Hump {
    /// The least damping ratio of the dip.
    pub damping_ratio: f64,
    /// Where it occurs (m/s).
    pub speed: f64,
    /// The branch's frequency there (Hz).
    pub frequency_hz: f64,
    /// Index of the branch (the in-vacuo mode it starts from, as in [`super::FlutterPoint`]).
    pub mode: usize,
}

/// The flutter margins of a design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlutterMargins {
    /// The instability speed at each of [`MARGIN_DAMPING_RATIOS`].
    pub speeds_at_damping: Vec<SpeedAtDamping>,
    /// The hump margin: the least damping ratio at a dip of a converged oscillatory branch below
    /// the instability speed (see [`hump`]), `None` when no branch has one.
    pub hump: Option<Hump>,
}

impl FlutterMargins {
    /// The warning a report prints with these margins, `None` when the hump margin is at least
    /// [`HUMP_MARGIN_WARNING`] or there is no hump.
    pub fn warning(&self) -> Option<String> {
        self.hump
            .filter(|h| h.damping_ratio < HUMP_MARGIN_WARNING)
            .map(|h| {
                format!(
                    "warning: hump margin {:.2e}: a mode's damping ratio falls back to {:.2e} \
                     after having risen, at {:.2} m/s ({:.1} Hz), less than the {} of \
                     MIL-A-8870C (g = 0.03): the instability speed is sensitive to damping",
                    h.damping_ratio, h.damping_ratio, h.speed, h.frequency_hz, HUMP_MARGIN_WARNING
                )
            })
    }
}

/// The hump margin of a modal system whose instability speed (at required damping ratio
/// `zeta_req`) is `v_inst` (`None`: none below `v_max`).
///
/// Method (docs/model.md section 6, "Flutter margins"): the converged oscillatory branches of
/// the full model (frequency at most [`converged_bound_hz`]) are tracked by [`super::sweep`]'s
/// tracking on a grid of 96 intervals over (0, V_top], V_top = min(1.15 v_inst, v_max) (the
/// 15 % speed margin of MIL-A-8870C; v_max without an instability). A grid point whose damping
/// ratio is below its predecessor's and at most its successor's brackets a local minimum, which
/// is refined by golden-section search on the branch (Rayleigh-quotient iteration on the full
/// quadratic eigenproblem from the grid point's eigenpair). A dip counts when its minimum lies
/// below `v_inst`, or when it is the instability itself (minimum at most `zeta_req`) and the
/// branch recovers above `zeta_req` before V_top: a hump that crosses and comes back. The
/// least counted minimum is returned. Dips narrower than two grid intervals are not resolved.
pub fn hump(
    sys: &ModalSystem,
    v_inst: Option<f64>,
    v_max: f64,
    zeta_req: f64,
) -> Result<Option<Hump>, NumericalError> {
    let v_top = v_inst.map_or(v_max, |v| (1.15 * v).min(v_max));
    if v_top.is_nan() || v_top <= 0.0 {
        return Ok(None);
    }
    let h = v_top / GRID_INTERVALS as f64;
    let speeds: Vec<f64> = (1..=GRID_INTERVALS).map(|i| i as f64 * h).collect();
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
/// refined by [`refine`]; it counts when it lies below `v_inst`, or when it is the instability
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
            let dip = refine(p, speeds[i - 1], speeds[i + 1], &mut |v, sigma| {
                root(v, sigma, p)
            });
            let recovers = (i + 1..speeds.len()).any(|k| zeta(k).is_some_and(|z| z > zeta_req));
            let counts = dip.speed < v_inst || (dip.damping_ratio <= zeta_req && recovers);
            if counts && best.is_none_or(|h| dip.damping_ratio < h.damping_ratio) {
                best = Some(Hump { mode: b, ..dip });
            }
        }
    }
    best
}

/// Golden-section search for the least damping ratio of the branch through `p` on [a, c], each
/// evaluation `root(V, sigma)`: the full model's root near the first-order prediction sigma,
/// started from `p`'s vectors (`None` when it fails). An evaluation that fails or lands on
/// another root (more than a tenth of the bracket's eigenvalue change away from the prediction)
/// keeps the grid value.
pub(super) fn refine(
    p: &Eigenpair,
    a: f64,
    c: f64,
    root: &mut dyn FnMut(f64, super::C64) -> Option<Eigenpair>,
) -> Hump {
    let spread = super::mag(p.dlambda) * (c - a);
    let mut eval = |v: f64| -> Option<Eigenpair> {
        let sigma = p.lambda + (v - p.speed) * p.dlambda;
        let q = root(v, sigma)?;
        (super::mag(q.lambda - sigma) <= 0.1 * spread.max(1e-9 * super::mag(p.lambda))).then_some(q)
    };
    let mut best = (p.damping_ratio(), p.speed, p.frequency_hz());
    let keep = |q: &Eigenpair, best: &mut (f64, f64, f64)| {
        if q.damping_ratio() < best.0 {
            *best = (q.damping_ratio(), q.speed, q.frequency_hz());
        }
    };
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (a, c);
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let z = |q: &Option<Eigenpair>| q.as_ref().map_or(f64::INFINITY, Eigenpair::damping_ratio);
    let (mut q1, mut q2) = (eval(x1), eval(x2));
    for _ in 0..GOLDEN_ITERATIONS {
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
    Hump {
        damping_ratio: best.0,
        speed: best.1,
        frequency_hz: best.2,
        mode: 0,
    }
}
