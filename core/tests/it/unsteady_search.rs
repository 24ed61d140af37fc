//! The tracked search of the unsteady (finite-state) model (`stability::finite_state`): the
//! randomized oracle against a dense scan of the full finite-state matrix, and the regression
//! designs it found (round-off stalls, pairs that cross and split within a step, the smallest
//! step, falls to the requirement, failures above the zero-damping speed, branches unstable from
//! the start or crossing on the way to the real axis).

use crate::common::{unbounded, unsteady};
use towsteer_core::{Design, PlateModel, Settings};

use crate::common::rel;

const TAU: f64 = std::f64::consts::TAU;

/// drawn over the whole accepted range (M = 8, 10, 12; seed 2, whose draws 71, 93 and 98 once
/// found a missed crossing, a root born unstable after a divergence and a crossing beyond the
/// ceiling), each compared with the dense scan of the full minimal finite-state matrix on a
/// uniform grid of v_max / 600 (`UnsteadySystem::dense_flutter`), by their first instability
/// (flutter or divergence: a "flutter" past the divergence speed is often a pair of near-zero
/// frequency born from the diverged real roots, whose count as oscillatory is a matter of
/// round-off, draw 460). The two agree to 1e-6, or
/// the tracked search reports an earlier speed at which the full model is indeed unstable (a
/// hump or a low-speed instability between grid points: the conservative side), or both find
/// the model unstable at their first speed. Never a later speed or a missed instability.
///
/// About half of these draws are unstable from the lowest speed: with the aerodynamic centre
/// away from the quarter chord (`eccentricity` far from 0.25 with the axis at mid-chord) the
/// high-frequency strip damping Da + D / 2 is indefinite and a mode mixing plunge and twist in
/// the wrong phase is negatively damped as V -> 0+ (so too with a lift slope other than 2 pi,
/// which scales the circulatory terms but not the apparent mass). So the draws from 100 on take
/// e = 0.25 and a_w = 2 pi, Theodorsen's own section, where the crossings are genuine. `TOWSTEER_UNSTEADY_DESIGNS` sets
/// the count (default 200).
#[test]
fn the_tracked_unsteady_search_agrees_with_a_dense_scan() {
    use rand::Rng;
    let count = std::env::var("TOWSTEER_UNSTEADY_DESIGNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    let o = unsteady_oracle(2, count, 100, |rng| {
        *[8usize, 10, 12].get(rng.random_range(0..3)).unwrap()
    });
    // About 30 % of the first 200 draws flutter first, 16.5 % of 600 (the later draws are
    // Theodorsen's own section, e = 0.25 and a_w = 2 pi, which flutters less often).
    assert!(
        o.flutters > count / 8,
        "the draws exercise flutter: {}",
        o.flutters
    );
    assert_eq!(o.round_off, 0);
}

/// The oracle of [`the_tracked_unsteady_search_agrees_with_a_dense_scan`] at M = 14 to 20, on
/// Theodorsen's own section (seed 4, 40 draws): the M of draw 618 of `time_wide`, whose unseen
/// crossing the oracle at M <= 12 never drew (`a_pair_that_crosses_and_splits_within_a_step_is_
/// found`), and of draw 91 of this seed (past the 40 here), whose scan stalled at its smallest
/// step (`a_scan_at_the_smallest_step_goes_on`). Here the top Ritz modes reach MHz, and a design on
/// which the dense scan finds a root on the boundary to round-off (its envelope within 1e-14 of
/// the spectrum's scale, 3 of the first 100 draws) is counted apart, not as a miss.
#[test]
fn the_tracked_unsteady_search_agrees_with_a_dense_scan_at_large_m() {
    use rand::Rng;
    let o = unsteady_oracle(4, 40, 0, |rng| rng.random_range(14..=20));
    assert!(o.agree >= 30, "{o:?}");
    assert!(o.flutters >= 3, "the draws exercise flutter: {o:?}");
}

/// What [`unsteady_oracle`] found.
#[derive(Debug)]
struct OracleCounts {
    agree: usize,
    earlier: usize,
    unstable_at_start: usize,
    round_off: usize,
    flutters: usize,
}

