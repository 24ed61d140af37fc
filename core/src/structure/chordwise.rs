//! The chordwise Ritz functions g_n(eta), n = 0..N-1, eta = y/c - 1/2 in [-1/2, 1/2], and their
//! exact chordwise integrals (docs/model.md section 15).
//!
//! g_0 = 1, g_1 = eta (the paper's chordwise-rigid pair, with its normalisation) and
//! g_n = P_n(2 eta) for n >= 2, with P_n the Legendre polynomial. They span the polynomials of
//! degree below N in eta, are orthogonal over the chord (so the mass stays block diagonal in n
//! and well conditioned for any N), and every g_n with n >= 2 has zero chordwise mean and zero
//! first moment: the least-squares heave and pitch of a strip, on which strip theory acts, are
//! exactly the n = 0 and n = 1 coordinates.
//!
//! The integrals are computed from the Legendre expansions of the functions and their
//! derivatives (d/du P_i = sum over j < i, i - j odd, of (2j + 1) P_j, with u = 2 eta), in which
//! every coefficient is a whole number times a power of two: for n <= 1 they are exact, so that
//! N = 2 reproduces the chordwise-rigid matrices to the last digit.

/// The N chordwise functions and the integrals over eta in [-1/2, 1/2] that the mass and
/// stiffness matrices need, each an N x N table stored row-major (`[m * n_terms + n]`).
#[derive(Debug, Clone, PartialEq)]
pub struct ChordwiseBasis {
    /// Number of functions N.
    pub terms: usize,
    /// int g_n^2 deta = 1 / `mass_divisor[n]`: 1, 12, 5, 7, 9, ... (the functions are
    /// orthogonal, so this is the whole chordwise mass integral).
    pub mass_divisor: Vec<f64>,
    /// int g_m g_n' deta.
    pub d01: Vec<f64>,
    /// int g_m' g_n' deta.
    pub d11: Vec<f64>,
    /// int g_m g_n'' deta.
    pub d02: Vec<f64>,
    /// int g_m'' g_n' deta.
    pub d21: Vec<f64>,
    /// int g_m'' g_n'' deta.
    pub d22: Vec<f64>,
}

/// The factor s_n of g_n = s_n P_n(2 eta): 1/2 for n = 1 (g_1 = eta), 1 otherwise.
fn scale(n: usize) -> f64 {
    if n == 1 {
        0.5
    } else {
        1.0
    }
}

/// The Legendre coefficients (in u = 2 eta) of the eta-derivative of the series `a`:
/// d/deta = 2 d/du, and d/du P_i = sum over j < i with i - j odd of (2j + 1) P_j.
fn derivative(a: &[f64]) -> Vec<f64> {
    let n = a.len();
    (0..n)
        .map(|j| {
            let tail: f64 = (j + 1..n).step_by(2).map(|i| a[i]).sum();
            2.0 * (2 * j + 1) as f64 * tail
        })
        .collect()
}

/// int_{-1/2}^{1/2} A B deta of two Legendre series in u = 2 eta: (1/2) sum a_j b_j 2/(2j + 1).
fn inner(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(j, (x, y))| x * y / (2 * j + 1) as f64)
        .sum()
}

