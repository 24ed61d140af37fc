//! The feasible region of the bending lamination parameters (issue 7, "what it must show" 1).
//!
//! References: the region is {T(zeta) >= 0}, T the 3 x 3 Hermitian Toeplitz moment matrix
//! (derivation in `towsteer_lp::region`). Independent checks here: (a) every laminate lies in
//! it (a mean of v v^H); (b) it equals the convex hull of the moment curve
//! gamma(phi) = (cos phi, cos 2phi, sin phi, sin 2phi), checked through support functions
//! computed by dense sampling of phi; (c) the issue's scalar form agrees with the cone.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use towsteer_core::structure::laminate::{Laminate, LaminationParameters};
use towsteer_core::{Design, Settings};
use towsteer_lp::region::{
    contains, embedding, from_array, margin, min_eigenvalue, project, real_form, svec, to_array,
    toeplitz_determinant,
};

/// Lamination parameters of a general (not necessarily symmetric) stack of equal plies, with
/// the weights (u_k^3 - u_(k-1)^3) / 2 over u in [-1, 1] of docs/model.md section 3.
fn stack_lp(angles_deg: &[f64]) -> LaminationParameters {
    let n = angles_deg.len();
    let mut z = [0.0; 4];
    for (k, a) in angles_deg.iter().enumerate() {
        let u0 = -1.0 + 2.0 * k as f64 / n as f64;
        let u1 = -1.0 + 2.0 * (k + 1) as f64 / n as f64;
        let w = (u1.powi(3) - u0.powi(3)) / 2.0;
        let t = a.to_radians();
        z[0] += w * (2.0 * t).cos();
        z[1] += w * (4.0 * t).cos();
        z[2] += w * (2.0 * t).sin();
        z[3] += w * (4.0 * t).sin();
    }
    from_array(z)
}

/// max over the moment curve of c . gamma(phi), by sampling phi finely (error below 1e-9 for
/// |c| ~ 1 with 200,000 samples: the maximum is quadratic in the sampling error of phi).
fn support(c: [f64; 4]) -> f64 {
    let n = 200_000;
    (0..n)
        .map(|i| {
            let p = std::f64::consts::TAU * i as f64 / n as f64;
            c[0] * p.cos() + c[1] * (2.0 * p).cos() + c[2] * p.sin() + c[3] * (2.0 * p).sin()
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

fn dot(a: [f64; 4], b: [f64; 4]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[test]
fn ten_thousand_random_six_ply_stacks_lie_inside() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let settings = Settings::default();
    let mut worst = f64::INFINITY;
    for _ in 0..10_000 {
        // Any six angles (not symmetric) ...
        let angles: Vec<f64> = (0..6).map(|_| rng.random_range(-180.0..180.0)).collect();
        let lp = stack_lp(&angles);
        worst = worst.min(margin(&lp));
        assert!(contains(&lp, 1e-12), "stack {angles:?} -> {lp:?} outside");
        // ... and the core's symmetric laminate of three of them, anywhere along a tow path.
        let design = Design::new(
            angles[..3].to_vec(),
            rng.random_range(-90.0..90.0),
            rng.random_range(-90.0..90.0),
        );
        let lam = Laminate::new(&settings, &design);
        let lp = lam.lamination_parameters_at(rng.random_range(0.0..1.0));
        assert!(
            contains(&lp, 1e-12),
            "laminate {design:?} -> {lp:?} outside"
        );
        assert!(toeplitz_determinant(&lp) >= -1e-12);
    }
    // Six plies give at most six distinct angles: the smallest eigenvalue is >= 0, and some
    // stacks come close to the boundary.
    assert!((-1e-12..0.05).contains(&worst), "worst margin {worst}");
}

#[test]
fn single_angles_lie_on_the_boundary() {
    for deg in [-90.0, -30.0, 0.0, 15.0, 45.0, 72.0] {
        let lp = stack_lp(&[deg; 6]);
        // T = v v^H has rank one: eigenvalue 0 twice in the 6 x 6 embedding.
        assert!(margin(&lp).abs() < 1e-12, "{deg}: {}", margin(&lp));
    }
}

#[test]
fn outside_points_are_detected() {
    // Certainly outside: |z1| > 1, |z2| > 1, and |z1| = 1 with z2 != z1^2.
    let cases = [
        [1.01, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, -1.001],
        [0.72, 0.0, 0.72, 0.0],
        [1.0, -1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 1.0],
        // The straight C1 laminate with zeta10 pushed past its reach.
        [0.25, -0.9, 0.0, 0.2],
    ];
    for z in cases {
        let lp = from_array(z);
        assert!(!contains(&lp, 1e-9), "{z:?} reported inside");
        // The projection separates it: c = p - proj(p) with c . p > max over laminates.
        let pr = project(&lp).unwrap();
        let c: [f64; 4] = std::array::from_fn(|j| z[j] - to_array(&pr.point)[j]);
        assert!(dot(c, z) > support(c) + 1e-6, "{z:?} not separated");
    }
}

#[test]
fn region_is_the_convex_hull_of_the_moment_curve() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut outside = 0;
    for _ in 0..300 {
        let z: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.3..1.3));
        let lp = from_array(z);
        let m = margin(&lp);
        // A random direction: points beyond the support in it are outside (never reported in).
        let d: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        if dot(d, z) > support(d) + 1e-9 {
            assert!(m < 0.0, "{z:?} beyond the hull in {d:?} but margin {m}");
        }
        if m < -1e-6 {
            outside += 1;
            // The region is no larger than the hull: its supporting hyperplane at the
            // projection touches the curve, max_phi c . gamma = c . proj(p).
            let pr = project(&lp).unwrap();
            let q = to_array(&pr.point);
            let c: [f64; 4] = std::array::from_fn(|j| z[j] - q[j]);
            let norm = dot(c, c).sqrt();
            let c = c.map(|v| v / norm);
            assert!(
                (support(c) - dot(c, q)).abs() < 1e-6,
                "{z:?}: support {} vs {}",
                support(c),
                dot(c, q)
            );
        }
    }
    assert!(outside > 200, "only {outside} of 300 box points outside");
}

