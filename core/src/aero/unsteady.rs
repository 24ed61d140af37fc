//! Unsteady strip theory (Theodorsen) on the Ritz functions: the strip matrices of the plate and
//! of a wing section (docs/model.md section 12). Their finite-state form is
//! [`crate::aero::finite_state`].
//!
//! Per strip, with the plunge h (positive down) and nose-up twist alpha at the reference axis,
//! the semichord b, Theodorsen's a (the axis behind mid-chord in semichords), the arm e_ac of the
//! aerodynamic centre ahead of the axis and the three-quarter-chord point d = b (1/2 - a) behind
//! the axis, the lift (up) and moment (nose up) are
//!
//! L = pi rho b^2 (h'' + V alpha' - b a alpha'') + 1/2 rho V c a_w C(k) w,
//! M = pi rho b^2 (b a h'' - V b (1/2 - a) alpha' - b^2 (1/8 + a^2) alpha'') + e_ac L_c,
//! w = V alpha + h' + d alpha' (the downwash at three-quarter chord),
//!
//! and the virtual work int (-L dh + M dalpha) dy gives, with the strip matrices below,
//!
//! (A + rho Ma) q'' + rho V Da q' + E q = -rho V C(k) [V Wt q + D q'],  D = Wz + d Wt.

use faer::Mat;

use crate::aero::strip::StripTheory;
use crate::error::Error;
use crate::settings::Settings;
use crate::structure::ritz::Quadrature;
use crate::structure::section::WingSection;
use crate::system::AeroelasticSystem;

/// The strip matrices of unsteady strip theory (all n x n, per unit rho):
///
/// Ma_ij = pi int b^2 [Z_i Z_j - b a (Z_i T_j + T_i Z_j) + b^2 (1/8 + a^2) T_i T_j] dy (apparent mass),
/// Da_ij = pi int b^2 [Z_i T_j + b (1/2 - a) T_i T_j] dy (apparent damping, times V),
/// Wz_ij = int c a_w / 2 (Z_i - e_ac T_i) Z_j dy, Wt_ij = int c a_w / 2 (Z_i - e_ac T_i) T_j dy
/// (circulatory), and Tt_ij = int T_i T_j dy for the quasi-steady pitch damping; Z and T are the
/// plunge and twist of coordinate i along the span.
#[derive(Debug, Clone, PartialEq)]
pub struct UnsteadyMatrices {
    /// Semichord b (m).
    pub semichord: f64,
    /// Chord c (m).
    pub chord: f64,
    /// Theodorsen's a.
    pub a: f64,
    /// Apparent mass Ma.
    pub ma: Mat<f64>,
    /// Apparent damping Da.
    pub da: Mat<f64>,
    /// Circulatory plunge-rate matrix Wz.
    pub wz: Mat<f64>,
    /// Circulatory twist matrix Wt.
    pub wt: Mat<f64>,
    /// int T_i T_j dy.
    pub tt: Mat<f64>,
}

/// One spanwise quadrature point of the strip integrals.
struct Strip {
    /// dy weight (m).
    weight: f64,
    /// Lift slope a_w.
    lift_slope: f64,
    /// Tip-loss factor of the strip (1 without tip loss), which scales the apparent-mass terms.
    tip_factor: f64,
    /// Plunge of each coordinate.
    z: Vec<f64>,
    /// Twist of each coordinate.
    t: Vec<f64>,
}

impl UnsteadyMatrices {
    fn assemble(n: usize, chord: f64, a: f64, e_ac: f64, strips: &[Strip]) -> Self {
        let b = chord / 2.0;
        let pi = std::f64::consts::PI;
        let z0 = || Mat::<f64>::zeros(n, n);
        let (mut ma, mut da, mut wz, mut wt, mut tt) = (z0(), z0(), z0(), z0(), z0());
        for s in strips {
            let w = s.weight;
            let pb2 = w * s.tip_factor * pi * b * b;
            let half = w * chord * s.lift_slope / 2.0;
            for i in 0..n {
                let (zi, ti) = (s.z[i], s.t[i]);
                let fi = half * (zi - e_ac * ti);
                for j in 0..n {
                    let (zj, tj) = (s.z[j], s.t[j]);
                    ma[(i, j)] += pb2
                        * (zi * zj - b * a * (zi * tj + ti * zj)
                            + b * b * (0.125 + a * a) * ti * tj);
                    da[(i, j)] += pb2 * (zi * tj + b * (0.5 - a) * ti * tj);
                    wz[(i, j)] += fi * zj;
                    wt[(i, j)] += fi * tj;
                    tt[(i, j)] += w * ti * tj;
                }
            }
        }
        Self {
            semichord: b,
            chord,
            a,
            ma,
            da,
            wz,
            wt,
            tt,
        }
    }

