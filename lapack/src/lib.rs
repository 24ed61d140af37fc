//! # towsteer-lapack
//!
//! Clarabel's semidefinite cone calls BLAS and LAPACK through the Fortran ABI (the `blas` and
//! `lapack` crates only declare the symbols). This crate defines the eight double-precision
//! routines it references, in pure Rust on top of faer, so that the workspace links no system
//! library (docs/build.md):
//!
//! | routine | what Clarabel uses it for | arguments implemented |
//! | --- | --- | --- |
//! | [`dgemm_`] | dense products | `transa`, `transb` in `N`, `T`, `C` |
//! | [`dsyrk_`] | C = alpha A Aᵀ + beta C | `uplo` `U`/`L`, `trans` `N`/`T`/`C` |
//! | [`dsyr2k_`] | C = alpha (A Bᵀ + B Aᵀ) + beta C | `uplo` `U`/`L`, `trans` `N`/`T`/`C` |
//! | [`dpotrf_`] | Cholesky factor of a PSD block | `uplo` `U`/`L` |
//! | [`dpotrs_`] | solves with that factor | `uplo` `U`/`L` |
//! | [`dsyevr_`] | eigen decomposition for the cone projection | `jobz` `N`/`V`, `range` `A`, `uplo` `U`/`L` |
//! | [`dgesdd_`] | economy SVD (divide and conquer) | `jobz` `N`/`S` |
//! | [`dgesvd_`] | economy SVD (QR) | `jobu`, `jobvt` in `N`/`S` |
//!
//! Storage is column-major with leading dimensions, as in the reference implementation. Every
//! argument is checked in LAPACK's order: an illegal or unsupported one sets `info = -i` (i the
//! argument's position); the BLAS routines, which have no `info`, report it on standard error
//! the way OpenBLAS's `xerbla` does and leave their output untouched. `lwork = -1` (and
//! `liwork = -1`) are workspace queries answered in `work[0]` (`iwork[0]`) with the reference
//! implementation's minimum sizes; a smaller workspace is rejected. The computations themselves
//! use faer (eigen decomposition, SVD, products) sequentially, with their own memory: the
//! workspace arguments are only checked, never read.
//!
//! Call [`link`] once from the crate that uses Clarabel: it references every symbol, so that the
//! linker takes them from this crate whatever the order of the libraries on its command line.
#![warn(missing_docs)]
#![allow(clippy::too_many_arguments)]
// The exported functions take LAPACK's argument list as it is; each one documents its safety
// contract in the module it lives in.
#![allow(clippy::missing_safety_doc)]

mod args;
mod blas3;
mod cholesky;
mod eigen;
mod svd;

pub use blas3::{dgemm_, dsyr2k_, dsyrk_};
pub use cholesky::{dpotrf_, dpotrs_};
pub use eigen::dsyevr_;
pub use svd::{dgesdd_, dgesvd_};

/// References every exported routine, so that a binary that links Clarabel takes the symbols
/// from this crate. Costs nothing at run time.
pub fn link() {
    let table: [*const (); 8] = [
        dgemm_ as *const (),
        dsyrk_ as *const (),
        dsyr2k_ as *const (),
        dpotrf_ as *const (),
        dpotrs_ as *const (),
        dsyevr_ as *const (),
        dgesdd_ as *const (),
        dgesvd_ as *const (),
    ];
    std::hint::black_box(table);
}
