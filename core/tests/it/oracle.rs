//! Randomized oracle for the flutter search (issue 17): designs drawn over the whole accepted
//! range of geometry, material and aerodynamic settings ([`towsteer_core::settings::limits`]),
//! each compared with an independent brute-force answer: faer's dense eigenvalues of the full
//! balanced state matrix (similar to S(V) of paper Eq. 20, every root, the design's own M) on a
//! fine grid of speeds, the first unstable grid point then bisected.
//!
//! Agreement (`check`):
//! - unsafe miss (never allowed): the brute force finds an instability more than [`REL`] below
//!   the reported instability speed (or one where the tool reports none below v_max);
//! - a reported speed below the brute force's is accepted only when the full model really is on
//!   the stability boundary there (a hump the grid stepped over, a knife edge): the largest real
//!   part just above the reported speed is at least -[`BOUNDARY`] |lambda|max.
//!
//! `TOWSTEER_ORACLE_DESIGNS` sets the number of random designs (default 1,000; `.ci/run` adds
//! the first 3,000 of the 10,000-design run of seed 20261216);
//! `TOWSTEER_ORACLE_SEED` the seed (default [`SEED`]).

use crate::common::unbounded;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use towsteer_core::{Design, ModalSystem, PlateModel, Settings, StabilityResult};

/// Seed of the committed run.
const SEED: u64 = 0x7057_5ee7_0017;
/// Relative speed tolerance of an agreement.
const REL: f64 = 1e-6;
/// A root counts as unstable when Re lambda exceeds this fraction of the largest |lambda| (the
/// round-off level of a dense eigen solve of the balanced matrix is ~1e-14 of it).
const UNSTABLE: f64 = 1e-11;
/// How close to the boundary a reported speed below the brute force's must be.
const BOUNDARY: f64 = 1e-9;
/// Grid points of the brute-force scan on (0, v_max].
const GRID: usize = 160;
/// Points of the local refinement around a hump.
const REFINE: usize = 24;

/// Roots whose real part is above this fraction of |lambda|max (below the axis) are polished by
/// Newton on the quadratic eigenproblem before their sign is trusted: on badly scaled designs
/// (natural frequencies over six decades) the dense solve of S(V) puts the smallest roots' real
/// parts off by up to ~1e-9 |lambda|max (design 3313 of seed 20261216: +1.7e-5 1/s where the
/// root is at -1.2e-6 1/s).
const POLISH: f64 = 1e-6;

/// Largest real part of any root of the full balanced state matrix at `v`, and the largest
/// |lambda| (the scale of the round-off). Roots near the axis are polished ([`polish`]).
fn max_re(modal: &ModalSystem, v: f64) -> (f64, f64) {
    let eig = modal
        .state_matrix(v, modal.n)
        .eigenvalues()
        .expect("faer eigenvalues");
    let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let worst = eig
        .iter()
        .map(|l| {
            if l.re > -POLISH * scale {
                polish(modal, v, *l, scale).map_or(l.re, |p| p.re)
            } else {
                l.re
            }
        })
        .fold(f64::NEG_INFINITY, f64::max);
    (worst, scale)
}

/// The root of the modal quadratic eigenproblem Q(lambda) = lambda^2 I + lambda rho V Bt +
/// rho V^2 Ct + Omega^2 (the same roots as S(V)) nearest `start`, by Newton's method on
/// det Q: lambda <- lambda - 1 / tr(Q(lambda)^-1 Q'(lambda)), each step one complex LU of the
/// n x n Q (faer), until a step is below 1e-13 |lambda|max (Newton's round-off floor is near
/// 1e-14 |lambda|max). `None` when it does not converge in 50 steps or lands farther than
/// [`POLISH`] |lambda|max from `start` or across the real axis (then the caller keeps the dense
/// solve's root: a wrong polish never hides an instability).
pub(crate) fn polish(
    modal: &ModalSystem,
    v: f64,
    start: faer::c64,
    scale: f64,
) -> Option<faer::c64> {
    use faer::linalg::solvers::Solve;
    use faer::{c64, Mat};
    let n = modal.n;
    let rv = modal.rho * v;
    let eye = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
    let mut lam = start;
    for _ in 0..50 {
        let q = Mat::<c64>::from_fn(n, n, |i, j| {
            let k = rv * v * modal.c[i * n + j] + eye(i, j) * modal.omega2[i];
            lam * lam * eye(i, j) + lam * (rv * modal.b[i * n + j]) + k
        });
        let dq = Mat::<c64>::from_fn(n, n, |i, j| {
            lam * (2.0 * eye(i, j)) + c64::new(rv * modal.b[i * n + j], 0.0)
        });
        let x = q.partial_piv_lu().solve(&dq);
        let trace: c64 = (0..n).map(|i| x[(i, i)]).sum();
        let step = c64::new(1.0, 0.0) / trace;
        if !step.is_finite() {
            return None;
        }
        lam -= step;
        if step.norm() <= 1e-13 * scale {
            let same_side = (lam.im >= 0.0) == (start.im >= 0.0) || start.im.abs() < POLISH * scale;
            return ((lam - start).norm() <= POLISH * scale && same_side).then_some(lam);
        }
    }
    None
}

