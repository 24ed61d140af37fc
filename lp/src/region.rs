//! The feasible region of the bending lamination parameters and the projection onto it.
//!
//! # The region
//!
//! With the core's convention (`towsteer_core::laminate`) the bending lamination parameters are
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
//! if the real symmetric R = [[X, -Y], [Y, X]] is: for a complex vector u + iv,
//! (u + iv)^H H (u + iv) = [u; v]^T R [u; v], and R's eigenvalues are H's, each twice. R is
//! affine in (zeta9..zeta12), so the region is the 6 x 6 PSD cone (`PSDTriangleConeT(6)`)
//! of an affine image: no approximation.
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
use towsteer_core::laminate::LaminationParameters;

use crate::conic::{ConicProblem, ConicSolution};
use crate::error::LpError;
use clarabel::solver::SupportedConeT;

/// Order of the real embedding of the 3 x 3 Hermitian Toeplitz matrix.
pub const EMBEDDING: usize = 6;
/// Length of Clarabel's vectorised upper triangle of a 6 x 6 symmetric matrix.
pub const SVEC: usize = EMBEDDING * (EMBEDDING + 1) / 2;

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
/// The region is R >= 0.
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

/// Clarabel's vectorisation of a symmetric matrix: the upper triangle by columns, off-diagonal
/// entries scaled by sqrt 2 (so that svec(A) . svec(B) = trace(A B)).
pub fn svec(m: &[[f64; EMBEDDING]; EMBEDDING]) -> [f64; SVEC] {
    let mut out = [0.0; SVEC];
    let mut k = 0;
    for j in 0..EMBEDDING {
        for i in 0..=j {
            out[k] = if i == j {
                m[i][j]
            } else {
                std::f64::consts::SQRT_2 * m[i][j]
            };
            k += 1;
        }
    }
    out
}

/// The symmetric matrix of a Clarabel vectorisation (the inverse of [`svec`]).
pub fn unsvec(v: &[f64]) -> [[f64; EMBEDDING]; EMBEDDING] {
    let mut m = [[0.0; EMBEDDING]; EMBEDDING];
    let mut k = 0;
    for j in 0..EMBEDDING {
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

/// The smallest eigenvalue of a symmetric 6 x 6 matrix.
pub fn min_eigenvalue(m: &[[f64; EMBEDDING]; EMBEDDING]) -> f64 {
    let a = Mat::from_fn(EMBEDDING, EMBEDDING, |i, j| m[i][j]);
    match a.self_adjoint_eigenvalues(Side::Lower) {
        Ok(ev) => ev.into_iter().fold(f64::INFINITY, f64::min),
        Err(_) => f64::NAN,
    }
}

/// The smallest eigenvalue of T(lp): nonnegative inside the region, negative outside, and its
/// magnitude is the distance (in the spectral norm of T) to the boundary.
pub fn margin(lp: &LaminationParameters) -> f64 {
    min_eigenvalue(&embedding(lp))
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

/// The constant part R0 and the four coefficient matrices R_j of R(zeta) = R0 + sum_j zeta_j R_j,
/// each vectorised by [`svec`].
pub(crate) fn affine_svec() -> ([f64; SVEC], [[f64; SVEC]; 4]) {
    let r0 = svec(&embedding(&LaminationParameters::default()));
    let mut rj = [[0.0; SVEC]; 4];
    for (j, out) in rj.iter_mut().enumerate() {
        let mut z = [0.0; 4];
        z[j] = 1.0;
        let r = svec(&embedding(&from_array(z)));
        for k in 0..SVEC {
            out[k] = r[k] - r0[k];
        }
    }
    (r0, rj)
}

/// Appends to `prob` the rows "R(base + x[col..col + 4]) in the PSD cone": s = svec(R(base))
/// + sum_j x_(col+j) svec(R_j), i.e. b = svec(R(base)), A column col + j = -svec(R_j).
pub(crate) fn push_region_cone(prob: &mut ConicProblem, col: usize, base: &LaminationParameters) {
    let (_, rj) = affine_svec();
    let row0 = prob.b.len();
    prob.b.extend_from_slice(&svec(&embedding(base)));
    for (j, r) in rj.iter().enumerate() {
        for (k, &v) in r.iter().enumerate() {
            if v != 0.0 {
                prob.a.push((row0 + k, col + j, -v));
            }
        }
    }
    prob.cones.push(SupportedConeT::PSDTriangleConeT(EMBEDDING));
}

/// The Euclidean projection of a point onto the region, with Clarabel's certificate.
#[derive(Debug, Clone, PartialEq)]
pub struct Projection {
    /// The nearest feasible lamination parameters.
    pub point: LaminationParameters,
    /// The dual matrix Z >= 0 of the constraint R(zeta) >= 0 (6 x 6). Optimality:
    /// zeta* - p = sum_j trace(R_j Z) e_j (stationarity), Z >= 0, trace(R(zeta*) Z) = 0.
    pub dual: [[f64; EMBEDDING]; EMBEDDING],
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
/// (zeta9, zeta10, zeta11, zeta12)): minimise 1/2 |zeta - p|^2 subject to R(zeta) >= 0, by
/// Clarabel.
///
/// ```
/// use towsteer_core::laminate::LaminationParameters;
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
