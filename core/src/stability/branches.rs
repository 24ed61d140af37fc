//! Branch tracking on the scanning model: the branches and their predictions, the matching of
//! the roots found at a new speed to them, and the trapezoid test of a step.

use super::hermite::hermite_maxima;
use super::qep::{Qep, Workspace};
use super::{mag, Eigenpair, C64};

/// A tracked branch of the scanning model: its states at the accepted speeds.
pub(super) struct Branch {
    pub(super) mode: usize,
    pub(super) history: Vec<Eigenpair>,
}

impl Branch {
    /// A branch that starts at the state `p`.
    pub(super) fn new(mode: usize, p: Eigenpair) -> Self {
        Self {
            mode,
            history: vec![p],
        }
    }

    pub(super) fn last(&self) -> &Eigenpair {
        self.history
            .last()
            .expect("a branch has at least one state")
    }

    /// Second-order prediction of the eigenvalue a step `h` ahead, with the curvature from the
    /// last two derivatives.
    pub(super) fn predict(&self, h: f64) -> C64 {
        predict(&self.history, h)
    }
}

/// Second-order prediction of the eigenvalue a step `h` past the last state of `history`, with
/// the curvature from its last two derivatives (first order from a single state). Both searches
/// match the roots at the end of a step to these predictions.
pub(super) fn predict(history: &[Eigenpair], h: f64) -> C64 {
    let p = history.last().expect("a branch has at least one state");
    let linear = p.lambda + h * p.dlambda;
    match history.len() {
        0 | 1 => linear,
        len => {
            let q = &history[len - 2];
            let curvature = (p.dlambda - q.dlambda) / (p.speed - q.speed);
            linear + 0.5 * h * h * curvature
        }
    }
}

/// Damping ratio above which a branch is treated as about to become (or just born from) a
/// pair of real roots: it is irrelevant to flutter and may appear or vanish between speeds.
const NEAR_REAL_DAMPING: f64 = 0.9;

pub(super) fn near_real(lambda: C64) -> bool {
    -lambda.re > NEAR_REAL_DAMPING * mag(lambda)
}

/// A root as close to the real axis as [`near_real`] on either side of the imaginary axis.
pub(super) fn near_axis(lambda: C64) -> bool {
    lambda.re.abs() > NEAR_REAL_DAMPING * mag(lambda)
}

/// A match is ambiguous when its distance exceeds this fraction of the distance to the nearest
/// other candidate (see [`match_branches`]).
pub(super) const AMBIGUOUS: f64 = 0.5;

/// The trapezoid test of a step over its branches.
pub(super) struct TrapezoidTest {
    /// The worst [`branch_trapezoid_ratio`]: the step is too long when it exceeds 1.
    pub(super) ratio: f64,
    /// The branch that has it.
    pub(super) branch: Option<usize>,
    /// The largest residual of a branch that matters (near the boundary).
    pub(super) residual: f64,
}

pub(super) fn trapezoid_test(
    branches: &[Branch],
    states: &[(usize, Eigenpair)],
    limit: &StepLimit,
) -> TrapezoidTest {
    let mut test = TrapezoidTest {
        ratio: 0.0,
        branch: None,
        residual: 0.0,
    };
    for (b, state) in states {
        let (ratio, residual) = branch_trapezoid_ratio(branches[*b].last(), state, limit);
        if ratio > test.ratio {
            test.ratio = ratio;
            test.branch = Some(*b);
        }
        test.residual = test.residual.max(residual);
    }
    test
}

/// Points of the interpolants at which [`pass_ratio`] measures two branches' separation.
const PASS_SAMPLES: usize = 16;

/// How close two branches may pass within a step: the step is too long when they move relative
/// to each other by more than `PASS_FRACTION` times their closest separation on it.
pub(super) const PASS_FRACTION: f64 = 2.0;

