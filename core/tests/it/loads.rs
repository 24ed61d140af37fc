//! The root loads of `towsteer_core::loads` (docs/model.md section 13).
//!
//! What is exactly true of a Ritz model, and tested here as such:
//! - the force-summation loads are the resultant of the model's distributed aerodynamic and
//!   inertial loads: integrated independently (the strip formulas evaluated pointwise on a
//!   97-point Gauss rule, not the model's 64, with the accelerations from an independent solve
//!   of the equations of motion), the whole plate balances its root loads to round-off, for
//!   random designs, states, airspeeds and gusts;
//! - the mode-displacement bending moment (from f_k''(0)) equals them only where the Ritz space
//!   holds the exact solution: a straight [0/90/0]s plate (D16 = 0) with e = 0 in a steady gust
//!   has the polynomial deflection of a beam under the lift a0 (1 - xi^3), of degree 7, which
//!   M >= 6 terms represent exactly; with M = 4 they differ. Elsewhere the two converge towards
//!   each other as M grows (the mode-displacement moment slower).

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use rand::{Rng, SeedableRng};
use towsteer_core::loads::{RootLoad, RootLoads};
use towsteer_core::structure::basis::SpanwiseBasis;
use towsteer_core::structure::quadrature::gauss_legendre;
use towsteer_core::{Design, PlateModel, Settings};

/// The accelerations q'' of A q'' + rho V B q' + (rho V^2 C + E) q = -rho V w_g G.
fn accelerations(
    model: &PlateModel,
    d: &Design,
    v: f64,
    w: f64,
    q: &[f64],
    qd: &[f64],
) -> Vec<f64> {
    let sys = model.system(d).unwrap();
    let n = sys.dofs();
    let rho = model.settings().air_density;
    let g = model.gust_forcing();
    let rhs = Mat::from_fn(n, 1, |i, _| {
        let mut f = -rho * v * w * g[i];
        for j in 0..n {
            f -= rho * v * sys.aero_damping()[(i, j)] * qd[j];
            f -= (rho * v * v * sys.aero_stiffness()[(i, j)] + sys.stiffness()[(i, j)]) * q[j];
        }
        f
    });
    let x = sys.mass().llt(Side::Lower).unwrap().solve(&rhs);
    (0..n).map(|i| x[(i, 0)]).collect()
}

