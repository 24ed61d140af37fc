//! Cholesky factorisation and solves: `dpotrf_`, `dpotrs_` (unblocked, as LAPACK's `dpotf2`).
//!
//! # Safety (both)
//! Every pointer argument points to a value (or array) of the size the reference LAPACK
//! documents for the given dimensions and leading dimensions.

use crate::args::{opt, upper};
use std::ffi::{c_char, c_int};

/// Factors the symmetric positive definite `n x n` matrix A as `Uᵀ U` (`uplo = U`, U in the
/// upper triangle) or `L Lᵀ` (`uplo = L`). The other triangle is not referenced.
///
/// `info = 0` on success, `-i` for an illegal i-th argument, `k > 0` when the leading minor of
/// order k is not positive definite (the factorisation stops there, as LAPACK's does).
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn dpotrf_(
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    info: *mut c_int,
) {
    let up = upper(opt(uplo));
    let (n, lda) = (*n, *lda);
    *info = if up.is_none() {
        -1
    } else if n < 0 {
        -2
    } else if lda < n.max(1) {
        -4
    } else {
        0
    };
    if *info != 0 || n == 0 {
        return;
    }
    let (n, lda, up) = (n as usize, lda as usize, up == Some(true));
    // Element (i, j) of the lower factor L; for `uplo = U` the factor is U = Lᵀ, stored at (j, i).
    let at = |i: usize, j: usize| {
        if up {
            a.add(j + i * lda)
        } else {
            a.add(i + j * lda)
        }
    };
    for j in 0..n {
        let mut d = *at(j, j);
        for p in 0..j {
            d -= *at(j, p) * *at(j, p);
        }
        // A NaN pivot stops too, as LAPACK's `disnan` test does.
        if d <= 0.0 || d.is_nan() {
            *at(j, j) = d;
            *info = j as c_int + 1;
            return;
        }
        let d = d.sqrt();
        *at(j, j) = d;
        for i in j + 1..n {
            let mut s = *at(i, j);
            for p in 0..j {
                s -= *at(i, p) * *at(j, p);
            }
            *at(i, j) = s / d;
        }
    }
}

/// Solves `A X = B` with the factor of [`dpotrf_`] for `nrhs` right-hand sides, overwriting B
/// (`n x nrhs`, leading dimension `ldb`). `info = 0`, or `-i` for an illegal i-th argument.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn dpotrs_(
    uplo: *const c_char,
    n: *const c_int,
    nrhs: *const c_int,
    a: *const f64,
    lda: *const c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    let up = upper(opt(uplo));
    let (n, nrhs, lda, ldb) = (*n, *nrhs, *lda, *ldb);
    *info = if up.is_none() {
        -1
    } else if n < 0 {
        -2
    } else if nrhs < 0 {
        -3
    } else if lda < n.max(1) {
        -5
    } else if ldb < n.max(1) {
        -7
    } else {
        0
    };
    if *info != 0 || n == 0 || nrhs == 0 {
        return;
    }
    let (n, lda, ldb, up) = (n as usize, lda as usize, ldb as usize, up == Some(true));
    let l = |i: usize, j: usize| {
        if up {
            *a.add(j + i * lda)
        } else {
            *a.add(i + j * lda)
        }
    };
    for r in 0..nrhs as usize {
        let x = b.add(r * ldb);
        // L y = b
        for i in 0..n {
            let mut s = *x.add(i);
            for p in 0..i {
                s -= l(i, p) * *x.add(p);
            }
            *x.add(i) = s / l(i, i);
        }
        // Lᵀ x = y
        for i in (0..n).rev() {
            let mut s = *x.add(i);
            for p in i + 1..n {
                s -= l(p, i) * *x.add(p);
            }
            *x.add(i) = s / l(i, i);
        }
    }
}
