//! The feasible region of the bending lamination parameters and the projection onto it.
//!
//! # The region
//!
//! With the core's convention (`towsteer_core::structure::laminate`) the bending lamination parameters are
//! through-thickness weighted means over the plies,
//! zeta9 = <cos 2theta>, zeta10 = <cos 4theta>, zeta11 = <sin 2theta>, zeta12 = <sin 4theta>,
//! with weights w_k = (u_k^3 - u_(k-1)^3) / 2 >= 0 that sum to 1. With phi = 2 theta they are the
//! first two trigonometric moments of a probability distribution of phi on the circle:
//! z1 = zeta9 + i zeta11 = <e^(i phi)>, z2 = zeta10 + i zeta12 = <e^(2 i phi)>.
//!
//! *Necessity.* For v(phi) = (1, e^(-i phi), e^(-2 i phi)) the Hermitian Toeplitz matrix
//! T = [[1, z1, z2], [conj z1, 1, z1], [conj z2, conj z1, 1]] equals <v v^H>, since
//! (v v^H)_jk = e^(i (k - j) phi). A mean of positive semidefinite matrices is positive
//! semidefinite, so every laminate (any number of plies, any angles, and any continuous
//! distribution of angles through the thickness) has T >= 0.
//!
//! *Sufficiency.* By the Caratheodory-Toeplitz theorem every positive semidefinite Toeplitz
//! matrix with unit diagonal is the moment matrix of a probability measure on the circle with
//! at most three atoms. Since phi = 2 theta covers the whole circle as theta runs over
//! [-90, 90) degrees, every point with T >= 0 is reached by some distribution of angles. The
//! region {T >= 0} is therefore exactly the closed convex hull of what laminates reach.
//!
//! *As a cone Clarabel accepts.* A Hermitian H = X + iY is positive semidefinite if and only
//! if the real symmetric [[X, -Y], [Y, X]] is ([`embedding`]), but that 6 x 6 matrix has each
//! eigenvalue of H twice: on the boundary of the region two eigenvalues reach zero at once, a
//! degenerate cone on which Clarabel's interior-point iteration loses progress (it stopped at
//! `AlmostSolved` or `InsufficientProgress` on some points, depending on the BLAS kernels of
//! the CPU). T is also centro-Hermitian (J T J = conj T, J the exchange matrix), so it is
//! unitarily similar to a real symmetric 3 x 3 matrix: with the unitary
//! Q = [(e1 + e3)/sqrt 2, e2, i (e1 - e3)/sqrt 2],
//! M = Q^H T Q = [[1 + zeta10, sqrt2 zeta9, zeta12], [sqrt2 zeta9, 1, sqrt2 zeta11],
//!                [zeta12, sqrt2 zeta11, 1 - zeta10]]
//! ([`real_form`]). M has exactly T's eigenvalues, is affine in (zeta9..zeta12) and
//! det M = det T (the tests check both), so the region is the 3 x 3 PSD cone
//! (`PSDTriangleConeT(3)`) of an affine image: no approximation, no repeated eigenvalues.
//!
//! *Scalar form (the check of the issue's paragraph).* All principal minors of T are
//! nonnegative exactly when T >= 0: 1 - |z1|^2 >= 0, 1 - |z2|^2 >= 0 and
//! det T = 1 - 2|z1|^2 - |z2|^2 + 2 Re(z1^2 conj z2)
//!       = 1 - 2 zeta9^2 (1 - zeta10) - 2 zeta11^2 (1 + zeta10) - zeta10^2 - zeta12^2
//!         + 4 zeta9 zeta11 zeta12 >= 0.
//! The issue lists det T >= 0, |z1| <= 1 and -1 <= zeta10 <= 1. That set is the same region:
//! for |z1| < 1 the leading block [[1, z1], [conj z1, 1]] is positive definite and det T >= 0
//! makes its Schur complement nonnegative; for |z1| = 1, det T = -|z1^2 - z2|^2 forces
//! z2 = z1^2. The tests check this equivalence on random points; the PSD cone is what the
//! solver uses.

use faer::{Mat, Side};
use towsteer_core::structure::laminate::LaminationParameters;

use crate::conic::{ConicProblem, ConicSolution};
use crate::error::LpError;
use clarabel::solver::SupportedConeT;

/// Order of the real form M of the Toeplitz matrix T: the matrix of the region's cone.
pub const ORDER: usize = 3;
/// Length of Clarabel's vectorised upper triangle of the ORDER x ORDER symmetric matrix M.
pub const SVEC: usize = ORDER * (ORDER + 1) / 2;
/// Order of the real embedding [[X, -Y], [Y, X]] of T = X + iY.
pub const EMBEDDING: usize = 6;

