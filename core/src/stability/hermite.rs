//! The cubic Hermite interpolant of a branch's margin m(V) between two speeds, from its values
//! and derivatives at both ends.

/// Cubic Hermite interpolant of (m, m') on [0, h]: its interior local maxima as (t in (0,1), value).
pub(super) fn hermite_maxima(m0: f64, d0: f64, m1: f64, d1: f64, h: f64) -> Vec<(f64, f64)> {
    // p(t) = c0 + c1 t + c2 t^2 + c3 t^3 with p(0)=m0, p(1)=m1, p'(0)=h d0, p'(1)=h d1.
    let (g0, g1) = (h * d0, h * d1);
    let c1 = g0;
    let c2 = 3.0 * (m1 - m0) - 2.0 * g0 - g1;
    let c3 = 2.0 * (m0 - m1) + g0 + g1;
    let p = |t: f64| m0 + t * (c1 + t * (c2 + t * c3));
    // p'(t) = c1 + 2 c2 t + 3 c3 t^2 = 0, maximum where p''(t) = 2 c2 + 6 c3 t < 0.
    let mut out = Vec::new();
    let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, c1);
    let mut roots = Vec::new();
    if qa.abs() < 1e-14 * (qb.abs() + qc.abs()) {
        if qb != 0.0 {
            roots.push(-qc / qb);
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let sq = disc.sqrt();
            let q = -0.5 * (qb + qb.signum() * sq);
            if q != 0.0 {
                roots.push(q / qa);
                roots.push(qc / q);
            } else {
                roots.push(0.0);
            }
        }
    }
    for t in roots {
        if t > 0.0 && t < 1.0 && 2.0 * c2 + 6.0 * c3 * t < 0.0 {
            out.push((t, p(t)));
        }
    }
    out
}

/// Whether the cubic Hermite interpolant of (m, m') on [0, h] dips: an interior local minimum at
/// most `margin`, with the end within `margin` of the boundary or above it, or an interior
/// maximum at least -`margin` (the interpolant comes back up). A margin that starts on or above
/// the boundary may dip below it and come back within the step; one that goes below and stays
/// there is followed as any branch below it.
pub(super) fn dips_below(m0: f64, d0: f64, m1: f64, d1: f64, h: f64, margin: f64) -> bool {
    let low = hermite_maxima(-m0, -d0, -m1, -d1, h)
        .iter()
        .any(|&(_, value)| -value <= margin);
    low && (m1 >= -margin
        || hermite_maxima(m0, d0, m1, d1, h)
            .iter()
            .any(|&(_, value)| value >= -margin))
}

/// The root in (0, 1) of the cubic Hermite interpolant of (m, m') on [a, a + h], by bisection
/// (the ends bracket a sign change).
pub(super) fn hermite_root(m0: f64, d0: f64, m1: f64, d1: f64, h: f64) -> f64 {
    let (g0, g1) = (h * d0, h * d1);
    let c2 = 3.0 * (m1 - m0) - 2.0 * g0 - g1;
    let c3 = 2.0 * (m0 - m1) + g0 + g1;
    let p = |t: f64| m0 + t * (g0 + t * (c2 + t * c3));
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if p(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_finds_interior_maximum() {
        // m(t) = -(t - 0.4)^2 + 0.01 on [0, 1] sampled with exact derivatives.
        let f = |t: f64| -(t - 0.4) * (t - 0.4) + 0.01;
        let d = |t: f64| -2.0 * (t - 0.4);
        let maxima = hermite_maxima(f(0.0), d(0.0), f(1.0), d(1.0), 1.0);
        assert_eq!(maxima.len(), 1);
        assert!((maxima[0].0 - 0.4).abs() < 1e-12);
        assert!((maxima[0].1 - 0.01).abs() < 1e-12);
        // Its mirror image dips to -0.01 at 0.4: within a margin of 0 and of -0.005, not -0.02.
        let dip = |margin| dips_below(-f(0.0), -d(0.0), -f(1.0), -d(1.0), 1.0, margin);
        assert!(dip(0.0) && dip(-0.005) && !dip(-0.02));
    }
}
