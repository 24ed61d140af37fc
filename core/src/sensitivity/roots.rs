//! Eigenvalue sensitivities of the roots of
//! T(lambda) = lambda^2 A + lambda rho V B + rho V^2 C + E with respect to the tow angles, and
//! the small complex null-vector solver the divergence problem needs (docs/model.md section 14).

use num_complex::Complex64;

use super::stiffness::StiffnessDerivatives;
use crate::linalg::SplitLu;
use crate::stability::Eigenpair;
use crate::system::ModalSystem;

pub(super) type C64 = Complex64;

/// What the sensitivities of one design share: its modal system and its stiffness derivatives.
pub(super) struct Ctx<'a> {
    pub(super) sys: &'a ModalSystem,
    pub(super) dd: &'a StiffnessDerivatives,
}

/// d/dp of the components of a gradient, [T0_k, T1_k] per ply.
pub(super) type Grad = Vec<[f64; 2]>;

impl Ctx<'_> {
    /// dlambda/dp = -(y^H dE/dp x) / (y^H (2 lambda I + rho V Bt) x) of the eigenpair `p` of the
    /// quadratic eigenproblem (modal coordinates; the physical vectors are Phi x, Phi y).
    pub(super) fn dlambda(&self, p: &Eigenpair) -> Vec<[C64; 2]> {
        let n = self.sys.n;
        let rv = self.sys.rho * p.speed;
        let mut yx = C64::new(0.0, 0.0);
        let mut ybx = C64::new(0.0, 0.0);
        for i in 0..n {
            let bx: C64 = (0..n).map(|j| self.sys.b[i * n + j] * p.x[j]).sum();
            yx += p.y[i].conj() * p.x[i];
            ybx += p.y[i].conj() * bx;
        }
        let den = 2.0 * p.lambda * yx + rv * ybx;
        self.dd
            .bilinear(&self.sys.phi, &p.y, &p.x)
            .into_iter()
            .map(|[a, b]| [-a / den, -b / den])
            .collect()
    }
}

/// The margin m = Re lambda + zeta |lambda| (zero where the damping ratio is zeta) and its
/// derivative along a change dlambda of the eigenvalue.
pub(super) fn margin(lambda: C64, zeta: f64) -> f64 {
    lambda.re + zeta * lambda.norm()
}

/// dm = Re dlambda + zeta Re(conj(lambda) dlambda) / |lambda|.
pub(super) fn dmargin(lambda: C64, dlambda: C64, zeta: f64) -> f64 {
    dlambda.re + zeta * (lambda.conj() * dlambda).re / lambda.norm()
}

/// The damping ratio zeta = -Re lambda / |lambda| and its derivative along dlambda:
/// dzeta = -Re dlambda / |lambda| + Re lambda Re(conj(lambda) dlambda) / |lambda|^3.
pub(super) fn ddamping(lambda: C64, dlambda: C64) -> f64 {
    let r = lambda.norm();
    -dlambda.re / r + lambda.re * (lambda.conj() * dlambda).re / (r * r * r)
}

/// The eigenvalue with damping ratio `zeta` and frequency `frequency_hz` (Im lambda / 2 pi).
pub(super) fn from_damping(zeta: f64, frequency_hz: f64) -> C64 {
    let im = std::f64::consts::TAU * frequency_hz;
    let s = (1.0 - zeta * zeta).max(1e-300).sqrt();
    C64::new(-zeta * im / s, im)
}

/// The l1 norm of a gradient: the largest change of the quantity to first order over design
/// changes of at most one degree in every tow angle.
pub(super) fn l1(g: &[[f64; 2]]) -> f64 {
    g.iter().map(|[a, b]| a.abs() + b.abs()).sum()
}

/// a - b componentwise.
pub(super) fn minus(a: &[[f64; 2]], b: &[[f64; 2]]) -> Grad {
    a.iter()
        .zip(b)
        .map(|([a0, a1], [b0, b1])| [a0 - b0, a1 - b1])
        .collect()
}

/// s g componentwise.
pub(super) fn scaled(g: &[[f64; 2]], s: f64) -> Grad {
    g.iter().map(|[a, b]| [s * a, s * b]).collect()
}

/// Right and left null vectors (x with A x ~ 0, y with y^H A ~ 0, unit norm) of a nearly
/// singular complex matrix A = re + i im (row-major n x n), by three steps of inverse iteration
/// from the vector of ones on its LU factors.
pub(super) fn null_vectors(re: &[f64], im: &[f64], n: usize) -> (Vec<C64>, Vec<C64>) {
    let mut lu = SplitLu::new(n);
    let norm = {
        let (r, i) = lu.parts_mut(n);
        r.copy_from_slice(&re[..n * n]);
        i.copy_from_slice(&im[..n * n]);
        (0..n)
            .map(|a| {
                (0..n)
                    .map(|b| re[a * n + b].hypot(im[a * n + b]))
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
    };
    lu.factor(1e-15 * norm.max(1e-300));
    let iterate = |adjoint: bool| -> Vec<C64> {
        let (mut vr, mut vi) = (vec![1.0; n], vec![0.0; n]);
        for _ in 0..3 {
            if adjoint {
                lu.solve_adjoint_split(&mut vr, &mut vi);
            } else {
                lu.solve_split(&mut vr, &mut vi);
            }
            let s = vr
                .iter()
                .zip(&vi)
                .map(|(a, b)| a * a + b * b)
                .sum::<f64>()
                .sqrt();
            if s > 0.0 && s.is_finite() {
                vr.iter_mut().for_each(|v| *v /= s);
                vi.iter_mut().for_each(|v| *v /= s);
            }
        }
        vr.iter().zip(&vi).map(|(&a, &b)| C64::new(a, b)).collect()
    };
    (iterate(false), iterate(true))
}
