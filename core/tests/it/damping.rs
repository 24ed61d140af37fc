//! The quasi-steady search under a damping requirement zeta_req > 0 (`damping_required`) and on
//! long steps, against a dense scan of the full model: faer's roots of the balanced state matrix
//! (those near the boundary polished by Newton on the quadratic eigenproblem, as in `oracle.rs`)
//! on a grid, every root matched to its nearest neighbour at the grid point before. At zeta = 0
//! the flutter speed is the lowest speed at which an oscillatory root enters Re lambda >= 0. At
//! zeta_req > 0 it is the lowest speed at which a converged oscillatory branch's damping ratio is
//! at most zeta_req while falling (a fall through zeta_req, or the top of a peak below it),
//! capped by the zero-damping instability speed (docs/model.md section 6): [`dense_falls`].

use crate::common::unbounded;
use crate::oracle::polish;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use towsteer_core::{Design, ModalSystem, PlateModel, Settings};

type C = faer::c64;

/// Uniform grid points of the dense scan on (0, v_max], after 200 geometric ones from 1e-6
/// v_max up to the first of them (where the lowest branches change fastest).
const GRID: usize = 400;

/// Relative speed tolerance of an agreement.
const REL: f64 = 1e-6;

/// The oscillatory roots (Im > 0) of the full model at `v`, those within 1e-6 of the spectrum's
/// scale of either boundary polished, and that scale.
fn roots(modal: &ModalSystem, v: f64, zeta: f64) -> (Vec<C>, f64) {
    let eig = modal
        .state_matrix(v, modal.n)
        .eigenvalues()
        .expect("faer eigenvalues");
    let scale = eig.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let roots = eig
        .into_iter()
        .filter(|z| z.im > 0.0)
        .map(|z| {
            let near = |m: f64| m.abs() <= 1e-6 * scale;
            if near(z.re) || near(z.re + zeta * z.norm()) {
                polish(modal, v, z, scale).unwrap_or(z)
            } else {
                z
            }
        })
        .collect();
    (roots, scale)
}

/// Whether, from the roots `a` to the roots `b` (of nearby speeds), an oscillatory root enters
/// m >= 0 or Re > 0 (each with the allowance `t` of the scale): more roots on that side, or one
/// there whose nearest root in `a` was not.
fn entered(a: &[C], b: &[C], zeta: f64, scale: f64, t: f64) -> bool {
    let nearest = |z: &C| {
        *a.iter()
            .min_by(|p, q| (**p - *z).norm().total_cmp(&(**q - *z).norm()))
            .expect("roots")
    };
    let sides: [&dyn Fn(&C) -> bool; 2] = [
        &|z: &C| z.re + zeta * z.norm() >= -t * scale && z.im > 1e-9 * scale,
        &|z: &C| z.re > t * scale,
    ];
    sides.iter().any(|inside| {
        b.iter().filter(|z| inside(z)).count() > a.iter().filter(|z| inside(z)).count()
            || b.iter().any(|z| inside(z) && !inside(&nearest(z)))
    })
}

/// The dense scan's flutter speed at `zeta` below `v_max`: the first grid interval on which a
/// root enters ([`entered`], allowing 1e-13 of the scale for m and 1e-11 for Re, above the
/// round-off of the polished roots), bisected to 1e-10.
fn dense(modal: &ModalSystem, v_max: f64, zeta: f64) -> Option<f64> {
    let first = v_max * 1e-6;
    let mut speeds: Vec<f64> = (0..200)
        .map(|j| first * (1e6 / GRID as f64).powf(f64::from(j) / 200.0))
        .collect();
    speeds.extend((1..=GRID).map(|k| v_max * k as f64 / GRID as f64));
    let (mut prev, start_scale) = roots(modal, first, zeta);
    if prev.iter().any(|z| z.re > 1e-11 * start_scale) {
        return Some(first);
    }
    let mut v_prev = first;
    for v in speeds {
        let (cur, scale) = roots(modal, v, zeta);
        let enters = |a: &[C], b: &[C]| {
            entered(a, b, zeta, scale, 1e-13) || entered(a, b, 0.0, scale, 1e-11)
        };
        if enters(&prev, &cur) {
            let (mut lo, mut hi, mut at_lo) = (v_prev, v, prev);
            while hi - lo > 1e-10 * hi {
                let mid = 0.5 * (lo + hi);
                let here = roots(modal, mid, zeta).0;
                if enters(&at_lo, &here) {
                    hi = mid;
                } else {
                    (lo, at_lo) = (mid, here);
                }
            }
            return Some(hi);
        }
        (prev, v_prev) = (cur, v);
    }
    None
}

