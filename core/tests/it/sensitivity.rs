//! The analytic design gradients of `PlateModel::gradients` (docs/model.md section 14) against
//! central differences of the analysis itself: the flutter, divergence and instability speeds
//! (`PlateModel::analyse`), the instability speed at a required damping ratio (the analysis at
//! that ratio), the hump margin (`PlateModel::hump_with_aero`, as `margins` reports it) and the
//! steering radius (`laminate::min_steering_radius_of`), on 240 random designs: uniform over
//! layups and tow angles, near the paper's optima (where branches dip), and at random settings
//! over the accepted range. Every output reported differentiable must agree to 1e-5 relative to
//! its largest component; every output reported not differentiable is counted, and the counts
//! must leave enough differentiable cases of every output that the check means something.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use towsteer_core::sensitivity::{NotDifferentiable, OUTPUTS, TRUST_RADIUS};
use towsteer_core::{Design, PlateModel, Settings};

use crate::common::on_two_threads;

/// The steps of the central differences (degrees), tried in turn until one agrees. The
/// analysis' speeds are roots to about 1e-10 m/s, so the differencing noise is about
/// 1e-10 / h m/s per degree against a truncation error of (h^2 / 6) f'''/f' relative: 1e-3
/// suits most outputs; where the output varies on scales under 0.1 degree (the steep side of a
/// dip) Richardson's extrapolation (4 D(h) - D(2h)) / 3 of the same step, of error O(h^4), is
/// the estimate, and where its gradient is small (under about 0.01 m/s per degree, where the
/// noise at 1e-3 exceeds 1e-5 of it) the step 1e-2 and its extrapolation.
const STEPS: [f64; 2] = [1e-3, 1e-2];
const TOLERANCE: f64 = 1e-5;
const REQUIRED_DAMPING: f64 = 0.01;

/// The values of the six outputs of `design`, computed as the interfaces report them.
fn outputs(
    model: &PlateModel,
    at_zeta: &PlateModel,
    design: &Design,
    hump: bool,
) -> [Option<f64>; 6] {
    let r = model.analyse(design).expect("perturbed analysis");
    let z = at_zeta.analyse(design).expect("perturbed analysis at zeta");
    let h = if hump {
        model
            .hump(design, &r)
            .expect("perturbed hump")
            .map(|h| h.damping_ratio)
    } else {
        None
    };
    [
        r.flutter.map(|f| f.speed),
        r.divergence_speed,
        r.instability_speed(),
        z.instability_speed(),
        h,
        towsteer_core::structure::laminate::min_steering_radius_of(design, model.settings().span),
    ]
}

/// The design with variable `v` moved by `h` degrees: for a shared design v = 0 (T0) or 1 (T1)
/// of every ply, else 2k + j, T_j of ply k.
fn moved(d: &Design, v: usize, h: f64) -> Design {
    match d.ply_tow {
        None => {
            let (mut t0, mut t1) = (d.t0, d.t1);
            if v == 0 {
                t0 += h
            } else {
                t1 += h
            }
            Design::new(d.layup.clone(), t0, t1)
        }
        Some(ref p) => {
            let mut p = p.clone();
            p[v / 2][v % 2] += h;
            Design::with_ply_tow(d.layup.clone(), p)
        }
    }
}

/// A test case: settings and design.
struct Case {
    settings: Settings,
    design: Design,
}

