//! Breakdown of one unsteady evaluation of the C1 steered design (issue 15): building the
//! unsteady system and its flutter search, against the quasi-steady evaluation.
//!
//! ```text
//! cargo run --release -p towsteer-core --example time_unsteady -- 200
//! ```

use std::hint::black_box;
use std::time::Instant;
use towsteer_core::{Aerodynamics, Design, PlateModel, Settings};

fn median(mut t: Vec<f64>) -> f64 {
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = match std::env::args().nth(1) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("evaluation count `{s}`: expected a positive integer"))?,
        None => 200,
    };
    if n == 0 {
        return Err("evaluation count 0: expected a positive integer".into());
    }
    let model = PlateModel::new(Settings::default())?;
    let unsteady = PlateModel::new(Settings {
        aero: Aerodynamics::Unsteady,
        ..Settings::default()
    })?;
    let d = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    // `time_unsteady N unsteady`: only the unsteady evaluation, N times (for a profiler).
    if std::env::args().nth(2).as_deref() == Some("unsteady") {
        for _ in 0..n {
            black_box(unsteady.analyse(black_box(&d))?);
        }
        return Ok(());
    }
    let time = |f: &mut dyn FnMut()| {
        let v: Vec<f64> = (0..n)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64() * 1e6
            })
            .collect();
        median(v)
    };
    // The two evaluations interleaved, so that the machine's drift affects both alike.
    let (mut tq, mut tu) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        let t = Instant::now();
        black_box(model.analyse(black_box(&d))?);
        tq.push(t.elapsed().as_secs_f64() * 1e6);
        let t = Instant::now();
        black_box(unsteady.analyse(black_box(&d))?);
        tu.push(t.elapsed().as_secs_f64() * 1e6);
    }
    let qs = median(tq);
    let interleaved = median(tu);
    let build = time(&mut || {
        black_box(model.unsteady_system(black_box(&d)).unwrap());
    });
    let sys = model.unsteady_system(&d)?;
    let search = time(&mut || {
        black_box(sys.analyse(150.0, 0.0).unwrap());
    });
    let whole = time(&mut || {
        black_box(unsteady.analyse(&d).unwrap());
    });
    let r = sys.analyse(150.0, 0.0)?;
    println!(
        "quasi-steady {qs:.1} us, unsteady {interleaved:.1} us (interleaved medians): {:.2}x; unsteady alone: build {build:.1} us, search {search:.1} us, whole {whole:.1} us; flutter {:?}, {} scan speeds",
        interleaved / qs,
        r.flutter,
        r.scan_speeds
    );
    let (dense, solves) = sys.dense_flutter(150.0, 0.0, 0.5)?;
    println!("dense reference (step 0.5 m/s): {dense:?}, {solves} solves");
    Ok(())
}