/// What the dense scan finds at a requirement: the speed and whether it is a peak below the
/// requirement (located to about the square root of the round-off of the damping ratio, hence a
/// wider tolerance) or a fall through it.
#[derive(Debug, Clone, Copy)]
struct Fall {
    speed: f64,
    peak: bool,
}

/// The damping ratio of `z`.
fn zeta_of(z: C) -> f64 {
    -z.re / z.norm()
}

/// The root of `roots` nearest `z`.
fn nearest(roots: &[C], z: C) -> Option<C> {
    roots
        .iter()
        .copied()
        .min_by(|p, q| (*p - z).norm().total_cmp(&(*q - z).norm()))
}

/// The branch through `z` at `v0` followed to `v` on a few even steps by nearest roots.
fn follow(modal: &ModalSystem, v0: f64, z: C, v: f64) -> Option<C> {
    let mut cur = z;
    for k in 1..=4 {
        let at = v0 + (v - v0) * f64::from(k) / 4.0;
        cur = nearest(&roots(modal, at, 0.0).0, cur)?;
    }
    Some(cur)
}

/// The dense scan's speed at `zeta` > 0 below `v_max` on the converged branches (frequency at
/// most the natural frequency f_{n/2}, `stability::converged_bound_hz`): the first grid
/// interval on which a root's damping ratio, at most `zeta` at its end, has fallen from its
/// nearest root at the start. A fall from above `zeta` is bisected to 1e-10 on the followed
/// branch; one from below is the top of a peak between the grid point before and the end,
/// located by golden-section search to 1e-9.
fn dense_falls(modal: &ModalSystem, v_max: f64, zeta: f64) -> Option<Fall> {
    let bound = towsteer_core::stability::converged_bound_hz(&modal.natural_frequencies_hz());
    let first = v_max * 1e-6;
    let mut speeds: Vec<f64> = (0..200)
        .map(|j| first * (1e6 / GRID as f64).powf(f64::from(j) / 200.0))
        .collect();
    speeds.extend((1..=GRID).map(|k| v_max * k as f64 / GRID as f64));
    let converged = |z: &C| z.im / std::f64::consts::TAU <= bound;
    let mut before: Option<(f64, Vec<C>)> = None;
    let (mut v_prev, mut prev) = (first, roots(modal, first, zeta).0);
    for v in speeds {
        let cur = roots(modal, v, zeta).0;
        for &z in cur.iter().filter(|z| converged(z)) {
            let Some(p) = nearest(&prev, z) else { continue };
            let (zp, zq) = (zeta_of(p), zeta_of(z));
            if zq > zeta || zq >= zp {
                continue;
            }
            if zp > zeta {
                // A fall through zeta on (v_prev, v).
                let (mut lo, mut hi, mut at_lo) = (v_prev, v, p);
                while hi - lo > 1e-10 * hi {
                    let mid = 0.5 * (lo + hi);
                    let here = follow(modal, lo, at_lo, mid)?;
                    if zeta_of(here) <= zeta {
                        hi = mid;
                    } else {
                        (lo, at_lo) = (mid, here);
                    }
                }
                return Some(Fall {
                    speed: hi,
                    peak: false,
                });
            }
            // A peak at or below zeta: on (v_before, v), the branch's largest damping ratio.
            let (v0, z0) = match &before {
                Some((vb, rb)) => (*vb, nearest(rb, p)?),
                None => (v_prev, p),
            };
            let at = |x: f64| follow(modal, v0, z0, x).map(zeta_of);
            let g = 0.5 * (5f64.sqrt() - 1.0);
            let (mut a, mut b) = (v0, v);
            while b - a > 1e-9 * b {
                let (c, d) = (b - g * (b - a), a + g * (b - a));
                if at(c)? >= at(d)? {
                    b = d;
                } else {
                    a = c;
                }
            }
            return Some(Fall {
                speed: 0.5 * (a + b),
                peak: true,
            });
        }
        before = Some((v_prev, prev));
        (prev, v_prev) = (cur, v);
    }
    None
}