/// `count` draws of `seed` with M from `terms`, those from `theodorsen_from` on with
/// Theodorsen's own section, each compared with the dense scan (see
/// [`the_tracked_unsteady_search_agrees_with_a_dense_scan`]); panics on a miss.
fn unsteady_oracle(
    seed: u64,
    count: usize,
    theodorsen_from: usize,
    mut terms: impl FnMut(&mut rand_chacha::ChaCha8Rng) -> usize,
) -> OracleCounts {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut o = OracleCounts {
        agree: 0,
        earlier: 0,
        unstable_at_start: 0,
        round_off: 0,
        flutters: 0,
    };
    let mut real_checked = 0;
    // The first `count` accepted draws, each named by its index among all draws.
    let (mut i, mut tried) = (0, 0);
    while tried < count {
        let (mut s, d) = crate::draw::draw(&mut rng, &mut terms);
        i += 1;
        if tried >= theodorsen_from {
            s.eccentricity = 0.25;
            s.lift_slope = TAU;
            s.pitch_damping = s.pitch_damping.min(-0.0625 * TAU * 1.01);
        }
        if !crate::draw::accepted(&s, &d) {
            continue;
        }
        tried += 1;
        let i = i - 1;
        let model = PlateModel::new(s.clone()).unwrap();
        let sys = model.unsteady_system(&d).unwrap();
        let zeta = s.damping_required;
        let r = sys
            .analyse(s.v_max, zeta)
            .unwrap_or_else(|e| panic!("draw {i}: {e}"));
        // The first instability: divergence is the same static solve in both.
        let first = |f: Option<f64>| match (f, r.divergence_speed) {
            (Some(f), Some(d)) => Some(f.min(d)),
            (f, d) => f.or(d),
        };
        let tracked = first(r.flutter.map(|f| f.speed));
        let step = s.v_max / 600.0;
        let flutter = sys
            .dense_flutter(s.v_max, zeta, step)
            .unwrap()
            .0
            .map(|f| f.speed);
        o.flutters +=
            usize::from(flutter.is_some_and(|f| r.divergence_speed.is_none_or(|d| f < d)));
        let dense = first(flutter);
        let really_unstable = |v: f64| {
            let (g, scale) = sys.envelope(v * (1.0 + 1e-7), zeta).unwrap();
            g >= -1e-9 * scale
        };
        let on_the_axis_to_round_off = |v: f64| {
            let (g, scale) = sys.envelope(v, zeta).unwrap();
            g.abs() <= 1e-14 * scale
        };
        // The dense scan follows the oscillatory roots: a pair that crosses the axis and splits
        // into two real roots between its grid points leaves only real roots on the unstable
        // side. Below the reported instability no real root may be there (faer's eigenvalues of
        // the minimal matrix on a grid of 100 speeds; a_pair_that_crosses_and_splits_within_a_
        // step_is_found).
        let below = tracked.unwrap_or(s.v_max);
        let dim = sys.minimal_state_dim();
        for j in 1..=100 {
            let v = below * f64::from(j) / 101.0;
            let m = balanced(sys.minimal_state_matrix(v), dim);
            let eig = faer::Mat::<f64>::from_fn(dim, dim, |r, c| m[r * dim + c])
                .eigenvalues()
                .expect("faer eigenvalues");
            // The search's round-off scale of the real axis.
            let scale = eig.iter().map(|z| z.norm()).fold(0.0, f64::max).max(1.0);
            if let Some(z) = eig
                .iter()
                .find(|z| z.im.abs() <= 1e-9 * scale && z.re > 1e-9 * scale)
            {
                panic!(
                    "draw {i} ({s:?}, {d:?}): a real root {} on the unstable side at {v} m/s, \
                     below the reported instability {tracked:?}",
                    z.re
                );
            }
        }
        real_checked += 100;
        match (tracked, dense) {
            (None, None) => o.agree += 1,
            (Some(a), Some(b)) if rel(a, b) < 1e-6 => o.agree += 1,
            (Some(a), Some(b))
                if a <= 1e-4 * s.v_max * (1.0 + 1e-12) && b <= step * (1.0 + 1e-12) =>
            {
                o.unstable_at_start += 1
            }
            (Some(a), b) if b.is_none_or(|b| a < b) && really_unstable(a) => o.earlier += 1,
            (None, Some(b)) if on_the_axis_to_round_off(b) => o.round_off += 1,
            (a, b) => panic!("draw {i} ({s:?}, {d:?}): tracked {a:?} m/s, dense scan {b:?} m/s"),
        }
    }
    println!(
        "seed {seed}, {count} draws: {} agree, {} earlier and confirmed unstable, {} unstable \
         from the first speed, {} on the axis to round-off; {} flutter first; no real root \
         unstable at {real_checked} speeds below the answers",
        o.agree, o.earlier, o.unstable_at_start, o.round_off, o.flutters
    );
    o
}

