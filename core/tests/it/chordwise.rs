//! Chordwise bending (docs/model.md section 15): N = 2 is the paper's chordwise-rigid model to
//! the last digit; with more chordwise terms the Ritz solution converges in M and N to the full
//! plate of an independent code (`full_plate.rs`), to Leissa's isotropic cantilever, and the
//! instability speeds to those of issue 34.

use faer::Mat;
use towsteer_core::structure::laminate::Laminate;
use towsteer_core::structure::ritz::{mass_matrix, stiffness_matrix, Quadrature};
use towsteer_core::{Design, PlateModel, Settings};

use crate::common::{on_two_threads, rel};
use crate::full_plate;

fn model(terms: usize, chord_terms: usize) -> PlateModel {
    PlateModel::new(Settings {
        terms,
        chord_terms,
        ..Settings::default()
    })
    .expect("valid settings")
}

fn frequencies(settings: &Settings, design: &Design) -> Vec<f64> {
    PlateModel::new(settings.clone())
        .expect("valid settings")
        .modal(design)
        .expect("modal system")
        .natural_frequencies_hz()
}

/// The mass and stiffness of the chordwise-rigid plate as the paper's closed forms give them
/// (docs/model.md section 4), in the arithmetic of their direct assembly:
/// A_(k0,l0) = rho h c s int f_k f_l, A_(k1,l1) = rho h c/12 s int f_k f_l,
/// E_(k0,l0) = c/s^3 int D11 f_k'' f_l'', E_(k0,l1) = 2/s^2 int D16 f_k'' f_l',
/// E_(k1,l1) = c/(12 s^3) int D11 f_k'' f_l'' + 4/(c s) int D66 f_k' f_l'.
fn chordwise_rigid(quad: &Quadrature, s: f64, c: f64, lam: &Laminate) -> (Mat<f64>, Mat<f64>) {
    let m = quad.terms();
    let b = &quad.basis;
    let g1 = quad.gram(&b.f, &b.f, |_, _| 1.0);
    let mut a = Mat::<f64>::zeros(2 * m, 2 * m);
    for k in 0..m {
        for l in 0..m {
            a[(k, l)] = 1.0 * c * s * g1[(k, l)];
            a[(m + k, m + l)] = 1.0 * c / 12.0 * s * g1[(k, l)];
        }
    }
    let (mut bend, mut couple, mut shear) = (vec![0.0; m * m], vec![0.0; m * m], vec![0.0; m * m]);
    for (p, (&xi, &w)) in b.points.iter().zip(&quad.weights).enumerate() {
        let d = lam.bending_at(xi);
        let (w11, w16, w66) = (
            w * d[0] / (s * s * s),
            w * 2.0 * d[3] / (s * s),
            w * 4.0 * d[5] / (c * s),
        );
        for k in 0..m {
            let (f2k, f1k) = (b.d2f[p * m + k], b.df[p * m + k]);
            let (a11, a16, a66) = (w11 * f2k, w16 * f2k, w66 * f1k);
            for l in 0..m {
                bend[k * m + l] += a11 * b.d2f[p * m + l];
                couple[k * m + l] += a16 * b.df[p * m + l];
                shear[k * m + l] += a66 * b.df[p * m + l];
            }
        }
    }
    let mut e = Mat::<f64>::zeros(2 * m, 2 * m);
    for k in 0..m {
        for l in 0..m {
            let kl = k * m + l;
            e[(k, l)] = c * bend[kl];
            e[(k, m + l)] = couple[kl];
            e[(m + l, k)] = couple[kl];
            e[(m + k, m + l)] = c / 12.0 * bend[kl] + shear[kl];
        }
    }
    (a, e)
}

