//! Flutter and divergence of A q'' + rho V B q' + (rho V^2 C + E) q = 0 (docs/model.md section 6).
//!
//! The algorithm keeps the answer exact while solving few eigenproblems:
//!
//! 1. **Scan** on the Galerkin projection onto the leading K in-vacuo modes (default 8) at
//!    adaptively chosen speeds. Each branch (and each real root) is followed from its
//!    second-order prediction by two-sided Rayleigh-quotient iteration on the quadratic
//!    eigenproblem, which also gives left and right eigenvectors and so dlambda/dV. The step is
//!    trusted only when the eigenvalues found account for the whole spectrum (sum lambda = tr S
//!    and sum lambda^2 = tr S^2 of the 2K x 2K state matrix) and each branch converged to the
//!    eigenvalue its own prediction points at; otherwise all eigenvalues of the state matrix are
//!    computed ([`crate::eig`]) and matched to the predictions. A step is rejected and shortened
//!    when the matching is ambiguous or the trapezoid consistency of a branch near the boundary is
//!    out of tolerance; tracking alone rejects such a step, without the dense solve. Both errors
//!    are third order in the step, so the next step is sized from the last one's errors.
//! 2. **Candidates**: on each accepted step the margin m(V) = Re lambda + zeta_req |lambda| of each
//!    branch is a cubic Hermite interpolant (values and derivatives at both ends). A sign change
//!    is a crossing candidate; every interior local maximum that comes within a margin of zero is
//!    a hump candidate. Humps are never skipped because they fall between samples.
//! 3. **Confirmation on the full model**: each candidate is lifted to all n modes and its branch
//!    followed by Rayleigh-quotient iteration on the full quadratic eigenproblem; the local
//!    maximum is located by a secant search on dm/dV = 0 and the crossing by safeguarded Newton
//!    iteration on m(V) = 0. The reported speed is a root of the full model to ~1e-10.
//! 4. **Validity of the reduction** (issue 17): at checkpoints of the reduced scan (doubling
//!    speeds, the ceiling, every step with a candidate) every mode left out is estimated to second
//!    order in its coupling and must stay clear of the boundary, and every branch's first-order
//!    truncation shift (a Schur complement on the left-out modes) must be small against its
//!    distance from the boundary or the hump margin. When a check fails the reduced answer is
//!    discarded and the scan is repeated on 2K modes, up to all n, where no truncation is left to
//!    check. docs/model.md section 10 gives the argument and its assumptions.
//!
//! Divergence is the lowest V with det(E + rho V^2 C) = 0, from one eigen solve:
//! mu = eig(-Omega^-1 Ct Omega^-1), V_div = 1 / sqrt(rho max mu) over real positive mu.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::eig::{self, EigWorkspace};
use crate::error::NumericalError;
use crate::linalg;
use crate::system::ModalSystem;

type C64 = Complex64;

/// |z| without the overflow guard of `norm()` (hypot), which the magnitudes here never need.
#[inline]
fn mag(z: C64) -> f64 {
    (z.re * z.re + z.im * z.im).sqrt()
}
const ZERO: C64 = C64::new(0.0, 0.0);

/// Options of the stability analysis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StabilityOptions {
    /// Analysis ceiling (m/s).
    pub v_max: f64,
    /// Required damping ratio zeta_req (0: the paper's flutter definition).
    pub damping_required: f64,
    /// Modes K of the scanning model (0 or more than n: all modes).
    pub scan_modes: usize,
    /// Damping-ratio margin within which a local maximum of a branch's margin is confirmed on
    /// the full model.
    pub hump_margin: f64,
    /// Largest scan step (m/s).
    pub max_step: f64,
    /// Smallest scan step (m/s); the scan uses the smaller of this and 1e-5 v_max.
    pub min_step: f64,
    /// Relative trapezoid consistency required of each branch on a scan step.
    pub step_tolerance: f64,
}

impl Default for StabilityOptions {
    fn default() -> Self {
        Self {
            v_max: 150.0,
            damping_required: 0.0,
            scan_modes: 8,
            hump_margin: 0.02,
            max_step: 15.0,
            min_step: 1e-3,
            step_tolerance: 2e-3,
        }
    }
}

/// The onset of flutter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlutterPoint {
    /// Flutter speed (m/s).
    pub speed: f64,
    /// Flutter frequency (Hz).
    pub frequency_hz: f64,
    /// Index (from 0, ascending frequency) of the in-vacuo mode the fluttering branch starts from
    /// at V = 0, or `usize::MAX` for a branch born later from real roots.
    pub mode: usize,
}

/// Outcome of a stability analysis. Instabilities above the ceiling are `None`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StabilityResult {
    /// Lowest flutter point below the ceiling.
    pub flutter: Option<FlutterPoint>,
    /// Divergence speed (m/s) below the ceiling.
    pub divergence_speed: Option<f64>,
    /// All natural frequencies (Hz), ascending.
    pub natural_frequencies_hz: Vec<f64>,
    /// The ceiling used (m/s).
    pub v_max: f64,
    /// Speeds at which the scanning model was solved.
    pub scan_speeds: usize,
    /// Set when the reported first instability is in a root that is not converged in M (see
    /// [`UnconvergedInstability`]); the reported speeds are still those of the model at this M.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unconverged: Option<UnconvergedInstability>,
}

/// The reported first instability is in a root that is not converged in M: the Ritz space
/// resolves it poorly, and raising M moves or removes it (issue 17, item 2).
///
/// The decision: the reported flutter and divergence speeds stay those of the model at the
/// chosen M (the first instability of its own S(V), every root), which is the conservative
/// answer; this flag says that the answer is a property of the discretisation rather than of
/// the plate, and [`StabilityResult::warning`] gives the text every interface prints.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UnconvergedInstability {
    /// The reported instability speed (m/s) at M = `terms`.
    pub speed: f64,
    /// Its frequency (Hz).
    pub frequency_hz: f64,
    /// The spanwise terms M of the analysis.
    pub terms: usize,
    /// The spanwise terms of the convergence check.
    pub check_terms: usize,
    /// The first instability speed (m/s) at `check_terms`, `None` when none below the ceiling.
    pub check_speed: Option<f64>,
}

impl StabilityResult {
    /// The warning an interface prints with the result, `None` when there is nothing to warn
    /// about.
    ///
    /// ```
    /// use towsteer_core::{Design, PlateModel, Settings};
    /// let model = PlateModel::new(Settings::default()).unwrap();
    /// assert!(model.analyse(&Design::c1()).unwrap().warning().is_none());
    /// ```
    pub fn warning(&self) -> Option<String> {
        self.unconverged.map(|u| {
            let check = match u.check_speed {
                Some(v) => format!("{v:.2} m/s"),
                None => format!("none below {} m/s", self.v_max),
            };
            format!(
                "warning: the first instability ({:.2} m/s, {:.1} Hz) is in a mode that is not \
                 converged in M: with M = {} it is at {:.2} m/s, with M = {} {check}; the speed \
                 reported is the model's at M = {} (conservative) but depends on the Ritz \
                 discretisation, not only on the plate",
                u.speed, u.frequency_hz, u.terms, u.speed, u.check_terms, u.terms
            )
        })
    }

    /// The instability speed min(flutter, divergence), `None` when both are above the ceiling.
    pub fn instability_speed(&self) -> Option<f64> {
        match (self.flutter.map(|f| f.speed), self.divergence_speed) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
}

/// One eigenpair of the quadratic eigenproblem at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Eigenpair {
    /// Airspeed (m/s).
    pub speed: f64,
    /// Eigenvalue lambda (1/s).
    pub lambda: C64,
    /// dlambda/dV.
    pub dlambda: C64,
    /// Right eigenvector (modal coordinates, unit norm).
    pub x: Vec<C64>,
    /// Left eigenvector (modal coordinates, unit norm).
    pub y: Vec<C64>,
}

impl Eigenpair {
    /// The margin m = Re lambda + zeta |lambda| and its speed derivative.
    fn margin(&self, zeta: f64) -> (f64, f64) {
        let r = mag(self.lambda);
        let dr = if r > 0.0 {
            (self.lambda.conj() * self.dlambda).re / r
        } else {
            0.0
        };
        (self.lambda.re + zeta * r, self.dlambda.re + zeta * dr)
    }

    /// Damping ratio zeta = -Re lambda / |lambda|.
    pub fn damping_ratio(&self) -> f64 {
        -self.lambda.re / mag(self.lambda)
    }

    /// Frequency Im lambda / 2 pi (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.lambda.im / (2.0 * std::f64::consts::PI)
    }
}

/// A complex vector in split form (real and imaginary parts apart), so that its products with
/// real matrices vectorise.
#[derive(Debug, Clone, Default)]
struct SplitVec {
    re: Vec<f64>,
    im: Vec<f64>,
}

impl SplitVec {
    fn new(n: usize) -> Self {
        Self {
            re: vec![0.0; n],
            im: vec![0.0; n],
        }
    }

    fn load(&mut self, z: &[C64]) {
        for ((r, i), v) in self.re.iter_mut().zip(self.im.iter_mut()).zip(z) {
            *r = v.re;
            *i = v.im;
        }
    }

