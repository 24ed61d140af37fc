//! Retrieval: the fibre angles whose lamination-parameter distribution best matches a
//! continuous optimum, and the true instability speed of that design.
//!
//! For the linear tow path of paper Eq. 6 with a given half stack, the unknowns are T0 and T1
//! (shared by every ply). The mismatch is the least-squares sum over `samples` evenly spaced
//! spanwise points of |zeta(xi; T0, T1) - zeta*(xi)|^2, zeta* the interpolated continuous
//! optimum. It is not convex: a grid over (T0, T1) in [-90, 90]^2 finds the basin and
//! Levenberg-Marquardt refines the best grid points. [`retrieve_ply_tow_angles`] then frees a
//! pair (T0_k, T1_k) per half-stack ply, refined by Levenberg-Marquardt from the shared one.
//!
//! Under a steering-radius bound ([`retrieve_tow_angles_within`]) every point the retrieval
//! looks at is first projected onto the designs that meet it: a tow path's turn T1 - T0 is
//! shrunk about its mid angle, which only narrows the range of fibre angles, so the radius
//! grows monotonically and a bisection finds the largest turn that meets the bound (a straight
//! fibre always does). The grid and every Levenberg-Marquardt step are projected, so the
//! refinement slides along the bound instead of stopping where it first meets it, and the
//! retrieved design keeps to it by construction.

use serde::Serialize;
use towsteer_core::structure::laminate::{min_steering_radius, Laminate, LaminationParameters};
use towsteer_core::{Design, PlateModel};
use towsteer_optim::problem::MinRadius;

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
    /// Per-ply tow angles [T0_k, T1_k] (degrees) when retrieved per ply (then `t0`, `t1` are
    /// the shared start they were refined from).
    pub ply_tow: Option<Vec<[f64; 2]>>,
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

impl Retrieved {
    /// The retrieved design.
    pub fn design(&self) -> Design {
        match &self.ply_tow {
            Some(pairs) => Design::with_ply_tow(self.layup.clone(), pairs.clone()),
            None => Design::new(self.layup.clone(), self.t0, self.t1),
        }
    }
}

/// Spanwise sample points of the mismatch.
const SAMPLES: usize = 41;

fn residuals(model: &StationModel, design: &Design, target: &[LaminationParameters]) -> Vec<f64> {
    let lam = Laminate::new(model.settings(), design);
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

/// Solves the small dense system a x = b (n x n, row-major) by Gaussian elimination with
/// partial pivoting; `None` when singular.
fn solve_dense(mut a: Vec<f64>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs()))?;
        if a[p * n + c].abs() < 1e-300 {
            return None;
        }
        for k in 0..n {
            a.swap(c * n + k, p * n + k);
        }
        b.swap(c, p);
        for i in c + 1..n {
            let f = a[i * n + c] / a[c * n + c];
            for k in c..n {
                a[i * n + k] -= f * a[c * n + k];
            }
            b[i] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|k| a[i * n + k] * x[k]).sum();
        x[i] = (b[i] - s) / a[i * n + i];
    }
    Some(x)
}