    /// The matrices of the paper's plate (docs/model.md section 12): the reference axis at
    /// mid-chord (a = 0), the aerodynamic centre e c ahead of it, and the tip-loss factor
    /// 1 - (x/s)^p on the whole strip loading (the lift slope a_w of the circulatory terms and the
    /// apparent-mass terms alike, so that each strip stays a scaled two-dimensional section: with
    /// the factor on the circulatory terms only, the strip damping is indefinite near the tip and
    /// the highest Ritz modes flutter at any speed). With chordwise bending the plunge and twist
    /// are each strip's least-squares heave and pitch: the chordwise-bending coordinates have
    /// none (docs/model.md section 15).
    pub fn plate(settings: &Settings, quad: &Quadrature) -> Self {
        let m = quad.terms();
        let n = quad.dofs();
        let strip = StripTheory::of(settings);
        let (s, c) = (settings.span, settings.chord);
        let mut z = vec![0.0; n];
        let mut t = vec![0.0; n];
        let rows: Vec<Strip> = quad
            .basis
            .points
            .iter()
            .zip(&quad.weights)
            .enumerate()
            .map(|(p, (&xi, &w))| {
                for k in 0..m {
                    let f = quad.basis.value(p, k);
                    z[k] = f;
                    t[m + k] = f / c;
                }
                Strip {
                    weight: s * w,
                    lift_slope: strip.lift_slope_at(xi),
                    tip_factor: 1.0 - xi.powf(settings.tip_loss_exponent),
                    z: z.clone(),
                    t: t.clone(),
                }
            })
            .collect();
        Self::assemble(n, c, 0.0, settings.eccentricity * c, &rows)
    }

    /// The matrices of a uniform wing section (no tip loss; the aerodynamic centre at the
    /// quarter chord).
    pub fn section(section: &WingSection) -> Self {
        let (f, g, w) = section.tables();
        let m = section.terms;
        let n = 2 * m;
        let rows: Vec<Strip> = (0..w.len())
            .map(|p| {
                let mut z = vec![0.0; n];
                let mut t = vec![0.0; n];
                z[..m].copy_from_slice(&f.f[p * m..(p + 1) * m]);
                t[m..].copy_from_slice(&g.f[p * m..(p + 1) * m]);
                Strip {
                    weight: w[p] * section.half_span,
                    lift_slope: section.lift_slope,
                    tip_factor: 1.0,
                    z,
                    t,
                }
            })
            .collect();
        Self::assemble(
            n,
            section.chord,
            section.theodorsen_a(),
            section.eccentricity() * section.chord,
            &rows,
        )
    }

    /// Number of generalised coordinates n.
    pub fn dofs(&self) -> usize {
        self.ma.nrows()
    }

    /// The three-quarter-chord point behind the axis, d = b (1/2 - a) (m).
    pub fn collocation(&self) -> f64 {
        self.semichord * (0.5 - self.a)
    }

    /// The quasi-steady limit (B, C): C(k) = 1, no apparent mass, the downwash at the
    /// aerodynamic centre instead of the three-quarter chord (no pitch-rate lift), and the
    /// empirical pitch damping M_thetadot in its place: B = Wz - c^3 M_thetadot / 8 Tt, C = Wt.
    /// For the plate these are the matrices of [`crate::aero::strip::StripTheory::matrices`] (the same
    /// integrals summed in another order: equal to round-off).
    pub fn quasi_steady(&self, pitch_damping: f64) -> (Mat<f64>, Mat<f64>) {
        let c3 = self.chord.powi(3);
        let b = Mat::from_fn(self.dofs(), self.dofs(), |i, j| {
            self.wz[(i, j)] - c3 * pitch_damping / 8.0 * self.tt[(i, j)]
        });
        (b, self.wt.clone())
    }
}

impl WingSection {
    /// The quasi-steady aeroelastic system of the section (strip theory of docs/model.md
    /// section 5 with the section's e = x_ea - 1/4, its M_thetadot and no tip loss).
    pub fn quasi_steady_system(&self) -> Result<AeroelasticSystem, Error> {
        let (a, e) = self.structure()?;
        let u = UnsteadyMatrices::section(self);
        let (b, c) = u.quasi_steady(self.pitch_damping);
        Ok(AeroelasticSystem::new(a, b, c, e, self.air_density)?)
    }
}
