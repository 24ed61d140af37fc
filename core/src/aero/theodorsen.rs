//! Theodorsen's function C(k) = F + iG and R. T. Jones' two-lag approximation of it
//! (docs/model.md section 12).
//!
//! C(k) = H1(k) / (H1(k) + i H0(k)) with the Hankel functions of the second kind
//! H_n = J_n - i Y_n, k = omega b / V the reduced frequency on the semichord b. The Bessel
//! functions are evaluated by their power series for k <= 12 and by the Hankel asymptotic
//! expansion above (both to about 1e-12 absolute, checked against tabulated values in the tests).
//!
//! Jones' approximation of the Wagner function, phi(s) = 1 - A1 e^(-b1 s) - A2 e^(-b2 s) with
//! s = V t / b, has the transfer function C_J(k) = 1 - A1 ik / (ik + b1) - A2 ik / (ik + b2).

use num_complex::Complex64;

/// Jones' coefficients (A1, b1), (A2, b2) of phi(s) = 1 - A1 e^(-b1 s) - A2 e^(-b2 s).
pub const JONES: [(f64, f64); 2] = [(0.165, 0.0455), (0.335, 0.3)];

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;
const SERIES_LIMIT: f64 = 12.0;

/// J0, J1, Y0, Y1 at x > 0.
pub fn bessel_j0_j1_y0_y1(x: f64) -> [f64; 4] {
    if x <= SERIES_LIMIT {
        series(x)
    } else {
        let (j0, y0) = asymptotic_pair(0.0, x);
        let (j1, y1) = asymptotic_pair(1.0, x);
        [j0, j1, y0, y1]
    }
}

/// Power series of J0, J1, Y0, Y1 (Abramowitz & Stegun 9.1.10, 9.1.11, 9.1.13).
fn series(x: f64) -> [f64; 4] {
    use std::f64::consts::PI;
    let h = x / 2.0;
    let t = h * h;
    let (mut j0, mut j1, mut s0, mut s1) = (0.0, 0.0, 0.0, 0.0);
    // term0 = (-t)^m / (m!)^2, term1 = (-t)^m / (m! (m+1)!), harmonic H_m.
    let (mut term0, mut term1, mut harm) = (1.0_f64, 1.0_f64, 0.0_f64);
    for m in 0..200 {
        let mf = m as f64;
        if m > 0 {
            term0 *= -t / (mf * mf);
            term1 *= -t / (mf * (mf + 1.0));
            harm += 1.0 / mf;
        }
        j0 += term0;
        j1 += term1;
        // Y0: sum_{m>=1} (-1)^(m+1) H_m t^m / (m!)^2 = -sum H_m term0.
        s0 -= harm * term0;
        // Y1: psi(m+1) + psi(m+2) = -2 gamma + 2 H_m + 1/(m+1).
        s1 += (-2.0 * EULER_GAMMA + 2.0 * harm + 1.0 / (mf + 1.0)) * term1;
        if m > 2 && term0.abs() < 1e-18 * j0.abs().max(1e-300) && term0.abs() < 1e-18 {
            break;
        }
    }
    j1 *= h;
    let log = (h).ln();
    let y0 = 2.0 / PI * (log + EULER_GAMMA) * j0 + 2.0 / PI * s0;
    let y1 = 2.0 / PI * log * j1 - 2.0 / (PI * x) - h / PI * s1;
    [j0, j1, y0, y1]
}

/// Hankel's asymptotic expansion of (J_nu, Y_nu) for large x (A & S 9.2.5, 9.2.9, 9.2.10).
fn asymptotic_pair(nu: f64, x: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    let mu = 4.0 * nu * nu;
    let (mut p, mut q) = (1.0, 0.0);
    let mut a = 1.0_f64;
    let mut last = f64::INFINITY;
    for k in 1..40 {
        let kf = k as f64;
        let odd = 2.0 * kf - 1.0;
        a *= (mu - odd * odd) / (kf * 8.0 * x);
        if a.abs() >= last || a == 0.0 {
            break;
        }
        last = a.abs();
        match k % 4 {
            1 => q += a,
            2 => p -= a,
            3 => q -= a,
            _ => p += a,
        }
        if a.abs() < 1e-17 {
            break;
        }
    }
    let chi = x - (nu / 2.0 + 0.25) * PI;
    let amp = (2.0 / (PI * x)).sqrt();
    (
        amp * (p * chi.cos() - q * chi.sin()),
        amp * (p * chi.sin() + q * chi.cos()),
    )
}

