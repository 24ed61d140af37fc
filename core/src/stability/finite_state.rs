//! The tracked flutter search of the finite-state unsteady model (docs/model.md section 12),
//! built like the quasi-steady search of section 10 but on the model's own eigenproblem.
//!
//! Eliminating the lag states leaves the nonlinear eigenproblem of the n modal coordinates
//! T(lambda, V) r = 0 (`ModalMatrices`), whose roots are the finite-state matrix's eigenvalues
//! other than its lag poles. The search:
//!
//! 1. **Scan** the Galerkin projection on the leading K wet modes (default 6): at each speed
//!    all eigenvalues of its minimal finite-state matrix (order 2K + 2r, dense), matched to the
//!    branches' predictions (a step whose matching is ambiguous is shortened), each polished on
//!    T_K by two-sided Rayleigh-functional iteration, which also gives the left and right vectors
//!    and so dlambda/dV = -y^H T_V x / y^H T_lambda x. The trapezoid residual of every branch that
//!    matters sizes the steps, as in section 10.
//! 2. **Candidates** from the cubic Hermite interpolant of each branch's margin
//!    m = Re lambda + zeta |lambda| on each accepted step: a sign change, an interior maximum within
//!    the hump margin, a branch rising near the boundary at the ceiling.
//! 3. **Confirmation on the full model**: the candidate is lifted to all n modes and followed on
//!    T_n; its maximum and crossing are located there, so the reported speed is a root of the
//!    full model.
//! 4. **Validity of the reduction**: at checkpoints (the first speed, doubling speeds, the
//!    ceiling, every candidate) every left-out mode's root, estimated to second order in its
//!    coupling from its own diagonal term T_jj, must stay clear of the boundary, and every
//!    branch's first-order truncation shift (the Schur complement on the left-out modes) must be
//!    small against its distance from the boundary or the hump margin. When a check fails, the
//!    modes that failed are added to the scanned set (which grows by at least k/4 modes, two at
//!    least, up to all n modes), and the scan on it takes over at the last speed where every
//!    check passed.
//!
//! A real root on the unstable side below the first divergence can only be one of a pair that
//! crossed the axis unseen (too heavily damped to be followed, near the origin): it starts the
//! birth search, by bisection on the full model's dense envelope with the real roots included.

use super::branches::{near_real, pass_ratio, predict, AMBIGUOUS};
use super::confirm::{crossing, dip_bottom, extremum};
use super::hermite::{dips_below, hermite_maxima};
use super::scan::{grow_scanned, scan_order};
use super::{mag, Eigenpair, FlutterPoint, C64, ZERO};
use crate::eig::{self, EigWorkspace};
use crate::error::{Error, NumericalError};
use crate::linalg::SplitLu;
use crate::theodorsen::JONES;
use crate::unsteady::{ModalMatrices, UnsteadySystem};

/// Options of the tracked finite-state search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Search {
    /// Analysis ceiling (m/s).
    pub(crate) v_max: f64,
    /// Required damping ratio zeta_req.
    pub(crate) damping_required: f64,
    /// Modes K of the scanning model.
    pub(crate) scan_modes: usize,
    /// Damping-ratio margin within which a local maximum is confirmed on the full model.
    pub(crate) hump_margin: f64,
    /// Largest scan step (m/s).
    pub(crate) max_step: f64,
    /// Relative trapezoid consistency required of each branch that matters on a step.
    pub(crate) step_tolerance: f64,
    /// The full model's lowest divergence speed below `v_max` (`None`: none). Below it a real
    /// root can reach the unstable side only as one of a pair that crossed the axis.
    pub(crate) divergence: Option<f64>,
}

impl Search {
    /// The quasi-steady search's defaults (section 10) at the ceiling `v_max` and required
    /// damping ratio `zeta`, for a model whose lowest divergence speed below `v_max` is
    /// `divergence`.
    pub(crate) fn new(v_max: f64, zeta: f64, divergence: Option<f64>) -> Self {
        Self {
            v_max,
            damping_required: zeta,
            scan_modes: 6,
            hump_margin: 0.02,
            max_step: 15.0,
            step_tolerance: 2e-3,
            divergence,
        }
    }

    /// The smallest step (m/s): steps are not shortened below it, and a matching that is still
    /// ambiguous there is taken nearest-first.
    fn min_step(&self) -> f64 {
        (1e-3f64).min(1e-5 * self.v_max)
    }

    /// Whether a step of `step` m/s may still be shortened: above the smallest step by more
    /// than round-off (V + min_step - V can exceed min_step by an ulp of V: a comparison
    /// without the margin rejected such a step, shortened it to the smallest step and rejected
    /// it again, 100,000 times, on draw 91 of `a_scan_at_the_smallest_step_goes_on`).
    fn can_refine(&self, step: f64) -> bool {
        step > self.min_step() * (1.0 + 1e-9)
    }

    /// The first speed scanned: the lag poles -beta_j are proportional to V, so V = 0 is
    /// degenerate; below it every branch leaves the axis into the left half plane.
    fn v_start(&self) -> f64 {
        1e-4 * self.v_max
    }
}

