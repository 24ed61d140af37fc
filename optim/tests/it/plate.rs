//! Optimisation of the paper's plates (docs/model.md section 8 references).

use std::sync::Arc;

use towsteer_core::{Design, PlateModel, Settings};
use towsteer_optim::de::{self, Checkpointing, DeOptions};
use towsteer_optim::study::{Context, OptimumStudy};
use towsteer_optim::{DesignProblem, DesignSpace, RayonEvaluator};
use towsteer_plugin_api::builtin::InstabilitySpeed;
use towsteer_plugin_api::{Objective, Registry};

fn model() -> PlateModel {
    PlateModel::new(Settings::default()).unwrap()
}

/// Issue 6, item 1: at the paper's budget (20 x 20) differential evolution reaches at least the
/// converged speeds of the paper's optima (docs/model.md section 8: C1 steered 40.543 m/s at
/// -13.84/62.83, C2 steered 43.192 m/s at -12.0/13.69).
#[test]
fn paper_budget_reaches_the_papers_optima() {
    let evaluator = RayonEvaluator::new(model());
    let strategies = Registry::with_builtins();
    let ctx = Context::new(&evaluator, &strategies);
    for (layup, paper) in [
        (vec![0.0, -45.0, 45.0], 40.543),
        (vec![-45.0, 45.0, 45.0], 43.192),
    ] {
        let best = OptimumStudy::new(Design::new(layup.clone(), 0.0, 0.0))
            .run(&ctx)
            .unwrap();
        println!("{layup:?}: {best:?}");
        assert_eq!(best.evaluations, 20 * 21);
        assert!(
            best.instability_speed >= paper - 1e-3,
            "{layup:?}: {} < {paper}",
            best.instability_speed
        );
    }
}

fn c1_problem(evaluator: &RayonEvaluator) -> DesignProblem<'_> {
    DesignProblem::new(
        DesignSpace::tow_angles(Design::c1()),
        evaluator,
        vec![Arc::new(InstabilitySpeed) as Arc<dyn Objective>],
        vec![],
    )
    .unwrap()
}

fn small() -> DeOptions {
    DeOptions {
        population: 8,
        generations: 6,
        jde: true,
        seed: 42,
        ..DeOptions::default()
    }
}

/// Issue 6, item 4: the same seed gives the same result, bit for bit, on 1 and 2 threads.
#[test]
fn same_seed_same_result_on_one_and_two_threads() {
    let ev = RayonEvaluator::new(model());
    let p = c1_problem(&ev);
    let run_on = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| de::run(&p, &small(), None, &mut |_, _, _| true).unwrap())
    };
    let (a, b) = (run_on(1), run_on(2));
    assert_eq!(a, b);
    // And another seed gives another run.
    let other = de::run(
        &p,
        &DeOptions {
            seed: 43,
            ..small()
        },
        None,
        &mut |_, _, _| true,
    )
    .unwrap();
    assert_ne!(a.history, other.history);
}

/// Issue 6, item 4: a run interrupted after generation 2 and resumed from its checkpoint ends
/// with exactly the result of an uninterrupted run.
#[test]
fn interrupted_and_resumed_run_equals_uninterrupted_run() {
    let ev = RayonEvaluator::new(model());
    let p = c1_problem(&ev);
    let dir = std::env::temp_dir().join(format!("towsteer-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("de.json");
    let _ = std::fs::remove_file(&path);
    let ck = Checkpointing {
        path: &path,
        resume: true,
        fingerprint: "c1 t0/t1",
    };
    let whole = de::run(&p, &small(), None, &mut |_, _, _| true).unwrap();

    let stopped = de::run(&p, &small(), Some(ck), &mut |done, _, _| done < 2).unwrap();
    assert!(!stopped.finished);
    assert_eq!(stopped.generations, 2);
    let resumed = de::run(&p, &small(), Some(ck), &mut |_, _, _| true).unwrap();
    assert!(resumed.finished);
    assert_eq!(resumed, whole);

    // A checkpoint of another problem or other options is refused, by name.
    let other = Checkpointing {
        fingerprint: "c2 t0/t1",
        ..ck
    };
    let e = de::run(&p, &small(), Some(other), &mut |_, _, _| true)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("de.json") && e.contains("other options or another problem"),
        "{e}"
    );
    let e = de::run(
        &p,
        &DeOptions { seed: 1, ..small() },
        Some(ck),
        &mut |_, _, _| true,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("other options"), "{e}");
    // No temporary file is left next to the checkpoint.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("de.json")]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 15, item 5: a study runs under the unsteady model through its evaluator. The C1
/// baseline flutters at 36.784 m/s under it (docs/model.md section 12), the optimum's report
/// carries the unsteady model's flutter margins (those of `PlateModel::margins`), and
/// a hump-margin bound is evaluated on that model.
#[test]
fn studies_run_under_the_unsteady_model() {
    use towsteer_core::Aerodynamics;
    use towsteer_optim::study::Search;
    use towsteer_optim::BatchEvaluator;

    let unsteady = || {
        PlateModel::new(Settings {
            aero: Aerodynamics::Unsteady,
            ..Settings::default()
        })
        .unwrap()
    };
    let evaluator = RayonEvaluator::new(unsteady());
    assert_eq!(evaluator.settings().aero, Aerodynamics::Unsteady);
    let s = evaluator.evaluate(&[Design::c1()]).remove(0).unwrap();
    assert!((s.flutter_speed - 36.784).abs() < 1e-3, "{s:?}");
    let strategies = Registry::with_builtins();
    let ctx = Context::new(&evaluator, &strategies);
    let study = OptimumStudy {
        de: DeOptions {
            population: 6,
            generations: 1,
            ..DeOptions::default()
        },
        ..OptimumStudy::new(Design::c1())
    };
    let r = study.run(&ctx).unwrap();
    let check = unsteady()
        .analyse(&Design::new(r.layup.clone(), r.t0, r.t1))
        .unwrap();
    assert_eq!(check.instability_speed(), Some(r.instability_speed));
    let d = Design::new(r.layup.clone(), r.t0, r.t1);
    let m = unsteady().margins(&d, &check).unwrap();
    assert_eq!(r.margins.speeds_at_damping, m.speeds_at_damping);
    assert_eq!(r.margins.hump_margin, m.hump);
    // A hump-margin bound under the unsteady model: every reported design meets it.
    let bound = OptimumStudy {
        search: Search {
            min_hump_margin: Some(0.015),
            ..Search::default()
        },
        ..study
    };
    match bound.run(&ctx) {
        Ok(b) => assert!(
            b.margins
                .hump_margin
                .is_none_or(|h| h.damping_ratio >= 0.015),
            "{b:?}"
        ),
        Err(e) => assert!(e.to_string().contains("min-hump-margin"), "{e}"),
    }
}