/// N = 2 assembles exactly the chordwise-rigid matrices of the paper's model, bit for bit, for
/// straight and steered laminates at M = 1, 6, 12 and 20; the aerodynamic matrices and the gust
/// and tip rows have no entries beyond the first 2M coordinates at any N.
#[test]
fn two_chordwise_terms_are_the_chordwise_rigid_model_bit_for_bit() {
    let designs = [
        Design::c1(),
        Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83),
        Design::new(vec![-45.0, 45.0, 45.0], -12.0, 13.69),
        Design::new(vec![30.0, -60.0, 10.0], 20.0, -40.0),
    ];
    for terms in [1, 6, 12, 20] {
        let s = Settings {
            terms,
            ..Settings::default()
        };
        let quad = Quadrature::of(&s);
        assert_eq!(quad.dofs(), 2 * terms);
        let unit = mass_matrix(&quad, s.span, s.chord, 1.0);
        for d in &designs {
            let lam = Laminate::new(&s, d);
            let (a, e) = chordwise_rigid(&quad, s.span, s.chord, &lam);
            let mut ours = Mat::<f64>::zeros(2 * terms, 2 * terms);
            stiffness_matrix(&quad, &lam, s.span, s.chord, &mut ours);
            assert!(ours == e, "stiffness, M = {terms}, {d:?}");
            assert!(unit == a, "mass, M = {terms}");
        }
    }
    let rigid = model(8, 2);
    let flexible = model(8, 6);
    let (sr, sf) = (
        rigid.system(&Design::c1()).unwrap(),
        flexible.system(&Design::c1()).unwrap(),
    );
    let n = 16;
    for i in 0..48 {
        for j in 0..48 {
            let inside = i < n && j < n;
            let (b, c) = (sf.aero_damping()[(i, j)], sf.aero_stiffness()[(i, j)]);
            if inside {
                assert_eq!(
                    (b, c),
                    (sr.aero_damping()[(i, j)], sr.aero_stiffness()[(i, j)])
                );
            } else {
                assert_eq!((b, c), (0.0, 0.0), "({i}, {j})");
            }
        }
    }
    let (g, (w, t)) = (flexible.gust_forcing(), flexible.tip_rows());
    assert_eq!(g[..n], rigid.gust_forcing()[..]);
    assert_eq!(
        (&w[..n], &t[..n]),
        (&rigid.tip_rows().0[..], &rigid.tip_rows().1[..])
    );
    assert!(g[n..]
        .iter()
        .chain(&w[n..])
        .chain(&t[n..])
        .all(|&v| v == 0.0));
}

/// The core and the independent full-plate code (`full_plate.rs`: Bardell-type functions, a
/// two-dimensional Gauss rule, D by the ply sum) span the same space at M = P, N = Q: their
/// first twelve natural frequencies agree to 1e-8 relative on an isotropic square plate, a
/// specially orthotropic and a steered angle-ply laminate.
#[test]
fn the_core_and_an_independent_full_plate_code_agree_in_the_same_space() {
    let cases = [
        (isotropic_square().0, Design::new(vec![0.0], 0.0, 0.0)),
        (
            Settings::default(),
            Design::new(vec![0.0, 0.0, 90.0], 0.0, 0.0),
        ),
        (
            Settings::default(),
            Design::new(vec![-45.0, 45.0, 45.0], -12.0, 13.69),
        ),
    ];
    for (m, n) in [(6, 4), (8, 6), (5, 9)] {
        for (base, design) in &cases {
            let s = Settings {
                terms: m,
                chord_terms: n,
                ..base.clone()
            };
            let ours = frequencies(&s, design);
            let reference = full_plate::frequencies(&s, design, m, n);
            for (i, (a, b)) in ours.iter().zip(&reference).take(12).enumerate() {
                assert!(
                    rel(*a, *b) < 1e-8,
                    "M = {m}, N = {n}, {design:?}, mode {i}: {a} vs {b}"
                );
            }
        }
    }
}

/// An isotropic square plate (side 0.2 m, E = 70 GPa, nu = 0.3, 2 mm, 2700 kg/m^3) and its
/// flexural rigidity D = E h^3 / (12 (1 - nu^2)) and surface density rho h.
fn isotropic_square() -> (Settings, f64, f64) {
    let (e, nu, t) = (70e9, 0.3, 1e-3);
    let s = Settings {
        span: 0.2,
        chord: 0.2,
        ply_thickness: t,
        e1: e,
        e2: e,
        g12: e / (2.0 * (1.0 + nu)),
        nu12: nu,
        density: 2700.0,
        ..Settings::default()
    };
    let h = 2.0 * t;
    (s, e * h.powi(3) / (12.0 * (1.0 - nu * nu)), 2700.0 * h)
}

