//! The provider against identities on random matrices (the sizes Clarabel's PSD cone uses, 3 to
#![allow(clippy::needless_range_loop)]
//! 6, and larger), against a naive triple loop for the products, and LAPACK's `info` codes for
//! bad arguments, non-positive-definite input and the workspace queries.
//!
//! Tolerances: backward errors of a stable dense factorisation are a small multiple of
//! n * eps * |A|; 1e-12 relative to the largest entry holds with a wide margin for n <= 40.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::ffi::{c_char, c_int};
use towsteer_lapack::*;

const SIZES: [usize; 7] = [1, 2, 3, 4, 6, 12, 40];
const TOL: f64 = 1e-12;

fn ch(c: u8) -> c_char {
    c as c_char
}

/// A column-major `rows x cols` matrix with leading dimension `ld` (padding filled with a
/// sentinel that must survive every call).
#[derive(Clone)]
struct Col {
    rows: usize,
    cols: usize,
    ld: usize,
    data: Vec<f64>,
}

const PAD: f64 = 7.25e11;

impl Col {
    fn random(rng: &mut ChaCha8Rng, rows: usize, cols: usize, pad: usize) -> Self {
        let ld = rows.max(1) + pad;
        let mut data = vec![PAD; ld * cols.max(1)];
        for j in 0..cols {
            for i in 0..rows {
                data[i + j * ld] = rng.random_range(-1.0..1.0);
            }
        }
        Col {
            rows,
            cols,
            ld,
            data,
        }
    }
    fn zeros(rows: usize, cols: usize) -> Self {
        let ld = rows.max(1);
        Col {
            rows,
            cols,
            ld,
            data: vec![0.0; ld * cols.max(1)],
        }
    }
    fn at(&self, i: usize, j: usize) -> f64 {
        self.data[i + j * self.ld]
    }
    fn set(&mut self, i: usize, j: usize, v: f64) {
        self.data[i + j * self.ld] = v;
    }
    fn t(&self) -> Col {
        let mut out = Col::zeros(self.cols, self.rows);
        for j in 0..self.cols {
            for i in 0..self.rows {
                out.set(j, i, self.at(i, j));
            }
        }
        out
    }
    fn padding_intact(&self) -> bool {
        (0..self.cols).all(|j| (self.rows..self.ld).all(|i| self.data[i + j * self.ld] == PAD))
    }
    fn ldi(&self) -> c_int {
        self.ld as c_int
    }
}

/// The naive triple loop.
fn naive(a: &Col, b: &Col) -> Col {
    let mut c = Col::zeros(a.rows, b.cols);
    for i in 0..a.rows {
        for j in 0..b.cols {
            let mut s = 0.0;
            for p in 0..a.cols {
                s += a.at(i, p) * b.at(p, j);
            }
            c.set(i, j, s);
        }
    }
    c
}

fn max_abs(a: &Col) -> f64 {
    (0..a.cols)
        .flat_map(|j| (0..a.rows).map(move |i| (i, j)))
        .map(|(i, j)| a.at(i, j).abs())
        .fold(0.0, f64::max)
}

fn max_diff(a: &Col, b: &Col) -> f64 {
    assert_eq!((a.rows, a.cols), (b.rows, b.cols));
    (0..a.cols)
        .flat_map(|j| (0..a.rows).map(move |i| (i, j)))
        .map(|(i, j)| (a.at(i, j) - b.at(i, j)).abs())
        .fold(0.0, f64::max)
}

/// A random symmetric positive definite matrix M Mᵀ + n I.
fn spd(rng: &mut ChaCha8Rng, n: usize, pad: usize) -> Col {
    let m = Col::random(rng, n, n, 0);
    let p = naive(&m, &m.t());
    let mut a = Col::random(rng, n, n, pad);
    for j in 0..n {
        for i in 0..n {
            a.set(i, j, p.at(i, j) + if i == j { n as f64 } else { 0.0 });
        }
    }
    a
}

