//! Economy singular value decompositions: `dgesdd_` and `dgesvd_`.
//!
//! Both compute `A = U Σ Vᵀ` for an `m x n` matrix with `min(m, n)` singular values in
//! nonincreasing order; LAPACK distinguishes them by algorithm (divide and conquer or QR), here
//! both use faer's SVD, which returns the same factors to working precision.
//!
//! # Safety (both)
//! Every pointer argument points to a value (or array) of the size the reference LAPACK
//! documents for the given dimensions, leading dimensions and workspace length.

use crate::args::{answer_query, load, opt, store};
use faer::Mat;
use std::ffi::{c_char, c_int};

/// Minimum `lwork` of the reference `dgesdd`: `3 mn + max(mx, 7 mn)` for `jobz = N`,
/// `4 mn² + 7 mn` for `jobz = S` (mn = min(m, n), mx = max(m, n)).
pub(crate) fn gesdd_workspace(m: usize, n: usize, vectors: bool) -> usize {
    let (mn, mx) = (m.min(n), m.max(n));
    let size = if vectors {
        4 * mn * mn + 7 * mn
    } else {
        3 * mn + mx.max(7 * mn)
    };
    size.max(1)
}

/// Minimum `lwork` of the reference `dgesvd`: `max(1, 3 mn + mx, 5 mn)`.
pub(crate) fn gesvd_workspace(m: usize, n: usize) -> usize {
    let (mn, mx) = (m.min(n), m.max(n));
    (3 * mn + mx).max(5 * mn).max(1)
}

/// SVD by divide and conquer (in LAPACK). Implemented: `jobz = N` (singular values only) and
/// `jobz = S` (the first min(m, n) columns of U and rows of Vᵀ); `A` and `O` give `info = -1`.
/// `lwork = -1` is a workspace query; `iwork` is not referenced. `info > 0`: no convergence.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn dgesdd_(
    jobz: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    _iwork: *mut c_int,
    info: *mut c_int,
) {
    let vectors = match opt(jobz) {
        b'S' => Some(true),
        b'N' => Some(false),
        _ => None,
    };
    let (m, n, lda, ldu, ldvt, lwork) = (*m, *n, *lda, *ldu, *ldvt, *lwork);
    let wants = vectors == Some(true);
    let mn = m.min(n);
    let minimum = gesdd_workspace(m.max(0) as usize, n.max(0) as usize, wants);
    *info = if vectors.is_none() {
        -1
    } else if m < 0 {
        -2
    } else if n < 0 {
        -3
    } else if lda < m.max(1) {
        -5
    } else if ldu < 1 || (wants && ldu < m) {
        -8
    } else if ldvt < 1 || (wants && ldvt < mn) {
        -10
    } else if lwork != -1 && (lwork as i64) < minimum as i64 {
        -12
    } else {
        0
    };
    if *info != 0 {
        return;
    }
    if lwork == -1 {
        return answer_query(work, minimum);
    }
    *info = decompose(
        a,
        m,
        n,
        lda,
        s,
        wants.then_some((u, ldu)),
        wants.then_some((vt, ldvt)),
    );
}

/// SVD by QR iteration (in LAPACK). Implemented: `jobu` and `jobvt` each `N` or `S`; `A` and
/// `O` give `info = -1` / `-2`. `lwork = -1` is a workspace query. `info > 0`: no convergence.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn dgesvd_(
    jobu: *const c_char,
    jobvt: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    info: *mut c_int,
) {
    let job = |c: u8| match c {
        b'S' => Some(true),
        b'N' => Some(false),
        _ => None,
    };
    let (want_u, want_vt) = (job(opt(jobu)), job(opt(jobvt)));
    let (m, n, lda, ldu, ldvt, lwork) = (*m, *n, *lda, *ldu, *ldvt, *lwork);
    let mn = m.min(n);
    let minimum = gesvd_workspace(m.max(0) as usize, n.max(0) as usize);
    *info = if want_u.is_none() {
        -1
    } else if want_vt.is_none() {
        -2
    } else if m < 0 {
        -3
    } else if n < 0 {
        -4
    } else if lda < m.max(1) {
        -6
    } else if ldu < 1 || (want_u == Some(true) && ldu < m) {
        -9
    } else if ldvt < 1 || (want_vt == Some(true) && ldvt < mn) {
        -11
    } else if lwork != -1 && (lwork as i64) < minimum as i64 {
        -13
    } else {
        0
    };
    if *info != 0 {
        return;
    }
    if lwork == -1 {
        return answer_query(work, minimum);
    }
    let u = (want_u == Some(true)).then_some((u, ldu));
    let vt = (want_vt == Some(true)).then_some((vt, ldvt));
    *info = decompose(a, m, n, lda, s, u, vt);
}

/// The economy SVD of the `m x n` matrix at `a` into `s` and, where asked, U and Vᵀ. Returns
/// LAPACK's `info`: 0, or 1 when faer's iteration did not converge.
unsafe fn decompose(
    a: *const f64,
    m: c_int,
    n: c_int,
    lda: c_int,
    s: *mut f64,
    u: Option<(*mut f64, c_int)>,
    vt: Option<(*mut f64, c_int)>,
) -> c_int {
    let (m, n) = (m as usize, n as usize);
    if m == 0 || n == 0 {
        return 0;
    }
    let matrix = load(a, m, n, lda as usize);
    if u.is_none() && vt.is_none() {
        let Ok(values) = matrix.singular_values() else {
            return 1;
        };
        for (i, v) in values.into_iter().enumerate() {
            *s.add(i) = v;
        }
        return 0;
    }
    let Ok(svd) = matrix.thin_svd() else {
        return 1;
    };
    for i in 0..m.min(n) {
        *s.add(i) = svd.S()[i];
    }
    if let Some((u, ldu)) = u {
        store(svd.U(), u, ldu as usize);
    }
    if let Some((vt, ldvt)) = vt {
        let v_transposed: Mat<f64> = svd.V().transpose().to_owned();
        store(v_transposed.as_ref(), vt, ldvt as usize);
    }
    0
}
