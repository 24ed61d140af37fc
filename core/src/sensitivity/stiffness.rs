//! The design derivatives of the structural stiffness: dE/dT0_k and dE/dT1_k of every
//! half-stack ply k (docs/model.md section 14), and the bilinear forms y^H (dE/dp) x that
//! the eigenvalue sensitivities take.

use faer::Mat;
use num_complex::Complex64;

use crate::settings::{Design, Settings};
use crate::structure::laminate::{Bending, Laminate, Ply};
use crate::structure::ritz::{stiffness_matrix_with, Quadrature};

type C64 = Complex64;

/// dD/dtheta_k at a station where ply k has the fibre angle `theta` (rad): the derivative of
/// the lamination-parameter stiffness (docs/model.md section 3) through the ply's terms of
/// zeta9..zeta12, `w` its through-thickness weight, `f` = h^3 / 12:
/// dzeta9 = -2 w sin 2theta, dzeta10 = -4 w sin 4theta, dzeta11 = 2 w cos 2theta,
/// dzeta12 = 4 w cos 4theta.
pub(super) fn bending_derivative(ply: &Ply, f: f64, w: f64, theta: f64) -> Bending {
    let inv = ply.invariants();
    let (s2, c2) = (2.0 * theta).sin_cos();
    let (s4, c4) = (4.0 * theta).sin_cos();
    let (dz9, dz10, dz11, dz12) = (-2.0 * w * s2, -4.0 * w * s4, 2.0 * w * c2, 4.0 * w * c4);
    [
        f * (dz9 * inv.u2 + dz10 * inv.u3),
        f * (-dz10 * inv.u3),
        f * (-dz9 * inv.u2 + dz10 * inv.u3),
        f * (dz11 * inv.u2 / 2.0 + dz12 * inv.u3),
        f * (dz11 * inv.u2 / 2.0 - dz12 * inv.u3),
        f * (-dz10 * inv.u3),
    ]
}

/// The through-thickness weights u_out^3 - u_in^3 of the half-stack plies, outer first (those
/// of [`Laminate`]: they sum to 1).
pub(super) fn ply_weights(plies: usize) -> Vec<f64> {
    let n = plies as f64;
    (0..plies)
        .map(|i| {
            let u_out = (plies - i) as f64 / n;
            let u_in = (plies - i - 1) as f64 / n;
            u_out.powi(3) - u_in.powi(3)
        })
        .collect()
}

/// dE/dT0_k and dE/dT1_k (per degree) of every half-stack ply k of a design, row-major n x n.
///
/// E is linear in D, and ply k's angle theta_k(xi) = theta_k0 + T0_k + (T1_k - T0_k) xi enters
/// only its own terms of the lamination parameters, so dE/dT0_k is the stiffness assembly
/// ([`stiffness_matrix_with`]) of (1 - xi) dD/dtheta_k(xi) and dE/dT1_k that of
/// xi dD/dtheta_k(xi), times pi/180 for degrees.
pub(super) struct StiffnessDerivatives {
    n: usize,
    /// Per ply: [dE/dT0_k, dE/dT1_k].
    d: Vec<[Vec<f64>; 2]>,
}

impl StiffnessDerivatives {
    pub(super) fn new(settings: &Settings, design: &Design) -> Self {
        let quad = Quadrature::of(settings);
        let lam = Laminate::new(settings, design);
        let f = lam.thickness().powi(3) / 12.0;
        let weights = ply_weights(design.layup.len());
        let n = settings.dofs();
        let per_degree = std::f64::consts::PI / 180.0;
        let mut e = Mat::<f64>::zeros(n, n);
        let mut assemble = |k: usize, along: fn(f64) -> f64| {
            stiffness_matrix_with(
                &quad,
                settings.span,
                settings.chord,
                |xi| {
                    let d = bending_derivative(lam.ply(), f, weights[k], lam.ply_angle(k, xi));
                    d.map(|v| v * along(xi) * per_degree)
                },
                &mut e,
            );
            crate::system::row_major(&e)
        };
        let d = (0..design.layup.len())
            .map(|k| [assemble(k, |xi| 1.0 - xi), assemble(k, |xi| xi)])
            .collect();
        Self { n, d }
    }

    /// (Phi y)^H (dE/dp) (Phi x) for every design variable p, [T0_k, T1_k] per ply, for the
    /// modal-coordinate vectors `x`, `y` and the mode shapes `phi`.
    pub(super) fn bilinear(&self, phi: &Mat<f64>, y: &[C64], x: &[C64]) -> Vec<[C64; 2]> {
        let n = self.n;
        let lift = |v: &[C64]| -> Vec<C64> {
            (0..n)
                .map(|i| (0..n).map(|j| v[j] * phi[(i, j)]).sum())
                .collect()
        };
        let (px, py) = (lift(x), lift(y));
        let form = |m: &[f64]| -> C64 {
            let mut s = C64::new(0.0, 0.0);
            for (a, row) in m.chunks_exact(n).enumerate() {
                let r: C64 = row.iter().zip(&px).map(|(e, v)| e * v).sum();
                s += py[a].conj() * r;
            }
            s
        };
        self.d.iter().map(|[d0, d1]| [form(d0), form(d1)]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// dE/dT0_k and dE/dT1_k against central differences of the assembled stiffness of the
    /// design with ply k's tow angle moved (plate of section 1, M = 6, per-ply tow angles), on
    /// the chordwise-rigid plate (N = 2) and with chordwise bending (N = 4: D12, D22, D26 enter).
    #[test]
    fn stiffness_derivatives_match_central_differences() {
        for chord_terms in [2, 4] {
            let settings = Settings {
                terms: 6,
                chord_terms,
                ..Settings::default()
            };
            let tow = vec![[-13.0, 52.0], [7.5, -30.0], [40.0, 41.0]];
            let design = Design::with_ply_tow(vec![0.0, -45.0, 45.0], tow.clone());
            let dd = StiffnessDerivatives::new(&settings, &design);
            let quad = Quadrature::of(&settings);
            let n = settings.dofs();
            let stiffness = |d: &Design| {
                let mut e = Mat::<f64>::zeros(n, n);
                crate::structure::ritz::stiffness_matrix(
                    &quad,
                    &Laminate::new(&settings, d),
                    settings.span,
                    settings.chord,
                    &mut e,
                );
                crate::system::row_major(&e)
            };
            let h = 1e-4;
            for k in 0..3 {
                for j in 0..2 {
                    let moved = |s: f64| {
                        let mut t = tow.clone();
                        t[k][j] += s;
                        Design::with_ply_tow(design.layup.clone(), t)
                    };
                    let (plus, minus) = (stiffness(&moved(h)), stiffness(&moved(-h)));
                    let scale = plus.iter().map(|v| v.abs()).fold(0.0, f64::max);
                    for (i, (a, b)) in plus.iter().zip(&minus).enumerate() {
                        let fd = (a - b) / (2.0 * h);
                        let analytic = dd.d[k][j][i];
                        assert!(
                            (fd - analytic).abs() <= 1e-8 * scale,
                            "N = {chord_terms}, ply {k}, T{j}, entry {i}: {analytic} vs {fd}"
                        );
                    }
                }
            }
        }
    }
}
