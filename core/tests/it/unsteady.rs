//! Unsteady strip theory (docs/model.md section 12): the uniform wing section against the
//! closed-form beam and the published Goland wing, the finite-state model against the p-k
//! method with the exact Theodorsen function, the quasi-steady limit, the paper's plates under
//! both models, and the free response of the augmented system.

use crate::common::unsteady;
use towsteer_core::aero::theodorsen::{jones, theodorsen};
use towsteer_core::aero::StripTheory;
use towsteer_core::aero::{UnsteadyMatrices, UnsteadySystem};
use towsteer_core::response::Discretisation;
use towsteer_core::structure::ritz::Quadrature;
use towsteer_core::structure::section::WingSection;
use towsteer_core::{Aerodynamics, Design, PlateModel, Settings};

use crate::common::rel;

const TAU: f64 = std::f64::consts::TAU;

/// The largest relative error |C_J - C| / |C| of Jones' approximation near the flutter reduced
/// frequencies here (k = 0.1..1; `theodorsen::tests::jones_error_is_small`).
const JONES_ERROR: f64 = 0.0234;

/// With the centre of gravity on the elastic axis bending and torsion decouple, and the Ritz
/// frequencies converge to the closed-form uniform-cantilever values (beta_n L)^2 sqrt(EI /
/// (m L^4)) and (2n - 1) pi / 2 sqrt(GJ / (I_alpha L^2)) of the Goland data: 49.490, 310.145
/// (bending) and 87.092, 261.275 rad/s (torsion), to 1e-8 relative at M = 12.
#[test]
fn uncoupled_section_matches_the_closed_form() {
    let g = WingSection::goland();
    let (bend, tors) = g.uncoupled_frequencies();
    // Independent arithmetic: 1.8751^2 sqrt(9.77e6 / (35.71 * 6.096^4)) = 49.49 rad/s,
    // pi/2 sqrt(0.987e6 / (8.64 * 6.096^2)) = 87.09 rad/s.
    assert!((bend[0] - 49.49).abs() < 0.01 && (tors[0] - 87.09).abs() < 0.01);
    let decoupled = WingSection {
        centre_of_gravity: g.elastic_axis,
        terms: 12,
        ..g.clone()
    };
    let w = decoupled.natural_frequencies().unwrap();
    let mut want = [bend[0], tors[0], tors[1], bend[1]];
    want.sort_by(f64::total_cmp);
    for (got, want) in w.iter().zip(want) {
        assert!(rel(*got, want) < 1e-8, "{got} vs {want}");
    }
}

/// The coupled Goland frequencies: converged in M (from above; M = 8, 12, 16 agree to 1e-7), 48.152,
/// 95.703, 243.735 rad/s. The first lies below the uncoupled first bending 49.490 rad/s, as it
/// must (the Rayleigh quotient of the pure bending mode bounds it); the published 49.6 rad/s
/// lies above that bound, so it cannot be the coupled frequency of these data. I_alpha is about
/// the elastic axis: so taken, the torsion-dominated second frequency is 95.70 rad/s against the
/// published 97.0 (-1.3 %); taken about the centre of gravity (I_ea = 8.64 + m x_cg^2 = 9.834)
/// it would be 89.08 (-8.2 %). Published (Patil, Hodges & Cesnik 2001): 49.6, 97.0, 248.9.
#[test]
fn goland_frequencies_converge_and_explain_the_published_ones() {
    let g = WingSection::goland();
    let at = |terms: usize| {
        WingSection {
            terms,
            gauss_points: 40,
            ..g.clone()
        }
        .natural_frequencies()
        .unwrap()
    };
    let reference = at(16);
    // Monotone convergence from above (Rayleigh-Ritz): third frequency 244.335 (M = 4),
    // 243.7361 (6), 243.73452 (8), 243.734523 (10, 12, 16).
    for (m, tol) in [(4, 3e-3), (6, 1e-5), (8, 1e-7), (12, 1e-9)] {
        let w = at(m);
        for i in 0..3 {
            assert!(w[i] >= reference[i] * (1.0 - 1e-10), "M = {m}, mode {i}");
            assert!(rel(w[i], reference[i]) < tol, "M = {m}, mode {i}");
        }
    }
    for (got, want) in reference.iter().zip([48.152, 95.703, 243.735]) {
        assert!((got - want).abs() < 1e-3, "{got} vs {want}");
    }
    let (bend, _) = g.uncoupled_frequencies();
    assert!(reference[0] < bend[0] && 49.6 > bend[0]);
    for (got, published) in reference.iter().zip([49.6, 97.0, 248.9]) {
        assert!(rel(*got, published) < 0.03, "{got} vs {published}");
    }
    let x = g.cg_offset();
    let about_cg = WingSection {
        inertia_per_length: g.inertia_per_length + g.mass_per_length * x * x,
        ..g.clone()
    };
    let w = about_cg.natural_frequencies().unwrap();
    assert!(rel(w[1], 97.0) > 0.08, "{}", w[1]);
}

