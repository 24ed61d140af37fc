//! The adaptive scan on the leading K modes and its step control, repeated on more modes when
//! a check of the reduction fails.

use super::branches::{
    match_branches, near_axis, near_real, pass_ratio, track, trapezoid_test, Branch, StepLimit,
    Tracking, TrapezoidTest, Verdict, AMBIGUOUS,
};
use super::confirm::confirm;
use super::hermite::{dips_below, hermite_maxima};
use super::qep::{Qep, Workspace};
use super::truncation::{
    diagonal_root, left_out_damping, left_out_rises, truncated_modes_failing, truncation_failing,
    Coupling,
};
use super::{mag, Eigenpair, FlutterPoint, StabilityOptions, C64};
use crate::error::NumericalError;
use crate::system::ModalSystem;

/// The lowest flutter point below the ceiling, and the number of scan speeds.
pub(super) fn flutter(
    sys: &ModalSystem,
    opts: &StabilityOptions,
    ws: &mut Workspace,
) -> Result<(Option<FlutterPoint>, usize), NumericalError> {
    let r = search(sys, opts, None, ws)?;
    Ok((r.best, r.speeds))
}

/// Where a recording search stops: past the zero-damping instability speed V_inst (the lower of
/// the flutter speed found and `divergence`), at `factor` V_inst, and at the ceiling at most.
#[derive(Debug, Clone, Copy)]
pub(super) struct Record {
    /// The divergence speed below the ceiling.
    pub(super) divergence: Option<f64>,
    /// How far past V_inst the branches are followed (1.15: the speed margin of MIL-A-8870C).
    pub(super) factor: f64,
    /// The least number of modes to scan (those whose branches are wanted).
    pub(super) modes: usize,
}

impl Record {
    /// The speed up to which the branches are followed when the flutter speed found is `best`.
    pub(super) fn top(&self, best: Option<f64>, v_max: f64) -> f64 {
        let inst = match (best, self.divergence) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        inst.map_or(v_max, |v| (self.factor * v).min(v_max))
    }
}

/// The branches a recording search followed, from rest up to `top`, on the system `system`
/// (the scanned modes first, as `order` maps them to the original ones).
pub(super) struct Tracked {
    /// The flutter point (of [`flutter`], bit for bit).
    pub(super) best: Option<FlutterPoint>,
    /// Scan speeds up to the flutter point (those of [`flutter`]).
    pub(super) speeds: usize,
    /// The branches, each followed from its first state to `top` or to where it ends.
    pub(super) branches: Vec<Branch>,
    /// The speed up to which they were followed.
    pub(super) top: f64,
    /// The system the branches' vectors belong to: the original one reordered by `order`.
    pub(super) system: Option<ModalSystem>,
    /// Scanned mode i of `system` is mode `order[i]` of the original one.
    pub(super) order: Vec<usize>,
}