impl ChordwiseBasis {
    /// The `terms` chordwise functions (at least 1) and their integrals.
    ///
    /// ```
    /// use towsteer_core::structure::chordwise::ChordwiseBasis;
    /// let g = ChordwiseBasis::new(2); // the chordwise-rigid pair 1, eta
    /// assert_eq!(g.mass_divisor, vec![1.0, 12.0]); // int 1 = 1, int eta^2 = 1/12
    /// assert_eq!(g.d01, vec![0.0, 1.0, 0.0, 0.0]); // int 1 * (eta)' = 1
    /// assert_eq!(g.d11, vec![0.0, 0.0, 0.0, 1.0]);
    /// assert!(g.d22.iter().all(|&v| v == 0.0)); // w_yy = 0
    /// ```
    pub fn new(terms: usize) -> Self {
        let n = terms;
        let series: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let mut a = vec![0.0; n];
                a[i] = scale(i);
                a
            })
            .collect();
        let first: Vec<Vec<f64>> = series.iter().map(|a| derivative(a)).collect();
        let second: Vec<Vec<f64>> = first.iter().map(|a| derivative(a)).collect();
        let table = |p: &[Vec<f64>], q: &[Vec<f64>]| -> Vec<f64> {
            let mut t = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    t[i * n + j] = inner(&p[i], &q[j]);
                }
            }
            t
        };
        Self {
            terms: n,
            mass_divisor: (0..n)
                .map(|i| (2 * i + 1) as f64 / (scale(i) * scale(i)))
                .collect(),
            d01: table(&series, &first),
            d11: table(&first, &first),
            d02: table(&series, &second),
            d21: table(&second, &first),
            d22: table(&second, &second),
        }
    }

    /// g_n, g_n' and g_n'' (derivatives with respect to eta) of every n at `eta`.
    ///
    /// ```
    /// use towsteer_core::structure::chordwise::ChordwiseBasis;
    /// let (g, dg, d2g) = ChordwiseBasis::new(3).values(0.25);
    /// assert_eq!(g, vec![1.0, 0.25, -0.125]); // P_2(1/2) = -1/8
    /// assert_eq!(dg, vec![0.0, 1.0, 3.0]); // d/deta P_2(2 eta) = 12 eta
    /// assert_eq!(d2g, vec![0.0, 0.0, 12.0]);
    /// ```
    pub fn values(&self, eta: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.terms;
        let u = 2.0 * eta;
        // P_i(u), P_i'(u), P_i''(u) by the three-term recurrence.
        let (mut p, mut dp, mut d2p) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            match i {
                0 => p[0] = 1.0,
                1 => {
                    p[1] = u;
                    dp[1] = 1.0;
                }
                _ => {
                    let j = (i - 1) as f64;
                    p[i] = ((2.0 * j + 1.0) * u * p[i - 1] - j * p[i - 2]) / (j + 1.0);
                    dp[i] = dp[i - 2] + (2.0 * j + 1.0) * p[i - 1];
                    d2p[i] = d2p[i - 2] + (2.0 * j + 1.0) * dp[i - 1];
                }
            }
        }
        let g = (0..n).map(|i| scale(i) * p[i]).collect();
        let dg = (0..n).map(|i| 2.0 * scale(i) * dp[i]).collect();
        let d2g = (0..n).map(|i| 4.0 * scale(i) * d2p[i]).collect();
        (g, dg, d2g)
    }

    /// Entry (m, n) of a row-major table.
    pub fn at(&self, table: &[f64], m: usize, n: usize) -> f64 {
        table[m * self.terms + n]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::quadrature::gauss_legendre;

    /// g, g' and g'' of every function at one point.
    type Tabulated = (Vec<f64>, Vec<f64>, Vec<f64>);

    /// The analytic integrals against a Gauss-Legendre rule over the chord (exact for these
    /// polynomials) of the values of [`ChordwiseBasis::values`], for N = 12: to 1e-12 of the
    /// largest entry of each table. And the functions are orthogonal, g_n (n >= 2) with zero
    /// mean and first moment.
    #[test]
    fn integrals_match_quadrature_of_the_functions() {
        let n = 12;
        let basis = ChordwiseBasis::new(n);
        let (x, w) = gauss_legendre(n + 2);
        let tabulated: Vec<_> = x.iter().map(|&xi| basis.values(xi - 0.5)).collect();
        let quad = |f: &dyn Fn(&Tabulated, usize, usize) -> f64| {
            let mut t = vec![0.0; n * n];
            for (v, wg) in tabulated.iter().zip(&w) {
                for i in 0..n {
                    for j in 0..n {
                        t[i * n + j] += wg * f(v, i, j);
                    }
                }
            }
            t
        };
        let checks: [(&[f64], Vec<f64>); 6] = [
            (&basis.d01, quad(&|v, i, j| v.0[i] * v.1[j])),
            (&basis.d11, quad(&|v, i, j| v.1[i] * v.1[j])),
            (&basis.d02, quad(&|v, i, j| v.0[i] * v.2[j])),
            (&basis.d21, quad(&|v, i, j| v.2[i] * v.1[j])),
            (&basis.d22, quad(&|v, i, j| v.2[i] * v.2[j])),
            (
                &(0..n * n)
                    .map(|ij| {
                        if ij / n == ij % n {
                            1.0 / basis.mass_divisor[ij / n]
                        } else {
                            0.0
                        }
                    })
                    .collect::<Vec<_>>(),
                quad(&|v, i, j| v.0[i] * v.0[j]),
            ),
        ];
        for (k, (analytic, numeric)) in checks.iter().enumerate() {
            let top = numeric.iter().map(|v| v.abs()).fold(0.0, f64::max);
            for (a, b) in analytic.iter().zip(numeric) {
                assert!((a - b).abs() <= 1e-12 * top, "table {k}: {a} vs {b}");
            }
        }
        let moments = quad(&|v, i, j| v.0[i] * if j == 0 { 1.0 } else { v.0[1] });
        for i in 2..n {
            assert!(moments[i * n].abs() < 1e-15 && moments[i * n + 1].abs() < 1e-15);
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let basis = ChordwiseBasis::new(9);
        let h = 1e-5;
        for eta in [-0.5, -0.31, 0.0, 0.2, 0.5] {
            let (g, dg, d2g) = basis.values(eta);
            let (gp, _, _) = basis.values(eta + h);
            let (gm, _, _) = basis.values(eta - h);
            for i in 0..9 {
                let fd1 = (gp[i] - gm[i]) / (2.0 * h);
                let fd2 = (gp[i] - 2.0 * g[i] + gm[i]) / (h * h);
                assert!((fd1 - dg[i]).abs() < 1e-6 * (1.0 + dg[i].abs()), "g' {i}");
                assert!(
                    (fd2 - d2g[i]).abs() < 1e-3 * (1.0 + d2g[i].abs()),
                    "g'' {i}"
                );
            }
        }
    }
}
