use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;
use towsteer_core::testing as draw;
use towsteer_core::{stability, Design, PlateModel, Settings};
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(100);
    let model = PlateModel::new(Settings::default()).unwrap();
    for d in [
        Design::c1(),
        Design::c2(),
        Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83),
        Design::new(vec![-45.0, 45.0, 45.0], -12.0, 13.69),
        Design::new(vec![0.0, -45.0, 45.0], -11.062, 61.581),
        Design::new(vec![0.0, -45.0, 45.0], -11.0329, 61.5508),
        Design::new(vec![-45.0, 45.0, 45.0], -82.61, -58.75),
    ] {
        let t = Instant::now();
        let r = model.analyse(&d).unwrap();
        let ta = t.elapsed().as_secs_f64() * 1e6;
        let t = Instant::now();
        let (r2, m) = model.analyse_with_margins(&d).unwrap();
        let tm = t.elapsed().as_secs_f64() * 1e6;
        assert_eq!(r, r2);
        let modal = model.modal(&d).unwrap();
        let g = stability::grid_hump(&modal, 96, r.instability_speed(), r.v_max, 0.0).unwrap();
        let g2 = stability::grid_hump(&modal, 2000, r.instability_speed(), r.v_max, 0.0).unwrap();
        println!("{:?} {:?} inst {:?} t {:.0}/{:.0}us\n  new {:?}\n  g96 {:?}\n  g2k {:?}\n  speeds {:?}", d.layup, (d.t0,d.t1), r.instability_speed(), ta, tm, m.hump, g, g2, m.speeds_at_damping.iter().map(|s| s.speed).collect::<Vec<_>>());
    }
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut got, mut bad, mut ratios) = (0, 0, vec![]);
    while got < n {
        let (s, d) = draw::draw(&mut rng, |rng| {
            rng.random_range(1..=towsteer_core::settings::MAX_TERMS)
        });
        if !draw::accepted(&s, &d) {
            continue;
        }
        got += 1;
        let model = PlateModel::new(s.clone()).unwrap();
        let t = Instant::now();
        let Ok(r) = model.analyse(&d) else { continue };
        let ta = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let (r2, m) = model.analyse_with_margins(&d).unwrap();
        let tm = t.elapsed().as_secs_f64();
        ratios.push(tm / ta);
        if r != r2 {
            println!(
                "RESULT DIFF {:?} {:?}",
                r.instability_speed(),
                r2.instability_speed()
            );
        }
        let modal = model.modal(&d).unwrap();
        let g2 = stability::grid_hump(
            &modal,
            2000,
            r.instability_speed(),
            r.v_max,
            s.damping_required,
        )
        .unwrap();
        let same = match (m.hump, g2) {
            (None, None) => true,
            (Some(a), Some(b)) => {
                (a.damping_ratio - b.damping_ratio).abs() <= 1e-6 * b.damping_ratio.abs().max(1e-12)
                    && (a.speed - b.speed).abs() <= 1e-6 * b.speed
            }
            _ => false,
        };
        if !same {
            bad += 1;
            println!(
                "M={} new {:?}\n   ref {:?} inst {:?}\n   {:?}\n   {:?}",
                s.terms,
                m.hump,
                g2,
                r.instability_speed(),
                s,
                d
            );
        }
    }
    ratios.sort_by(f64::total_cmp);
    println!(
        "{got} designs, {bad} differ; ratio median {:.2} max {:.2}",
        ratios[ratios.len() / 2],
        ratios[ratios.len() - 1]
    );
}