/// The flutter search of [`flutter`]; with `record`, it also follows every branch of its
/// scanning model past the flutter speed to [`Record::top`] and returns them. The flutter point
/// is that of [`flutter`] in every case. When a check of the reduction fails after the flutter
/// point is found, or the scan that found it took over from a failed one (so that its branches
/// do not start at rest), the branches are followed again from rest on the grown set of modes.
pub(super) fn search(
    sys: &ModalSystem,
    opts: &StabilityOptions,
    record: Option<Record>,
    ws: &mut Workspace,
) -> Result<Tracked, NumericalError> {
    let n = sys.n;
    let k = if opts.scan_modes == 0 {
        n
    } else {
        opts.scan_modes.min(n)
    };
    // A reduced scan carries its own validity checks; when one fails its answer is trusted only
    // up to its last passed check, and a scan on the modes that failed added to the scanned set
    // (and k/4 more, two at least) takes over there, up to the whole model, where nothing is
    // left to check (docs/model.md section 10). The scanned modes come first in a reordered
    // system.
    // The modes whose branches are wanted: a left-out one whose damping ratio may not rise
    // throughout is scanned (from rest) once the flutter point is found.
    let wanted = record.map_or(0, |r| r.modes.min(n));
    let mut scanned: Vec<usize> = (0..k).collect();
    let mut speeds = 0;
    // Where the next scan takes over: the last passed check of the one that failed, with its
    // branches labelled by their original mode indices.
    let mut resume: Option<Resume> = None;
    // The flutter point once found; then only the branches are still wanted.
    let mut found: Option<Option<FlutterPoint>> = None;
    let mut to_best = 0;
    loop {
        let k = scanned.len();
        let order = scan_order(&scanned, n);
        let reordered = (scanned[k - 1] != k - 1).then(|| sys.reordered(&order));
        let from_rest = resume.is_none();
        // The wanted modes left out of this scan, watched (numbered as in the reordered system).
        let watched: Vec<usize> = (k..n).filter(|&i| order[i] < wanted).collect();
        let r = scan(
            reordered.as_ref().unwrap_or(sys),
            opts,
            k,
            resume.as_ref().map(|r| r.relabelled(&order)),
            record.map(|r| (r, watched)),
            ws,
        )?;
        let before = speeds;
        speeds += r.speeds;
        let relabel = |p: FlutterPoint| FlutterPoint {
            mode: order.get(p.mode).copied().unwrap_or(p.mode),
            ..p
        };
        let passed = k == n || r.failing.is_empty();
        if found.is_none() && (passed || r.best.is_some()) {
            found = Some(r.best.map(relabel));
            to_best = before + r.speeds_to_best.unwrap_or(r.speeds);
        }
        if let Some(best) = found {
            if record.is_none() || (passed && from_rest && r.unsure.is_empty()) {
                return Ok(Tracked {
                    best,
                    speeds: to_best,
                    branches: r.branches,
                    top: r.top,
                    system: reordered,
                    order,
                });
            }
            // The branches are wanted from rest: on this set of modes, or on the grown one when
            // a check failed or a wanted left-out mode may not rise throughout.
            resume = None;
            if passed && !r.unsure.is_empty() {
                grow_scanned(&mut scanned, r.unsure.iter().map(|&i| order[i]), n);
                continue;
            }
            if passed {
                continue;
            }
        } else if let Some(next) = r.resume {
            // A scan that failed before any check of its own passed leaves the take-over point
            // where it was (its own start).
            resume = Some(next.in_order(&order));
        }
        grow_scanned(&mut scanned, r.failing.iter().map(|&i| order[i]), n);
    }
}

/// The modes in the order of a scan on the sorted set `scanned` of n: the scanned ones first.
pub(super) fn scan_order(scanned: &[usize], n: usize) -> Vec<usize> {
    scanned
        .iter()
        .copied()
        .chain((0..n).filter(|i| scanned.binary_search(i).is_err()))
        .collect()
}

/// The scanned set (sorted, of n modes) after a failed check: the modes that failed added, then
/// the lowest others up to k/4 more in all (rounded down, two at least), and all n once that
/// is three quarters of them.
pub(super) fn grow_scanned(
    scanned: &mut Vec<usize>,
    failing: impl IntoIterator<Item = usize>,
    n: usize,
) {
    let k = scanned.len();
    scanned.extend(failing);
    scanned.sort_unstable();
    scanned.dedup();
    let target = k + (k / GROWTH).max(2);
    let mut next = 0;
    while scanned.len() < target.min(n) {
        while scanned.binary_search(&next).is_ok() {
            next += 1;
        }
        scanned.insert(scanned.partition_point(|&i| i < next), next);
    }
    if scanned.len() * 4 >= 3 * n {
        *scanned = (0..n).collect();
    }
}

/// Where a repeated scan takes over from a failed one (see [`flutter`]): the speed of the failed
/// scan's last passed check of the reduction, its step there, and its branches' states there
/// with their mode labels. Below that speed the failed scan's answer (no instability) stands:
/// every check up to it passed (assumption A3 covers the speeds between checkpoints). Labels
/// and vectors are in the numbering of the scanned system, or of the original one between two
/// scans ([`Resume::in_order`], [`Resume::relabelled`]).
struct Resume {
    speed: f64,
    step: f64,
    branches: Vec<(usize, Eigenpair)>,
}

