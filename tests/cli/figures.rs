//! The figures read back clean (issue 12, item 4): short tick labels, all text inside the
//! canvas and clear of other text, markers for scatter series in the legend; those
//! `towsteer sweep` and `towsteer pareto` write, and figures of every kind drawn through the
//! library. `tests/cli/reproduce.rs` checks the figures of `towsteer reproduce`.

use std::path::PathBuf;
use std::process::Command;

use towsteer_cli::svg::{figure, Panel, Series};

use crate::svg_check;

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
    let problems = svg_check::problems(&svg);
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

/// A V-g / V-f figure of `towsteer sweep` and Figures 5, 6 and 9: six branches over
/// 0..60 m/s, one crossing zero damping, one ending at divergence.
fn vg_figure(title: &str) -> String {
    let speeds: Vec<f64> = (0..=120).map(|i| 0.5 * i as f64).collect();
    let f0 = [8.1, 21.5, 47.9, 62.0, 93.4, 120.7];
    let branches = |damping: bool| -> Vec<Series> {
        (0..6)
            .map(|m| {
                let points = speeds.iter().map(|&v| {
                    let mf = m as f64;
                    let g = match m {
                        1 => 0.02 - 0.0009 * v,
                        _ => (0.01 + 0.002 * mf + 0.0015 * v * (1.0 - v / (35.0 + 8.0 * mf))).abs(),
                    };
                    let f = f0[m] + if m == 0 { 0.2 * v } else { -0.05 * v };
                    (m != 0 || v <= 46.4).then_some((v, if damping { g } else { f }))
                });
                Series::line(format!("mode {}", m + 1), points.collect())
            })
            .collect()
    };
    figure(
        title,
        "airspeed V (m/s)",
        &[
            Panel {
                zero_line: true,
                ..Panel::new("damping ratio", branches(true))
            },
            Panel::new("frequency (Hz)", branches(false)),
        ],
    )
}

/// Figure 7: quantile curves of N = 100 samples under the legend entries `reproduce` writes.
fn quantile_figure() -> String {
    let curve = |label: &str, lo: f64, hi: f64| {
        let n = 100;
        let points = (0..n).map(|i| {
            let p = (i as f64 + 0.5) / n as f64;
            Some((p, lo + (hi - lo) * p.powf(0.7)))
        });
        Series::line(label, points.collect())
    };
    figure(
        "C1: instability speed under ±2° tow-angle perturbations (N = 100)",
        "cumulative fraction of perturbed samples",
        &[Panel::new(
            "instability speed (m/s)",
            vec![
                curve("paper det. -13.84°/62.83°", 31.5, 41.2),
                curve("paper rob. -2.005°/35.53°", 36.42, 37.86),
                curve("our det. -13.52°/61.97°", 31.9, 41.4),
            ],
        )],
    )
}

/// Figure 8: two fronts of 15 designs, J from 0.004 to 0.066.
fn fronts_figure() -> String {
    let front = |m0: f64, j0: f64| -> Vec<(f64, f64)> {
        (0..15)
            .map(|i| {
                let t = i as f64 / 14.0;
                (m0 + 6.0 * t, j0 + 0.06 * t * t)
            })
            .collect()
    };
    figure(
        "Robust Pareto fronts (maximise mean instability speed, minimise J)",
        "mean instability speed f_eff (m/s)",
        &[Panel::new(
            "variation J = mean |V_k - V_0| / V_0",
            vec![
                Series::scatter("C1", front(35.2, 0.004)),
                Series::scatter("C2", front(38.0, 0.0062)),
            ],
        )],
    )
}

/// The figures above, and corner cases: no data, one point, non-finite values.
fn figures() -> Vec<(&'static str, String)> {
    let one = |title: &str, series| {
        figure(
            title,
            "x",
            &[Panel {
                zero_line: true,
                ..Panel::new("y", series)
            }],
        )
    };
    vec![
        (
            "vg",
            vg_figure("[0/-45/45]s, T0 = -2.005°, T1 = 35.533°: V-g and V-f"),
        ),
        ("quantile", quantile_figure()),
        ("fronts", fronts_figure()),
        ("long_title", one(&"a long title ".repeat(8), vec![])),
        ("empty", one("t", vec![Series::line("nothing", vec![None])])),
        (
            "point",
            one("t", vec![Series::scatter("one", vec![(3.0, 3.0)])]),
        ),
        (
            "non_finite",
            one(
                "t",
                vec![Series::line(
                    "gaps",
                    vec![
                        Some((0.0, 1.0)),
                        Some((1.0, f64::NAN)),
                        Some((2.0, f64::INFINITY)),
                        Some((3.0, -2.0)),
                    ],
                )],
            ),
        ),
    ]
}