/// Levenberg-Marquardt on the angles x (degrees) of the residual function `res`, from `x`,
/// every trial point mapped by `project` onto the admissible designs (the identity without a
/// constraint).
fn refine(
    res: &dyn Fn(&[f64]) -> Vec<f64>,
    project: &dyn Fn(&[f64]) -> Vec<f64>,
    x: Vec<f64>,
) -> (Vec<f64>, f64) {
    let mut x = project(&x);
    let nx = x.len();
    let mut r = res(&x);
    let mut f = cost(&r);
    let mut mu = 1e-3;
    let h = 1e-5;
    for _ in 0..200 {
        // Central-difference Jacobian, one column per angle.
        let jac: Vec<Vec<f64>> = (0..nx)
            .map(|c| {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[c] += h;
                xm[c] -= h;
                let (rp, rm) = (res(&xp), res(&xm));
                rp.iter()
                    .zip(&rm)
                    .map(|(p, m)| (p - m) / (2.0 * h))
                    .collect()
            })
            .collect();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
        let jtj: Vec<f64> = (0..nx * nx)
            .map(|k| dot(&jac[k / nx], &jac[k % nx]))
            .collect();
        let jtr: Vec<f64> = (0..nx).map(|c| -dot(&jac[c], &r)).collect();
        let mut improved = false;
        for _ in 0..30 {
            let mut a = jtj.clone();
            for i in 0..nx {
                a[i * nx + i] *= 1.0 + mu;
                a[i * nx + i] += 1e-12;
            }
            let Some(d) = solve_dense(a, jtr.clone()) else {
                mu *= 10.0;
                continue;
            };
            let step: Vec<f64> = x.iter().zip(&d).map(|(a, b)| a + b).collect();
            let xn = project(&step);
            let rn = res(&xn);
            let fnew = cost(&rn);
            if fnew < f {
                // The step taken: d itself unless the projection moved the trial point.
                let taken = if xn == step {
                    d.iter().map(|v| v.abs()).sum::<f64>()
                } else {
                    xn.iter().zip(&x).map(|(a, b)| (a - b).abs()).sum::<f64>()
                };
                let small = taken < 1e-9;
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

fn checked_target(
    model: &StationModel,
    layup: &[f64],
    stations: &[LaminationParameters],
) -> Result<Vec<LaminationParameters>, LpError> {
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
    Ok((0..SAMPLES)
        .map(|s| model.interpolate(stations, s as f64 / (SAMPLES - 1) as f64))
        .collect())
}

/// The tow path (t0, t1) (degrees) of the plies at `angles` (degrees) with its turn shrunk
/// about its mid angle just enough that every one of those plies meets `bound`; unchanged when
/// they already do.
fn shrink_turn(angles: &[f64], t0: f64, t1: f64, bound: &MinRadius) -> (f64, f64) {
    let path = |c: f64| {
        let (mid, half) = (0.5 * (t0 + t1), 0.5 * c * (t1 - t0));
        (mid - half, mid + half)
    };
    // As `laminate::steering_radii` computes it, to the last bit, so that the path returned
    // meets `MinRadius::violation` exactly.
    let radius = |c: f64| {
        let (p0, p1) = path(c);
        angles
            .iter()
            .map(|a| min_steering_radius((a + p0).to_radians(), (a + p1).to_radians(), bound.span))
            .fold(f64::INFINITY, f64::min)
    };
    if radius(1.0) >= bound.radius {
        return (t0, t1);
    }
    // radius(0) is infinite (straight fibres) and radius(c) falls as c grows: keep `lo`
    // admissible. 60 halvings take the bracket to round-off.
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let c = 0.5 * (lo + hi);
        if radius(c) >= bound.radius {
            lo = c;
        } else {
            hi = c;
        }
    }
    path(lo)
}

/// Shifts a tow path by a multiple of 180 degrees (which changes no fibre direction) so that
/// its root angle is in [-90, 90).
fn normalise(t0: f64, t1: f64) -> (f64, f64) {
    let shift = 180.0 * ((t0 + 90.0) / 180.0).floor();
    (t0 - shift, t1 - shift)
}

fn analysed(
    plate: &PlateModel,
    design: &Design,
    t0: f64,
    t1: f64,
    f: f64,
) -> Result<Retrieved, LpError> {
    let r = plate.analyse(design)?;
    Ok(Retrieved {
        layup: design.layup.clone(),
        t0,
        t1,
        ply_tow: design.ply_tow.clone(),
        rms_mismatch: (f / (4 * SAMPLES) as f64).sqrt(),
        instability_speed: r.instability_speed().unwrap_or(r.v_max),
        flutter_speed: r.flutter.map(|f| f.speed),
        divergence_speed: r.divergence_speed,
    })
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
    retrieve_tow_angles_within(plate, model, layup, stations, None)
}

/// [`retrieve_tow_angles`] among the designs that meet the steering-radius bound `min_radius`
/// (none: every design); the retrieved design meets it.
pub fn retrieve_tow_angles_within(
    plate: &PlateModel,
    model: &StationModel,
    layup: &[f64],
    stations: &[LaminationParameters],
    min_radius: Option<MinRadius>,
) -> Result<Retrieved, LpError> {
    let target = checked_target(model, layup, stations)?;
    let res = |x: &[f64]| residuals(model, &Design::new(layup.to_vec(), x[0], x[1]), &target);
    let project = |x: &[f64]| match &min_radius {
        Some(b) => {
            let (t0, t1) = shrink_turn(layup, x[0], x[1], b);
            vec![t0, t1]
        }
        None => x.to_vec(),
    };
    // Grid over one period of the angles (180 degrees) in 7.5-degree steps.
    let grid: Vec<f64> = (0..24).map(|i| -90.0 + 7.5 * i as f64).collect();
    let mut starts: Vec<(f64, [f64; 2])> = Vec::new();
    for &t0 in &grid {
        for &t1 in &grid {
            let x = project(&[t0, t1]);
            starts.push((cost(&res(&x)), [x[0], x[1]]));
        }
    }
    starts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = (vec![0.0, 0.0], f64::INFINITY);
    for &(_, x0) in starts.iter().take(8) {
        let (x, f) = refine(&res, &project, x0.to_vec());
        if f < best.1 {
            best = (x, f);
        }
    }
    let (x, f) = best;
    let (t0, t1) = normalise(x[0], x[1]);
    analysed(plate, &Design::new(layup.to_vec(), t0, t1), t0, t1, f)
}

/// Per-ply retrieval: a pair (T0_k, T1_k) for every half-stack ply of `layup`, least-squares
/// matched to the continuous optimum, refined from the shared retrieval (so its mismatch is
/// never larger), and the design's true speeds.
pub fn retrieve_ply_tow_angles(
    plate: &PlateModel,
    model: &StationModel,
    layup: &[f64],
    stations: &[LaminationParameters],
) -> Result<Retrieved, LpError> {
    retrieve_ply_tow_angles_within(plate, model, layup, stations, None)
}

/// [`retrieve_ply_tow_angles`] among the designs that meet the steering-radius bound
/// `min_radius` (none: every design); the retrieved design meets it.
pub fn retrieve_ply_tow_angles_within(
    plate: &PlateModel,
    model: &StationModel,
    layup: &[f64],
    stations: &[LaminationParameters],
    min_radius: Option<MinRadius>,
) -> Result<Retrieved, LpError> {
    let shared = retrieve_tow_angles_within(plate, model, layup, stations, min_radius)?;
    let target = checked_target(model, layup, stations)?;
    let design = |x: &[f64]| {
        Design::with_ply_tow(layup.to_vec(), x.chunks(2).map(|p| [p[0], p[1]]).collect())
    };
    let res = |x: &[f64]| residuals(model, &design(x), &target);
    // Each ply's path is shrunk on its own: its radius depends on its own angles only.
    let project = |x: &[f64]| match &min_radius {
        Some(b) => x
            .chunks(2)
            .zip(layup)
            .flat_map(|(p, &a)| {
                let (t0, t1) = shrink_turn(&[a], p[0], p[1], b);
                [t0, t1]
            })
            .collect(),
        None => x.to_vec(),
    };
    let x0: Vec<f64> = layup.iter().flat_map(|_| [shared.t0, shared.t1]).collect();
    let (x, f) = refine(&res, &project, x0);
    let x: Vec<f64> = x
        .chunks(2)
        .flat_map(|p| {
            let (a, b) = normalise(p[0], p[1]);
            [a, b]
        })
        .collect();
    analysed(plate, &design(&x), shared.t0, shared.t1, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The projection meets the bound, lies on it, keeps the mid angle, and leaves a path that
    /// already meets it alone.
    #[test]
    fn shrinking_the_turn_meets_the_bound_exactly() {
        let bound = MinRadius::new(0.5, 0.3048).unwrap();
        let plies = [0.0, -45.0, 45.0];
        // The paper's C1 optimum: R = 0.228 m.
        let (t0, t1) = shrink_turn(&plies, -13.84, 62.83, &bound);
        let r = towsteer_core::structure::laminate::min_steering_radius_of(
            &Design::new(plies.to_vec(), t0, t1),
            0.3048,
        )
        .unwrap();
        assert!((0.5..0.5 * (1.0 + 1e-12)).contains(&r), "{r}");
        assert!((0.5 * (t0 + t1) - 0.5 * (62.83 - 13.84)).abs() < 1e-12);
        assert!(t1 - t0 < 62.83 + 13.84);
        // A gentle path is unchanged, bit for bit.
        assert_eq!(shrink_turn(&plies, 10.0, 20.0, &bound), (10.0, 20.0));
        // So is a straight one.
        assert_eq!(shrink_turn(&plies, 7.0, 7.0, &bound), (7.0, 7.0));
    }
}