/// Whether at `v` a converged branch near `frequency_hz` has a damping ratio at most `zeta`
/// (to 1e-9) that does not rise across `v` (1e-6 either side, to 1e-9): the search's speed is a
/// genuine fall or peak that the grid stepped over.
fn falls_at(modal: &ModalSystem, v: f64, frequency_hz: f64, zeta: f64) -> bool {
    let near = |at: f64| {
        roots(modal, at, zeta)
            .0
            .into_iter()
            .min_by(|a, b| {
                let da = (a.im / std::f64::consts::TAU - frequency_hz).abs();
                let db = (b.im / std::f64::consts::TAU - frequency_hz).abs();
                da.total_cmp(&db)
            })
            .map(zeta_of)
    };
    match (near(v * (1.0 - 1e-6)), near(v), near(v * (1.0 + 1e-6))) {
        (Some(a), Some(z), Some(b)) => z <= zeta + 1e-9 && b <= a + 1e-9,
        _ => false,
    }
}

/// Whether a root enters m >= 0 or Re > 0 across `v` (1e-6 either side, no allowance): the
/// search's speed is a genuine fall to zeta_req (or instability) that the grid stepped over.
fn enters_at(modal: &ModalSystem, v: f64, zeta: f64) -> bool {
    let (a, _) = roots(modal, v * (1.0 - 1e-6), zeta);
    let (b, scale) = roots(modal, v * (1.0 + 1e-6), zeta);
    entered(&a, &b, zeta, scale, 0.0) || entered(&a, &b, 0.0, scale, 0.0)
}

/// The instability speed min(flutter, divergence) with the divergence `divergence`.
fn first(flutter: Option<f64>, divergence: Option<f64>) -> Option<f64> {
    match (flutter, divergence) {
        (Some(f), Some(d)) => Some(f.min(d)),
        (f, d) => f.or(d),
    }
}

/// The randomized oracle at a damping requirement: designs drawn over the whole accepted range
/// (M = 8, 10, 12), each with a required damping ratio (0.002-0.05 in 70 % of the draws, up to
/// 0.5 in the rest) and the ceiling at its top, 400 m/s, where the search takes its longest
/// steps. Each answer agrees with the dense scan to 1e-6, or both find nothing below v_max, or
/// both are unstable at their first speed, or the search reports an earlier speed at which a root
/// does enter (a fall to zeta_req narrower than the grid). It never exceeds the answer at
/// zeta = 0 (`margin::a_requirement_never_raises_the_instability_speed`), and draw 30's fall
/// within one step is found (below). A draw whose zero-damping analysis ends in an error is skipped
/// (none of these; draw 278 of this seed is one, a root at 1e-7 of the spectrum's scale that
/// the refinement cannot converge). `TOWSTEER_DAMPING_DESIGNS` sets the count (default 240).
#[test]
fn the_search_at_a_damping_requirement_agrees_with_a_dense_scan() {
    damping_oracle(9, 240, |rng| {
        if rng.random_bool(0.7) {
            rng.random_range(0.002..0.05)
        } else {
            rng.random_range(0.05..0.5)
        }
    });
}

/// The same oracle at zero damping (seed 12, 240 draws): the existing oracle (`oracle.rs`) draws
/// the ceiling over its range, this one puts it at the top, where the scan's steps are longest
/// and where two branches passing each other within one step hid a coalescence
/// (`two_branches_that_pass_in_frequency_within_a_step_are_resolved`). The first 1,000 draws of
/// this seed, before the bounds that involve the design (docs/model.md section 11): 495 agree,
/// 505 stable to 400 m/s (119 s). Draw 903 disagreed only with a scan
/// whose roots were not polished (a 0.00028 1/s root whose real part, 1e-11 of the spectrum's
/// scale, is round-off there).
#[test]
fn the_search_at_the_top_of_the_ceiling_agrees_with_a_dense_scan() {
    damping_oracle(12, 240, |_| 0.0);
}

