//! Allocation-free eigenvalues of small dense real nonsymmetric matrices.
//!
//! General-purpose dense eigensolvers carry a large fixed overhead (allocation,
//! blocking, parallelism dispatch) that dominates for the small state matrices
//! of the aeroelastic model (order 8..48). This module implements the classic
//! unblocked LAPACK path for eigenvalues only:
//!
//! 1. diagonal balancing by powers of two (LAPACK `dgebal` with `job = 'S'`,
//!    i.e. scaling only, no permutation), which is exact in floating point and
//!    essential for badly scaled matrices such as `[[0, I], [-K, -D]]`;
//! 2. reduction to upper Hessenberg form by Householder reflections
//!    (`dgehd2`);
//! 3. the Francis implicit double-shift QR iteration on the Hessenberg matrix
//!    (`dlahqr` without Schur vectors, with the Ahues–Kressner deflation
//!    criterion and exceptional shifts), finishing 2x2 blocks with the
//!    standardisation of `dlanv2`.
//!
//! All scratch storage lives in an [`EigWorkspace`], so [`eigenvalues`]
//! performs no heap allocation.

use num_complex::Complex64;

/// Reusable workspace for [`eigenvalues`]; holds scratch for matrices up to `capacity` x `capacity`.
///
/// The workspace only holds `O(capacity)` scratch vectors; the matrix itself is
/// transformed in place in the caller's buffer.
#[derive(Debug, Clone)]
pub struct EigWorkspace {
    capacity: usize,
    /// Householder vector scratch.
    v: Vec<f64>,
    /// Row-combination scratch for the Hessenberg reduction, and the
    /// accumulated scale factors during balancing.
    w: Vec<f64>,
}

impl EigWorkspace {
    /// Creates a workspace for matrices of order at most `capacity`.
    ///
    /// This is the only allocating operation; reuse the workspace across calls.
    pub fn new(capacity: usize) -> Self {
        Self {
            capacity,
            v: vec![0.0; capacity],
            w: vec![0.0; capacity],
        }
    }

    /// Largest matrix order this workspace can handle.
    pub fn capacity(&self) -> usize {
        self.capacity
    }
}

/// Error: QR iteration did not converge.
///
/// `index` is the 0-based position of the eigenvalue whose iteration failed;
/// when this is returned, entries `index + 1 .. n` of the output slice hold
/// eigenvalues that did converge, the others are unspecified. Non-finite input
/// (NaN or infinite entries) is reported as this error with `index = n - 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("QR iteration did not converge for eigenvalue {index} of a {n}x{n} matrix")]
pub struct NoConvergence {
    /// 0-based index of the eigenvalue whose QR iteration did not converge.
    pub index: usize,
    /// Order of the matrix.
    pub n: usize,
}

/// Eigenvalues of the n x n real matrix `a` (row-major, `a[i*n+j]`), which is overwritten.
///
/// Writes n eigenvalues to `out` (conjugate pairs adjacent, positive imaginary part first):
/// a complex pair occupies `out[j]`, `out[j + 1]` with `out[j].im > 0` and
/// `out[j + 1] == out[j].conj()` exactly; real eigenvalues have an imaginary
/// part of exactly zero. No heap allocation.
///
/// On return `a` holds an unspecified intermediate (balanced, partially
/// quasi-triangularised) matrix. Only `a[..n * n]` and `out[..n]` are used.
///
/// The iteration limit is `30 * max(10, n)` double-shift QR sweeps per
/// deflation (as in LAPACK `dlahqr`); in practice about two to four sweeps per
/// eigenvalue are needed.
///
/// # Errors
///
/// Returns [`NoConvergence`] if the QR iteration fails to converge, or if `a`
/// contains non-finite entries.
///
/// # Panics
///
/// Panics only if `a.len() < n * n`, `out.len() < n`, or `n > ws.capacity()`.
pub fn eigenvalues(
    a: &mut [f64],
    n: usize,
    out: &mut [Complex64],
    ws: &mut EigWorkspace,
) -> Result<(), NoConvergence> {
    assert!(
        n <= ws.capacity,
        "eigenvalues: matrix order {n} exceeds workspace capacity {}",
        ws.capacity
    );
    assert!(
        a.len() >= n * n,
        "eigenvalues: matrix slice has length {} < {n}*{n}",
        a.len()
    );
    assert!(
        out.len() >= n,
        "eigenvalues: output slice has length {} < {n}",
        out.len()
    );
    if n == 0 {
        return Ok(());
    }
    let a = &mut a[..n * n];
    let out = &mut out[..n];
    if !a.iter().all(|x| x.is_finite()) {
        return Err(NoConvergence { index: n - 1, n });
    }
    if n == 1 {
        out[0] = Complex64::new(a[0], 0.0);
        return Ok(());
    }
    balance(a, n, &mut ws.w[..n]);
    if n == 2 {
        let (e1, e2) = lanv2(a[0], a[1], a[2], a[3]);
        out[0] = e1;
        out[1] = e2;
        return Ok(());
    }
    // Scale by a power of two (exact, and undone exactly on the eigenvalues)
    // so that max |a_ij| is about 1 (in [0.5, 2)): the QR iteration then
    // cannot overflow, which lets it skip most of the scaling of dlahqr's
    // shift computation.
    let amax = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if amax == 0.0 {
        out.fill(Complex64::new(0.0, 0.0));
        return Ok(());
    }
    let e = amax.log2().floor() as i32;
    let (down1, down2) = (pow2(-(e / 2)), pow2(-(e - e / 2)));
    for x in a.iter_mut() {
        *x = *x * down1 * down2;
    }
    hessenberg(a, n, &mut ws.v[..n], &mut ws.w[..n]);
    let result = hqr(a, n, out);
    let (up1, up2) = (pow2(e / 2), pow2(e - e / 2));
    for z in out.iter_mut() {
        *z = Complex64::new(z.re * up1 * up2, z.im * up1 * up2);
    }
    result
}