/// The Goland wing flutters at 137 m/s and 70.7 rad/s (published, strip theory with Theodorsen's
/// C(k)). Finite state (Jones): 137.335 m/s, 69.346 rad/s; p-k with the exact C(k): 136.950 m/s,
/// 70.018 rad/s. Both within 1 % in speed and 2 % in frequency of the published values; they
/// differ by 0.28 % in speed and 0.96 % in frequency, within the 2.3 % error of Jones' C(k) at
/// the flutter reduced frequency k = 0.47; and the p-k method with Jones' C(k) instead of the
/// exact one reproduces the finite-state flutter point to 1e-8 (the finite-state model is exact
/// on the imaginary axis), which checks the lag-state algebra.
#[test]
fn goland_flutter_by_finite_state_and_pk() {
    let sys = UnsteadySystem::section(&WingSection::goland()).unwrap();
    let fs = sys.analyse(250.0, 0.0).unwrap();
    assert!(fs.divergence_speed.is_none());
    let fs = fs.flutter.unwrap();
    let pk = sys.pk_flutter(&theodorsen, 4, 1.0, 250.0).unwrap().unwrap();
    let pkj = sys.pk_flutter(&jones, 4, 1.0, 250.0).unwrap().unwrap();
    let (w_fs, w_pk) = (fs.frequency_hz * TAU, pk.frequency_hz * TAU);
    for (v, w) in [(fs.speed, w_fs), (pk.speed, w_pk)] {
        assert!(rel(v, 137.0) < 0.01, "speed {v}");
        assert!(rel(w, 70.7) < 0.02, "frequency {w}");
    }
    assert!((fs.speed - 137.335).abs() < 5e-3 && (w_fs - 69.346).abs() < 5e-3);
    assert!((pk.speed - 136.950).abs() < 5e-3 && (w_pk - 70.018).abs() < 5e-3);
    assert!(rel(fs.speed, pk.speed) < JONES_ERROR);
    assert!(rel(w_fs, w_pk) < JONES_ERROR);
    assert!(
        rel(pkj.speed, fs.speed) < 1e-8,
        "{} vs {}",
        pkj.speed,
        fs.speed
    );
    assert!(rel(pkj.frequency_hz, fs.frequency_hz) < 1e-8);
    assert_eq!(pk.mode, 1, "the torsion-dominated second mode flutters");
}

/// The Goland finite-state flutter speed converges in M: M = 6, 8, 12 agree with M = 10 to 1e-5.
#[test]
fn goland_flutter_converges_in_m() {
    let at = |terms: usize| {
        let s = WingSection {
            terms,
            ..WingSection::goland()
        };
        UnsteadySystem::section(&s)
            .unwrap()
            .analyse(250.0, 0.0)
            .unwrap()
            .flutter
            .unwrap()
            .speed
    };
    let reference = at(10);
    for m in [6, 8, 12] {
        assert!(rel(at(m), reference) < 1e-5, "M = {m}");
    }
}

