//! An independent full-plate reference for the chordwise-bending Ritz model (docs/model.md
//! section 15): a second Rayleigh-Ritz code of the cantilevered classical-laminate plate, written
//! here without the core's basis, chordwise integrals, lamination parameters or assembly.
//!
//! - Functions: Bardell-type hierarchical polynomials on u in [-1, 1]: the cubic Hermite
//!   functions of the ends that are free (spanwise: the tip's value and slope; chordwise: both
//!   edges' values and slopes), and the integrated Legendre polynomials
//!   phi_j(u) = int_{-1}^u int_{-1}^t P_j, j >= 2, which vanish with their slope at both ends
//!   (phi_j' = (P_{j+1} - P_{j-1}) / (2j + 1), phi_j'' = P_j).
//! - Stiffness: the density kappa^T D(x) kappa, kappa = [w_xx, w_yy, 2 w_xy], on a
//!   two-dimensional Gauss rule, with D by the direct ply sum of rotated reduced stiffnesses.
//! - The natural frequencies from the Cholesky-whitened symmetric eigenproblem.
//!
//! With P spanwise and Q chordwise functions it spans exactly the core's space at M = P, N = Q
//! (polynomials of degree at most M + 1 along the span that vanish with their slope at the
//! root, times polynomials of degree below N along the chord), so the two agree to round-off
//! there; at 30 x 14 it is the converged plate.

use faer::{Mat, Side};
use towsteer_core::structure::quadrature::gauss_legendre;
use towsteer_core::{Design, Settings};

/// Values, first and second derivatives (in u) of a set of functions at one point.
struct Tabulated {
    v: Vec<f64>,
    d1: Vec<f64>,
    d2: Vec<f64>,
}

/// P_0..P_{n-1} at u.
fn legendre(n: usize, u: f64) -> Vec<f64> {
    let mut p = vec![0.0; n.max(2)];
    p[0] = 1.0;
    p[1] = u;
    for k in 2..n {
        let j = (k - 1) as f64;
        p[k] = ((2.0 * j + 1.0) * u * p[k - 1] - j * p[k - 2]) / (j + 1.0);
    }
    p
}

/// The hierarchical functions phi_j, j = 2..2+count, at u.
fn hierarchical(count: usize, u: f64, out: &mut Tabulated) {
    let p = legendre(count + 5, u);
    for j in 2..2 + count {
        let jf = j as f64;
        let first = (p[j + 1] - p[j - 1]) / (2.0 * jf + 1.0);
        let value = ((p[j + 2] - p[j]) / (2.0 * jf + 3.0) - (p[j] - p[j - 2]) / (2.0 * jf - 1.0))
            / (2.0 * jf + 1.0);
        out.v.push(value);
        out.d1.push(first);
        out.d2.push(p[j]);
    }
}

/// The `count` (>= 2) spanwise functions of a beam clamped at u = -1: the Hermite cubics of
/// the tip's value and slope, then phi_2, phi_3, ...
fn spanwise(count: usize, u: f64) -> Tabulated {
    let mut t = Tabulated {
        v: vec![
            (2.0 + 3.0 * u - u.powi(3)) / 4.0,
            (-1.0 - u + u * u + u.powi(3)) / 4.0,
        ],
        d1: vec![
            (3.0 - 3.0 * u * u) / 4.0,
            (-1.0 + 2.0 * u + 3.0 * u * u) / 4.0,
        ],
        d2: vec![-6.0 * u / 4.0, (2.0 + 6.0 * u) / 4.0],
    };
    hierarchical(count - 2, u, &mut t);
    t
}

/// The `count` (>= 4) chordwise functions of a free-free strip: the four Hermite cubics, then
/// phi_2, phi_3, ...
fn chordwise(count: usize, u: f64) -> Tabulated {
    let mut t = Tabulated {
        v: vec![
            (2.0 - 3.0 * u + u.powi(3)) / 4.0,
            (1.0 - u - u * u + u.powi(3)) / 4.0,
            (2.0 + 3.0 * u - u.powi(3)) / 4.0,
            (-1.0 - u + u * u + u.powi(3)) / 4.0,
        ],
        d1: vec![
            (-3.0 + 3.0 * u * u) / 4.0,
            (-1.0 - 2.0 * u + 3.0 * u * u) / 4.0,
            (3.0 - 3.0 * u * u) / 4.0,
            (-1.0 + 2.0 * u + 3.0 * u * u) / 4.0,
        ],
        d2: vec![
            6.0 * u / 4.0,
            (-2.0 + 6.0 * u) / 4.0,
            -6.0 * u / 4.0,
            (2.0 + 6.0 * u) / 4.0,
        ],
    };
    hierarchical(count - 4, u, &mut t);
    t
}