/// Iterations of the Rayleigh-functional iteration on T (it converges cubically: 2 to 4 from a
/// dense eigenvalue, up to about 10 from a prediction).
const NEP_ITERATIONS: usize = 40;
/// Relative change of lambda at which the iteration stops.
const NEP_TOLERANCE: f64 = 1e-13;
/// Relative step below which an iteration whose steps stopped shrinking is taken as converged
/// to round-off (see [`NEP_TOLERANCE`]).
const NEP_STAGNATION: f64 = 1e-10;
/// Scan steps at most (each at least the smallest step: a bound, never reached in practice).
const MAX_SCAN_STEPS: usize = 100_000;
/// How far inside the stable side a left-out mode's estimate must stay (as in section 10).
const TRUNCATION_SAFETY: f64 = 4.0;
/// A root whose polishing fails is dropped when its damping ratio exceeds this (it is far from
/// the boundary and is followed again once it can be polished).
const DROP_DAMPING: f64 = 0.5;
/// The largest relative size of the neglected terms at which a left-out mode's second-order
/// estimate is trusted (beyond it the mode is too strongly coupled: scan on more modes).
const MAX_MIXING: f64 = 0.25;
/// Safety factor on the first-order truncation shift of a branch.
const SHIFT_SAFETY: f64 = 2.0;
/// Bisection steps locating the birth of a root on the unstable side.
const REFINE_ITERATIONS: usize = 60;

/// Jones' lift deficiency C_J = c0 + sum_j A_j beta_j / (lambda + beta_j), beta_j = b_j V / b,
/// with dC_J/dlambda and dC_J/dV.
fn jones(lambda: C64, v: f64, b: f64) -> (C64, C64, C64) {
    let c0 = 1.0 - JONES[0].0 - JONES[1].0;
    let (mut c, mut cl, mut cv) = (C64::new(c0, 0.0), ZERO, ZERO);
    for (a, bj) in JONES {
        let beta = bj * v / b;
        let inv = 1.0 / (lambda + beta);
        c += a * beta * inv;
        cl -= a * beta * inv * inv;
        cv += a * bj / b * lambda * inv * inv;
    }
    (c, cl, cv)
}

/// Complex weights of a matrix c_m Mt + c_a Da + c_w Wt + c_d D + c_o Omega^2.
#[derive(Debug, Clone, Copy)]
struct Weights {
    m: C64,
    a: C64,
    w: C64,
    d: C64,
    o: f64,
}

/// The weights of T, dT/dlambda and dT/dV at (lambda, V).
fn weights(rho: f64, b: f64, lambda: C64, v: f64) -> [Weights; 3] {
    let (c, cl, cv) = jones(lambda, v, b);
    let rv = rho * v;
    let t = Weights {
        m: lambda * lambda,
        a: lambda * rv,
        w: c * rv * v,
        d: c * rv * lambda,
        o: 1.0,
    };
    let tl = Weights {
        m: 2.0 * lambda,
        a: C64::new(rv, 0.0),
        w: cl * rv * v,
        d: (c + lambda * cl) * rv,
        o: 0.0,
    };
    let tv = Weights {
        m: ZERO,
        a: lambda * rho,
        w: c * (2.0 * rv) + cv * rv * v,
        d: (c + cv * v) * rho * lambda,
        o: 0.0,
    };
    [t, tl, tv]
}

/// y^H X x for the four matrices and Omega^2.
#[derive(Debug, Clone, Copy)]
struct Forms {
    m: C64,
    a: C64,
    w: C64,
    d: C64,
    o: C64,
}

impl Forms {
    fn of(&self, w: &Weights) -> C64 {
        w.m * self.m + w.a * self.a + w.w * self.w + w.d * self.d + w.o * self.o
    }
}

/// The nonlinear eigenproblem T(lambda, V) of one model with its workspace.
struct Nep<'a> {
    m: &'a ModalMatrices,
    /// Absolute round-off floor of a root: 1e-15 of the largest natural frequency.
    floor: f64,
    lu: SplitLu,
    ur: Vec<f64>,
    ui: Vec<f64>,
}

impl<'a> Nep<'a> {
    fn new(m: &'a ModalMatrices) -> Self {
        let top = m.omega2.iter().fold(0.0f64, |a, &w| a.max(w.abs()));
        Self {
            m,
            floor: 1e-15 * top.sqrt(),
            lu: SplitLu::new(m.n),
            ur: vec![0.0; m.n],
            ui: vec![0.0; m.n],
        }
    }

    /// Entry (i, j) of the weighted matrix.
    fn entry(&self, w: &Weights, i: usize, j: usize) -> C64 {
        let n = self.m.n;
        let ij = i * n + j;
        let mut z = w.m * self.m.mt[ij] + w.a * self.m.da[ij] + w.w * self.m.wt[ij];
        z += w.d * self.m.dd[ij];
        if i == j {
            z += w.o * self.m.omega2[i];
        }
        z
    }

