//! Rayleigh-Ritz structure of the cantilevered plate: mass A and stiffness E (paper Eqs. 1-5).
//!
//! w(x, y, t) = sum_n sum_k q_kn(t) f_k(xi) g_n(eta), xi = x/s, eta = y/c - 1/2, with the
//! spanwise functions f_k of [`crate::structure::basis`] (k = 0..M-1) and the chordwise
//! functions g_n of [`crate::structure::chordwise`] (n = 0..N-1; g_0 = 1, g_1 = eta). Degrees of
//! freedom are ordered chordwise order by chordwise order, `[q_00 .. q_(M-1)0, q_01 .. q_(M-1)1,
//! q_02 ..]`: the first M carry plunge, the next M twist, the rest chordwise bending. N = 2 is the
//! paper's chordwise-rigid model (docs/model.md section 4), where w_yy = 0 and only D11, D16 and
//! D66 enter; with N > 2 the whole energy density does (section 15). The chordwise integrals are
//! exact and the spanwise ones use Gauss-Legendre.

use faer::Mat;

use crate::settings::Settings;
use crate::structure::basis::SpanwiseBasis;
use crate::structure::chordwise::ChordwiseBasis;
use crate::structure::laminate::{Bending, Laminate};
use crate::structure::quadrature::gauss_legendre;

/// The spanwise functions tabulated at the Gauss points and the chordwise functions with their
/// integrals, shared by every design of a setting.
#[derive(Debug, Clone, PartialEq)]
pub struct Quadrature {
    /// The spanwise basis at the Gauss points.
    pub basis: SpanwiseBasis,
    /// Gauss weights on [0, 1].
    pub weights: Vec<f64>,
    /// The chordwise functions.
    pub chordwise: ChordwiseBasis,
}

impl Quadrature {
    /// `terms` spanwise functions at `points` Gauss points, with the two chordwise functions of
    /// the chordwise-rigid model.
    pub fn new(terms: usize, points: usize) -> Self {
        Self::with_chord_terms(terms, 2, points)
    }

    /// `terms` spanwise functions at `points` Gauss points and `chord_terms` chordwise ones.
    pub fn with_chord_terms(terms: usize, chord_terms: usize, points: usize) -> Self {
        let (x, weights) = gauss_legendre(points);
        Self {
            basis: SpanwiseBasis::new(terms, &x),
            weights,
            chordwise: ChordwiseBasis::new(chord_terms),
        }
    }

    /// The quadrature of the settings `s` (M = `terms`, N = `chord_terms`, `gauss_points`).
    pub fn of(s: &Settings) -> Self {
        Self::with_chord_terms(s.terms, s.chord_terms, s.gauss_points)
    }

    /// Number of spanwise terms M.
    pub fn terms(&self) -> usize {
        self.basis.terms
    }

    /// Number of chordwise terms N.
    pub fn chord_terms(&self) -> usize {
        self.chordwise.terms
    }

