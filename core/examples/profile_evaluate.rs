//! Repeated evaluation of one design, for instruction counts under callgrind (repeatable on a
//! busy machine, unlike wall-clock time):
//!
//! ```text
//! cargo build --release -p towsteer-core --example profile_evaluate
//! valgrind --tool=callgrind target/release/examples/profile_evaluate 20 steered
//! ```
//!
//! Arguments: the number of evaluations (default 20) and the design: `steered` (C1 with
//! T0/T1 = -13.84/62.83, the default), `baseline` (C1), `hump` (T0/T1 = -11.062/61.581) or
//! `batch` (the 64 designs of the batch benchmark in `core/benches/core.rs`, each evaluated that many
//! times). Prints the results once, so a change of the answer shows next to the count.

use std::hint::black_box;
use towsteer_core::{Design, PlateModel, Settings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let count: usize = match args.next() {
        Some(s) => s
            .parse()
            .map_err(|_| format!("evaluation count `{s}`: expected a non-negative integer"))?,
        None => 20,
    };
    let designs = match args.next().as_deref() {
        None | Some("steered") => vec![Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83)],
        Some("baseline") => vec![Design::c1()],
        Some("hump") => vec![Design::new(vec![0.0, -45.0, 45.0], -11.062, 61.581)],
        Some("batch") => batch(),
        Some(other) => {
            return Err(
                format!("design `{other}`: expected steered, baseline, hump or batch").into(),
            )
        }
    };
    let model = PlateModel::new(Settings::default())?;
    let mut speeds = 0;
    for design in &designs {
        let mut last = None;
        for _ in 0..count {
            last = Some(black_box(model.analyse(black_box(design))?));
        }
        if let Some(r) = last {
            let f = r.flutter.map(|f| (f.speed, f.frequency_hz));
            speeds += r.scan_speeds;
            println!(
                "T0/T1 {}/{}: flutter {f:?} divergence {:?} scan speeds {}",
                design.t0, design.t1, r.divergence_speed, r.scan_speeds
            );
        }
    }
    println!("scan speeds in all: {speeds}");
    Ok(())
}

/// The batch benchmark's deterministic spread of steered designs over the paper's design space.
fn batch() -> Vec<Design> {
    (0..64)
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
        .collect()
}
