//! The quadratic eigenproblem on the leading k modes of a modal system: its blocks, two-sided
//! Rayleigh-quotient iteration on it, and the dense solve of its state matrix, with the buffers
//! they reuse across speeds.

use super::{mag, Eigenpair, C64, ZERO};
use crate::eig::{self, EigWorkspace};
use crate::error::NumericalError;
use crate::linalg;
use crate::system::ModalSystem;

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
pub(super) struct Workspace {
    lu: linalg::SplitLu,
    pub(super) state: Vec<f64>,
    pub(super) eig: EigWorkspace,
    pub(super) eigs: Vec<C64>,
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
    pub(super) real_count: usize,
}

/// The first `len` entries of `buf`, grown to that on first use (the dense buffer of a
/// [`Workspace`]: the scan only needs its own small state matrix, most evaluations nothing
/// larger, so it is not allocated at full size up front).
pub(super) fn grown(buf: &mut Vec<f64>, len: usize) -> &mut [f64] {
    if buf.len() < len {
        buf.resize(len, 0.0);
    }
    &mut buf[..len]
}

impl Workspace {
    pub(super) fn new(n: usize) -> Self {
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
pub(super) enum Accept {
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
pub(super) struct Qep<'a> {
    pub(super) sys: &'a ModalSystem,
    pub(super) k: usize,
    /// Relative size of a Rayleigh-quotient correction after which the updated eigenvalue is
    /// accepted (its error is then of the order of the cube of this).
    accept: f64,
    /// The leading k x k blocks of Bt and Ct (row-major) and their transposes, so that products
    /// with either side run along contiguous rows.
    pub(super) bt: Vec<f64>,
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
    pub(super) fn new(sys: &'a ModalSystem, k: usize, accept: f64) -> Self {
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
    pub(super) fn oscillatory_eigenvalues(
        &self,
        v: f64,
        ws: &mut Workspace,
    ) -> Result<usize, NumericalError> {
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
    pub(super) fn state_traces(&self, v: f64) -> (f64, f64) {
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
    pub(super) fn follow(
        &self,
        v: f64,
        guess: &Eigenpair,
        ws: &mut Workspace,
    ) -> Result<Eigenpair, NumericalError> {
        self.follow_until(v, guess, Accept::Converged, ws)
    }

    /// The eigenpair at speed `v` by [`Qep::refine`] from `sigma` with the starting vectors `x`,
    /// `y` (length k).
    pub(super) fn eigenpair(
        &self,
        v: f64,
        sigma: C64,
        mut x: Vec<C64>,
        mut y: Vec<C64>,
        ws: &mut Workspace,
    ) -> Result<Eigenpair, NumericalError> {
        let (lambda, dlambda) = self.refine(v, sigma, &mut x, &mut y, ws)?;
        Ok(Eigenpair {
            speed: v,
            lambda,
            dlambda,
            x,
            y,
        })
    }

    /// The eigenpair at speed `v` of a root `sigma` that no branch leads to (a root of the dense
    /// solve that is real or starts a new branch): [`Qep::eigenpair`] from the vector of ones on
    /// both sides.
    pub(super) fn born(
        &self,
        v: f64,
        sigma: C64,
        ws: &mut Workspace,
    ) -> Result<Eigenpair, NumericalError> {
        let x = vec![C64::new(1.0, 0.0); self.k];
        self.eigenpair(v, sigma, x.clone(), x, ws)
    }

    /// [`Qep::follow`] with a choice of when to stop.
    pub(super) fn follow_until(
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
    pub(super) fn at_rest(&self) -> Vec<Eigenpair> {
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

#[cfg(test)]
mod tests {
    use super::*;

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