#[test]
fn the_issues_scalar_form_agrees_with_the_cone() {
    // det T >= 0, |z1| <= 1, -1 <= zeta10 <= 1 (the issue) versus T >= 0 (the cone), and the
    // determinant formula against the 3 x 3 complex determinant.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut disagreements = 0;
    for _ in 0..100_000 {
        let z: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.1..1.1));
        let lp = from_array(z);
        let m = margin(&lp);
        if m.abs() < 1e-9 {
            continue;
        }
        let issue = toeplitz_determinant(&lp) >= 0.0
            && z[0] * z[0] + z[2] * z[2] <= 1.0
            && (-1.0..=1.0).contains(&z[1]);
        if issue != (m >= 0.0) {
            disagreements += 1;
        }
        // det of the Hermitian matrix = product of its eigenvalues = sqrt(det R).
        let r = embedding(&lp);
        let a = faer::Mat::from_fn(6, 6, |i, j| r[i][j]);
        let det_r = a.determinant();
        let det = toeplitz_determinant(&lp);
        assert!(
            (det * det - det_r).abs() < 1e-10,
            "{z:?}: {det}^2 vs {det_r}"
        );
    }
    assert_eq!(disagreements, 0);
}

#[test]
fn the_real_form_has_the_eigenvalues_and_determinant_of_t() {
    // M = Q^H T Q with Q unitary: the spectrum of T, which the 6 x 6 embedding has twice.
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for _ in 0..2000 {
        let z: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.3..1.3));
        let lp = from_array(z);
        let m = real_form(&lp);
        let em = faer::Mat::from_fn(3, 3, |i, j| m[i][j]);
        let er = faer::Mat::from_fn(6, 6, |i, j| embedding(&lp)[i][j]);
        let mut ev_m = em.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        let ev_r = er.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        ev_m.sort_by(f64::total_cmp);
        for (k, pair) in ev_r.chunks(2).enumerate() {
            assert!((pair[0] - ev_m[k]).abs() < 1e-12 && (pair[1] - ev_m[k]).abs() < 1e-12);
        }
        assert!((em.determinant() - toeplitz_determinant(&lp)).abs() < 1e-12);
    }
}