/// The cantilevered isotropic square plate against Leissa (1969, *Vibration of Plates*,
/// NASA SP-160, Table 4.60 for nu = 0.3: omega a^2 sqrt(rho h / D) = 3.492, 8.525, 21.43,
/// 27.33, 31.11, from a short series): with M = 20, N = 8 the frequency parameters lie 0.1 to
/// 0.8 % below them (3.4715, 8.5081, 21.290, 27.200, 30.962: 0.6, 0.2, 0.7, 0.5, 0.5 % below;
/// a converged Ritz solution is 0.2-0.6 % below that short series), and within 3e-4 of the
/// independent full plate converged at 30 x 14 terms (the square plate is not slender, so its
/// chordwise series converges more slowly than the paper's plates: 2.1e-4 on the fifth mode).
#[test]
fn the_isotropic_square_cantilever_matches_leissa() {
    let (base, d, rho_h) = isotropic_square();
    let design = Design::new(vec![0.0], 0.0, 0.0);
    let s = Settings {
        terms: 20,
        chord_terms: 8,
        ..base.clone()
    };
    let a = s.span;
    let lambda = |f: f64| std::f64::consts::TAU * f * a * a * (rho_h / d).sqrt();
    let ours: Vec<f64> = frequencies(&s, &design)
        .iter()
        .map(|&f| lambda(f))
        .collect();
    let converged: Vec<f64> = full_plate::frequencies(&s, &design, 30, 14)
        .iter()
        .map(|&f| lambda(f))
        .collect();
    let leissa = [3.492, 8.525, 21.43, 27.33, 31.11];
    eprintln!(
        "M = 20, N = 8: {:.5?}\n30 x 14 full plate: {:.5?}",
        &ours[..5],
        &converged[..5]
    );
    for (i, &l) in leissa.iter().enumerate() {
        let below = 1.0 - ours[i] / l;
        assert!(
            (0.001..0.008).contains(&below),
            "mode {i}: {} is {:.3} % below Leissa's {l}",
            ours[i],
            100.0 * below
        );
        assert!(
            rel(ours[i], converged[i]) < 3e-4,
            "mode {i}: {} vs {}",
            ours[i],
            converged[i]
        );
    }
}

/// With `--terms 20 --chord-terms 8` the first six natural frequencies of straight and steered
/// laminates lie within 0.3 % of the converged full plate (the independent code at 30 x 14,
/// itself within 1e-4 of 26 x 12): a specially orthotropic ([0]s, [0_2/90]s), an angle-ply
/// ([45/-45/45]s) and the paper's laminates, straight and steered. The first two of [0]s, C1
/// and C2 are also issue 34's (a Bardell-type code at 30 x 15) to 1e-3.
#[test]
fn twenty_by_eight_terms_are_within_three_tenths_of_a_percent_of_the_full_plate() {
    let cases = [
        (Design::new(vec![0.0], 0.0, 0.0), Some([3.747, 13.218])),
        (Design::new(vec![0.0, 0.0, 90.0], 0.0, 0.0), None),
        (Design::new(vec![45.0, -45.0, 45.0], 0.0, 0.0), None),
        (Design::c1(), Some([9.896, 49.66])),
        (Design::c2(), Some([5.425, 33.69])),
        (Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83), None),
        (Design::new(vec![-45.0, 45.0, 45.0], -12.0, 13.69), None),
    ];
    let s = Settings {
        terms: 20,
        chord_terms: 8,
        ..Settings::default()
    };
    let worst = on_two_threads(&cases, |(design, issue)| {
        let ours = frequencies(&s, design);
        let converged = full_plate::frequencies(&s, design, 30, 14);
        let coarser = full_plate::frequencies(&s, design, 26, 12);
        let mut worst: f64 = 0.0;
        for i in 0..6 {
            assert!(
                rel(coarser[i], converged[i]) < 1e-4,
                "{design:?} reference mode {i}"
            );
            let e = rel(ours[i], converged[i]);
            assert!(
                e < 3e-3,
                "{design:?} mode {i}: {} vs {}",
                ours[i],
                converged[i]
            );
            worst = worst.max(e);
        }
        if let Some(f) = issue {
            for i in 0..2 {
                assert!(
                    rel(ours[i], f[i]) < 1e-3,
                    "{design:?} mode {i}: {} vs {}",
                    ours[i],
                    f[i]
                );
            }
        }
        worst
    });
    eprintln!("largest difference over the first six modes: {worst:?}");
}