    fn store(&self, z: &mut [C64]) {
        for ((r, i), v) in self.re.iter().zip(&self.im).zip(z) {
            *v = C64::new(*r, *i);
        }
    }
}

/// Buffers reused across speeds.
struct Workspace {
    lu: linalg::SplitLu,
    state: Vec<f64>,
    eig: EigWorkspace,
    eigs: Vec<C64>,
    /// Right and left vectors of a Rayleigh-quotient iteration, the right-hand sides
    /// Q'(sigma) x and Q'(sigma)^H y, and the products Bt x, Bt^T y, Ct x.
    x: SplitVec,
    y: SplitVec,
    t: SplitVec,
    s: SplitVec,
    bx: SplitVec,
    by: SplitVec,
    cx: SplitVec,
    /// Real roots found by the last [`Qep::oscillatory_eigenvalues`], stored after the oscillatory ones.
    real_count: usize,
}

/// The first `len` entries of `buf`, grown to that on first use (the dense buffer of a
/// [`Workspace`]: the scan only needs its own small state matrix, most evaluations nothing
/// larger, so it is not allocated at full size up front).
fn grown(buf: &mut Vec<f64>, len: usize) -> &mut [f64] {
    if buf.len() < len {
        buf.resize(len, 0.0);
    }
    &mut buf[..len]
}

impl Workspace {
    fn new(n: usize) -> Self {
        Self {
            lu: linalg::SplitLu::new(n),
            state: Vec::new(),
            eig: EigWorkspace::new(2 * n),
            eigs: vec![ZERO; 2 * n],
            x: SplitVec::new(n),
            y: SplitVec::new(n),
            t: SplitVec::new(n),
            s: SplitVec::new(n),
            bx: SplitVec::new(n),
            by: SplitVec::new(n),
            cx: SplitVec::new(n),
            real_count: 0,
        }
    }
}

/// y^H x of split vectors.
#[inline]
fn dot(y: &SplitVec, x: &SplitVec, k: usize) -> C64 {
    let (mut re, mut im) = (0.0, 0.0);
    for j in 0..k {
        let (yr, yi, xr, xi) = (y.re[j], y.im[j], x.re[j], x.im[j]);
        re += yr * xr + yi * xi;
        im += yr * xi - yi * xr;
    }
    C64::new(re, im)
}

/// Scales the first k entries of `x` to unit Euclidean norm and returns the norm it had.
#[inline]
fn normalize(x: &mut SplitVec, k: usize) -> f64 {
    let (re, im) = (&mut x.re[..k], &mut x.im[..k]);
    let nrm = re
        .iter()
        .zip(im.iter())
        .map(|(r, i)| r * r + i * i)
        .sum::<f64>()
        .sqrt();
    if nrm > 0.0 && nrm.is_finite() {
        let inv = 1.0 / nrm;
        for (r, i) in re.iter_mut().zip(im.iter_mut()) {
            *r *= inv;
            *i *= inv;
        }
    }
    nrm
}

/// When a Rayleigh-quotient iteration may stop.
#[derive(Debug, Clone, Copy)]
enum Accept {
    /// Once a correction is below the model's relative tolerance: the eigenvalue is then exact
    /// to round-off.
    Converged,
    /// Also once a correction is below [`SIDE_CERTAIN`] of the margin m = Re lambda + zeta |lambda|
    /// (zeta given): the side of the boundary the root is on is then certain, the iteration
    /// converging much faster than its last correction. For the points of a confirmation march,
    /// which only bracket the crossing that Newton's method then locates to round-off.
    SideOf(f64),
}

/// See [`Accept::SideOf`].
const SIDE_CERTAIN: f64 = 0.1;

/// The quadratic eigenproblem Q(lambda) = lambda^2 I + lambda rho V Bt + rho V^2 Ct + Omega^2 on
/// the leading `k` modes of a modal system.
struct Qep<'a> {
    sys: &'a ModalSystem,
    k: usize,
    /// Relative size of a Rayleigh-quotient correction after which the updated eigenvalue is
    /// accepted (its error is then of the order of the cube of this).
    accept: f64,
    /// The leading k x k blocks of Bt and Ct (row-major) and their transposes, so that products
    /// with either side run along contiguous rows.
    bt: Vec<f64>,
    ct: Vec<f64>,
    bt_t: Vec<f64>,
    ct_t: Vec<f64>,
    /// Infinity norms of the blocks and the largest |omega^2|: a bound on the norm of Q.
    bt_norm: f64,
    ct_norm: f64,
    omega2_max: f64,
    /// tr Bt, tr Ct, sum omega^2 and tr Bt^2 of the blocks, for the trace identities.
    traces: [f64; 4],
}

impl<'a> Qep<'a> {
    fn new(sys: &'a ModalSystem, k: usize, accept: f64) -> Self {
        let n = sys.n;
        let block = |m: &[f64], transpose: bool| -> Vec<f64> {
            let mut out = vec![0.0; k * k];
            for i in 0..k {
                for j in 0..k {
                    let (r, c) = if transpose { (j, i) } else { (i, j) };
                    out[i * k + j] = m[r * n + c];
                }
            }
            out
        };
        let (bt, ct) = (block(&sys.b, false), block(&sys.c, false));
        let inf_norm = |m: &[f64]| {
            m.chunks_exact(k)
                .map(|row| row.iter().map(|v| v.abs()).sum::<f64>())
                .fold(0.0, f64::max)
        };
        let omega2 = &sys.omega2[..k];
        let mut tr_bt2 = 0.0;
        for i in 0..k {
            for j in 0..k {
                tr_bt2 += bt[i * k + j] * bt[j * k + i];
            }
        }
        let traces = [
            (0..k).map(|i| bt[i * k + i]).sum(),
            (0..k).map(|i| ct[i * k + i]).sum(),
            omega2.iter().sum(),
            tr_bt2,
        ];
        Self {
            sys,
            k,
            accept,
            bt_norm: inf_norm(&bt),
            ct_norm: inf_norm(&ct),
            omega2_max: omega2.iter().map(|w| w.abs()).fold(0.0, f64::max),
            bt_t: block(&sys.b, true),
            ct_t: block(&sys.c, true),
            bt,
            ct,
            traces,
        }
    }

    /// All oscillatory eigenvalues (Im > 0) at speed `v`, into `ws.eigs[..count]`.
    fn oscillatory_eigenvalues(&self, v: f64, ws: &mut Workspace) -> Result<usize, NumericalError> {
        let k = self.k;
        let n2 = 2 * k;
        let rho = self.sys.rho;
        let w = self.sys.balancing();
        let s = grown(&mut ws.state, n2 * n2);
        s.fill(0.0);
        for i in 0..k {
            s[i * n2 + k + i] = w[i];
            for j in 0..k {
                let mut kij = rho * v * v * self.ct[i * k + j];
                if i == j {
                    kij += self.sys.omega2[i];
                }
                s[(k + i) * n2 + j] = -kij / w[j];
                s[(k + i) * n2 + k + j] = -rho * v * self.bt[i * k + j];
            }
        }
        eig::eigenvalues(s, n2, &mut ws.eigs[..n2], &mut ws.eig)?;
        // Oscillatory roots first (Im > 0), then the real ones; conjugates are dropped.
        let mut osc = Vec::with_capacity(k);
        let mut real = Vec::new();
        for &l in &ws.eigs[..n2] {
            if l.im > 1e-7 * mag(l) {
                osc.push(l);
            } else if l.im == 0.0 || l.im.abs() <= 1e-7 * mag(l) {
                real.push(C64::new(l.re, 0.0));
            }
        }
        let count = osc.len();
        ws.eigs[..count].copy_from_slice(&osc);
        ws.eigs[count..count + real.len()].copy_from_slice(&real);
        ws.real_count = real.len();
        Ok(count)
    }

    /// tr S and tr S^2 of the 2k x 2k state matrix S = [0, W; -K W^-1, -D] at speed `v`, with
    /// K = rho V^2 Ct + Omega^2 and D = rho V Bt: tr S = -tr D, tr S^2 = -2 tr K + tr D^2.
    fn state_traces(&self, v: f64) -> (f64, f64) {
        let rv = self.sys.rho * v;
        let [bt, ct, om2, bt2] = self.traces;
        (-rv * bt, -2.0 * (rv * v * ct + om2) + rv * rv * bt2)
    }

    /// Q(sigma) = sigma^2 I + sigma rho V Bt + rho V^2 Ct + Omega^2 at speed `v` into `ws.lu`;
    /// returns a bound on its infinity norm.
    fn form(&self, v: f64, sigma: C64, ws: &mut Workspace) -> f64 {
        let k = self.k;
        let rv = self.sys.rho * v;
        let (br, bi, c) = (sigma.re * rv, sigma.im * rv, rv * v);
        let s2 = sigma * sigma;
        let (qr, qi) = ws.lu.parts_mut(k);
        let rows = qr.chunks_exact_mut(k).zip(qi.chunks_exact_mut(k));
        for (i, ((rrow, irow), (brow, crow))) in rows
            .zip(self.bt.chunks_exact(k).zip(self.ct.chunks_exact(k)))
            .enumerate()
        {
            for (((r, im), b), cc) in rrow.iter_mut().zip(irow.iter_mut()).zip(brow).zip(crow) {
                *r = br * b + c * cc;
                *im = bi * b;
            }
            rrow[i] += s2.re + self.sys.omega2[i];
            irow[i] += s2.im;
        }
        let r = mag(sigma);
        r * r + self.omega2_max + rv * r * self.bt_norm + rv * v * self.ct_norm
    }

