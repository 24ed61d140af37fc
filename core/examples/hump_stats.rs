use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use towsteer_core::testing as draw;
use towsteer_core::PlateModel;
fn main() {
    let n: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(300);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut got = 0;
    let mut hist = std::collections::BTreeMap::new();
    while got < n {
        let (s, d) = draw::draw(&mut rng, |rng| rng.random_range(1..=towsteer_core::settings::MAX_TERMS));
        if !draw::accepted(&s, &d) { continue; }
        got += 1;
        let model = PlateModel::new(s.clone()).unwrap();
        let Ok(r) = model.analyse(&d) else { continue };
        let h = model.hump(&d, &r).unwrap();
        let key = h.map(|h| h.mode);
        *hist.entry(key).or_insert(0) += 1;
        if let Some(h) = h { if h.mode >= 8 { println!("M={} mode {} f={:.1} zeta={:.3e} v={:.2} vinst={:?}", s.terms, h.mode, h.frequency_hz, h.damping_ratio, h.speed, r.instability_speed()); } }
    }
    println!("{hist:?}");
}