fn symmetric(rng: &mut ChaCha8Rng, n: usize, pad: usize) -> Col {
    let mut a = Col::random(rng, n, n, pad);
    for j in 0..n {
        for i in 0..j {
            let v = a.at(i, j);
            a.set(j, i, v);
        }
    }
    a
}

fn rng() -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(2026)
}

#[test]
fn dgemm_equals_the_triple_loop_for_every_transpose() {
    let mut rng = rng();
    for &(m, n, k) in &[(1, 1, 1), (3, 3, 3), (2, 4, 3), (6, 5, 7), (17, 9, 23)] {
        for (ta, tb) in [
            (b'N', b'N'),
            (b'T', b'N'),
            (b'N', b'T'),
            (b'T', b'T'),
            (b'C', b'n'),
        ] {
            let a = if ta == b'N' {
                Col::random(&mut rng, m, k, 2)
            } else {
                Col::random(&mut rng, k, m, 1)
            };
            let b = if tb == b'N' || tb == b'n' {
                Col::random(&mut rng, k, n, 0)
            } else {
                Col::random(&mut rng, n, k, 3)
            };
            let c0 = Col::random(&mut rng, m, n, 1);
            let (alpha, beta) = (1.5, -0.75);
            let mut c = c0.clone();
            unsafe {
                dgemm_(
                    &ch(ta),
                    &ch(tb),
                    &(m as c_int),
                    &(n as c_int),
                    &(k as c_int),
                    &alpha,
                    a.data.as_ptr(),
                    &a.ldi(),
                    b.data.as_ptr(),
                    &b.ldi(),
                    &beta,
                    c.data.as_mut_ptr(),
                    &c.ldi(),
                );
            }
            let op_a = if ta == b'N' { a.clone() } else { a.t() };
            let op_b = if tb == b'N' || tb == b'n' {
                b.clone()
            } else {
                b.t()
            };
            let p = naive(&op_a, &op_b);
            let mut want = Col::zeros(m, n);
            for j in 0..n {
                for i in 0..m {
                    want.set(i, j, alpha * p.at(i, j) + beta * c0.at(i, j));
                }
            }
            let mut got = Col::zeros(m, n);
            for j in 0..n {
                for i in 0..m {
                    got.set(i, j, c.at(i, j));
                }
            }
            assert!(
                max_diff(&got, &want) < TOL * (k as f64),
                "dgemm {ta} {tb} {m}x{n}x{k}"
            );
            assert!(c.padding_intact(), "dgemm wrote outside C");
        }
    }
}

#[test]
fn dgemm_with_beta_zero_ignores_nan_in_c() {
    let mut rng = rng();
    let a = Col::random(&mut rng, 3, 2, 0);
    let b = Col::random(&mut rng, 2, 3, 0);
    let mut c = Col::zeros(3, 3);
    c.data.iter_mut().for_each(|x| *x = f64::NAN);
    unsafe {
        dgemm_(
            &ch(b'N'),
            &ch(b'N'),
            &3,
            &3,
            &2,
            &1.0,
            a.data.as_ptr(),
            &3,
            b.data.as_ptr(),
            &2,
            &0.0,
            c.data.as_mut_ptr(),
            &3,
        );
    }
    assert!(max_diff(&c, &naive(&a, &b)) < TOL);
}