    /// Two-sided Rayleigh-quotient iteration from `sigma` with starting vectors `x`, `y`
    /// (length k, overwritten with the eigenvectors). Returns (lambda, dlambda/dV).
    ///
    /// Each step solves Q(sigma) x' = Q'(sigma) x and Q(sigma)^H y' = Q'(sigma)^H y and moves
    /// sigma to the root nearest it of the Rayleigh functional y'^H Q(lambda) x' = 0, expanded
    /// about sigma: y'^H Q(sigma) x' + mu y'^H Q'(sigma) x' + mu^2 y'^H x' = 0 with
    /// lambda = sigma + mu, where Q(sigma) x' is the right-hand side already at hand.
    fn refine(
        &self,
        v: f64,
        sigma: C64,
        x: &mut [C64],
        y: &mut [C64],
        ws: &mut Workspace,
    ) -> Result<(C64, C64), NumericalError> {
        self.refine_until(v, sigma, x, y, Accept::Converged, ws)
    }

    /// [`Qep::refine`] with a choice of when to stop.
    fn refine_until(
        &self,
        v: f64,
        mut sigma: C64,
        x: &mut [C64],
        y: &mut [C64],
        accept: Accept,
        ws: &mut Workspace,
    ) -> Result<(C64, C64), NumericalError> {
        let k = self.k;
        let rv = self.sys.rho * v;
        ws.x.load(x);
        ws.y.load(y);
        linalg::real_times_split(
            &self.bt_t,
            k,
            &ws.x.re,
            &ws.x.im,
            &mut ws.bx.re,
            &mut ws.bx.im,
        );
        linalg::real_times_split(
            &self.bt,
            k,
            &ws.y.re,
            &ws.y.im,
            &mut ws.by.re,
            &mut ws.by.im,
        );
        let mut converged = false;
        for _ in 0..12 {
            // t = Q'(sigma) x = 2 sigma x + rho V Bt x, s = Q'(sigma)^H y = 2 conj(sigma) y + rho V Bt^T y.
            let (s2r, s2i) = (2.0 * sigma.re, 2.0 * sigma.im);
            for j in 0..k {
                let (xr, xi, yr, yi) = (ws.x.re[j], ws.x.im[j], ws.y.re[j], ws.y.im[j]);
                ws.t.re[j] = s2r * xr - s2i * xi + rv * ws.bx.re[j];
                ws.t.im[j] = s2r * xi + s2i * xr + rv * ws.bx.im[j];
                ws.s.re[j] = s2r * yr + s2i * yi + rv * ws.by.re[j];
                ws.s.im[j] = s2r * yi - s2i * yr + rv * ws.by.im[j];
            }
            let nrm = self.form(v, sigma, ws);
            ws.lu.factor(1e-15 * nrm.max(1e-300));
            ws.x.re[..k].copy_from_slice(&ws.t.re[..k]);
            ws.x.im[..k].copy_from_slice(&ws.t.im[..k]);
            ws.y.re[..k].copy_from_slice(&ws.s.re[..k]);
            ws.y.im[..k].copy_from_slice(&ws.s.im[..k]);
            ws.lu.solve_split(&mut ws.x.re[..k], &mut ws.x.im[..k]);
            ws.lu
                .solve_adjoint_split(&mut ws.y.re[..k], &mut ws.y.im[..k]);
            let nx = normalize(&mut ws.x, k);
            normalize(&mut ws.y, k);
            linalg::real_times_split(
                &self.bt_t,
                k,
                &ws.x.re,
                &ws.x.im,
                &mut ws.bx.re,
                &mut ws.bx.im,
            );
            // Q(sigma) x' = t / |x'| (the solve), Q'(sigma) x' = 2 sigma x' + rho V Bt x'.
            let c0 = dot(&ws.y, &ws.t, k) / nx;
            let c2 = dot(&ws.y, &ws.x, k);
            let c1 = 2.0 * sigma * c2 + rv * dot(&ws.y, &ws.bx, k);
            let mu = nearest_root(c2, c1, c0, ZERO);
            if !mu.re.is_finite() || !mu.im.is_finite() {
                break;
            }
            sigma += mu;
            // The iteration converges cubically: once a correction is 1e-6 of the eigenvalue the
            // updated value is exact to round-off (the vectors, from the previous shift, carry a
            // relative error of that order, which only enters dlambda/dV).
            if mag(mu) <= self.accept * mag(sigma).max(1e-12) {
                converged = true;
                break;
            }
            if let Accept::SideOf(zeta) = accept {
                let margin = sigma.re + zeta * mag(sigma);
                if mag(mu) * (1.0 + zeta) <= SIDE_CERTAIN * margin.abs() {
                    converged = true;
                    break;
                }
            }
            linalg::real_times_split(
                &self.bt,
                k,
                &ws.y.re,
                &ws.y.im,
                &mut ws.by.re,
                &mut ws.by.im,
            );
        }
        if !converged {
            return Err(NumericalError::Refinement {
                speed: v,
                re: sigma.re,
                im: sigma.im,
            });
        }
        ws.x.store(x);
        ws.y.store(y);
        Ok((sigma, self.derivative(v, sigma, ws)))
    }

    /// dlambda/dV = -y^H (lambda rho Bt + 2 rho V Ct) x / y^H (2 lambda I + rho V Bt) x for the
    /// vectors of the last [`Qep::refine`] (with `ws.bx` = Bt x).
    fn derivative(&self, v: f64, lambda: C64, ws: &mut Workspace) -> C64 {
        let k = self.k;
        let rho = self.sys.rho;
        linalg::real_times_split(
            &self.ct_t,
            k,
            &ws.x.re,
            &ws.x.im,
            &mut ws.cx.re,
            &mut ws.cx.im,
        );
        let ybx = dot(&ws.y, &ws.bx, k);
        let ycx = dot(&ws.y, &ws.cx, k);
        let yx = dot(&ws.y, &ws.x, k);
        let num = rho * (lambda * ybx + 2.0 * v * ycx);
        let den = 2.0 * lambda * yx + rho * v * ybx;
        -num / den
    }

    /// The eigenpair near `guess` at speed `v`, starting from the guess's vectors (padded or
    /// truncated to k) and the first-order predictor.
    fn follow(
        &self,
        v: f64,
        guess: &Eigenpair,
        ws: &mut Workspace,
    ) -> Result<Eigenpair, NumericalError> {
        self.follow_until(v, guess, Accept::Converged, ws)
    }

    /// [`Qep::follow`] with a choice of when to stop.
    fn follow_until(
        &self,
        v: f64,
        guess: &Eigenpair,
        accept: Accept,
        ws: &mut Workspace,
    ) -> Result<Eigenpair, NumericalError> {
        let mut x = resized(&guess.x, self.k);
        let mut y = resized(&guess.y, self.k);
        let sigma = guess.lambda + (v - guess.speed) * guess.dlambda;
        let (lambda, dlambda) = self.refine_until(v, sigma, &mut x, &mut y, accept, ws)?;
        Ok(Eigenpair {
            speed: v,
            lambda,
            dlambda,
            x,
            y,
        })
    }

    /// The branches at V = 0: lambda = i omega_k with x = y = e_k and dlambda/dV = -rho Bt_kk / 2.
    fn at_rest(&self) -> Vec<Eigenpair> {
        (0..self.k)
            .map(|m| {
                let mut e = vec![ZERO; self.k];
                e[m] = C64::new(1.0, 0.0);
                Eigenpair {
                    speed: 0.0,
                    lambda: C64::new(0.0, self.sys.omega2[m].sqrt()),
                    dlambda: C64::new(-0.5 * self.sys.rho * self.bt[m * self.k + m], 0.0),
                    x: e.clone(),
                    y: e,
                }
            })
            .collect()
    }
}

fn resized(v: &[C64], k: usize) -> Vec<C64> {
    let mut out = vec![ZERO; k];
    let m = v.len().min(k);
    out[..m].copy_from_slice(&v[..m]);
    if m < v.len() {
        linalg::normalize(&mut out);
    }
    out
}

/// The principal square root, algebraically (`Complex::sqrt` goes through the polar form: a
/// hypot, an atan2 and a sincos).
fn csqrt(z: C64) -> C64 {
    let r = z.norm();
    if r == 0.0 {
        return ZERO;
    }
    let t = (0.5 * (r + z.re.abs())).sqrt();
    if z.re >= 0.0 {
        C64::new(t, 0.5 * z.im / t)
    } else {
        C64::new(0.5 * z.im.abs() / t, t.copysign(z.im))
    }
}