/// `count` draws of `seed` (M = 8, 10, 12; `TOWSTEER_DAMPING_DESIGNS` overrides the count), each
/// with the required damping ratio `zeta` draws and v_max = 400 m/s, judged by [`verdict`] on
/// two threads (`common::on_two_threads`); panics on a wrong answer.
fn damping_oracle(seed: u64, count: usize, mut zeta: impl FnMut(&mut ChaCha8Rng) -> f64) {
    let count = std::env::var("TOWSTEER_DAMPING_DESIGNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(count);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // The first `count` accepted draws, each named by its index among all draws.
    let mut draws: Vec<(usize, Settings, Design)> = Vec::with_capacity(count);
    for i in 0.. {
        if draws.len() == count {
            break;
        }
        let (mut s, d) = crate::draw::draw(&mut rng, |rng| {
            *[8usize, 10, 12].get(rng.random_range(0..3)).unwrap()
        });
        s.damping_required = zeta(&mut rng);
        s.v_max = towsteer_core::settings::limits::V_MAX.1;
        if crate::draw::accepted(&s, &d) {
            draws.push((i, s, d));
        }
    }
    let verdicts: Vec<Result<&str, String>> =
        crate::common::on_two_threads(&draws, |(i, s, d)| verdict(*i, s, d));
    let count_of = |what: &str| verdicts.iter().filter(|v| v.as_ref() == Ok(&what)).count();
    let wrong: Vec<&String> = verdicts.iter().filter_map(|v| v.as_ref().err()).collect();
    println!(
        "damping oracle, seed {seed}: {count} designs, {} agree, {} none below v_max, {} at the \
         first speed, {} earlier and confirmed, {} skipped, {} wrong",
        count_of("agree"),
        count_of("none"),
        count_of("start"),
        count_of("earlier"),
        count_of("skipped"),
        wrong.len()
    );
    assert!(wrong.is_empty(), "{wrong:#?}");
    // Of the accepted draws at v_max = 400 m/s (stiff enough for the bound on the stiffness
    // ratio there), 74 of seed 12's first 240 and 79 of seed 9's have an instability below it.
    assert!(
        count_of("agree") >= count / 4,
        "the draws exercise the search"
    );
}

fn verdict(i: usize, s: &Settings, d: &Design) -> Result<&'static str, String> {
    let zeta = s.damping_required;
    let model = PlateModel::new(s.clone()).expect("accepted settings");
    let at_zero = PlateModel::new(Settings {
        damping_required: 0.0,
        ..s.clone()
    })
    .expect("accepted settings");
    let Ok(r0) = at_zero.analyse(d) else {
        return Ok("skipped");
    };
    let r = model
        .analyse(d)
        .map_err(|e| format!("draw {i}: analyse failed: {e}"))?;
    let tool = r.instability_speed();
    if let Some(v0) = r0.instability_speed() {
        if tool.is_none_or(|v| v > v0 * (1.0 + 1e-9)) {
            return Err(format!(
                "draw {i}: {tool:?} m/s at zeta = {zeta}, {v0} m/s at zeta = 0"
            ));
        }
    }
    let modal = model.modal(d).expect("modal form");
    if zeta == 0.0 {
        let reference = first(dense(&modal, s.v_max, 0.0), r.divergence_speed);
        return Ok(match (tool, reference) {
            (None, None) => "none",
            (Some(a), Some(b)) if (a - b).abs() <= REL * b => "agree",
            (Some(a), Some(b)) if a <= 1e-4 * s.v_max * 1.01 && b <= s.v_max / GRID as f64 => {
                "start"
            }
            (Some(a), b) if b.is_none_or(|b| a < b) && enters_at(&modal, a, 0.0) => "earlier",
            // A grazing crossing (m changing by 1e-8 1/s over 1e-4 m/s, draw 171) that the
            // grid's root matching places a little early: no root enters at the dense scan's
            // speed, one does at the search's.
            (Some(a), Some(b))
                if (a - b).abs() <= 1e-5 * b
                    && !enters_at(&modal, b, 0.0)
                    && enters_at(&modal, a, 0.0) =>
            {
                "agree"
            }
            (a, b) => {
                return Err(format!(
                    "draw {i} ({s:?}, {d:?}): search {a:?} m/s, dense scan {b:?} m/s"
                ))
            }
        });
    }
    // At zeta_req > 0: the dense scan's fall or peak, capped by the zero-damping instability.
    let cap = first(dense(&modal, s.v_max, 0.0), r.divergence_speed);
    let fall = dense_falls(&modal, s.v_max, zeta).filter(|f| cap.is_none_or(|c| f.speed < c));
    let reference = fall.map_or(cap, |f| Some(f.speed));
    let tolerance = if fall.is_some_and(|f| f.peak) {
        1e-5
    } else {
        REL
    };
    let frequency = r.flutter.map(|f| f.frequency_hz);
    Ok(match (tool, reference) {
        (None, None) => "none",
        (Some(a), Some(b)) if (a - b).abs() <= tolerance * b => "agree",
        (Some(a), Some(b)) if a <= 1e-4 * s.v_max * 1.01 && b <= s.v_max / GRID as f64 => "start",
        (Some(a), b)
            if b.is_none_or(|b| a < b)
                && frequency.is_some_and(|f| falls_at(&modal, a, f, zeta)) =>
        {
            "earlier"
        }
        (a, b) => {
            return Err(format!(
                "draw {i} ({s:?}, {d:?}): search {a:?} m/s, dense scan {b:?} m/s ({fall:?})"
            ))
        }
    })
}