/// The resultants of the distributed loads of the motion, integrated here from the strip
/// formulas (docs/model.md section 5) on an independent 97-point Gauss rule.
fn resultants(
    s: &Settings,
    plies: usize,
    v: f64,
    w: f64,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> RootLoad {
    let m = s.terms;
    let (x, wt) = gauss_legendre(97);
    let basis = SpanwiseBasis::new(m, &x);
    let (c, e) = (s.chord, s.eccentricity);
    let rho_h = s.density * s.ply_thickness * plies as f64;
    let (mass, inertia) = (rho_h * c, rho_h * c * c * c / 12.0);
    let mut out = RootLoad::default();
    for (p, (&xi, &wp)) in x.iter().zip(&wt).enumerate() {
        let field =
            |v: &[f64], off: usize| (0..m).map(|k| basis.value(p, k) * v[off + k]).sum::<f64>();
        let (z_t, z_tt) = (field(qd, 0), field(qdd, 0));
        let (theta, theta_t, theta_tt) = (field(q, m) / c, field(qd, m) / c, field(qdd, m) / c);
        let aw = s.lift_slope * (1.0 - xi.powf(s.tip_loss_exponent));
        let alpha = theta + z_t / v.max(1e-300) + w / v.max(1e-300);
        let (lift, moment) = if v == 0.0 {
            (0.0, 0.0)
        } else {
            let qdyn = 0.5 * s.air_density * v * v;
            (
                qdyn * c * aw * alpha,
                qdyn * c * c * (e * aw * alpha + s.pitch_damping * theta_t * c / (4.0 * v)),
            )
        };
        let up = lift + mass * z_tt;
        let dx = wp * s.span;
        out.shear += dx * up;
        out.bending_moment += dx * xi * s.span * up;
        out.torque += dx * (moment - inertia * theta_tt);
    }
    out
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

#[test]
fn the_whole_plate_balances_its_root_loads() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(33);
    let mut worst: f64 = 0.0;
    for case in 0..24 {
        let terms = [4, 8, 12, 16][case % 4];
        let s = Settings {
            terms,
            ..Settings::default()
        };
        let model = PlateModel::new(s.clone()).unwrap();
        let layup = if case % 3 == 0 {
            vec![0.0, -45.0, 45.0]
        } else {
            vec![-45.0, 45.0, 45.0]
        };
        let d = Design::new(
            layup,
            rng.random_range(-40.0..40.0),
            rng.random_range(-70.0..70.0),
        );
        let loads = RootLoads::new(&model, &d).unwrap();
        let n = model.dofs();
        // Motion of the order of a 1 mm tip deflection and its rates at 10-1000 Hz.
        let q: Vec<f64> = (0..n).map(|_| 1e-3 * rng.random_range(-1.0..1.0)).collect();
        let qd: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let v = if case == 0 {
            0.0
        } else {
            rng.random_range(0.0..60.0)
        };
        let w = rng.random_range(-2.0..2.0);
        let qdd = accelerations(&model, &d, v, w, &q, &qd);
        let fs = loads.of_motion(v, w, &q, &qd, &qdd);
        let r = resultants(&s, d.plies(), v, w, &q, &qd, &qdd);
        // The scale of each load: the same sums in absolute value would be far larger only
        // through cancellation, so compare relative to the larger of the two.
        for (a, b) in [
            (fs.shear, r.shear),
            (fs.bending_moment, r.bending_moment),
            (fs.torque, r.torque),
        ] {
            let e = rel(a, b, a.abs().max(b.abs()));
            worst = worst.max(e);
            assert!(
                e < 1e-8,
                "case {case} (M = {terms}, V = {v}): {a} vs {b} ({e:e})"
            );
        }
    }
    println!("worst relative difference of the root loads from the resultants: {worst:e}");
}

/// The plate at rest in a steady gust: (rho V^2 C + E) q = -rho V w_g G, q' = q'' = 0.
fn steady_gust(model: &PlateModel, d: &Design, v: f64, w: f64) -> Vec<f64> {
    let sys = model.system(d).unwrap();
    let n = sys.dofs();
    let rho = model.settings().air_density;
    let g = model.gust_forcing();
    let k = Mat::from_fn(n, n, |i, j| {
        rho * v * v * sys.aero_stiffness()[(i, j)] + sys.stiffness()[(i, j)]
    });
    let rhs = Mat::from_fn(n, 1, |i, _| -rho * v * w * g[i]);
    let x = k.partial_piv_lu().solve(&rhs);
    (0..n).map(|i| x[(i, 0)]).collect()
}

#[test]
fn mode_displacement_equals_force_summation_where_the_ritz_space_holds_the_solution() {
    let (v, w) = (20.0, 1.0);
    for terms in [4, 6, 8, 12] {
        let s = Settings {
            terms,
            eccentricity: 0.0,
            ..Settings::default()
        };
        let model = PlateModel::new(s.clone()).unwrap();
        let d = Design::new(vec![0.0, 90.0, 0.0], 0.0, 0.0);
        let loads = RootLoads::new(&model, &d).unwrap();
        let q = steady_gust(&model, &d, v, w);
        let zero = vec![0.0; q.len()];
        let fs = loads.of_motion(v, w, &q, &zero, &zero);
        let md = loads.mode_displacement_bending_moment(&q);
        // Beam theory: no twist (D16 = 0, e = 0), the lift L = rho V w_g c a0 (1 - xi^3) / 2,
        // F = int L dx = 3/4 and M_b = int x L dx = 3/10 of rho V w_g c a0 s^(1, 2) / 2.
        let l0 = 0.5 * s.air_density * v * w * s.chord * s.lift_slope;
        assert!(
            rel(fs.shear, 0.75 * l0 * s.span, fs.shear) < 1e-12,
            "M = {terms}"
        );
        let exact = 0.3 * l0 * s.span * s.span;
        assert!(rel(fs.bending_moment, exact, exact) < 1e-12, "M = {terms}");
        assert!(
            fs.torque.abs() < 1e-12 * exact,
            "M = {terms}: {}",
            fs.torque
        );
        let e = rel(md, exact, exact);
        println!("M = {terms}: mode-displacement root bending moment {md:.12e} vs {exact:.12e} ({e:.1e})");
        if terms >= 6 {
            assert!(e < 1e-9, "M = {terms}: {md} vs {exact}");
        } else {
            assert!(e > 1e-3, "M = {terms}: the degree-5 basis cannot hold the degree-7 deflection, yet {md} = {exact}");
        }
    }
}

#[test]
fn mode_displacement_converges_towards_force_summation_on_a_steered_plate() {
    // The paper's C1 optimum in a steady 1 m/s gust at 25 m/s (below its divergence speed).
    let d = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    let (v, w) = (25.0, 1.0);
    let mut last = f64::INFINITY;
    let mut reference = None;
    for terms in [20, 4, 8, 12, 16] {
        let model = PlateModel::new(Settings {
            terms,
            ..Settings::default()
        })
        .unwrap();
        let loads = RootLoads::new(&model, &d).unwrap();
        let q = steady_gust(&model, &d, v, w);
        let zero = vec![0.0; q.len()];
        let fs = loads.of_motion(v, w, &q, &zero, &zero).bending_moment;
        let md = loads.mode_displacement_bending_moment(&q);
        let Some(fs20) = reference else {
            reference = Some(fs);
            continue;
        };
        let gap = rel(md, fs, fs);
        println!(
            "M = {terms}: force summation {fs:.9e} ({:.1e} from M = 20), mode displacement {md:.9e} ({gap:.1e} from force summation)",
            rel(fs, fs20, fs20)
        );
        assert!(gap < last, "M = {terms}: {gap} after {last}");
        last = gap;
        // Force summation converges faster than the mode-displacement moment approaches it.
        assert!(rel(fs, fs20, fs20) < gap, "M = {terms}");
    }
}
