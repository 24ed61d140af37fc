//! The core's hand-written dense kernels against faer 0.24's allocation-free path (scratch in a
//! preallocated `MemBuffer`, `Par::Seq`), at the orders the code uses. Run with
//!
//! ```text
//! cargo bench -p towsteer-core --features bench-internals --bench kernels
//! ```
//!
//! - `eigenvalues`: `eig::eigenvalues` against `faer::linalg::evd::evd_real` on balanced modal
//!   state matrices of the C1 steered design at 30 m/s, M = 30: orders 16, 32 and 64 (the scan
//!   on K = 8, 16, 32 modes), 48 (the full state matrix at the default M = 12), 60 (the
//!   divergence problem and the state matrix of a 30-mode scan) and 120 (the full state matrix
//!   at M = 30).
//! - `expm_matmul`, `expm_solve`: the products and the Pade solve of the time response's matrix
//!   exponential, at the orders of its augmented matrix 4M + 1: 25 (M = 6), 49 (M = 12), 121
//!   (M = 30).

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{evd_real, evd_scratch, ComputeEigenvectors};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use num_complex::Complex64;
use towsteer_core::bench_internals as kernels;
use towsteer_core::{Design, PlateModel, Settings};

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(30)
}

/// A deterministic matrix with entries in [-0.5, 0.5), plus `diagonal` on the diagonal.
fn matrix(n: usize, seed: u64, diagonal: f64) -> Vec<f64> {
    let mut s = seed;
    (0..n * n)
        .map(|i| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let v = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            if i % (n + 1) == 0 {
                v + diagonal
            } else {
                v
            }
        })
        .collect()
}

fn eigen(c: &mut Criterion) {
    let model = PlateModel::new(Settings {
        terms: 30,
        ..Settings::default()
    })
    .unwrap();
    let modal = model
        .modal(&Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83))
        .unwrap();
    let mut g = c.benchmark_group("eigenvalues");
    for k in [8, 16, 24, 30, 32, 60] {
        let s = modal.state_matrix(30.0, k);
        let n = 2 * k;
        let a: Vec<f64> = (0..n * n).map(|i| s[(i / n, i % n)]).collect();
        let mut ws = kernels::EigWorkspace::new(n);
        let mut buf = vec![0.0; n * n];
        let mut out = vec![Complex64::new(0.0, 0.0); n];
        g.bench_with_input(BenchmarkId::new("towsteer", n), &n, |b, _| {
            b.iter(|| {
                buf.copy_from_slice(&a);
                kernels::eigenvalues(&mut buf, n, &mut out, &mut ws).unwrap();
                black_box(&out);
            })
        });
        let no = ComputeEigenvectors::No;
        let mut mem = MemBuffer::new(evd_scratch::<f64>(n, no, no, Par::Seq, Default::default()));
        let (mut re, mut im) = (Diag::<f64>::zeros(n), Diag::<f64>::zeros(n));
        g.bench_with_input(BenchmarkId::new("faer", n), &n, |b, _| {
            b.iter(|| {
                let a = MatRef::from_row_major_slice(&a, n, n);
                let stack = MemStack::new(&mut mem);
                evd_real(
                    a,
                    re.as_mut(),
                    im.as_mut(),
                    None,
                    None,
                    Par::Seq,
                    stack,
                    Default::default(),
                )
                .unwrap();
                black_box((&re, &im));
            })
        });
    }
    g.finish();
}

fn expm_kernels(c: &mut Criterion) {
    let mut g = c.benchmark_group("expm_matmul");
    for n in [25, 49, 121] {
        let (a, b) = (matrix(n, 1, 0.0), matrix(n, 2, 0.0));
        g.bench_with_input(BenchmarkId::new("towsteer", n), &n, |bch, _| {
            bch.iter(|| black_box(kernels::matmul(&a, &b, n)))
        });
        let mut dst = vec![0.0; n * n];
        g.bench_with_input(BenchmarkId::new("faer", n), &n, |bch, _| {
            bch.iter(|| {
                matmul(
                    MatMut::from_row_major_slice_mut(&mut dst, n, n),
                    Accum::Replace,
                    MatRef::from_row_major_slice(&a, n, n),
                    MatRef::from_row_major_slice(&b, n, n),
                    1.0,
                    Par::Seq,
                );
                black_box(&dst);
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("expm_solve");
    for n in [25, 49, 121] {
        let (a, b) = (matrix(n, 3, n as f64), matrix(n, 4, 0.0));
        let mut x = b.clone();
        g.bench_with_input(BenchmarkId::new("towsteer", n), &n, |bch, _| {
            bch.iter(|| {
                x.copy_from_slice(&b);
                kernels::solve_square(a.clone(), &mut x, n).unwrap();
                black_box(&x);
            })
        });
        let mut lu = Mat::<f64>::zeros(n, n);
        let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
        let req = factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default())
            .or(solve::solve_in_place_scratch::<usize, f64>(n, n, Par::Seq));
        let mut mem = MemBuffer::new(req);
        let mut rhs = Mat::<f64>::zeros(n, n);
        g.bench_with_input(BenchmarkId::new("faer", n), &n, |bch, _| {
            bch.iter(|| {
                lu.copy_from(MatRef::from_row_major_slice(&a, n, n));
                rhs.copy_from(MatRef::from_row_major_slice(&b, n, n));
                let (_, p) = factor::lu_in_place(
                    lu.as_mut(),
                    &mut perm,
                    &mut perm_inv,
                    Par::Seq,
                    MemStack::new(&mut mem),
                    Default::default(),
                );
                solve::solve_in_place(
                    lu.as_ref(),
                    lu.as_ref(),
                    p,
                    rhs.as_mut(),
                    Par::Seq,
                    MemStack::new(&mut mem),
                );
                black_box(&rhs);
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = config();
    targets = eigen, expm_kernels
}
criterion_main!(benches);