/// The quasi-steady limit: with C(k) = 1, no apparent mass, the downwash at the aerodynamic
/// centre and the paper's M_thetadot, the unsteady strip matrices of the plate are today's
/// quasi-steady B and C (the same integrals summed in another order: equal to 1e-14 of the
/// largest entry), at M = 6, 12 and 20 and with another tip-loss exponent and eccentricity.
#[test]
fn quasi_steady_limit_reproduces_the_strip_theory() {
    for settings in [
        Settings::default(),
        Settings {
            terms: 6,
            ..Settings::default()
        },
        Settings {
            terms: 20,
            tip_loss_exponent: 2.0,
            eccentricity: 0.1,
            pitch_damping: -2.0,
            ..Settings::default()
        },
    ] {
        let quad = Quadrature::new(settings.terms, settings.gauss_points);
        let strip = StripTheory {
            span: settings.span,
            chord: settings.chord,
            lift_slope: settings.lift_slope,
            tip_loss_exponent: settings.tip_loss_exponent,
            eccentricity: settings.eccentricity,
            pitch_damping: settings.pitch_damping,
        };
        let (b, c) = strip.matrices(&quad);
        let (bu, cu) =
            UnsteadyMatrices::plate(&settings, &quad).quasi_steady(settings.pitch_damping);
        for (x, y) in [(&b, &bu), (&c, &cu)] {
            let n = x.nrows();
            let scale = (0..n)
                .flat_map(|i| (0..n).map(move |j| (i, j)))
                .map(|(i, j)| x[(i, j)].abs())
                .fold(0.0, f64::max);
            for i in 0..n {
                for j in 0..n {
                    assert!((x[(i, j)] - y[(i, j)]).abs() <= 1e-14 * scale, "({i}, {j})");
                }
            }
        }
    }
}

/// The paper's plates under both models (M = 12). Unsteady (finite state): C1 36.784 m/s, C2 48.705, C1 steered
/// 36.050, C2 steered 47.189; the p-k method with Jones' C(k) reproduces each to 1e-7 and with
/// the exact C(k) gives 37.001, 48.599, 34.182, 47.157. The steered C1 optimum sits on a hump
/// (docs/model.md section 6), where the speed is far more sensitive to C(k): there the two
/// differ by 5.5 %, elsewhere by at most 0.6 %, within Jones' error.
#[test]
fn plates_under_both_models() {
    let model = PlateModel::new(Settings::default()).unwrap();
    let cases = [
        (Design::c1(), 36.784, 37.001),
        (Design::c2(), 48.705, 48.599),
        (
            Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83),
            36.050,
            34.182,
        ),
        (
            Design::new(vec![-45.0, 45.0, 45.0], -12.0, 13.69),
            47.189,
            47.157,
        ),
    ];
    for (design, v_fs, v_pk) in cases {
        let q = model.analyse(&design).unwrap();
        let u = unsteady(&model).analyse(&design).unwrap();
        assert_eq!(
            u.divergence_speed,
            q.divergence_speed.map(|_| u.divergence_speed.unwrap())
        );
        if let (Some(a), Some(b)) = (u.divergence_speed, q.divergence_speed) {
            assert!(rel(a, b) < 1e-9, "divergence is static: C(0) = 1");
        }
        assert!(u.unconverged.is_none(), "{design:?}: converged in M");
        eprintln!(
            "{design:?}: {} dense solves of the 4n state matrix",
            u.scan_speeds
        );
        let f = u.flutter.unwrap();
        assert!((f.speed - v_fs).abs() < 2e-3, "{design:?}: {}", f.speed);
        let sys = model.unsteady_system(&design).unwrap();
        let pkj = sys.pk_flutter(&jones, 6, 0.25, 150.0).unwrap().unwrap();
        assert!(
            rel(pkj.speed, f.speed) < 1e-7,
            "{} vs {}",
            pkj.speed,
            f.speed
        );
        let pk = sys
            .pk_flutter(&theodorsen, 6, 0.25, 150.0)
            .unwrap()
            .unwrap();
        assert!((pk.speed - v_pk).abs() < 2e-3, "{design:?}: {}", pk.speed);
    }
}