fn unstable(modal: &ModalSystem, v: f64) -> bool {
    let (re, scale) = max_re(modal, v);
    re > UNSTABLE * scale
}

/// The first speed in (0, v_max] at which the full model has an unstable root: a uniform grid
/// of [`GRID`] points, refined by [`REFINE`] points around every local maximum of the largest
/// real part that comes within 1 % of |lambda|max of the axis (a hump narrower than the grid),
/// and bisection to 1e-9 relative.
fn brute_force(modal: &ModalSystem, v_max: f64) -> Option<f64> {
    let bisect = |mut lo: f64, mut hi: f64| {
        while hi - lo > 1e-9 * hi {
            let mid = 0.5 * (lo + hi);
            if unstable(modal, mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    };
    let grid = |i: usize| v_max * i as f64 / GRID as f64;
    let mut prev = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for i in 1..=GRID {
        let v = grid(i);
        let (re, scale) = max_re(modal, v);
        if re > UNSTABLE * scale {
            return Some(bisect(grid(i - 1), v));
        }
        let cur = re / scale;
        // grid(i - 1) was a local maximum near the axis: look between grid(i - 2) and v.
        if i >= 2 && prev.1 > prev.0 && prev.1 >= cur && prev.1 > -1e-2 {
            let (a, b) = (grid(i - 2), v);
            for r in 1..REFINE {
                let u = a + (b - a) * r as f64 / REFINE as f64;
                if unstable(modal, u) {
                    return Some(bisect(a + (b - a) * (r - 1) as f64 / REFINE as f64, u));
                }
            }
        }
        prev = (prev.1, cur);
    }
    None
}

/// A design and its settings drawn over the accepted range, M among the values of the suite.
fn draw(rng: &mut ChaCha8Rng) -> (Settings, Design) {
    crate::draw::draw(rng, |rng| {
        *[12, 12, 12, 8, 10, 14].get(rng.random_range(0..6)).unwrap()
    })
}

/// The outcome of one comparison.
#[derive(Debug, PartialEq)]
enum Verdict {
    Agree,
    /// Reported below the brute force's first instability, on the boundary (a hump or knife edge
    /// between grid points).
    Conservative,
    /// Flagged: the first instability of S(V) is in a root not converged in M, and reported.
    Flagged,
    Wrong(String),
}

fn check(settings: &Settings, design: &Design) -> (Verdict, bool) {
    // The regression cases include designs from before the bounds that involve the design
    // (docs/model.md section 11); the random draws are the accepted ones (`draw::accepted`).
    let model = PlateModel::new(unbounded(settings.clone())).expect("accepted settings");
    let r: StabilityResult = match model.analyse(design) {
        Ok(r) => r,
        Err(e) => return (Verdict::Wrong(format!("analyse failed: {e}")), false),
    };
    let modal = model.modal(design).expect("modal form");
    let v_max = settings.v_max;
    let brute = brute_force(&modal, v_max);
    let reported = r.instability_speed();
    let flagged = r.unconverged.is_some();
    let verdict = match (reported, brute) {
        (None, None) => Verdict::Agree,
        (Some(t), Some(b)) if (t - b).abs() <= REL * b => Verdict::Agree,
        (None, Some(b)) => Verdict::Wrong(format!("none reported, S(V) unstable from {b}")),
        (Some(t), Some(b)) if b < t => {
            Verdict::Wrong(format!("reported {t}, S(V) unstable from {b}"))
        }
        (Some(t), _) => {
            // Below the brute force's answer (or where it finds none): the model must be on the
            // boundary at t.
            let top = [1e-7, 1e-6, 1e-5, 1e-4]
                .iter()
                .map(|f| max_re(&modal, (t * (1.0 + f)).min(v_max.max(t))))
                .map(|(re, scale)| re / scale)
                .fold(f64::NEG_INFINITY, f64::max);
            if top >= -BOUNDARY {
                Verdict::Conservative
            } else {
                Verdict::Wrong(format!(
                    "reported {t}, brute force {brute:?}, max Re/|lambda| just above it {top:e}"
                ))
            }
        }
    };
    let verdict = match verdict {
        Verdict::Wrong(why) => {
            // The whole-model scan's answer, to tell a bad reduction from a bad step.
            let opts = towsteer_core::StabilityOptions {
                scan_modes: 0,
                ..model.stability_options()
            };
            let full =
                towsteer_core::stability::analyse(&modal, &opts).map(|r| r.instability_speed());
            Verdict::Wrong(format!("{why} (whole-model scan: {full:?})"))
        }
        Verdict::Agree | Verdict::Conservative if flagged => Verdict::Flagged,
        v => v,
    };
    (verdict, reported.is_some())
}

fn designs_from_env() -> usize {
    std::env::var("TOWSTEER_ORACLE_DESIGNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000)
}

/// Formerly failing designs (issue 17 and the oracle's own finds), as (settings, design). The
/// numbers are the issue's JSON digits verbatim.
#[allow(clippy::excessive_precision)]
pub(crate) fn regressions() -> Vec<(Settings, Design)> {
    let issue = |layup: &[f64], t0, t1, span, chord, rho, pd, e, v_max| {
        (
            Settings {
                span,
                chord,
                air_density: rho,
                pitch_damping: pd,
                eccentricity: e,
                v_max,
                ..Settings::default()
            },
            Design::new(layup.to_vec(), t0, t1),
        )
    };
    vec![
        // Issue 17: reported 22.77 m/s; S(V) unstable from 7.29 m/s (1.79 Hz).
        issue(
            &[
                82.897463727281178,
                -29.181782055519349,
                -58.837974885101005,
                -54.377784608927506,
            ],
            -14.373089424341345,
            34.056829110351686,
            2.657734822061987,
            0.1391996009643453,
            2.6986398793255049,
            -2.1743560785206353,
            0.15693773116437748,
            222.19519256824051,
        ),
        // Issue 17: reported 29.16 m/s; S(V) unstable from 4.36 m/s.
        issue(
            &[36.546509241833007, -43.760243724031248, -71.162151815515273],
            -67.264682483492379,
            -81.075663565229988,
            2.7177844553394559,
            0.02005411245582633,
            1.9845532604463263,
            -1.0491859074352643,
            0.37292251211698341,
            302.81757951135421,
        ),
    ]
}

/// Random designs that the oracle itself found wrong before the safe search, as (seed, index of
/// the draw).
const FOUND: &[(u64, usize)] = &[
    // Reported 9.66 m/s, S(V) unstable from 7.81 m/s (span 4.5 m, e = -0.47, M = 12).
    (SEED, 13),
];

#[test]
fn formerly_failing_designs_agree_with_the_brute_force() {
    let mut cases = regressions();
    for &(seed, index) in FOUND {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        cases.push((0..=index).map(|_| draw(&mut rng)).last().unwrap());
    }
    for (i, (s, d)) in cases.iter().enumerate() {
        let (v, _) = check(s, d);
        assert!(
            !matches!(v, Verdict::Wrong(_)),
            "regression case {i}: {v:?}\n{s:?}\n{d:?}"
        );
    }
}

#[test]
fn random_designs_over_the_accepted_range_agree_with_the_brute_force() {
    let count = designs_from_env();
    let seed = std::env::var("TOWSTEER_ORACLE_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(SEED);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // The first `count` accepted draws (`draw::accepted`); the others are skipped.
    let mut designs: Vec<(Settings, Design)> = Vec::with_capacity(count);
    let mut rejected = 0;
    while designs.len() < count {
        let (s, d) = draw(&mut rng);
        if crate::draw::accepted(&s, &d) {
            designs.push((s, d));
        } else {
            rejected += 1;
        }
    }
    // Two threads (the CI machine has two cores); the verdicts come back in draw order.
    let verdicts: Vec<(Verdict, bool)> = crate::common::on_two_threads(&designs, |(s, d)| {
        s.validate().expect("drawn inside the accepted range");
        check(s, d)
    });
    let (mut agree, mut conservative, mut flagged, mut unstable_below_v_max) = (0, 0, 0, 0);
    let mut wrong = Vec::new();
    for (i, ((verdict, unstable), (s, d))) in verdicts.into_iter().zip(&designs).enumerate() {
        unstable_below_v_max += usize::from(unstable);
        match verdict {
            Verdict::Agree => agree += 1,
            Verdict::Conservative => conservative += 1,
            Verdict::Flagged => flagged += 1,
            Verdict::Wrong(why) => wrong.push(format!("design {i}: {why}\n  {s:?}\n  {d:?}")),
        }
    }
    println!(
        "oracle, seed {seed}: {count} designs ({rejected} draws outside the accepted range \
         skipped), {agree} agree, {conservative} conservative \
         (on the boundary below the grid's answer), {flagged} flagged unconverged, \
         {} wrong; {unstable_below_v_max} unstable below v_max",
        wrong.len()
    );
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// Design 3313 of the 10,000-design run (seed 20261216), once the one disagreement: the dense
/// solve of the balanced S(V) put its lowest pair (0.003 Hz) above the axis from 118.03 m/s, the
/// search reported no instability to v_max = 329.9 m/s. Newton on the quadratic eigenproblem,
/// from faer's root and from Re = 0 alike, puts the pair at Re = -2.52e-6 1/s at 118.1 m/s and
/// below the axis on the whole range: the search was right and the oracle's dense solve was off
/// by 5e-6 1/s (its natural frequencies span 0.01 to 39 Hz). This checks the polished root and
/// that the oracle, polishing, agrees with the search.
#[test]
fn the_lowest_pair_of_design_3313_is_stable_once_polished() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261216);
    let (s, d) = (0..=3313).map(|_| draw(&mut rng)).last().unwrap();
    // A draw outside the bounds that involve the design (docs/model.md section 11).
    let model = PlateModel::new(unbounded(s.clone())).unwrap();
    let modal = model.modal(&d).unwrap();
    for (v, re) in [
        (118.1, -2.519523e-6),
        (150.0, -1.979825e-6),
        (250.0, -1.185166e-6),
    ] {
        let eig = modal.state_matrix(v, modal.n).eigenvalues().unwrap();
        let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
        let lowest = eig
            .iter()
            .filter(|l| l.im > 0.0)
            .min_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap();
        let from_faer = polish(&modal, v, *lowest, scale).expect("converges");
        let from_axis =
            polish(&modal, v, faer::c64::new(0.0, lowest.im), scale).expect("converges");
        assert!(
            (from_faer - from_axis).norm() < 1e-9,
            "{from_faer} vs {from_axis}"
        );
        assert!(
            (from_faer.re - re).abs() < 1e-9,
            "V = {v}: Re {:e}, expected {re:e}",
            from_faer.re
        );
        assert!((from_faer.im - 0.0186428).abs() < 1e-6, "{from_faer}");
    }
    let (v, _) = check(&s, &d);
    assert!(!matches!(v, Verdict::Wrong(_)), "{v:?}");
}

/// Design 5438 of the committed seed goes unstable first in a mode that is not converged in M
/// (M = 14: flutter at 67.95 m/s, 1.49 Hz, in the upper half of the Ritz spectrum; M = 18: none
/// below v_max = 104.96 m/s): the result reports the M = 14 speed and carries the flag.
#[test]
fn an_instability_in_an_unconverged_mode_is_reported_and_flagged() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let (s, d) = (0..=5438).map(|_| draw(&mut rng)).last().unwrap();
    // A draw outside the bounds that involve the design (docs/model.md section 11).
    let r = PlateModel::new(unbounded(s.clone()))
        .unwrap()
        .analyse(&d)
        .unwrap();
    let u = r.unconverged.expect("flagged");
    assert_eq!((u.terms, u.check_terms, u.check_speed), (14, 18, None));
    assert!((u.speed - 67.95291).abs() < 1e-4, "{u:?}");
    assert_eq!(r.instability_speed(), Some(u.speed));
    assert!(r.warning().unwrap().contains("not converged in M"));
    assert_eq!(check(&s, &d).0, Verdict::Flagged);
}
