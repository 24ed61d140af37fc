//! Flutter margins (docs/model.md section 6, "Flutter margins"): the knife-edge designs of
//! section 6 as regression cases, a hump with a clear margin against a brute-force check, the
//! speeds at required damping ratios and designs without a hump.

use crate::common::default_model;
use towsteer_core::stability::{FlutterMargins, Hump, HUMP_MARGIN_WARNING};
use towsteer_core::{Design, PlateModel, Settings};

fn margins(model: &PlateModel, layup: &[f64], t0: f64, t1: f64) -> (Option<f64>, FlutterMargins) {
    let design = Design::new(layup.to_vec(), t0, t1);
    let r = model.analyse(&design).unwrap();
    let m = model.margins(&design, &r).unwrap();
    println!("{layup:?} {t0}/{t1}: V {:?}, {m:?}", r.instability_speed());
    (r.instability_speed(), m)
}

/// The speeds at the required damping ratios never increase with the requirement.
fn non_increasing(m: &FlutterMargins) {
    let top = 1e300;
    for w in m.speeds_at_damping.windows(2) {
        assert!(w[0].damping_ratio < w[1].damping_ratio);
        assert!(
            w[1].speed.unwrap_or(top) <= w[0].speed.unwrap_or(top),
            "{m:?}"
        );
    }
}

/// C1 knife edge [0/-45/45]s, T0/T1 = -11.0329/61.5508: at M = 12 the 47.1 Hz hump at
/// 34.63 m/s stays just above the axis (flutter 41.51 m/s at zeta_req = 0); its margin is below
/// 1e-5 in damping ratio, so already zeta_req = 0.005 puts the instability below the hump.
#[test]
fn c1_knife_edge_has_no_hump_margin() {
    let model = default_model();
    let (v, m) = margins(&model, &[0.0, -45.0, 45.0], -11.0329, 61.5508);
    assert!((v.unwrap() - 41.508).abs() < 0.01);
    let h = m.hump.unwrap();
    assert!(h.damping_ratio.abs() < 1e-5, "{h:?}");
    assert!((h.speed - 34.63).abs() < 0.02, "{h:?}");
    assert!((h.frequency_hz - 47.1).abs() < 0.1, "{h:?}");
    assert_eq!(h.mode, 2);
    non_increasing(&m);
    for s in &m.speeds_at_damping {
        assert!(s.speed.unwrap() < h.speed, "{s:?}");
    }
    assert!(m.warning().unwrap().contains("hump margin"));
}

/// C2 knife edge [-45/45/45]s, T0/T1 = -82.61/-58.75: at M = 12 the hump crosses the axis by
/// a damping ratio of 1.5e-6 (flutter 42.17 m/s on the 48.8 Hz branch, which recovers); the
/// instability is itself the hump and its margin is that tiny negative damping ratio.
#[test]
fn c2_knife_edge_has_a_tiny_hump_margin() {
    let model = default_model();
    let (v, m) = margins(&model, &[-45.0, 45.0, 45.0], -82.61, -58.75);
    let v = v.unwrap();
    assert!((v - 42.166).abs() < 0.01, "{v}");
    let h = m.hump.unwrap();
    assert!(h.damping_ratio <= 0.0 && h.damping_ratio > -1e-5, "{h:?}");
    assert!(h.speed > v && h.speed < v + 0.2, "{h:?}");
    non_increasing(&m);
    assert!(m.warning().is_some());
}