/// The free response of the finite-state model (exact zero-order-hold stepping of its 4n state
/// matrix) grows above and decays below the Goland flutter speed at the rate of the state
/// matrix's least-damped oscillatory eigenvalue (to 2 % over 30 s).
#[test]
fn free_response_follows_the_least_damped_root() {
    let sys = UnsteadySystem::section(&WingSection {
        terms: 6,
        ..WingSection::goland()
    })
    .unwrap();
    let vf = sys.analyse(250.0, 0.0).unwrap().flutter.unwrap().speed;
    let n = sys.state_dim();
    for v in [0.9 * vf, 1.1 * vf] {
        let s = sys.state_matrix(v);
        let m = faer::Mat::from_fn(n, n, |i, j| s[i * n + j]);
        let rate = m
            .eigenvalues()
            .unwrap()
            .iter()
            .filter(|z| z.im > 1.0)
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        let dt = 2e-3;
        let d = Discretisation::zero_order_hold(&s, &vec![0.0; n], n, dt).unwrap();
        let mut x: Vec<f64> = (0..n).map(|i| ((i * 7 + 3) % 11) as f64 / 11.0).collect();
        let mut y = vec![0.0; n];
        // Peak norms over the last two 5 s windows of a 30 s run.
        let mut peaks = [0.0f64; 2];
        let steps = (30.0 / dt) as usize;
        for step in 0..steps {
            d.step(&x, 0.0, &mut y);
            std::mem::swap(&mut x, &mut y);
            let t = (step + 1) as f64 * dt;
            let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            if (20.0..25.0).contains(&t) {
                peaks[0] = peaks[0].max(norm);
            } else if t >= 25.0 {
                peaks[1] = peaks[1].max(norm);
            }
        }
        let measured = (peaks[1] / peaks[0]).ln() / 5.0;
        assert!(
            (measured - rate).abs() < 0.02 * rate.abs().max(0.05),
            "V = {v}: measured {measured} vs eigenvalue {rate}"
        );
        assert_eq!(measured > 0.0, v > vf);
    }
}

/// Section data outside their ranges are rejected with a message naming the value and the range.
#[test]
fn bad_sections_are_rejected() {
    let g = WingSection::goland();
    let e = WingSection {
        elastic_axis: 1.3,
        ..g.clone()
    }
    .validate()
    .unwrap_err();
    assert_eq!(e.to_string(), "elastic_axis must lie in [0, 1], got 1.3");
    let e = WingSection {
        inertia_per_length: 0.5,
        ..g.clone()
    }
    .validate()
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("inertia_per_length (about the elastic axis)"),
        "{e}"
    );
    let e = WingSection {
        bending_stiffness: -1.0,
        ..g.clone()
    }
    .validate()
    .unwrap_err();
    assert_eq!(e.to_string(), "bending_stiffness must be positive, got -1");
    assert!(UnsteadySystem::section(&WingSection {
        terms: 0,
        ..g.clone()
    })
    .is_err());
    let sys = UnsteadySystem::section(&g).unwrap();
    let e = sys.analyse(-5.0, 0.0).unwrap_err();
    assert_eq!(e.to_string(), "v_max must be positive, got -5");
    let e = sys.analyse(150.0, f64::NAN).unwrap_err();
    assert_eq!(
        e.to_string(),
        "damping_required must be a finite number, got NaN"
    );
    let e = sys.pk_flutter(&theodorsen, 4, 0.0, 150.0).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("p-k speed step must lie in [0.0015, 150], got 0"),
        "{e}"
    );
    let e = sys.pk_flutter(&theodorsen, 0, 1.0, 150.0).unwrap_err();
    assert_eq!(e.to_string(), "p-k modes must lie in [1, 20], got 0");
    assert_eq!(
        "unsteady".parse::<Aerodynamics>(),
        Ok(Aerodynamics::Unsteady)
    );
    assert!("steady"
        .parse::<Aerodynamics>()
        .unwrap_err()
        .contains("quasi-steady or unsteady"));
    assert_eq!(Aerodynamics::Unsteady.state_dim(24), 96);
}