/// The root of a2 z^2 + a1 z + a0 nearest to `sigma`.
fn nearest_root(a2: C64, a1: C64, a0: C64, sigma: C64) -> C64 {
    if a2.norm() <= 1e-300 {
        return -a0 / a1;
    }
    let disc = csqrt(a1 * a1 - 4.0 * a2 * a0);
    // Stable pair of roots.
    let q = if (a1.conj() * disc).re >= 0.0 {
        -0.5 * (a1 + disc)
    } else {
        -0.5 * (a1 - disc)
    };
    let r1 = q / a2;
    let r2 = if q.norm() > 0.0 { a0 / q } else { r1 };
    if mag(r1 - sigma) <= mag(r2 - sigma) {
        r1
    } else {
        r2
    }
}

/// A tracked branch of the scanning model: its states at the accepted speeds.
struct Branch {
    mode: usize,
    history: Vec<Eigenpair>,
}

impl Branch {
    fn last(&self) -> &Eigenpair {
        self.history
            .last()
            .expect("a branch has at least one state")
    }

    /// Second-order prediction of the eigenvalue a step `h` ahead, with the curvature from the
    /// last two derivatives.
    fn predict(&self, h: f64) -> C64 {
        let p = self.last();
        let linear = p.lambda + h * p.dlambda;
        match self.history.len() {
            0 | 1 => linear,
            len => {
                let q = &self.history[len - 2];
                let curvature = (p.dlambda - q.dlambda) / (p.speed - q.speed);
                linear + 0.5 * h * h * curvature
            }
        }
    }
}

/// Cubic Hermite interpolant of (m, m') on [0, h]: its interior local maxima as (t in (0,1), value).
fn hermite_maxima(m0: f64, d0: f64, m1: f64, d1: f64, h: f64) -> Vec<(f64, f64)> {
    // p(t) = c0 + c1 t + c2 t^2 + c3 t^3 with p(0)=m0, p(1)=m1, p'(0)=h d0, p'(1)=h d1.
    let (g0, g1) = (h * d0, h * d1);
    let c1 = g0;
    let c2 = 3.0 * (m1 - m0) - 2.0 * g0 - g1;
    let c3 = 2.0 * (m0 - m1) + g0 + g1;
    let p = |t: f64| m0 + t * (c1 + t * (c2 + t * c3));
    // p'(t) = c1 + 2 c2 t + 3 c3 t^2 = 0, maximum where p''(t) = 2 c2 + 6 c3 t < 0.
    let mut out = Vec::new();
    let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, c1);
    let mut roots = Vec::new();
    if qa.abs() < 1e-14 * (qb.abs() + qc.abs()) {
        if qb != 0.0 {
            roots.push(-qc / qb);
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let sq = disc.sqrt();
            let q = -0.5 * (qb + qb.signum() * sq);
            if q != 0.0 {
                roots.push(q / qa);
                roots.push(qc / q);
            } else {
                roots.push(0.0);
            }
        }
    }
    for t in roots {
        if t > 0.0 && t < 1.0 && 2.0 * c2 + 6.0 * c3 * t < 0.0 {
            out.push((t, p(t)));
        }
    }
    out
}

/// Flutter and divergence of a modal system.
///
/// ```
/// use towsteer_core::{Design, PlateModel, Settings, stability};
/// let model = PlateModel::new(Settings::default()).unwrap();
/// let modal = model.system(&Design::c2()).unwrap().modal().unwrap();
/// let r = stability::analyse(&modal, &stability::StabilityOptions::default()).unwrap();
/// assert!((r.flutter.unwrap().speed - 39.470).abs() < 0.02); // docs/model.md section 8
/// assert!(r.divergence_speed.is_none());
/// ```
pub fn analyse(
    sys: &ModalSystem,
    opts: &StabilityOptions,
) -> Result<StabilityResult, NumericalError> {
    // Callers may come straight from faer (see `linalg::clear_upper_vector_state`).
    linalg::clear_upper_vector_state();
    let mut ws = Workspace::new(sys.n);
    let divergence_speed = divergence(sys, opts.v_max, &mut ws)?;
    analyse_flutter(sys, opts, divergence_speed, ws)
}

/// [`analyse`] with the divergence speed computed by the caller (by an equivalent but cheaper
/// route that knows the structure of C).
pub(crate) fn analyse_with_divergence(
    sys: &ModalSystem,
    opts: &StabilityOptions,
    divergence_speed: Option<f64>,
) -> Result<StabilityResult, NumericalError> {
    analyse_flutter(sys, opts, divergence_speed, Workspace::new(sys.n))
}

fn analyse_flutter(
    sys: &ModalSystem,
    opts: &StabilityOptions,
    divergence_speed: Option<f64>,
    mut ws: Workspace,
) -> Result<StabilityResult, NumericalError> {
    let (flutter, scan_speeds) = flutter(sys, opts, &mut ws)?;
    Ok(StabilityResult {
        flutter,
        divergence_speed,
        natural_frequencies_hz: sys.natural_frequencies_hz(),
        v_max: opts.v_max,
        scan_speeds,
        unconverged: None,
    })
}

/// Divergence speed below `v_max`: the lowest V with det(Omega^2 + rho V^2 Ct) = 0.
pub fn divergence_speed(sys: &ModalSystem, v_max: f64) -> Result<Option<f64>, NumericalError> {
    linalg::clear_upper_vector_state();
    divergence(sys, v_max, &mut Workspace::new(sys.n))
}

fn divergence(
    sys: &ModalSystem,
    v_max: f64,
    ws: &mut Workspace,
) -> Result<Option<f64>, NumericalError> {
    let n = sys.n;
    let w = sys.balancing();
    let m = grown(&mut ws.state, n * n);
    for i in 0..n {
        for j in 0..n {
            m[i * n + j] = -sys.c[i * n + j] / (w[i] * w[j]);
        }
    }
    eig::eigenvalues(m, n, &mut ws.eigs[..n], &mut ws.eig)?;
    Ok(divergence_from_eigenvalues(&ws.eigs[..n], sys.rho, v_max))
}

/// The divergence speed below `v_max` from the eigenvalues mu = 1 / (rho V^2) of the divergence
/// problem: V_div = 1 / sqrt(rho max mu) over the real positive mu.
pub(crate) fn divergence_from_eigenvalues(mu: &[C64], rho: f64, v_max: f64) -> Option<f64> {
    let scale = mu.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let mu_max = mu
        .iter()
        .filter(|z| z.im.abs() <= 1e-9 * scale && z.re > 0.0)
        .map(|z| z.re)
        .fold(0.0, f64::max);
    if mu_max <= 0.0 {
        return None;
    }
    let v = 1.0 / (rho * mu_max).sqrt();
    (v <= v_max).then_some(v)
}

/// Damping ratio above which a branch is treated as about to become (or just born from) a
/// pair of real roots: it is irrelevant to flutter and may appear or vanish between speeds.
const NEAR_REAL_DAMPING: f64 = 0.9;

fn near_real(lambda: C64) -> bool {
    -lambda.re > NEAR_REAL_DAMPING * mag(lambda)
}

/// The lowest flutter point below the ceiling, and the number of scan speeds.
fn flutter(
    sys: &ModalSystem,
    opts: &StabilityOptions,
    ws: &mut Workspace,
) -> Result<(Option<FlutterPoint>, usize), NumericalError> {
    let n = sys.n;
    let k = if opts.scan_modes == 0 {
        n
    } else {
        opts.scan_modes.min(n)
    };
    // A reduced scan carries its own validity checks; when one fails its answer is not trusted
    // and the scan is repeated on twice as many modes, up to the whole model, where nothing is
    // left to check (docs/model.md section 10).
    let mut k = k;
    let mut speeds = 0;
    loop {
        let r = scan(sys, opts, k, ws)?;
        speeds += r.speeds;
        if k == n || r.valid {
            return Ok((r.best, speeds));
        }
        k = (2 * k).min(n);
    }
}

/// Speed ratio between two checkpoints of the reduction's validity on a reduced scan (the
/// estimates grow with V, see docs/model.md section 10).
const CHECKPOINT_RATIO: f64 = 2.0;

/// The outcome of one [`scan`].
struct Scan {
    best: Option<FlutterPoint>,
    speeds: usize,
    /// False when a check of the modal reduction failed (the scan stopped there).
    valid: bool,
}

/// How far inside the stable side a truncated mode or a branch's truncation estimate must stay:
/// the neglected higher-order terms are taken to be below this fraction of the estimate.
const TRUNCATION_SAFETY: f64 = 4.0;