#[test]
fn dsyrk_and_dsyr2k_update_only_their_triangle() {
    let mut rng = rng();
    for &n in &SIZES {
        for k in [1, n, n + 3] {
            for uplo in [b'U', b'L'] {
                for trans in [b'N', b'T'] {
                    let a = if trans == b'N' {
                        Col::random(&mut rng, n, k, 1)
                    } else {
                        Col::random(&mut rng, k, n, 2)
                    };
                    let b = if trans == b'N' {
                        Col::random(&mut rng, n, k, 0)
                    } else {
                        Col::random(&mut rng, k, n, 1)
                    };
                    let op_a = if trans == b'N' { a.clone() } else { a.t() };
                    let op_b = if trans == b'N' { b.clone() } else { b.t() };
                    let c0 = Col::random(&mut rng, n, n, 2);
                    let (alpha, beta) = (0.5, 2.0);
                    let (ni, ki) = (n as c_int, k as c_int);

                    let mut c = c0.clone();
                    unsafe {
                        dsyrk_(
                            &ch(uplo),
                            &ch(trans),
                            &ni,
                            &ki,
                            &alpha,
                            a.data.as_ptr(),
                            &a.ldi(),
                            &beta,
                            c.data.as_mut_ptr(),
                            &c.ldi(),
                        );
                    }
                    let aat = naive(&op_a, &op_a.t());
                    let mut c2 = c0.clone();
                    unsafe {
                        dsyr2k_(
                            &ch(uplo),
                            &ch(trans),
                            &ni,
                            &ki,
                            &alpha,
                            a.data.as_ptr(),
                            &a.ldi(),
                            b.data.as_ptr(),
                            &b.ldi(),
                            &beta,
                            c2.data.as_mut_ptr(),
                            &c2.ldi(),
                        );
                    }
                    let abt = naive(&op_a, &op_b.t());
                    for j in 0..n {
                        for i in 0..n {
                            let inside = if uplo == b'U' { i <= j } else { i >= j };
                            let want1 = if inside {
                                alpha * aat.at(i, j) + beta * c0.at(i, j)
                            } else {
                                c0.at(i, j)
                            };
                            let want2 = if inside {
                                alpha * (abt.at(i, j) + abt.at(j, i)) + beta * c0.at(i, j)
                            } else {
                                c0.at(i, j)
                            };
                            assert!(
                                (c.at(i, j) - want1).abs() < TOL * k as f64,
                                "dsyrk {uplo} {trans} n={n} k={k}"
                            );
                            assert!(
                                (c2.at(i, j) - want2).abs() < TOL * k as f64,
                                "dsyr2k {uplo} {trans} n={n} k={k}"
                            );
                        }
                    }
                    assert!(c.padding_intact() && c2.padding_intact());
                }
            }
        }
    }
}

#[test]
fn dpotrf_factors_and_dpotrs_solves() {
    let mut rng = rng();
    for &n in &SIZES {
        for uplo in [b'U', b'L'] {
            let a = spd(&mut rng, n, 2);
            let mut f = a.clone();
            let mut info = 99;
            let ni = n as c_int;
            unsafe { dpotrf_(&ch(uplo), &ni, f.data.as_mut_ptr(), &f.ldi(), &mut info) };
            assert_eq!(info, 0);
            // L with L Lᵀ = A (for U, L = Uᵀ).
            let mut l = Col::zeros(n, n);
            for j in 0..n {
                for i in j..n {
                    l.set(i, j, if uplo == b'L' { f.at(i, j) } else { f.at(j, i) });
                }
            }
            let llt = naive(&l, &l.t());
            let mut a_sq = Col::zeros(n, n);
            for j in 0..n {
                for i in 0..n {
                    a_sq.set(i, j, a.at(i, j));
                }
            }
            assert!(
                max_diff(&llt, &a_sq) < TOL * max_abs(&a_sq),
                "L Lᵀ = A, n = {n} {uplo}"
            );
            assert!(f.padding_intact());

            let nrhs = 3;
            let x_true = Col::random(&mut rng, n, nrhs, 0);
            let rhs = naive(&a_sq, &x_true);
            let mut b = Col::random(&mut rng, n, nrhs, 1);
            for j in 0..nrhs {
                for i in 0..n {
                    b.set(i, j, rhs.at(i, j));
                }
            }
            unsafe {
                dpotrs_(
                    &ch(uplo),
                    &ni,
                    &(nrhs as c_int),
                    f.data.as_ptr(),
                    &f.ldi(),
                    b.data.as_mut_ptr(),
                    &b.ldi(),
                    &mut info,
                );
            }
            assert_eq!(info, 0);
            let mut x = Col::zeros(n, nrhs);
            for j in 0..nrhs {
                for i in 0..n {
                    x.set(i, j, b.at(i, j));
                }
            }
            assert!(
                max_diff(&naive(&a_sq, &x), &rhs) < 1e-11 * max_abs(&rhs).max(1.0),
                "A X = B, n = {n}"
            );
            assert!(b.padding_intact());
        }
    }
}

