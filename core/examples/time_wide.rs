//! Wall-clock time of one evaluation over designs drawn across the whole accepted range of
//! settings (`towsteer_core::settings::limits`), as the oracle test draws them: median, p90,
//! p99, the worst (overall and for each M, and the count over 50 ms), and the reference designs
//! of docs/model.md section 8 with their scan speeds.
//!
//! ```text
//! cargo build --release -p towsteer-core --example time_wide
//! target/release/examples/time_wide 2000
//! ```

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;
use towsteer_core::{Design, PlateModel, Settings};

/// The oracle's draw (core/tests/it/draw.rs), with M over its whole range.
#[path = "../tests/it/draw.rs"]
mod draw;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(2000);
    let model = PlateModel::new(Settings::default())?;
    for (name, d) in [
        ("C1", Design::c1()),
        ("C2", Design::c2()),
        (
            "C1 steered",
            Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83),
        ),
        (
            "C2 steered",
            Design::new(vec![-45.0, 45.0, 45.0], -12.0, 13.69),
        ),
        ("hump", Design::new(vec![0.0, -45.0, 45.0], -11.062, 61.581)),
    ] {
        let r = model.analyse(&d)?;
        println!(
            "{name}: flutter {:?} divergence {:?} scan speeds {}",
            r.flutter.map(|f| f.speed),
            r.divergence_speed,
            r.scan_speeds
        );
    }
    let mut rng = ChaCha8Rng::seed_from_u64(18);
    let mut times = Vec::with_capacity(n);
    let mut worst = (0.0, String::new());
    let mut errors = 0;
    for _ in 0..n {
        let (s, d) = draw::draw(&mut rng, |rng| {
            rng.random_range(1..=towsteer_core::settings::MAX_TERMS)
        });
        let model = PlateModel::new(s.clone())?;
        let t = Instant::now();
        let r = black_box(model.analyse(black_box(&d)));
        let us = t.elapsed().as_secs_f64() * 1e6;
        let Ok(r) = r else {
            errors += 1;
            continue;
        };
        if us > worst.0 {
            worst = (us, format!("{s:?} {d:?} -> {:?}", r.instability_speed()));
        }
        times.push((us, s.terms));
    }
    println!("{errors} of {n} evaluations returned an error");
    let n = times.len();
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    let at = |q: f64| times[((q * n as f64) as usize).min(n - 1)].0;
    println!(
        "{n} wide designs (M 1..30): median {:.0} us, p90 {:.0} us, p99 {:.0} us, worst {:.0} us",
        at(0.5),
        at(0.9),
        at(0.99),
        worst.0
    );
    let m12: Vec<f64> = times.iter().filter(|t| t.1 == 12).map(|t| t.0).collect();
    if !m12.is_empty() {
        println!(
            "  of which M = 12: {} designs, median {:.0} us, worst {:.0} us",
            m12.len(),
            m12[m12.len() / 2],
            m12[m12.len() - 1]
        );
    }
    let mut by_m = vec![0.0_f64; towsteer_core::settings::MAX_TERMS + 1];
    for &(us, m) in &times {
        by_m[m] = by_m[m].max(us);
    }
    let line: Vec<String> = (1..by_m.len())
        .map(|m| format!("{m}: {:.1}", by_m[m] / 1e3))
        .collect();
    println!("  worst by M (ms): {}", line.join(", "));
    println!(
        "  over 50 ms: {} designs",
        times.iter().filter(|t| t.0 > 5e4).count()
    );
    println!("  worst: {}", worst.1);
    Ok(())
}