    /// The forms y^H X x of the five matrices.
    fn forms(&self, x: &[C64], y: &[C64]) -> Forms {
        let n = self.m.n;
        let mut f = Forms {
            m: ZERO,
            a: ZERO,
            w: ZERO,
            d: ZERO,
            o: ZERO,
        };
        for i in 0..n {
            let yi = y[i].conj();
            let (mut sm, mut sa, mut sw, mut sd) = (ZERO, ZERO, ZERO, ZERO);
            let row = i * n..(i + 1) * n;
            for ((((&mt, &da), &wt), &dd), &xj) in self.m.mt[row.clone()]
                .iter()
                .zip(&self.m.da[row.clone()])
                .zip(&self.m.wt[row.clone()])
                .zip(&self.m.dd[row])
                .zip(x)
            {
                sm += mt * xj;
                sa += da * xj;
                sw += wt * xj;
                sd += dd * xj;
            }
            f.m += yi * sm;
            f.a += yi * sa;
            f.w += yi * sw;
            f.d += yi * sd;
            f.o += yi * self.m.omega2[i] * x[i];
        }
        f
    }

    /// Factorises T(lambda, V).
    fn factor(&mut self, w: &Weights) {
        let n = self.m.n;
        let mut scale: f64 = 0.0;
        {
            let (re, im) = self.lu.parts_mut(n);
            for i in 0..n {
                for j in 0..n {
                    let ij = i * n + j;
                    let mut z = w.m * self.m.mt[ij] + w.a * self.m.da[ij] + w.w * self.m.wt[ij];
                    z += w.d * self.m.dd[ij];
                    if i == j {
                        z += w.o * self.m.omega2[i];
                    }
                    re[ij] = z.re;
                    im[ij] = z.im;
                    scale = scale.max(z.re.abs() + z.im.abs());
                }
            }
        }
        self.lu.factor(1e-300f64.max(1e-18 * scale));
    }

    /// Solves T u = b (or T^H u = b with `adjoint`) in place.
    fn solve(&mut self, b: &mut [C64], adjoint: bool) {
        let n = self.m.n;
        for (i, z) in b.iter().enumerate().take(n) {
            self.ur[i] = z.re;
            self.ui[i] = z.im;
        }
        if adjoint {
            self.lu.solve_adjoint_split(&mut self.ur, &mut self.ui);
        } else {
            self.lu.solve_split(&mut self.ur, &mut self.ui);
        }
        for (i, z) in b.iter_mut().enumerate().take(n) {
            *z = C64::new(self.ur[i], self.ui[i]);
        }
    }

    /// The root of T at speed `v` near `lambda` by two-sided Rayleigh-functional iteration from
    /// the vectors `x`, `y` (shorter vectors, from a model on fewer modes, are padded with zeros).
    fn root(
        &mut self,
        v: f64,
        lambda: C64,
        x: &[C64],
        y: &[C64],
    ) -> Result<Eigenpair, NumericalError> {
        let n = self.m.n;
        let pad = |s: &[C64]| -> Vec<C64> {
            let mut out: Vec<C64> = (0..n).map(|i| s.get(i).copied().unwrap_or(ZERO)).collect();
            if crate::linalg::norm(&out) == 0.0 {
                out.iter_mut()
                    .enumerate()
                    .for_each(|(i, z)| *z = C64::new(1.0 + 0.1 * i as f64, 0.0));
            }
            crate::linalg::normalize(&mut out);
            out
        };
        let (mut x, mut y) = (pad(x), pad(y));
        let mut lam = lambda;
        let mut last_step = f64::INFINITY;
        let fail = NumericalError::Refinement {
            speed: v,
            re: lambda.re,
            im: lambda.im,
        };
        for _ in 0..NEP_ITERATIONS {
            let [t, tl, _] = weights(self.m.rho, self.m.b, lam, v);
            // Inverse iteration with T(lambda) nearly singular: the solves are dominated by the
            // right and left null vectors.
            self.factor(&t);
            self.solve(&mut x, false);
            self.solve(&mut y, true);
            if !(crate::linalg::norm(&x).is_finite() && crate::linalg::norm(&y).is_finite()) {
                return Err(fail);
            }
            crate::linalg::normalize(&mut x);
            crate::linalg::normalize(&mut y);
            let f = self.forms(&x, &y);
            let step = f.of(&t) / f.of(&tl);
            if !step.re.is_finite() || !step.im.is_finite() {
                return Err(fail);
            }
            lam -= step;
            // Converged, or stagnant at round-off: the iteration converges cubically, so a step
            // that no longer shrinks while already tiny is the noise of T's factorisation (a
            // slow root of a plate whose aerodynamic terms set the scale of T, where the
            // frequency floor is too fine).
            let stagnant =
                mag(step) >= last_step && mag(step) <= NEP_STAGNATION * mag(lam) + self.floor;
            last_step = mag(step);
            if mag(step) <= NEP_TOLERANCE * mag(lam) + self.floor || stagnant {
                let [_, tl, tv] = weights(self.m.rho, self.m.b, lam, v);
                let f = self.forms(&x, &y);
                let dlambda = -f.of(&tv) / f.of(&tl);
                if !(dlambda.re.is_finite() && dlambda.im.is_finite()) {
                    return Err(fail);
                }
                return Ok(Eigenpair {
                    speed: v,
                    lambda: lam,
                    dlambda,
                    x,
                    y,
                });
            }
        }
        Err(fail)
    }