/// The plate's unsteady flutter speed converges in M like the quasi-steady one (docs/model.md
/// section 4): C1 and C2 at M = 10 and 16 agree with M = 12 to 1e-4.
#[test]
fn plate_unsteady_flutter_converges_in_m() {
    for design in [Design::c1(), Design::c2()] {
        let at = |terms: usize| {
            unsteady(
                &PlateModel::new(Settings {
                    terms,
                    ..Settings::default()
                })
                .unwrap(),
            )
            .analyse(&design)
            .unwrap()
            .flutter
            .unwrap()
            .speed
        };
        let reference = at(12);
        for m in [10, 16] {
            let v = at(m);
            assert!(
                rel(v, reference) < 1e-4,
                "{design:?} M = {m}: {v} vs {reference}"
            );
        }
    }
}

/// The generic state-matrix scan (`stability::state`) on the quasi-steady state matrix finds
/// what the tracked, hump-safe search finds: C1 at 31.149 m/s, C2 at 39.470, and the hump case
/// [0/-45/45]s, T0 = -11.062, T1 = 61.581, whose damping is positive only on 34.40..34.95 m/s,
/// narrower than two grid steps (docs/model.md section 6), to 1e-6 relative.
#[test]
fn the_state_scan_agrees_with_the_tracked_search() {
    use towsteer_core::stability::state::{state_flutter, StateScan};
    let model = PlateModel::new(Settings::default()).unwrap();
    for design in [
        Design::c1(),
        Design::c2(),
        Design::new(vec![0.0, -45.0, 45.0], -11.062, 61.581),
    ] {
        let tracked = model.analyse(&design).unwrap().flutter.unwrap();
        let modal = model.modal(&design).unwrap();
        let n = 2 * modal.n;
        let (f, _) = state_flutter(
            n,
            |v, s| {
                let m = modal.state_matrix(v, modal.n);
                for i in 0..n {
                    for j in 0..n {
                        s[i * n + j] = m[(i, j)];
                    }
                }
            },
            &StateScan::default(),
        )
        .unwrap();
        let f = f.unwrap();
        assert!(
            rel(f.speed, tracked.speed) < 1e-6,
            "{design:?}: {} vs {}",
            f.speed,
            tracked.speed
        );
        assert!(rel(f.frequency_hz, tracked.frequency_hz) < 1e-5);
    }
}

/// The minimal lag realisation (lag states on the r = rank [Wt D] downwash coordinates: r = M
/// for the plate, M + 1 for the section, whose bending and torsion functions span the
/// polynomials of degree 1..M+1) has the flutter points of the per-coordinate 4n form to 1e-9.
#[test]
fn the_minimal_lag_realisation_has_the_same_flutter_points() {
    use towsteer_core::stability::state::{state_flutter, StateScan};
    let model = PlateModel::new(Settings::default()).unwrap();
    let plate = model
        .unsteady_system(&Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83))
        .unwrap();
    assert_eq!(plate.minimal_state_dim(), 72);
    let goland = UnsteadySystem::section(&WingSection::goland()).unwrap();
    assert_eq!(goland.minimal_state_dim(), 40 + 22);
    for (sys, v_max) in [(&plate, 150.0), (&goland, 250.0)] {
        let scan = StateScan {
            v_min: v_max / 300.0,
            v_max,
            step: v_max / 300.0,
            damping_required: 0.0,
        };
        let n = sys.state_dim();
        let (full, _) =
            state_flutter(n, |v, s| s.copy_from_slice(&sys.state_matrix(v)), &scan).unwrap();
        let minimal = sys.analyse(v_max, 0.0).unwrap().flutter.unwrap();
        let full = full.unwrap();
        assert!(
            rel(minimal.speed, full.speed) < 1e-9,
            "{} vs {}",
            minimal.speed,
            full.speed
        );
        assert!(rel(minimal.frequency_hz, full.frequency_hz) < 1e-8);
    }
}

/// The p-k sweep takes speeds that rise from above 0 and says so when they do not.
#[test]
fn a_pk_sweep_needs_rising_positive_speeds() {
    use towsteer_core::{
        aero::theodorsen::theodorsen, structure::section::WingSection, UnsteadySystem,
    };
    let sys = UnsteadySystem::section(&WingSection::goland()).unwrap();
    for bad in [&[0.0][..], &[10.0, 10.0], &[10.0, 5.0], &[f64::NAN]] {
        let e = sys.pk_sweep(&theodorsen, 3, bad).unwrap_err().to_string();
        assert!(
            e.contains("each above the one before, the first above 0"),
            "{bad:?}: {e}"
        );
    }
    assert_eq!(
        sys.pk_sweep(&theodorsen, 3, &[10.0, 20.0]).unwrap().len(),
        2
    );
}