/// Whether a step resolves the passes of its branches, as a ratio to its limit (above 1: too
/// long). Two branches that pass close to each other within a step can interact there (two
/// modes coalescing in frequency, one of them briefly unstable) while both ends see two
/// well-separated, smoothly moving roots that the trapezoid test accepts: draw 670 of the
/// zero-damping oracle at v_max = 400 m/s (docs/model.md section 10, step 2) stepped from 13.6 to
/// 20.6 m/s over a 0.44 Hz mode unstable on 16.0-17.3 m/s, where a 0.42 Hz mode's frequency
/// crosses its own. For every pair of oscillatory branches, with D(t) the difference of their
/// cubic Hermite interpolants on the step (t in [0, 1]), the ratio is
/// max |D(t) - D(0)| / (`PASS_FRACTION` min |D(t)|): a pair that moves by more than twice its
/// closest predicted separation is followed in shorter steps, which shrink towards the pass
/// until the interaction is resolved (the separation there stays finite as the step shrinks,
/// the motion falls with it).
///
/// Only pairs that can reach the boundary count. Two interacting roots keep their mean (the
/// trace of the pair is smooth through the interaction) and each stays within half their
/// separation of it, so a pair whose mean margin at both ends is more than half its larger
/// end separation (times 1 + zeta_req, with the hump margin) below the boundary cannot cross.
///
/// `ends` are the states of each branch at the step's start and end (the quasi-steady scan and
/// the unsteady search, `finite_state`, share this test).
pub(super) fn pass_ratio<'a>(
    ends: impl IntoIterator<Item = (&'a Eigenpair, &'a Eigenpair)>,
    step: f64,
    zeta: f64,
    hump_margin: f64,
) -> f64 {
    let ends: Vec<(&Eigenpair, &Eigenpair)> = ends
        .into_iter()
        .filter(|(a, p)| !near_real(p.lambda) && !near_real(a.lambda))
        .collect();
    let paths: Vec<[C64; PASS_SAMPLES + 1]> = ends
        .iter()
        .map(|&(a, p)| {
            let (g0, g1) = (a.dlambda * step, p.dlambda * step);
            let (c2, c3) = (
                (p.lambda - a.lambda) * 3.0 - g0 * 2.0 - g1,
                (a.lambda - p.lambda) * 2.0 + g0 + g1,
            );
            std::array::from_fn(|k| {
                let t = k as f64 / PASS_SAMPLES as f64;
                a.lambda + (g0 + (c2 + c3 * t) * t) * t
            })
        })
        .collect();
    // The larger mean margin of the pair at either end plus half its larger separation: the
    // mean moves smoothly between the ends and the separation stays within the larger end's
    // (the bound of the doc above, taken over the whole step).
    let can_cross = |(ai, bi): (&Eigenpair, &Eigenpair), (aj, bj): (&Eigenpair, &Eigenpair)| {
        let mean = |p: &Eigenpair, q: &Eigenpair| 0.5 * (p.margin(zeta).0 + q.margin(zeta).0);
        let separation = mag(ai.lambda - aj.lambda).max(mag(bi.lambda - bj.lambda));
        let scale = [ai, aj, bi, bj]
            .iter()
            .map(|p| mag(p.lambda))
            .fold(0.0, f64::max);
        mean(ai, aj).max(mean(bi, bj)) + 0.5 * separation * (1.0 + zeta) >= -hump_margin * scale
    };
    let mut worst: f64 = 0.0;
    for (i, pi) in paths.iter().enumerate() {
        for (j, pj) in paths.iter().enumerate().skip(i + 1) {
            if !can_cross(ends[i], ends[j]) {
                continue;
            }
            let d0 = pi[0] - pj[0];
            let (mut closest, mut moved) = (f64::INFINITY, 0.0f64);
            for (zi, zj) in pi.iter().zip(pj) {
                let d = *zi - *zj;
                closest = closest.min(mag(d));
                moved = moved.max(mag(d - d0));
            }
            worst = worst.max(moved / (PASS_FRACTION * closest));
        }
    }
    worst
}

/// The relative trapezoid residual |lambda_b - lambda_a - h (lambda'_a + lambda'_b) / 2| /
/// |lambda_a| of one branch's step from `prev` to `state`, over what it may be: the tolerance,
/// or a quarter of the branch's distance from the boundary if that is more (far below it,
/// interpolation errors cannot hide a crossing and only the matching counts). Returns that ratio
/// and the residual if the branch matters (comes within four residuals of the boundary), else 0.
/// Both are 0 for a branch next to the real axis.
fn branch_trapezoid_ratio(prev: &Eigenpair, state: &Eigenpair, limit: &StepLimit) -> (f64, f64) {
    let step = limit.step;
    if near_real(prev.lambda) {
        return (0.0, 0.0);
    }
    let scale = mag(prev.lambda);
    let res = (state.lambda - prev.lambda - 0.5 * step * (prev.dlambda + state.dlambda)) / scale;
    let (ma, da) = prev.margin(limit.zeta);
    let (mb, db) = state.margin(limit.zeta);
    let top = hermite_maxima(ma, da, mb, db, step)
        .iter()
        .map(|p| p.1)
        .fold(ma.max(mb), f64::max);
    let distance = -top / scale - limit.hump_margin;
    let err = res.re.abs().max(0.02 * res.im.abs());
    let matters = err > 0.25 * distance;
    (
        err / limit.tolerance.max(0.25 * distance),
        if matters { err } else { 0.0 },
    )
}

