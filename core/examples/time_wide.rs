//! Wall-clock time of one evaluation over designs drawn across the whole accepted range of
//! settings (`towsteer_core::settings::limits`), as the oracle test draws them (the first `n`
//! accepted draws; the bounds that involve the layup and the design reject about half): median, p90,
//! p99, the worst (overall and for each M, and the count over 50 ms), and the reference designs
//! of docs/model.md section 8 with their scan speeds.
//!
//! ```text
//! cargo build --release -p towsteer-core --example time_wide
//! target/release/examples/time_wide 2000
//! target/release/examples/time_wide 2000 unsteady margins reps=3
//! ```
//!
//! Options after the count, in any order: `unsteady` times [`PlateModel::analyse`] with the
//! unsteady (finite-state) aerodynamics instead of the quasi-steady one; `margins` times the
//! analysis followed by its flutter margins ([`PlateModel::margins`]), as
//! `towsteer analyse` evaluates a design; `reps=K` times each design K times and keeps the
//! fastest (this machine's host sometimes stalls a single run by 10 to 30 times); `seed=S`
//! draws from seed S instead of 18.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;
use towsteer_core::testing as draw;
use towsteer_core::{Aerodynamics, Design, PlateModel, Settings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(2000);
    let (mut aero, mut margins, mut reps, mut seed) = (Aerodynamics::QuasiSteady, false, 1, 18);
    for arg in std::env::args().skip(2) {
        match arg.as_str() {
            "quasi-steady" => aero = Aerodynamics::QuasiSteady,
            "unsteady" => aero = Aerodynamics::Unsteady,
            "margins" => margins = true,
            _ => match (
                arg.strip_prefix("reps=").map(str::parse::<usize>),
                arg.strip_prefix("seed=").map(str::parse::<u64>),
            ) {
                (Some(Ok(k)), _) if k > 0 => reps = k,
                (_, Some(Ok(s))) => seed = s,
                _ => {
                    return Err(format!(
                        "unknown option {arg}: quasi-steady, unsteady, margins, reps=K (K > 0) \
                         or seed=S"
                    )
                    .into())
                }
            },
        }
    }
    let model = PlateModel::new(Settings {
        aero,
        ..Settings::default()
    })?;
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
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut times = Vec::with_capacity(n);
    let mut worst = (0.0, String::new());
    let mut errors = 0;
    let mut rejected = 0;
    let mut index = 0;
    while times.len() + errors < n {
        index += 1;
        let (s, d) = draw::draw(&mut rng, |rng| {
            rng.random_range(1..=towsteer_core::settings::MAX_TERMS)
        });
        if !draw::accepted(&s, &d) {
            rejected += 1;
            continue;
        }
        let model = PlateModel::new(Settings { aero, ..s.clone() })?;
        let timed = || {
            let t = Instant::now();
            let r = black_box(model.analyse(black_box(&d))).and_then(|r| {
                if margins {
                    model.margins(&d, &r)?;
                }
                Ok(r)
            });
            (r, t.elapsed().as_secs_f64() * 1e6)
        };
        let (r, mut us) = timed();
        for _ in 1..reps {
            us = us.min(timed().1);
        }
        let Ok(r) = r else {
            errors += 1;
            continue;
        };
        if us > worst.0 {
            worst = (
                us,
                format!(
                    "draw {} (M = {}): {s:?} {d:?} -> {:?}",
                    index - 1,
                    s.terms,
                    r.instability_speed()
                ),
            );
        }
        times.push((us, s.terms));
    }
    println!(
        "{errors} of {n} evaluations returned an error ({rejected} draws outside the accepted \
         range skipped)"
    );
    let n = times.len();
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    let at = |q: f64| times[((q * n as f64) as usize).min(n - 1)].0;
    println!(
        "{n} wide designs (seed {seed}, M 1..={}): median {:.0} us, p90 {:.0} us, p99 {:.0} us, worst {:.0} us",
        towsteer_core::settings::MAX_TERMS,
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
    let mut by_m = [0.0_f64; towsteer_core::settings::MAX_TERMS + 1];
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
