//! The spanwise Ritz functions f_k(xi) = xi^2 P_k(2 xi - 1), k = 0..M-1.
//!
//! They span the same space as the paper's monomials xi^2 .. xi^{M+1} (Eq. 1) and satisfy the
//! clamped conditions w = w_x = 0 at the root, but stay well conditioned for large M
//! (docs/model.md section 4): the monomial mass matrix has cond ~ 1e13 at M = 8.

/// Values and first two derivatives (with respect to xi) of the M spanwise functions at a set
/// of points, stored point-major: `f[g * m + k]` is f_k at point g.
#[derive(Debug, Clone, PartialEq)]
pub struct SpanwiseBasis {
    /// Number of functions M.
    pub terms: usize,
    /// Points xi.
    pub points: Vec<f64>,
    /// f_k(xi_g).
    pub f: Vec<f64>,
    /// f_k'(xi_g).
    pub df: Vec<f64>,
    /// f_k''(xi_g).
    pub d2f: Vec<f64>,
}

impl SpanwiseBasis {
    /// Tabulates the `terms` functions at `points`.
    pub fn new(terms: usize, points: &[f64]) -> Self {
        // f = xi^2 P(u), u = 2 xi - 1, dP/dxi = 2 P'(u).
        Self::tabulate(terms, points, |xi, p, dp, d2p| {
            (
                xi * xi * p,
                2.0 * xi * p + 2.0 * xi * xi * dp,
                2.0 * p + 8.0 * xi * dp + 4.0 * xi * xi * d2p,
            )
        })
    }

    /// The torsion functions g_k(xi) = xi P_k(2 xi - 1), k = 0..terms-1, of a cantilevered rod
    /// (g = 0 at the root, the slope free), tabulated like [`SpanwiseBasis::new`] (`d2f` holds
    /// g''). They span the polynomials of degree 1..=terms that vanish at xi = 0.
    pub fn torsion(terms: usize, points: &[f64]) -> Self {
        // g = xi P(u), u = 2 xi - 1, dP/dxi = 2 P'(u).
        Self::tabulate(terms, points, |xi, p, dp, d2p| {
            (xi * p, p + 2.0 * xi * dp, 4.0 * dp + 4.0 * xi * d2p)
        })
    }

    /// The functions `shape(xi, P_k, P_k', P_k'')` = (f, f', f'') of the shifted Legendre
    /// polynomials (derivatives in u = 2 xi - 1), k = 0..terms-1, at `points`.
    fn tabulate(
        terms: usize,
        points: &[f64],
        shape: impl Fn(f64, f64, f64, f64) -> (f64, f64, f64),
    ) -> Self {
        let n = points.len();
        let mut f = vec![0.0; n * terms];
        let mut df = vec![0.0; n * terms];
        let mut d2f = vec![0.0; n * terms];
        let mut p = vec![0.0; terms];
        let mut dp = vec![0.0; terms];
        let mut d2p = vec![0.0; terms];
        for (g, &xi) in points.iter().enumerate() {
            shifted_legendre(xi, &mut p, &mut dp, &mut d2p);
            for k in 0..terms {
                let (v, d, d2) = shape(xi, p[k], dp[k], d2p[k]);
                f[g * terms + k] = v;
                df[g * terms + k] = d;
                d2f[g * terms + k] = d2;
            }
        }
        Self {
            terms,
            points: points.to_vec(),
            f,
            df,
            d2f,
        }
    }

    /// f_k at point index g.
    pub fn value(&self, g: usize, k: usize) -> f64 {
        self.f[g * self.terms + k]
    }
}

/// P_k(u), P_k'(u), P_k''(u) at u = 2 xi - 1 for k = 0..p.len(), derivatives with respect to u.
fn shifted_legendre(xi: f64, p: &mut [f64], dp: &mut [f64], d2p: &mut [f64]) {
    let u = 2.0 * xi - 1.0;
    let m = p.len();
    for k in 0..m {
        match k {
            0 => {
                p[0] = 1.0;
                dp[0] = 0.0;
                d2p[0] = 0.0;
            }
            1 => {
                p[1] = u;
                dp[1] = 1.0;
                d2p[1] = 0.0;
            }
            _ => {
                let j = (k - 1) as f64;
                // (j+1) P_{j+1} = (2j+1) u P_j - j P_{j-1};
                // P'_{j+1} = P'_{j-1} + (2j+1) P_j; P''_{j+1} = P''_{j-1} + (2j+1) P'_j.
                p[k] = ((2.0 * j + 1.0) * u * p[k - 1] - j * p[k - 2]) / (j + 1.0);
                dp[k] = dp[k - 2] + (2.0 * j + 1.0) * p[k - 1];
                d2p[k] = d2p[k - 2] + (2.0 * j + 1.0) * dp[k - 1];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        let pts = [0.1, 0.37, 0.8, 1.0];
        let h = 1e-5;
        let b = SpanwiseBasis::new(10, &pts);
        let bp = SpanwiseBasis::new(10, &pts.map(|x| x + h));
        let bm = SpanwiseBasis::new(10, &pts.map(|x| x - h));
        for g in 0..pts.len() {
            for k in 0..10 {
                let i = g * 10 + k;
                let fd1 = (bp.f[i] - bm.f[i]) / (2.0 * h);
                let fd2 = (bp.f[i] - 2.0 * b.f[i] + bm.f[i]) / (h * h);
                assert!(
                    (fd1 - b.df[i]).abs() < 1e-6 * (1.0 + b.df[i].abs()),
                    "f' k={k}"
                );
                assert!(
                    (fd2 - b.d2f[i]).abs() < 1e-3 * (1.0 + b.d2f[i].abs()),
                    "f'' k={k}"
                );
            }
        }
    }

    #[test]
    fn torsion_derivatives_match_finite_differences() {
        let pts = [0.1, 0.37, 0.8, 1.0];
        let h = 1e-5;
        let b = SpanwiseBasis::torsion(8, &pts);
        let bp = SpanwiseBasis::torsion(8, &pts.map(|x| x + h));
        let bm = SpanwiseBasis::torsion(8, &pts.map(|x| x - h));
        for i in 0..pts.len() * 8 {
            let fd1 = (bp.f[i] - bm.f[i]) / (2.0 * h);
            let fd2 = (bp.f[i] - 2.0 * b.f[i] + bm.f[i]) / (h * h);
            assert!((fd1 - b.df[i]).abs() < 1e-6 * (1.0 + b.df[i].abs()));
            assert!((fd2 - b.d2f[i]).abs() < 1e-3 * (1.0 + b.d2f[i].abs()));
        }
        assert!(SpanwiseBasis::torsion(6, &[0.0])
            .f
            .iter()
            .all(|&v| v == 0.0));
    }

    #[test]
    fn clamped_at_the_root() {
        let b = SpanwiseBasis::new(12, &[0.0]);
        assert!(b.f.iter().chain(&b.df).all(|&v| v == 0.0));
    }
}
