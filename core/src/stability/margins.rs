//! Flutter margins of a design (docs/model.md section 6, "Flutter margins"), from the branches
//! the flutter search follows: the instability speed at a few required damping ratios, and the
//! hump margin, the least damping ratio to which an oscillatory branch falls back after having
//! risen, below the instability speed.
//!
//! The search follows its branches with their eigenvalue derivatives dlambda/dV on adaptive
//! steps; on each step the damping ratio zeta(V) = -Re lambda / |lambda| of a branch is the
//! cubic Hermite interpolant of its values and derivatives at both ends (dzeta/dV from
//! dlambda/dV). Its interior extrema and its crossings of a required level are the candidates,
//! each located on the full model: a minimum or maximum by regula falsi on dzeta/dV = 0, a
//! crossing by safeguarded Newton iteration on Re lambda + zeta_req |lambda| = 0, the branch
//! followed by Rayleigh-quotient iteration on the full quadratic eigenproblem.

use serde::{Deserialize, Serialize};

use super::confirm::{crossing, Follow};
use super::eigenpair::{mag, Eigenpair};
use super::result::FlutterPoint;
use crate::error::NumericalError;

/// The required damping ratios at which every report gives the instability speed: 0.005 and
/// 0.01 bracket the usual flight-test damping requirements, 0.03 is the structural damping
/// coefficient g = 0.03 of MIL-A-8870C read as a damping ratio (conservatively: g = 2 zeta).
pub const MARGIN_DAMPING_RATIOS: [f64; 3] = [0.005, 0.01, 0.03];

/// The hump margin below which a report warns: MIL-A-8870C requires a structural damping
/// coefficient g >= 0.03 on every mode within the flight envelope, i.e. a damping ratio
/// zeta = g / 2 >= 0.015.
pub const HUMP_MARGIN_WARNING: f64 = 0.015;

/// How far past the instability speed the hump margin looks (the 15 % speed margin of
/// MIL-A-8870C): a dip that is the instability itself counts when the branch recovers before.
pub const HUMP_SPEED_FACTOR: f64 = 1.15;

/// The damping ratio above which a branch whose full-model refinement fails on a step (at both
/// of its ends) is no longer scanned: above every accepted requirement (at most 0.5) and every
/// hump worth a warning, such a branch is near a coalescence of its pair on the real axis.
const NEAR_REAL_DAMPING: f64 = 0.6;

/// Regula falsi steps of the location of an extremum (each halves the bracket at least every
/// other step; 80 reach round-off from any scan step).
const EXTREMUM_ITERATIONS: usize = 80;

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
    /// the instability speed, `None` when no branch has one.
    pub hump: Option<Hump>,
}

impl FlutterMargins {
    /// The warning a report prints with these margins, `None` when the hump margin is at least
    /// [`HUMP_MARGIN_WARNING`] or there is no hump.
    pub fn warning(&self) -> Option<String> {
        use crate::error::Sig;
        self.hump
            .filter(|h| h.damping_ratio < HUMP_MARGIN_WARNING)
            .map(|h| {
                format!(
                    "warning: hump margin {:.3e}: a mode's damping ratio falls back to it after \
                     having risen, at {} m/s ({} Hz), less than the {} of MIL-A-8870C \
                     (g = 0.03): the instability speed is sensitive to damping",
                    h.damping_ratio,
                    Sig(h.speed),
                    Sig(h.frequency_hz),
                    HUMP_MARGIN_WARNING
                )
            })
    }
}

/// The damping ratio zeta = -Re lambda / |lambda| of a root and its speed derivative.
pub(crate) fn damping(p: &Eigenpair) -> (f64, f64) {
    let r = mag(p.lambda);
    if r == 0.0 {
        return (0.0, 0.0);
    }
    let dr = (p.lambda.conj() * p.dlambda).re / r;
    (
        -p.lambda.re / r,
        -(p.dlambda.re * r - p.lambda.re * dr) / (r * r),
    )
}

/// The cubic Hermite interpolant of a branch's damping ratio on one step [a, b], in t in [0, 1].
#[derive(Debug, Clone, Copy)]
struct Cubic {
    c: [f64; 4],
}