impl Resume {
    /// From the numbering of the system reordered by `order` to the original one (vectors
    /// padded with zeros to all n modes).
    fn in_order(self, order: &[usize]) -> Self {
        let n = order.len();
        let lift = |v: &[C64]| {
            let mut out = vec![C64::new(0.0, 0.0); n];
            for (i, &z) in v.iter().enumerate() {
                out[order[i]] = z;
            }
            out
        };
        Self {
            branches: self
                .branches
                .into_iter()
                .map(|(mode, p)| {
                    let mode = order.get(mode).copied().unwrap_or(usize::MAX);
                    let (x, y) = (lift(&p.x), lift(&p.y));
                    (mode, Eigenpair { x, y, ..p })
                })
                .collect(),
            ..self
        }
    }

    /// From the original numbering to that of the system reordered by `order`.
    fn relabelled(&self, order: &[usize]) -> Self {
        let mut at = vec![usize::MAX; order.len()];
        for (i, &o) in order.iter().enumerate() {
            at[o] = i;
        }
        let permute = |v: &[C64]| order.iter().map(|&o| v[o]).collect::<Vec<_>>();
        Self {
            speed: self.speed,
            step: self.step,
            branches: self
                .branches
                .iter()
                .map(|(mode, p)| {
                    let mode = at.get(*mode).copied().unwrap_or(usize::MAX);
                    let (x, y) = (permute(&p.x), permute(&p.y));
                    (mode, Eigenpair { x, y, ..p.clone() })
                })
                .collect(),
        }
    }
}

/// A failed reduced scan is repeated on at least 1/GROWTH more modes, so that the repeats are
/// bounded (geometric growth); beyond three quarters of the modes the whole model is scanned.
const GROWTH: usize = 4;

/// Speed ratio between two checkpoints of the reduction's validity on a reduced scan (the
/// estimates grow with V, see docs/model.md section 10).
const CHECKPOINT_RATIO: f64 = 2.0;

/// The outcome of one [`scan`].
struct Scan {
    best: Option<FlutterPoint>,
    speeds: usize,
    /// The left-out modes that failed a check of the modal reduction (the scan stopped there;
    /// empty when every check passed).
    failing: Vec<usize>,
    /// Where a repeated scan may take over when a check failed (none when none had passed).
    resume: Option<Resume>,
    /// The speeds up to the step that found `best`, when found.
    speeds_to_best: Option<usize>,
    /// The watched left-out modes whose estimated damping ratio did not rise by more than its
    /// error over some step (they may have a dip or a fall: scan them).
    unsure: Vec<usize>,
    /// The branches followed (to the flutter point, or with [`Record`] to [`Scan::top`]).
    branches: Vec<Branch>,
    /// The speed the scan reached.
    top: f64,
}

