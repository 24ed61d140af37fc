use super::*;
use crate::{Design, PlateModel, Settings};

/// A repeated scan takes over from the last passed check of the failed one instead of
/// starting again at rest: on draws of `core/examples/time_wide` (seed 18) whose scans take
/// over, once or twice, it gives the whole-model scan's answer (draw 5, M = 6: flutter at
/// 29.93 m/s, 7.9 Hz; draw 87, M = 8: 45.29 m/s, 87 Hz; draw 126, M = 6: stable to v_max;
/// draw 555, M = 12: 1.079 m/s, 0.41 Hz).
#[test]
#[allow(clippy::excessive_precision)]
fn a_repeated_scan_that_takes_over_gives_the_whole_model_answer() {
    let base = Settings {
        gauss_points: 64,
        damping_required: 0.0,
        ..Settings::default()
    };
    let draws = [
        (
            Settings {
                span: 2.004431510051873,
                chord: 0.23348255183516808,
                ply_thickness: 0.00011534352233817863,
                e1: 442741080.15855414,
                e2: 331520270.1655,
                g12: 178208620.4965218,
                nu12: 0.07325734145798592,
                density: 507.06659853554197,
                air_density: 3.1439791821977625,
                lift_slope: 1.408250701627733,
                tip_loss_exponent: 0.7035953904606843,
                eccentricity: -0.40776595752984623,
                pitch_damping: -1.434765936246695,
                terms: 6,
                v_max: 35.22484968006148,
                ..base.clone()
            },
            Design::new(
                vec![
                    -72.27333698988812,
                    77.91376354951856,
                    0.5583500580078464,
                    5.102092234923745,
                ],
                -15.553295745616765,
                -14.673458409155558,
            ),
        ),
        (
            Settings {
                span: 0.06776376225648587,
                chord: 0.058667082284352745,
                ply_thickness: 7.111055934588385e-5,
                e1: 10428072059.395634,
                e2: 199877067038.5986,
                g12: 8011785658.893012,
                nu12: 0.21926242125657322,
                density: 902.6824389256273,
                air_density: 0.8894873901512903,
                lift_slope: 3.2898046959344356,
                tip_loss_exponent: 1.8407747531323533,
                eccentricity: 0.4451555950611392,
                pitch_damping: -6.560193258153966,
                terms: 8,
                v_max: 64.29482577118237,
                ..base.clone()
            },
            Design::new(
                vec![-41.52134187062045],
                42.50191622660631,
                81.60006266362822,
            ),
        ),
        (
            Settings {
                span: 9.079105755316855,
                chord: 1.4587100785305889,
                ply_thickness: 0.0001540769857981635,
                e1: 1544731746.3403683,
                e2: 2480106691.579501,
                g12: 56922335431.755516,
                nu12: 0.2515747236025922,
                density: 805.1164587834293,
                air_density: 1.3198426789158113,
                lift_slope: 1.1540225863522915,
                tip_loss_exponent: 3.8375900429099947,
                eccentricity: -0.3486628515239232,
                pitch_damping: -6.746311207439691,
                terms: 6,
                v_max: 3.438829725215982,
                ..base.clone()
            },
            Design::new(
                vec![69.64753435438371],
                -70.0590524299743,
                -45.421586703282514,
            ),
        ),
        (
            Settings {
                span: 5.452729378715762,
                chord: 0.07744736308257845,
                ply_thickness: 1.9266096038369194e-5,
                e1: 808957689380.7892,
                e2: 10466838589.275896,
                g12: 129673392543.79591,
                nu12: 0.17328114014463614,
                density: 418.27526358224054,
                air_density: 9.888012082875417,
                lift_slope: 5.793923450659704,
                tip_loss_exponent: 4.2046183058490385,
                eccentricity: -0.48673689303465384,
                pitch_damping: -6.363713440338649,
                terms: 12,
                v_max: 1.253439503709296,
                ..base.clone()
            },
            Design::new(
                vec![-74.0681184298149],
                31.59245015893582,
                60.38770402050582,
            ),
        ),
    ];
    let expected = [
        Some(29.9273917850),
        Some(45.2942832227),
        None,
        Some(1.0794063484),
    ];
    for ((s, d), want) in draws.into_iter().zip(expected) {
        // Draws outside the bounds that involve the design (docs/model.md section 11).
        let model = PlateModel::new(Settings {
            design_bounds: false,
            ..s.clone()
        })
        .unwrap();
        let parts = model.unsteady_parts(&d).unwrap();
        let divergence = super::super::divergence_speed(&parts.wet_modal, s.v_max).unwrap();
        let wet = &parts.wet;
        let opts = Search::new(s.v_max, 0.0, divergence);
        let (reduced, _, take_overs) = flutter_taking_over(wet, &opts).unwrap();
        let whole = Search {
            scan_modes: 0,
            ..opts
        };
        let (whole, _, _) = flutter_taking_over(wet, &whole).unwrap();
        assert!(take_overs >= 1, "M = {}: no scan took over", s.terms);
        let speed = |f: Option<FlutterPoint>| f.map(|f| f.speed);
        match (reduced, whole, want) {
            (None, None, None) => {}
            (Some(a), Some(b), Some(w)) => {
                assert!(
                    (a.speed - b.speed).abs() <= 1e-8 * b.speed,
                    "M = {}: {} against the whole model's {}",
                    s.terms,
                    a.speed,
                    b.speed
                );
                assert!((a.frequency_hz - b.frequency_hz).abs() <= 1e-6 * b.frequency_hz);
                assert!((b.speed - w).abs() <= 1e-9 * w, "{} against {w}", b.speed);
            }
            (a, b, w) => panic!(
                "M = {}: reduced {:?}, whole model {:?}, expected {w:?}",
                s.terms,
                speed(a),
                speed(b)
            ),
        }
    }
}