/// C1 steered (the paper's optimum, T0/T1 = -13.84/62.83): a 47.6 Hz branch falls back to a
/// damping ratio of 0.016 at 33.46 m/s before flutter at 40.54 m/s. Checked against an
/// independent brute force: faer's roots of the balanced state matrix on a 0.005 m/s grid
/// around the reported speed, the root nearest the reported frequency, its least damping ratio.
/// The speeds at the required damping ratios show the jump the margin predicts: above it
/// (0.03) the instability drops below the hump, below it (0.005, 0.01) it stays near 40.5.
#[test]
fn c1_steered_hump_margin_matches_a_brute_force_scan() {
    let model = default_model();
    let layup = [0.0, -45.0, 45.0];
    let (v, m) = margins(&model, &layup, -13.84, 62.83);
    let h = m.hump.unwrap();
    assert!((h.damping_ratio - 0.01605).abs() < 1e-4, "{h:?}");
    assert!(h.damping_ratio > HUMP_MARGIN_WARNING && m.warning().is_none());
    let modal = model
        .modal(&Design::new(layup.to_vec(), -13.84, 62.83))
        .unwrap();
    let mut brute = (f64::INFINITY, 0.0);
    for i in -100..=100 {
        let speed = h.speed + 0.005 * i as f64;
        let root = modal
            .state_matrix(speed, modal.n)
            .eigenvalues()
            .unwrap()
            .into_iter()
            .filter(|l| l.im > 0.0)
            .min_by(|a, b| {
                let d = |l: &num_complex::Complex64| {
                    (l.im / (2.0 * std::f64::consts::PI) - h.frequency_hz).abs()
                };
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let zeta = -root.re / root.norm();
        if zeta < brute.0 {
            brute = (zeta, speed);
        }
    }
    println!("brute force: {brute:?}");
    assert!(
        (brute.1 - h.speed).abs() < 0.3,
        "interior minimum of the grid"
    );
    assert!(
        (h.damping_ratio - brute.0).abs() < 1e-6,
        "{h:?} vs {brute:?}"
    );
    non_increasing(&m);
    let s = &m.speeds_at_damping;
    assert!(s[0].speed.unwrap() > h.speed && s[1].speed.unwrap() > h.speed);
    assert!(s[2].speed.unwrap() < h.speed);
    assert!(s[1].speed.unwrap() <= v.unwrap());
}

/// C1 and C2 with straight fibres: the flutter branch falls through the axis without a dip
/// before it, and no dip recovers within 15 % above the flutter speed.
#[test]
fn straight_fibre_designs_have_no_hump() {
    let model = default_model();
    for layup in [[0.0, -45.0, 45.0], [-45.0, 45.0, 45.0]] {
        let (_, m) = margins(&model, &layup, 0.0, 0.0);
        assert!(m.hump.is_none(), "{m:?}");
        assert!(m.warning().is_none());
        non_increasing(&m);
    }
}

/// Whether two hump margins are the same dip: depth and speed to 1e-6 relative (the depth to
/// 1e-12 absolute where it is near zero).
fn same_hump(a: Option<Hump>, b: Option<Hump>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => {
            (a.damping_ratio - b.damping_ratio).abs() <= 1e-6 * b.damping_ratio.abs().max(1e-6)
                && (a.speed - b.speed).abs() <= 1e-6 * b.speed
        }
        _ => false,
    }
}

/// Two draws of the random designs below (seed 11) on which the tracked hump margin once
/// differed from the grid reference: a shallow dip of a 0.67 Hz branch (depth 0.002 at zeta =
/// 0.082, at 0.171 m/s) with its peak 0.017 m/s before it, both inside one scan step (among the
/// first 500 draws), and a branch born past the divergence speed (6.27 m/s) that is unstable with
/// a dip at 29.3 m/s, beyond 1.15 times it (among the first 2,000).
fn regression_cases() -> Vec<(Settings, Design)> {
    let shallow = Settings {
        span: 2.0752463256008062,
        chord: 0.03806831280789156,
        ply_thickness: 1.134072589749216e-5,
        e1: 83064369809.58563,
        e2: 260128601.81232095,
        g12: 1231185272.4154377,
        nu12: 0.5001929547699138,
        density: 7403.651824085263,
        air_density: 0.8408495217402759,
        lift_slope: 5.424468190814128,
        tip_loss_exponent: 10.665726742801576,
        eccentricity: 0.3263215330659137,
        pitch_damping: -3.079916431863878,
        terms: 20,
        gauss_points: 64,
        v_max: 0.227514270270714,
        damping_required: 0.0,
        ..Settings::default()
    };
    let past_divergence = Settings {
        span: 0.289153037748214,
        chord: 0.0411140422758087,
        ply_thickness: 7.346890232983609e-5,
        e1: 203059265.59805402,
        e2: 58230170997.48675,
        g12: 13111032312.5568,
        nu12: 0.024836875487134768,
        density: 215.1476922815615,
        air_density: 0.010847527357774708,
        lift_slope: 7.9173343333606585,
        tip_loss_exponent: 8.53844777784414,
        eccentricity: -0.3932922333219995,
        pitch_damping: -7.140631228769396,
        terms: 10,
        gauss_points: 64,
        v_max: 79.00437693521236,
        damping_required: 0.0,
        ..Settings::default()
    };
    vec![
        (
            shallow,
            Design::new(
                vec![
                    -24.242187963798187,
                    -85.04333873100178,
                    -55.71156909441598,
                    -81.34040841737186,
                ],
                63.09782431564403,
                -64.2105230310993,
            ),
        ),
        (
            past_divergence,
            Design::new(
                vec![23.878236852572144],
                -70.4103507656966,
                -37.15446506985343,
            ),
        ),
    ]
}

/// Issue 29: the hump margin from the branches the flutter search tracks equals the former
/// method's on a dense grid, 2,000 speed intervals up to 1.15 times the instability speed (each
/// grid minimum refined by golden-section search), on the knife edges and steered optima of
/// docs/model.md section 6 and on random designs over the accepted range (seed 11, M = 1..20;
/// `TOWSTEER_MARGIN_DESIGNS` sets the count, 60 by default, 500 in CI). Two designs of the
/// first 2,000 draws are kept as regression cases: a shallow dip (depth 0.002 at zeta = 0.08)
/// with its peak just before it inside one scan step, and a branch born past a divergence speed
/// whose dip lies beyond 1.15 times it, outside the hump margin's range. A
/// design whose analysis or reference fails numerically is counted apart (at most 2 %). The
/// margins come with the analysis, which they leave unchanged.
#[test]
fn the_tracked_hump_margin_equals_a_dense_grid_reference() {
    use rand::{Rng, SeedableRng};
    use towsteer_core::stability::grid_hump;
    let count: usize = std::env::var("TOWSTEER_MARGIN_DESIGNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60);
    let mut cases: Vec<(Settings, Design)> = [
        Design::c1(),
        Design::c2(),
        Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83),
        Design::new(vec![-45.0, 45.0, 45.0], -12.0, 13.69),
        Design::new(vec![0.0, -45.0, 45.0], -11.062, 61.581),
        Design::new(vec![0.0, -45.0, 45.0], -11.0329, 61.5508),
        Design::new(vec![-45.0, 45.0, 45.0], -82.61, -58.75),
    ]
    .into_iter()
    .map(|d| (Settings::default(), d))
    .collect();
    cases.extend(regression_cases());
    let fixed = cases.len();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    while cases.len() < count + fixed {
        let (s, d) = crate::draw::draw(&mut rng, |rng| {
            rng.random_range(1..=towsteer_core::settings::MAX_TERMS)
        });
        if crate::draw::accepted(&s, &d) {
            cases.push((s, d));
        }
    }
    let verdicts: Vec<Result<&str, String>> = crate::common::on_two_threads(&cases, |(s, d)| {
        let model = PlateModel::new(s.clone()).map_err(|e| e.to_string())?;
        let Ok(r) = model.analyse(d) else {
            return Ok("failed");
        };
        let (r2, m) = model
            .analyse_with_margins(d)
            .map_err(|e| format!("{s:?} {d:?}: margins: {e}"))?;
        if r2 != r {
            return Err(format!(
                "{s:?} {d:?}: the analysis changed with its margins"
            ));
        }
        let modal = model.modal(d).map_err(|e| e.to_string())?;
        let Ok(reference) = grid_hump(
            &modal,
            2000,
            r.instability_speed(),
            r.v_max,
            s.damping_required,
        ) else {
            return Ok("failed");
        };
        if same_hump(m.hump, reference) {
            Ok(if reference.is_some() { "dip" } else { "none" })
        } else {
            Err(format!(
                "{s:?} {d:?}: tracked {:?}, 2000-interval grid {reference:?}",
                m.hump
            ))
        }
    });
    let n = |what: &str| verdicts.iter().filter(|v| v.as_ref() == Ok(&what)).count();
    let wrong: Vec<&String> = verdicts.iter().filter_map(|v| v.as_ref().err()).collect();
    println!(
        "tracked hump margin: {} designs, {} with a dip, {} without, {} failed, {} differ",
        cases.len(),
        n("dip"),
        n("none"),
        n("failed"),
        wrong.len()
    );
    assert!(wrong.is_empty(), "{wrong:#?}");
    assert!(n("failed") * 50 <= cases.len(), "{} failed", n("failed"));
    assert!(n("dip") >= 3, "the draws exercise the dips");
}