#[test]
fn dpotrf_reports_the_first_non_positive_leading_minor() {
    // Leading minors 2, 2*1 - 1 = 1 > 0, then the 3x3 determinant is negative.
    let mut a = vec![2.0, 1.0, 0.0, 1.0, 1.0, 2.0, 0.0, 2.0, 1.0];
    let mut info = 0;
    unsafe { dpotrf_(&ch(b'L'), &3, a.as_mut_ptr(), &3, &mut info) };
    assert_eq!(info, 3);
    let mut b = vec![-1.0];
    unsafe { dpotrf_(&ch(b'U'), &1, b.as_mut_ptr(), &1, &mut info) };
    assert_eq!(info, 1);
    let mut c = vec![f64::NAN, 0.0, 0.0, 1.0];
    unsafe { dpotrf_(&ch(b'L'), &2, c.as_mut_ptr(), &2, &mut info) };
    assert_eq!(info, 1);
}

/// A V = V Λ, Vᵀ V = I and ascending eigenvalues, for both triangles and both jobs.
#[test]
fn dsyevr_gives_an_orthonormal_eigen_decomposition() {
    let mut rng = rng();
    for &n in &SIZES {
        for uplo in [b'U', b'L'] {
            let full = symmetric(&mut rng, n, 1);
            // Only the `uplo` triangle is referenced: poison the other one.
            let mut a = full.clone();
            for j in 0..n {
                for i in 0..n {
                    if (uplo == b'U' && i > j) || (uplo == b'L' && i < j) {
                        a.set(i, j, f64::NAN);
                    }
                }
            }
            let ni = n as c_int;
            let (mut m, mut info) = (0, 0);
            let mut w = vec![0.0; n];
            let mut z = Col::zeros(n, n);
            let mut isuppz = vec![0; 2 * n];
            // Workspace query, as Clarabel makes it.
            let (mut work, mut iwork) = (vec![0.0; 1], vec![0; 1]);
            unsafe {
                dsyevr_(
                    &ch(b'V'),
                    &ch(b'A'),
                    &ch(uplo),
                    &ni,
                    a.data.as_mut_ptr(),
                    &a.ldi(),
                    &0.0,
                    &0.0,
                    &0,
                    &0,
                    &-1.0,
                    &mut m,
                    w.as_mut_ptr(),
                    z.data.as_mut_ptr(),
                    &z.ldi(),
                    isuppz.as_mut_ptr(),
                    work.as_mut_ptr(),
                    &-1,
                    iwork.as_mut_ptr(),
                    &-1,
                    &mut info,
                );
            }
            assert_eq!(info, 0);
            assert_eq!(work[0], (26 * n) as f64);
            assert_eq!(iwork[0], (10 * n) as c_int);
            let (lwork, liwork) = (work[0] as c_int, iwork[0]);
            work.resize(lwork as usize, 0.0);
            iwork.resize(liwork as usize, 0);
            for jobz in [b'V', b'N'] {
                let mut a_call = a.clone();
                let mut w2 = vec![0.0; n];
                unsafe {
                    dsyevr_(
                        &ch(jobz),
                        &ch(b'A'),
                        &ch(uplo),
                        &ni,
                        a_call.data.as_mut_ptr(),
                        &a.ldi(),
                        &0.0,
                        &0.0,
                        &0,
                        &0,
                        &-1.0,
                        &mut m,
                        w2.as_mut_ptr(),
                        z.data.as_mut_ptr(),
                        &z.ldi(),
                        isuppz.as_mut_ptr(),
                        work.as_mut_ptr(),
                        &lwork,
                        iwork.as_mut_ptr(),
                        &liwork,
                        &mut info,
                    );
                }
                assert_eq!((info, m), (0, ni));
                assert!(w2.windows(2).all(|p| p[0] <= p[1]), "ascending");
                if jobz == b'N' {
                    for (x, y) in w.iter().zip(&w2) {
                        assert!(
                            (x - y).abs() < TOL * n as f64,
                            "same eigenvalues with and without vectors: {x} {y} n={n}"
                        );
                    }
                    continue;
                }
                w.copy_from_slice(&w2);
                let mut a_sq = Col::zeros(n, n);
                for j in 0..n {
                    for i in 0..n {
                        a_sq.set(i, j, full.at(i, j));
                    }
                }
                let av = naive(&a_sq, &z);
                let mut vl = z.clone();
                for j in 0..n {
                    for i in 0..n {
                        vl.set(i, j, z.at(i, j) * w[j]);
                    }
                }
                assert!(
                    max_diff(&av, &vl) < TOL * n as f64,
                    "A V = V Λ, n = {n} {uplo}"
                );
                let vtv = naive(&z.t(), &z);
                let mut eye = Col::zeros(n, n);
                (0..n).for_each(|i| eye.set(i, i, 1.0));
                assert!(max_diff(&vtv, &eye) < TOL * n as f64, "Vᵀ V = I, n = {n}");
                assert!(isuppz.chunks(2).all(|s| s == [1, ni]));
            }
        }
    }
}

