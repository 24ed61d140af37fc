//! V-g / V-f sweeps keep each branch's identity across speeds (mode tracking).

use crate::common::default_model;
use towsteer_core::{stability, Design};

/// Along a 0.5 m/s sweep of the C1 optimum to 60 m/s (through flutter at 40.5 and divergence
/// at 46.4 m/s), every branch's frequency and damping change smoothly: a swap of two branches
/// would show as a jump of the order of their separation (here at least 5 Hz between neighbours).
#[test]
fn sweep_branches_keep_their_identity() {
    let model = default_model();
    let modal = model
        .modal(&Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83))
        .unwrap();
    let speeds: Vec<f64> = (0..=120).map(|i| 0.5 * i as f64).collect();
    let sweep = stability::sweep(&modal, &speeds).unwrap();
    assert_eq!(sweep.len(), speeds.len());
    for m in 0..6 {
        let mut jumps: f64 = 0.0;
        for w in sweep.windows(2) {
            // Next to the real axis (damping ratio near 1) a pair's frequency falls to zero like
            // a square root: fast, but not a swap.
            if let (Some(a), Some(b)) = (w[0].modes[m], w[1].modes[m]) {
                if a.1 < 0.9 && b.1 < 0.9 {
                    jumps = jumps.max((a.0 - b.0).abs());
                }
            }
        }
        println!("branch {m}: largest frequency change per 0.5 m/s = {jumps:.3} Hz");
        assert!(jumps < 2.5, "branch {m} jumps by {jumps} Hz");
    }
    // At rest the branches are the natural modes in order.
    let r = model
        .analyse(&Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83))
        .unwrap();
    for m in 0..6 {
        let f0 = sweep[0].modes[m].unwrap().0;
        assert!((f0 - r.natural_frequencies_hz[m]).abs() < 1e-9 * f0);
    }
    // The fluttering branch (mode index reported by the analysis) changes sign of damping
    // between the sweep speeds around the reported flutter speed.
    let f = r.flutter.unwrap();
    let i = (f.speed / 0.5).floor() as usize;
    let (a, b) = (
        sweep[i].modes[f.mode].unwrap(),
        sweep[i + 1].modes[f.mode].unwrap(),
    );
    assert!(a.1 > 0.0 && b.1 < 0.0, "{a:?} {b:?}");
}
