//! One scan of the finite-state model on its leading modes: the branches it follows, the step
//! control, the births of roots.

use super::coupling::Coupling;
use super::nep::Nep;
use super::options::{Search, DROP_DAMPING, MAX_SCAN_STEPS};
use crate::aero::finite_state::{ModalMatrices, UnsteadySystem};
use crate::eig::{self, EigWorkspace};
use crate::error::{Error, NumericalError};
use crate::stability::branches::{near_real, pass_ratio, predict, AMBIGUOUS};
use crate::stability::hermite::{dips_below, hermite_maxima};
use crate::stability::{mag, Eigenpair, FlutterPoint, C64, ZERO};

/// A followed branch: its states at the accepted speeds.
pub(super) struct Branch {
    pub(super) history: Vec<Eigenpair>,
    /// Whether it is still followed (it has not become a real pair).
    pub(super) alive: bool,
}

impl Branch {
    pub(super) fn last(&self) -> &Eigenpair {
        self.history.last().expect("a branch has a state")
    }
}

/// Why a reduced scan stopped.
pub(super) enum Outcome {
    /// The answer on this scanning model (the speeds solved).
    Done(Option<FlutterPoint>),
    /// A validity check of the reduction failed for these left-out modes: scan on more modes,
    /// taking over at the last speed where every check of this scan passed (`None`: none of its
    /// own checks passed).
    Refine(Option<Resume>, Vec<usize>),
    /// A scan that took over found a root already growing at its first speed, which the checks
    /// of the scan it took over from exclude: scan again from rest on the same modes.
    FromRest,
}

/// Where a repeated scan takes over from a failed one: the last speed at which every check of
/// the failed scan passed (below it the failed scan's answer, no flutter, stands: docs/model.md
/// section 12), the speeds it had accepted up to there (for the birth search) and its last
/// accepted step.
#[derive(Clone)]
pub(super) struct Resume {
    pub(super) speed: f64,
    pub(super) accepted: Vec<f64>,
    pub(super) step: f64,
}

/// One scan on a scanning model, with the full model for checks and confirmation.
pub(super) struct Scan<'a> {
    pub(super) scan_sys: &'a UnsteadySystem,
    pub(super) red: Nep<'a>,
    pub(super) full: Nep<'a>,
    /// Whether the scanning model leaves modes out (the checks apply).
    pub(super) reduced: bool,
    pub(super) opts: &'a Search,
    pub(super) dim: usize,
    pub(super) buf: Vec<f64>,
    pub(super) eigs: Vec<C64>,
    pub(super) ws: EigWorkspace,
    pub(super) speeds: usize,
    /// The full model arranged for the left-out-mode check (only when modes are left out).
    pub(super) coupling: Option<Coupling>,
}

impl<'a> Scan<'a> {
    pub(super) fn new(
        scan_sys: &'a UnsteadySystem,
        full: &'a ModalMatrices,
        opts: &'a Search,
    ) -> Self {
        let dim = scan_sys.minimal_state_dim();
        Self {
            scan_sys,
            red: Nep::new(scan_sys.matrices()),
            full: Nep::new(full),
            reduced: scan_sys.dofs() < full.n,
            opts,
            dim,
            buf: vec![0.0; dim * dim],
            eigs: vec![ZERO; dim],
            ws: EigWorkspace::new(dim),
            speeds: 0,
            coupling: (scan_sys.dofs() < full.n).then(|| Coupling::new(full)),
        }
    }

    /// The roots of the scanning model at `v` in the closed upper half plane (the real ones
    /// included, to which a branch can go), with the scale of the spectrum.
    pub(super) fn roots(&mut self, v: f64) -> Result<(Vec<C64>, f64), NumericalError> {
        self.speeds += 1;
        self.scan_sys.write_minimal_state_matrix(v, &mut self.buf);
        eig::eigenvalues(&mut self.buf, self.dim, &mut self.eigs, &mut self.ws)?;
        let scale = self.eigs.iter().map(|z| mag(*z)).fold(0.0, f64::max);
        let tiny = 1e-9 * scale.max(1.0);
        let roots = self
            .eigs
            .iter()
            .filter(|z| z.im > -tiny)
            .map(|z| {
                if z.im.abs() <= tiny {
                    C64::new(z.re, 0.0)
                } else {
                    *z
                }
            })
            .collect();
        Ok((roots, tiny))
    }

