//! Strip-theory quasi-steady aerodynamics (paper Eqs. 13-17): the aerodynamic damping B and
//! stiffness C of A q'' + rho V B q' + (rho V^2 C + E) q = 0.
//!
//! With plunge z = sum Z_i q_i at the reference axis (Z_k0 = f_k, twist dofs give no plunge) and
//! nose-up twist theta = sum Theta_i q_i (Theta_k1 = f_k / c), the virtual work
//! dW = int (-dL dz + dM dtheta) dx gives (docs/model.md section 5)
//!
//! B_ij = int [c a_w Z_i Z_j / 2 - c^2 e a_w Theta_i Z_j / 2 - c^3 M_thetadot Theta_i Theta_j / 8] dx,
//! C_ij = int [c a_w Z_i Theta_j / 2 - c^2 e a_w Theta_i Theta_j / 2] dx,
//!
//! with the tip-loss lift slope a_w(x) = a0 (1 - (x/s)^p). Neither matrix is symmetric.
//!
//! With chordwise bending (N > 2 chordwise terms) z and theta are each strip's least-squares
//! heave and pitch of the deflection over the chord; the chordwise-bending functions have none
//! (docs/model.md section 15), so their rows and columns of B and C are zero.

use faer::Mat;

use crate::settings::Settings;
use crate::structure::ritz::Quadrature;

/// Strip-theory parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StripTheory {
    /// Semi-span s (m).
    pub span: f64,
    /// Chord c (m).
    pub chord: f64,
    /// Lift-curve slope a0 at the root (1/rad).
    pub lift_slope: f64,
    /// Tip-loss exponent p.
    pub tip_loss_exponent: f64,
    /// Eccentricity e (chords).
    pub eccentricity: f64,
    /// Pitch damping M_thetadot.
    pub pitch_damping: f64,
}

impl StripTheory {
    /// The strip theory of the plate settings `s`.
    pub fn of(s: &Settings) -> Self {
        Self {
            span: s.span,
            chord: s.chord,
            lift_slope: s.lift_slope,
            tip_loss_exponent: s.tip_loss_exponent,
            eccentricity: s.eccentricity,
            pitch_damping: s.pitch_damping,
        }
    }

    /// a_w at xi = x / s (paper Eq. 15).
    pub fn lift_slope_at(&self, xi: f64) -> f64 {
        self.lift_slope * (1.0 - xi.powf(self.tip_loss_exponent))
    }

    /// The aerodynamic matrices (B, C), both N M x N M (nonzero on the first 2M coordinates,
    /// plunge and twist, only).
    pub fn matrices(&self, quad: &Quadrature) -> (Mat<f64>, Mat<f64>) {
        let m = quad.terms();
        let n = quad.dofs();
        let (s, c, e) = (self.span, self.chord, self.eccentricity);
        let f = &quad.basis.f;
        let ga = quad.gram(f, f, |_, xi| self.lift_slope_at(xi));
        let g1 = quad.gram(f, f, |_, _| 1.0);
        let mut b = Mat::<f64>::zeros(n, n);
        let mut cm = Mat::<f64>::zeros(n, n);
        for k in 0..m {
            for l in 0..m {
                // dx = s dxi; Theta = f / c.
                b[(k, l)] = c * s / 2.0 * ga[(k, l)];
                b[(m + k, l)] = -c * e * s / 2.0 * ga[(k, l)];
                b[(m + k, m + l)] = -c * self.pitch_damping * s / 8.0 * g1[(k, l)];
                cm[(k, m + l)] = s / 2.0 * ga[(k, l)];
                cm[(m + k, m + l)] = -e * s / 2.0 * ga[(k, l)];
            }
        }
        (b, cm)
    }
}
