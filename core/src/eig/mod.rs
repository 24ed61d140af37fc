//! Allocation-free eigenvalues of small dense real nonsymmetric matrices.
//!
//! General-purpose dense eigensolvers carry a large fixed overhead (allocation,
//! blocking, parallelism dispatch) that dominates for the small state matrices
//! of the aeroelastic model (order 16..120). This module implements the classic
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
//!
//! faer's general eigen solver was measured against this one on its allocation-free path
//! (`evd_real` with a preallocated `MemBuffer`, `Par::Seq`) on the balanced modal state
//! matrices of the C1 steered design at 30 m/s (`core/benches/kernels.rs`, medians on the
//! shared 2-vCPU machine, back to back): order 16 (the 8-mode scan) 18.7 us here against
//! 46.9 us, 32 (16 modes) 87 against 231, 48 (the full model at M = 12) 218 against 332, 60
//! (30 modes, the divergence problem at M = 30) 228 against 564, 64 (32 modes) 516 against
//! 847, 120 (the full model at M = 30) 1,300 against 2,738: 1.5 to 2.7 times faster at every
//! order, so it stays.
//!
//! Files: this one holds the entry point and its workspace, `balance.rs` the balancing,
//! `hessenberg.rs` the Householder reflectors and the Hessenberg reduction, `qr.rs` the
//! Francis QR iteration and the 2x2 standardisation.

use num_complex::Complex64;

mod balance;
mod hessenberg;
mod qr;
#[cfg(test)]
mod tests;

use balance::balance;
use hessenberg::hessenberg;
use qr::{hqr, lanv2};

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
        n <= ws.capacity(),
        "eigenvalues: matrix order {n} exceeds workspace capacity {}",
        ws.capacity()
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