    /// Degrees of freedom N M.
    pub fn dofs(&self) -> usize {
        self.terms() * self.chord_terms()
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

/// Mass matrix A_ij = int int rho0 h phi_i phi_j dx dy for surface density `rho_h` (kg/m^2),
/// N M x N M.
///
/// The chordwise functions are orthogonal, so A is block diagonal in the chordwise order n:
/// A_(kn,ln) = rho0 h c s / d_n int_0^1 f_k f_l dxi with int g_n^2 deta = 1 / d_n
/// (d = 1, 12, 5, 7, ...: [`ChordwiseBasis::mass_divisor`]).
pub fn mass_matrix(quad: &Quadrature, span: f64, chord: f64, rho_h: f64) -> Mat<f64> {
    let m = quad.terms();
    let g1 = quad.gram(&quad.basis.f, &quad.basis.f, |_, _| 1.0);
    let n = quad.dofs();
    let mut a = Mat::<f64>::zeros(n, n);
    for (order, &divisor) in quad.chordwise.mass_divisor.iter().enumerate() {
        let o = order * m;
        for k in 0..m {
            for l in 0..m {
                a[(o + k, o + l)] = rho_h * chord / divisor * span * g1[(k, l)];
            }
        }
    }
    a
}

/// Stiffness matrix E_ij = int int S_i^T D(x) S_j dx dy, S = [-w_xx, -w_yy, -2 w_xy], written
/// into `e` (N M x N M).
///
/// With ' = d/dxi on f and d/deta on g, the block of chordwise orders (m, n) is (docs/model.md
/// sections 4 and 15)
///
/// E_(km,ln) = c/s^3 int D11 f_k'' f_l'' int g_m g_n
///           + 1/(s c) [int D12 f_k'' f_l int g_m g_n'' + int D12 f_k f_l'' int g_m'' g_n]
///           + s/c^3 int D22 f_k f_l int g_m'' g_n''
///           + 2/s^2 [int D16 f_k'' f_l' int g_m g_n' + int D16 f_k' f_l'' int g_m' g_n]
///           + 2/c^2 [int D26 f_k f_l' int g_m'' g_n' + int D26 f_k' f_l int g_m' g_n'']
///           + 4/(s c) int D66 f_k' f_l' int g_m' g_n'.
///
/// With N = 2 (g = 1, eta) this is the chordwise-rigid E_(k0,l0) = c/s^3 int D11 f_k'' f_l'',
/// E_(k0,l1) = 2/s^2 int D16 f_k'' f_l', E_(k1,l1) = c/(12 s^3) int D11 f_k'' f_l'' +
/// 4/(c s) int D66 f_k' f_l'.
pub fn stiffness_matrix(
    quad: &Quadrature,
    laminate: &Laminate,
    span: f64,
    chord: f64,
    e: &mut Mat<f64>,
) {
    stiffness_matrix_with(quad, span, chord, |xi| laminate.bending_at(xi), e);
}

/// The spanwise integrals of the stiffness, with their factors, each M x M row-major: the terms
/// of [`stiffness_matrix`] before the chordwise integrals.
struct SpanwiseIntegrals {
    /// 1/s^3 int D11 f_k'' f_l'' (the chordwise integral c int g_m g_n multiplies it).
    bend: Vec<f64>,
    /// 2/s^2 int D16 f_k'' f_l'.
    couple: Vec<f64>,
    /// 4/(c s) int D66 f_k' f_l'.
    shear: Vec<f64>,
    /// 1/(s c) int D12 f_k'' f_l, s/c^3 int D22 f_k f_l and 2/c^2 int D26 f_k f_l' (chordwise
    /// bending: only with N > 2).
    flexible: Option<[Vec<f64>; 3]>,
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
/// let quad = Quadrature::of(&s);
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
    let ints = spanwise_integrals(quad, span, chord, bending);
    let m = quad.terms();
    let g = &quad.chordwise;
    let c = chord;
    // One chordwise term of the block (o, p): coefficient times the spanwise integral at (k, l)
    // or, for the transposed half of a symmetric pair, at (l, k). Zero coefficients are left
    // out, so that N = 2 adds exactly the terms of the chordwise-rigid model in its order.
    let add = |v: &mut f64, coefficient: f64, t: &[f64], kl: usize| {
        if coefficient != 0.0 {
            *v += coefficient * t[kl];
        }
    };
    for o in 0..g.terms {
        for p in 0..g.terms {
            let (d01, d10, d11) = (g.at(&g.d01, o, p), g.at(&g.d01, p, o), g.at(&g.d11, o, p));
            for k in 0..m {
                for l in 0..m {
                    let (kl, lk) = (k * m + l, l * m + k);
                    let mut v = if o == p {
                        c / g.mass_divisor[o] * ints.bend[kl]
                    } else {
                        0.0
                    };
                    add(&mut v, d01, &ints.couple, kl);
                    add(&mut v, d10, &ints.couple, lk);
                    add(&mut v, d11, &ints.shear, kl);
                    if let Some([b12, b22, b26]) = &ints.flexible {
                        add(&mut v, g.at(&g.d02, o, p), b12, kl);
                        add(&mut v, g.at(&g.d02, p, o), b12, lk);
                        add(&mut v, g.at(&g.d22, o, p), b22, kl);
                        add(&mut v, g.at(&g.d21, o, p), b26, kl);
                        add(&mut v, g.at(&g.d21, p, o), b26, lk);
                    }
                    e[(o * m + k, p * m + l)] = v;
                }
            }
        }
    }
}

/// The spanwise integrals of [`stiffness_matrix_with`], accumulated row-major so that the inner
/// loops run along contiguous rows.
fn spanwise_integrals(
    quad: &Quadrature,
    span: f64,
    chord: f64,
    bending: impl Fn(f64) -> Bending,
) -> SpanwiseIntegrals {
    let m = quad.terms();
    let b = &quad.basis;
    let (s, c) = (span, chord);
    let mut bend = vec![0.0; m * m];
    let mut couple = vec![0.0; m * m];
    let mut shear = vec![0.0; m * m];
    let flexible = quad.chord_terms() > 2;
    let mut b12 = vec![0.0; if flexible { m * m } else { 0 }];
    let mut b22 = b12.clone();
    let mut b26 = b12.clone();
    for (p, (&xi, &w)) in b.points.iter().zip(&quad.weights).enumerate() {
        let d = bending(xi);
        let (d11, d16, d66) = (d[0], d[3], d[5]);
        let f0 = &b.f[p * m..(p + 1) * m];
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
        if flexible {
            let (d12, d22, d26) = (d[1], d[2], d[4]);
            let w12 = w * d12 / (s * c);
            let w22 = w * d22 * s / (c * c * c);
            let w26 = w * 2.0 * d26 / (c * c);
            let rows = b12
                .chunks_exact_mut(m)
                .zip(b22.chunks_exact_mut(m))
                .zip(b26.chunks_exact_mut(m));
            for (((r12, r22), r26), (&f2k, &f0k)) in rows.zip(f2.iter().zip(f0)) {
                let (a12, a22, a26) = (w12 * f2k, w22 * f0k, w26 * f0k);
                for l in 0..m {
                    r12[l] += a12 * f0[l];
                    r22[l] += a22 * f0[l];
                    r26[l] += a26 * f1[l];
                }
            }
        }
    }
    SpanwiseIntegrals {
        bend,
        couple,
        shear,
        flexible: flexible.then_some([b12, b22, b26]),
    }
}