    /// The root followed from `start` to speed `v` (predicted by its derivative).
    fn follow(&mut self, v: f64, start: &Eigenpair) -> Result<Eigenpair, NumericalError> {
        let guess = start.lambda + start.dlambda * (v - start.speed);
        self.root(v, guess, &start.x, &start.y)
    }
}

/// The root of T at `v` near `lambda` (from a dense solve), or `None` when the iteration
/// does not converge.
pub(crate) fn polish(m: &ModalMatrices, v: f64, lambda: C64) -> Option<C64> {
    Nep::new(m).root(v, lambda, &[], &[]).ok().map(|p| p.lambda)
}

/// A followed branch: its states at the accepted speeds.
struct Branch {
    history: Vec<Eigenpair>,
    /// Whether it is still followed (it has not become a real pair).
    alive: bool,
}

impl Branch {
    fn last(&self) -> &Eigenpair {
        self.history.last().expect("a branch has a state")
    }
}

/// Why a reduced scan stopped.
enum Outcome {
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
struct Resume {
    speed: f64,
    accepted: Vec<f64>,
    step: f64,
}

/// The flutter point of the finite-state model with the matrices `wet` (in the wet modes,
/// [`ModalMatrices::wet`]) and the number of speeds at which an
/// eigenproblem was solved.
pub(crate) fn flutter(
    wet: &ModalMatrices,
    opts: &Search,
) -> Result<(Option<FlutterPoint>, usize), Error> {
    flutter_taking_over(wet, opts).map(|(f, speeds, _)| (f, speeds))
}

/// [`flutter`], with the number of repeated scans that took over from a failed one.
fn flutter_taking_over(
    wet: &ModalMatrices,
    opts: &Search,
) -> Result<(Option<FlutterPoint>, usize, usize), Error> {
    let n = wet.n;
    let k = if opts.scan_modes == 0 {
        n
    } else {
        opts.scan_modes.min(n)
    };
    // As in the quasi-steady search (docs/model.md section 12, step 5): a failed scan's answer
    // stands up to its last passed check, where a scan on more modes takes over, with the modes
    // that failed first in a reordered model.
    let mut scanned: Vec<usize> = (0..k).collect();
    let mut speeds = 0;
    let mut resume: Option<Resume> = None;
    let mut take_overs = 0;
    loop {
        let k = scanned.len();
        let order = scan_order(&scanned, n);
        let reordered = (scanned[k - 1] != k - 1).then(|| wet.reordered(&order));
        let model = reordered.as_ref().unwrap_or(wet);
        let scan_sys = UnsteadySystem::scanning(model, k)?;
        let mut scan = Scan::new(&scan_sys, model, opts);
        let resumed = resume.is_some();
        let outcome = scan.run(resume.as_ref())?;
        speeds += scan.speeds;
        // A scan that took over and went on past its first speed.
        take_overs += usize::from(
            resumed && matches!(outcome, Outcome::Done(_) | Outcome::Refine(Some(_), _)),
        );
        match outcome {
            Outcome::Done(f) => return Ok((f, speeds, take_overs)),
            Outcome::Refine(from, failing) => {
                // A scan that fails before any check of its own passed keeps the earlier
                // take-over point.
                if from.is_some() {
                    resume = from;
                }
                grow_scanned(&mut scanned, failing.into_iter().map(|j| order[j]), n);
            }
            Outcome::FromRest => resume = None,
        }
    }
}

/// The full model's matrices arranged for the left-out-mode check: the transposes (so that
/// column j is a contiguous row) and the diagonals.
struct Coupling {
    mt_t: Vec<f64>,
    da_t: Vec<f64>,
    wt_t: Vec<f64>,
    dd_t: Vec<f64>,
    diag: [Vec<f64>; 4],
    omega: Vec<f64>,
}

impl Coupling {
    fn new(m: &ModalMatrices) -> Self {
        let n = m.n;
        let t = |v: &[f64]| -> Vec<f64> { (0..n * n).map(|ij| v[(ij % n) * n + ij / n]).collect() };
        let d = |v: &[f64]| -> Vec<f64> { (0..n).map(|i| v[i * n + i]).collect() };
        Self {
            mt_t: t(&m.mt),
            da_t: t(&m.da),
            wt_t: t(&m.wt),
            dd_t: t(&m.dd),
            diag: [d(&m.mt), d(&m.da), d(&m.wt), d(&m.dd)],
            omega: m.omega2.iter().map(|w| w.max(0.0).sqrt()).collect(),
        }
    }