/// Whether the modes `k..n` left out of a `k`-mode scan stay clear of the boundary at speed `v`:
/// each one's root is estimated to second order in the coupling, from the root mu_j of its own
/// diagonal term q_jj(lambda) = lambda^2 + lambda rho V Bt_jj + rho V^2 Ct_jj + omega_j^2 plus
/// Delta_j = sum_{l != j} q_jl(mu_j) q_lj(mu_j) / (q_jj'(mu_j) q_ll(mu_j)), and must keep
/// m(mu_j) + 4 |Delta_j| (1 + zeta) < 0. A mode near resonance with another (q_ll(mu_j) small)
/// or strongly coupled has a large Delta_j and fails, as does a diagonal term without a stable
/// pair of roots.
fn truncated_modes_clear(sys: &ModalSystem, coupling: &Coupling, v: f64, zeta: f64) -> bool {
    let n = sys.n;
    let k = coupling.k;
    let rv = sys.rho * v;
    let rv2 = rv * v;
    let (s2, s1, s0) = (rv * rv, rv * rv2, rv2 * rv2);
    for j in 0..coupling.h {
        let d = rv * coupling.b_hh[j];
        let kk = coupling.omega2_h[j] + rv2 * coupling.c_hh[j];
        let disc = kk - 0.25 * d * d;
        if !(d > 0.0 && disc > 0.0) {
            return false;
        }
        let mu = C64::new(-0.5 * d, disc.sqrt());
        let mu2 = mu * mu;
        let (a2, a1) = (mu2 * s2, mu * s1);
        let row = j * n..(j + 1) * n;
        let mut sum = ZERO;
        for (l, ((&p2, &p1), &p0)) in coupling.p2[row.clone()]
            .iter()
            .zip(&coupling.p1[row.clone()])
            .zip(&coupling.p0[row])
            .enumerate()
        {
            if l == k + j {
                continue;
            }
            let num = a2 * p2 + a1 * p1 + s0 * p0;
            let qll =
                mu2 + mu * (rv * coupling.b_diag[l]) + sys.omega2[l] + rv2 * coupling.c_diag[l];
            sum += num / qll;
        }
        let delta = mag(sum) / mag(2.0 * mu + d);
        let m = mu.re + zeta * mag(mu);
        let bound = m + TRUNCATION_SAFETY * delta * (1.0 + zeta);
        // A NaN (an overflowing estimate) fails too.
        if bound.is_nan() || bound >= 0.0 {
            return false;
        }
    }
    true
}

/// The coupling blocks of a `k`-mode reduction with the modes it leaves out (H = k..n), stored
/// so that every product runs along contiguous rows: B_HL, C_HL and the transposes of B_LH, C_LH
/// (all (n - k) x k), and the diagonals of B and C over H.
struct Coupling {
    k: usize,
    h: usize,
    b_hl: Vec<f64>,
    c_hl: Vec<f64>,
    b_lh_t: Vec<f64>,
    c_lh_t: Vec<f64>,
    b_hh: Vec<f64>,
    c_hh: Vec<f64>,
    omega2_h: Vec<f64>,
    /// For each left-out mode j (rows) and every mode l: the coefficients of
    /// q_jl(mu) q_lj(mu) = mu^2 (rho V)^2 p2 + mu rho^2 V^3 p1 + rho^2 V^4 p0, i.e.
    /// p2 = Bt_jl Bt_lj, p1 = Bt_jl Ct_lj + Ct_jl Bt_lj, p0 = Ct_jl Ct_lj ((n - k) x n).
    p2: Vec<f64>,
    p1: Vec<f64>,
    p0: Vec<f64>,
    b_diag: Vec<f64>,
    c_diag: Vec<f64>,
}

impl Coupling {
    fn new(sys: &ModalSystem, k: usize) -> Self {
        let n = sys.n;
        let h = n - k;
        let mut c = Self {
            k,
            h,
            b_hl: vec![0.0; h * k],
            c_hl: vec![0.0; h * k],
            b_lh_t: vec![0.0; h * k],
            c_lh_t: vec![0.0; h * k],
            b_hh: (k..n).map(|j| sys.b[j * n + j]).collect(),
            c_hh: (k..n).map(|j| sys.c[j * n + j]).collect(),
            omega2_h: sys.omega2[k..].to_vec(),
            p2: vec![0.0; h * n],
            p1: vec![0.0; h * n],
            p0: vec![0.0; h * n],
            b_diag: (0..n).map(|j| sys.b[j * n + j]).collect(),
            c_diag: (0..n).map(|j| sys.c[j * n + j]).collect(),
        };
        for j in 0..h {
            let jj = k + j;
            for l in 0..n {
                let (bjl, blj) = (sys.b[jj * n + l], sys.b[l * n + jj]);
                let (cjl, clj) = (sys.c[jj * n + l], sys.c[l * n + jj]);
                c.p2[j * n + l] = bjl * blj;
                c.p1[j * n + l] = bjl * clj + cjl * blj;
                c.p0[j * n + l] = cjl * clj;
            }
        }
        for j in 0..h {
            for i in 0..k {
                c.b_hl[j * k + i] = sys.b[(k + j) * n + i];
                c.c_hl[j * k + i] = sys.c[(k + j) * n + i];
                c.b_lh_t[j * k + i] = sys.b[i * n + k + j];
                c.c_lh_t[j * k + i] = sys.c[i * n + k + j];
            }
        }
        c
    }

    /// |delta| of [`truncation_clear`] for the branch state `p` of the reduced model `scan`.
    fn shift(&self, scan: &Qep, p: &Eigenpair) -> f64 {
        let k = self.k;
        let rho = scan.sys.rho;
        let (rv, rv2) = (rho * p.speed, rho * p.speed * p.speed);
        let l = p.lambda;
        let lrv = l * rv;
        let mut num = ZERO;
        for j in 0..self.h {
            let row = j * k..(j + 1) * k;
            let (mut bx, mut cx, mut by, mut cy) = (ZERO, ZERO, ZERO, ZERO);
            for (((((&b, &c), &bt), &ct), &x), &y) in self.b_hl[row.clone()]
                .iter()
                .zip(&self.c_hl[row.clone()])
                .zip(&self.b_lh_t[row.clone()])
                .zip(&self.c_lh_t[row])
                .zip(&p.x)
                .zip(&p.y)
            {
                bx += b * x;
                cx += c * x;
                let yc = y.conj();
                by += bt * yc;
                cy += ct * yc;
            }
            let qx = lrv * bx + rv2 * cx;
            let yq = lrv * by + rv2 * cy;
            let qjj = l * l + lrv * self.b_hh[j] + self.omega2_h[j] + rv2 * self.c_hh[j];
            num += yq * qx / qjj;
        }
        // y^H Q'(lambda) x = 2 lambda y^H x + rho V y^H Bt x on the reduced model.
        let mut den = ZERO;
        for i in 0..k {
            let row = &scan.bt[i * k..(i + 1) * k];
            let bx: C64 = row.iter().zip(&p.x).map(|(&b, &x)| b * x).sum();
            den += p.y[i].conj() * (2.0 * l * p.x[i] + rv * bx);
        }
        mag(num) / mag(den)
    }
}

/// Safety factor on the first-order truncation shift of a branch.
const SHIFT_SAFETY: f64 = 2.0;

/// Whether the truncation of a `k`-mode scan is valid for a branch state `p`: the eigenvalue of
/// the Schur complement Q_LL - Q_LH Q_HH^-1 Q_HL (Q_HH by its diagonal) moves to first order by
/// delta = -y^H Q_LH Q_HH^-1 Q_HL x / y^H Q_LL'(lambda) x, and 2 |delta| (1 + zeta) must stay
/// below the larger of the hump margin and the branch's distance from the boundary: the full
/// model's root is then on the same side of the boundary as the scan's, or near enough to be
/// confirmed on the full model as a candidate.
fn truncation_clear(coupling: &Coupling, scan: &Qep, p: &Eigenpair, zeta: f64, hump: f64) -> bool {
    let delta = coupling.shift(scan, p);
    let (m, _) = p.margin(zeta);
    let allowed = (hump * mag(p.lambda)).max(-m);
    SHIFT_SAFETY * delta * (1.0 + zeta) <= allowed
}