/// The lamination parameters as an array `[zeta9, zeta10, zeta11, zeta12]`.
pub fn to_array(lp: &LaminationParameters) -> [f64; 4] {
    [lp.z9, lp.z10, lp.z11, lp.z12]
}

/// The lamination parameters of an array `[zeta9, zeta10, zeta11, zeta12]`.
pub fn from_array(z: [f64; 4]) -> LaminationParameters {
    LaminationParameters {
        z9: z[0],
        z10: z[1],
        z11: z[2],
        z12: z[3],
    }
}

/// The real 6 x 6 embedding R = [[X, -Y], [Y, X]] of the Toeplitz matrix T = X + iY of `lp`.
/// Equivalent to [`real_form`] (each eigenvalue twice).
pub fn embedding(lp: &LaminationParameters) -> [[f64; EMBEDDING]; EMBEDDING] {
    let x = [
        [1.0, lp.z9, lp.z10],
        [lp.z9, 1.0, lp.z9],
        [lp.z10, lp.z9, 1.0],
    ];
    let y = [
        [0.0, lp.z11, lp.z12],
        [-lp.z11, 0.0, lp.z11],
        [-lp.z12, -lp.z11, 0.0],
    ];
    let mut r = [[0.0; EMBEDDING]; EMBEDDING];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = x[i][j];
            r[i + 3][j + 3] = x[i][j];
            r[i][j + 3] = -y[i][j];
            r[i + 3][j] = y[i][j];
        }
    }
    r
}

/// The real symmetric 3 x 3 form M = Q^H T Q of the Toeplitz matrix of `lp` (see the module
/// documentation): the same eigenvalues as T, affine in the lamination parameters. The region
/// is M >= 0.
pub fn real_form(lp: &LaminationParameters) -> [[f64; ORDER]; ORDER] {
    let r2 = std::f64::consts::SQRT_2;
    [
        [1.0 + lp.z10, r2 * lp.z9, lp.z12],
        [r2 * lp.z9, 1.0, r2 * lp.z11],
        [lp.z12, r2 * lp.z11, 1.0 - lp.z10],
    ]
}

/// Clarabel's vectorisation of a symmetric matrix: the upper triangle by columns, off-diagonal
/// entries scaled by sqrt 2 (so that svec(A) . svec(B) = trace(A B)).
pub fn svec<const N: usize>(m: &[[f64; N]; N]) -> Vec<f64> {
    let mut out = Vec::with_capacity(N * (N + 1) / 2);
    for j in 0..N {
        for i in 0..=j {
            out.push(if i == j {
                m[i][j]
            } else {
                std::f64::consts::SQRT_2 * m[i][j]
            });
        }
    }
    out
}

/// The symmetric N x N matrix of a Clarabel vectorisation (the inverse of [`svec`]).
pub fn unsvec<const N: usize>(v: &[f64]) -> [[f64; N]; N] {
    let mut m = [[0.0; N]; N];
    let mut k = 0;
    for j in 0..N {
        for i in 0..=j {
            let x = if i == j {
                v[k]
            } else {
                v[k] / std::f64::consts::SQRT_2
            };
            m[i][j] = x;
            m[j][i] = x;
            k += 1;
        }
    }
    m
}

/// The smallest eigenvalue of a symmetric N x N matrix.
pub fn min_eigenvalue<const N: usize>(m: &[[f64; N]; N]) -> f64 {
    let a = Mat::from_fn(N, N, |i, j| m[i][j]);
    match a.self_adjoint_eigenvalues(Side::Lower) {
        Ok(ev) => ev.into_iter().fold(f64::INFINITY, f64::min),
        Err(_) => f64::NAN,
    }
}

/// The smallest eigenvalue of T(lp): nonnegative inside the region, negative outside, and its
/// magnitude is the distance (in the spectral norm of T) to the boundary.
pub fn margin(lp: &LaminationParameters) -> f64 {
    min_eigenvalue(&real_form(lp))
}

/// Whether `lp` lies in the region, up to `tol` on the smallest eigenvalue of T.
pub fn contains(lp: &LaminationParameters, tol: f64) -> bool {
    margin(lp) >= -tol
}

