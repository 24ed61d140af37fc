//! The validity checks of the reduction of a finite-state scan (docs/model.md section 12, step 5).

use super::nep::{weights, Weights};
use super::options::{MAX_MIXING, SHIFT_SAFETY, TRUNCATION_SAFETY};
use super::scan::{Branch, Scan};
use crate::stability::{mag, C64, ZERO};

impl Scan<'_> {
    /// The left-out modes for which the reduction fails its check at `v` for the live branches
    /// (docs/model.md section 12, step 5): each left-out mode that is not clear, and for a branch
    /// whose truncation shift is too large, the modes whose terms reach a tenth of the largest.
    /// Empty: the reduction is valid.
    pub(super) fn failing(&self, branches: &[Branch], v: f64) -> Vec<usize> {
        let zeta = self.opts.damping_required;
        let full = &self.full;
        let m = full.m;
        let (n, k) = (m.n, self.red.m.n);
        // Left-out modes.
        let Some(c) = &self.coupling else {
            return Vec::new();
        };
        let mut failing = Vec::new();
        for j in k..n {
            let jj = j * n + j;
            let (mt, da, wt, dd) = (m.mt[jj], m.da[jj], m.wt[jj], m.dd[jj]);
            let rv = m.rho * v;
            let bq = rv * (da + dd) / mt;
            let disc = (m.omega2[j] + rv * v * wt) / mt - 0.25 * bq * bq;
            // (A NaN fails too.)
            if disc.is_nan() || disc <= 0.0 {
                failing.push(j);
                continue;
            }
            let mut mu = C64::new(-0.5 * bq, disc.sqrt());
            let diag = |mu: C64| {
                let [t, tl, _] = weights(m.rho, m.b, mu, v);
                let f = |w: &Weights| w.m * mt + w.a * da + w.w * wt + w.d * dd + w.o * m.omega2[j];
                (f(&t), f(&tl), t)
            };
            let mut converged = false;
            for _ in 0..30 {
                let (q, ql, _) = diag(mu);
                let s = q / ql;
                mu -= s;
                if !(mu.re.is_finite() && mu.im.is_finite()) {
                    break;
                }
                if mag(s) <= 1e-10 * mag(mu) {
                    converged = true;
                    break;
                }
            }
            if !converged || mu.im <= 0.0 {
                failing.push(j);
                continue;
            }
            let (_, ql, t) = diag(mu);
            // Second order: Delta = sum_{l != j} T_jl T_lj / (T_jj' T_ll) at mu, and the size of
            // the terms it neglects relative to it: the larger of the mixing of mode j with any
            // other (sqrt |T_jl T_lj| / |T_ll|) and |Delta| over the distance to the nearest other
            // uncoupled root.
            let (sum, mixing, spacing) = c.second_order(m, j, &t, mu);
            let delta = sum / ql;
            let eps = mixing.max(mag(delta) / spacing);
            let root = mu + delta;
            let bound =
                root.re + zeta * mag(root) + TRUNCATION_SAFETY * eps * mag(delta) * (1.0 + zeta);
            if eps.is_nan() || eps > MAX_MIXING || bound.is_nan() || bound >= 0.0 {
                failing.push(j);
            }
        }
        // Truncation shift of every live branch.
        let mut terms = vec![ZERO; n - k];
        for br in branches.iter().filter(|b| b.alive) {
            let p = br.last();
            let [t, tl, _] = weights(m.rho, m.b, p.lambda, p.speed);
            let mut num = ZERO;
            for (j, term) in (k..n).zip(terms.iter_mut()) {
                let (mut tx, mut yt) = (ZERO, ZERO);
                for i in 0..k {
                    tx += full.entry(&t, j, i) * p.x[i];
                    yt += p.y[i].conj() * full.entry(&t, i, j);
                }
                *term = yt * tx / full.entry(&t, j, j);
                num += *term;
            }
            let den = self.red.forms(&p.x, &p.y).of(&tl);
            let delta = mag(num) / mag(den);
            let (mm, _) = p.margin(zeta);
            let allowed = (self.opts.hump_margin * mag(p.lambda)).max(-mm);
            let shift = SHIFT_SAFETY * delta * (1.0 + zeta);
            if shift.is_nan() || shift > allowed {
                let largest = terms.iter().map(|z| mag(*z)).fold(0.0, f64::max);
                failing.extend(
                    (k..n)
                        .zip(&terms)
                        .filter(|(_, z)| mag(**z) >= 0.1 * largest || mag(**z).is_nan())
                        .map(|(j, _)| j),
                );
            }
        }
        failing.sort_unstable();
        failing.dedup();
        failing
    }
}