/// The bending stiffness [[D11, D12, D16], [D12, D22, D26], [D16, D26, D66]] of `design` at
/// xi = x / s, by the ply sum of the rotated reduced stiffnesses (classical laminate theory).
fn bending(settings: &Settings, design: &Design, xi: f64) -> [[f64; 3]; 3] {
    let (e1, e2, g12, nu12) = (settings.e1, settings.e2, settings.g12, settings.nu12);
    let nu21 = nu12 * e2 / e1;
    let den = 1.0 - nu12 * nu21;
    let (q11, q22, q12, q66) = (e1 / den, e2 / den, nu12 * e2 / den, g12);
    let t = settings.ply_thickness;
    let half = design.layup.len();
    let h = 2.0 * half as f64 * t;
    let mut d = [[0.0; 3]; 3];
    for (k, &angle) in design.layup.iter().enumerate() {
        let (t0, t1) = design.tow(k);
        let theta = (angle + t0 + (t1 - t0) * xi).to_radians();
        let (s, c) = theta.sin_cos();
        let (s2, c2) = (s * s, c * c);
        let qb11 = q11 * c2 * c2 + 2.0 * (q12 + 2.0 * q66) * s2 * c2 + q22 * s2 * s2;
        let qb22 = q11 * s2 * s2 + 2.0 * (q12 + 2.0 * q66) * s2 * c2 + q22 * c2 * c2;
        let qb12 = (q11 + q22 - 4.0 * q66) * s2 * c2 + q12 * (s2 * s2 + c2 * c2);
        let qb66 = (q11 + q22 - 2.0 * q12 - 2.0 * q66) * s2 * c2 + q66 * (s2 * s2 + c2 * c2);
        let qb16 = (q11 - q12 - 2.0 * q66) * s * c2 * c + (q12 - q22 + 2.0 * q66) * s2 * s * c;
        let qb26 = (q11 - q12 - 2.0 * q66) * s2 * s * c + (q12 - q22 + 2.0 * q66) * s * c2 * c;
        // Ply k of the half stack (outer first) and its mirror image: twice the upper half.
        let z_out = h / 2.0 - k as f64 * t;
        let z_in = z_out - t;
        let w = 2.0 * (z_out.powi(3) - z_in.powi(3)) / 3.0;
        let q = [[qb11, qb12, qb16], [qb12, qb22, qb26], [qb16, qb26, qb66]];
        for i in 0..3 {
            for j in 0..3 {
                d[i][j] += w * q[i][j];
            }
        }
    }
    d
}

/// The natural frequencies (Hz, ascending) of `design` under `settings` (span, chord, material,
/// ply thickness; not `terms` or `chord_terms`) with `p` spanwise and `q` chordwise functions.
pub fn frequencies(settings: &Settings, design: &Design, p: usize, q: usize) -> Vec<f64> {
    let (s, c) = (settings.span, settings.chord);
    let n = p * q;
    let (xg, wx) = gauss_legendre(64.max(p + 4));
    let (yg, wy) = gauss_legendre(q + 3);
    let span_tab: Vec<Tabulated> = xg.iter().map(|&x| spanwise(p, 2.0 * x - 1.0)).collect();
    let chord_tab: Vec<Tabulated> = yg.iter().map(|&y| chordwise(q, 2.0 * y - 1.0)).collect();
    let (dx, dy) = (2.0 / s, 2.0 / c); // d/dx = (2/s) d/du, d/dy = (2/c) d/dv
    let rho_h = settings.density * settings.ply_thickness * design.plies() as f64;
    let mut a = Mat::<f64>::zeros(n, n);
    let mut e = Mat::<f64>::zeros(n, n);
    let mut curv = Mat::<f64>::zeros(3, n);
    let mut values = vec![0.0; n];
    for (i, (&x, &wxi)) in xg.iter().zip(&wx).enumerate() {
        let d = bending(settings, design, x);
        let dmat = Mat::from_fn(3, 3, |r, k| d[r][k]);
        let f = &span_tab[i];
        for (j, &wyj) in wy.iter().enumerate() {
            let g = &chord_tab[j];
            // Gauss weights on [0, 1] in x / s and y / c: dx dy = s c dxi deta.
            let w = wxi * wyj * s * c;
            for a_ in 0..p {
                for b in 0..q {
                    let col = a_ * q + b;
                    values[col] = f.v[a_] * g.v[b];
                    curv[(0, col)] = dx * dx * f.d2[a_] * g.v[b];
                    curv[(1, col)] = dy * dy * f.v[a_] * g.d2[b];
                    curv[(2, col)] = 2.0 * dx * dy * f.d1[a_] * g.d1[b];
                }
            }
            let dk = &dmat * &curv;
            e += Mat::from_fn(n, n, |r, k| {
                w * (curv[(0, r)] * dk[(0, k)]
                    + curv[(1, r)] * dk[(1, k)]
                    + curv[(2, r)] * dk[(2, k)])
            });
            a += Mat::from_fn(n, n, |r, k| w * rho_h * values[r] * values[k]);
        }
    }
    let l = a
        .llt(Side::Lower)
        .expect("mass positive definite")
        .L()
        .to_owned();
    // K = L^-1 E L^-T, symmetric.
    let mut linv = Mat::<f64>::identity(n, n);
    l.solve_lower_triangular_in_place(&mut linv);
    let k = &linv * &e * linv.transpose();
    let k = Mat::from_fn(n, n, |r, j| 0.5 * (k[(r, j)] + k[(j, r)]));
    let mut w2 = k
        .self_adjoint_eigenvalues(Side::Lower)
        .expect("eigenvalues");
    w2.sort_by(f64::total_cmp);
    w2.iter()
        .map(|w| w.max(0.0).sqrt() / std::f64::consts::TAU)
        .collect()
}
