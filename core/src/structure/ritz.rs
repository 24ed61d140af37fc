//! Rayleigh-Ritz structure of the cantilevered plate: mass A and stiffness E (paper Eqs. 1-5).
//!
//! w(x, y, t) = sum_k q_k0 f_k(xi) + sum_k q_k1 f_k(xi) eta, xi = x/s, eta = y/c - 1/2,
//! with the spanwise functions of [`crate::structure::basis`]. Degrees of freedom are ordered
//! `[q_00 .. q_(M-1)0, q_01 .. q_(M-1)1]`: the first M carry plunge, the last M twist.
//! Since w_yy = 0 only D11, D16 and D66 enter the strain energy; the chordwise integrals are
//! exact (int 1 = c, int eta = 0, int eta^2 = c/12) and the spanwise ones use Gauss-Legendre.

use faer::Mat;

use crate::structure::basis::SpanwiseBasis;
use crate::structure::laminate::{Bending, Laminate};
use crate::structure::quadrature::gauss_legendre;

/// The spanwise functions tabulated at the Gauss points, shared by every design of a setting.
#[derive(Debug, Clone, PartialEq)]
pub struct Quadrature {
    /// The basis at the Gauss points.
    pub basis: SpanwiseBasis,
    /// Gauss weights on [0, 1].
    pub weights: Vec<f64>,
}

impl Quadrature {
    /// `terms` spanwise functions at `points` Gauss points.
    pub fn new(terms: usize, points: usize) -> Self {
        let (x, weights) = gauss_legendre(points);
        Self {
            basis: SpanwiseBasis::new(terms, &x),
            weights,
        }
    }

    /// Number of spanwise terms M.
    pub fn terms(&self) -> usize {
        self.basis.terms
    }

    /// G_kl = int_0^1 g(xi) a_k(xi) b_l(xi) dxi for tabulated a, b and a weight function g.
    pub fn gram(&self, a: &[f64], b: &[f64], g: impl Fn(usize, f64) -> f64) -> Mat<f64> {
        let m = self.terms();
        let mut out = Mat::<f64>::zeros(m, m);
        for (p, (&xi, &w)) in self.basis.points.iter().zip(&self.weights).enumerate() {
            let gw = w * g(p, xi);
            let (ar, br) = (&a[p * m..(p + 1) * m], &b[p * m..(p + 1) * m]);
            for k in 0..m {
                let ak = gw * ar[k];
                for l in 0..m {
                    out[(k, l)] += ak * br[l];
                }
            }
        }
        out
    }
}

/// Mass matrix A_ij = int int rho0 h phi_i phi_j dx dy for surface density `rho_h` (kg/m^2).
pub fn mass_matrix(quad: &Quadrature, span: f64, chord: f64, rho_h: f64) -> Mat<f64> {
    let m = quad.terms();
    let g1 = quad.gram(&quad.basis.f, &quad.basis.f, |_, _| 1.0);
    let mut a = Mat::<f64>::zeros(2 * m, 2 * m);
    for k in 0..m {
        for l in 0..m {
            a[(k, l)] = rho_h * chord * span * g1[(k, l)];
            a[(m + k, m + l)] = rho_h * chord / 12.0 * span * g1[(k, l)];
        }
    }
    a
}

/// Stiffness matrix E_ij = int int S_i^T D(x) S_j dx dy, S = [-w_xx, -w_yy, -2 w_xy], written
/// into `e` (2M x 2M).
///
/// With ' = d/dxi:
/// E_(k0,l0) = c/s^3 int D11 f_k'' f_l'';
/// E_(k0,l1) = 2/s^2 int D16 f_k'' f_l';
/// E_(k1,l1) = c/(12 s^3) int D11 f_k'' f_l'' + 4/(c s) int D66 f_k' f_l'.
pub fn stiffness_matrix(
    quad: &Quadrature,
    laminate: &Laminate,
    span: f64,
    chord: f64,
    e: &mut Mat<f64>,
) {
    stiffness_matrix_with(quad, span, chord, |xi| laminate.bending_at(xi), e);
}

/// [`stiffness_matrix`] for any bending stiffness distribution `bending(xi)` =
/// `[D11, D12, D22, D16, D26, D66]` at xi = x / s (for example D(x) interpolated between
/// stations). E is linear in D: the assembly is the same quadrature as for a laminate.
///
/// ```
/// use faer::Mat;
/// use towsteer_core::{structure::laminate::Laminate, structure::ritz::{stiffness_matrix, stiffness_matrix_with, Quadrature}};
/// use towsteer_core::{Design, Settings};
/// let s = Settings::default();
/// let quad = Quadrature::new(s.terms, s.gauss_points);
/// let lam = Laminate::new(&s, &Design::c1());
/// let (mut e1, mut e2) = (Mat::<f64>::zeros(24, 24), Mat::<f64>::zeros(24, 24));
/// stiffness_matrix(&quad, &lam, s.span, s.chord, &mut e1);
/// stiffness_matrix_with(&quad, s.span, s.chord, |xi| lam.bending_at(xi), &mut e2);
/// assert_eq!(e1, e2);
/// ```
pub fn stiffness_matrix_with(
    quad: &Quadrature,
    span: f64,
    chord: f64,
    bending: impl Fn(f64) -> Bending,
    e: &mut Mat<f64>,
) {
    let m = quad.terms();
    let b = &quad.basis;
    let (s, c) = (span, chord);
    // The three distinct integrals, accumulated row-major so that the inner loops run along
    // contiguous rows: int D11 f_k'' f_l'', int D16 f_k'' f_l', int D66 f_k' f_l' (weighted).
    let mut bend = vec![0.0; m * m];
    let mut couple = vec![0.0; m * m];
    let mut shear = vec![0.0; m * m];
    for (p, (&xi, &w)) in b.points.iter().zip(&quad.weights).enumerate() {
        let d = bending(xi);
        let (d11, d16, d66) = (d[0], d[3], d[5]);
        let f1 = &b.df[p * m..(p + 1) * m];
        let f2 = &b.d2f[p * m..(p + 1) * m];
        let w11 = w * d11 / (s * s * s);
        let w16 = w * 2.0 * d16 / (s * s);
        let w66 = w * 4.0 * d66 / (c * s);
        let rows = bend
            .chunks_exact_mut(m)
            .zip(couple.chunks_exact_mut(m))
            .zip(shear.chunks_exact_mut(m));
        for (((rb, rc), rs), (&f2k, &f1k)) in rows.zip(f2.iter().zip(f1)) {
            let (a11, a16, a66) = (w11 * f2k, w16 * f2k, w66 * f1k);
            for l in 0..m {
                rb[l] += a11 * f2[l];
                rc[l] += a16 * f1[l];
                rs[l] += a66 * f1[l];
            }
        }
    }
    for k in 0..m {
        for l in 0..m {
            let kl = k * m + l;
            e[(k, l)] = c * bend[kl];
            e[(k, m + l)] = couple[kl];
            e[(m + l, k)] = couple[kl];
            e[(m + k, m + l)] = c / 12.0 * bend[kl] + shear[kl];
        }
    }
}
