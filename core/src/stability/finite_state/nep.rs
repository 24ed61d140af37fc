//! The nonlinear eigenproblem T(lambda, V) of the finite-state model's modal coordinates, with
//! Jones' lift deficiency in the Laplace variable, and its two-sided Rayleigh-functional
//! iteration.

use super::options::{NEP_ITERATIONS, NEP_STAGNATION, NEP_TOLERANCE};
use crate::aero::finite_state::ModalMatrices;
use crate::aero::theodorsen::JONES;
use crate::error::NumericalError;
use crate::linalg::SplitLu;
use crate::stability::{mag, Eigenpair, C64, ZERO};

/// Jones' lift deficiency C_J = c0 + sum_j A_j beta_j / (lambda + beta_j), beta_j = b_j V / b,
/// with dC_J/dlambda and dC_J/dV.
pub(super) fn jones(lambda: C64, v: f64, b: f64) -> (C64, C64, C64) {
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
pub(super) struct Weights {
    pub(super) m: C64,
    pub(super) a: C64,
    pub(super) w: C64,
    pub(super) d: C64,
    pub(super) o: f64,
}

/// The weights of T, dT/dlambda and dT/dV at (lambda, V).
pub(super) fn weights(rho: f64, b: f64, lambda: C64, v: f64) -> [Weights; 3] {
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
pub(super) struct Forms {
    pub(super) m: C64,
    pub(super) a: C64,
    pub(super) w: C64,
    pub(super) d: C64,
    pub(super) o: C64,
}

impl Forms {
    pub(super) fn of(&self, w: &Weights) -> C64 {
        w.m * self.m + w.a * self.a + w.w * self.w + w.d * self.d + w.o * self.o
    }
}

/// The nonlinear eigenproblem T(lambda, V) of one model with its workspace.
pub(super) struct Nep<'a> {
    pub(super) m: &'a ModalMatrices,
    /// Absolute round-off floor of a root: 1e-15 of the largest natural frequency.
    pub(super) floor: f64,
    pub(super) lu: SplitLu,
    pub(super) ur: Vec<f64>,
    pub(super) ui: Vec<f64>,
}

impl<'a> Nep<'a> {
    pub(super) fn new(m: &'a ModalMatrices) -> Self {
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
    pub(super) fn entry(&self, w: &Weights, i: usize, j: usize) -> C64 {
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
    pub(super) fn forms(&self, x: &[C64], y: &[C64]) -> Forms {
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
    pub(super) fn factor(&mut self, w: &Weights) {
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
    pub(super) fn solve(&mut self, b: &mut [C64], adjoint: bool) {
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
    pub(super) fn root(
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
    pub(super) fn follow(
        &mut self,
        v: f64,
        start: &Eigenpair,
    ) -> Result<Eigenpair, NumericalError> {
        let guess = start.lambda + start.dlambda * (v - start.speed);
        self.root(v, guess, &start.x, &start.y)
    }
}

/// The root of T at `v` near `lambda` (from a dense solve), or `None` when the iteration
/// does not converge.
pub(crate) fn polish(m: &ModalMatrices, v: f64, lambda: C64) -> Option<C64> {
    Nep::new(m).root(v, lambda, &[], &[]).ok().map(|p| p.lambda)
}
