//! Symmetric eigen decomposition: `dsyevr_` (all eigenvalues, optionally the eigenvectors).
//!
//! # Safety
//! Every pointer argument points to a value (or array) of the size the reference LAPACK
//! documents for the given dimensions, leading dimensions and workspace lengths.

use crate::args::{answer_query, load_symmetric, opt, store, upper};
use faer::Side;
use std::ffi::{c_char, c_int};

/// Minimum `lwork` and `liwork` of the reference `dsyevr`: `max(1, 26 n)` and `max(1, 10 n)`.
pub(crate) fn workspace(n: usize) -> (usize, usize) {
    ((26 * n).max(1), (10 * n).max(1))
}

/// Eigenvalues (ascending, in `w`) and, for `jobz = V`, orthonormal eigenvectors (the columns of
/// `z`) of the symmetric `n x n` matrix whose `uplo` triangle is in `a`.
///
/// Implemented: `jobz` `N` or `V`; `range = A` (every eigenvalue; `V` and `I` are rejected with
/// `info = -2`); `uplo` `U` or `L`. `vl`, `vu`, `il`, `iu` are not referenced (range `A`), nor
/// is `abstol`: faer's solver converges to working precision. On exit `m = n` and `isuppz` gives
/// each eigenvector's support as the full range 1..n. `lwork = -1` or `liwork = -1` is a
/// workspace query. `info > 0` if the solver did not converge.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn dsyevr_(
    jobz: *const c_char,
    range: *const c_char,
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    _vl: *const f64,
    _vu: *const f64,
    _il: *const c_int,
    _iu: *const c_int,
    _abstol: *const f64,
    m: *mut c_int,
    w: *mut f64,
    z: *mut f64,
    ldz: *const c_int,
    isuppz: *mut c_int,
    work: *mut f64,
    lwork: *const c_int,
    iwork: *mut c_int,
    liwork: *const c_int,
    info: *mut c_int,
) {
    let wantz = match opt(jobz) {
        b'V' => Some(true),
        b'N' => Some(false),
        _ => None,
    };
    let up = upper(opt(uplo));
    let (n, lda, ldz, lwork, liwork) = (*n, *lda, *ldz, *lwork, *liwork);
    let (min_work, min_iwork) = workspace(n.max(0) as usize);
    let query = lwork == -1 || liwork == -1;
    *info = if wantz.is_none() {
        -1
    } else if opt(range) != b'A' {
        -2
    } else if up.is_none() {
        -3
    } else if n < 0 {
        -4
    } else if lda < n.max(1) {
        -6
    } else if ldz < 1 || (wantz == Some(true) && ldz < n) {
        -15
    } else if (lwork as i64) < min_work as i64 && !query {
        -18
    } else if (liwork as i64) < min_iwork as i64 && !query {
        -20
    } else {
        0
    };
    if *info != 0 {
        return;
    }
    if query {
        answer_query(work, min_work);
        *iwork = min_iwork as c_int;
        return;
    }
    *m = 0;
    if n == 0 {
        return;
    }
    let (n, lda, up, wantz) = (
        n as usize,
        lda as usize,
        up == Some(true),
        wantz == Some(true),
    );
    let sym = load_symmetric(a, n, lda, up);
    if wantz {
        let Ok(evd) = sym.self_adjoint_eigen(Side::Lower) else {
            *info = 1;
            return;
        };
        for i in 0..n {
            *w.add(i) = evd.S()[i];
            *isuppz.add(2 * i) = 1;
            *isuppz.add(2 * i + 1) = n as c_int;
        }
        store(evd.U(), z, ldz as usize);
    } else {
        let Ok(values) = sym.self_adjoint_eigenvalues(Side::Lower) else {
            *info = 1;
            return;
        };
        for (i, v) in values.into_iter().enumerate() {
            *w.add(i) = v;
        }
    }
    *m = n as c_int;
}
