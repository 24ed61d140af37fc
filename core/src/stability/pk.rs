//! The p-k method with a lift deficiency C(k) (Theodorsen's exact one, or Jones'), on the p-k
//! matrix of [`UnsteadySystem::pk_matrix`] (docs/model.md section 12): flutter by following the
//! lowest modes in speed steps (the V-g / V-f sweep is in `pk_sweep.rs`).

use num_complex::Complex64;

use super::result::FlutterPoint;
use crate::aero::finite_state::UnsteadySystem;
use crate::error::{Error, NumericalError};

impl UnsteadySystem {
    /// The p-k roots at speed `v`: for each `start` eigenvalue (the previous speed's roots), the
    /// root of the p-k matrix at k = Im(p) b / V iterated to a fixed point with `c_of_k`.
    fn pk_roots(
        &self,
        v: f64,
        start: &[Complex64],
        c_of_k: &dyn Fn(f64) -> Complex64,
        ws: &mut PkWorkspace,
    ) -> Result<Vec<Complex64>, Error> {
        let mut out = Vec::with_capacity(start.len());
        for &p0 in start {
            let mut p = p0;
            let mut k = p.im * self.semichord() / v;
            let mut converged = false;
            // h(k) = Im p(k) b / V - k = 0: fixed-point steps first, then secant steps (with
            // the last two iterates), which also converge where the fixed point oscillates.
            let mut prev: Option<(f64, f64)> = None;
            for it in 0..PK_ITERATIONS {
                self.pk_matrix(v, k, c_of_k(k), &mut ws.s);
                crate::eig::eigenvalues(&mut ws.s, 2 * self.dofs(), &mut ws.eigs, &mut ws.eig)
                    .map_err(NumericalError::from)?;
                // The root nearest the last one (continuity in k), from the previous speed's root.
                p = ws
                    .eigs
                    .iter()
                    .filter(|z| z.im > 0.0)
                    .min_by(|a, b| (**a - p).norm().total_cmp(&(**b - p).norm()))
                    .copied()
                    .unwrap_or(Complex64::new(p.re, 0.0));
                let h = p.im * self.semichord() / v - k;
                if h.abs() <= 1e-11 * k.max(1e-3) {
                    converged = true;
                    break;
                }
                (k, prev) = next_k(k, h, prev, it);
            }
            unconverged(v, p, converged)?;
            out.push(p);
        }
        Ok(out)
    }

    /// The p-k flutter point with lift deficiency `c_of_k` ([`crate::aero::theodorsen::theodorsen`]
    /// for the exact C(k)), following the lowest `modes` in-vacuo modes from `step` m/s in steps
    /// of `step` up to `v_max`, the crossing located by bisection to 1e-9 relative. A mode whose
    /// root becomes real stops being followed (divergence is a static question,
    /// [`UnsteadySystem::analyse`]).
    pub fn pk_flutter(
        &self,
        c_of_k: &dyn Fn(f64) -> Complex64,
        modes: usize,
        step: f64,
        v_max: f64,
    ) -> Result<Option<FlutterPoint>, Error> {
        use crate::settings::{in_range, limits, within};
        within("v_max", v_max, limits::V_MAX)?;
        // At most 10^5 speeds: the step is bounded below by v_max / 1e5.
        in_range("p-k speed step", step, v_max * 1e-5, v_max)?;
        in_range("p-k modes", modes as f64, 1.0, self.dofs() as f64)?;
        let modes = modes.min(self.dofs());
        let mut ws = PkWorkspace::new(2 * self.dofs());
        let mut roots: Vec<Complex64> = (0..modes)
            .map(|i| Complex64::new(0.0, self.omega()[i]))
            .collect();
        let mut v_prev = step;
        roots = self.pk_roots(v_prev, &roots, c_of_k, &mut ws)?;
        let steps = (v_max / step).ceil() as usize;
        for i in 2..=steps {
            let v = (i as f64 * step).min(v_max);
            let next = self.pk_roots(v, &roots, c_of_k, &mut ws)?;
            if let Some(m) = (0..modes).find(|&m| {
                roots[m].im > 0.0 && next[m].im > 0.0 && roots[m].re < 0.0 && next[m].re >= 0.0
            }) {
                let (mut lo, mut hi) = (v_prev, v);
                let (mut p_lo, mut p_hi) = (roots[m], next[m]);
                for _ in 0..80 {
                    if hi - lo <= 1e-9 * hi {
                        break;
                    }
                    let mid = 0.5 * (lo + hi);
                    let p = self.pk_roots(mid, &[p_lo], c_of_k, &mut ws)?[0];
                    if p.re >= 0.0 {
                        hi = mid;
                        p_hi = p;
                    } else {
                        lo = mid;
                        p_lo = p;
                    }
                }
                return Ok(Some(FlutterPoint {
                    speed: hi,
                    frequency_hz: p_hi.im / std::f64::consts::TAU,
                    mode: m,
                }));
            }
            // Roots that became real are no longer followed.
            roots = on_axis_when_real(next);
            v_prev = v;
        }
        Ok(None)
    }
}

/// The p-k roots to follow at the next speed: a root that became real (Im <= 0) is put on the
/// real axis, where it is no longer followed as an oscillation.
fn on_axis_when_real(roots: Vec<Complex64>) -> Vec<Complex64> {
    roots
        .into_iter()
        .map(|p| {
            if p.im > 0.0 {
                p
            } else {
                Complex64::new(p.re, 0.0)
            }
        })
        .collect()
}

/// The next iterate of the p-k fixed point h(k) = Im p(k) b / V - k = 0 from `k`, whose
/// residual is `h`, at iteration `it` with the previous iterate and residual `prev`: fixed-point
/// steps, then secant steps (with the last two iterates), which also converge where the fixed
/// point oscillates, each kept within four times the fixed-point step. Returns the iterate and
/// the new `prev`.
pub(super) fn next_k(
    k: f64,
    h: f64,
    prev: Option<(f64, f64)>,
    it: usize,
) -> (f64, Option<(f64, f64)>) {
    let next = match prev {
        Some((k1, h1)) if it >= 3 && (h - h1).abs() > 0.0 => {
            let step = -h * (k - k1) / (h - h1);
            k + step.clamp(-4.0 * h.abs(), 4.0 * h.abs())
        }
        _ => k + h,
    };
    (next.max(1e-9), Some((k, h)))
}

/// The error for a p-k root `p` at speed `v` whose fixed point did not converge, unless it is
/// strongly damped (damping ratio above 0.05): such a root may have no p-k fixed point (the
/// method is exact only on the axis) and its last iterate is kept, since it cannot be a
/// crossing. A root near the axis must converge.
pub(super) fn unconverged(v: f64, p: Complex64, converged: bool) -> Result<(), Error> {
    if !converged && p.re > -0.05 * p.norm() {
        return Err(NumericalError::Refinement {
            speed: v,
            re: p.re,
            im: p.im,
        }
        .into());
    }
    Ok(())
}

/// Iterations of the p-k fixed point in k (it contracts fast: 5-10 are typical).
pub(super) const PK_ITERATIONS: usize = 200;

struct PkWorkspace {
    s: Vec<f64>,
    eigs: Vec<Complex64>,
    eig: crate::eig::EigWorkspace,
}

impl PkWorkspace {
    fn new(dim: usize) -> Self {
        Self {
            s: vec![0.0; dim * dim],
            eigs: vec![Complex64::new(0.0, 0.0); dim],
            eig: crate::eig::EigWorkspace::new(dim),
        }
    }
}