impl Cubic {
    fn new(a: &Eigenpair, b: &Eigenpair) -> Self {
        let h = b.speed - a.speed;
        let ((z0, d0), (z1, d1)) = (damping(a), damping(b));
        let (g0, g1) = (h * d0, h * d1);
        Self {
            c: [
                z0,
                g0,
                3.0 * (z1 - z0) - 2.0 * g0 - g1,
                2.0 * (z0 - z1) + g0 + g1,
            ],
        }
    }

    fn at(&self, t: f64) -> f64 {
        let c = &self.c;
        c[0] + t * (c[1] + t * (c[2] + t * c[3]))
    }

    fn slope(&self, t: f64) -> f64 {
        let c = &self.c;
        c[1] + t * (2.0 * c[2] + 3.0 * t * c[3])
    }

    /// The interior extrema (t in (0, 1)), as (t, value, true for a minimum), ascending in t.
    fn extrema(&self) -> Vec<(f64, f64, bool)> {
        let c = &self.c;
        let (qa, qb, qc) = (3.0 * c[3], 2.0 * c[2], c[1]);
        let mut roots = Vec::new();
        if qa.abs() <= 1e-14 * (qb.abs() + qc.abs()) {
            if qb != 0.0 {
                roots.push(-qc / qb);
            }
        } else {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc >= 0.0 {
                let q = -0.5 * (qb + qb.signum() * disc.sqrt());
                if q != 0.0 {
                    roots.push(q / qa);
                    roots.push(qc / q);
                }
            }
        }
        roots.retain(|t| *t > 0.0 && *t < 1.0);
        roots.sort_by(f64::total_cmp);
        roots
            .into_iter()
            .map(|t| (t, self.at(t), 2.0 * c[2] + 6.0 * c[3] * t > 0.0))
            .collect()
    }

    /// The least slope dzeta/dt of the cubic on [0, 1], and where.
    fn min_slope(&self) -> (f64, f64) {
        let c = &self.c;
        let mut best = (0.0, self.slope(0.0));
        let end = self.slope(1.0);
        if end < best.1 {
            best = (1.0, end);
        }
        if c[3] > 0.0 {
            let t = -c[2] / (3.0 * c[3]);
            if t > 0.0 && t < 1.0 && self.slope(t) < best.1 {
                best = (t, self.slope(t));
            }
        }
        best
    }

    /// The largest slope dzeta/dt of the cubic on [0, 1].
    fn max_slope(&self) -> f64 {
        let c = &self.c;
        let mut best = self.slope(0.0).max(self.slope(1.0));
        if c[3] < 0.0 {
            let t = -c[2] / (3.0 * c[3]);
            if t > 0.0 && t < 1.0 {
                best = best.max(self.slope(t));
            }
        }
        best
    }

    /// A bound on the interpolation error of the step (a quarter of the change of the slope over
    /// it: the cubic's error is of the order of its curvature term, which this exceeds).
    fn tolerance(&self) -> f64 {
        0.25 * (self.slope(1.0) - self.slope(0.0)).abs()
    }
}

/// The extremum (minimum with `sign` = -1, maximum with 1) of zeta between `a` and `b`, whose
/// slopes bracket it (sign * dzeta/dV > 0 at `a`, < 0 at `b`), by regula falsi on dzeta/dV, the
/// branch followed by `follow`. Returns the state at the extremum to round-off in speed.
fn extremum(
    follow: &mut Follow,
    mut a: Eigenpair,
    mut b: Eigenpair,
    sign: f64,
) -> Result<Eigenpair, NumericalError> {
    let slope = |p: &Eigenpair| sign * damping(p).1;
    let mut side = 0i8;
    for _ in 0..EXTREMUM_ITERATIONS {
        let (fa, fb) = (slope(&a), slope(&b));
        let width = b.speed - a.speed;
        if width <= 1e-11 * b.speed.max(1.0) || fa == 0.0 || fb == 0.0 {
            break;
        }
        // Regula falsi, with the Illinois halving of the stale end's slope.
        let (wa, wb) = match side {
            1 => (fa, 0.5 * fb),
            -1 => (0.5 * fa, fb),
            _ => (fa, fb),
        };
        let mut v = a.speed + width * wa / (wa - wb);
        if !(v > a.speed && v < b.speed) {
            v = 0.5 * (a.speed + b.speed);
        }
        let start = if v - a.speed < b.speed - v { &a } else { &b };
        let p = follow(v, start)?;
        let fp = slope(&p);
        if fp > 0.0 {
            a = p;
            side = if side == -1 { 0 } else { -1 };
        } else if fp < 0.0 {
            b = p;
            side = if side == 1 { 0 } else { 1 };
        } else {
            return Ok(p);
        }
    }
    let (za, zb) = (damping(&a).0, damping(&b).0);
    Ok(if sign * za >= sign * zb { a } else { b })
}