/// U Σ Vᵀ = A with orthonormal U and V, for tall, wide and square matrices.
#[test]
fn dgesdd_and_dgesvd_reconstruct_the_matrix() {
    let mut rng = rng();
    for &(m, n) in &[(1, 1), (3, 3), (6, 6), (4, 7), (9, 3), (40, 12), (12, 40)] {
        let mn = m.min(n);
        let a0 = Col::random(&mut rng, m, n, 1);
        for routine in ["gesdd", "gesvd"] {
            let mut a = a0.clone();
            let (mi, ni) = (m as c_int, n as c_int);
            let mut s = vec![0.0; mn];
            let mut u = Col::zeros(m, mn);
            let mut vt = Col::zeros(mn, n);
            let mut iwork = vec![0; 8 * mn];
            let mut work = vec![0.0; 1];
            let mut info = 0;
            let call = |a: &mut Col,
                        s: &mut [f64],
                        u: &mut Col,
                        vt: &mut Col,
                        work: &mut [f64],
                        lwork: c_int,
                        iwork: &mut [c_int],
                        info: &mut c_int| unsafe {
                if routine == "gesdd" {
                    dgesdd_(
                        &ch(b'S'),
                        &mi,
                        &ni,
                        a.data.as_mut_ptr(),
                        &a.ldi(),
                        s.as_mut_ptr(),
                        u.data.as_mut_ptr(),
                        &u.ldi(),
                        vt.data.as_mut_ptr(),
                        &vt.ldi(),
                        work.as_mut_ptr(),
                        &lwork,
                        iwork.as_mut_ptr(),
                        info,
                    );
                } else {
                    dgesvd_(
                        &ch(b'S'),
                        &ch(b'S'),
                        &mi,
                        &ni,
                        a.data.as_mut_ptr(),
                        &a.ldi(),
                        s.as_mut_ptr(),
                        u.data.as_mut_ptr(),
                        &u.ldi(),
                        vt.data.as_mut_ptr(),
                        &vt.ldi(),
                        work.as_mut_ptr(),
                        &lwork,
                        info,
                    );
                }
            };
            call(
                &mut a, &mut s, &mut u, &mut vt, &mut work, -1, &mut iwork, &mut info,
            );
            assert_eq!(info, 0);
            let want = if routine == "gesdd" {
                4 * mn * mn + 7 * mn
            } else {
                (3 * mn + m.max(n)).max(5 * mn)
            };
            assert_eq!(work[0], want as f64, "{routine} workspace query");
            let lwork = work[0] as c_int;
            work.resize(lwork as usize, 0.0);
            call(
                &mut a, &mut s, &mut u, &mut vt, &mut work, lwork, &mut iwork, &mut info,
            );
            assert_eq!(info, 0);
            assert!(s.windows(2).all(|p| p[0] >= p[1]) && s.iter().all(|&x| x >= 0.0));
            let mut us = u.clone();
            for j in 0..mn {
                for i in 0..m {
                    us.set(i, j, u.at(i, j) * s[j]);
                }
            }
            let mut a_sq = Col::zeros(m, n);
            for j in 0..n {
                for i in 0..m {
                    a_sq.set(i, j, a0.at(i, j));
                }
            }
            assert!(
                max_diff(&naive(&us, &vt), &a_sq) < TOL * mn as f64,
                "{routine} U Σ Vᵀ = A {m}x{n}"
            );
            let mut eye = Col::zeros(mn, mn);
            (0..mn).for_each(|i| eye.set(i, i, 1.0));
            assert!(
                max_diff(&naive(&u.t(), &u), &eye) < TOL * mn as f64,
                "{routine} Uᵀ U = I"
            );
            assert!(
                max_diff(&naive(&vt, &vt.t()), &eye) < TOL * mn as f64,
                "{routine} V Vᵀ = I"
            );
            assert!(a.padding_intact());
        }
    }
}