    /// The scan from the first speed, or from where a failed scan stopped (`resume`).
    pub(super) fn run(&mut self, resume: Option<&Resume>) -> Result<Outcome, Error> {
        let zeta = self.opts.damping_required;
        let v_max = self.opts.v_max;
        let mut v = resume.map_or(self.opts.v_start(), |r| r.speed);
        let (roots, tiny) = self.roots(v)?;
        let mut branches = Vec::new();
        for z in roots.into_iter().filter(|z| z.im > 0.0) {
            let Some(p) = self.polish(v, z, &[], &[])? else {
                continue;
            };
            // A root already growing at the first speed (a low-speed instability of the
            // model) is unstable from there on. Above the boundary of a damping requirement
            // every branch starts (its damping ratio grows from 0 at rest): only its fall back
            // to zeta_req from above counts, as in the quasi-steady search. A root within
            // round-off of the axis (a top Ritz mode at a small V, whose aerodynamic damping is
            // below the round-off of its frequency) is judged on the full model, as a scan of
            // the whole model from rest judges it.
            if p.lambda.re >= -tiny {
                match self.full.root(v, p.lambda, &p.x, &p.y) {
                    Ok(q) if q.lambda.re >= 0.0 => {
                        if resume.is_some() {
                            return Ok(Outcome::FromRest);
                        }
                        return Ok(Outcome::Done(Some(point(&q))));
                    }
                    Ok(_) => {}
                    // Within round-off of the axis on the stable side, the scanning model's
                    // judgement stands when the full model's iteration fails.
                    Err(_) if p.lambda.re < 0.0 => {}
                    Err(e) => return Err(e.into()),
                }
            }
            branches.push(Branch {
                history: vec![p],
                alive: true,
            });
        }
        if self.reduced {
            let failing = self.failing(&branches, v);
            if !failing.is_empty() {
                return Ok(Outcome::Refine(None, failing));
            }
        }
        // Checkpoints: the first speed, then each doubling (A3 of docs/model.md section 10: the
        // estimates grow with V).
        let mut checked_at = v;
        // The accepted speeds, for the birth search (a repeated scan's begin with those of the
        // scan it takes over from).
        let mut accepted = resume.map_or_else(|| vec![v], |r| r.accepted.clone());
        // The first step to 1e-3 v_max; the step control lengthens it from there.
        let mut h = resume.map_or(9.0 * v, |r| r.step);
        // The last speed where every check passed, where a repeated scan takes over.
        let mut passed = Resume {
            speed: v,
            accepted: accepted.clone(),
            step: h,
        };
        for _ in 0..MAX_SCAN_STEPS {
            if v >= v_max {
                return Ok(Outcome::Done(None));
            }
            let v1 = (v + h).min(v_max);
            let step = v1 - v;
            let Some((states, roots, tiny, worst_match)) = self.step(&branches, v, v1)? else {
                h = (0.5 * step).max(self.opts.min_step());
                continue;
            };
            // Trapezoid consistency of the branches that matter.
            let mut ratio: f64 = 0.0;
            let mut residual: f64 = 0.0;
            for (b, p) in &states {
                let a = branches[*b].last();
                let r = mag(p.lambda - a.lambda - (a.dlambda + p.dlambda) * (0.5 * step))
                    / mag(p.lambda);
                let (m, _) = p.margin(zeta);
                let allowed = self.opts.step_tolerance.max(0.25 * (-m) / mag(p.lambda));
                ratio = ratio.max(r / allowed);
                if m + 4.0 * r * mag(p.lambda) >= -self.opts.hump_margin * mag(p.lambda) {
                    residual = residual.max(r);
                }
            }
            if ratio > 1.0 && self.opts.can_refine(step) {
                h = (step * (0.8 / ratio.cbrt()).clamp(0.2, 0.8)).max(self.opts.min_step());
                continue;
            }
            // Two branches passing close within the step (as in the quasi-steady scan,
            // `branches::pass_ratio`): shorter steps resolve the pass.
            let passing = pass_ratio(
                states.iter().map(|(b, p)| (branches[*b].last(), p)),
                step,
                zeta,
                self.opts.hump_margin,
            );
            if passing > 1.0 && self.opts.can_refine(step) {
                h = (step * (0.7 / passing).clamp(0.1, 0.5)).max(self.opts.min_step());
                continue;
            }
            // Accepted: candidates on (v, v1).
            let at_ceiling = v1 >= v_max;
            let mut candidates = Vec::new();
            // At zero damping, a branch on the unstable side at both ends of the step: one that
            // began within round-off of the axis, judged stable there on the full model (draw
            // 1117 of `time_wide`, a top Ritz mode near 0.4 MHz whose aerodynamic damping is
            // negative and proportional to V). No crossing of its own marks it; the full model's
            // lowest unstable speed is searched for as for a root born unstable (at zero damping
            // only, below).
            let mut stays_unstable = false;
            for (b, p) in &states {
                let a = branches[*b].last();
                let (m0, d0) = a.margin(zeta);
                let (m1, d1) = p.margin(zeta);
                let lam = mag(p.lambda);
                let margin = self.opts.hump_margin * lam + 4.0 * residual * lam;
                // Falls to the boundary from below only (see the first speed).
                let below = m0 < 0.0;
                let crossing = below && m1 >= 0.0;
                let hump = below
                    && hermite_maxima(m0, d0, m1, d1, step)
                        .iter()
                        .any(|&(_, mv)| mv > -margin);
                let ceiling = below && at_ceiling && d1 > 0.0 && m1 > -margin;
                // Above the boundary at the start (under a requirement): a damping ratio that
                // rises past zeta_req and falls back within the step.
                let dip = zeta > 0.0 && !below && dips_below(m0, d0, m1, d1, step, margin);
                if crossing || hump || ceiling || dip {
                    candidates.push(*b);
                }
                stays_unstable |= !below && m1 >= 0.0;
            }
            for (b, p) in states.iter().cloned() {
                let br = &mut branches[b];
                br.history.push(p);
            }
            // A real root on the unstable side on a step that starts below the first divergence:
            // a pair that no branch followed (too heavily damped, near the origin) may have
            // crossed the axis within the step and split into two real roots there (draw 618 of
            // `time_wide`, M = 18).
            let split = self.opts.divergence.is_none_or(|d| v < d)
                && roots.iter().any(|z| z.im == 0.0 && z.re > tiny);
            let born_unstable = self.retire_and_bear(&mut branches, v1, roots, tiny)?;
            // Under a requirement every branch starts above the boundary (module docs), and so
            // does a root born there: only the zero-damping search, whose speed caps this one's
            // (`unsteady::analyse_parts_with`), looks for instabilities born between steps.
            let (born_unstable, split) = (
                zeta == 0.0 && (born_unstable || stays_unstable),
                zeta == 0.0 && split,
            );
            let doubled = v1 >= 2.0 * checked_at;
            if self.reduced && (doubled || at_ceiling || !candidates.is_empty()) {
                let failing = self.failing(&branches, v1);
                if !failing.is_empty() {
                    return Ok(Outcome::Refine(Some(passed), failing));
                }
                checked_at = v1;
                passed.speed = v1;
                passed.accepted.clone_from(&accepted);
                passed.accepted.push(v1);
                passed.step = step;
            }
            if !candidates.is_empty() || born_unstable || split {
                let mut best: Option<FlutterPoint> = None;
                if born_unstable {
                    best = self.birth(&accepted, v1, false)?;
                }
                if split {
                    // Looked for below the divergence, where the real roots that reach the
                    // unstable side through the origin are not yet there.
                    let top = match self.opts.divergence {
                        Some(d) if d <= v1 => d * (1.0 - 1e-9),
                        _ => v1,
                    };
                    if let Some(f) = self.birth(&accepted, top, true)? {
                        if best.is_none_or(|g| f.speed < g.speed) {
                            best = Some(f);
                        }
                    }
                }
                for b in candidates {
                    let br = &branches[b];
                    let ia = br.history.len() - 2;
                    if let Some(f) = self.confirm(br, ia, (v1 + step).min(v_max))? {
                        if best.is_none_or(|g| f.speed < g.speed) {
                            best = Some(f);
                        }
                    }
                }
                if best.is_some() {
                    return Ok(Outcome::Done(best));
                }
            }
            v = v1;
            accepted.push(v);
            // As in the quasi-steady scan: the trapezoid residual and the matching's prediction
            // error are both third order in the step; aim at a fraction of either limit, and at
            // most quadruple the step (up to 16 times, most such steps came back ambiguous, a
            // dense solve wasted on each; at most twice, the smooth scan of the paper's C1
            // steered plate took 14 speeds instead of 10).
            let ratio = ratio.max(worst_match / AMBIGUOUS);
            h = (step
                * (0.8 / ratio.max(1e-4).cbrt())
                    .clamp(0.5, 4.0)
                    .min(0.7 / passing.max(1e-300)))
            .clamp(self.opts.min_step(), self.opts.max_step);
        }
        Err(NumericalError::ScanSteps {
            scan: "unsteady (finite-state)",
            steps: MAX_SCAN_STEPS,
            speed: v,
        }
        .into())
    }

