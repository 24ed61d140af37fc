//! Confirmation of a candidate of the finite-state scan on the full model.

use super::nep::Nep;
use super::scan::{point, Branch, Scan};
use crate::error::NumericalError;
use crate::stability::confirm::{crossing, dip_bottom, extremum};
use crate::stability::hermite::hermite_maxima;
use crate::stability::{Eigenpair, FlutterPoint};

impl Scan<'_> {
    /// Confirms a candidate of `branch` flagged on the step starting at history index `ia`, on
    /// the full model: the lowest crossing of m = 0 from below of the followed branch, searching
    /// up to the speed `window`.
    pub(super) fn confirm(
        &mut self,
        branch: &Branch,
        ia: usize,
        window: f64,
    ) -> Result<Option<FlutterPoint>, NumericalError> {
        let zeta = self.opts.damping_required;
        let hist = &branch.history;
        let mut ia = ia;
        let lift = |full: &mut Nep, p: &Eigenpair| full.root(p.speed, p.lambda, &p.x, &p.y);
        let mut prev = lift(&mut self.full, &hist[ia])?;
        // Where the march goes on from when it starts at the end of the dip's step.
        let mut after_dip = None;
        if zeta > 0.0 && prev.margin(zeta).0 >= 0.0 && ia + 1 < hist.len() {
            // A dip below the boundary within the step (as in `confirm::confirm`): a point of it
            // below the boundary on the full model, at the lowest minimum of the scan's
            // interpolant, at the step's end, or by regula falsi towards the minimum.
            let below = |p: &Eigenpair| p.margin(zeta).0 < 0.0;
            let end = lift(&mut self.full, &hist[ia + 1])?;
            let low = match dip_bottom(&hist[ia], &hist[ia + 1], zeta) {
                Some(v) => {
                    let near = if v - prev.speed < end.speed - v {
                        &prev
                    } else {
                        &end
                    };
                    Some(self.full.follow(v, near)?).filter(below)
                }
                None => None,
            };
            let low = match low {
                Some(p) => Some(p),
                None if below(&end) => {
                    after_dip = Some(ia + 2);
                    Some(end)
                }
                None => {
                    let mut follow = |v, s: &Eigenpair| self.full.follow(v, s);
                    extremum(&mut follow, prev.clone(), end, zeta, -1.0)?
                }
            };
            if let Some(p) = low {
                prev = p;
            }
        }
        while prev.margin(zeta).0 >= 0.0 {
            if ia == 0 {
                // Above the boundary from the branch's first state on: unstable there if it
                // grows, else it has not fallen to the boundary from below.
                return Ok((prev.lambda.re >= 0.0).then(|| point(&prev)));
            }
            ia -= 1;
            prev = lift(&mut self.full, &hist[ia])?;
        }
        let h = hist[ia + 1].speed - hist[ia].speed;
        let mut next = after_dip.unwrap_or(ia + 1);
        for _ in 0..1000 {
            let (m, d) = prev.margin(zeta);
            let p = if next < hist.len() {
                let s = &hist[next];
                next += 1;
                self.full.root(s.speed, s.lambda, &s.x, &s.y)?
            } else {
                if prev.speed >= window {
                    return Ok(None);
                }
                let newton = if d > 0.0 { -m / d } else { h };
                let v = (prev.speed + newton.clamp(h / 16.0, h)).min(window);
                self.full.follow(v, &prev)?
            };
            let (mp, dp) = p.margin(zeta);
            if mp >= 0.0 {
                return crossing(&mut |v, s| self.full.follow(v, s), prev, p, zeta).map(Some);
            }
            let peaks = hermite_maxima(m, d, mp, dp, p.speed - prev.speed);
            if !peaks.is_empty() || (d > 0.0 && dp <= 0.0) {
                let mut follow = |v, s: &Eigenpair| self.full.follow(v, s);
                return match extremum(&mut follow, prev.clone(), p, zeta, 1.0)? {
                    Some(top) => crossing(&mut follow, prev, top, zeta).map(Some),
                    None => Ok(None),
                };
            }
            if dp <= 0.0 && next >= hist.len() {
                return Ok(None);
            }
            prev = p;
        }
        Ok(None)
    }
}
