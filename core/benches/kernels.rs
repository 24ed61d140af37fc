//! The core's hand-written dense kernels against faer 0.24's allocation-free path (scratch in a
//! preallocated `MemBuffer`, `Par::Seq`), at the orders the code uses. Run with
//!
//! ```text
//! cargo bench -p towsteer-core --features bench-internals --bench kernels
//! ```
//!
//! - `eigenvalues`: `eig::eigenvalues` against `faer::linalg::evd::evd_real` on balanced modal
//!   state matrices of the C1 steered design at 30 m/s, M = 20 (the top of the range): orders
//!   16, 32 and 64 (the scan on K = 8, 16, 32 modes), 48 (the full state matrix at the default
//!   M = 12), 60 (the state matrix of a 30-mode scan) and 80 (the full state matrix at M = 20).
//!   Up to session 12 M reached 30 and the largest order was 120 (BENCHMARKS.md).
//! - `lu`: the split complex LU of the Rayleigh-quotient iterations (`linalg::SplitLu`), its
//!   factorisation and a solve plus an adjoint solve, at the scanning model's order 8 and the
//!   full model's 24.
//!
//! The time response's matrix products and Pade solve were hand-written too and measured here
//! (commit c431236): faer was 6 to 10 times faster for the products and 1.4 to 9 times for the
//! solve at the orders 25..121, and replaced them.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{evd_real, evd_scratch, ComputeEigenvectors};
use faer::{MatRef, Par};
use num_complex::Complex64;
use towsteer_core::bench_internals as kernels;
use towsteer_core::{Design, PlateModel, Settings};

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(30)
}

fn eigen(c: &mut Criterion) {
    let model = PlateModel::new(Settings {
        terms: 20,
        ..Settings::default()
    })
    .unwrap();
    let modal = model
        .modal(&Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83))
        .unwrap();
    let mut g = c.benchmark_group("eigenvalues");
    for k in [8, 16, 24, 30, 32, 40] {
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

/// The complex LU kernels of the Rayleigh-quotient iterations at the scanning model's order (8)
/// and the full model's (24): factorisation, and a solve plus an adjoint solve.
fn lu(c: &mut Criterion) {
    use kernels::SplitLu;
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(99);
    let mut rnd = || rng.random::<f64>() - 0.5;
    let mut g = c.benchmark_group("lu");
    for n in [8, 24] {
        let (ar, ai): (Vec<f64>, Vec<f64>) = (0..n * n).map(|_| (rnd(), rnd())).unzip();
        let (br, bi): (Vec<f64>, Vec<f64>) = (0..n).map(|_| (rnd(), rnd())).unzip();
        let mut lu = SplitLu::new(n);
        g.bench_with_input(BenchmarkId::new("factor", n), &n, |b, _| {
            b.iter(|| {
                let (r, i) = lu.parts_mut(n);
                r.copy_from_slice(&ar);
                i.copy_from_slice(&ai);
                lu.factor(1e-300);
                black_box(&lu);
            })
        });
        let (mut xr, mut xi) = (br.clone(), bi.clone());
        g.bench_with_input(BenchmarkId::new("solve_and_adjoint", n), &n, |b, _| {
            b.iter(|| {
                xr.copy_from_slice(&br);
                xi.copy_from_slice(&bi);
                lu.solve_split(&mut xr, &mut xi);
                lu.solve_adjoint_split(&mut xr, &mut xi);
                black_box((&xr, &xi));
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = config();
    targets = eigen, lu
}
criterion_main!(benches);
