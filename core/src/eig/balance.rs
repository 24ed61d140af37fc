//! Diagonal balancing by powers of two (LAPACK `dgebal`, scaling only).

/// Diagonal balancing by powers of two (LAPACK `dgebal`, `job = 'S'`).
///
/// Uses the off-diagonal 1-norms of rows and columns (as EISPACK `balanc` and
/// LAPACK before 3.5). Scaling by powers of two is exact and leaves the
/// eigenvalues unchanged, so the scale factors are not needed afterwards
/// (`scale` is scratch used only for the over/underflow guards).
pub(super) fn balance(a: &mut [f64], n: usize, scale: &mut [f64]) {
    const RADIX: f64 = 2.0;
    const FACTOR: f64 = 0.95;
    const MAX_SWEEPS: usize = 100;
    let sfmin1 = f64::MIN_POSITIVE / f64::EPSILON;
    let sfmax1 = 1.0 / sfmin1;
    let sfmin2 = sfmin1 * RADIX;
    let sfmax2 = 1.0 / sfmin2;

    scale.fill(1.0);
    for _ in 0..MAX_SWEEPS {
        let mut noconv = false;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in 0..n {
                if j != i {
                    c += a[j * n + i].abs();
                    r += a[i * n + j].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut g = r / RADIX;
            while c < g {
                if f >= sfmax2 || c >= sfmax2 || r <= sfmin2 || g <= sfmin2 {
                    break;
                }
                f *= RADIX;
                c *= RADIX;
                r /= RADIX;
                g /= RADIX;
            }
            g = c / RADIX;
            while g >= r {
                if r >= sfmax2 || f <= sfmin2 || c <= sfmin2 || g <= sfmin2 {
                    break;
                }
                f /= RADIX;
                c /= RADIX;
                g /= RADIX;
                r *= RADIX;
            }
            if c + r >= FACTOR * s {
                continue;
            }
            if f < 1.0 && scale[i] < 1.0 && f * scale[i] <= sfmin1 {
                continue;
            }
            if f > 1.0 && scale[i] > 1.0 && scale[i] >= sfmax1 / f {
                continue;
            }
            scale[i] *= f;
            noconv = true;
            let g = 1.0 / f;
            for x in &mut a[i * n..(i + 1) * n] {
                *x *= g;
            }
            for j in 0..n {
                a[j * n + i] *= f;
            }
        }
        if !noconv {
            break;
        }
    }
}