/// The adaptive scan on the leading `k` modes, with the confirmation of its candidates on the
/// full model. For k < n it also checks, at every accepted speed, that the reduction is valid
/// ([`truncated_modes_failing`], [`truncation_failing`]), and stops with the modes that failed
/// if not.
///
/// Each step [v, vb] takes the new states of the branches from tracking or the dense solve
/// ([`Scanner::propose`]), may be rejected by the trapezoid test and retried shorter, and once
/// accepted extends the branches and collects the candidates on it ([`Scanner::extend`]), checks
/// the reduction ([`Scanner::reduction_holds`]), starts the branches born on it and confirms the
/// candidates on the full model ([`Scanner::confirm_candidates`]).
fn scan(
    sys: &ModalSystem,
    opts: &StabilityOptions,
    k: usize,
    resume: Option<Resume>,
    record: Option<(Record, Vec<usize>)>,
    ws: &mut Workspace,
) -> Result<Scan, NumericalError> {
    let (record, watched) = match record {
        Some((r, w)) => (Some(r), w),
        None => (None, Vec::new()),
    };
    // Each watched mode's estimated damping ratio and its error at the last accepted speed.
    let mut watch: Vec<Option<(f64, f64)>> = watched
        .iter()
        .map(|&i| left_out_damping(sys, &Coupling::new(sys, k), i - k, 0.0))
        .collect();
    let mut unsure: Vec<usize> = Vec::new();
    // Steps scale with the ceiling when it is small, so that the search takes a bounded number
    // of speeds on every accepted setting.
    let min_step = opts.min_step.min(1e-5 * opts.v_max);
    let max_step = opts.max_step;
    let mut s = Scanner::new(sys, opts, k);
    let (mut v, mut h) = (0.0, max_step.min(opts.v_max));
    if let Some(r) = resume {
        if s.resume_at(&r, ws)? {
            (v, h) = (r.speed, r.step.clamp(min_step, max_step));
        }
    }
    let mut speeds = 0;
    // The last passed check of the reduction: its speed and the step that reached it.
    let mut passed: Option<(f64, f64)> = None;
    let mut best: Option<FlutterPoint> = None;
    let mut speeds_to_best = None;
    // Where the scan ends: at the flutter point, or with `record` at its top.
    let end = |best: Option<FlutterPoint>| match (record, best) {
        (_, None) => opts.v_max,
        (None, Some(_)) => v_min_stop(),
        (Some(r), Some(b)) => r.top(Some(b.speed), opts.v_max),
    };
    while v < end(best) {
        let vb = (v + h).min(end(best));
        let step = vb - v;
        let can_refine = step > min_step;
        let alive: Vec<usize> = (0..s.branches.len())
            .filter(|&b| s.branches[b].last().speed == v)
            .collect();
        speeds += 1;
        let limit = StepLimit {
            speed: vb,
            step,
            enforced: can_refine,
            tolerance: opts.step_tolerance,
            zeta: s.zeta,
            hump_margin: opts.hump_margin,
            first: s.last_failure,
        };
        let proposal = match s.propose(&alive, &limit, ws)? {
            Proposal::Retry(ratio) => {
                h = step * shrink(ratio);
                continue;
            }
            Proposal::States(p) => p,
        };
        let test = trapezoid_test(&s.branches, &proposal.states, &limit);
        if can_refine && (proposal.failed || test.ratio > 1.0) {
            s.last_failure = test.branch;
            h = step * shrink(test.ratio);
            continue;
        }
        // Two branches passing close within the step: shorter steps resolve the pass (the
        // separation and the relative motion it is measured against scale as 1 and h).
        let passing = pass_ratio(
            proposal
                .states
                .iter()
                .map(|(b, p)| (s.branches[*b].last(), p)),
            step,
            s.zeta,
            opts.hump_margin,
        );
        if can_refine && passing > 1.0 {
            h = step * (0.7 / passing).clamp(0.1, 0.5);
            continue;
        }
        // Accept the step [v, vb] and collect the candidates on it.
        s.real_roots = proposal.reals;
        let last_step = vb >= opts.v_max || (best.is_some() && vb >= end(best));
        let candidates = s.extend(proposal.states, &test, step, last_step);
        for (slot, &i) in watch.iter_mut().zip(&watched) {
            if unsure.contains(&i) {
                continue;
            }
            let now = left_out_damping(sys, &s.coupling, i - k, vb);
            if !left_out_rises(*slot, now) {
                unsure.push(i);
            }
            *slot = now;
        }
        match s.reduction_failures(vb, last_step || !candidates.is_empty()) {
            Some(failing) if !failing.is_empty() => {
                let resume = passed.map(|(speed, step)| Resume {
                    speed,
                    step,
                    branches: s
                        .branches
                        .iter()
                        .filter_map(|b| {
                            let p = b.history.iter().rev().find(|p| p.speed == speed)?;
                            Some((b.mode, p.clone()))
                        })
                        .collect(),
                });
                return Ok(Scan {
                    best,
                    speeds,
                    failing,
                    resume,
                    speeds_to_best,
                    unsure,
                    branches: s.branches,
                    top: v,
                });
            }
            Some(_) => passed = Some((vb, step)),
            None => {}
        }
        s.start_branches(vb, &proposal.found, &proposal.unmatched, ws);
        if best.is_none() {
            best = s.confirm_candidates(&candidates, vb, step, ws)?;
            if best.is_some() {
                speeds_to_best = Some(speeds);
            }
        }
        v = vb;
        // Both the trapezoid residual and the prediction error that the matching measures are
        // third order in the step: aim the next step at a fraction of either limit.
        let ratio = test.ratio.max(proposal.worst_match / AMBIGUOUS);
        h = (step * grow(ratio).min(0.7 / passing.max(1e-300))).clamp(min_step, max_step);
    }
    Ok(Scan {
        best,
        speeds,
        failing: Vec::new(),
        resume: None,
        speeds_to_best,
        unsure,
        branches: s.branches,
        top: v,
    })
}