#[test]
fn illegal_arguments_give_lapacks_info() {
    let mut a = vec![4.0, 1.0, 1.0, 3.0];
    let mut b = vec![1.0, 2.0];
    let mut info = 0;
    let mut check = |expected: c_int, f: &mut dyn FnMut(&mut c_int)| {
        info = 0;
        f(&mut info);
        assert_eq!(info, expected);
    };
    unsafe {
        check(-1, &mut |i| dpotrf_(&ch(b'X'), &2, a.as_mut_ptr(), &2, i));
        check(-2, &mut |i| dpotrf_(&ch(b'L'), &-1, a.as_mut_ptr(), &2, i));
        check(-4, &mut |i| dpotrf_(&ch(b'L'), &2, a.as_mut_ptr(), &1, i));
        check(-1, &mut |i| {
            dpotrs_(&ch(b'Q'), &2, &1, a.as_ptr(), &2, b.as_mut_ptr(), &2, i)
        });
        check(-3, &mut |i| {
            dpotrs_(&ch(b'L'), &2, &-1, a.as_ptr(), &2, b.as_mut_ptr(), &2, i)
        });
        check(-5, &mut |i| {
            dpotrs_(&ch(b'L'), &2, &1, a.as_ptr(), &1, b.as_mut_ptr(), &2, i)
        });
        check(-7, &mut |i| {
            dpotrs_(&ch(b'U'), &2, &1, a.as_ptr(), &2, b.as_mut_ptr(), &1, i)
        });

        let (mut m, mut w, mut z, mut isuppz) = (0, vec![0.0; 2], vec![0.0; 4], vec![0; 4]);
        let (mut work, mut iwork) = (vec![0.0; 52], vec![0; 20]);
        let mut syevr = |jobz: u8,
                         range: u8,
                         uplo: u8,
                         n: c_int,
                         lda: c_int,
                         ldz: c_int,
                         lwork: c_int,
                         liwork: c_int,
                         i: &mut c_int| {
            dsyevr_(
                &ch(jobz),
                &ch(range),
                &ch(uplo),
                &n,
                a.as_mut_ptr(),
                &lda,
                &0.0,
                &0.0,
                &0,
                &0,
                &-1.0,
                &mut m,
                w.as_mut_ptr(),
                z.as_mut_ptr(),
                &ldz,
                isuppz.as_mut_ptr(),
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &liwork,
                i,
            )
        };
        check(-1, &mut |i| syevr(b'X', b'A', b'U', 2, 2, 2, 52, 20, i));
        check(-2, &mut |i| syevr(b'V', b'I', b'U', 2, 2, 2, 52, 20, i)); // range I: not implemented
        check(-2, &mut |i| syevr(b'V', b'V', b'U', 2, 2, 2, 52, 20, i)); // range V: not implemented
        check(-3, &mut |i| syevr(b'V', b'A', b'X', 2, 2, 2, 52, 20, i));
        check(-4, &mut |i| syevr(b'V', b'A', b'U', -1, 2, 2, 52, 20, i));
        check(-6, &mut |i| syevr(b'V', b'A', b'U', 2, 1, 2, 52, 20, i));
        check(-15, &mut |i| syevr(b'V', b'A', b'U', 2, 2, 1, 52, 20, i));
        check(0, &mut |i| syevr(b'N', b'A', b'U', 2, 2, 1, 52, 20, i)); // ldz = 1 is fine without vectors
        check(-18, &mut |i| syevr(b'V', b'A', b'U', 2, 2, 2, 51, 20, i));
        check(-20, &mut |i| syevr(b'V', b'A', b'U', 2, 2, 2, 52, 19, i));

        let (mut s, mut u, mut vt) = (vec![0.0; 2], vec![0.0; 4], vec![0.0; 4]);
        let mut iw = vec![0; 16];
        let mut gesdd = |jobz: u8,
                         m: c_int,
                         n: c_int,
                         lda: c_int,
                         ldu: c_int,
                         ldvt: c_int,
                         lwork: c_int,
                         i: &mut c_int| {
            dgesdd_(
                &ch(jobz),
                &m,
                &n,
                a.as_mut_ptr(),
                &lda,
                s.as_mut_ptr(),
                u.as_mut_ptr(),
                &ldu,
                vt.as_mut_ptr(),
                &ldvt,
                work.as_mut_ptr(),
                &lwork,
                iw.as_mut_ptr(),
                i,
            )
        };
        check(-1, &mut |i| gesdd(b'A', 2, 2, 2, 2, 2, 52, i)); // jobz A: not implemented
        check(-2, &mut |i| gesdd(b'S', -1, 2, 2, 2, 2, 52, i));
        check(-3, &mut |i| gesdd(b'S', 2, -1, 2, 2, 2, 52, i));
        check(-5, &mut |i| gesdd(b'S', 2, 2, 1, 2, 2, 52, i));
        check(-8, &mut |i| gesdd(b'S', 2, 2, 2, 1, 2, 52, i));
        check(-10, &mut |i| gesdd(b'S', 2, 2, 2, 2, 1, 52, i));
        check(-12, &mut |i| gesdd(b'S', 2, 2, 2, 2, 2, 29, i)); // minimum 4*4 + 14 = 30
        let mut gesvd = |jobu: u8, jobvt: u8, lwork: c_int, i: &mut c_int| {
            dgesvd_(
                &ch(jobu),
                &ch(jobvt),
                &2,
                &2,
                a.as_mut_ptr(),
                &2,
                s.as_mut_ptr(),
                u.as_mut_ptr(),
                &2,
                vt.as_mut_ptr(),
                &2,
                work.as_mut_ptr(),
                &lwork,
                i,
            )
        };
        check(-1, &mut |i| gesvd(b'O', b'S', 52, i));
        check(-2, &mut |i| gesvd(b'S', b'A', 52, i));
        check(-13, &mut |i| gesvd(b'S', b'S', 9, i)); // minimum max(3*2 + 2, 5*2) = 10
        check(0, &mut |i| gesvd(b'N', b'N', 10, i));
    }
}
