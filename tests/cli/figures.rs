//! The figures `towsteer sweep` and `towsteer pareto` write read back clean (issue 12, item 4):
//! short tick labels, all text inside the canvas and clear of other text, markers for scatter
//! series in the legend. `tests/reproduce.rs` checks the figures of `towsteer reproduce`.

use std::path::PathBuf;
use std::process::Command;

use crate::svg;

fn run_in(name: &str, args: &[&str]) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    let o = Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .args(args)
        .args(["--out", dir.to_str().unwrap()])
        .env_remove("TOWSTEER_PLUGIN_PATH")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir
}

fn clean(path: PathBuf) -> String {
    let svg = std::fs::read_to_string(&path).unwrap();
    let problems = svg::check::problems(&svg);
    assert!(problems.is_empty(), "{}: {problems:#?}", path.display());
    svg
}

#[test]
fn the_sweep_figure_reads_back_clean() {
    // Tow angles as an optimiser returns them, to all their digits.
    let dir = run_in(
        "figures-sweep",
        &[
            "sweep",
            "--layup",
            "0,-45,45",
            "--t0",
            "-2.0049731234567891",
            "--t1",
            "35.53298765432109",
            "--v-max",
            "60",
        ],
    );
    let svg = clean(dir.join("vg.svg"));
    assert!(svg.contains("T0 = -2.005°, T1 = 35.533°"));
}

#[test]
fn the_pareto_figure_reads_back_clean() {
    let dir = run_in(
        "figures-pareto",
        &[
            "pareto",
            "--layup",
            "0,-45,45",
            "--pop",
            "8",
            "--gens",
            "3",
            "--samples",
            "10",
            "--seed",
            "2",
        ],
    );
    clean(dir.join("pareto.svg"));
}