/// The end of a scan that stops at its flutter point: any speed below the one it reached.
fn v_min_stop() -> f64 {
    f64::NEG_INFINITY
}

/// The state of one [`scan`] between its steps.
struct Scanner<'a> {
    opts: &'a StabilityOptions,
    zeta: f64,
    /// The scanning model (k modes) and the full model on which candidates are confirmed.
    scan: Qep<'a>,
    full: Qep<'a>,
    /// Whether the scan is on fewer modes than the full model, and its coupling to the rest.
    reduced: bool,
    coupling: Coupling,
    branches: Vec<Branch>,
    /// Real roots of the scanning model at the last accepted speed (none at rest).
    real_roots: Vec<Eigenpair>,
    /// The branch that failed the trapezoid test of the last rejected step, if any.
    last_failure: Option<usize>,
    /// The speed of the last check of the reduction.
    last_check: f64,
}

/// What [`Scanner::propose`] makes of a step.
enum Proposal {
    /// The step is too long: retry it shortened by [`shrink`] of this ratio.
    Retry(f64),
    /// The new states, still to pass the trapezoid test.
    States(Proposed),
}

/// The new states of a step, from tracking or from the dense solve.
struct Proposed {
    /// The live branches matched at the end of the step, with their new states.
    states: Vec<(usize, Eigenpair)>,
    /// The real roots of the scanning model there.
    reals: Vec<Eigenpair>,
    /// The oscillatory roots of the dense solve (none when tracking verified the step), and
    /// those no branch matched: new branches, born from real roots.
    found: Vec<C64>,
    unmatched: Vec<usize>,
    /// The worst ratio of the step's matching (`Matching::worst`).
    worst_match: f64,
    /// The iteration from a root of the dense solve failed for a branch (its state is missing).
    failed: bool,
}

impl<'a> Scanner<'a> {
    fn new(sys: &'a ModalSystem, opts: &'a StabilityOptions, k: usize) -> Self {
        // The scan only locates candidates: eigenvalues to ~1e-7 suffice. Confirmation on the full
        // model converges to round-off.
        let scan = Qep::new(sys, k, 1e-3);
        let branches = scan
            .at_rest()
            .into_iter()
            .enumerate()
            .map(|(mode, p)| Branch::new(mode, p))
            .collect();
        Self {
            opts,
            zeta: opts.damping_required,
            scan,
            full: Qep::new(sys, sys.n, 1e-6),
            reduced: k < sys.n,
            coupling: Coupling::new(sys, k),
            branches,
            real_roots: Vec::new(),
            last_failure: None,
            last_check: 0.0,
        }
    }

    /// The new states of the live branches `alive` at the end of the step of `limit`.
    ///
    /// Cheap path: follow every branch from its prediction, verified by the trace identities
    /// ([`track`]). Global path: all eigenvalues of the scanning state matrix, matched to the
    /// branches ([`Scanner::dense`]); needed whenever real roots appear or vanish or the cheap
    /// path cannot vouch for itself.
    fn propose(
        &mut self,
        alive: &[usize],
        limit: &StepLimit,
        ws: &mut Workspace,
    ) -> Result<Proposal, NumericalError> {
        let k = self.scan.k;
        let tracking = (2 * alive.len() + self.real_roots.len() == 2 * k).then(|| {
            track(
                &self.scan,
                &self.branches,
                alive,
                &self.real_roots,
                limit,
                ws,
            )
        });
        // Shorten without the dense solve a step that tracking shows too long: the dense path
        // judges the step by the same predictions (it would find the same roots, and more, near
        // them) and by the same trapezoid tolerance on the branches that did converge.
        if let (true, Some(t)) = (limit.enforced, &tracking) {
            let ratio = match t.verdict {
                Verdict::Ambiguous => t.worst / AMBIGUOUS,
                Verdict::TooLong => {
                    self.last_failure = t.failed;
                    t.worst
                }
                Verdict::Unverified => trapezoid_test(&self.branches, &t.states, limit).ratio,
                Verdict::Verified => 0.0,
            };
            if ratio > 1.0 {
                return Ok(Proposal::Retry(ratio));
            }
        }
        match tracking {
            Some(Tracking {
                states,
                reals,
                verdict: Verdict::Verified,
                worst,
                ..
            }) => Ok(Proposal::States(Proposed {
                states,
                reals,
                found: Vec::new(),
                unmatched: Vec::new(),
                worst_match: worst,
                failed: false,
            })),
            // Branches tracking did follow keep their states where the dense solve agrees.
            other => self.dense(other.map_or(Vec::new(), |t| t.states), alive, limit, ws),
        }
    }