/// det T = 1 - 2 zeta9^2 (1 - zeta10) - 2 zeta11^2 (1 + zeta10) - zeta10^2 - zeta12^2
/// + 4 zeta9 zeta11 zeta12 (see the module documentation).
pub fn toeplitz_determinant(lp: &LaminationParameters) -> f64 {
    let LaminationParameters { z9, z10, z11, z12 } = *lp;
    1.0 - 2.0 * z9 * z9 * (1.0 - z10) - 2.0 * z11 * z11 * (1.0 + z10) - z10 * z10 - z12 * z12
        + 4.0 * z9 * z11 * z12
}

/// The constant part M0 and the four coefficient matrices M_j of M(zeta) = M0 + sum_j zeta_j M_j,
/// each vectorised by [`svec`].
pub(crate) fn affine_svec() -> ([f64; SVEC], [[f64; SVEC]; 4]) {
    let r0: [f64; SVEC] =
        std::array::from_fn(|k| svec(&real_form(&LaminationParameters::default()))[k]);
    let mut rj = [[0.0; SVEC]; 4];
    for (j, out) in rj.iter_mut().enumerate() {
        let mut z = [0.0; 4];
        z[j] = 1.0;
        let r = svec(&real_form(&from_array(z)));
        for k in 0..SVEC {
            out[k] = r[k] - r0[k];
        }
    }
    (r0, rj)
}

/// Appends to `prob` the rows "M(base + x[col..col + 4]) in the PSD cone": s = svec(M(base))
/// + sum_j x_(col+j) svec(M_j), i.e. b = svec(M(base)), A column col + j = -svec(M_j).
pub(crate) fn push_region_cone(prob: &mut ConicProblem, col: usize, base: &LaminationParameters) {
    let (_, rj) = affine_svec();
    let row0 = prob.b.len();
    prob.b.extend_from_slice(&svec(&real_form(base)));
    for (j, r) in rj.iter().enumerate() {
        for (k, &v) in r.iter().enumerate() {
            if v != 0.0 {
                prob.a.push((row0 + k, col + j, -v));
            }
        }
    }
    prob.cones.push(SupportedConeT::PSDTriangleConeT(ORDER));
}

/// The Euclidean projection of a point onto the region, with Clarabel's certificate.
#[derive(Debug, Clone, PartialEq)]
pub struct Projection {
    /// The nearest feasible lamination parameters.
    pub point: LaminationParameters,
    /// The dual matrix Z >= 0 of the constraint M(zeta) >= 0 (3 x 3, [`real_form`]).
    /// Optimality: zeta* - p = sum_j trace(M_j Z) e_j (stationarity, M_j = M(e_j) - M(0)),
    /// Z >= 0, trace(M(zeta*) Z) = 0.
    pub dual: [[f64; ORDER]; ORDER],
    /// Set when Clarabel solved only to reduced accuracy.
    pub warning: Option<String>,
}

fn check_finite(lp: &LaminationParameters, what: &str) -> Result<(), LpError> {
    for (name, v) in ["zeta9", "zeta10", "zeta11", "zeta12"]
        .iter()
        .zip(to_array(lp))
    {
        if !v.is_finite() {
            return Err(LpError::NotFinite {
                name: format!("{name} of {what}"),
                value: v,
            });
        }
    }
    Ok(())
}

/// The nearest feasible lamination parameters to `p` (Euclidean distance in
/// (zeta9, zeta10, zeta11, zeta12)): minimise 1/2 |zeta - p|^2 subject to M(zeta) >= 0, by
/// Clarabel.
///
/// ```
/// use towsteer_core::structure::laminate::LaminationParameters;
/// use towsteer_lp::region::{contains, project};
/// let outside = LaminationParameters { z9: 1.2, z10: 0.3, z11: 0.4, z12: -0.9 };
/// assert!(!contains(&outside, 1e-9));
/// let p = project(&outside).unwrap();
/// assert!(contains(&p.point, 1e-7));
/// ```
pub fn project(p: &LaminationParameters) -> Result<Projection, LpError> {
    check_finite(p, "the point to project")?;
    let z = to_array(p);
    let mut prob = ConicProblem {
        n: 4,
        p: (0..4).map(|i| (i, i, 1.0)).collect(),
        q: z.iter().map(|v| -v).collect(),
        a: Vec::new(),
        b: Vec::new(),
        cones: Vec::new(),
    };
    push_region_cone(&mut prob, 0, &LaminationParameters::default());
    let ConicSolution { x, z, warning, .. } = prob.solve("projection")?;
    Ok(Projection {
        point: from_array([x[0], x[1], x[2], x[3]]),
        dual: unsvec(&z),
        warning,
    })
}