/// The p-k sweep follows each branch by the continuity of its eigenvector (issue 31): on the
/// Goland wing's lowest 12 modes, which include the close pair at 144.09 and 151.55 Hz that
/// following the nearest root merged into one (both branches reported 151.55 Hz from the first
/// speed on), every branch starts near its own in-vacuo frequency (from the structure alone: at
/// 2.5 m/s 2-5 % below it, by the air's apparent mass, and in the same order), no two
/// branches share a root at any speed, each moves by less than 5 % in frequency between speeds
/// 2.5 m/s apart (neighbouring branches are 5-100 % apart), the result does not depend on how the speeds
/// are requested (every 12.5 m/s against every 2.5 m/s, to 1e-7), and the torsion-bending
/// branch crosses zero damping at the p-k flutter speed, 136.95 m/s.
#[test]
fn the_pk_sweep_keeps_each_branch_on_its_own_root() {
    use towsteer_core::{
        aero::theodorsen::theodorsen, structure::section::WingSection, AeroelasticSystem,
        UnsteadySystem,
    };
    let section = WingSection::goland();
    let sys = UnsteadySystem::section(&section).unwrap();
    let (a, e) = section.structure().unwrap();
    let n = a.nrows();
    let zero = faer::Mat::<f64>::zeros(n, n);
    let in_vacuo = AeroelasticSystem::new(a, zero.clone(), zero, e, 1.225)
        .unwrap()
        .modal()
        .unwrap()
        .natural_frequencies_hz();
    let modes = 12;
    let fine: Vec<f64> = (1..=62).map(|i| 2.5 * i as f64).collect();
    let pts = sys.pk_sweep(&theodorsen, modes, &fine).unwrap();
    for (m, f0) in in_vacuo.iter().take(modes).enumerate() {
        let (f, _) = pts[0].modes[m].unwrap();
        // Below its own in-vacuo frequency by the air's apparent mass (2-5 %), and above the
        // branch below it.
        assert!(
            f < *f0 && f > 0.94 * f0,
            "mode {m}: {f} Hz against {f0} Hz in vacuo"
        );
        if m > 0 {
            assert!(
                f > pts[0].modes[m - 1].unwrap().0,
                "mode {m} below mode {}",
                m - 1
            );
        }
    }
    for (p, q) in pts.iter().zip(&pts[1..]) {
        let here: Vec<f64> = q.modes.iter().map(|m| m.unwrap().0).collect();
        for (i, fi) in here.iter().enumerate() {
            for fj in &here[i + 1..] {
                assert!(
                    (fi - fj).abs() > 1e-6 * fi,
                    "{} m/s: two branches at {fi} Hz",
                    q.speed
                );
            }
            let before = p.modes[i].unwrap().0;
            assert!(
                (fi - before).abs() < 0.05 * before,
                "mode {i} jumps at {} m/s",
                q.speed
            );
        }
    }
    let coarse: Vec<f64> = (1..=12).map(|i| 12.5 * i as f64).collect();
    let sparse = sys.pk_sweep(&theodorsen, modes, &coarse).unwrap();
    for p in &sparse {
        let q = pts
            .iter()
            .find(|q| (q.speed - p.speed).abs() < 1e-9)
            .unwrap();
        for (a, b) in p.modes.iter().zip(&q.modes) {
            let ((fa, za), (fb, zb)) = (a.unwrap(), b.unwrap());
            assert!(
                (fa - fb).abs() < 1e-7 * fb && (za - zb).abs() < 1e-7,
                "{} m/s",
                p.speed
            );
        }
    }
    let zeta = |v: f64| {
        pts.iter().find(|p| p.speed == v).unwrap().modes[1]
            .unwrap()
            .1
    };
    assert!(zeta(135.0) > 0.0 && zeta(137.5) < 0.0);
}