/// What [`track`] makes of a step.
pub(super) enum Verdict {
    /// Every branch and real root followed, and the whole spectrum accounted for.
    Verified,
    /// The roots found cannot be matched unambiguously to the predictions: the step is too long
    /// for them.
    Ambiguous,
    /// Tracking cannot vouch for the step: a branch left the oscillatory roots, an iteration
    /// failed, a branch converged to another's root or the trace identities do not close.
    Unverified,
    /// A branch's trapezoid residual exceeds the tolerance: the step is too long, whatever
    /// the rest of the spectrum does (tracking stops at that branch).
    TooLong,
}

/// The trapezoid test that [`track`] applies to each branch as it goes, so that a step that
/// will be rejected is rejected after the branch that fails it rather than after all of them.
pub(super) struct StepLimit {
    /// The step: from `speed - step` to `speed`.
    pub(super) speed: f64,
    pub(super) step: f64,
    /// Whether a step may still be rejected (it is longer than the smallest step).
    pub(super) enforced: bool,
    pub(super) tolerance: f64,
    pub(super) zeta: f64,
    pub(super) hump_margin: f64,
    /// The branch to follow first: the one that failed the last rejected step.
    pub(super) first: Option<usize>,
}

/// The outcome of [`track`].
pub(super) struct Tracking {
    /// The branches whose iteration converged to an oscillatory root, with their new states.
    pub(super) states: Vec<(usize, Eigenpair)>,
    /// The real roots followed (complete only when verified).
    pub(super) reals: Vec<Eigenpair>,
    pub(super) verdict: Verdict,
    /// [`Matching::worst`] of the roots found (infinite when they were not matched); for
    /// [`Verdict::TooLong`], the failing [`branch_trapezoid_ratio`].
    pub(super) worst: f64,
    /// For [`Verdict::TooLong`], the branch that failed.
    pub(super) failed: Option<usize>,
}

/// Follows every live branch and every real root of the scanning model to `vb` by
/// Rayleigh-quotient iteration from its prediction. Verified only when every branch converged to
/// the eigenvalue its own prediction points at, the real roots stayed real, and the eigenvalues
/// found account for the whole spectrum: sum lambda = tr S and sum lambda^2 = tr S^2 of the
/// 2k x 2k state matrix (a branch that slipped onto another's eigenvalue breaks both identities).
pub(super) fn track(
    scan: &Qep,
    branches: &[Branch],
    alive: &[usize],
    real_roots: &[Eigenpair],
    limit: &StepLimit,
    ws: &mut Workspace,
) -> Tracking {
    let (vb, step) = (limit.speed, limit.step);
    let mut states = Vec::with_capacity(alive.len());
    let mut complete = true;
    let first = limit.first.filter(|b| alive.contains(b));
    let order = first
        .into_iter()
        .chain(alive.iter().copied().filter(|&b| Some(b) != first));
    for b in order {
        let prev = branches[b].last();
        let sigma = branches[b].predict(step);
        match scan.eigenpair(vb, sigma, prev.x.clone(), prev.y.clone(), ws) {
            Ok(state) if state.lambda.im > 1e-7 * mag(state.lambda) => {
                if limit.enforced {
                    let (ratio, _) = branch_trapezoid_ratio(prev, &state, limit);
                    if ratio > 1.0 {
                        return Tracking {
                            states,
                            reals: Vec::new(),
                            verdict: Verdict::TooLong,
                            worst: ratio,
                            failed: Some(b),
                        };
                    }
                }
                states.push((b, state));
            }
            _ => complete = false,
        }
    }
    // In the order of `alive`, whichever branch went first.
    states.sort_by_key(|(b, _)| *b);
    let unverified = |states| Tracking {
        states,
        reals: Vec::new(),
        verdict: Verdict::Unverified,
        worst: f64::INFINITY,
        failed: None,
    };
    if !complete {
        return unverified(states);
    }
    let mut reals = Vec::with_capacity(real_roots.len());
    for r in real_roots {
        let sigma = C64::new((r.lambda + step * r.dlambda).re, 0.0);
        match scan.eigenpair(vb, sigma, r.x.clone(), r.y.clone(), ws) {
            Ok(p) if p.lambda.im.abs() <= 1e-9 * mag(p.lambda) => reals.push(p),
            _ => return unverified(states),
        }
    }
    let found: Vec<C64> = states.iter().map(|(_, p)| p.lambda).collect();
    let matching = match_branches(branches, alive, &found, step);
    if !matching.unambiguous {
        return Tracking {
            states,
            reals: Vec::new(),
            verdict: Verdict::Ambiguous,
            worst: matching.worst,
            failed: None,
        };
    }
    if matching.pairs.iter().any(|&(b, j)| alive[j] != b) {
        return unverified(states);
    }
    let (tr1, tr2) = scan.state_traces(vb);
    let (mut s1, mut s2, mut a1, mut a2) = (0.0, 0.0, 0.0, 0.0);
    for l in &found {
        s1 += 2.0 * l.re;
        s2 += 2.0 * (l * l).re;
        a1 += 2.0 * mag(*l);
        a2 += 2.0 * l.norm_sqr();
    }
    for r in &reals {
        let l = r.lambda.re;
        s1 += l;
        s2 += l * l;
        a1 += l.abs();
        a2 += l * l;
    }
    if (s1 - tr1).abs() > 1e-6 * a1 || (s2 - tr2).abs() > 1e-6 * a2 {
        return unverified(states);
    }
    // Distinct real roots: two trackers on one root would leave another unaccounted for only if
    // the sums conspired; reject outright.
    for i in 0..reals.len() {
        for j in i + 1..reals.len() {
            if (reals[i].lambda - reals[j].lambda).norm()
                <= 1e-9 * reals[i].lambda.norm().max(1e-300)
            {
                return unverified(states);
            }
        }
    }
    Tracking {
        states,
        reals,
        verdict: Verdict::Verified,
        worst: matching.worst,
        failed: None,
    }
}

