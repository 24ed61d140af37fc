//! The search for a root born on the unstable side between two scan steps.

use super::options::REFINE_ITERATIONS;
use super::scan::Scan;
use crate::aero::finite_state::UnsteadySystem;
use crate::eig::{self, EigWorkspace};
use crate::error::{Error, NumericalError};
use crate::stability::{mag, FlutterPoint, C64, ZERO};

impl Scan<'_> {
    /// The lowest speed below v1 at which an oscillatory root of the full model is born on the
    /// unstable side, by bisection on the dense margin envelope of the full finite-state matrix
    /// between v1 and the last of the `accepted` speeds where the envelope is negative (rare: it
    /// follows a divergence); `None` if the full model has no such root at v1. With `real`, the
    /// envelope takes the real roots too (from below the first divergence, where a real root on
    /// the unstable side is one of a pair that crossed the axis as an oscillation: the bisection
    /// finds that crossing; when the root it ends on is real, it found the divergence, which is
    /// reported on its own, and the answer is `None`).
    pub(super) fn birth(
        &mut self,
        accepted: &[f64],
        v1: f64,
        real: bool,
    ) -> Result<Option<FlutterPoint>, Error> {
        let zeta = self.opts.damping_required;
        let sys = UnsteadySystem::scanning(self.full.m, self.full.m.n)?;
        let dim = sys.minimal_state_dim();
        let mut buf = vec![0.0; dim * dim];
        let mut eigs = vec![ZERO; dim];
        let mut ws = EigWorkspace::new(dim);
        // The envelope and the root that sets it (a real one with a zero imaginary part).
        let mut envelope = |v: f64| -> Result<(f64, C64), NumericalError> {
            sys.write_minimal_state_matrix(v, &mut buf);
            eig::eigenvalues(&mut buf, dim, &mut eigs, &mut ws)?;
            let scale = eigs.iter().map(|z| mag(*z)).fold(0.0, f64::max);
            let tiny = 1e-9 * scale.max(1.0);
            Ok(eigs
                .iter()
                .filter(|z| z.im > tiny || (real && z.im.abs() <= tiny))
                .map(|z| {
                    let z = if z.im > tiny { *z } else { C64::new(z.re, 0.0) };
                    (z.re + zeta * mag(z), z)
                })
                .fold(
                    (f64::NEG_INFINITY, ZERO),
                    |a, b| if b.0 > a.0 { b } else { a },
                ))
        };
        let (g1, mut z) = envelope(v1)?;
        self.speeds += 1;
        if g1 < 0.0 {
            return Ok(None);
        }
        let mut hi = v1;
        let mut lo = None;
        for &v in accepted.iter().rev() {
            let (g, zv) = envelope(v)?;
            self.speeds += 1;
            if g < 0.0 {
                lo = Some(v);
                break;
            }
            (hi, z) = (v, zv);
        }
        let Some(mut lo) = lo else {
            // Unstable from the first speed on.
            return Ok((z.im > 0.0).then(|| FlutterPoint {
                speed: hi,
                frequency_hz: z.im / std::f64::consts::TAU,
                mode: usize::MAX,
            }));
        };
        for _ in 0..REFINE_ITERATIONS {
            if hi - lo <= 1e-10 * hi {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let (g, zm) = envelope(mid)?;
            self.speeds += 1;
            if g >= 0.0 {
                hi = mid;
                z = zm;
            } else {
                lo = mid;
            }
        }
        Ok((z.im > 0.0).then(|| FlutterPoint {
            speed: hi,
            frequency_hz: z.im / std::f64::consts::TAU,
            mode: usize::MAX,
        }))
    }
}
