//! Speed of the core: one full evaluation (stiffness assembly, modal form, flutter and
//! divergence) of the C1 steered design at the default setting, and batch throughput in
//! designs per second on 1 and 2 threads; the C1 steered evaluation with the unsteady model. Run with `cargo bench -p towsteer-core --bench core`;
//! the internal kernels against faer are in `kernels.rs`. The group `margins` compares the
//! analysis with its flutter margins to the analysis alone (issue 29); `chordwise` the analysis
//! with N = 2 to 8 chordwise terms (issue 34).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use std::hint::black_box;
use towsteer_core::{Aerodynamics, Design, PlateModel, Settings};

fn evaluate(c: &mut Criterion) {
    let model = PlateModel::new(Settings::default()).unwrap();
    let unsteady = PlateModel::new(Settings {
        aero: Aerodynamics::Unsteady,
        ..Settings::default()
    })
    .unwrap();
    let c1 = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    let mut g = c.benchmark_group("evaluate");
    g.bench_function("c1_steered", |b| {
        b.iter(|| black_box(model.analyse(black_box(&c1)).unwrap()))
    });
    // The same evaluation with the unsteady (finite-state Theodorsen) model, issue 15: the
    // ratio to c1_steered goes in BENCHMARKS.md.
    g.bench_function("c1_steered_unsteady", |b| {
        b.iter(|| black_box(unsteady.analyse(black_box(&c1)).unwrap()))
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

/// Issue 29: the analysis with its flutter margins against the analysis alone, on the paper's
/// steered C1 and on the hump case at M = 10, 12 and 20 (the ratios go in BENCHMARKS.md).
fn margins(c: &mut Criterion) {
    let mut g = c.benchmark_group("margins");
    let designs = [
        (
            "c1_steered",
            Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83),
        ),
        (
            "hump_case",
            Design::new(vec![0.0, -45.0, 45.0], -11.062, 61.581),
        ),
    ];
    for terms in [10, 12, 20] {
        let model = PlateModel::new(Settings {
            terms,
            ..Settings::default()
        })
        .unwrap();
        for (name, d) in &designs {
            g.bench_with_input(
                BenchmarkId::new(format!("{name}_analyse"), terms),
                d,
                |b, d| b.iter(|| black_box(model.analyse(black_box(d)).unwrap())),
            );
            g.bench_with_input(
                BenchmarkId::new(format!("{name}_with_margins"), terms),
                d,
                |b, d| b.iter(|| black_box(model.analyse_with_margins(black_box(d)).unwrap())),
            );
        }
    }
    g.finish();
}

/// Chordwise bending (issue 34, docs/model.md section 15): one analysis of C1 at the paper's
/// optimum at M = 12 with N = 2 (the paper's plate), 4, 6 and 8 (converged) chordwise terms,
/// and with its margins at N = 2 and 8; the ratio to N = 2 goes in BENCHMARKS.md.
fn chordwise(c: &mut Criterion) {
    let mut g = c.benchmark_group("chordwise");
    let c1 = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    for chord_terms in [2, 4, 6, 8] {
        let model = PlateModel::new(Settings {
            chord_terms,
            ..Settings::default()
        })
        .unwrap();
        g.bench_with_input(
            BenchmarkId::new("c1_steered_analyse", chord_terms),
            &c1,
            |b, d| b.iter(|| black_box(model.analyse(black_box(d)).unwrap())),
        );
        if chord_terms == 2 || chord_terms == 8 {
            g.bench_with_input(
                BenchmarkId::new("c1_steered_with_margins", chord_terms),
                &c1,
                |b, d| b.iter(|| black_box(model.analyse_with_margins(black_box(d)).unwrap())),
            );
        }
    }
    g.finish();
}

criterion_group!(benches, evaluate, batch, margins, chordwise);
criterion_main!(benches);