/// Rayleigh-Ritz frequencies fall monotonically as either space grows (the spaces are nested),
/// and converge: C2 steered at M = 8 .. 20 and N = 2 .. 12, every one of its first six
/// frequencies, with N = 10 and N = 12 within 1e-4 at M = 12.
#[test]
fn frequencies_converge_monotonically_in_m_and_n() {
    let design = Design::new(vec![-45.0, 45.0, 45.0], -12.0, 13.69);
    let ms = [8, 12, 16, 20];
    let ns = [2, 4, 6, 8, 10, 12];
    let table: Vec<Vec<Vec<f64>>> = ms
        .iter()
        .map(|&m| {
            ns.iter()
                .map(|&n| {
                    model(m, n).modal(&design).unwrap().natural_frequencies_hz()[..6].to_vec()
                })
                .collect()
        })
        .collect();
    for (a, m) in ms.iter().enumerate() {
        for (b, n) in ns.iter().enumerate() {
            for (i, &f) in table[a][b].iter().enumerate() {
                if a > 0 {
                    assert!(
                        f <= table[a - 1][b][i] * (1.0 + 1e-12),
                        "M = {m}, N = {n}, mode {i}"
                    );
                }
                if b > 0 {
                    assert!(
                        f <= table[a][b - 1][i] * (1.0 + 1e-12),
                        "M = {m}, N = {n}, mode {i}"
                    );
                }
            }
        }
    }
    for (i, (a, b)) in table[1][4].iter().zip(&table[1][5]).enumerate() {
        assert!(rel(*a, *b) < 1e-4, "mode {i}");
    }
}

/// Issue 34's instability speeds with chordwise bending (an independent calculation converged to
/// 0.05 %, ten chordwise terms, M = 20, strip theory on each strip's least-squares heave and
/// pitch) to 0.2 %, at M = 12 and M = 20 with N = 8: C1 straight 29.85 m/s (divergence 49.4),
/// C1 at the paper's optimum 37.99, C2 straight 35.10, C2 steered 36.81 on its 53 Hz branch,
/// [0]s 4.787. And N = 8 is converged in N: within 1e-4 of N = 12 at M = 12.
#[test]
fn the_instability_speeds_with_chordwise_bending_are_those_of_issue_34() {
    let cases = [
        (Design::c1(), 29.85),
        (Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83), 37.99),
        (Design::c2(), 35.10),
        (Design::new(vec![-45.0, 45.0, 45.0], -12.0, 13.69), 36.81),
        (Design::new(vec![0.0], 0.0, 0.0), 4.787),
    ];
    for m in [12, 20] {
        let plate = model(m, 8);
        for (design, expected) in &cases {
            let r = plate.analyse(design).unwrap();
            let v = r.instability_speed().unwrap();
            assert!(
                rel(v, *expected) < 2e-3,
                "M = {m}, {design:?}: {v} vs {expected}"
            );
            assert!(r.unconverged.is_none(), "{design:?}");
        }
        let c1 = plate.analyse(&cases[0].0).unwrap();
        assert!(rel(c1.divergence_speed.unwrap(), 49.4) < 2e-3, "{c1:?}");
        let steered = plate.analyse(&cases[3].0).unwrap().flutter.unwrap();
        assert!((steered.frequency_hz - 53.4).abs() < 0.5, "{steered:?}");
    }
    let (fine, converged) = (model(12, 8), model(12, 12));
    for (design, _) in &cases {
        let a = fine.analyse(design).unwrap().instability_speed().unwrap();
        let b = converged
            .analyse(design)
            .unwrap()
            .instability_speed()
            .unwrap();
        assert!(rel(a, b) < 1e-4, "{design:?}: N = 8 {a}, N = 12 {b}");
    }
}