#[test]
fn svec_is_an_isometry() {
    let a = embedding(&from_array([0.1, -0.3, 0.4, 0.2]));
    let b = embedding(&from_array([-0.5, 0.2, 0.1, 0.6]));
    let (va, vb) = (svec(&a), svec(&b));
    let inner: f64 = va.iter().zip(vb.iter()).map(|(x, y)| x * y).sum();
    let trace: f64 = (0..6)
        .map(|i| (0..6).map(|j| a[i][j] * b[j][i]).sum::<f64>())
        .sum();
    assert!((inner - trace).abs() < 1e-14);
}

/// The KKT conditions of min 1/2 |z - p|^2 s.t. R(z) >= 0 with Clarabel's dual Z.
fn check_kkt(p: [f64; 4], tol: f64) {
    let pr = project(&from_array(p)).unwrap();
    assert!(pr.warning.is_none(), "{:?}", pr.warning);
    let z = to_array(&pr.point);
    // Primal feasibility.
    assert!(contains(&pr.point, 1e-8), "projection of {p:?} infeasible");
    // Dual feasibility Z >= 0.
    assert!(min_eigenvalue(&pr.dual) >= -1e-8);
    // Stationarity: z - p = sum_j trace(M_j Z) e_j, M_j = M(e_j) - M(0).
    let r0 = real_form(&LaminationParameters::default());
    for j in 0..4 {
        let mut e = [0.0; 4];
        e[j] = 1.0;
        let rj = real_form(&from_array(e));
        let tr: f64 = (0..3)
            .map(|a| {
                (0..3)
                    .map(|b| (rj[a][b] - r0[a][b]) * pr.dual[b][a])
                    .sum::<f64>()
            })
            .sum();
        assert!(
            (z[j] - p[j] - tr).abs() < tol,
            "stationarity {j}: {} vs {tr}",
            z[j] - p[j]
        );
    }
    // Complementarity trace(R(z) Z) = 0.
    let rz = real_form(&pr.point);
    let comp: f64 = (0..3)
        .map(|a| (0..3).map(|b| rz[a][b] * pr.dual[b][a]).sum::<f64>())
        .sum();
    assert!(comp.abs() < tol, "complementarity {comp}");
}

#[test]
fn projection_is_feasible_and_optimal() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // Feasible points from random stacks, for the variational inequality.
    let feasible: Vec<[f64; 4]> = (0..2000)
        .map(|_| {
            let a: Vec<f64> = (0..6).map(|_| rng.random_range(-90.0..90.0)).collect();
            to_array(&stack_lp(&a))
        })
        .collect();
    for _ in 0..50 {
        let p: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.5..1.5));
        check_kkt(p, 1e-6);
        let z = to_array(&project(&from_array(p)).unwrap().point);
        // Projection onto a convex set: (p - z) . (q - z) <= 0 for every feasible q.
        for q in &feasible {
            let v: f64 = (0..4).map(|j| (p[j] - z[j]) * (q[j] - z[j])).sum();
            assert!(v <= 1e-6, "{p:?} -> {z:?}: (p - z).(q - z) = {v}");
        }
    }
    // Inside points project onto themselves.
    for q in feasible.iter().take(50) {
        let z = to_array(&project(&from_array(*q)).unwrap().point);
        for j in 0..4 {
            assert!((z[j] - q[j]).abs() < 1e-6, "{q:?} moved to {z:?}");
        }
    }
}

#[test]
fn non_finite_input_is_rejected_with_its_name() {
    let err = project(&from_array([0.0, f64::NAN, 0.0, 0.0])).unwrap_err();
    assert!(err.to_string().contains("zeta10"), "{err}");
}
