//! Flutter of a first-order system x' = S(V) x given only its state matrix (the generic
//! state-matrix entry), for models that are not of the second-order form A q'' + rho V B q' +
//! (rho V^2 C + E) q = 0 the tracked scan of [`super::analyse`] needs, such as the finite-state
//! unsteady model with its aerodynamic lag states (docs/model.md section 12).
//!
//! The search samples the margin envelope g(V) = max over the oscillatory eigenvalues of
//! Re lambda + zeta_req |lambda| on a uniform grid of speeds (dense eigen solves), and refines
//! (a) every sign change from negative to non-negative by regula falsi and (b) every interior local
//! maximum of the sampled envelope by golden-section search, so that a hump whose peak lies
//! between two samples is found when the samples show the rise and fall. Unlike the tracked scan
//! it cannot see a hump narrower than the grid step that leaves no local maximum among the
//! samples: the step is the caller's resolution (docs/model.md section 12 says how it was chosen
//! for the cases here).

use super::{FlutterPoint, C64};
use crate::eig::{self, EigWorkspace};
use crate::error::NumericalError;

/// Options of the dense state-matrix scan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateScan {
    /// Lowest speed sampled (m/s), > 0 (lag states make V = 0 degenerate).
    pub v_min: f64,
    /// Analysis ceiling (m/s).
    pub v_max: f64,
    /// Grid step (m/s).
    pub step: f64,
    /// Required damping ratio zeta_req.
    pub damping_required: f64,
}

impl Default for StateScan {
    fn default() -> Self {
        Self {
            v_min: 0.5,
            v_max: 150.0,
            step: 0.5,
            damping_required: 0.0,
        }
    }
}

/// Iterations of the bisection and golden-section refinements (each halves or shrinks the
/// bracket; 60 reach round-off of any speed).
const REFINE_ITERATIONS: usize = 60;

struct Envelope<F, P> {
    dim: usize,
    matrix: F,
    polish: P,
    buf: Vec<f64>,
    eigs: Vec<C64>,
    ws: EigWorkspace,
    zeta: f64,
    evaluations: usize,
}

impl<F: FnMut(f64, &mut [f64]), P: FnMut(f64, C64) -> C64> Envelope<F, P> {
    /// g(V) and the eigenvalue attaining it (`None` when no root is oscillatory). A root within
    /// 1e-6 of the spectrum's scale of the boundary is polished first: its dense error (about
    /// 1e-9 of the scale on badly scaled matrices) can put it on the wrong side.
    fn at(&mut self, v: f64) -> Result<(f64, Option<C64>), NumericalError> {
        self.evaluations += 1;
        (self.matrix)(v, &mut self.buf);
        eig::eigenvalues(&mut self.buf, self.dim, &mut self.eigs, &mut self.ws)?;
        let scale = self.eigs.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let mut best = (f64::NEG_INFINITY, None);
        for &z in &self.eigs {
            if z.im > 1e-9 * scale.max(1.0) {
                let near = z.re + self.zeta * z.norm() > -1e-6 * scale;
                let z = if near { (self.polish)(v, z) } else { z };
                let m = z.re + self.zeta * z.norm();
                if m > best.0 {
                    best = (m, Some(z));
                }
            }
        }
        Ok(best)
    }
}

/// The lowest speed in [v_min, v_max] at which an oscillatory root's margin Re lambda +
/// zeta_req |lambda| reaches zero, with the number of eigen solves used. `matrix(V, out)` writes
/// the row-major `dim` x `dim` state matrix at V.
///
/// ```
/// use towsteer_core::stability::state::{state_flutter, StateScan};
/// // A damped oscillator whose damping falls with V: x'' + (1 - V/10) x' + 4 x = 0.
/// let (f, _) = state_flutter(2, |v, s| s.copy_from_slice(&[0.0, 1.0, -4.0, v / 10.0 - 1.0]),
///     &StateScan { v_max: 20.0, ..StateScan::default() }).unwrap();
/// let f = f.unwrap();
/// assert!((f.speed - 10.0).abs() < 1e-8 && (f.frequency_hz * std::f64::consts::TAU - 2.0).abs() < 1e-8);
/// ```
pub fn state_flutter(
    dim: usize,
    matrix: impl FnMut(f64, &mut [f64]),
    scan: &StateScan,
) -> Result<(Option<FlutterPoint>, usize), NumericalError> {
    state_flutter_polished(dim, matrix, |_, z| z, scan)
}

