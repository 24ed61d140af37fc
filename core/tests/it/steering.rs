//! The steering radius of a tow path (issue 16) against an independent numerical curvature of
//! the traced fibre: integrate dy/dx = tan theta(x) along the span, differentiate the path
//! numerically, kappa = y'' / (1 + y'^2)^(3/2), and take the smallest 1 / |kappa|.
//!
//! Tolerance: central differences of step h = s / 20000 on a path integrated to O(h^4) leave a
//! relative error of order (h theta')^2 ~ 1e-8 in kappa; the samples include both ends of the span,
//! and an interior minimum (where the fibre is along the span) is a flat maximum of |cos theta|,
//! missed only to second order. 1e-5 relative.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use towsteer_core::structure::laminate::{min_steering_radius, steering_radii};
use towsteer_core::Design;

/// The smallest radius of curvature of the fibre y(x), dy/dx = tan theta(x), by tracing it.
fn traced_min_radius(theta: impl Fn(f64) -> f64, span: f64) -> f64 {
    let n = 20_000;
    let h = span / n as f64;
    // y by Simpson's rule on each step (the slope is known in closed form), on x = -h .. s + h
    // so that the ends of the span get central differences too.
    let slope = |x: f64| theta(x).tan();
    let mut y = vec![0.0; n + 3];
    for i in 0..n + 2 {
        let x = (i as f64 - 1.0) * h;
        y[i + 1] = y[i] + h / 6.0 * (slope(x) + 4.0 * slope(x + h / 2.0) + slope(x + h));
    }
    (1..n + 2)
        .map(|i| {
            let d1 = (y[i + 1] - y[i - 1]) / (2.0 * h);
            let d2 = (y[i + 1] - 2.0 * y[i] + y[i - 1]) / (h * h);
            let kappa = d2 / (1.0 + d1 * d1).powf(1.5);
            1.0 / kappa.abs()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn closed_form_radius_equals_the_traced_fibre_on_random_designs() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let mut checked = 0;
    while checked < 300 {
        let span = rng.random_range(0.1..3.0);
        let root: f64 = rng.random_range(-80.0..80.0);
        let tip: f64 = rng.random_range(-80.0..80.0);
        // The path y(x) exists while the fibre never turns to +-90 degrees (along the chord).
        if root.abs() > 80.0 || tip.abs() > 80.0 {
            continue;
        }
        let (a, b) = (root.to_radians(), tip.to_radians());
        let exact = min_steering_radius(a, b, span);
        let traced = traced_min_radius(|x| a + (b - a) * x / span, span);
        assert!(
            (exact - traced).abs() < 1e-5 * exact,
            "root {root}, tip {tip}, span {span}: closed form {exact}, traced {traced}"
        );
        checked += 1;
    }
}

#[test]
fn per_ply_radii_follow_each_plys_own_path() {
    let span = 0.3048;
    // Per-ply tow angles: ply k turns from layup_k + T0_k to layup_k + T1_k.
    let d = Design::with_ply_tow(
        vec![0.0, -45.0, 45.0],
        vec![[-13.84, 62.83], [10.0, 20.0], [5.0, 5.0]],
    );
    let r = steering_radii(&d, span);
    // Ply 1 passes through 0 degrees: R = s / |T1 - T0|.
    assert!((r[0] - span / 76.67f64.to_radians()).abs() < 1e-12);
    // Ply 2 runs from -35 to -25 degrees: |cos| is largest at -25 degrees.
    let want = span / (10f64.to_radians() * 25f64.to_radians().cos());
    assert!((r[1] - want).abs() < 1e-12 * want);
    // Ply 3 is straight.
    assert_eq!(r[2], f64::INFINITY);
    for (k, &rk) in r.iter().enumerate().take(2) {
        let (t0, t1) = d.tow(k);
        let (a, b) = (
            (d.layup[k] + t0).to_radians(),
            (d.layup[k] + t1).to_radians(),
        );
        let traced = traced_min_radius(|x| a + (b - a) * x / span, span);
        assert!((rk - traced).abs() < 1e-5 * rk, "ply {k}: {rk} vs {traced}");
    }
    // A straight-fibre design has no curvature anywhere.
    assert!(steering_radii(&Design::c1(), span)
        .iter()
        .all(|r| r.is_infinite()));
}

#[test]
fn the_paper_c1_optimum_is_steered_tighter_than_fibre_placement_allows() {
    // Issue 16: T0 = -13.84, T1 = 62.83 deg over 0.3048 m turns at about 4.4 rad/m, a radius
    // near 0.23 m where a ply passes through 0 degrees.
    let d = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    let r = steering_radii(&d, 0.3048);
    let min = r.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((min - 0.2278).abs() < 1e-3, "{r:?}");
}