/// The row-major n x n matrix `m` balanced by a diagonal similarity of powers of 2 (Parlett and
/// Reinsch: row and column norms equalised, at most 30 sweeps), as LAPACK's dgebal does before
/// the QR iteration: faer's eigenvalues of the unbalanced minimal matrix, whose entries span
/// twenty decades on the wide draws, can take minutes.
fn balanced(mut m: Vec<f64>, n: usize) -> Vec<f64> {
    for _ in 0..30 {
        let mut changed = false;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                c += m[j * n + i].abs();
                r += m[i * n + j].abs();
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let mut f = 1.0;
            let (mut cc, mut rr) = (c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc >= rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if (cc + rr) < 0.95 * (c + r) {
                changed = true;
                for j in 0..n {
                    m[i * n + j] /= f;
                    m[j * n + i] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    m
}

/// A slow root at round-off: one of the first 1,000 draws of `time_wide` (seed 18) under the
/// unsteady model (M = 2, a 6.2 m light plate, natural frequencies 0.0002-0.07 Hz) failed with
/// "eigenpair refinement did not converge" at 2.58 m/s: the iteration on T for the root -2.1e-6 +
/// 2.5e-3 i stalled at steps of 1e-15-3e-14 against a convergence floor of 4e-16 (1e-15 of the
/// largest natural frequency, finer than the round-off of T, whose scale the aerodynamic terms
/// set). A step that stops shrinking below 1e-10 |lambda| is now taken as converged to round-off;
/// the answer must be the dense scan's (no instability to v_max). Three more draws of those 1,000
/// failed alike (M = 3 and 14) and are stable on both now.
#[test]
#[allow(clippy::excessive_precision)]
fn a_root_stalled_at_round_off_is_taken_as_converged() {
    let s = Settings {
        span: 6.213804442564803,
        chord: 0.5439593139138155,
        ply_thickness: 1.3829568234083497e-5,
        e1: 314246821.8693281,
        e2: 155664172.86472535,
        g12: 2034970456.2979043,
        nu12: 0.30960256915615436,
        density: 149.3968532557052,
        air_density: 0.5543162018630049,
        lift_slope: 6.117566472546347,
        tip_loss_exponent: 1.9424689857600201,
        eccentricity: 0.012741170638668864,
        pitch_damping: -2.071594810178307,
        terms: 2,
        gauss_points: 64,
        v_max: 14.038783627216326,
        ..Settings::default()
    };
    let d = Design::new(
        vec![26.89936110359335],
        88.05899195206001,
        69.82230576758846,
    );
    // A draw outside the bounds that involve the design (docs/model.md section 11).
    let model = PlateModel::new(unbounded(s.clone())).unwrap();
    let sys = model.unsteady_system(&d).unwrap();
    let r = sys.analyse(s.v_max, 0.0).unwrap();
    let dense = sys.dense_flutter(s.v_max, 0.0, s.v_max / 600.0).unwrap().0;
    assert_eq!(
        (r.flutter.map(|f| f.speed), r.divergence_speed),
        (None, None)
    );
    assert!(dense.is_none(), "{dense:?}");
    let analysed = unsteady(&model).analyse(&d).unwrap();
    assert!(analysed.instability_speed().is_none());
}

/// An instability no branch followed: draw 618 of `time_wide` (seed 18; M = 18, a 0.98 m foam
/// plate of 13 um plies in air of 6.1 kg/m^3, v_max = 0.137 m/s, no divergence). A pair of slow
/// roots near the origin, damping ratio 0.95 (too heavily damped to be followed), crosses the
/// axis at 0.0712 m/s as a 0.0018 Hz oscillation and splits into two real roots on the unstable
/// side, all within one scan step (0.058 to 0.102 m/s, where the step control follows the other
/// branches). The search reported no instability to v_max, and so did a scan of the whole model.
/// A real root on the unstable side below the first divergence now starts the birth search, on
/// an envelope that takes the real roots too: the crossing of the dense scan is found.
#[test]
#[allow(clippy::excessive_precision)]
fn a_pair_that_crosses_and_splits_within_a_step_is_found() {
    let s = Settings {
        span: 0.9838102178919444,
        chord: 0.18356418577999345,
        ply_thickness: 1.3429552444509673e-5,
        e1: 610494228.00055,
        e2: 992968171.6290139,
        g12: 587829759.0590047,
        nu12: 0.16084529137755252,
        density: 166.83317522811228,
        air_density: 6.0734437680613516,
        lift_slope: 5.94357539898085,
        tip_loss_exponent: 2.2416110449249147,
        eccentricity: 0.303858428558319,
        pitch_damping: -0.5514779350307091,
        terms: 18,
        gauss_points: 64,
        v_max: 0.13729272238457174,
        ..Settings::default()
    };
    let d = Design::new(
        vec![
            69.88795745848901,
            -45.21943895746709,
            88.1414839977758,
            3.9999016596282644,
        ],
        -76.62203308280782,
        52.6799491434997,
    );
    // A draw outside the bounds that involve the design (docs/model.md section 11).
    let model = PlateModel::new(unbounded(s.clone())).unwrap();
    let sys = model.unsteady_system(&d).unwrap();
    let dense = sys
        .dense_flutter(s.v_max, 0.0, s.v_max / 600.0)
        .unwrap()
        .0
        .expect("the dense scan finds the crossing");
    assert!(rel(dense.speed, 0.0712433461) < 1e-8, "{}", dense.speed);
    // Stable just below, unstable just above.
    assert!(sys.envelope(dense.speed * 0.999, 0.0).unwrap().0 < 0.0);
    assert!(sys.envelope(dense.speed * 1.001, 0.0).unwrap().0 > 0.0);
    for r in [
        sys.analyse(s.v_max, 0.0).unwrap(),
        unsteady(&model).analyse(&d).unwrap(),
    ] {
        assert_eq!(r.divergence_speed, None);
        let f = r.flutter.expect("the crossing is found");
        assert!(
            rel(f.speed, dense.speed) < 1e-6,
            "{} against {}",
            f.speed,
            dense.speed
        );
        assert!(rel(f.frequency_hz, dense.frequency_hz) < 1e-4);
    }
    // Under a damping requirement every branch starts above the boundary (its damping ratio
    // grows from 0 at rest), so the envelope of the birth search is positive at every speed: run
    // at zeta > 0 it reported the first scanned speed, 1.4e-5 m/s. The birth search is the
    // zero-damping search's alone, and the crossing caps the speed at a requirement.
    let at_zero = sys.analyse(s.v_max, 0.0).unwrap().flutter.unwrap().speed;
    for zeta in [0.02, 0.1] {
        let f = sys.analyse(s.v_max, zeta).unwrap().flutter.unwrap().speed;
        assert!(
            f <= at_zero && f > 0.01 * s.v_max,
            "zeta = {zeta}: {f} m/s against {at_zero} m/s at zero damping"
        );
    }
}

/// A scan at its smallest step: draw 91 of `the_tracked_unsteady_search_agrees_with_a_dense_scan_
/// at_large_m` (seed 4; M = 17, a 6.9 m ribbon of 16 um plies, Theodorsen's section, v_max =
/// 217 m/s). At 0.046 m/s a step of the smallest length (1e-3 m/s) had a trapezoid residual 7.6
/// times the tolerance. V + 1e-3 - V is 1e-3 plus an ulp, so the step counted as longer than the
/// smallest: it was rejected, shortened to the smallest step, and rejected again, until the
/// 100,000-step bound ended the analysis in an error after 40 s. The comparison now allows
/// round-off, and the analysis finishes in about 40 scan speeds, with the dense scan's first
/// instability (the divergence at 0.00477 m/s).
#[test]
#[allow(clippy::excessive_precision)]
fn a_scan_at_the_smallest_step_goes_on() {
    let s = Settings {
        span: 6.900394900877513,
        chord: 0.11105734291738852,
        ply_thickness: 1.622534232094424e-5,
        e1: 1429528802.5563278,
        e2: 13229261363.464,
        g12: 226616027824.67926,
        nu12: 0.1218174687884288,
        density: 612.4548023894685,
        air_density: 0.1344171023259102,
        lift_slope: TAU,
        tip_loss_exponent: 1.128490274690577,
        eccentricity: 0.25,
        pitch_damping: -3.9206275250165072,
        terms: 17,
        gauss_points: 64,
        v_max: 216.50345213051372,
        ..Settings::default()
    };
    let d = Design::new(
        vec![-58.396942055147],
        -72.72460584150086,
        -28.78713980296319,
    );
    // A draw outside the bounds that involve the design (docs/model.md section 11).
    let model = PlateModel::new(unbounded(s.clone())).unwrap();
    let r = unsteady(&model)
        .analyse(&d)
        .expect("the scan reaches the ceiling");
    assert!(r.scan_speeds < 1000, "{} scan speeds", r.scan_speeds);
    let sys = model.unsteady_system(&d).unwrap();
    let dense = sys
        .dense_flutter(s.v_max, 0.0, s.v_max / 600.0)
        .unwrap()
        .0
        .map(|f| f.speed);
    let divergence = r.divergence_speed.expect("divergent");
    assert!(rel(divergence, 0.0047695155) < 1e-8, "{divergence}");
    let first = |f: Option<f64>| f.map_or(divergence, |f| f.min(divergence));
    assert!(rel(first(r.flutter.map(|f| f.speed)), first(dense)) < 1e-6);
}

/// The damping ratio at airspeed `v` of the dense root of the full minimal finite-state matrix
/// of `sys` whose frequency is nearest `frequency_hz`.
fn dense_damping_ratio(sys: &towsteer_core::UnsteadySystem, v: f64, frequency_hz: f64) -> f64 {
    let dim = sys.minimal_state_dim();
    let m = sys.minimal_state_matrix(v);
    let z = faer::Mat::<f64>::from_fn(dim, dim, |r, c| m[r * dim + c])
        .eigenvalues()
        .unwrap()
        .into_iter()
        .filter(|z| z.im > 0.0)
        .min_by(|a, b| {
            let da = (a.im / TAU - frequency_hz).abs();
            let db = (b.im / TAU - frequency_hz).abs();
            da.total_cmp(&db)
        })
        .unwrap();
    -z.re / z.norm()
}

/// Under a requirement a branch starts above the boundary (its damping ratio grows from 0 at
/// rest), and its damping ratio can rise past zeta_req and fall back within one step. On the
/// paper's [0/-45/45]s steered plate (T0/T1 = -13.84/62.83) under the unsteady model the 62.8 Hz
/// branch's damping ratio peaks at 0.0134645 near 26 m/s; at zeta_req = 0.013463 it is above the
/// requirement only on about 25.9-26.1 m/s. The search looked only at branches below the
/// boundary at a step's start, stepped over the window and reported 36.05 m/s (the zero-damping
/// speed, which caps the answer). A dip of the interpolated margin is now a candidate, confirmed
/// from the bottom of the dip on the full model: the fall at 26.10 m/s, where the branch has
/// exactly the required damping ratio, falling.
#[test]
fn a_fall_to_the_requirement_within_a_step_counts() {
    let d = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    let zeta = 0.013463;
    let model = PlateModel::new(Settings::default()).unwrap();
    let sys = model.unsteady_system(&d).unwrap();
    let at_zero = sys.analyse(150.0, 0.0).unwrap().flutter.unwrap().speed;
    assert!((at_zero - 36.0504798).abs() < 1e-6, "{at_zero}");
    let f = sys.analyse(150.0, zeta).unwrap().flutter.expect("flutter");
    assert!((f.speed - 26.104159).abs() < 1e-5, "{f:?}");
    let damping = |v: f64| dense_damping_ratio(&sys, v, f.frequency_hz);
    assert!((damping(f.speed) - zeta).abs() < 1e-9);
    assert!(damping(f.speed * (1.0 - 1e-4)) > zeta);
    assert!(damping(f.speed * (1.0 + 1e-4)) < zeta);
    // The branch rose past the requirement just before: below it 1 m/s earlier.
    assert!(damping(f.speed - 1.0) < zeta);
}

/// Under a requirement the search may fail far above the answer: on this plate (draw 216 of the
/// damping oracle's seed 15, Theodorsen's section, v_max = 400 m/s) a 0.13 Hz branch, whose
/// damping ratio never reaches zeta_req = 0.0127, goes unstable at 26.37 m/s, which the
/// zero-damping search finds; the tracked search under the requirement passes it by (it finds
/// the falls to zeta_req from above) and went on to 387.5 m/s, where a root of 1e-3 1/s failed
/// to refine, and the whole analysis ended in that error. The failure now stands only if it
/// recurs below the zero-damping speed. The answer is where that branch, below the requirement,
/// starts to lose damping (docs/model.md section 12, step 6): the top of its damping peak at
/// 18.45 m/s (0.103 Hz), checked on the dense roots of the full finite-state matrix.
#[test]
fn a_failure_above_the_zero_damping_speed_does_not_hide_it() {
    let s = Settings {
        span: 1.8968613905466223,
        chord: 1.4309508800949877,
        ply_thickness: 0.00042649622599866233,
        e1: 1878243067.2284534,
        e2: 17427691489.64323,
        g12: 27930213028.576046,
        nu12: 0.09243220144455795,
        density: 4625.370573460411,
        air_density: 0.0026083869518733526,
        lift_slope: std::f64::consts::TAU,
        tip_loss_exponent: 11.008601560313874,
        eccentricity: 0.25,
        pitch_damping: -6.254300395172701,
        terms: 10,
        gauss_points: 64,
        v_max: 400.0,
        damping_required: 0.012695271346537777,
        ..Settings::default()
    };
    let d = Design::new(
        vec![-15.776465882797012],
        -46.167803344461845,
        -79.06331303770138,
    );
    let model = PlateModel::new(s.clone()).unwrap();
    let r = unsteady(&model).analyse(&d).unwrap();
    let at_zero = unsteady(
        &PlateModel::new(Settings {
            damping_required: 0.0,
            ..s
        })
        .unwrap(),
    )
    .analyse(&d)
    .unwrap();
    let f0 = at_zero.flutter.expect("flutter at zero damping");
    // The dense oracle's crossing (600 speeds, polished): 26.3713557 m/s.
    assert!(rel(f0.speed, 26.3713557) < 1e-6, "{f0:?}");
    let f = r.flutter.expect("flutter");
    assert!(f.speed < f0.speed && rel(f.speed, 18.4502) < 1e-4, "{r:?}");
    let sys = model.unsteady_system(&d).unwrap();
    let damping = |v: f64| dense_damping_ratio(&sys, v, f.frequency_hz);
    let peak = damping(f.speed);
    assert!(peak > 0.0 && peak <= s.damping_required, "{peak}");
    for dv in [-0.5, -0.05, 0.05, 0.5] {
        assert!(
            damping(f.speed + dv) < peak,
            "{dv}: {} vs {peak}",
            damping(f.speed + dv)
        );
    }
}

/// At zero damping a branch can begin within round-off of the axis on the unstable side and
/// stay there: on this plate (draw 1117 of `time_wide`: a stubby block of four 4.1 mm plies,
/// e = -0.008, a0 = 4.5, so the strip damping at C = 1/2 is indefinite) a top Ritz mode near
/// 0.4 MHz has a negative aerodynamic damping proportional to V. The first speed judged it
/// stable on the full model (it was within round-off there) and no crossing of its own marked it
/// afterwards: with the step control of the quasi-steady scan the search reported no
/// instability, and before it one at 0.00063 m/s, ten times the first speed, found only because
/// a long step failed a check of the reduction. A branch unstable at both ends of a step is now
/// searched for on the full model as a root born unstable: the discretised model is unstable
/// from the first speed, in a mode not converged in M, and the result says so.
#[test]
fn a_branch_unstable_from_the_start_within_round_off_is_found() {
    let s = Settings {
        span: 0.11248135800410507,
        chord: 0.011635547404081648,
        ply_thickness: 0.004107367243291818,
        e1: 162474224342.8691,
        e2: 2535162910.7714453,
        g12: 5191646226.500287,
        nu12: 0.5673852621975031,
        density: 22373.55234223342,
        air_density: 0.002300217483336962,
        lift_slope: 4.525642927074326,
        tip_loss_exponent: 0.8578414754638832,
        eccentricity: -0.00785082871448517,
        pitch_damping: -5.727005981107039,
        terms: 14,
        gauss_points: 64,
        v_max: 0.6268958875643331,
        damping_required: 0.0,
        ..Settings::default()
    };
    let d = Design::new(
        vec![89.73637429764602, 72.00813628179881],
        -26.843836441014005,
        66.84560748677458,
    );
    // A draw outside the bounds that involve the design (docs/model.md section 11).
    let model = PlateModel::new(unbounded(s.clone())).unwrap();
    let r = unsteady(&model).analyse(&d).unwrap();
    // The dense scan of the full finite-state matrix (4,000 speeds): unstable at its first.
    let sys = model.unsteady_system(&d).unwrap();
    let dense = sys
        .dense_flutter(s.v_max, 0.0, s.v_max / 4000.0)
        .unwrap()
        .0
        .expect("unstable");
    assert!(dense.speed <= s.v_max / 2000.0, "{dense:?}");
    let f = r.flutter.expect("an instability");
    assert!(f.speed <= dense.speed, "{f:?} against {dense:?}");
    let flag = r.unconverged.expect("flagged: a mode not converged in M");
    assert!(flag.frequency_hz > 1e5, "{flag:?}");
}

/// A followed branch may reach the real axis within a step only when it is about to become a
/// real pair; on its way there another can cross the boundary. On this plate (draw 2233 of
/// `time_wide`, M = 19, divergent at 0.32 m/s) a 0.04 Hz branch with damping ratio 0.21 at
/// 4.20 m/s crosses the axis at 4.42 m/s and is two real roots, -0.016 and 0.204 1/s, at
/// 4.75 m/s. With the step control of session 11 the search took the step from 4.20 to
/// 4.75 m/s, let the branch go to the real axis and reported flutter at 5.41 m/s (the one before
/// happened to end a step inside the crossing); such a step is now shortened, and the crossing is
/// found where the dense scan of the full model puts it.
#[test]
fn a_branch_that_crosses_on_its_way_to_the_real_axis_is_found() {
    let s = Settings {
        span: 2.9701232465588188,
        chord: 0.04146609034653278,
        ply_thickness: 3.971846770173608e-5,
        e1: 282016664.96902686,
        e2: 6362213317.904408,
        g12: 136666490.4708975,
        nu12: 0.14371584607473042,
        density: 275.2578846943535,
        air_density: 0.7511858437486358,
        lift_slope: 0.3921957307867238,
        tip_loss_exponent: 6.000539296280659,
        eccentricity: -0.19562994020070446,
        pitch_damping: -9.56017944922846,
        terms: 19,
        gauss_points: 64,
        v_max: 8.872322457962323,
        damping_required: 0.0,
        ..Settings::default()
    };
    let d = Design::new(
        vec![
            -33.78458543220801,
            46.153604307689676,
            82.69539289076255,
            62.93467086687784,
        ],
        -42.57388846327687,
        78.4763578340658,
    );
    // A draw outside the bounds that involve the design (docs/model.md section 11).
    let model = PlateModel::new(unbounded(s)).unwrap();
    let r = unsteady(&model).analyse(&d).unwrap();
    assert!(rel(r.divergence_speed.unwrap(), 0.3224482) < 1e-6, "{r:?}");
    let f = r.flutter.expect("flutter");
    // The dense scan of the full finite-state matrix at 20,000 speeds: 4.4198823 m/s, 0.0310 Hz.
    assert!(rel(f.speed, 4.4198823) < 1e-6, "{f:?}");
    assert!((f.frequency_hz - 0.0310164).abs() < 1e-5, "{f:?}");
}