/// [`state_flutter`] with the roots near the boundary replaced by `polish(V, root)` (a more
/// accurate root of the same model, or the root itself when it cannot do better).
pub fn state_flutter_polished(
    dim: usize,
    matrix: impl FnMut(f64, &mut [f64]),
    polish: impl FnMut(f64, C64) -> C64,
    scan: &StateScan,
) -> Result<(Option<FlutterPoint>, usize), NumericalError> {
    let mut env = Envelope {
        dim,
        matrix,
        polish,
        buf: vec![0.0; dim * dim],
        eigs: vec![C64::new(0.0, 0.0); dim],
        ws: EigWorkspace::new(dim),
        zeta: scan.damping_required,
        evaluations: 0,
    };
    let steps = ((scan.v_max - scan.v_min) / scan.step).ceil().max(1.0) as usize;
    let speed = |i: usize| (scan.v_min + i as f64 * scan.step).min(scan.v_max);
    let point = |v: f64, z: Option<C64>| FlutterPoint {
        speed: v,
        frequency_hz: z.map_or(0.0, |z| z.im) / std::f64::consts::TAU,
        mode: usize::MAX,
    };
    let mut prev = (speed(0), env.at(speed(0))?);
    if prev.1 .0 >= 0.0 {
        return Ok((Some(point(prev.0, prev.1 .1)), env.evaluations));
    }
    let mut before: Option<(f64, f64)> = None;
    for i in 1..=steps {
        let v = speed(i);
        let cur = (v, env.at(v)?);
        // A local maximum at the previous sample: look for a peak in (before, cur).
        if let Some((vb, gb)) = before {
            if prev.1 .0 > gb && prev.1 .0 >= cur.1 .0 {
                let (vp, gp) = golden_max(&mut env, vb, cur.0, prev.0)?;
                if gp >= 0.0 {
                    let v = bisect(&mut env, vb, vp)?;
                    let z = env.at(v)?.1;
                    return Ok((Some(point(v, z)), env.evaluations));
                }
            }
        }
        if cur.1 .0 >= 0.0 {
            let v = bisect(&mut env, prev.0, cur.0)?;
            let z = env.at(v)?.1;
            return Ok((Some(point(v, z)), env.evaluations));
        }
        before = Some((prev.0, prev.1 .0));
        prev = cur;
    }
    Ok((None, env.evaluations))
}

/// The crossing in (lo, hi) with g(lo) < 0 <= g(hi), to 1e-10 relative: the Illinois variant
/// of regula falsi (superlinear on the smooth envelope), with a bisection step whenever two
/// steps in a row have not halved the bracket, so it is never much slower than bisection.
fn bisect<F: FnMut(f64, &mut [f64]), P: FnMut(f64, C64) -> C64>(
    env: &mut Envelope<F, P>,
    mut lo: f64,
    mut hi: f64,
) -> Result<f64, NumericalError> {
    let mut g_lo = env.at(lo)?.0;
    let mut g_hi = env.at(hi)?.0;
    let mut side = 0i8;
    // The bracket at the last time it halved, and the steps since.
    let (mut width, mut stalled) = (hi - lo, 0);
    for _ in 0..REFINE_ITERATIONS {
        if hi - lo <= 1e-10 * hi {
            break;
        }
        let secant = if g_lo.is_finite() && g_hi.is_finite() && g_hi > g_lo {
            lo - g_lo * (hi - lo) / (g_hi - g_lo)
        } else {
            f64::NAN
        };
        let x = if secant > lo && secant < hi && stalled < 2 {
            secant
        } else {
            stalled = 0;
            0.5 * (lo + hi)
        };
        let g = env.at(x)?.0;
        if g >= 0.0 {
            hi = x;
            g_hi = g;
            if side == 1 {
                g_lo *= 0.5;
            }
            side = 1;
        } else {
            lo = x;
            g_lo = g;
            if side == -1 {
                g_hi *= 0.5;
            }
            side = -1;
        }
        if hi - lo <= 0.5 * width {
            width = hi - lo;
            stalled = 0;
        } else {
            stalled += 1;
        }
    }
    Ok(hi)
}

/// The largest g on [a, b] by golden-section search started around `mid`, stopping early once a
/// non-negative value is seen.
fn golden_max<F: FnMut(f64, &mut [f64]), P: FnMut(f64, C64) -> C64>(
    env: &mut Envelope<F, P>,
    mut a: f64,
    mut b: f64,
    mid: f64,
) -> Result<(f64, f64), NumericalError> {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let mut best = (mid, env.at(mid)?.0);
    let mut x1 = b - r * (b - a);
    let mut x2 = a + r * (b - a);
    let mut g1 = env.at(x1)?.0;
    let mut g2 = env.at(x2)?.0;
    for _ in 0..REFINE_ITERATIONS {
        for (x, g) in [(x1, g1), (x2, g2)] {
            if g > best.1 {
                best = (x, g);
            }
        }
        if best.1 >= 0.0 || b - a <= 1e-9 * b {
            break;
        }
        if g1 > g2 {
            b = x2;
            x2 = x1;
            g2 = g1;
            x1 = b - r * (b - a);
            g1 = env.at(x1)?.0;
        } else {
            a = x1;
            x1 = x2;
            g1 = g2;
            x2 = a + r * (b - a);
            g2 = env.at(x2)?.0;
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hump between two grid samples (the damping of an oscillator touches zero on
    /// 10.2..10.3 m/s only) is found by the local-maximum refinement.
    #[test]
    fn a_hump_between_samples_is_found() {
        // damping d(V) = 0.0025 - 0.25 (V - 10.25)^2 ... positive except near 10.25.
        let d = |v: f64| 0.25 * (v - 10.25) * (v - 10.25) - 0.0005;
        let scan = StateScan {
            v_max: 20.0,
            ..StateScan::default()
        };
        let (f, _) =
            state_flutter(2, |v, s| s.copy_from_slice(&[0.0, 1.0, -4.0, -d(v)]), &scan).unwrap();
        let v = f.unwrap().speed;
        let exact = 10.25 - (0.0005f64 / 0.25).sqrt();
        assert!((v - exact).abs() < 1e-7, "{v} vs {exact}");
    }
}
