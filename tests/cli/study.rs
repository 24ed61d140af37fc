//! The study API of `towsteer-optim` and the commands that are its shells: the same study run
//! through the library and through the command line gives the same JSON, byte for byte, the
//! command's with the settings of its run after the report's fields.

use std::process::Command;

use towsteer_cli::settings::{Document, Source};
use towsteer_core::{Design, PlateModel, Settings};
use towsteer_optim::pareto::ParetoOptions;
use towsteer_optim::study::{Context, FrontStudy, OptimumStudy, RobustnessStudy, Sampling};
use towsteer_optim::{DeOptions, RayonEvaluator};
use towsteer_plugin_api::Registry;

/// The command's standard output (it must succeed).
fn cli(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .args(args)
        .env_remove("TOWSTEER_PLUGIN_PATH")
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).expect("UTF-8")
}

/// The report of a study run through the library, as the commands print it: with the settings
/// of the run (the defaults, and the design keys the command line gave) after its fields.
fn library<T: serde::Serialize>(
    flags: &[(&str, serde_json::Value)],
    run: impl FnOnce(&Context<'_>) -> T,
) -> String {
    let evaluator = RayonEvaluator::new(PlateModel::new(Settings::default()).unwrap());
    let strategies = Registry::with_builtins();
    let report = run(&Context::new(&evaluator, &strategies));
    let mut settings = Document::default();
    for (k, v) in flags {
        settings.set(k, v.clone(), Source::Flag);
    }
    let report = serde_json::to_string(&report).unwrap();
    format!(
        "{},\"settings\":{}}}\n",
        report.strip_suffix('}').unwrap(),
        serde_json::to_string(&settings).unwrap()
    )
}

fn c1_layup() -> (&'static str, serde_json::Value) {
    ("layup", serde_json::json!([0.0, -45.0, 45.0]))
}

fn c1() -> Design {
    Design::new(vec![0.0, -45.0, 45.0], 0.0, 0.0)
}

fn sampling(samples: usize, seed: u64) -> Sampling {
    Sampling {
        samples,
        seed,
        ..Sampling::default()
    }
}

#[test]
fn optimise_through_the_library_and_the_cli_gives_the_same_json() {
    let study = OptimumStudy {
        de: DeOptions {
            population: 6,
            generations: 2,
            jde: true,
            seed: 3,
            ..DeOptions::default()
        },
        ..OptimumStudy::new(c1())
    };
    assert_eq!(
        library(&[c1_layup()], |ctx| study.run(ctx).unwrap()),
        cli(&[
            "optimise", "--layup", "0,-45,45", "--pop", "6", "--gens", "2", "--jde", "--seed", "3",
            "--json",
        ])
    );
    // A robust single-objective optimum under a radius bound.
    let robust = OptimumStudy {
        objective: "mean-effective".into(),
        sampling: sampling(4, 3),
        search: towsteer_optim::study::Search {
            min_radius: Some(0.3),
            ..Default::default()
        },
        ..study
    };
    assert_eq!(
        library(&[c1_layup()], |ctx| robust.run(ctx).unwrap()),
        cli(&[
            "optimise",
            "--layup",
            "0,-45,45",
            "--pop",
            "6",
            "--gens",
            "2",
            "--jde",
            "--seed",
            "3",
            "--objective",
            "mean-effective",
            "--samples",
            "4",
            "--min-radius",
            "0.3",
            "--json",
        ])
    );
}

#[test]
fn robust_through_the_library_and_the_cli_gives_the_same_json() {
    let study = RobustnessStudy {
        min_radius: Some(0.2),
        ..RobustnessStudy::new(
            Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83),
            sampling(8, 5),
        )
    };
    assert_eq!(
        library(
            &[
                c1_layup(),
                ("t0", serde_json::json!(-13.84)),
                ("t1", serde_json::json!(62.83)),
            ],
            |ctx| study.run(ctx).unwrap()
        ),
        cli(&[
            "robust",
            "--layup",
            "0,-45,45",
            "--t0",
            "-13.84",
            "--t1",
            "62.83",
            "--samples",
            "8",
            "--seed",
            "5",
            "--min-radius",
            "0.2",
            "--json",
        ])
    );
}

#[test]
fn pareto_through_the_library_and_the_cli_gives_the_same_json() {
    let study = FrontStudy {
        gde3: ParetoOptions {
            population: 5,
            generations: 2,
            seed: 2,
            ..ParetoOptions::default()
        },
        ..FrontStudy::new(c1(), sampling(4, 2))
    };
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("study-pareto");
    let _ = std::fs::remove_dir_all(&out);
    let printed = cli(&[
        "pareto",
        "--layup",
        "0,-45,45",
        "--pop",
        "5",
        "--gens",
        "2",
        "--samples",
        "4",
        "--seed",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    let expected = library(&[c1_layup()], |ctx| study.run(ctx).unwrap());
    assert_eq!(expected, printed);
    let written = std::fs::read_to_string(out.join("front.json")).unwrap();
    assert_eq!(expected.trim_end(), written);
}

/// A study description is data: it serialises and reads back unchanged.
#[test]
fn studies_round_trip_through_json() {
    let study = OptimumStudy::new(c1());
    let text = serde_json::to_string(&study).unwrap();
    assert_eq!(serde_json::from_str::<OptimumStudy>(&text).unwrap(), study);
    let front = FrontStudy::new(c1(), Sampling::default());
    let text = serde_json::to_string(&front).unwrap();
    assert_eq!(serde_json::from_str::<FrontStudy>(&text).unwrap(), front);
}