/// The adaptive scan on the leading `k` modes, with the confirmation of its candidates on the
/// full model. For k < n it also checks, at every accepted speed, that the reduction is valid
/// ([`truncated_modes_clear`], [`truncation_clear`]), and stops with `valid: false` if not.
fn scan(
    sys: &ModalSystem,
    opts: &StabilityOptions,
    k: usize,
    ws: &mut Workspace,
) -> Result<Scan, NumericalError> {
    let n = sys.n;
    // The scan only locates candidates: eigenvalues to ~1e-7 suffice. Confirmation on the full
    // model converges to round-off.
    let scan = Qep::new(sys, k, 1e-3);
    let full = Qep::new(sys, n, 1e-6);
    let zeta = opts.damping_required;
    let mut branches: Vec<Branch> = scan
        .at_rest()
        .into_iter()
        .enumerate()
        .map(|(mode, p)| Branch {
            mode,
            history: vec![p],
        })
        .collect();
    let mut v = 0.0;
    // Steps scale with the ceiling when it is small, so that the search takes a bounded number
    // of speeds on every accepted setting.
    let min_step = opts.min_step.min(1e-5 * opts.v_max);
    let max_step = opts.max_step;
    let mut h = max_step.min(opts.v_max);
    let reduced = k < n;
    let coupling = Coupling::new(sys, k);
    let mut last_check = 0.0;
    let mut speeds = 0;
    let mut best: Option<FlutterPoint> = None;
    // Real roots of the scanning model at the last accepted speed (none at rest).
    let mut real_roots: Vec<Eigenpair> = Vec::new();
    // The branch that failed the trapezoid test of the last rejected step, if any.
    let mut last_failure: Option<usize> = None;
    while v < opts.v_max && best.is_none() {
        let vb = (v + h).min(opts.v_max);
        let step = vb - v;
        let can_refine = step > min_step;
        let alive: Vec<usize> = (0..branches.len())
            .filter(|&b| branches[b].last().speed == v)
            .collect();
        speeds += 1;
        // Cheap path: follow every branch from its prediction, verified by the trace
        // identities. Global path: all eigenvalues of the scanning state matrix, matched to the
        // branches; needed whenever real roots appear or vanish or the cheap path cannot vouch
        // for itself.
        let limit = StepLimit {
            speed: vb,
            step,
            enforced: can_refine,
            tolerance: opts.step_tolerance,
            zeta,
            hump_margin: opts.hump_margin,
            first: last_failure,
        };
        let tracking = (2 * alive.len() + real_roots.len() == 2 * k)
            .then(|| track(&scan, &branches, &alive, &real_roots, &limit, ws));
        // Shorten without the dense solve a step that tracking shows too long: the dense path
        // judges the step by the same predictions (it would find the same roots, and more, near
        // them) and by the same trapezoid tolerance on the branches that did converge.
        if let (true, Some(t)) = (can_refine, &tracking) {
            let ratio = match t.verdict {
                Verdict::Ambiguous => t.worst / AMBIGUOUS,
                Verdict::TooLong => {
                    last_failure = t.failed;
                    t.worst
                }
                Verdict::Unverified => trapezoid_test(&branches, &t.states, &limit).ratio,
                Verdict::Verified => 0.0,
            };
            if ratio > 1.0 {
                h = step * shrink(ratio);
                continue;
            }
        }
        let mut failed = false;
        let mut found: Vec<C64> = Vec::new();
        let mut unmatched_found: Vec<usize> = Vec::new();
        let mut new_real: Vec<Eigenpair> = Vec::new();
        let worst_match;
        let new_states: Vec<(usize, Eigenpair)> = match tracking {
            Some(Tracking {
                states,
                reals,
                verdict: Verdict::Verified,
                worst,
                ..
            }) => {
                new_real = reals;
                worst_match = worst;
                states
            }
            other => {
                // Branches tracking did follow keep their states where the dense solve agrees.
                let mut known = other.map_or(Vec::new(), |t| t.states);
                let count = scan.oscillatory_eigenvalues(vb, ws)?;
                found = ws.eigs[..count].to_vec();
                let reals: Vec<C64> = ws.eigs[count..count + ws.real_count].to_vec();
                for r in reals {
                    let mut x = vec![C64::new(1.0, 0.0); k];
                    let mut y = x.clone();
                    if let Ok((lambda, dlambda)) = scan.refine(vb, r, &mut x, &mut y, ws) {
                        new_real.push(Eigenpair {
                            speed: vb,
                            lambda,
                            dlambda,
                            x,
                            y,
                        });
                    }
                }
                let matching = match_branches(&branches, &alive, &found, step);
                // Branches may only vanish or appear next to the real axis.
                let orderly = matching.unmatched_branches.iter().all(|&b| {
                    near_real(branches[b].last().lambda)
                        || branches[b].predict(step).im < 0.5 * branches[b].last().lambda.im
                }) && matching
                    .unmatched_found
                    .iter()
                    .all(|&j| near_real(found[j]));
                if can_refine && !(matching.unambiguous && orderly) {
                    h = step * shrink(matching.worst / AMBIGUOUS);
                    continue;
                }
                worst_match = matching.worst;
                unmatched_found = matching.unmatched_found.clone();
                let mut states = Vec::with_capacity(matching.pairs.len());
                for &(b, j) in &matching.pairs {
                    if let Some(i) = known.iter().position(|(kb, p)| {
                        *kb == b && mag(p.lambda - found[j]) <= 1e-7 * mag(found[j])
                    }) {
                        states.push(known.swap_remove(i));
                        continue;
                    }
                    let prev = branches[b].last();
                    let (mut x, mut y) = (prev.x.clone(), prev.y.clone());
                    match scan.refine(vb, found[j], &mut x, &mut y, ws) {
                        Ok((lambda, dlambda)) => states.push((
                            b,
                            Eigenpair {
                                speed: vb,
                                lambda,
                                dlambda,
                                x,
                                y,
                            },
                        )),
                        Err(e) if !can_refine => return Err(e),
                        Err(_) => {
                            failed = true;
                            break;
                        }
                    }
                }
                states
            }
        };
        let test = trapezoid_test(&branches, &new_states, &limit);
        if can_refine && (failed || test.ratio > 1.0) {
            last_failure = test.branch;
            h = step * shrink(test.ratio);
            continue;
        }
        // Accept the step [v, vb] and collect the candidates on it.
        real_roots = new_real;
        let last_step = vb >= opts.v_max;
        let mut candidates: Vec<(usize, usize)> = Vec::new();
        for (b, state) in new_states {
            let prev = branches[b].last();
            let (ma, da) = prev.margin(zeta);
            let (mb, db) = state.margin(zeta);
            let scale = mag(prev.lambda).max(mag(state.lambda));
            let margin = (opts.hump_margin + 4.0 * test.residual) * scale;
            // At rest every branch sits on the boundary (m = 0 for zeta = 0) and leaves it.
            let below = ma < 0.0 || (prev.speed == 0.0 && ma <= 0.0 && da < 0.0);
            let crossing = below && mb >= 0.0;
            let hump = below
                && hermite_maxima(ma, da, mb, db, step)
                    .iter()
                    .any(|&(_, value)| value >= -margin);
            let rising_at_ceiling = last_step && below && mb >= -margin && db > 0.0;
            branches[b].history.push(state);
            if crossing || hump || rising_at_ceiling {
                candidates.push((b, branches[b].history.len() - 2));
            }
        }
        // The checks of the reduction, on every left-out mode and every branch: at checkpoints
        // spaced geometrically in speed (to give up early), at the ceiling and where a candidate
        // is found. Both estimates grow with V (docs/model.md section 10, assumption A3).
        let checkpoint = vb >= CHECKPOINT_RATIO * last_check || last_step || !candidates.is_empty();
        if checkpoint {
            last_check = vb;
        }
        if reduced
            && checkpoint
            && !(truncated_modes_clear(sys, &coupling, vb, zeta)
                && branches
                    .iter()
                    .filter(|b| b.last().speed == vb)
                    .all(|b| truncation_clear(&coupling, &scan, b.last(), zeta, opts.hump_margin)))
        {
            return Ok(Scan {
                best: None,
                speeds,
                valid: false,
            });
        }
        // Unmatched eigenvalues start new branches (born from real roots).
        for j in unmatched_found {
            let mut x = vec![C64::new(1.0, 0.0); k];
            let mut y = x.clone();
            if let Ok((lambda, dlambda)) = scan.refine(vb, found[j], &mut x, &mut y, ws) {
                branches.push(Branch {
                    mode: usize::MAX,
                    history: vec![Eigenpair {
                        speed: vb,
                        lambda,
                        dlambda,
                        x,
                        y,
                    }],
                });
            }
        }
        for (b, ia) in candidates {
            let window = (vb + 2.0 * step).min(opts.v_max);
            if let Some(point) = confirm(&full, &branches[b], ia, zeta, window, ws)? {
                let point = FlutterPoint {
                    mode: branches[b].mode,
                    ..point
                };
                if point.speed <= opts.v_max && best.is_none_or(|p| point.speed < p.speed) {
                    best = Some(point);
                }
            }
        }
        v = vb;
        // Both the trapezoid residual and the prediction error that the matching measures are
        // third order in the step: aim the next step at a fraction of either limit.
        let ratio = test.ratio.max(worst_match / AMBIGUOUS);
        h = (step * grow(ratio)).clamp(min_step, max_step);
    }
    Ok(Scan {
        best,
        speeds,
        valid: true,
    })
}

/// A match is ambiguous when its distance exceeds this fraction of the distance to the nearest
/// other candidate (see [`match_branches`]).
const AMBIGUOUS: f64 = 0.5;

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

/// The trapezoid test of a step over its branches.
struct TrapezoidTest {
    /// The worst [`branch_trapezoid_ratio`]: the step is too long when it exceeds 1.
    ratio: f64,
    /// The branch that has it.
    branch: Option<usize>,
    /// The largest residual of a branch that matters (near the boundary).
    residual: f64,
}