    /// For mode j at its diagonal root mu with the weights `w` of T(mu): sum_{l != j} T_jl T_lj /
    /// T_ll, the largest sqrt |T_jl T_lj| / |T_ll| and the distance from mu to the nearest other
    /// uncoupled root i omega_l.
    fn second_order(&self, m: &ModalMatrices, j: usize, w: &Weights, mu: C64) -> (C64, f64, f64) {
        let n = m.n;
        let row = j * n..(j + 1) * n;
        let (mut sum, mut mixing, mut spacing) = (ZERO, 0.0f64, f64::INFINITY);
        let [dm, da, dw, dd] = &self.diag;
        for l in 0..n {
            if l == j {
                continue;
            }
            // Entry (j, l) of the matrices is entry (l, j) of their transposes.
            let jl = row.start + l;
            let t_jl = w.m * m.mt[jl] + w.a * m.da[jl] + w.w * m.wt[jl] + w.d * m.dd[jl];
            let t_lj = w.m * self.mt_t[jl]
                + w.a * self.da_t[jl]
                + w.w * self.wt_t[jl]
                + w.d * self.dd_t[jl];
            let t_ll = w.m * dm[l] + w.a * da[l] + w.w * dw[l] + w.d * dd[l] + w.o * m.omega2[l];
            let p = t_jl * t_lj;
            sum += p / t_ll;
            mixing = mixing.max((mag(p) / (t_ll.re * t_ll.re + t_ll.im * t_ll.im)).sqrt());
            spacing = spacing.min(mag(mu - C64::new(0.0, self.omega[l])));
        }
        (sum, mixing, spacing)
    }
}

/// One scan on a scanning model, with the full model for checks and confirmation.
struct Scan<'a> {
    scan_sys: &'a UnsteadySystem,
    red: Nep<'a>,
    full: Nep<'a>,
    /// Whether the scanning model leaves modes out (the checks apply).
    reduced: bool,
    opts: &'a Search,
    dim: usize,
    buf: Vec<f64>,
    eigs: Vec<C64>,
    ws: EigWorkspace,
    speeds: usize,
    /// The full model arranged for the left-out-mode check (only when modes are left out).
    coupling: Option<Coupling>,
}