/// `2^k` for `|k| <= 1022`, exactly.
fn pow2(k: i32) -> f64 {
    debug_assert!(k.abs() <= 1022);
    f64::from_bits(((1023 + k) as u64) << 52)
}

/// Diagonal balancing by powers of two (LAPACK `dgebal`, `job = 'S'`).
///
/// Uses the off-diagonal 1-norms of rows and columns (as EISPACK `balanc` and
/// LAPACK before 3.5). Scaling by powers of two is exact and leaves the
/// eigenvalues unchanged, so the scale factors are not needed afterwards
/// (`scale` is scratch used only for the over/underflow guards).
fn balance(a: &mut [f64], n: usize, scale: &mut [f64]) {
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
fn reflector_small(x: [f64; 3], nr: usize) -> (f64, [f64; 3], f64) {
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
fn hessenberg(a: &mut [f64], n: usize, v: &mut [f64], w: &mut [f64]) {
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

/// Standardisation of a real 2x2 block `[[a, b], [c, d]]` (LAPACK `dlanv2`),
/// returning its eigenvalues; a complex pair is returned with the positive
/// imaginary part first and exactly conjugate.
fn lanv2(mut a: f64, mut b: f64, mut c: f64, mut d: f64) -> (Complex64, Complex64) {
    const MULTPL: f64 = 4.0;
    let eps = f64::EPSILON;
    if c == 0.0 {
        // Already upper triangular.
    } else if b == 0.0 {
        // Swap rows and columns.
        std::mem::swap(&mut a, &mut d);
        b = -c;
        c = 0.0;
    } else if a - d == 0.0 && b.signum() != c.signum() {
        // Already in standard form with complex eigenvalues.
    } else {
        let temp = a - d;
        let mut p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let bcmis = b.abs().min(c.abs()) * b.signum() * c.signum();
        let scale = p.abs().max(bcmax);
        let mut z = (p / scale) * p + (bcmax / scale) * bcmis;
        if z >= MULTPL * eps {
            // Real eigenvalues.
            z = p + (scale.sqrt() * z.sqrt()).copysign(p);
            a = d + z;
            d -= (bcmax / z) * bcmis;
            c = 0.0;
        } else {
            // Complex, or real (almost) equal eigenvalues: make the diagonal
            // elements equal.
            // 2^trunc(log2(safmin / eps) / 2) = 2^(-970 / 2), as in dlanv2.
            let safmn2 = pow2(-485);
            let safmx2 = 1.0 / safmn2;
            let mut sigma = b + c;
            let mut temp = temp;
            let mut count = 0;
            loop {
                count += 1;
                let sc = temp.abs().max(sigma.abs());
                if sc >= safmx2 {
                    sigma *= safmn2;
                    temp *= safmn2;
                    if count <= 20 {
                        continue;
                    }
                }
                if sc <= safmn2 {
                    sigma *= safmx2;
                    temp *= safmx2;
                    if count <= 20 {
                        continue;
                    }
                }
                break;
            }
            p = 0.5 * temp;
            let tau = sigma.hypot(temp);
            let cs = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
            let sn = -(p / (tau * cs)) * sigma.signum();
            // [aa bb; cc dd] = [a b; c d] [cs -sn; sn cs]
            let aa = a * cs + b * sn;
            let bb = -a * sn + b * cs;
            let cc = c * cs + d * sn;
            let dd = -c * sn + d * cs;
            // [a b; c d] = [cs sn; -sn cs] [aa bb; cc dd]
            b = bb * cs + dd * sn;
            c = -aa * sn + cc * cs;
            let mid = 0.5 * ((aa * cs + cc * sn) + (-bb * sn + dd * cs));
            a = mid;
            d = mid;
            if c != 0.0 {
                if b != 0.0 {
                    if b.signum() == c.signum() {
                        // Real eigenvalues: reduce to upper triangular form.
                        let sab = b.abs().sqrt();
                        let sac = c.abs().sqrt();
                        let p = (sab * sac).copysign(c);
                        a = mid + p;
                        d = mid - p;
                        c = 0.0;
                    }
                } else {
                    b = -c;
                    c = 0.0;
                }
            }
        }
    }
    if c == 0.0 {
        (Complex64::new(a, 0.0), Complex64::new(d, 0.0))
    } else {
        let im = b.abs().sqrt() * c.abs().sqrt();
        (Complex64::new(a, im), Complex64::new(d, -im))
    }
}

/// Francis double-shift QR iteration on an upper Hessenberg matrix, eigenvalues
/// only (LAPACK `dlahqr` with `wantt = wantz = false`). Requires `n >= 1`.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn hqr(h: &mut [f64], n: usize, out: &mut [Complex64]) -> Result<(), NoConvergence> {
    const KEXSH: usize = 10;
    const DAT1: f64 = 0.75;
    const DAT2: f64 = -0.4375;
    let ulp = f64::EPSILON;
    let safmin = f64::MIN_POSITIVE;
    let smlnum = safmin * (n as f64 / ulp);
    let itmax = 30 * n.max(10);

    let mut kdefl = 0usize;
    // `i` is the last row of the active block; `l` its first row.
    let mut i = n - 1;
    loop {
        let mut l = 0usize;
        let mut split = false;
        for _its in 0..=itmax {
            // Look for a single small subdiagonal element.
            let mut k = i;
            while k > l {
                let hk = h[k * n + k - 1].abs();
                if hk <= smlnum {
                    break;
                }
                let hkk = h[k * n + k];
                let hk1k1 = h[(k - 1) * n + k - 1];
                let mut tst = hk1k1.abs() + hkk.abs();
                if tst == 0.0 {
                    if k >= 2 {
                        tst += h[(k - 1) * n + k - 2].abs();
                    }
                    if k + 1 < n {
                        tst += h[(k + 1) * n + k].abs();
                    }
                }
                // Conservative small-subdiagonal deflation criterion of
                // Ahues & Kressner (2004).
                if hk <= ulp * tst {
                    let hu = h[(k - 1) * n + k].abs();
                    let ab = hk.max(hu);
                    let ba = hk.min(hu);
                    let hd = (hk1k1 - hkk).abs();
                    let aa = hkk.abs().max(hd);
                    let bb = hkk.abs().min(hd);
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h[l * n + l - 1] = 0.0;
            }
            if l + 1 >= i {
                // A block of order 1 or 2 has split off.
                split = true;
                break;
            }
            kdefl += 1;

            // Shifts: exceptional shifts after every KEXSH iterations without
            // deflation (alternately based at the bottom and at the top of the
            // active block), Francis double shifts otherwise.
            let (h11, h12, h21, h22);
            let phase = kdefl % (2 * KEXSH);
            if phase == 0 {
                let s = h[i * n + i - 1].abs() + h[(i - 1) * n + i - 2].abs();
                h11 = DAT1 * s + h[i * n + i];
                h12 = DAT2 * s;
                h21 = s;
                h22 = h11;
            } else if phase == KEXSH {
                let s = h[(l + 1) * n + l].abs() + h[(l + 2) * n + l + 1].abs();
                h11 = DAT1 * s + h[l * n + l];
                h12 = DAT2 * s;
                h21 = s;
                h22 = h11;
            } else {
                h11 = h[(i - 1) * n + i - 1];
                h21 = h[i * n + i - 1];
                h12 = h[(i - 1) * n + i];
                h22 = h[i * n + i];
            }
            let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
            let (rt1r, rt1i, rt2r, rt2i);
            if s == 0.0 {
                rt1r = 0.0;
                rt1i = 0.0;
                rt2r = 0.0;
                rt2i = 0.0;
            } else {
                let (h11, h12, h21, h22) = (h11 / s, h12 / s, h21 / s, h22 / s);
                let tr = 0.5 * (h11 + h22);
                let det = (h11 - tr) * (h22 - tr) - h12 * h21;
                let rtdisc = det.abs().sqrt();
                if det >= 0.0 {
                    // Complex conjugate shifts.
                    rt1r = tr * s;
                    rt2r = rt1r;
                    rt1i = rtdisc * s;
                    rt2i = -rt1i;
                } else {
                    // Real shifts: use only the one closer to h22, twice.
                    let r1 = tr + rtdisc;
                    let r2 = tr - rtdisc;
                    let r = if (r1 - h22).abs() <= (r2 - h22).abs() {
                        r1
                    } else {
                        r2
                    };
                    rt1r = r * s;
                    rt2r = rt1r;
                    rt1i = 0.0;
                    rt2i = 0.0;
                }
            }

            // Look for two consecutive small subdiagonal elements. Unlike
            // dlahqr, v is normally not rescaled (saving three divisions per
            // row): the test is homogeneous in v, and the prescaling in
            // `eigenvalues` (max |h_ij| < 2, preserved up to a factor n by
            // orthogonal similarity) rules out overflow. Only if v is so small
            // that underflow could matter is dlahqr's scaled form used.
            let mut v;
            let mut m = i - 2;
            loop {
                let hmm = h[m * n + m];
                let h21 = h[(m + 1) * n + m];
                let h12 = h[m * n + m + 1];
                let h22 = h[(m + 1) * n + m + 1];
                let h32 = h[(m + 2) * n + m + 1];
                v = [
                    h21 * h12 + (hmm - rt1r) * (hmm - rt2r) - rt1i * rt2i,
                    h21 * (hmm + h22 - rt1r - rt2r),
                    h21 * h32,
                ];
                if v[0].abs() + v[1].abs() + v[2].abs() < 1e-200 {
                    let s = (hmm - rt2r).abs() + rt2i.abs() + h21.abs();
                    let h21s = h21 / s;
                    v = [
                        h21s * h12 + (hmm - rt1r) * ((hmm - rt2r) / s) - rt1i * (rt2i / s),
                        h21s * (hmm + h22 - rt1r - rt2r),
                        h21s * h32,
                    ];
                    let s = v[0].abs() + v[1].abs() + v[2].abs();
                    v = [v[0] / s, v[1] / s, v[2] / s];
                }
                if m == l {
                    break;
                }
                let h00 = h[m * n + m - 1].abs() * (v[1].abs() + v[2].abs());
                let h01 = ulp
                    * v[0].abs()
                    * (h[(m - 1) * n + m - 1].abs() + hmm.abs() + h[(m + 1) * n + m + 1].abs());
                if h00 <= h01 {
                    break;
                }
                m -= 1;
            }

            // Double-shift QR sweep: introduce the bulge at row m and chase it
            // down to row i.
            for k in m..i {
                let nr = 3.min(i - k + 1);
                if k > m {
                    v[0] = h[k * n + k - 1];
                    v[1] = h[(k + 1) * n + k - 1];
                    if nr == 3 {
                        v[2] = h[(k + 2) * n + k - 1];
                    }
                }
                let (beta, u, c) = reflector_small(v, nr);
                if k > m {
                    h[k * n + k - 1] = beta;
                    h[(k + 1) * n + k - 1] = 0.0;
                    if nr == 3 {
                        h[(k + 2) * n + k - 1] = 0.0;
                    }
                } else if m > l {
                    // Equivalent to negating h[k, k-1] (tau = c u0^2), but
                    // robust to underflow of v[1] and v[2].
                    h[k * n + k - 1] *= 1.0 - c * u[0] * u[0];
                }
                let [u0, u1, u2] = u;
                let (w0, w1, w2) = (c * u0, c * u1, c * u2);
                if nr == 3 {
                    // Apply from the left to rows k..k+2, columns k..=i.
                    let (r0, rest) = h[k * n..(k + 3) * n].split_at_mut(n);
                    let (r1, r2) = rest.split_at_mut(n);
                    for ((x0, x1), x2) in r0[k..=i]
                        .iter_mut()
                        .zip(r1[k..=i].iter_mut())
                        .zip(r2[k..=i].iter_mut())
                    {
                        let sum = u0 * *x0 + (u1 * *x1 + u2 * *x2);
                        *x0 -= sum * w0;
                        *x1 -= sum * w1;
                        *x2 -= sum * w2;
                    }
                    // Apply from the right to columns k..k+2, rows l..=min(k+3, i).
                    for row in h[l * n..(i.min(k + 3) + 1) * n].chunks_exact_mut(n) {
                        let x = &mut row[k..k + 3];
                        let sum = u0 * x[0] + u1 * x[1] + u2 * x[2];
                        x[0] -= sum * w0;
                        x[1] -= sum * w1;
                        x[2] -= sum * w2;
                    }
                } else {
                    let (r0, r1) = h[k * n..(k + 2) * n].split_at_mut(n);
                    for (x0, x1) in r0[k..=i].iter_mut().zip(r1[k..=i].iter_mut()) {
                        let sum = u1 * *x1 + u0 * *x0;
                        *x0 -= sum * w0;
                        *x1 -= sum * w1;
                    }
                    for row in h[l * n..(i + 1) * n].chunks_exact_mut(n) {
                        let x = &mut row[k..k + 2];
                        let sum = u0 * x[0] + u1 * x[1];
                        x[0] -= sum * w0;
                        x[1] -= sum * w1;
                    }
                }
            }
        }
        if !split {
            return Err(NoConvergence { index: i, n });
        }
        if l == i {
            out[i] = Complex64::new(h[i * n + i], 0.0);
        } else {
            let (e1, e2) = lanv2(
                h[(i - 1) * n + i - 1],
                h[(i - 1) * n + i],
                h[i * n + i - 1],
                h[i * n + i],
            );
            out[i - 1] = e1;
            out[i] = e2;
        }
        kdefl = 0;
        if l == 0 {
            return Ok(());
        }
        i = l - 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn faer_eigs(a: &[f64], n: usize) -> Vec<Complex64> {
        let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[i * n + j]);
        m.eigenvalues().expect("faer eigenvalues")
    }

    fn our_eigs(a: &[f64], n: usize) -> Vec<Complex64> {
        let mut ws = EigWorkspace::new(n);
        let mut buf = a.to_vec();
        let mut out = vec![Complex64::new(f64::NAN, f64::NAN); n];
        eigenvalues(&mut buf, n, &mut out, &mut ws).expect("converged");
        out
    }

    fn frob(a: &[f64]) -> f64 {
        a.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    fn trace(a: &[f64], n: usize) -> f64 {
        (0..n).map(|i| a[i * n + i]).sum()
    }

    /// Pairs every eigenvalue in `ours` with its nearest unused one in
    /// `reference`; returns the largest pairing distance.
    fn max_pair_dist(ours: &[Complex64], reference: &[Complex64]) -> f64 {
        assert_eq!(ours.len(), reference.len());
        let mut used = vec![false; reference.len()];
        let mut worst = 0.0f64;
        for z in ours {
            let (best, d) = reference
                .iter()
                .enumerate()
                .filter(|(j, _)| !used[*j])
                .map(|(j, w)| (j, (z - w).norm()))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap();
            used[best] = true;
            worst = worst.max(d);
        }
        worst
    }

    fn assert_matches_faer(a: &[f64], n: usize, rel_tol: f64) -> Vec<Complex64> {
        let ours = our_eigs(a, n);
        let theirs = faer_eigs(a, n);
        let scale = frob(a).max(f64::MIN_POSITIVE);
        let d = max_pair_dist(&ours, &theirs);
        assert!(
            d <= rel_tol * scale,
            "n={n}: max eigenvalue distance {d:e} > {rel_tol:e} * {scale:e}\nours={ours:?}\nfaer={theirs:?}"
        );
        // Both directions, so that multiplicities agree.
        let d2 = max_pair_dist(&theirs, &ours);
        assert!(d2 <= rel_tol * scale, "n={n}: reverse distance {d2:e}");
        ours
    }

    fn assert_pair_contract(out: &[Complex64]) {
        let mut j = 0;
        while j < out.len() {
            let z = out[j];
            assert!(z.re.is_finite() && z.im.is_finite(), "non-finite {z}");
            if z.im == 0.0 {
                j += 1;
            } else {
                assert!(
                    z.im > 0.0,
                    "pair at {j} starts with negative imaginary part: {out:?}"
                );
                assert!(
                    j + 1 < out.len(),
                    "unpaired complex eigenvalue at end: {out:?}"
                );
                assert_eq!(
                    out[j + 1],
                    z.conj(),
                    "pair at {j} not exactly conjugate: {out:?}"
                );
                j += 2;
            }
        }
    }

    fn random_matrix(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
        (0..n * n).map(|_| rng.random_range(-1.0..1.0)).collect()
    }

    fn matmul(a: &[f64], b: &[f64], n: usize) -> Vec<f64> {
        let mut c = vec![0.0; n * n];
        for i in 0..n {
            for k in 0..n {
                let aik = a[i * n + k];
                for j in 0..n {
                    c[i * n + j] += aik * b[k * n + j];
                }
            }
        }
        c
    }

    /// Householder reflector `I - 2 u u^T / u^T u` (symmetric and orthogonal).
    fn reflector(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
        let u: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let uu: f64 = u.iter().map(|x| x * x).sum();
        let mut p = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                p[i * n + j] = f64::from(u8::from(i == j)) - 2.0 * u[i] * u[j] / uu;
            }
        }
        p
    }

    #[test]
    fn eig_random_matches_faer_and_trace() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_e160);
        for n in 1..=40 {
            for _ in 0..3 {
                let a = random_matrix(&mut rng, n);
                let ours = assert_matches_faer(&a, n, 1e-10);
                assert_pair_contract(&ours);
                let sum: Complex64 = ours.iter().sum();
                let tr = trace(&a, n);
                let tol = 1e-12 * (n as f64) * frob(&a);
                assert!((sum.re - tr).abs() <= tol, "n={n}: sum {sum} vs trace {tr}");
                assert!(sum.im.abs() <= tol, "n={n}: imaginary sum {}", sum.im);
            }
        }
    }

    #[test]
    fn eig_random_badly_scaled_matches_faer() {
        // Entries with magnitudes spread over 1e-3..1e8 (not a similarity of a
        // nice matrix), and diagonal similarities D R D^-1 of a random R.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for n in [3, 5, 8, 12, 16, 24, 33, 40] {
            let a: Vec<f64> = (0..n * n)
                .map(|_| {
                    let mag = 10f64.powf(rng.random_range(-3.0..8.0));
                    mag * rng.random_range(-1.0..1.0)
                })
                .collect();
            let ours = assert_matches_faer(&a, n, 1e-10);
            assert_pair_contract(&ours);
            let sum: Complex64 = ours.iter().sum();
            let tr = trace(&a, n);
            assert!((sum.re - tr).abs() <= 1e-12 * n as f64 * frob(&a));

            let r = random_matrix(&mut rng, n);
            let d: Vec<f64> = (0..n)
                .map(|_| 10f64.powf(rng.random_range(-4.0..4.0)))
                .collect();
            let mut b = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    b[i * n + j] = d[i] * r[i * n + j] / d[j];
                }
            }
            // The eigenvalues of D R D^-1 are those of R; with balancing we
            // recover them to accuracy relative to ||R||, not ||D R D^-1||.
            let ours = our_eigs(&b, n);
            let theirs = faer_eigs(&r, n);
            let dist = max_pair_dist(&ours, &theirs);
            assert!(
                dist <= 1e-9 * frob(&r),
                "n={n}: scaled similarity distance {dist:e}"
            );
        }
    }

    #[test]
    fn eig_small_orders() {
        let mut ws = EigWorkspace::new(4);
        let mut out = [Complex64::new(0.0, 0.0); 4];
        // n = 0
        eigenvalues(&mut [], 0, &mut [], &mut ws).unwrap();
        // n = 1
        let mut a = [-3.5];
        eigenvalues(&mut a, 1, &mut out, &mut ws).unwrap();
        assert_eq!(out[0], Complex64::new(-3.5, 0.0));
        // n = 2, rotation: +i first.
        let mut a = [0.0, 1.0, -1.0, 0.0];
        eigenvalues(&mut a, 2, &mut out, &mut ws).unwrap();
        assert!((out[0] - Complex64::new(0.0, 1.0)).norm() < 1e-15);
        assert_eq!(out[1], out[0].conj());
        // n = 2, [[a, b], [-b, a]] with unequal |b|, |c|.
        let mut a = [2.0, 8.0, -0.5, 2.0];
        eigenvalues(&mut a, 2, &mut out, &mut ws).unwrap();
        assert!((out[0] - Complex64::new(2.0, 2.0)).norm() < 1e-14);
        assert_eq!(out[1], out[0].conj());
        // n = 2, real: [[1, 2], [3, 4]] -> (5 +- sqrt(33)) / 2.
        let mut a = [1.0, 2.0, 3.0, 4.0];
        eigenvalues(&mut a, 2, &mut out, &mut ws).unwrap();
        let mut re = [out[0].re, out[1].re];
        re.sort_by(f64::total_cmp);
        assert_eq!(out[0].im, 0.0);
        assert_eq!(out[1].im, 0.0);
        assert!((re[0] - (5.0 - 33f64.sqrt()) / 2.0).abs() < 1e-14);
        assert!((re[1] - (5.0 + 33f64.sqrt()) / 2.0).abs() < 1e-14);
        // n = 2, lower triangular and upper triangular.
        let mut a = [1.0, 0.0, 5.0, -2.0];
        eigenvalues(&mut a, 2, &mut out, &mut ws).unwrap();
        let mut re = [out[0].re, out[1].re];
        re.sort_by(f64::total_cmp);
        assert_eq!(re, [-2.0, 1.0]);
        // n = 3, zero matrix.
        let mut a = [0.0; 9];
        eigenvalues(&mut a, 3, &mut out, &mut ws).unwrap();
        assert!(out[..3].iter().all(|z| *z == Complex64::new(0.0, 0.0)));
        // n = 4, upper triangular: eigenvalues are the diagonal.
        let mut a = [
            1.0, 2.0, 3.0, 4.0, //
            0.0, -5.0, 6.0, 7.0, //
            0.0, 0.0, 8.0, 9.0, //
            0.0, 0.0, 0.0, 0.5,
        ];
        eigenvalues(&mut a, 4, &mut out, &mut ws).unwrap();
        let mut re: Vec<f64> = out.iter().map(|z| z.re).collect();
        re.sort_by(f64::total_cmp);
        assert_eq!(re, vec![-5.0, 0.5, 1.0, 8.0]);
        assert!(out.iter().all(|z| z.im == 0.0));
    }

    #[test]
    fn eig_workspace_reuse_and_oversized_slices() {
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        let mut ws = EigWorkspace::new(30);
        assert_eq!(ws.capacity(), 30);
        let mut buf = vec![0.0; 30 * 30 + 5];
        let mut out = vec![Complex64::new(0.0, 0.0); 31];
        for n in [30, 3, 17, 1, 0, 25, 2] {
            let a = random_matrix(&mut rng, n);
            buf[..n * n].copy_from_slice(&a);
            eigenvalues(&mut buf, n, &mut out, &mut ws).unwrap();
            let d = max_pair_dist(&out[..n], &faer_eigs(&a, n));
            assert!(d <= 1e-10 * frob(&a).max(1.0), "n={n}: {d:e}");
        }
    }

    #[test]
    #[should_panic(expected = "exceeds workspace capacity")]
    fn eig_panics_when_capacity_exceeded() {
        let mut ws = EigWorkspace::new(2);
        let mut a = [0.0; 9];
        let mut out = [Complex64::new(0.0, 0.0); 3];
        let _ = eigenvalues(&mut a, 3, &mut out, &mut ws);
    }

    #[test]
    #[should_panic(expected = "output slice")]
    fn eig_panics_when_output_too_short() {
        let mut ws = EigWorkspace::new(3);
        let mut a = [0.0; 9];
        let mut out = [Complex64::new(0.0, 0.0); 2];
        let _ = eigenvalues(&mut a, 3, &mut out, &mut ws);
    }

    #[test]
    fn eig_non_finite_input_is_an_error() {
        let mut ws = EigWorkspace::new(3);
        let mut out = [Complex64::new(0.0, 0.0); 3];
        let mut a = [1.0, 2.0, 3.0, 4.0, f64::NAN, 6.0, 7.0, 8.0, 9.0];
        assert_eq!(
            eigenvalues(&mut a, 3, &mut out, &mut ws),
            Err(NoConvergence { index: 2, n: 3 })
        );
        let mut a = [f64::INFINITY];
        assert!(eigenvalues(&mut a, 1, &mut out, &mut ws).is_err());
        let e = NoConvergence { index: 2, n: 3 };
        assert_eq!(
            e.to_string(),
            "QR iteration did not converge for eigenvalue 2 of a 3x3 matrix"
        );
    }

    #[test]
    fn eig_rotation_blocks_under_similarity() {
        let mut rng = ChaCha8Rng::seed_from_u64(2024);
        let pairs = [
            (-0.3, 2.0),
            (1.5, 0.25),
            (0.0, 1.0),
            (-2.0, 4.0),
            (0.7, 0.7),
            (-0.05, 10.0),
        ];
        let reals = [3.0, -1.25];
        let n = 2 * pairs.len() + reals.len();
        let mut b = vec![0.0; n * n];
        let mut expected = Vec::new();
        for (p, &(re, im)) in pairs.iter().enumerate() {
            let r = 2 * p;
            b[r * n + r] = re;
            b[r * n + r + 1] = im;
            b[(r + 1) * n + r] = -im;
            b[(r + 1) * n + r + 1] = re;
            expected.push(Complex64::new(re, im));
            expected.push(Complex64::new(re, -im));
        }
        for (q, &re) in reals.iter().enumerate() {
            let r = 2 * pairs.len() + q;
            b[r * n + r] = re;
            expected.push(Complex64::new(re, 0.0));
        }
        // S = P1 D P2 with Householder reflectors P1, P2 and D in [0.5, 2]:
        // cond(S) <= 4 and S^-1 = P2 D^-1 P1.
        let p1 = reflector(&mut rng, n);
        let p2 = reflector(&mut rng, n);
        let dg: Vec<f64> = (0..n).map(|_| rng.random_range(0.5..2.0)).collect();
        let mut d = vec![0.0; n * n];
        let mut dinv = vec![0.0; n * n];
        for i in 0..n {
            d[i * n + i] = dg[i];
            dinv[i * n + i] = 1.0 / dg[i];
        }
        let s = matmul(&matmul(&p1, &d, n), &p2, n);
        let sinv = matmul(&matmul(&p2, &dinv, n), &p1, n);
        let a = matmul(&matmul(&s, &b, n), &sinv, n);

        let ours = assert_matches_faer(&a, n, 1e-10);
        assert_pair_contract(&ours);
        let dist = max_pair_dist(&ours, &expected);
        assert!(
            dist <= 1e-12 * frob(&a),
            "distance to exact eigenvalues {dist:e}"
        );
        let dist = max_pair_dist(&expected, &ours);
        assert!(dist <= 1e-12 * frob(&a));
    }

    #[test]
    fn eig_companion_matrix_known_roots() {
        let roots = [
            Complex64::new(-1.0, 0.0),
            Complex64::new(-2.0, 0.0),
            Complex64::new(0.5, 0.0),
            Complex64::new(3.0, 0.0),
            Complex64::new(1.0, 2.0),
            Complex64::new(1.0, -2.0),
            Complex64::new(-0.5, 0.5),
            Complex64::new(-0.5, -0.5),
            Complex64::new(2.5, 0.3),
            Complex64::new(2.5, -0.3),
        ];
        let n = roots.len();
        // Monic polynomial coefficients c[0..=n], c[k] multiplies x^k.
        let mut c = vec![Complex64::new(0.0, 0.0); n + 1];
        c[0] = Complex64::new(1.0, 0.0);
        for (deg, r) in roots.iter().enumerate() {
            // Multiply by (x - r): new[k] = old[k-1] - r old[k].
            for k in (0..=deg + 1).rev() {
                let lower = if k > 0 {
                    c[k - 1]
                } else {
                    Complex64::new(0.0, 0.0)
                };
                c[k] = lower - r * c[k];
            }
        }
        assert!(c.iter().all(|z| z.im.abs() < 1e-12));
        // Companion matrix: ones on the subdiagonal, last column -c[0..n].
        let mut a = vec![0.0; n * n];
        for i in 1..n {
            a[i * n + i - 1] = 1.0;
        }
        for i in 0..n {
            a[i * n + n - 1] = -c[i].re;
        }
        let ours = assert_matches_faer(&a, n, 1e-10);
        assert_pair_contract(&ours);
        let mut used = [false; 10];
        for z in &ours {
            let (j, d) = roots
                .iter()
                .enumerate()
                .filter(|(j, _)| !used[*j])
                .map(|(j, r)| (j, (z - r).norm()))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap();
            used[j] = true;
            assert!(
                d <= 1e-9 * roots[j].norm().max(1.0),
                "root {} found as {z}: {d:e}",
                roots[j]
            );
        }
    }

    /// State matrix `[[0, I], [-K, -D]]` of order `2 * k.len() / ndof`.
    fn state_matrix(k: &[f64], d: &[f64], ndof: usize) -> Vec<f64> {
        let n = 2 * ndof;
        let mut a = vec![0.0; n * n];
        for i in 0..ndof {
            a[i * n + ndof + i] = 1.0;
            for j in 0..ndof {
                a[(ndof + i) * n + j] = -k[i * ndof + j];
                a[(ndof + i) * n + ndof + j] = -d[i * ndof + j];
            }
        }
        a
    }

    /// Eigenvalues of `lambda^2 + c lambda + w2 = 0` (underdamped assumed).
    fn mode_pair(c: f64, w2: f64) -> [Complex64; 2] {
        let disc = c * c - 4.0 * w2;
        assert!(disc < 0.0);
        let re = -0.5 * c;
        let im = 0.5 * (-disc).sqrt();
        [Complex64::new(re, im), Complex64::new(re, -im)]
    }

    fn assert_relative_match(ours: &[Complex64], expected: &[Complex64], tol: f64) {
        let mut used = vec![false; expected.len()];
        for z in ours {
            let (j, d) = expected
                .iter()
                .enumerate()
                .filter(|(j, _)| !used[*j])
                .map(|(j, r)| (j, (z - r).norm()))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap();
            used[j] = true;
            let rel = d / expected[j].norm();
            assert!(
                rel <= tol,
                "eigenvalue {} found as {z}: relative error {rel:e}",
                expected[j]
            );
        }
    }

    #[test]
    fn eig_badly_scaled_mechanical_decoupled() {
        let ndof = 12;
        let zeta = 0.02;
        let kd: Vec<f64> = (0..ndof)
            .map(|i| 10f64.powf(2.0 + 6.0 * i as f64 / (ndof - 1) as f64))
            .collect();
        let mut k = vec![0.0; ndof * ndof];
        let mut d = vec![0.0; ndof * ndof];
        let mut expected = Vec::new();
        for i in 0..ndof {
            k[i * ndof + i] = kd[i];
            d[i * ndof + i] = 2.0 * zeta * kd[i].sqrt();
            expected.extend(mode_pair(d[i * ndof + i], kd[i]));
        }
        let a = state_matrix(&k, &d, ndof);
        let n = 2 * ndof;
        let ours = assert_matches_faer(&a, n, 1e-10);
        assert_pair_contract(&ours);
        // Balancing gives accuracy relative to each eigenvalue, far better
        // than the norm-relative bound (||A|| ~ 1e8, smallest |lambda| ~ 10).
        assert_relative_match(&ours, &expected, 1e-11);
    }

    #[test]
    fn eig_badly_scaled_mechanical_coupled() {
        let mut rng = ChaCha8Rng::seed_from_u64(31337);
        for ndof in [4, 8, 12, 20] {
            // K = G C G with G = diag(sqrt(k_i)), k_i from 1e2 to 1e8, and C a
            // diagonally dominant symmetric matrix (so K is SPD and graded).
            let g: Vec<f64> = (0..ndof)
                .map(|i| 10f64.powf(1.0 + 3.0 * i as f64 / (ndof - 1) as f64))
                .collect();
            let mut cm = vec![0.0; ndof * ndof];
            for i in 0..ndof {
                cm[i * ndof + i] = 1.0;
                for j in 0..i {
                    let x = rng.random_range(-0.4..0.4) / ndof as f64;
                    cm[i * ndof + j] = x;
                    cm[j * ndof + i] = x;
                }
            }
            let (alpha, beta) = (0.1, 1e-5);
            let mut k = vec![0.0; ndof * ndof];
            let mut d = vec![0.0; ndof * ndof];
            for i in 0..ndof {
                for j in 0..ndof {
                    k[i * ndof + j] = g[i] * cm[i * ndof + j] * g[j];
                    d[i * ndof + j] = beta * k[i * ndof + j] + if i == j { alpha } else { 0.0 };
                }
            }
            let a = state_matrix(&k, &d, ndof);
            let n = 2 * ndof;
            let ours = assert_matches_faer(&a, n, 1e-10);
            assert_pair_contract(&ours);
            let sum: Complex64 = ours.iter().sum();
            let tr = trace(&a, n);
            assert!(
                (sum.re - tr).abs() <= 1e-10 * tr.abs(),
                "sum {sum} vs trace {tr}"
            );

            // Rayleigh damping decouples in the modes of K: each squared
            // frequency w2 gives lambda^2 + (alpha + beta w2) lambda + w2 = 0.
            let km = faer::Mat::<f64>::from_fn(ndof, ndof, |i, j| k[i * ndof + j]);
            let w2 = km.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
            let expected: Vec<Complex64> = w2
                .iter()
                .flat_map(|&w2| mode_pair(alpha + beta * w2, w2))
                .collect();
            assert_relative_match(&ours, &expected, 1e-8);
        }
    }

    #[test]
    fn eig_conjugate_pair_ordering_contract() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut ws = EigWorkspace::new(48);
        let mut out = vec![Complex64::new(0.0, 0.0); 48];
        let mut complex_pairs = 0;
        for n in 1..=48 {
            for _ in 0..4 {
                let mut a = random_matrix(&mut rng, n);
                eigenvalues(&mut a, n, &mut out, &mut ws).unwrap();
                assert_pair_contract(&out[..n]);
                complex_pairs += out[..n].iter().filter(|z| z.im > 0.0).count();
            }
        }
        assert!(complex_pairs > 100);
        // Purely rotational matrices: every eigenvalue is complex.
        for m in 1..=10 {
            let n = 2 * m;
            let mut a = vec![0.0; n * n];
            for p in 0..m {
                let r = 2 * p;
                let w = (p + 1) as f64;
                a[r * n + r + 1] = w;
                a[(r + 1) * n + r] = -w;
            }
            let p = reflector(&mut rng, n);
            let mut a = matmul(&matmul(&p, &a, n), &p, n);
            eigenvalues(&mut a, n, &mut out, &mut ws).unwrap();
            assert_pair_contract(&out[..n]);
            assert!(out[..n].iter().all(|z| z.im != 0.0), "{:?}", &out[..n]);
        }
    }

    #[test]
    fn eig_exact_power_of_two_scaling() {
        // The internal prescaling makes the computation invariant under
        // scaling by powers of two (away from the over/underflow guards of
        // the balancing), so the eigenvalues must scale exactly.
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for n in [3, 9, 20] {
            let a = random_matrix(&mut rng, n);
            let base = our_eigs(&a, n);
            for k in [-600, -37, 1, 450] {
                let f = pow2(k);
                let b: Vec<f64> = a.iter().map(|x| x * f).collect();
                let scaled = our_eigs(&b, n);
                for (z, w) in scaled.iter().zip(&base) {
                    assert_eq!(*z, w * f, "n={n}, k={k}");
                }
            }
            // Near the limits of the exponent range: still accurate.
            for f in [1e-300, 1e300] {
                let b: Vec<f64> = a.iter().map(|x| x * f).collect();
                let scaled = our_eigs(&b, n);
                assert_pair_contract(&scaled);
                let expected: Vec<Complex64> = base.iter().map(|z| z * f).collect();
                let d = max_pair_dist(&scaled, &expected);
                assert!(d <= 1e-12 * f * frob(&a), "n={n}, f={f:e}: {d:e}");
            }
        }
    }

    #[test]
    fn eig_block_triangular_with_tiny_block() {
        // [[R1, C], [0, s R2]] has the eigenvalues of R1 and s times those of
        // R2; for tiny s the QR iteration on the lower block runs on numbers
        // whose products underflow, exercising the scaled fallbacks. (Only
        // normwise accuracy is promised in general; for s below ~1e-210 the
        // balancing itself flushes parts of the lower block to zero.)
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for s in [1e-60, 1e-150, 1e-200] {
            let (n1, n2) = (7, 6);
            let n = n1 + n2;
            let r1 = random_matrix(&mut rng, n1);
            let r2 = random_matrix(&mut rng, n2);
            let mut a = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    a[i * n + j] = if i < n1 && j < n1 {
                        r1[i * n1 + j]
                    } else if i < n1 {
                        rng.random_range(-1.0..1.0)
                    } else if j >= n1 {
                        s * r2[(i - n1) * n2 + j - n1]
                    } else {
                        0.0
                    };
                }
            }
            let ours = our_eigs(&a, n);
            assert_pair_contract(&ours);
            let mut expected = faer_eigs(&r1, n1);
            let small: Vec<Complex64> = faer_eigs(&r2, n2).iter().map(|z| z * s).collect();
            expected.extend(&small);
            // Small eigenvalues to relative accuracy, large ones to absolute.
            let (mut big_ours, mut small_ours) = (Vec::new(), Vec::new());
            for z in &ours {
                if z.norm() < 1e-20 {
                    small_ours.push(*z);
                } else {
                    big_ours.push(*z);
                }
            }
            assert_eq!(small_ours.len(), n2, "s={s:e}: {ours:?}");
            let d = max_pair_dist(&small_ours, &small);
            assert!(
                d <= 1e-10 * s * frob(&r2),
                "s={s:e}: small block distance {d:e}"
            );
            let d = max_pair_dist(&big_ours, &expected[..n1]);
            assert!(
                d <= 1e-10 * frob(&r1),
                "s={s:e}: large block distance {d:e}"
            );
        }
    }

    #[test]
    fn eig_order_64_matches_faer() {
        let mut rng = ChaCha8Rng::seed_from_u64(64);
        for _ in 0..3 {
            let a = random_matrix(&mut rng, 64);
            let ours = assert_matches_faer(&a, 64, 1e-10);
            assert_pair_contract(&ours);
        }
    }

    #[test]
    fn eig_defective_and_repeated() {
        // Jordan-like and repeated eigenvalues must converge (accuracy is
        // limited by the conditioning, ~eps^(1/k) for a k x k Jordan block).
        let n = 6;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            a[i * n + i] = 2.0;
            if i + 1 < n {
                a[i * n + i + 1] = 1.0;
            }
        }
        let ours = our_eigs(&a, n);
        assert_pair_contract(&ours);
        assert!(ours.iter().all(|z| (z - 2.0).norm() < 1e-2), "{ours:?}");
        // Identity and permutation matrices.
        let mut id = vec![0.0; 25];
        for i in 0..5 {
            id[i * 5 + i] = 1.0;
        }
        assert!(our_eigs(&id, 5)
            .iter()
            .all(|z| *z == Complex64::new(1.0, 0.0)));
        let n = 7;
        let mut perm = vec![0.0; n * n];
        for i in 0..n {
            perm[i * n + (i + 1) % n] = 1.0;
        }
        let ours = our_eigs(&perm, n);
        assert_pair_contract(&ours);
        let expected: Vec<Complex64> = (0..n)
            .map(|k| Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * k as f64 / n as f64))
            .collect();
        assert!(max_pair_dist(&ours, &expected) < 1e-13);
    }
}
