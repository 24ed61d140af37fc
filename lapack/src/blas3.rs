//! Level-3 BLAS: `dgemm_`, `dsyrk_`, `dsyr2k_`.
//!
//! # Safety (all three)
//! Every pointer argument points to a value (or array) of the size the reference BLAS
//! documents for the given dimensions and leading dimensions; the arrays do not overlap the
//! output `c`.

use crate::args::{load, opt, transposed, upper, xerbla};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};
use std::ffi::{c_char, c_int};

/// `C = alpha op(A) op(B) + beta C` with `op(A)` of `m x k` and `op(B)` of `k x n`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn dgemm_(
    transa: *const c_char,
    transb: *const c_char,
    m: *const c_int,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    b: *const f64,
    ldb: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    let (ta, tb) = (transposed(opt(transa)), transposed(opt(transb)));
    let (m, n, k, lda, ldb, ldc) = (*m, *n, *k, *lda, *ldb, *ldc);
    let rows_a = if ta == Some(true) { k } else { m };
    let rows_b = if tb == Some(true) { n } else { k };
    let bad = if ta.is_none() {
        1
    } else if tb.is_none() {
        2
    } else if m < 0 {
        3
    } else if n < 0 {
        4
    } else if k < 0 {
        5
    } else if lda < rows_a.max(1) {
        8
    } else if ldb < rows_b.max(1) {
        10
    } else if ldc < m.max(1) {
        13
    } else {
        0
    };
    if bad != 0 {
        return xerbla("DGEMM", bad);
    }
    let (alpha, beta) = (*alpha, *beta);
    let (m, n, k) = (m as usize, n as usize, k as usize);
    if m == 0 || n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
        return;
    }
    let (ta, tb) = (ta == Some(true), tb == Some(true));
    let op_a = if ta {
        load(a, k, m, lda as usize).transpose().to_owned()
    } else {
        load(a, m, k, lda as usize)
    };
    let op_b = if tb {
        load(b, n, k, ldb as usize).transpose().to_owned()
    } else {
        load(b, k, n, ldb as usize)
    };
    let mut product = Mat::<f64>::zeros(m, n);
    if alpha != 0.0 && k != 0 {
        matmul(&mut product, Accum::Replace, &op_a, &op_b, alpha, Par::Seq);
    }
    update(
        c,
        ldc as usize,
        m,
        n,
        beta,
        |i, j| product[(i, j)],
        |_, _| true,
    );
}

/// `C = alpha op(A) op(A)ᵀ + beta C` on the `uplo` triangle of the `n x n` matrix C, with
/// `op(A)` of `n x k` (`trans = N`: A A ᵀ; `T`: Aᵀ A).
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn dsyrk_(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    let (up, tr) = (upper(opt(uplo)), transposed(opt(trans)));
    let (n, k, lda, ldc) = (*n, *k, *lda, *ldc);
    let rows_a = if tr == Some(true) { k } else { n };
    let bad = if up.is_none() {
        1
    } else if tr.is_none() {
        2
    } else if n < 0 {
        3
    } else if k < 0 {
        4
    } else if lda < rows_a.max(1) {
        7
    } else if ldc < n.max(1) {
        10
    } else {
        0
    };
    if bad != 0 {
        return xerbla("DSYRK", bad);
    }
    let (alpha, beta) = (*alpha, *beta);
    let (n, k) = (n as usize, k as usize);
    if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
        return;
    }
    let op_a = operand(a, n, k, lda as usize, tr == Some(true));
    let mut product = Mat::<f64>::zeros(n, n);
    if alpha != 0.0 && k != 0 {
        matmul(
            &mut product,
            Accum::Replace,
            &op_a,
            op_a.transpose(),
            alpha,
            Par::Seq,
        );
    }
    let up = up == Some(true);
    update(
        c,
        ldc as usize,
        n,
        n,
        beta,
        |i, j| product[(i, j)],
        |i, j| if up { i <= j } else { i >= j },
    );
}

/// `C = alpha (op(A) op(B)ᵀ + op(B) op(A)ᵀ) + beta C` on the `uplo` triangle of the `n x n`
/// matrix C, with `op(A)`, `op(B)` of `n x k`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn dsyr2k_(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    b: *const f64,
    ldb: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    let (up, tr) = (upper(opt(uplo)), transposed(opt(trans)));
    let (n, k, lda, ldb, ldc) = (*n, *k, *lda, *ldb, *ldc);
    let rows = if tr == Some(true) { k } else { n };
    let bad = if up.is_none() {
        1
    } else if tr.is_none() {
        2
    } else if n < 0 {
        3
    } else if k < 0 {
        4
    } else if lda < rows.max(1) {
        7
    } else if ldb < rows.max(1) {
        9
    } else if ldc < n.max(1) {
        12
    } else {
        0
    };
    if bad != 0 {
        return xerbla("DSYR2K", bad);
    }
    let (alpha, beta) = (*alpha, *beta);
    let (n, k) = (n as usize, k as usize);
    if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
        return;
    }
    let tr = tr == Some(true);
    let op_a = operand(a, n, k, lda as usize, tr);
    let op_b = operand(b, n, k, ldb as usize, tr);
    let mut product = Mat::<f64>::zeros(n, n);
    if alpha != 0.0 && k != 0 {
        matmul(
            &mut product,
            Accum::Replace,
            &op_a,
            op_b.transpose(),
            alpha,
            Par::Seq,
        );
        matmul(
            &mut product,
            Accum::Add,
            &op_b,
            op_a.transpose(),
            alpha,
            Par::Seq,
        );
    }
    let up = up == Some(true);
    update(
        c,
        ldc as usize,
        n,
        n,
        beta,
        |i, j| product[(i, j)],
        |i, j| if up { i <= j } else { i >= j },
    );
}

/// `op(A)` as an `n x k` matrix: A itself (`n x k` storage) or the transpose of a `k x n` one.
unsafe fn operand(a: *const f64, n: usize, k: usize, lda: usize, transposed: bool) -> Mat<f64> {
    if transposed {
        load(a, k, n, lda).transpose().to_owned()
    } else {
        load(a, n, k, lda)
    }
}

/// `C[i, j] = product(i, j) + beta C[i, j]` where `keep(i, j)`; with `beta = 0` C is not read
/// (BLAS semantics: a NaN there does not propagate).
unsafe fn update(
    c: *mut f64,
    ldc: usize,
    rows: usize,
    cols: usize,
    beta: f64,
    product: impl Fn(usize, usize) -> f64,
    keep: impl Fn(usize, usize) -> bool,
) {
    for j in 0..cols {
        for i in 0..rows {
            if keep(i, j) {
                let cij = c.add(i + j * ldc);
                *cij = if beta == 0.0 {
                    product(i, j)
                } else {
                    product(i, j) + beta * *cij
                };
            }
        }
    }
}
