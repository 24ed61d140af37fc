//! The cost of the flutter margins relative to the analysis, design by design (issue 29, item
//! 2): for each of M = 10, 12 and 20, `n` designs drawn over the whole accepted range (as the
//! oracle test draws them, with M fixed), each timed with [`PlateModel::analyse`] and with
//! [`PlateModel::analyse_with_margins`] (the fastest of `reps` runs of each, since this
//! machine's host sometimes stalls a single run). Prints, per M, the median, p99 and worst of
//! the ratio, the median times, and the worst design.
//!
//! ```text
//! cargo build --release -p towsteer-core --features testing --example margin_ratio
//! target/release/examples/margin_ratio 2000 reps=3
//! ```
//!
//! Options after the count: `reps=K` (K > 0, default 3), `seed=S` (default 29).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;
use towsteer_core::testing as draw;
use towsteer_core::PlateModel;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(2000);
    let (mut reps, mut seed) = (3usize, 29u64);
    for arg in std::env::args().skip(2) {
        match (
            arg.strip_prefix("reps=").map(str::parse::<usize>),
            arg.strip_prefix("seed=").map(str::parse::<u64>),
        ) {
            (Some(Ok(k)), _) if k > 0 => reps = k,
            (_, Some(Ok(s))) => seed = s,
            _ => return Err(format!("unknown option {arg}: reps=K (K > 0) or seed=S").into()),
        }
    }
    for m in [10, 12, 20] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // (ratio, analysis us, with margins us, the design)
        let mut rows: Vec<(f64, f64, f64, String)> = Vec::with_capacity(n);
        let mut errors = 0;
        while rows.len() + errors < n {
            let (s, d) = draw::draw(&mut rng, |_| m);
            if !draw::accepted(&s, &d) {
                continue;
            }
            let model = PlateModel::new(s.clone())?;
            let best = |f: &dyn Fn() -> bool| -> Option<f64> {
                let mut us = f64::INFINITY;
                for _ in 0..reps {
                    let t = Instant::now();
                    if !f() {
                        return None;
                    }
                    us = us.min(t.elapsed().as_secs_f64() * 1e6);
                }
                Some(us)
            };
            let plain = best(&|| black_box(model.analyse(black_box(&d))).is_ok());
            let with = best(&|| black_box(model.analyse_with_margins(black_box(&d))).is_ok());
            match (plain, with) {
                (Some(a), Some(b)) => rows.push((b / a, a, b, format!("{s:?} {d:?}"))),
                _ => errors += 1,
            }
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        let k = rows.len();
        let at = |q: f64| &rows[((q * k as f64) as usize).min(k - 1)];
        let mut plain: Vec<f64> = rows.iter().map(|r| r.1).collect();
        let mut with: Vec<f64> = rows.iter().map(|r| r.2).collect();
        plain.sort_by(f64::total_cmp);
        with.sort_by(f64::total_cmp);
        println!(
            "M = {m}: {k} designs (seed {seed}, {errors} failed): ratio median {:.2}, p99 {:.2}, \
             worst {:.2}; median analyse {:.0} us, with margins {:.0} us",
            at(0.5).0,
            at(0.99).0,
            rows[k - 1].0,
            plain[k / 2],
            with[k / 2]
        );
        let w = &rows[k - 1];
        println!("  worst: {:.0} us against {:.0} us: {}", w.2, w.1, w.3);
    }
    Ok(())
}