    /// The step by the dense solve: all eigenvalues of the scanning state matrix at its end,
    /// matched to the live branches. The states in `known` (from tracking) are kept for the
    /// branches whose match they agree with; the others are refined from their root.
    fn dense(
        &self,
        mut known: Vec<(usize, Eigenpair)>,
        alive: &[usize],
        limit: &StepLimit,
        ws: &mut Workspace,
    ) -> Result<Proposal, NumericalError> {
        let (vb, step, can_refine) = (limit.speed, limit.step, limit.enforced);
        let (scan, branches) = (&self.scan, &self.branches);
        let count = scan.oscillatory_eigenvalues(vb, ws)?;
        let found: Vec<C64> = ws.eigs[..count].to_vec();
        let roots: Vec<C64> = ws.eigs[count..count + ws.real_count].to_vec();
        let mut reals = Vec::new();
        for &r in &roots {
            if let Ok(p) = scan.born(vb, r, ws) {
                reals.push(p);
            }
        }
        let matching = match_branches(branches, alive, &found, step);
        // Branches may only vanish or appear next to the real axis: on the stable side, or on
        // the unstable side as a pair born from two real roots that met there (after a
        // divergence; no crossing follows such a pair, a crossing is from below), two real roots
        // gone for each. Such a birth is not disorder: halving the step to catch the pair nearer
        // its birth would cost many speeds (draw 89 of `time_wide`: 90 of its 464).
        let merged = self.real_roots.len().saturating_sub(roots.len());
        let born_unstable = matching
            .unmatched_found
            .iter()
            .filter(|&&j| !near_real(found[j]))
            .count();
        let orderly = matching.unmatched_branches.iter().all(|&b| {
            near_real(branches[b].last().lambda)
                || branches[b].predict(step).im < 0.5 * branches[b].last().lambda.im
        }) && matching
            .unmatched_found
            .iter()
            .all(|&j| near_axis(found[j]))
            && 2 * born_unstable <= merged;
        if can_refine && !(matching.unambiguous && orderly) {
            return Ok(Proposal::Retry(matching.worst / AMBIGUOUS));
        }
        let mut failed = false;
        let mut states = Vec::with_capacity(matching.pairs.len());
        for &(b, j) in &matching.pairs {
            if let Some(i) = known
                .iter()
                .position(|(kb, p)| *kb == b && mag(p.lambda - found[j]) <= 1e-7 * mag(found[j]))
            {
                states.push(known.swap_remove(i));
                continue;
            }
            let prev = branches[b].last();
            match scan.eigenpair(vb, found[j], prev.x.clone(), prev.y.clone(), ws) {
                Ok(p) => states.push((b, p)),
                Err(e) if !can_refine => return Err(e),
                Err(_) => {
                    failed = true;
                    break;
                }
            }
        }
        Ok(Proposal::States(Proposed {
            states,
            reals,
            found,
            unmatched: matching.unmatched_found,
            worst_match: matching.worst,
            failed,
        }))
    }

