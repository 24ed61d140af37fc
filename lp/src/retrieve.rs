//! Retrieval: the fibre angles whose lamination-parameter distribution best matches a
//! continuous optimum, and the true instability speed of that design.
//!
//! For the linear tow path of paper Eq. 6 with a given half stack, the unknowns are T0 and T1
//! (shared by every ply). The mismatch is the least-squares sum over `samples` evenly spaced
//! spanwise points of |zeta(xi; T0, T1) - zeta*(xi)|^2, zeta* the interpolated continuous
//! optimum. It is not convex: a grid over (T0, T1) in [-90, 90]^2 finds the basin and
//! Levenberg-Marquardt refines the best grid points.

use serde::Serialize;
use towsteer_core::laminate::{Laminate, LaminationParameters};
use towsteer_core::{Design, PlateModel};

use crate::error::LpError;
use crate::region::to_array;
use crate::stations::StationModel;

/// A retrieved fibre-angle design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Retrieved {
    /// Half stack (degrees, outer ply first).
    pub layup: Vec<f64>,
    /// Tow angle at the root (degrees).
    pub t0: f64,
    /// Tow angle at the tip (degrees).
    pub t1: f64,
    /// Root-mean-square lamination-parameter mismatch per sample point and component.
    pub rms_mismatch: f64,
    /// The true instability speed of the design (m/s, `PlateModel::analyse`); the ceiling when
    /// neither flutter nor divergence is below it.
    pub instability_speed: f64,
    /// Its flutter speed (m/s), `None` above the ceiling.
    pub flutter_speed: Option<f64>,
    /// Its divergence speed (m/s), `None` above the ceiling.
    pub divergence_speed: Option<f64>,
}

/// Spanwise sample points of the mismatch.
const SAMPLES: usize = 41;

fn residuals(
    model: &StationModel,
    layup: &[f64],
    target: &[LaminationParameters],
    t0: f64,
    t1: f64,
) -> Vec<f64> {
    let lam = Laminate::new(model.settings(), &Design::new(layup.to_vec(), t0, t1));
    let mut r = Vec::with_capacity(4 * target.len());
    for (s, goal) in target.iter().enumerate() {
        let xi = s as f64 / (target.len() - 1) as f64;
        let z = to_array(&lam.lamination_parameters_at(xi));
        for (a, b) in z.iter().zip(to_array(goal)) {
            r.push(a - b);
        }
    }
    r
}

fn cost(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Levenberg-Marquardt on (T0, T1) in degrees from `x`.
fn refine(
    model: &StationModel,
    layup: &[f64],
    target: &[LaminationParameters],
    mut x: [f64; 2],
) -> ([f64; 2], f64) {
    let mut r = residuals(model, layup, target, x[0], x[1]);
    let mut f = cost(&r);
    let mut mu = 1e-3;
    let h = 1e-5;
    for _ in 0..100 {
        // Central-difference Jacobian (two columns).
        let mut jac = [vec![0.0; r.len()], vec![0.0; r.len()]];
        for c in 0..2 {
            let (mut xp, mut xm) = (x, x);
            xp[c] += h;
            xm[c] -= h;
            let rp = residuals(model, layup, target, xp[0], xp[1]);
            let rm = residuals(model, layup, target, xm[0], xm[1]);
            for i in 0..r.len() {
                jac[c][i] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
        let (a11, a12, a22) = (
            dot(&jac[0], &jac[0]),
            dot(&jac[0], &jac[1]),
            dot(&jac[1], &jac[1]),
        );
        let (g1, g2) = (dot(&jac[0], &r), dot(&jac[1], &r));
        let mut improved = false;
        for _ in 0..30 {
            let (b11, b22) = (a11 * (1.0 + mu), a22 * (1.0 + mu));
            let det = b11 * b22 - a12 * a12;
            if det.abs() < 1e-300 {
                mu *= 10.0;
                continue;
            }
            let d = [-(b22 * g1 - a12 * g2) / det, -(b11 * g2 - a12 * g1) / det];
            let xn = [x[0] + d[0], x[1] + d[1]];
            let rn = residuals(model, layup, target, xn[0], xn[1]);
            let fnew = cost(&rn);
            if fnew < f {
                let small = (d[0].abs() + d[1].abs()) < 1e-9;
                x = xn;
                r = rn;
                f = fnew;
                mu = (mu / 3.0).max(1e-12);
                improved = !small;
                break;
            }
            mu *= 4.0;
        }
        if !improved {
            break;
        }
    }
    (x, f)
}

/// The T0, T1 (shared by every ply of `layup`) whose lamination parameters best match the
/// continuous optimum `stations` (interpolated by `model`), and the design's true speeds from
/// `plate`.
pub fn retrieve_tow_angles(
    plate: &PlateModel,
    model: &StationModel,
    layup: &[f64],
    stations: &[LaminationParameters],
) -> Result<Retrieved, LpError> {
    Design::new(layup.to_vec(), 0.0, 0.0)
        .validate()
        .map_err(towsteer_core::Error::from)?;
    if stations.len() != model.stations() {
        return Err(LpError::Option {
            name: "number of station lamination parameters",
            expected: "equal to the number of stations",
            value: stations.len() as f64,
        });
    }
    let target: Vec<LaminationParameters> = (0..SAMPLES)
        .map(|s| model.interpolate(stations, s as f64 / (SAMPLES - 1) as f64))
        .collect();
    // Grid over one period of the angles (180 degrees) in 7.5-degree steps.
    let grid: Vec<f64> = (0..24).map(|i| -90.0 + 7.5 * i as f64).collect();
    let mut starts: Vec<(f64, [f64; 2])> = Vec::new();
    for &t0 in &grid {
        for &t1 in &grid {
            starts.push((cost(&residuals(model, layup, &target, t0, t1)), [t0, t1]));
        }
    }
    starts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = ([0.0, 0.0], f64::INFINITY);
    for &(_, x0) in starts.iter().take(8) {
        let (x, f) = refine(model, layup, &target, x0);
        if f < best.1 {
            best = (x, f);
        }
    }
    let ([mut t0, mut t1], f) = best;
    // One period: shift both by the same multiple of 180 degrees so that T0 is in [-90, 90).
    let shift = 180.0 * ((t0 + 90.0) / 180.0).floor();
    t0 -= shift;
    t1 -= shift;
    let design = Design::new(layup.to_vec(), t0, t1);
    let r = plate.analyse(&design)?;
    Ok(Retrieved {
        layup: layup.to_vec(),
        t0,
        t1,
        rms_mismatch: (f / (4 * SAMPLES) as f64).sqrt(),
        instability_speed: r.instability_speed().unwrap_or(r.v_max),
        flutter_speed: r.flutter.map(|f| f.speed),
        divergence_speed: r.divergence_speed,
    })
}
