//! Speed of the optimisation layer: one robust evaluation (a design and its N = 100
//! Latin-hypercube perturbations) on 1 and 2 threads, and one deterministic optimum at the
//! paper's budget (differential evolution, 20 x 20). The whole `towsteer reproduce` is timed
//! by the command itself (its report's "Cost" table); see BENCHMARKS.md.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use towsteer_core::{Design, PlateModel, Settings};
use towsteer_optim::robust::{perturbations, RobustOptions};
use towsteer_optim::study::{Context, OptimumStudy};
use towsteer_optim::{DesignProblem, DesignSpace, Problem, RayonEvaluator};
use towsteer_plugin_api::Registry;

fn robust(c: &mut Criterion) {
    let reg = Registry::with_builtins();
    let model = PlateModel::new(Settings::default()).unwrap();
    let evaluator = RayonEvaluator::new(model);
    let sampler = reg.sampler("lhs", &[]).unwrap();
    let p = perturbations(sampler.as_ref(), &RobustOptions::default()).unwrap();
    let objectives = vec![
        reg.objective("mean-effective", &[]).unwrap(),
        reg.objective("variation", &[]).unwrap(),
    ];
    let problem = DesignProblem::new(
        DesignSpace::tow_angles(Design::c1()),
        &evaluator,
        objectives.into_iter().map(|o| o as Arc<_>).collect(),
        p,
    )
    .unwrap();
    // The paper's robust C1 design.
    let x = vec![vec![-2.005, 35.53]];
    let mut g = c.benchmark_group("robust_evaluation_n100");
    g.throughput(Throughput::Elements(101));
    g.sample_size(20);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_with_input(BenchmarkId::new("threads", threads), &x, |b, x| {
            b.iter(|| pool.install(|| black_box(problem.evaluate(x).unwrap())))
        });
    }
    g.finish();
}

fn deterministic(c: &mut Criterion) {
    let evaluator = RayonEvaluator::new(PlateModel::new(Settings::default()).unwrap());
    let strategies = Registry::with_builtins();
    let ctx = Context::new(&evaluator, &strategies);
    let study = OptimumStudy::new(Design::c1());
    let mut g = c.benchmark_group("de_20x20");
    g.sample_size(10);
    g.throughput(Throughput::Elements(420));
    g.bench_function("c1", |b| b.iter(|| black_box(study.run(&ctx).unwrap())));
    g.finish();
}

criterion_group!(benches, robust, deterministic);
criterion_main!(benches);