    /// Appends the accepted step's `states` to their branches and returns the candidates on it:
    /// (branch, history index of the step's start) for every branch that crosses the boundary,
    /// comes within the hump margin of it at an interior maximum, or rises towards it at the
    /// ceiling.
    fn extend(
        &mut self,
        states: Vec<(usize, Eigenpair)>,
        test: &TrapezoidTest,
        step: f64,
        last_step: bool,
    ) -> Vec<(usize, usize)> {
        let zeta = self.zeta;
        let mut candidates: Vec<(usize, usize)> = Vec::new();
        for (b, state) in states {
            let prev = self.branches[b].last();
            let (ma, da) = prev.margin(zeta);
            let (mb, db) = state.margin(zeta);
            let scale = mag(prev.lambda).max(mag(state.lambda));
            let margin = (self.opts.hump_margin + 4.0 * test.residual) * scale;
            // At rest every branch sits on the boundary (m = 0 for zeta = 0) and leaves it.
            let below = ma < 0.0 || (prev.speed == 0.0 && ma <= 0.0 && da < 0.0);
            let crossing = below && mb >= 0.0;
            let hump = below
                && hermite_maxima(ma, da, mb, db, step)
                    .iter()
                    .any(|&(_, value)| value >= -margin);
            let rising_at_ceiling = last_step && below && mb >= -margin && db > 0.0;
            // Under a requirement a branch starts above the boundary; its damping ratio can rise
            // past zeta_req and fall back within one step, the interpolant dipping below and
            // coming back: the fall back is a crossing (docs/model.md section 10, step 3).
            let dip = zeta > 0.0 && !below && dips_below(ma, da, mb, db, step, margin);
            self.branches[b].history.push(state);
            if crossing || hump || rising_at_ceiling || dip {
                candidates.push((b, self.branches[b].history.len() - 2));
            }
        }
        candidates
    }

    /// The checks of the reduction at the accepted speed `vb`, on every left-out mode and every
    /// branch: at checkpoints spaced geometrically in speed (to give up early), and wherever
    /// `forced` (at the ceiling and where a candidate is found). Both estimates grow with V
    /// (docs/model.md section 10, assumption A3). Returns the left-out modes that fail them,
    /// sorted (empty when the reduction holds), or `None` when no check was due (and always for
    /// a scan on all modes).
    fn reduction_failures(&mut self, vb: f64, forced: bool) -> Option<Vec<usize>> {
        let checkpoint = vb >= CHECKPOINT_RATIO * self.last_check || forced;
        if checkpoint {
            self.last_check = vb;
        }
        if !(self.reduced && checkpoint) {
            return None;
        }
        let (zeta, hump) = (self.zeta, self.opts.hump_margin);
        let mut failing = truncated_modes_failing(self.scan.sys, &self.coupling, vb, zeta);
        for b in self.branches.iter().filter(|b| b.last().speed == vb) {
            failing.extend(truncation_failing(
                &self.coupling,
                &self.scan,
                b.last(),
                zeta,
                hump,
            ));
        }
        failing.sort_unstable();
        failing.dedup();
        Some(failing)
    }

