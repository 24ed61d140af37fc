//! The Francis implicit double-shift QR iteration on a Hessenberg matrix (LAPACK `dlahqr`,
//! eigenvalues only) and the standardisation of its 2x2 blocks (`dlanv2`).

use num_complex::Complex64;

use super::hessenberg::reflector_small;
use super::{pow2, NoConvergence};

/// Standardisation of a real 2x2 block `[[a, b], [c, d]]` (LAPACK `dlanv2`),
/// returning its eigenvalues; a complex pair is returned with the positive
/// imaginary part first and exactly conjugate.
pub(super) fn lanv2(mut a: f64, mut b: f64, mut c: f64, mut d: f64) -> (Complex64, Complex64) {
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
pub(super) fn hqr(h: &mut [f64], n: usize, out: &mut [Complex64]) -> Result<(), NoConvergence> {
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