fn trapezoid_test(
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
enum Verdict {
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
struct StepLimit {
    /// The step: from `speed - step` to `speed`.
    speed: f64,
    step: f64,
    /// Whether a step may still be rejected (it is longer than the smallest step).
    enforced: bool,
    tolerance: f64,
    zeta: f64,
    hump_margin: f64,
    /// The branch to follow first: the one that failed the last rejected step.
    first: Option<usize>,
}

/// The outcome of [`track`].
struct Tracking {
    /// The branches whose iteration converged to an oscillatory root, with their new states.
    states: Vec<(usize, Eigenpair)>,
    /// The real roots followed (complete only when verified).
    reals: Vec<Eigenpair>,
    verdict: Verdict,
    /// [`Matching::worst`] of the roots found (infinite when they were not matched); for
    /// [`Verdict::TooLong`], the failing [`branch_trapezoid_ratio`].
    worst: f64,
    /// For [`Verdict::TooLong`], the branch that failed.
    failed: Option<usize>,
}

/// Follows every live branch and every real root of the scanning model to `vb` by
/// Rayleigh-quotient iteration from its prediction. Verified only when every branch converged to
/// the eigenvalue its own prediction points at, the real roots stayed real, and the eigenvalues
/// found account for the whole spectrum: sum lambda = tr S and sum lambda^2 = tr S^2 of the
/// 2k x 2k state matrix (a branch that slipped onto another's eigenvalue breaks both identities).
fn track(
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
        let (mut x, mut y) = (prev.x.clone(), prev.y.clone());
        let sigma = branches[b].predict(step);
        match scan.refine(vb, sigma, &mut x, &mut y, ws) {
            Ok((lambda, dlambda)) if lambda.im > 1e-7 * mag(lambda) => {
                let state = Eigenpair {
                    speed: vb,
                    lambda,
                    dlambda,
                    x,
                    y,
                };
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
        let (mut x, mut y) = (r.x.clone(), r.y.clone());
        let sigma = C64::new((r.lambda + step * r.dlambda).re, 0.0);
        match scan.refine(vb, sigma, &mut x, &mut y, ws) {
            Ok((lambda, dlambda)) if lambda.im.abs() <= 1e-9 * mag(lambda) => {
                reals.push(Eigenpair {
                    speed: vb,
                    lambda,
                    dlambda,
                    x,
                    y,
                })
            }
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

struct Matching {
    pairs: Vec<(usize, usize)>,
    unmatched_branches: Vec<usize>,
    unmatched_found: Vec<usize>,
    unambiguous: bool,
    /// Largest ratio of a match's distance to the distance of the nearest other candidate (other
    /// root for its prediction, other prediction for its root), over the oscillatory matches;
    /// the matching is ambiguous when it exceeds [`AMBIGUOUS`].
    worst: f64,
}

/// Greedy nearest-prediction assignment of the eigenvalues `found` at V + h to the live branches.
fn match_branches(branches: &[Branch], alive: &[usize], found: &[C64], h: f64) -> Matching {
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

/// Confirms a candidate of `branch` flagged on the scan step starting at history index `ia`, on
/// the full model: the lowest crossing of m = 0 from below of the followed branch, searching
/// from a point below the boundary up to the speed `window` at most.
fn confirm(
    full: &Qep,
    branch: &Branch,
    ia: usize,
    zeta: f64,
    window: f64,
    ws: &mut Workspace,
) -> Result<Option<FlutterPoint>, NumericalError> {
    let below = |p: &Eigenpair| {
        let (m, d) = p.margin(zeta);
        m < 0.0 || (p.speed == 0.0 && m <= 0.0 && d < 0.0)
    };
    // A start below the boundary on the full model: walk back along the scan history.
    let mut ia = ia;
    let side = Accept::SideOf(zeta);
    let mut prev = full.follow_until(branch.history[ia].speed, &branch.history[ia], side, ws)?;
    while !below(&prev) {
        if ia == 0 {
            return Ok(None);
        }
        ia -= 1;
        prev = full.follow_until(branch.history[ia].speed, &branch.history[ia], side, ws)?;
    }
    let h = branch.history[ia + 1].speed - branch.history[ia].speed;
    // March forward: first through the scan's own speeds, then by Newton-limited steps.
    let mut next_index = ia + 1;
    loop {
        let (m, d) = prev.margin(zeta);
        let v = if next_index < branch.history.len() {
            branch.history[next_index].speed
        } else {
            if prev.speed >= window {
                return Ok(None);
            }
            let newton = if d > 0.0 { -m / d } else { h };
            (prev.speed + newton.clamp(h / 16.0, h)).min(window)
        };
        let start = if next_index < branch.history.len() {
            let s = &branch.history[next_index];
            next_index += 1;
            s
        } else {
            &prev
        };
        let p = full.follow_until(v, start, side, ws)?;
        let (mp, dp) = p.margin(zeta);
        if mp >= 0.0 {
            return crossing(full, prev, p, zeta, ws).map(Some);
        }
        let peaks = hermite_maxima(m, d, mp, dp, p.speed - prev.speed);
        if !peaks.is_empty() || (d > 0.0 && dp <= 0.0) {
            // The branch turns on (prev, p): locate its maximum.
            return match peak(full, prev.clone(), p, zeta, ws)? {
                Some(top) => crossing(full, prev, top, zeta, ws).map(Some),
                None => Ok(None),
            };
        }
        if dp <= 0.0 && next_index >= branch.history.len() {
            return Ok(None);
        }
        prev = p;
    }
}

/// The maximum of m on (a, b) with m'(a) > 0 > m'(b), by regula falsi on m'. Returns the first
/// point found with m >= 0, or `None` when the maximum stays below the boundary.
fn peak(
    full: &Qep,
    mut a: Eigenpair,
    mut b: Eigenpair,
    zeta: f64,
    ws: &mut Workspace,
) -> Result<Option<Eigenpair>, NumericalError> {
    for _ in 0..80 {
        let (ma, fa) = a.margin(zeta);
        let (mb, fb) = b.margin(zeta);
        if !(fa > 0.0 && fb < 0.0) {
            return Ok(None);
        }
        let width = b.speed - a.speed;
        // Upper bound of m on [a, b] from the two tangent lines.
        let bound = ma + fa * (mb - ma - fb * width) / (fa - fb);
        if bound < 0.0 || width <= 1e-10 * b.speed.max(1.0) {
            return Ok(None);
        }
        let mut vm = a.speed - fa * width / (fb - fa);
        if !(vm > a.speed + 0.02 * width && vm < b.speed - 0.02 * width) {
            vm = 0.5 * (a.speed + b.speed);
        }
        let start = if vm - a.speed < b.speed - vm { &a } else { &b };
        let p = full.follow(vm, start, ws)?;
        let (mp, dp) = p.margin(zeta);
        if mp >= 0.0 {
            return Ok(Some(p));
        }
        if dp > 0.0 {
            a = p;
        } else {
            b = p;
        }
    }
    Ok(None)
}

/// The root in (0, 1) of the cubic Hermite interpolant of (m, m') on [a, a + h], by bisection
/// (the ends bracket a sign change).
fn hermite_root(m0: f64, d0: f64, m1: f64, d1: f64, h: f64) -> f64 {
    let (g0, g1) = (h * d0, h * d1);
    let c2 = 3.0 * (m1 - m0) - 2.0 * g0 - g1;
    let c3 = 2.0 * (m0 - m1) + g0 + g1;
    let p = |t: f64| m0 + t * (g0 + t * (c2 + t * c3));
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if p(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Safeguarded Newton iteration for m(V) = 0 between `lo` (m < 0) and `hi` (m >= 0), started
/// from the root of the cubic Hermite interpolant of the bracket.
fn crossing(
    full: &Qep,
    mut lo: Eigenpair,
    mut hi: Eigenpair,
    zeta: f64,
    ws: &mut Workspace,
) -> Result<FlutterPoint, NumericalError> {
    let (ml, dl) = lo.margin(zeta);
    let (mh, dh) = hi.margin(zeta);
    let width = hi.speed - lo.speed;
    let mut v = lo.speed + width * hermite_root(ml, dl, mh, dh, width);
    let mut cur = if v - lo.speed < hi.speed - v {
        lo.clone()
    } else {
        hi.clone()
    };
    for _ in 0..100 {
        let start = [&lo, &hi, &cur]
            .into_iter()
            .min_by(|p, q| (p.speed - v).abs().total_cmp(&(q.speed - v).abs()))
            .expect("three candidates");
        let p = full.follow(v, start, ws)?;
        let (m, d) = p.margin(zeta);
        if m >= 0.0 {
            hi = p.clone();
        } else {
            lo = p.clone();
        }
        cur = p;
        let width = hi.speed - lo.speed;
        let mut next = cur.speed - m / d;
        if !(next > lo.speed && next < hi.speed && next.is_finite()) {
            let (ml, _) = lo.margin(zeta);
            let (mh, _) = hi.margin(zeta);
            next = lo.speed - ml * width / (mh - ml);
            if !(next > lo.speed + 0.05 * width && next < hi.speed - 0.05 * width) {
                next = 0.5 * (lo.speed + hi.speed);
            }
        }
        let step = (next - cur.speed).abs();
        v = next;
        // Newton converges quadratically: after a step of 1e-6 V the error is ~1e-12 V.
        if step <= 1e-6 * cur.speed.max(1.0) || width <= 1e-11 * hi.speed.max(1.0) {
            break;
        }
    }
    // The frequency at the root, to second order in the last step.
    let omega = cur.lambda.im + (v - cur.speed) * cur.dlambda.im;
    Ok(FlutterPoint {
        speed: v,
        frequency_hz: omega / (2.0 * std::f64::consts::PI),
        mode: usize::MAX,
    })
}

/// The stability margin at one airspeed: every root of the full model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Margin {
    /// Airspeed (m/s).
    pub speed: f64,
    /// Smallest damping ratio -Re lambda / |lambda| over the oscillatory roots.
    pub min_damping_ratio: f64,
    /// Largest real part of any root (1/s): positive when unstable.
    pub max_growth_rate: f64,
    /// Frequency (Hz) of the root with the largest real part (0 for a real root).
    pub dominant_frequency_hz: f64,
    /// Frequencies (Hz) of the oscillatory roots, ascending.
    pub frequencies_hz: Vec<f64>,
}

/// All roots of the full model at speed `v`, from the balanced modal state matrix (similar to
/// S(V) of paper Eq. 20), summarised as a stability margin.
///
/// ```
/// use towsteer_core::{stability, Design, PlateModel, Settings};
/// let model = PlateModel::new(Settings::default()).unwrap();
/// let modal = model.modal(&Design::c1()).unwrap();
/// assert!(stability::margin(&modal, 25.0).unwrap().max_growth_rate < 0.0);
/// assert!(stability::margin(&modal, 35.0).unwrap().max_growth_rate > 0.0); // flutter at 31.15
/// ```
pub fn margin(sys: &ModalSystem, v: f64) -> Result<Margin, NumericalError> {
    linalg::clear_upper_vector_state();
    let n = sys.n;
    let mut ws = Workspace::new(n);
    let s = sys.state_matrix(v, n);
    let a = grown(&mut ws.state, 4 * n * n);
    for i in 0..2 * n {
        for j in 0..2 * n {
            a[i * 2 * n + j] = s[(i, j)];
        }
    }
    eig::eigenvalues(a, 2 * n, &mut ws.eigs[..2 * n], &mut ws.eig)?;
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut out = Margin {
        speed: v,
        min_damping_ratio: f64::INFINITY,
        max_growth_rate: f64::NEG_INFINITY,
        dominant_frequency_hz: 0.0,
        frequencies_hz: Vec::with_capacity(n),
    };
    for l in &ws.eigs[..2 * n] {
        if l.re > out.max_growth_rate {
            out.max_growth_rate = l.re;
            out.dominant_frequency_hz = l.im.abs() / two_pi;
        }
        if l.im > 0.0 {
            out.min_damping_ratio = out.min_damping_ratio.min(-l.re / l.norm());
            out.frequencies_hz.push(l.im / two_pi);
        }
    }
    out.frequencies_hz.sort_by(f64::total_cmp);
    Ok(out)
}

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
    linalg::clear_upper_vector_state();
    let n = sys.n;
    let qep = Qep::new(sys, n, 1e-6);
    let mut ws = Workspace::new(n);
    let mut branches: Vec<Branch> = qep
        .at_rest()
        .into_iter()
        .enumerate()
        .map(|(mode, p)| Branch {
            mode,
            history: vec![p],
        })
        .collect();
    let mut out = Vec::with_capacity(speeds.len());
    let mut v = 0.0;
    let record = |branches: &[Branch], v: f64| SweepPoint {
        speed: v,
        modes: branches
            .iter()
            .map(|b| {
                let p = b.last();
                (p.speed == v).then(|| (p.frequency_hz(), p.damping_ratio()))
            })
            .collect(),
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
                let prev = branches[b].last().clone();
                let (mut x, mut y) = (prev.x.clone(), prev.y.clone());
                let (lambda, dlambda) = qep.refine(vb, found[j], &mut x, &mut y, &mut ws)?;
                branches[b].history = vec![Eigenpair {
                    speed: vb,
                    lambda,
                    dlambda,
                    x,
                    y,
                }];
            }
            for j in matching.unmatched_found {
                let mut x = vec![C64::new(1.0, 0.0); n];
                let mut y = x.clone();
                let (lambda, dlambda) = qep.refine(vb, found[j], &mut x, &mut y, &mut ws)?;
                branches.push(Branch {
                    mode: branches.len(),
                    history: vec![Eigenpair {
                        speed: vb,
                        lambda,
                        dlambda,
                        x,
                        y,
                    }],
                });
            }
            v = vb;
            h = (2.0 * step).min(target - v).max(1e-3);
        }
        out.push(record(&branches, target));
    }
    let width = branches.len();
    for p in &mut out {
        p.modes.resize(width, None);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_finds_interior_maximum() {
        // m(t) = -(t - 0.4)^2 + 0.01 on [0, 1] sampled with exact derivatives.
        let f = |t: f64| -(t - 0.4) * (t - 0.4) + 0.01;
        let d = |t: f64| -2.0 * (t - 0.4);
        let maxima = hermite_maxima(f(0.0), d(0.0), f(1.0), d(1.0), 1.0);
        assert_eq!(maxima.len(), 1);
        assert!((maxima[0].0 - 0.4).abs() < 1e-12);
        assert!((maxima[0].1 - 0.01).abs() < 1e-12);
    }

    /// The unconverged-mode flag is serialised only when set, and its warning names the speeds
    /// at both M.
    #[test]
    fn unconverged_flag_serialises_and_warns() {
        let mut r = StabilityResult {
            flutter: Some(FlutterPoint {
                speed: 4.8,
                frequency_hz: 2800.0,
                mode: usize::MAX,
            }),
            divergence_speed: None,
            natural_frequencies_hz: vec![1.0],
            v_max: 150.0,
            scan_speeds: 3,
            unconverged: None,
        };
        assert!(r.warning().is_none());
        let plain = serde_json::to_string(&r).unwrap();
        assert!(!plain.contains("unconverged"), "{plain}");
        r.unconverged = Some(UnconvergedInstability {
            speed: 4.8,
            frequency_hz: 2800.0,
            terms: 12,
            check_terms: 16,
            check_speed: None,
        });
        let flagged = serde_json::to_string(&r).unwrap();
        assert!(
            flagged.contains("\"unconverged\":{\"speed\":4.8"),
            "{flagged}"
        );
        let back: StabilityResult = serde_json::from_str(&flagged).unwrap();
        assert_eq!(back, r);
        let w = r.warning().unwrap();
        assert!(w.contains("not converged in M"), "{w}");
        assert!(
            w.contains("M = 12 it is at 4.80 m/s, with M = 16 none below 150 m/s"),
            "{w}"
        );
    }

    #[test]
    fn nearest_root_of_quadratic() {
        let (a2, a1, a0) = (C64::new(1.0, 0.0), C64::new(-3.0, 0.0), C64::new(2.0, 0.0));
        assert!((nearest_root(a2, a1, a0, C64::new(1.9, 0.1)) - 2.0).norm() < 1e-14);
        assert!((nearest_root(a2, a1, a0, C64::new(0.9, 0.1)) - 1.0).norm() < 1e-14);
    }

    #[test]
    fn algebraic_square_root_is_the_principal_one() {
        for z in [
            C64::new(3.0, 4.0),
            C64::new(-3.0, 4.0),
            C64::new(-3.0, -4.0),
            C64::new(3.0, -4.0),
            C64::new(-2.0, 0.0),
            C64::new(2.0, 0.0),
            C64::new(0.0, -1e-5),
            C64::new(-1e6, 1e-9),
            ZERO,
        ] {
            let (ours, polar) = (csqrt(z), z.sqrt());
            assert!(
                (ours - polar).norm() <= 1e-15 * polar.norm(),
                "{z}: {ours} vs {polar}"
            );
            assert!((ours * ours - z).norm() <= 1e-15 * z.norm(), "{z}");
        }
    }
}

#[cfg(test)]
mod discrepancy {
    use super::*;
    use crate::{Design, PlateModel, Settings};

    /// The hump margin is what makes the reduced scan safe: along the low branches of random
    /// designs, wherever a branch is near the boundary (damping ratio below 0.05),
    /// |Re lambda_K - Re lambda_full| / |lambda| of the default K-mode scanning model stays well
    /// inside it. Measured on these designs: K = 6: 2.8e-2, K = 8: 6.3e-3, K = 10: 2.8e-3,
    /// K = 12: 1.5e-4; the defaults (K = 8, margin 0.02) leave a factor of 3.
    #[test]
    fn reduced_model_damping_error_is_inside_the_hump_margin() {
        let model = PlateModel::new(Settings::default()).unwrap();
        let opts = StabilityOptions::default();
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12345);
        let mut rnd = || rng.random::<f64>() * 180.0 - 90.0;
        let k = opts.scan_modes;
        let mut worst: f64 = 0.0;
        for d in 0..30 {
            let layup = if d % 2 == 0 {
                vec![0.0, -45.0, 45.0]
            } else {
                vec![-45.0, 45.0, 45.0]
            };
            let modal = model.modal(&Design::new(layup, rnd(), rnd())).unwrap();
            let red = Qep::new(&modal, k, 1e-6);
            let full = Qep::new(&modal, modal.n, 1e-6);
            let mut ws = Workspace::new(modal.n);
            let mut states = red.at_rest();
            for step in 1..=12 {
                let v = 5.0 * step as f64;
                for st in states.iter_mut().take(4) {
                    if let Ok(p) = red.follow(v, st, &mut ws) {
                        if let Ok(f) = full.follow(v, &p, &mut ws) {
                            let same_branch = (f.lambda - p.lambda).norm() < 0.05 * p.lambda.norm();
                            // Only branches near the boundary can hide a crossing.
                            if same_branch && f.damping_ratio() < 0.05 {
                                worst =
                                    worst.max((f.lambda.re - p.lambda.re).abs() / p.lambda.norm());
                            }
                        }
                        *st = p;
                    }
                }
            }
        }
        println!("K = {k}: worst |dRe|/|lambda| = {worst:.3e}");
        assert!(worst < 0.5 * opts.hump_margin, "{worst}");
    }
}