/// The seed and the number of designs: 2030 and 240, or `TOWSTEER_GRADIENT_SEED` and
/// `TOWSTEER_GRADIENT_CASES` for other and longer runs.
fn draws() -> (u64, usize) {
    let var = |name: &str, default| {
        std::env::var(name)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    (
        var("TOWSTEER_GRADIENT_SEED", 2030),
        var("TOWSTEER_GRADIENT_CASES", 240) as usize,
    )
}

fn cases() -> Vec<Case> {
    let (seed, count) = draws();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    let per_ply_pairs = |rng: &mut ChaCha8Rng, n: usize, t0: f64, t1: f64, spread: f64| {
        (0..n)
            .map(|_| {
                [
                    t0 + rng.random_range(-spread..=spread),
                    t1 + rng.random_range(-spread..=spread),
                ]
            })
            .collect::<Vec<_>>()
    };
    for i in 0..count {
        let per_ply = i % 2 == 1;
        let (settings, layup, t0, t1, spread) = match i % 6 {
            // Uniform over layups of multiples of 15 degrees and tow angles.
            0 | 1 => {
                let plies = rng.random_range(2..=4);
                let layup: Vec<f64> = (0..plies)
                    .map(|_| f64::from(rng.random_range(-6..=6) * 15))
                    .collect();
                let (t0, t1) = (rng.random_range(-90.0..90.0), rng.random_range(-90.0..90.0));
                (Settings::default(), layup, t0, t1, 90.0)
            }
            // C1 near its optima (the humps of docs/model.md section 6).
            2 | 3 => (
                Settings::default(),
                vec![0.0, -45.0, 45.0],
                rng.random_range(-15.0..-8.0),
                rng.random_range(52.0..65.0),
                2.0,
            ),
            // C2 near its optima.
            4 => (
                Settings::default(),
                vec![-45.0, 45.0, 45.0],
                rng.random_range(-30.0..0.0),
                rng.random_range(0.0..30.0),
                3.0,
            ),
            // Random settings over the accepted range (M = 6 to 10 for the cost).
            _ => loop {
                let (s, d) = crate::draw::draw(&mut rng, |r| r.random_range(6..=10));
                if crate::draw::accepted(&s, &d) {
                    let (t0, t1) = d.tow(0);
                    break (s, d.layup, t0, t1, 30.0);
                }
            },
        };
        let design = if per_ply {
            let pairs = per_ply_pairs(&mut rng, layup.len(), t0, t1, f64::min(spread, 10.0));
            Design::with_ply_tow(layup, pairs)
        } else {
            Design::new(layup, t0, t1)
        };
        out.push(Case { settings, design });
    }
    out
}

/// Per output: (differentiable and checked, not differentiable, the worst relative error,
/// failures, the reasons counted by kind).
type Tally = [(usize, usize, f64, Vec<String>, Vec<(String, usize)>); 6];

/// The kind of a reason, for the counts.
fn kind(e: &NotDifferentiable) -> String {
    match e {
        NotDifferentiable::Missing { .. } => "no value below v_max".into(),
        NotDifferentiable::NoDip => "no dip".into(),
        NotDifferentiable::StraightFibres => "straight fibres".into(),
        NotDifferentiable::Near { event, .. } => {
            let text = format!("{event:?}");
            text.split([' ', '{']).next().unwrap_or("").to_string()
        }
        NotDifferentiable::Through { reason, .. } => kind(reason),
        NotDifferentiable::Numerical { .. } => "numerical failure".into(),
    }
}

fn count(tally: &mut Vec<(String, usize)>, k: String, n: usize) {
    match tally.iter_mut().find(|(x, _)| *x == k) {
        Some(e) => e.1 += n,
        None => tally.push((k, n)),
    }
}

fn check(case: &Case) -> Tally {
    let model = PlateModel::new(case.settings.clone()).expect("settings");
    let at_zeta = PlateModel::new(Settings {
        damping_required: REQUIRED_DAMPING,
        ..case.settings.clone()
    })
    .expect("settings");
    let d = &case.design;
    let g = model.gradients(d, REQUIRED_DAMPING).expect("gradients");
    let hump = g.hump_margin.value.is_some();
    let variables = if d.ply_tow.is_none() {
        2
    } else {
        2 * d.layup.len()
    };
    // Central differences with steps h and 2h, per variable and output.
    let diff = |step: f64| -> Vec<[f64; 6]> {
        (0..variables)
            .map(|v| {
                let p = outputs(&model, &at_zeta, &moved(d, v, step), hump);
                let m = outputs(&model, &at_zeta, &moved(d, v, -step), hump);
                std::array::from_fn(|o| match (p[o], m[o]) {
                    (Some(a), Some(b)) => (a - b) / (2.0 * step),
                    _ => f64::NAN,
                })
            })
            .collect()
    };
    let mut estimates: Vec<Option<Vec<[f64; 6]>>> = vec![None; 2 * STEPS.len()];
    let mut estimate = |k: usize| -> Vec<[f64; 6]> {
        // k = 2i: D(h_i); k = 2i + 1: the extrapolation of D(h_i) and D(2 h_i).
        let h = STEPS[k / 2];
        if estimates[k].is_none() {
            let value = if k.is_multiple_of(2) {
                diff(h)
            } else {
                let narrow = estimates[k - 1].clone().unwrap_or_else(|| diff(h));
                let wide = diff(2.0 * h);
                narrow
                    .iter()
                    .zip(&wide)
                    .map(|(n, w)| std::array::from_fn(|o| (4.0 * n[o] - w[o]) / 3.0))
                    .collect()
            };
            estimates[k] = Some(value);
        }
        estimates[k].clone().expect("computed above")
    };
    let mut tally: Tally = Default::default();
    for (o, (key, s)) in g.outputs().iter().enumerate() {
        let analytic: Vec<f64> = if d.ply_tow.is_none() {
            match &s.shared {
                Ok(p) => p.to_vec(),
                Err(e) => {
                    tally[o].1 += 1;
                    count(&mut tally[o].4, kind(e), 1);
                    continue;
                }
            }
        } else {
            match &s.gradient {
                Ok(p) => p.iter().flatten().copied().collect(),
                Err(e) => {
                    tally[o].1 += 1;
                    count(&mut tally[o].4, kind(e), 1);
                    continue;
                }
            }
        };
        let error = |fd: &dyn Fn(usize) -> f64| -> f64 {
            let scale = (0..variables).map(|v| fd(v).abs()).fold(0.0, f64::max);
            let worst = (0..variables)
                .map(|v| (analytic[v] - fd(v)).abs())
                .fold(0.0, f64::max);
            let e = worst / scale.max(1e-300);
            if e.is_nan() {
                f64::INFINITY
            } else {
                e
            }
        };
        let mut e = f64::INFINITY;
        for k in 0..2 * STEPS.len() {
            let fd = estimate(k);
            e = e.min(error(&|v| fd[v][o]));
            if e <= TOLERANCE {
                break;
            }
        }
        tally[o].0 += 1;
        tally[o].2 = tally[o].2.max(e);
        if e > TOLERANCE {
            let fd = estimate(0);
            tally[o].3.push(format!(
                "{key}: relative error {e:.3e}, analytic {analytic:?}, differences (h = {}) {:?}, \
                 value {:?}, {d:?}, {:?}",
                STEPS[0],
                (0..variables).map(|v| fd[v][o]).collect::<Vec<_>>(),
                s.value,
                case.settings
            ));
        }
    }
    tally
}

#[test]
fn analytic_gradients_agree_with_central_differences_of_the_analysis() {
    let cases = cases();
    let tallies = on_two_threads(&cases, check);
    let mut total: Tally = Default::default();
    for t in tallies {
        for o in 0..6 {
            total[o].0 += t[o].0;
            total[o].1 += t[o].1;
            total[o].2 = total[o].2.max(t[o].2);
            total[o].3.extend(t[o].3.iter().cloned());
            for (k, n) in &t[o].4 {
                count(&mut total[o].4, k.clone(), *n);
            }
        }
    }
    eprintln!(
        "{} designs, central differences h = {STEPS:?} deg, trust radius {TRUST_RADIUS} deg:",
        cases.len()
    );
    for (o, (checked, flagged, worst, failures, reasons)) in total.iter().enumerate() {
        eprintln!(
            "{:>20}: {checked:>3} differentiable (worst relative error {worst:.2e}, {} failing), \
             {flagged:>3} not: {reasons:?}",
            OUTPUTS[o],
            failures.len()
        );
    }
    // A root the gradients need is always found.
    for (o, t) in total.iter().enumerate() {
        assert!(
            t.4.iter().all(|(k, _)| k != "numerical failure"),
            "{}: {:?}",
            OUTPUTS[o],
            t.4
        );
    }
    let failures: Vec<&String> = total.iter().flat_map(|t| &t.3).collect();
    assert!(failures.is_empty(), "{:#?}", failures);
    // Enough differentiable cases of each output for the check to mean something (out of 240).
    let least = [180, 100, 180, 180, 40, 200].map(|n: usize| n * cases.len() / 240);
    for o in 0..6 {
        assert!(
            total[o].0 >= least[o],
            "{}: only {} differentiable cases",
            OUTPUTS[o],
            total[o].0
        );
    }
}

/// Where an output is not differentiable the reason says so and no number is given: straight
/// C1 has no steering radius and no hump; the C1 knife edge of docs/model.md section 6 (a 47 Hz
/// hump touching the axis at 34.63 m/s) flags the zero-damping flutter speed, which jumps there.
#[test]
fn non_differentiable_outputs_are_flagged_with_the_reason() {
    let model = crate::common::default_model();
    let g = model.gradients(&Design::c1(), 0.01).unwrap();
    assert_eq!(
        g.min_steering_radius.gradient,
        Err(NotDifferentiable::StraightFibres)
    );
    assert_eq!(g.hump_margin.gradient, Err(NotDifferentiable::NoDip));
    assert!(g.flutter_speed.gradient.is_ok());
    let knife = Design::new(vec![0.0, -45.0, 45.0], -11.0329, 61.5508);
    let g = model.gradients(&knife, 0.01).unwrap();
    let e = g.flutter_speed.gradient.clone().unwrap_err();
    assert!(matches!(e, NotDifferentiable::Near { .. }), "{e}");
    assert!(e.to_string().contains("34.6"), "{e}");
    // The instability speed is the flutter speed there and inherits the reason.
    assert!(g.instability_speed.gradient.is_err());
}