    /// The states of the live branches at `v1`, matched to their predictions among the scanning
    /// model's roots; `None` when the matching is ambiguous (the step is to be shortened).
    /// Also returns the roots, their round-off scale and the worst ratio of a match's distance
    /// to the next nearest root's (ambiguous above [`AMBIGUOUS`]).
    #[allow(clippy::type_complexity)]
    pub(super) fn step(
        &mut self,
        branches: &[Branch],
        v0: f64,
        v1: f64,
    ) -> Result<Option<(Vec<(usize, Eigenpair)>, Vec<C64>, f64, f64)>, NumericalError> {
        let (roots, tiny) = self.roots(v1)?;
        let step = v1 - v0;
        let mut taken = vec![false; roots.len()];
        let mut worst: f64 = 0.0;
        let mut out = Vec::new();
        for (b, br) in branches.iter().enumerate() {
            if !br.alive {
                continue;
            }
            let a = br.last();
            let pred = predict(&br.history, step);
            let mut order: Vec<(f64, usize)> = roots
                .iter()
                .enumerate()
                .map(|(j, z)| (mag(*z - pred), j))
                .collect();
            order.sort_by(|p, q| p.0.total_cmp(&q.0));
            let Some(&(d1, j)) = order.first() else {
                return Ok(None);
            };
            let d2 = order.get(1).map_or(f64::INFINITY, |p| p.0);
            // As in the quasi-steady matching, a root about to become (or just born from) a
            // real pair is irrelevant to flutter: its match may be ambiguous.
            let clear = d1 <= AMBIGUOUS * d2 || near_real(roots[j]);
            if (!clear || taken[j]) && self.opts.can_refine(step) {
                return Ok(None);
            }
            taken[j] = true;
            if !near_real(roots[j]) {
                worst = worst.max(d1 / d2);
            }
            if roots[j].im <= 0.0 {
                // Gone to the real axis: no longer an oscillation. Only a branch about to become
                // a real pair, or heavily damped at the start and by its prediction, may go there
                // within a step; another may have crossed the boundary on its way (draw 2233 of
                // `time_wide`: a 0.04 Hz branch with damping ratio 0.21 at 4.20 m/s crosses at
                // 4.42 m/s and is two real roots at 4.75 m/s).
                let heavy = |z: C64| -z.re > DROP_DAMPING * mag(z);
                let may_go = near_real(a.lambda) || (heavy(a.lambda) && heavy(pred));
                if !may_go && self.opts.can_refine(step) {
                    return Ok(None);
                }
                continue;
            }
            match self.polish(v1, roots[j], &a.x, &a.y) {
                Ok(Some(p)) => out.push((b, p)),
                // Heavily damped: no longer followed (reborn when it can be polished again).
                Ok(None) => {}
                Err(_) if self.opts.can_refine(step) => return Ok(None),
                Err(e) => return Err(e),
            }
        }
        Ok(Some((out, roots, tiny, worst)))
    }