/// Rounds of [`refine_samples`]: each samples the turns of the cubics between neighbouring
/// samples on the full model; two resolve the turns seen so far, the rest bound the work.
const SAMPLE_REFINEMENTS: usize = 6;

/// Adds to `samples` (ascending speeds, on the full model) the turns of the damping ratio
/// between neighbouring samples whose slopes have one sign: the cubic through their values and
/// slopes can still turn between them, with a dip and the peak before it, when the scan's
/// interpolant (from the states of the reduced model the search follows) put its turns on the
/// other side of a sample. Each such cubic's interior extrema are sampled, until every pair of
/// neighbours either changes the sign of its slope or has a monotone cubic.
fn refine_samples(samples: &mut Vec<Eigenpair>, follow: &mut Follow) -> Result<(), NumericalError> {
    for _ in 0..SAMPLE_REFINEMENTS {
        let mut refined = vec![samples[0].clone()];
        for w in samples.windows(2) {
            let (p, q) = (&w[0], &w[1]);
            if damping(p).1 * damping(q).1 > 0.0 && q.speed > p.speed {
                for (t, _, _) in Cubic::new(p, q).extrema() {
                    let v = p.speed + t * (q.speed - p.speed);
                    let last = refined.last().expect("one sample at least");
                    let s = follow(v, last)?;
                    refined.push(s);
                }
            }
            refined.push(q.clone());
        }
        let done = refined.len() == samples.len();
        *samples = refined;
        if done {
            break;
        }
    }
    Ok(())
}

/// What [`scan_branch`] finds on one branch.
#[derive(Debug, Clone, Default)]
pub(crate) struct BranchMargins {
    /// The interior minima of its damping ratio, located on the full model: (state, the first
    /// speed of the history past it at which the branch's damping ratio is above the settings'
    /// requirement, `None` when it does not recover).
    pub(crate) dips: Vec<(Eigenpair, Option<f64>)>,
    /// For each required level, the first speed at which the branch's damping ratio is at most
    /// the level while falling, with the frequency there.
    pub(crate) falls: Vec<Option<FlutterPoint>>,
}