/// Every figure reads back clean; with TOWSTEER_FIGURE_DIR set they are also written there,
/// to be looked at (rsvg-convert -o f.png f.svg).
#[test]
fn figures_read_back_clean() {
    let dir = std::env::var_os("TOWSTEER_FIGURE_DIR").map(std::path::PathBuf::from);
    for (name, svg) in figures() {
        if let Some(dir) = &dir {
            std::fs::create_dir_all(dir).unwrap();
            std::fs::write(dir.join(format!("{name}.svg")), &svg).unwrap();
        }
        let problems = svg_check::problems(&svg);
        assert!(problems.is_empty(), "{name}: {problems:#?}");
    }
}

#[test]
fn scatter_legends_show_markers() {
    let svg = fronts_figure();
    // 15 circles for C1 and one in the legend; the legend draws no line.
    assert_eq!(svg.matches("<circle").count(), 16);
    // The frame, and 15 squares and one legend square for C2.
    assert_eq!(svg.matches("<rect x").count(), 1 + 16);
    assert_eq!(
        svg.matches("<line").count() - svg.matches("stroke=\"#ddd\"").count(),
        0
    );
}

#[test]
fn the_check_catches_the_old_defects() {
    let svg = quantile_figure();
    let noisy = svg.replacen(">0.6<", ">0.6000000000000001<", 1);
    let clipped = svg.replace("paper det.", "paper deterministic optimum of the paper");
    let lined = fronts_figure().replacen(
        "<circle",
        r##"<line x1="700" y1="52" x2="722" y2="52" stroke="#1f77b4"/><circle"##,
        1,
    );
    for (what, svg, needle) in [
        ("noise", noisy, "not a short decimal"),
        ("clipped", clipped, "leaves the canvas"),
        ("lined", lined, "has a line in the legend"),
        (
            "title",
            vg_figure("T0 = -2.0049731234567891: V-g and V-f"),
            "float noise",
        ),
    ] {
        let p = svg_check::problems(&svg);
        assert!(p.iter().any(|p| p.contains(needle)), "{what}: {p:#?}");
    }
}

/// The y tick labels of the panel whose plot area spans `top..bottom` (px) in `svg`.
fn y_ticks(svg: &str, top: f64, bottom: f64) -> Vec<String> {
    svg.lines()
        .filter(|l| l.starts_with("<text") && l.contains(r#"text-anchor="end""#))
        .filter_map(|l| {
            let y: f64 = l.split(" y=\"").nth(1)?.split('"').next()?.parse().ok()?;
            let label = l.split('>').nth(1)?.split('<').next()?.to_string();
            (top - 10.0..=bottom + 10.0).contains(&y).then_some(label)
        })
        .collect()
}

/// Issue 31, item 6: the V-g / V-f figure of C1 draws every branch converged in M (the lower
/// half of the 24 at M = 12, not the first 6), marks the flutter and divergence speeds and the
/// required damping ratio, and gives the damping axis the range of the branches up to the
/// instability, not the +-1 that a branch's damping ratio reaches where it turns
/// non-oscillatory.
#[test]
fn the_vg_figure_shows_every_converged_branch_and_its_speeds() {
    let dir = run_in(
        "figures-vg-marks",
        &["sweep", "--layup", "0,-45,45", "--damping-required", "0.01"],
    );
    let svg = clean(dir.join("vg.svg"));
    for m in 1..=12 {
        assert!(svg.contains(&format!(">mode {m}</text>")), "mode {m}");
    }
    assert!(!svg.contains(">mode 13</text>"));
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert!(
        csv.lines().any(|l| l.starts_with("0,24,")),
        "the CSV keeps all 24"
    );
    // C1 at zeta_req = 0.01 (docs/model.md section 6); divergence 75.625 m/s.
    let analysed = Command::new(env!("CARGO_BIN_EXE_towsteer"))
        .args([
            "analyse",
            "--damping-required",
            "0.01",
            "--json",
            "--no-margins",
        ])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&analysed.stdout).unwrap();
    let flutter = v["flutter_speed"].as_f64().unwrap();
    assert!(
        svg.contains(&format!(">flutter {flutter:.3} m/s</text>")),
        "{flutter}"
    );
    assert!(svg.contains(">divergence 75.625 m/s</text>"));
    assert!(svg.contains(">required damping 0.01</text>"));
    // The damping axis (the first panel, 40..340 px): not -1..1.
    let ticks = y_ticks(&svg, 40.0, 340.0);
    let values: Vec<f64> = ticks.iter().map(|t| t.parse().unwrap()).collect();
    let (lo, hi) = (values[0], values[values.len() - 1]);
    assert!(lo > -0.5 && hi < 1.0 && lo < 0.0 && hi > 0.01, "{ticks:?}");
}