/// Theodorsen's function C(k) = F(k) + i G(k) for a reduced frequency k >= 0 (C(0) = 1).
///
/// ```
/// let c = towsteer_core::aero::theodorsen::theodorsen(0.5);
/// assert!((c.re - 0.5979).abs() < 1e-4 && (c.im + 0.1507).abs() < 1e-4);
/// ```
pub fn theodorsen(k: f64) -> Complex64 {
    if k <= 0.0 {
        return Complex64::new(1.0, 0.0);
    }
    let [j0, j1, y0, y1] = bessel_j0_j1_y0_y1(k);
    // H1 = J1 - i Y1; H1 + i H0 = (J1 + Y0) + i (J0 - Y1).
    let num = Complex64::new(j1, -y1);
    let den = Complex64::new(j1 + y0, j0 - y1);
    num / den
}

/// Jones' approximation C_J(k) = 1 - sum_j A_j ik / (ik + b_j) ([`JONES`]).
///
/// ```
/// let (c, cj) = (towsteer_core::aero::theodorsen::theodorsen(0.5), towsteer_core::aero::theodorsen::jones(0.5));
/// assert!((c - cj).norm() < 0.015); // the largest error, 0.0145, is at k = 0.41
/// ```
pub fn jones(k: f64) -> Complex64 {
    let ik = Complex64::new(0.0, k);
    JONES
        .iter()
        .fold(Complex64::new(1.0, 0.0), |c, &(a, b)| c - a * ik / (ik + b))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bessel values of Abramowitz & Stegun Table 9.1 (to 1e-9) on both sides of the switch
    /// from the series to the asymptotic expansion.
    #[test]
    fn bessel_functions_match_tables() {
        // x, J0, J1, Y0, Y1 (A & S Table 9.1; x = 15 from Table 9.2 / standard values).
        let table = [
            (0.5, 0.938469807, 0.242268458, -0.444518734, -1.471472393),
            (1.0, 0.765197687, 0.440050586, 0.088256964, -0.781212821),
            (2.0, 0.223890779, 0.576724808, 0.510375673, -0.107032432),
            (5.0, -0.177596771, -0.327579138, -0.308517626, 0.147863143),
            (10.0, -0.245935765, 0.043472746, 0.055671167, 0.249015424),
            (15.0, -0.014224473, 0.205104038, 0.205464296, 0.021073628),
        ];
        for (x, j0, j1, y0, y1) in table {
            let v = bessel_j0_j1_y0_y1(x);
            for (got, want) in v.iter().zip([j0, j1, y0, y1]) {
                assert!((got - want).abs() < 2e-9, "x = {x}: {got} vs {want}");
            }
        }
        // The two evaluations agree where they meet.
        let s = series(SERIES_LIMIT);
        let (j0, y0) = asymptotic_pair(0.0, SERIES_LIMIT);
        let (j1, y1) = asymptotic_pair(1.0, SERIES_LIMIT);
        for (a, b) in s.iter().zip([j0, j1, y0, y1]) {
            assert!((a - b).abs() < 1e-10, "{a} vs {b}");
        }
    }

    /// Tabulated Theodorsen function (Bisplinghoff, Ashley & Halfman, Table 5-1; Fung).
    #[test]
    fn theodorsen_matches_tables() {
        let table = [
            (0.1, 0.8319, -0.1723),
            (0.2, 0.7276, -0.1886),
            (0.5, 0.5979, -0.1507),
            (1.0, 0.5394, -0.1003),
            (2.0, 0.5129, -0.0577),
            (10.0, 0.5006, -0.0124),
        ];
        for (k, f, g) in table {
            let c = theodorsen(k);
            assert!((c.re - f).abs() < 1.5e-4, "F({k}) = {}", c.re);
            assert!((c.im - g).abs() < 1.5e-4, "G({k}) = {}", c.im);
        }
        assert_eq!(theodorsen(0.0), Complex64::new(1.0, 0.0));
        let far = theodorsen(1e3);
        assert!((far.re - 0.5).abs() < 1e-3 && far.im.abs() < 1e-3);
    }

    /// Jones' approximation: exact at k = 0 and k -> infinity, and within the error measured in
    /// docs/model.md section 12 in between.
    #[test]
    fn jones_error_is_small() {
        assert!((jones(0.0) - 1.0).norm() < 1e-15);
        assert!((jones(1e9) - 0.5).norm() < 1e-6);
        let worst = (1..=2000)
            .map(|i| {
                let k = i as f64 * 1e-3;
                (jones(k) - theodorsen(k)).norm()
            })
            .fold(0.0, f64::max);
        // Measured: 0.01453 at k = 0.410 (2.26 % of |C|); 2.3 % of |C| at k = 0.47..0.6.
        assert!(
            (worst - 0.01453).abs() < 1e-4,
            "max |C_J - C| on (0, 2] = {worst}"
        );
        let rel = |k: f64| (jones(k) - theodorsen(k)).norm() / theodorsen(k).norm();
        assert!(
            rel(0.47) < 0.024 && rel(0.1) < 0.012,
            "{} {}",
            rel(0.47),
            rel(0.1)
        );
    }
}