pub(super) struct Matching {
    pub(super) pairs: Vec<(usize, usize)>,
    pub(super) unmatched_branches: Vec<usize>,
    pub(super) unmatched_found: Vec<usize>,
    pub(super) unambiguous: bool,
    /// Largest ratio of a match's distance to the distance of the nearest other candidate (other
    /// root for its prediction, other prediction for its root), over the oscillatory matches;
    /// the matching is ambiguous when it exceeds [`AMBIGUOUS`].
    pub(super) worst: f64,
}

/// Greedy nearest-prediction assignment of the eigenvalues `found` at V + h to the live branches.
pub(super) fn match_branches(
    branches: &[Branch],
    alive: &[usize],
    found: &[C64],
    h: f64,
) -> Matching {
    let preds: Vec<C64> = alive.iter().map(|&b| branches[b].predict(h)).collect();
    let (np, nf) = (preds.len(), found.len());
    // dist[i * nf + j]: prediction i to root j.
    let mut dist: Vec<f64> = Vec::with_capacity(np * nf);
    for p in &preds {
        for f in found {
            dist.push(mag(p - f));
        }
    }
    let mut used_p = vec![false; np];
    let mut used_f = vec![false; nf];
    let mut pairs = Vec::new();
    let mut worst: f64 = 0.0;
    // Pairs in increasing distance (ties in index order), each taken if both ends are free.
    loop {
        let mut next: Option<(f64, usize, usize)> = None;
        for i in (0..np).filter(|&i| !used_p[i]) {
            for j in (0..nf).filter(|&j| !used_f[j]) {
                let d = dist[i * nf + j];
                if next.is_none_or(|(best, _, _)| d.total_cmp(&best).is_lt()) {
                    next = Some((d, i, j));
                }
            }
        }
        let Some((d, i, j)) = next else {
            break;
        };
        used_p[i] = true;
        used_f[j] = true;
        pairs.push((alive[i], j));
        if near_real(found[j]) {
            continue;
        }
        // The match must be clearly closer than any other candidate for this prediction, and
        // the prediction clearly closer to it than any other prediction.
        let other_f = (0..nf)
            .filter(|&jj| jj != j)
            .map(|jj| dist[i * nf + jj])
            .fold(f64::INFINITY, f64::min);
        let other_p = (0..np)
            .filter(|&ii| ii != i)
            .map(|ii| dist[ii * nf + j])
            .fold(f64::INFINITY, f64::min);
        let ratio = d / other_f.min(other_p);
        worst = worst.max(if ratio.is_nan() { f64::INFINITY } else { ratio });
    }
    Matching {
        pairs,
        unmatched_branches: (0..preds.len())
            .filter(|&i| !used_p[i])
            .map(|i| alive[i])
            .collect(),
        unmatched_found: (0..found.len()).filter(|&j| !used_f[j]).collect(),
        unambiguous: worst <= AMBIGUOUS,
        worst,
    }
}
