//! Wall-clock distribution of repeated evaluations of the C1 steered design, for back-to-back
//! comparisons of two builds on a machine whose speed drifts (as this project's does): run the
//! two binaries alternately and compare their medians.
//!
//! ```text
//! cargo build --release -p towsteer-core --example time_evaluate
//! target/release/examples/time_evaluate 400
//! ```
//!
//! Prints percentiles, the mean per block of 100 evaluations (which shows the drift), and the
//! best, median and mean time of one evaluation.

use std::hint::black_box;
use std::time::Instant;
use towsteer_core::{Design, PlateModel, Settings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = match std::env::args().nth(1) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("evaluation count `{s}`: expected a positive integer"))?,
        None => 2000,
    };
    if n == 0 {
        return Err("evaluation count 0: expected a positive integer".into());
    }
    let model = PlateModel::new(Settings::default())?;
    let d = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    let mut times = Vec::with_capacity(n);
    for _ in 0..n {
        let t = Instant::now();
        black_box(model.analyse(black_box(&d))?);
        times.push(t.elapsed().as_secs_f64() * 1e6);
    }
    let blocks: Vec<String> = times
        .chunks(100)
        .map(|c| format!("{:.0}", c.iter().sum::<f64>() / c.len() as f64))
        .collect();
    let mean = times.iter().sum::<f64>() / n as f64;
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    let at = |q: f64| sorted[((q * n as f64) as usize).min(n - 1)];
    for q in [0.05, 0.1, 0.25, 0.5, 0.75, 0.9] {
        print!("p{:.0} {:.0}  ", q * 100.0, at(q));
    }
    println!();
    println!("means per 100: {}", blocks.join(" "));
    println!(
        "analyse: best {:.1} us, median {:.1} us, mean {:.1} us",
        sorted[0],
        at(0.5),
        mean
    );
    Ok(())
}