    /// Marks the branches that became real pairs (or were not matched) and starts a branch for
    /// every oscillatory root of the scanning model at `v1` that no branch follows. Returns
    /// whether one is born on the unstable side (from two real roots, one of them positive:
    /// after a divergence).
    pub(super) fn retire_and_bear(
        &mut self,
        branches: &mut Vec<Branch>,
        v1: f64,
        roots: Vec<C64>,
        tiny: f64,
    ) -> Result<bool, Error> {
        let zeta = self.opts.damping_required;
        let mut unstable = false;
        for br in branches.iter_mut() {
            let p = br.last();
            if p.speed < v1 || near_real(p.lambda) {
                br.alive = false;
            }
        }
        for z in roots.into_iter().filter(|z| z.im > 0.0) {
            let followed = branches
                .iter()
                .filter(|b| b.alive)
                .any(|b| mag(b.last().lambda - z) <= 1e3 * tiny);
            if !followed && !near_real(z) {
                let Some(p) = self.polish(v1, z, &[], &[])? else {
                    continue;
                };
                unstable |= p.margin(zeta).0 >= 0.0;
                branches.push(Branch {
                    history: vec![p],
                    alive: true,
                });
            }
        }
        Ok(unstable)
    }

    /// A root `z` of the scanning model's state matrix polished on T_K, with its vectors (from
    /// `x`, `y` if known). The iteration can fail near a defective root (where a pair meets the
    /// real axis); a heavily damped root (damping ratio above [`DROP_DAMPING`]), far from the
    /// boundary, is then not followed (`None`) and a root nearer the boundary is an error.
    pub(super) fn polish(
        &mut self,
        v: f64,
        z: C64,
        x: &[C64],
        y: &[C64],
    ) -> Result<Option<Eigenpair>, NumericalError> {
        match self.red.root(v, z, x, y) {
            Ok(p) => Ok(Some(p)),
            Err(_) if -z.re > DROP_DAMPING * mag(z) => Ok(None),
            Err(e) => Err(e),
        }
    }
}

/// The flutter point of a root on the boundary (a branch born later, no in-vacuo mode label).
pub(super) fn point(p: &Eigenpair) -> FlutterPoint {
    FlutterPoint {
        speed: p.speed,
        frequency_hz: p.lambda.im / std::f64::consts::TAU,
        mode: usize::MAX,
    }
}