/// The dips of the branch `history` (ascending speeds) and its first falls to each of `levels`
/// (the first speed at which its damping ratio is at most the level while it falls,
/// dzeta/dV <= 0: a fall through the level, or the top of a peak at or below it), on the full
/// model followed by `follow`. `zeta_req` is the settings' requirement, which says whether a dip
/// recovers.
///
/// A step whose cubic rises, or falls, by more than its tolerance throughout has no extremum;
/// one that also stays above a level by its tolerance has no fall to it. On every other step
/// the branch is followed on the full model through the step's ends and the cubic's extrema (or
/// the point where its slope is least), and the extrema and crossings are located between
/// those samples where their slopes change sign or they cross the level.
pub(crate) fn scan_branch(
    history: &[Eigenpair],
    levels: &[f64],
    zeta_req: f64,
    follow: &mut Follow,
) -> Result<BranchMargins, NumericalError> {
    let mut out = BranchMargins {
        dips: Vec::new(),
        falls: vec![None; levels.len()],
    };
    let point = |p: &Eigenpair| FlutterPoint {
        speed: p.speed,
        frequency_hz: p.frequency_hz(),
        mode: usize::MAX,
    };
    // The full model's states at the nodes of the history, computed once.
    let mut nodes: Vec<Option<Eigenpair>> = vec![None; history.len()];
    for i in 1..history.len() {
        let (a, b) = (&history[i - 1], &history[i]);
        if b.speed <= a.speed {
            continue;
        }
        // On the full model each step is one attempt: a branch damped beyond every accepted
        // requirement at both ends (near a coalescence on the real axis, where the refinement
        // of a defective pair may not converge) ends its scan there instead of the analysis.
        let mut step = || -> Result<(), NumericalError> {
            let cubic = Cubic::new(a, b);
            let tol = cubic.tolerance();
            let (t_flat, flattest) = cubic.min_slope();
            let steepest = cubic.max_slope();
            let rising = flattest > tol;
            let monotone = rising || steepest < -tol;
            let extrema = cubic.extrema();
            let lowest = extrema
                .iter()
                .map(|e| e.1)
                .chain([cubic.at(0.0), cubic.at(1.0)])
                .fold(f64::INFINITY, f64::min);
            let open: Vec<usize> = (0..levels.len())
                .filter(|&l| out.falls[l].is_none() && !rising && lowest <= levels[l] + tol)
                .collect();
            if monotone && open.is_empty() {
                return Ok(());
            }
            // Samples on the full model: the step's ends and the cubic's extrema.
            let mut ts: Vec<f64> = extrema.iter().map(|e| e.0).collect();
            if ts.is_empty() && !monotone && t_flat > 0.0 && t_flat < 1.0 {
                ts.push(t_flat);
            }
            for j in [i - 1, i] {
                if nodes[j].is_none() {
                    nodes[j] = Some(follow(history[j].speed, &history[j])?);
                }
            }
            let mut samples = vec![nodes[i - 1].clone().expect("computed above")];
            for &t in &ts {
                let v = a.speed + t * (b.speed - a.speed);
                let last = samples.last().expect("one sample at least");
                let p = follow(v, last)?;
                samples.push(p);
            }
            samples.push(nodes[i].clone().expect("computed above"));
            refine_samples(&mut samples, follow)?;
            // Dips: the slope turns from negative to positive between two samples.
            if !monotone {
                for w in samples.windows(2) {
                    if damping(&w[0]).1 < 0.0 && damping(&w[1]).1 > 0.0 {
                        let p = extremum(follow, w[0].clone(), w[1].clone(), -1.0)?;
                        out.dips.push((p, None));
                    }
                }
            }
            for l in open {
                let level = levels[l];
                let first = &samples[0];
                let (z, d) = damping(first);
                if z <= level && d <= 0.0 {
                    out.falls[l] = Some(point(first));
                    continue;
                }
                for w in samples.windows(2) {
                    let (p, q) = (&w[0], &w[1]);
                    let ((zp, dp), (zq, dq)) = (damping(p), damping(q));
                    let fall = if dp > 0.0 && dq < 0.0 {
                        // A peak between the two: where the branch starts to lose damping.
                        let top = extremum(follow, p.clone(), q.clone(), 1.0)?;
                        if damping(&top).0 <= level {
                            Some(point(&top))
                        } else if zq <= level {
                            Some(crossing(follow, top, q.clone(), level)?)
                        } else {
                            None
                        }
                    } else if zp > level && zq <= level {
                        Some(crossing(follow, p.clone(), q.clone(), level)?)
                    } else if zq <= level && dq <= 0.0 {
                        Some(point(q))
                    } else {
                        None
                    };
                    if fall.is_some() {
                        out.falls[l] = fall;
                        break;
                    }
                }
            }
            Ok(())
        };
        if let Err(e) = step() {
            if damping(a).0.min(damping(b).0) >= NEAR_REAL_DAMPING {
                break;
            }
            return Err(e);
        }
    }
    // Where the branch recovers above the requirement after each dip.
    for (p, recovers) in &mut out.dips {
        *recovers = history
            .iter()
            .find(|q| q.speed > p.speed && damping(q).0 > zeta_req)
            .map(|q| q.speed);
    }
    Ok(out)
}
