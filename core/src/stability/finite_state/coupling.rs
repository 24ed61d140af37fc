//! The full model's coupling terms arranged for the left-out-mode check of a finite-state scan.

use super::nep::Weights;
use crate::aero::finite_state::ModalMatrices;
use crate::stability::{mag, C64, ZERO};

/// The full model's matrices arranged for the left-out-mode check: the transposes (so that
/// column j is a contiguous row) and the diagonals.
pub(super) struct Coupling {
    pub(super) mt_t: Vec<f64>,
    pub(super) da_t: Vec<f64>,
    pub(super) wt_t: Vec<f64>,
    pub(super) dd_t: Vec<f64>,
    pub(super) diag: [Vec<f64>; 4],
    pub(super) omega: Vec<f64>,
}

impl Coupling {
    pub(super) fn new(m: &ModalMatrices) -> Self {
        let n = m.n;
        let t = |v: &[f64]| -> Vec<f64> { (0..n * n).map(|ij| v[(ij % n) * n + ij / n]).collect() };
        let d = |v: &[f64]| -> Vec<f64> { (0..n).map(|i| v[i * n + i]).collect() };
        Self {
            mt_t: t(&m.mt),
            da_t: t(&m.da),
            wt_t: t(&m.wt),
            dd_t: t(&m.dd),
            diag: [d(&m.mt), d(&m.da), d(&m.wt), d(&m.dd)],
            omega: m.omega2.iter().map(|w| w.max(0.0).sqrt()).collect(),
        }
    }

    /// For mode j at its diagonal root mu with the weights `w` of T(mu): sum_{l != j} T_jl T_lj /
    /// T_ll, the largest sqrt |T_jl T_lj| / |T_ll| and the distance from mu to the nearest other
    /// uncoupled root i omega_l.
    pub(super) fn second_order(
        &self,
        m: &ModalMatrices,
        j: usize,
        w: &Weights,
        mu: C64,
    ) -> (C64, f64, f64) {
        let n = m.n;
        let row = j * n..(j + 1) * n;
        let (mut sum, mut mixing, mut spacing) = (ZERO, 0.0f64, f64::INFINITY);
        let [dm, da, dw, dd] = &self.diag;
        for l in 0..n {
            if l == j {
                continue;
            }
            // Entry (j, l) of the matrices is entry (l, j) of their transposes.
            let jl = row.start + l;
            let t_jl = w.m * m.mt[jl] + w.a * m.da[jl] + w.w * m.wt[jl] + w.d * m.dd[jl];
            let t_lj = w.m * self.mt_t[jl]
                + w.a * self.da_t[jl]
                + w.w * self.wt_t[jl]
                + w.d * self.dd_t[jl];
            let t_ll = w.m * dm[l] + w.a * da[l] + w.w * dw[l] + w.d * dd[l] + w.o * m.omega2[l];
            let p = t_jl * t_lj;
            sum += p / t_ll;
            mixing = mixing.max((mag(p) / (t_ll.re * t_ll.re + t_ll.im * t_ll.im)).sqrt());
            spacing = spacing.min(mag(mu - C64::new(0.0, self.omega[l])));
        }
        (sum, mixing, spacing)
    }
}