/// A fall to zeta_req within one step: draw 30 of the oracle above (M = 10, a 0.23 m plate,
/// zeta_req = 0.0447). A 4.33 Hz branch's damping ratio rises to 0.04485 at 53 m/s, just past
/// the requirement, and falls back to it at 57.03 m/s. The branch was above the boundary at both
/// ends of the step over it, and only branches below it at a step's start were looked at: the
/// search reported 93.42 m/s. A dip of the interpolated margin now makes a candidate, and the
/// confirmation starts from the bottom of the dip.
#[test]
#[allow(clippy::excessive_precision)]
fn a_damping_ratio_that_rises_past_the_requirement_and_falls_back_within_a_step_counts() {
    let s = Settings {
        span: 0.22834168412332884,
        chord: 0.07617804574114588,
        ply_thickness: 0.00035338846794993206,
        e1: 23032473405.61085,
        e2: 577886759.6425142,
        g12: 4734655267.703328,
        nu12: 0.2493311421684316,
        density: 309.92896077119065,
        air_density: 0.2946792488190149,
        lift_slope: 0.19282509211009397,
        tip_loss_exponent: 1.7532956265844355,
        eccentricity: 0.43575841656967484,
        pitch_damping: -5.745692687662408,
        terms: 10,
        v_max: 400.0,
        damping_required: 0.04465589928409588,
        ..Settings::default()
    };
    let d = Design::new(
        vec![-52.41916159494099],
        -32.529974128393825,
        15.164492470848202,
    );
    // A draw outside the bounds that involve the design (docs/model.md section 11).
    let model = PlateModel::new(unbounded(s.clone())).unwrap();
    let f = model.analyse(&d).unwrap().flutter.expect("flutter");
    let modal = model.modal(&d).unwrap();
    let reference = dense(&modal, s.v_max, s.damping_required).expect("the dense scan's fall");
    assert!((reference - 57.0314914).abs() < 1e-6, "{reference}");
    assert!((f.speed - reference).abs() < 1e-6 * reference, "{f:?}");
    assert!((f.frequency_hz - 4.3336).abs() < 1e-3, "{f:?}");
}

