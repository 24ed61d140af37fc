//! Speed of the core: one full evaluation (stiffness assembly, modal form, flutter and
//! divergence) of the C1 steered design at the default setting, and batch throughput in
//! designs per second on 1 and 2 threads.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use std::hint::black_box;
use towsteer_core::{Design, PlateModel, Settings};

fn evaluate(c: &mut Criterion) {
    let model = PlateModel::new(Settings::default()).unwrap();
    let c1 = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    let mut g = c.benchmark_group("evaluate");
    g.bench_function("c1_steered", |b| {
        b.iter(|| black_box(model.analyse(black_box(&c1)).unwrap()))
    });
    g.bench_function("c1_baseline", |b| {
        b.iter(|| black_box(model.analyse(&Design::c1()).unwrap()))
    });
    g.bench_function("hump_case", |b| {
        let d = Design::new(vec![0.0, -45.0, 45.0], -11.062, 61.581);
        b.iter(|| black_box(model.analyse(&d).unwrap()))
    });
    g.bench_function("modal_form_only", |b| {
        b.iter(|| black_box(model.modal(&c1).unwrap()))
    });
    g.finish();
}

fn batch(c: &mut Criterion) {
    let model = PlateModel::new(Settings::default()).unwrap();
    // A deterministic spread of steered designs over the paper's design space.
    let designs: Vec<Design> = (0..64)
        .map(|i| {
            let t0 = -60.0 + 120.0 * ((i * 37) % 64) as f64 / 63.0;
            let t1 = -60.0 + 140.0 * ((i * 11) % 64) as f64 / 63.0;
            let layup = if i % 2 == 0 {
                vec![0.0, -45.0, 45.0]
            } else {
                vec![-45.0, 45.0, 45.0]
            };
            Design::new(layup, t0, t1)
        })
        .collect();
    let mut g = c.benchmark_group("batch");
    g.throughput(Throughput::Elements(designs.len() as u64));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_with_input(BenchmarkId::new("designs", threads), &threads, |b, _| {
            b.iter(|| {
                pool.install(|| {
                    let r: Vec<_> = designs
                        .par_iter()
                        .map(|d| model.analyse(d).unwrap())
                        .collect();
                    black_box(r)
                })
            })
        });
    }
    g.finish();
}

/// The small dense eigen solver against faer's on balanced modal state matrices of the default
/// model (16 states: the 8-mode scanning model; 48: the full model).
fn eigen(c: &mut Criterion) {
    use num_complex::Complex64;
    use towsteer_core::eig::{eigenvalues, EigWorkspace};
    let model = PlateModel::new(Settings::default()).unwrap();
    let modal = model
        .modal(&Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83))
        .unwrap();
    let mut g = c.benchmark_group("eigenvalues");
    for k in [8, 24] {
        let s = modal.state_matrix(30.0, k);
        let n = 2 * k;
        let a: Vec<f64> = (0..n * n).map(|i| s[(i / n, i % n)]).collect();
        let mut ws = EigWorkspace::new(n);
        let mut buf = vec![0.0; n * n];
        let mut out = vec![Complex64::new(0.0, 0.0); n];
        g.bench_with_input(BenchmarkId::new("towsteer", n), &n, |b, _| {
            b.iter(|| {
                buf.copy_from_slice(&a);
                eigenvalues(&mut buf, n, &mut out, &mut ws).unwrap();
                black_box(&out);
            })
        });
        g.bench_with_input(BenchmarkId::new("faer", n), &n, |b, _| {
            b.iter(|| black_box(s.eigenvalues().unwrap()))
        });
    }
    g.finish();
}

/// The complex LU kernels of the Rayleigh-quotient iterations at the scanning model's order (8)
/// and the full model's (24): factorisation, and a solve plus an adjoint solve.
fn kernels(c: &mut Criterion) {
    use rand::{Rng, SeedableRng};
    use towsteer_core::linalg::SplitLu;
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

criterion_group!(benches, evaluate, batch, eigen, kernels);
criterion_main!(benches);