impl<'a> Scan<'a> {
    fn new(scan_sys: &'a UnsteadySystem, full: &'a ModalMatrices, opts: &'a Search) -> Self {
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
    fn roots(&mut self, v: f64) -> Result<(Vec<C64>, f64), NumericalError> {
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
    fn run(&mut self, resume: Option<&Resume>) -> Result<Outcome, Error> {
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
    fn step(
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
    fn retire_and_bear(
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

    /// The lowest speed below v1 at which an oscillatory root of the full model is born on the
    /// unstable side, by bisection on the dense margin envelope of the full finite-state matrix
    /// between v1 and the last of the `accepted` speeds where the envelope is negative (rare: it
    /// follows a divergence); `None` if the full model has no such root at v1. With `real`, the
    /// envelope takes the real roots too (from below the first divergence, where a real root on
    /// the unstable side is one of a pair that crossed the axis as an oscillation: the bisection
    /// finds that crossing; when the root it ends on is real, it found the divergence, which is
    /// reported on its own, and the answer is `None`).
    fn birth(
        &mut self,
        accepted: &[f64],
        v1: f64,
        real: bool,
    ) -> Result<Option<FlutterPoint>, Error> {
        let zeta = self.opts.damping_required;
        let sys = UnsteadySystem::scanning(self.full.m, self.full.m.n)?;
        let dim = sys.minimal_state_dim();
        let mut buf = vec![0.0; dim * dim];
        let mut eigs = vec![ZERO; dim];
        let mut ws = EigWorkspace::new(dim);
        // The envelope and the root that sets it (a real one with a zero imaginary part).
        let mut envelope = |v: f64| -> Result<(f64, C64), NumericalError> {
            sys.write_minimal_state_matrix(v, &mut buf);
            eig::eigenvalues(&mut buf, dim, &mut eigs, &mut ws)?;
            let scale = eigs.iter().map(|z| mag(*z)).fold(0.0, f64::max);
            let tiny = 1e-9 * scale.max(1.0);
            Ok(eigs
                .iter()
                .filter(|z| z.im > tiny || (real && z.im.abs() <= tiny))
                .map(|z| {
                    let z = if z.im > tiny { *z } else { C64::new(z.re, 0.0) };
                    (z.re + zeta * mag(z), z)
                })
                .fold(
                    (f64::NEG_INFINITY, ZERO),
                    |a, b| if b.0 > a.0 { b } else { a },
                ))
        };
        let (g1, mut z) = envelope(v1)?;
        self.speeds += 1;
        if g1 < 0.0 {
            return Ok(None);
        }
        let mut hi = v1;
        let mut lo = None;
        for &v in accepted.iter().rev() {
            let (g, zv) = envelope(v)?;
            self.speeds += 1;
            if g < 0.0 {
                lo = Some(v);
                break;
            }
            (hi, z) = (v, zv);
        }
        let Some(mut lo) = lo else {
            // Unstable from the first speed on.
            return Ok((z.im > 0.0).then(|| FlutterPoint {
                speed: hi,
                frequency_hz: z.im / std::f64::consts::TAU,
                mode: usize::MAX,
            }));
        };
        for _ in 0..REFINE_ITERATIONS {
            if hi - lo <= 1e-10 * hi {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let (g, zm) = envelope(mid)?;
            self.speeds += 1;
            if g >= 0.0 {
                hi = mid;
                z = zm;
            } else {
                lo = mid;
            }
        }
        Ok((z.im > 0.0).then(|| FlutterPoint {
            speed: hi,
            frequency_hz: z.im / std::f64::consts::TAU,
            mode: usize::MAX,
        }))
    }

    /// A root `z` of the scanning model's state matrix polished on T_K, with its vectors (from
    /// `x`, `y` if known). The iteration can fail near a defective root (where a pair meets the
    /// real axis); a heavily damped root (damping ratio above [`DROP_DAMPING`]), far from the
    /// boundary, is then not followed (`None`) and a root nearer the boundary is an error.
    fn polish(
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

    /// The left-out modes for which the reduction fails its check at `v` for the live branches
    /// (docs/model.md section 12, step 5): each left-out mode that is not clear, and for a branch
    /// whose truncation shift is too large, the modes whose terms reach a tenth of the largest.
    /// Empty: the reduction is valid.
    fn failing(&self, branches: &[Branch], v: f64) -> Vec<usize> {
        let zeta = self.opts.damping_required;
        let full = &self.full;
        let m = full.m;
        let (n, k) = (m.n, self.red.m.n);
        // Left-out modes.
        let Some(c) = &self.coupling else {
            return Vec::new();
        };
        let mut failing = Vec::new();
        for j in k..n {
            let jj = j * n + j;
            let (mt, da, wt, dd) = (m.mt[jj], m.da[jj], m.wt[jj], m.dd[jj]);
            let rv = m.rho * v;
            let bq = rv * (da + dd) / mt;
            let disc = (m.omega2[j] + rv * v * wt) / mt - 0.25 * bq * bq;
            // (A NaN fails too.)
            if disc.is_nan() || disc <= 0.0 {
                failing.push(j);
                continue;
            }
            let mut mu = C64::new(-0.5 * bq, disc.sqrt());
            let diag = |mu: C64| {
                let [t, tl, _] = weights(m.rho, m.b, mu, v);
                let f = |w: &Weights| w.m * mt + w.a * da + w.w * wt + w.d * dd + w.o * m.omega2[j];
                (f(&t), f(&tl), t)
            };
            let mut converged = false;
            for _ in 0..30 {
                let (q, ql, _) = diag(mu);
                let s = q / ql;
                mu -= s;
                if !(mu.re.is_finite() && mu.im.is_finite()) {
                    break;
                }
                if mag(s) <= 1e-10 * mag(mu) {
                    converged = true;
                    break;
                }
            }
            if !converged || mu.im <= 0.0 {
                failing.push(j);
                continue;
            }
            let (_, ql, t) = diag(mu);
            // Second order: Delta = sum_{l != j} T_jl T_lj / (T_jj' T_ll) at mu, and the size of
            // the terms it neglects relative to it: the larger of the mixing of mode j with any
            // other (sqrt |T_jl T_lj| / |T_ll|) and |Delta| over the distance to the nearest other
            // uncoupled root.
            let (sum, mixing, spacing) = c.second_order(m, j, &t, mu);
            let delta = sum / ql;
            let eps = mixing.max(mag(delta) / spacing);
            let root = mu + delta;
            let bound =
                root.re + zeta * mag(root) + TRUNCATION_SAFETY * eps * mag(delta) * (1.0 + zeta);
            if eps.is_nan() || eps > MAX_MIXING || bound.is_nan() || bound >= 0.0 {
                failing.push(j);
            }
        }
        // Truncation shift of every live branch.
        let mut terms = vec![ZERO; n - k];
        for br in branches.iter().filter(|b| b.alive) {
            let p = br.last();
            let [t, tl, _] = weights(m.rho, m.b, p.lambda, p.speed);
            let mut num = ZERO;
            for (j, term) in (k..n).zip(terms.iter_mut()) {
                let (mut tx, mut yt) = (ZERO, ZERO);
                for i in 0..k {
                    tx += full.entry(&t, j, i) * p.x[i];
                    yt += p.y[i].conj() * full.entry(&t, i, j);
                }
                *term = yt * tx / full.entry(&t, j, j);
                num += *term;
            }
            let den = self.red.forms(&p.x, &p.y).of(&tl);
            let delta = mag(num) / mag(den);
            let (mm, _) = p.margin(zeta);
            let allowed = (self.opts.hump_margin * mag(p.lambda)).max(-mm);
            let shift = SHIFT_SAFETY * delta * (1.0 + zeta);
            if shift.is_nan() || shift > allowed {
                let largest = terms.iter().map(|z| mag(*z)).fold(0.0, f64::max);
                failing.extend(
                    (k..n)
                        .zip(&terms)
                        .filter(|(_, z)| mag(**z) >= 0.1 * largest || mag(**z).is_nan())
                        .map(|(j, _)| j),
                );
            }
        }
        failing.sort_unstable();
        failing.dedup();
        failing
    }

    /// Confirms a candidate of `branch` flagged on the step starting at history index `ia`, on
    /// the full model: the lowest crossing of m = 0 from below of the followed branch, searching
    /// up to the speed `window`.
    fn confirm(
        &mut self,
        branch: &Branch,
        ia: usize,
        window: f64,
    ) -> Result<Option<FlutterPoint>, NumericalError> {
        let zeta = self.opts.damping_required;
        let hist = &branch.history;
        let mut ia = ia;
        let lift = |full: &mut Nep, p: &Eigenpair| full.root(p.speed, p.lambda, &p.x, &p.y);
        let mut prev = lift(&mut self.full, &hist[ia])?;
        // Where the march goes on from when it starts at the end of the dip's step.
        let mut after_dip = None;
        if zeta > 0.0 && prev.margin(zeta).0 >= 0.0 && ia + 1 < hist.len() {
            // A dip below the boundary within the step (as in `confirm::confirm`): a point of it
            // below the boundary on the full model, at the lowest minimum of the scan's
            // interpolant, at the step's end, or by regula falsi towards the minimum.
            let below = |p: &Eigenpair| p.margin(zeta).0 < 0.0;
            let end = lift(&mut self.full, &hist[ia + 1])?;
            let low = match dip_bottom(&hist[ia], &hist[ia + 1], zeta) {
                Some(v) => {
                    let near = if v - prev.speed < end.speed - v {
                        &prev
                    } else {
                        &end
                    };
                    Some(self.full.follow(v, near)?).filter(below)
                }
                None => None,
            };
            let low = match low {
                Some(p) => Some(p),
                None if below(&end) => {
                    after_dip = Some(ia + 2);
                    Some(end)
                }
                None => {
                    let mut follow = |v, s: &Eigenpair| self.full.follow(v, s);
                    extremum(&mut follow, prev.clone(), end, zeta, -1.0)?
                }
            };
            if let Some(p) = low {
                prev = p;
            }
        }
        while prev.margin(zeta).0 >= 0.0 {
            if ia == 0 {
                // Above the boundary from the branch's first state on: unstable there if it
                // grows, else it has not fallen to the boundary from below.
                return Ok((prev.lambda.re >= 0.0).then(|| point(&prev)));
            }
            ia -= 1;
            prev = lift(&mut self.full, &hist[ia])?;
        }
        let h = hist[ia + 1].speed - hist[ia].speed;
        let mut next = after_dip.unwrap_or(ia + 1);
        for _ in 0..1000 {
            let (m, d) = prev.margin(zeta);
            let p = if next < hist.len() {
                let s = &hist[next];
                next += 1;
                self.full.root(s.speed, s.lambda, &s.x, &s.y)?
            } else {
                if prev.speed >= window {
                    return Ok(None);
                }
                let newton = if d > 0.0 { -m / d } else { h };
                let v = (prev.speed + newton.clamp(h / 16.0, h)).min(window);
                self.full.follow(v, &prev)?
            };
            let (mp, dp) = p.margin(zeta);
            if mp >= 0.0 {
                return crossing(&mut |v, s| self.full.follow(v, s), prev, p, zeta).map(Some);
            }
            let peaks = hermite_maxima(m, d, mp, dp, p.speed - prev.speed);
            if !peaks.is_empty() || (d > 0.0 && dp <= 0.0) {
                let mut follow = |v, s: &Eigenpair| self.full.follow(v, s);
                return match extremum(&mut follow, prev.clone(), p, zeta, 1.0)? {
                    Some(top) => crossing(&mut follow, prev, top, zeta).map(Some),
                    None => Ok(None),
                };
            }
            if dp <= 0.0 && next >= hist.len() {
                return Ok(None);
            }
            prev = p;
        }
        Ok(None)
    }
}

fn point(p: &Eigenpair) -> FlutterPoint {
    FlutterPoint {
        speed: p.speed,
        frequency_hz: p.lambda.im / std::f64::consts::TAU,
        mode: usize::MAX,
    }
}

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
) -> Result<Option<super::Hump>, Error> {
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
    Ok(super::margins::least_dip(
        states.len(),
        &speeds,
        |b, i| states[b][i].as_ref(),
        v_inst,
        zeta_req,
        |v, sigma, p| nep.root(v, sigma, &p.x, &p.y).ok(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Design, PlateModel, Settings};

    /// A repeated scan takes over from the last passed check of the failed one instead of
    /// starting again at rest: on draws of `core/examples/time_wide` (seed 18) whose scans take
    /// over, once or twice, it gives the whole-model scan's answer (draw 5, M = 6: flutter at
    /// 29.93 m/s, 7.9 Hz; draw 87, M = 8: 45.29 m/s, 87 Hz; draw 126, M = 6: stable to v_max;
    /// draw 555, M = 12: 1.079 m/s, 0.41 Hz).
    #[test]
    #[allow(clippy::excessive_precision)]
    fn a_repeated_scan_that_takes_over_gives_the_whole_model_answer() {
        let base = Settings {
            gauss_points: 64,
            damping_required: 0.0,
            ..Settings::default()
        };
        let draws = [
            (
                Settings {
                    span: 2.004431510051873,
                    chord: 0.23348255183516808,
                    ply_thickness: 0.00011534352233817863,
                    e1: 442741080.15855414,
                    e2: 331520270.1655,
                    g12: 178208620.4965218,
                    nu12: 0.07325734145798592,
                    density: 507.06659853554197,
                    air_density: 3.1439791821977625,
                    lift_slope: 1.408250701627733,
                    tip_loss_exponent: 0.7035953904606843,
                    eccentricity: -0.40776595752984623,
                    pitch_damping: -1.434765936246695,
                    terms: 6,
                    v_max: 35.22484968006148,
                    ..base.clone()
                },
                Design::new(
                    vec![
                        -72.27333698988812,
                        77.91376354951856,
                        0.5583500580078464,
                        5.102092234923745,
                    ],
                    -15.553295745616765,
                    -14.673458409155558,
                ),
            ),
            (
                Settings {
                    span: 0.06776376225648587,
                    chord: 0.058667082284352745,
                    ply_thickness: 7.111055934588385e-5,
                    e1: 10428072059.395634,
                    e2: 199877067038.5986,
                    g12: 8011785658.893012,
                    nu12: 0.21926242125657322,
                    density: 902.6824389256273,
                    air_density: 0.8894873901512903,
                    lift_slope: 3.2898046959344356,
                    tip_loss_exponent: 1.8407747531323533,
                    eccentricity: 0.4451555950611392,
                    pitch_damping: -6.560193258153966,
                    terms: 8,
                    v_max: 64.29482577118237,
                    ..base.clone()
                },
                Design::new(
                    vec![-41.52134187062045],
                    42.50191622660631,
                    81.60006266362822,
                ),
            ),
            (
                Settings {
                    span: 9.079105755316855,
                    chord: 1.4587100785305889,
                    ply_thickness: 0.0001540769857981635,
                    e1: 1544731746.3403683,
                    e2: 2480106691.579501,
                    g12: 56922335431.755516,
                    nu12: 0.2515747236025922,
                    density: 805.1164587834293,
                    air_density: 1.3198426789158113,
                    lift_slope: 1.1540225863522915,
                    tip_loss_exponent: 3.8375900429099947,
                    eccentricity: -0.3486628515239232,
                    pitch_damping: -6.746311207439691,
                    terms: 6,
                    v_max: 3.438829725215982,
                    ..base.clone()
                },
                Design::new(
                    vec![69.64753435438371],
                    -70.0590524299743,
                    -45.421586703282514,
                ),
            ),
            (
                Settings {
                    span: 5.452729378715762,
                    chord: 0.07744736308257845,
                    ply_thickness: 1.9266096038369194e-5,
                    e1: 808957689380.7892,
                    e2: 10466838589.275896,
                    g12: 129673392543.79591,
                    nu12: 0.17328114014463614,
                    density: 418.27526358224054,
                    air_density: 9.888012082875417,
                    lift_slope: 5.793923450659704,
                    tip_loss_exponent: 4.2046183058490385,
                    eccentricity: -0.48673689303465384,
                    pitch_damping: -6.363713440338649,
                    terms: 12,
                    v_max: 1.253439503709296,
                    ..base.clone()
                },
                Design::new(
                    vec![-74.0681184298149],
                    31.59245015893582,
                    60.38770402050582,
                ),
            ),
        ];
        let expected = [
            Some(29.9273917850),
            Some(45.2942832227),
            None,
            Some(1.0794063484),
        ];
        for ((s, d), want) in draws.into_iter().zip(expected) {
            // Draws from before the bounds that involve the design (docs/model.md section 11).
            let model = PlateModel::new(s.clone()).unwrap().without_design_bounds();
            let parts = model.unsteady_parts(&d).unwrap();
            let divergence = super::super::divergence_speed(&parts.wet_modal, s.v_max).unwrap();
            let wet = &parts.wet;
            let opts = Search::new(s.v_max, 0.0, divergence);
            let (reduced, _, take_overs) = flutter_taking_over(wet, &opts).unwrap();
            let whole = Search {
                scan_modes: 0,
                ..opts
            };
            let (whole, _, _) = flutter_taking_over(wet, &whole).unwrap();
            assert!(take_overs >= 1, "M = {}: no scan took over", s.terms);
            let speed = |f: Option<FlutterPoint>| f.map(|f| f.speed);
            match (reduced, whole, want) {
                (None, None, None) => {}
                (Some(a), Some(b), Some(w)) => {
                    assert!(
                        (a.speed - b.speed).abs() <= 1e-8 * b.speed,
                        "M = {}: {} against the whole model's {}",
                        s.terms,
                        a.speed,
                        b.speed
                    );
                    assert!((a.frequency_hz - b.frequency_hz).abs() <= 1e-6 * b.frequency_hz);
                    assert!((b.speed - w).abs() <= 1e-9 * w, "{} against {w}", b.speed);
                }
                (a, b, w) => panic!(
                    "M = {}: reduced {:?}, whole model {:?}, expected {w:?}",
                    s.terms,
                    speed(a),
                    speed(b)
                ),
            }
        }
    }
}