    /// Replaces the branches at rest by the roots of the scanning model at the speed of
    /// `resume`, from its dense solve. Each branch of the failed scan is followed onto this
    /// model from its state there (its vectors extended by zeros over the modes new to the
    /// scan) and keeps its label when it lands unambiguously on a root of the dense solve; the
    /// other oscillatory roots start branches labelled with the nearest diagonal root of a mode
    /// not yet labelled; the real roots are followed as at any step. Returns false, leaving the
    /// scan to start at rest, when a root cannot be refined or a branch below the boundary in
    /// the failed scan is on or above it here.
    fn resume_at(&mut self, resume: &Resume, ws: &mut Workspace) -> Result<bool, NumericalError> {
        let v = resume.speed;
        let k = self.scan.k;
        let count = self.scan.oscillatory_eigenvalues(v, ws)?;
        let found: Vec<C64> = ws.eigs[..count].to_vec();
        let roots: Vec<C64> = ws.eigs[count..count + ws.real_count].to_vec();
        let mut taken: Vec<Option<Branch>> = (0..count).map(|_| None).collect();
        for (mode, p) in &resume.branches {
            let (x, y) = (p.x[..k].to_vec(), p.y[..k].to_vec());
            let Ok(q) = self.scan.eigenpair(v, p.lambda, x, y, ws) else {
                continue;
            };
            let mut near: Vec<(f64, usize)> =
                (0..count).map(|j| (mag(found[j] - q.lambda), j)).collect();
            near.sort_by(|a, b| a.0.total_cmp(&b.0));
            let second = near.get(1).map_or(f64::INFINITY, |n| n.0);
            if let Some(&(d, j)) = near.first() {
                if taken[j].is_none() && d <= AMBIGUOUS * second {
                    taken[j] = Some(Branch::new(*mode, q));
                }
            }
        }
        let labelled: Vec<usize> = taken.iter().flatten().map(|b| b.mode).collect();
        let mut free: Vec<(usize, C64)> = (0..k)
            .filter(|m| !labelled.contains(m))
            .map(|m| (m, diagonal_root(self.scan.sys, m, v)))
            .collect();
        let mut branches = Vec::with_capacity(count);
        for (j, branch) in taken.into_iter().enumerate() {
            if let Some(b) = branch {
                branches.push(b);
                continue;
            }
            let Ok(p) = self.scan.born(v, found[j], ws) else {
                return Ok(false);
            };
            let nearest = (0..free.len())
                .min_by(|&a, &b| mag(free[a].1 - p.lambda).total_cmp(&mag(free[b].1 - p.lambda)));
            let mode = nearest.map_or(usize::MAX, |i| free.swap_remove(i).0);
            branches.push(Branch::new(mode, p));
        }
        // A branch that the failed scan had below the boundary at V_c (as every branch at zero
        // damping) but that this model puts on or above it has crossed unseen: the failed
        // scan's check passed with it within the hump margin, and its candidate was on the step
        // whose check failed. Taking over at V_c would never look at it (only branches below
        // the boundary at a step's start are), so this scan starts from rest instead.
        let zeta = self.zeta;
        for b in &branches {
            let was_below = resume
                .branches
                .iter()
                .find(|(mode, _)| *mode == b.mode)
                .map_or(zeta == 0.0, |(_, p)| p.margin(zeta).0 < 0.0);
            if was_below && b.last().margin(zeta).0 >= 0.0 {
                return Ok(false);
            }
        }
        let mut reals = Vec::with_capacity(roots.len());
        for r in roots {
            let Ok(p) = self.scan.born(v, r, ws) else {
                return Ok(false);
            };
            reals.push(p);
        }
        self.branches = branches;
        self.real_roots = reals;
        Ok(true)
    }

    /// Unmatched eigenvalues `found[unmatched]` of the dense solve at `vb` start new branches
    /// (born from real roots).
    fn start_branches(&mut self, vb: f64, found: &[C64], unmatched: &[usize], ws: &mut Workspace) {
        for &j in unmatched {
            if let Ok(p) = self.scan.born(vb, found[j], ws) {
                self.branches.push(Branch::new(usize::MAX, p));
            }
        }
    }

    /// The lowest flutter point below the ceiling among the `candidates` of the accepted step
    /// ending at `vb`, each confirmed on the full model up to two steps beyond the step.
    fn confirm_candidates(
        &self,
        candidates: &[(usize, usize)],
        vb: f64,
        step: f64,
        ws: &mut Workspace,
    ) -> Result<Option<FlutterPoint>, NumericalError> {
        let v_max = self.opts.v_max;
        let mut best: Option<FlutterPoint> = None;
        for &(b, ia) in candidates {
            let window = (vb + 2.0 * step).min(v_max);
            if let Some(point) = confirm(&self.full, &self.branches[b], ia, self.zeta, window, ws)?
            {
                let point = FlutterPoint {
                    mode: self.branches[b].mode,
                    ..point
                };
                if point.speed <= v_max && best.is_none_or(|p| point.speed < p.speed) {
                    best = Some(point);
                }
            }
        }
        Ok(best)
    }
}

/// The fraction of the step limits (trapezoid tolerance, matching ambiguity) that the next step
/// aims at.
const STEP_TARGET: f64 = 0.3;

/// Factor for the next step after an accepted one whose error was `ratio` times its limit, for an
/// error third order in the step.
fn grow(ratio: f64) -> f64 {
    (STEP_TARGET / ratio).cbrt().clamp(0.5, 2.0)
}

/// Factor for the retried step after a rejected one whose error was `ratio` (> 1) times its limit.
fn shrink(ratio: f64) -> f64 {
    if ratio.is_finite() {
        (STEP_TARGET / ratio).cbrt().clamp(0.25, 0.5)
    } else {
        0.5
    }
}
