//! Householder reflectors and the reduction to upper Hessenberg form (LAPACK `dlarfg`, `dgehd2`).

/// Euclidean norm, guarded against overflow and harmful underflow.
#[inline]
fn norm2(x: &[f64]) -> f64 {
    let ss: f64 = x.iter().map(|&t| t * t).sum();
    if ss.is_finite() && ss >= f64::MIN_POSITIVE / f64::EPSILON {
        return ss.sqrt();
    }
    let amax = x.iter().fold(0.0f64, |m, &t| m.max(t.abs()));
    if amax == 0.0 || !amax.is_finite() {
        return amax;
    }
    let inv = 1.0 / amax;
    let ss: f64 = x
        .iter()
        .map(|&t| {
            let u = t * inv;
            u * u
        })
        .sum();
    amax * ss.sqrt()
}

/// Elementary reflector (LAPACK `dlarfg`).
///
/// On entry `x = [alpha, x_1, ...]`. On exit `x[0] = beta` and `x[1..]` holds
/// the essential part of `v` (with implicit `v[0] = 1`) such that
/// `(I - tau v v^T) [alpha; x] = [beta; 0]`. Returns `tau` (0 means the
/// reflector is the identity and `x` is unchanged).
#[inline]
fn larfg(x: &mut [f64]) -> f64 {
    if x.len() <= 1 {
        return 0.0;
    }
    let mut alpha = x[0];
    let mut xnorm = norm2(&x[1..]);
    if xnorm == 0.0 {
        return 0.0;
    }
    let mut beta = -alpha.hypot(xnorm).copysign(alpha);
    let safmin = f64::MIN_POSITIVE / f64::EPSILON;
    let mut knt = 0;
    if beta.abs() < safmin {
        let rsafmn = 1.0 / safmin;
        loop {
            knt += 1;
            for t in &mut x[1..] {
                *t *= rsafmn;
            }
            beta *= rsafmn;
            alpha *= rsafmn;
            if beta.abs() >= safmin || knt >= 20 {
                break;
            }
        }
        xnorm = norm2(&x[1..]);
        beta = -alpha.hypot(xnorm).copysign(alpha);
    }
    let tau = (beta - alpha) / beta;
    let scal = 1.0 / (alpha - beta);
    for t in &mut x[1..] {
        *t *= scal;
    }
    for _ in 0..knt {
        beta *= safmin;
    }
    x[0] = beta;
    tau
}

/// Reflector for the length-`nr` (2 or 3) vectors of the QR sweep, in the
/// unnormalised form `P = I - c u u^T` with `P x = [beta, 0, 0]^T`.
///
/// Returns `(beta, u, c)`; `c = 0` means `P = I`. The fast path (one square
/// root, one division, and a shorter dependency chain than the normalised
/// `dlarfg` form) is used whenever no over/underflow can occur; otherwise the
/// guarded [`larfg`] is used and its `v`, `tau` returned as `u`, `c`.
#[inline(always)]
pub(super) fn reflector_small(x: [f64; 3], nr: usize) -> (f64, [f64; 3], f64) {
    // Bounds keeping |beta| in [1e-145, 1e145], so that nothing below
    // overflows or underflows.
    const LO: f64 = 1e-290;
    const HI: f64 = 1e290;
    let alpha = x[0];
    let x1 = x[1];
    let x2 = if nr == 3 { x[2] } else { 0.0 };
    let xx = x1 * x1 + x2 * x2;
    let nrm2 = alpha * alpha + xx;
    if xx > LO && nrm2 < HI {
        let norm = nrm2.sqrt();
        let u0 = alpha + norm.copysign(alpha);
        // |u0| = |alpha| + norm, computed without waiting for u0.
        let c = 1.0 / (norm * (alpha.abs() + norm));
        (-norm.copysign(alpha), [u0, x1, x2], c)
    } else {
        let mut v = [alpha, x1, x2];
        let tau = larfg(&mut v[..nr]);
        if tau == 0.0 {
            (alpha, [1.0, 0.0, 0.0], 0.0)
        } else {
            (v[0], [1.0, v[1], if nr == 3 { v[2] } else { 0.0 }], tau)
        }
    }
}

/// Householder reduction to upper Hessenberg form (LAPACK `dgehd2`), in place,
/// row-major. Only the Hessenberg part is meaningful afterwards (entries below
/// the subdiagonal are set to zero).
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
pub(super) fn hessenberg(a: &mut [f64], n: usize, v: &mut [f64], w: &mut [f64]) {
    for k in 0..n.saturating_sub(2) {
        let m = n - k - 1;
        let v = &mut v[..m];
        for (idx, vi) in v.iter_mut().enumerate() {
            *vi = a[(k + 1 + idx) * n + k];
        }
        let tau = larfg(v);
        if tau == 0.0 {
            // Column already reduced: entries below the subdiagonal are zero.
            continue;
        }
        let beta = v[0];
        v[0] = 1.0;
        a[(k + 1) * n + k] = beta;
        for i in k + 2..n {
            a[i * n + k] = 0.0;
        }
        // Left: A[k+1.., k+1..] <- (I - tau v v^T) A[k+1.., k+1..].
        let w = &mut w[..m];
        w.fill(0.0);
        for (idx, &vi) in v.iter().enumerate() {
            let row = &a[(k + 1 + idx) * n + k + 1..(k + 2 + idx) * n];
            for (wj, &x) in w.iter_mut().zip(row) {
                *wj += vi * x;
            }
        }
        for (idx, &vi) in v.iter().enumerate() {
            let f = tau * vi;
            let row = &mut a[(k + 1 + idx) * n + k + 1..(k + 2 + idx) * n];
            for (x, &wj) in row.iter_mut().zip(w.iter()) {
                *x -= f * wj;
            }
        }
        // Right: A[.., k+1..] <- A[.., k+1..] (I - tau v v^T), four rows at a
        // time so that the four dot products proceed in parallel.
        let mut quads = a.chunks_exact_mut(4 * n);
        for quad in quads.by_ref() {
            let (r0, rest) = quad.split_at_mut(n);
            let (r1, rest) = rest.split_at_mut(n);
            let (r2, rest) = rest.split_at_mut(n);
            let (r0, r1, r2, r3) = (
                &mut r0[k + 1..],
                &mut r1[k + 1..],
                &mut r2[k + 1..],
                &mut rest[k + 1..n],
            );
            let (mut s0, mut s1, mut s2, mut s3) = (0.0, 0.0, 0.0, 0.0);
            for j in 0..m {
                let vj = v[j];
                s0 += r0[j] * vj;
                s1 += r1[j] * vj;
                s2 += r2[j] * vj;
                s3 += r3[j] * vj;
            }
            let (f0, f1, f2, f3) = (tau * s0, tau * s1, tau * s2, tau * s3);
            for j in 0..m {
                let vj = v[j];
                r0[j] -= f0 * vj;
                r1[j] -= f1 * vj;
                r2[j] -= f2 * vj;
                r3[j] -= f3 * vj;
            }
        }
        for row in quads.into_remainder().chunks_exact_mut(n) {
            let row = &mut row[k + 1..];
            let s: f64 = row.iter().zip(v.iter()).map(|(&x, &vj)| x * vj).sum();
            let f = tau * s;
            for (x, &vj) in row.iter_mut().zip(v.iter()) {
                *x -= f * vj;
            }
        }
    }
}