/// Two branches that pass in frequency within one step: draw 670 of the same oracle, at zeta = 0
/// (M = 12, a 6.9 m plate of 0.83 mm dense plies in air of 0.017 kg/m^3, v_max = 400 m/s). A
/// 0.42 Hz branch's frequency crosses that of a 0.44 Hz branch near 16.5 m/s; the two coalesce
/// and the 0.44 Hz branch is unstable on 16.03-17.3 m/s (its real part up to +0.0076 1/s). The
/// scan stepped from 13.6 to 20.6 m/s, where both ends show two stable, well separated roots
/// whose trapezoid residuals are small, and reported the divergence at 17.83 m/s as the first
/// instability (flutter at 83.1 m/s). A step over which two branches that can reach the boundary
/// move by more than twice their closest predicted separation is now taken in shorter steps.
#[test]
#[allow(clippy::excessive_precision)]
fn two_branches_that_pass_in_frequency_within_a_step_are_resolved() {
    let s = Settings {
        span: 6.934101110502999,
        chord: 0.1867891449068908,
        ply_thickness: 0.0008309850563471149,
        e1: 1126839301.826702,
        e2: 3533861231.9744368,
        g12: 825368978.494787,
        nu12: 0.5387222480219737,
        density: 14311.07235972587,
        air_density: 0.016958212615379897,
        lift_slope: 4.431972281344941,
        tip_loss_exponent: 3.182336848686133,
        eccentricity: -0.2381402654647975,
        pitch_damping: -1.2374563466245458,
        terms: 12,
        v_max: 400.0,
        ..Settings::default()
    };
    let d = Design::new(
        vec![-60.18006291954778, 16.672171903991114],
        -54.83677521129025,
        53.02872577431688,
    );
    // A draw outside the bounds that involve the design (docs/model.md section 11).
    let model = PlateModel::new(unbounded(s.clone())).unwrap();
    let modal = model.modal(&d).unwrap();
    let reference = dense(&modal, s.v_max, 0.0).expect("the dense scan's crossing");
    assert!((reference - 16.0335173).abs() < 1e-6, "{reference}");
    let r = model.analyse(&d).unwrap();
    assert!((r.divergence_speed.unwrap() - 17.825568).abs() < 1e-5);
    let f = r.flutter.expect("flutter");
    assert!((f.speed - reference).abs() < 1e-6 * reference, "{f:?}");
    assert!((f.frequency_hz - 0.43734).abs() < 1e-4, "{f:?}");
    // Stable just below, unstable just above, on the polished roots.
    let top = |v: f64| {
        roots(&modal, v, 0.0)
            .0
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    assert!(top(reference * 0.999) < 0.0 && top(reference * 1.001) > 0.0);
}

/// The same fall within one step on the paper's plate: [0/-45/45]s steered, T0/T1 = -13.84/62.83
/// (docs/model.md section 8, flutter 40.54 m/s at zeta = 0), at zeta_req = 0.0636. The 63.6 Hz
/// branch's damping ratio peaks at 0.06366 near 23.4 m/s and falls back to 0.0636 at 23.74 m/s
/// (54.2 Hz); the scan stepped over the window and reported 38.50 m/s, the 48.3 Hz branch's fall
/// to 0.0636. At the reported speed the branch has exactly the required damping ratio, falling.
#[test]
fn a_fall_to_the_requirement_within_a_step_on_the_paper_plate_counts() {
    let design = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    let zeta = 0.0636;
    let model = PlateModel::new(Settings {
        damping_required: zeta,
        ..Settings::default()
    })
    .unwrap();
    let f = model.analyse(&design).unwrap().flutter.expect("flutter");
    assert!((f.speed - 23.736541).abs() < 1e-5, "{f:?}");
    let modal = model.modal(&design).unwrap();
    let reference = dense(&modal, 150.0, zeta).expect("the dense scan's fall");
    assert!(
        (f.speed - reference).abs() < 1e-6 * reference,
        "{f:?} against {reference}"
    );
    let branch = |v: f64| {
        roots(&modal, v, zeta)
            .0
            .into_iter()
            .min_by(|a, b| {
                let da = (a.im / std::f64::consts::TAU - f.frequency_hz).abs();
                let db = (b.im / std::f64::consts::TAU - f.frequency_hz).abs();
                da.total_cmp(&db)
            })
            .expect("roots")
    };
    let damping = |z: C| -z.re / z.norm();
    assert!((damping(branch(f.speed)) - zeta).abs() < 1e-8);
    assert!(damping(branch(f.speed * (1.0 - 1e-4))) > zeta);
    assert!(damping(branch(f.speed * (1.0 + 1e-4))) < zeta);
}

/// A repeated scan that took over above a crossing (found by a review; older than the damping
/// work): [0/-45/45]s at T0/T1 = -20.8426/70.0418 with a 4-mode scan and steps of at most 2 m/s.
/// The 4-mode scan's check passed at a speed V_c where the full model was already unstable (its
/// branch within the hump margin of the boundary, rising) and failed one step later, where that
/// step's hump candidate had not been confirmed. The larger scan took over at V_c with the
/// branch above the boundary, where no branch is looked at: no flutter to 35 m/s, 39.86 m/s to
/// 150 m/s, for a crossing at 32.17 m/s. A branch that the failed scan had below the boundary
/// and the new one puts above makes the new scan start from rest.
#[test]
fn a_repeated_scan_does_not_take_over_above_a_crossing() {
    let model = PlateModel::new(Settings::default()).unwrap();
    let design = Design::new(vec![0.0, -45.0, 45.0], -20.8426, 70.0418);
    let modal = model.modal(&design).unwrap();
    let reference = dense(&modal, 40.0, 0.0).expect("the dense scan's crossing");
    assert!((reference - 32.169).abs() < 1e-3, "{reference}");
    for v_max in [35.0, 150.0] {
        let opts = towsteer_core::StabilityOptions {
            scan_modes: 4,
            max_step: 2.0,
            v_max,
            ..model.stability_options()
        };
        let f = towsteer_core::stability::analyse(&modal, &opts)
            .unwrap()
            .flutter
            .expect("flutter");
        assert!(
            (f.speed - reference).abs() < 1e-6 * reference,
            "v_max {v_max}: {f:?} against {reference}"
        );
    }
}
