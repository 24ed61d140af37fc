//! Argument decoding shared by the routines: option characters, dimensions, column-major views.

use faer::Mat;
use std::ffi::c_char;

/// The option character at `p`, upper-cased (LAPACK's `lsame` is case-insensitive).
///
/// # Safety
/// `p` points to a readable byte.
pub(crate) unsafe fn opt(p: *const c_char) -> u8 {
    (*p as u8).to_ascii_uppercase()
}

/// Whether a `trans` character asks for the transpose (`T`, or `C` which is the same for real
/// matrices). `None` for an illegal character.
pub(crate) fn transposed(c: u8) -> Option<bool> {
    match c {
        b'N' => Some(false),
        b'T' | b'C' => Some(true),
        _ => None,
    }
}

/// Whether an `uplo` character names the upper triangle. `None` for an illegal character.
pub(crate) fn upper(c: u8) -> Option<bool> {
    match c {
        b'U' => Some(true),
        b'L' => Some(false),
        _ => None,
    }
}

/// Reports an illegal argument of a BLAS routine as OpenBLAS's `xerbla` does.
pub(crate) fn xerbla(name: &str, position: i32) {
    eprintln!(
        " ** On entry to {name:<6} parameter number {position:2} had an illegal value (towsteer-lapack)"
    );
}

/// Copies the `rows x cols` column-major matrix at `a` (leading dimension `ld`) into a faer matrix.
///
/// # Safety
/// `a` points to at least `ld * (cols - 1) + rows` readable values when `rows, cols > 0`.
pub(crate) unsafe fn load(a: *const f64, rows: usize, cols: usize, ld: usize) -> Mat<f64> {
    Mat::from_fn(rows, cols, |i, j| *a.add(i + j * ld))
}

/// Writes a faer matrix into the column-major storage at `a` (leading dimension `ld`).
///
/// # Safety
/// `a` points to at least `ld * (cols - 1) + rows` writable values when `rows, cols > 0`.
pub(crate) unsafe fn store(m: faer::MatRef<'_, f64>, a: *mut f64, ld: usize) {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            *a.add(i + j * ld) = m[(i, j)];
        }
    }
}

/// The full symmetric matrix whose `upper` (or lower) triangle is stored at `a`.
///
/// # Safety
/// As [`load`] for an `n x n` matrix.
pub(crate) unsafe fn load_symmetric(a: *const f64, n: usize, ld: usize, upper: bool) -> Mat<f64> {
    Mat::from_fn(n, n, |i, j| {
        let (r, c) = if (i <= j) == upper { (i, j) } else { (j, i) };
        *a.add(r + c * ld)
    })
}

/// Writes a workspace size into `work[0]` as LAPACK's queries do.
///
/// # Safety
/// `work` points to a writable value.
pub(crate) unsafe fn answer_query(work: *mut f64, size: usize) {
    *work = size as f64;
}
