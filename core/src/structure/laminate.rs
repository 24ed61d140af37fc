//! Orthotropic ply, material invariants, bending lamination parameters and the
//! bending stiffness D(x) of a tow-steered symmetric laminate (paper Eqs. 6-12).

use crate::error::SettingsError;
use crate::settings::{Design, Settings};

/// The most plies a half stack may have, everywhere a layup enters (the C API, the CLI, the
/// FMU's resources): far more than any plate laminate, and a bound on the work of a design.
pub const MAX_PLIES: usize = 1000;

/// Checks that a half stack of `plies` plies has 1 to [`MAX_PLIES`] plies.
///
/// ```
/// use towsteer_core::structure::laminate::{check_ply_count, MAX_PLIES};
/// assert!(check_ply_count(3).is_ok());
/// assert!(check_ply_count(MAX_PLIES + 1).is_err());
/// ```
pub fn check_ply_count(plies: usize) -> Result<(), SettingsError> {
    if (1..=MAX_PLIES).contains(&plies) {
        Ok(())
    } else {
        Err(SettingsError::OutOfRange {
            field: "the number of half-stack plies",
            value: plies as f64,
            min: 1.0,
            max: MAX_PLIES as f64,
        })
    }
}

/// Reduced stiffnesses of an orthotropic ply (paper Eqs. 7-8) and its invariants (Eqs. 9-10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ply {
    /// Q11 = E1 / (1 - nu12 nu21).
    pub q11: f64,
    /// Q22 = E2 / (1 - nu12 nu21).
    pub q22: f64,
    /// Q12 = nu12 E2 / (1 - nu12 nu21).
    pub q12: f64,
    /// Q66 = G12.
    pub q66: f64,
}

/// Material invariants U1..U5 (Tsai & Pagano; U5 = (U1 - U4) / 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Invariants {
    /// U1 = (3 Q11 + 3 Q22 + 2 Q12 + 4 Q66) / 8.
    pub u1: f64,
    /// U2 = (Q11 - Q22) / 2.
    pub u2: f64,
    /// U3 = (Q11 + Q22 - 2 Q12 - 4 Q66) / 8.
    pub u3: f64,
    /// U4 = (Q11 + Q22 + 6 Q12 - 4 Q66) / 8.
    pub u4: f64,
    /// U5 = (U1 - U4) / 2.
    pub u5: f64,
}

impl Ply {
    /// The ply of the given moduli (Pa) and major Poisson ratio.
    pub fn new(e1: f64, e2: f64, g12: f64, nu12: f64) -> Self {
        let nu21 = nu12 * e2 / e1;
        let denom = 1.0 - nu12 * nu21;
        Self {
            q11: e1 / denom,
            q22: e2 / denom,
            q12: nu12 * e2 / denom,
            q66: g12,
        }
    }

    /// The ply of the settings' material.
    pub fn from_settings(s: &Settings) -> Self {
        Self::new(s.e1, s.e2, s.g12, s.nu12)
    }

    /// The invariants U1..U5.
    pub fn invariants(&self) -> Invariants {
        let (q11, q22, q12, q66) = (self.q11, self.q22, self.q12, self.q66);
        let u1 = (3.0 * q11 + 3.0 * q22 + 2.0 * q12 + 4.0 * q66) / 8.0;
        let u4 = (q11 + q22 + 6.0 * q12 - 4.0 * q66) / 8.0;
        Invariants {
            u1,
            u2: (q11 - q22) / 2.0,
            u3: (q11 + q22 - 2.0 * q12 - 4.0 * q66) / 8.0,
            u4,
            u5: (u1 - u4) / 2.0,
        }
    }

    /// Transformed reduced stiffness Qbar of the ply at angle `theta` (rad), measured from
    /// +x toward +y, as `[Q11, Q12, Q22, Q16, Q26, Q66]` by direct rotation.
    pub fn qbar(&self, theta: f64) -> [f64; 6] {
        let (s, c) = theta.sin_cos();
        let (c2, s2) = (c * c, s * s);
        let (q11, q22, q12, q66) = (self.q11, self.q22, self.q12, self.q66);
        [
            q11 * c2 * c2 + 2.0 * (q12 + 2.0 * q66) * s2 * c2 + q22 * s2 * s2,
            (q11 + q22 - 4.0 * q66) * s2 * c2 + q12 * (s2 * s2 + c2 * c2),
            q11 * s2 * s2 + 2.0 * (q12 + 2.0 * q66) * s2 * c2 + q22 * c2 * c2,
            (q11 - q12 - 2.0 * q66) * s * c2 * c + (q12 - q22 + 2.0 * q66) * s2 * s * c,
            (q11 - q12 - 2.0 * q66) * s2 * s * c + (q12 - q22 + 2.0 * q66) * s * c2 * c,
            (q11 + q22 - 2.0 * q12 - 2.0 * q66) * s2 * c2 + q66 * (s2 * s2 + c2 * c2),
        ]
    }
}

/// Bending lamination parameters zeta9..zeta12 (paper Eq. 11).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LaminationParameters {
    /// zeta9: through-thickness weighted mean of cos 2 theta.
    pub z9: f64,
    /// zeta10: of cos 4 theta.
    pub z10: f64,
    /// zeta11: of sin 2 theta.
    pub z11: f64,
    /// zeta12: of sin 4 theta.
    pub z12: f64,
}

/// Bending stiffness `[D11, D12, D22, D16, D26, D66]` (N m).
pub type Bending = [f64; 6];

/// A symmetric laminate of one ply material with the linear tow path of paper Eq. 6.
///
/// ```
/// use towsteer_core::{structure::laminate::Laminate, Design, Settings};
/// let lam = Laminate::new(&Settings::default(), &Design::c1());
/// let d = lam.bending_at(0.0);
/// // D from lamination parameters equals the direct ply sum.
/// let direct = lam.bending_by_ply_sum(0.0);
/// assert!((d[0] - direct[0]).abs() < 1e-12 * direct[0]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Laminate {
    ply: Ply,
    inv: Invariants,
    /// Half stack angles (rad), outer ply first.
    half_stack: Vec<f64>,
    /// Through-thickness weight of each half-stack ply pair, u_out^3 - u_in^3 (they sum to 1).
    weights: Vec<f64>,
    /// Tow angles (T0_k, T1_k) of each half-stack ply (rad).
    tow: Vec<(f64, f64)>,
    /// Total thickness h (m).
    thickness: f64,
}

impl Laminate {
    /// The laminate of `design` in the material and ply thickness of `settings`.
    pub fn new(settings: &Settings, design: &Design) -> Self {
        let ply = Ply::from_settings(settings);
        let n = design.layup.len();
        let weights = (0..n)
            .map(|i| {
                let u_out = (n - i) as f64 / n as f64;
                let u_in = (n - i - 1) as f64 / n as f64;
                u_out.powi(3) - u_in.powi(3)
            })
            .collect();
        Self {
            ply,
            inv: ply.invariants(),
            half_stack: design.layup.iter().map(|a| a.to_radians()).collect(),
            weights,
            tow: (0..n)
                .map(|k| {
                    let (a, b) = design.tow(k);
                    (a.to_radians(), b.to_radians())
                })
                .collect(),
            thickness: settings.ply_thickness * design.plies() as f64,
        }
    }

    /// Total laminate thickness h (m).
    pub fn thickness(&self) -> f64 {
        self.thickness
    }

    /// The ply material.
    pub fn ply(&self) -> &Ply {
        &self.ply
    }

    /// Fibre angle of half-stack ply `k` at xi = x / s (rad): theta_k0 + T0 + (T1 - T0) xi
    /// (paper Eq. 6), with the ply's own (T0, T1) when the design gives them per ply.
    pub fn ply_angle(&self, k: usize, xi: f64) -> f64 {
        let (t0, t1) = self.tow[k];
        self.half_stack[k] + t0 + (t1 - t0) * xi
    }

    /// Lamination parameters at xi = x / s:
    /// zeta_{9..12} = sum_k [cos 2theta, cos 4theta, sin 2theta, sin 4theta] (u_k^3 - u_{k-1}^3) / 2.
    pub fn lamination_parameters_at(&self, xi: f64) -> LaminationParameters {
        let mut lp = LaminationParameters::default();
        for (k, &w) in self.weights.iter().enumerate() {
            let theta = self.ply_angle(k, xi);
            let (s2, c2) = (2.0 * theta).sin_cos();
            let (s4, c4) = (4.0 * theta).sin_cos();
            lp.z9 += w * c2;
            lp.z10 += w * c4;
            lp.z11 += w * s2;
            lp.z12 += w * s4;
        }
        lp
    }

    /// D from lamination parameters (paper Eq. 12 with the D66 erratum of docs/model.md section 3:
    /// D66 = h^3/12 (U5 - zeta10 U3)).
    pub fn bending_from_lp(&self, lp: &LaminationParameters) -> Bending {
        let Invariants { u1, u2, u3, u4, u5 } = self.inv;
        let f = self.thickness.powi(3) / 12.0;
        [
            f * (u1 + lp.z9 * u2 + lp.z10 * u3),
            f * (u4 - lp.z10 * u3),
            f * (u1 - lp.z9 * u2 + lp.z10 * u3),
            f * (lp.z11 * u2 / 2.0 + lp.z12 * u3),
            f * (lp.z11 * u2 / 2.0 - lp.z12 * u3),
            f * (u5 - lp.z10 * u3),
        ]
    }

    /// D(x) at xi = x / s, from the lamination parameters.
    pub fn bending_at(&self, xi: f64) -> Bending {
        self.bending_from_lp(&self.lamination_parameters_at(xi))
    }

    /// D(x) by direct ply summation, D = sum_k Qbar_k (z_k^3 - z_{k-1}^3) / 3: the identity
    /// check of [`Laminate::bending_at`].
    pub fn bending_by_ply_sum(&self, xi: f64) -> Bending {
        let n = self.half_stack.len();
        let half = self.thickness / 2.0;
        let mut d = [0.0; 6];
        for i in 0..n {
            let z_out = half * (n - i) as f64 / n as f64;
            let z_in = half * (n - i - 1) as f64 / n as f64;
            // The ply and its mirror image below the mid-plane.
            let dz3 = 2.0 * (z_out.powi(3) - z_in.powi(3)) / 3.0;
            let q = self.ply.qbar(self.ply_angle(i, xi));
            for (dk, qk) in d.iter_mut().zip(q) {
                *dk += qk * dz3;
            }
        }
        d
    }
}

/// The smallest radius of curvature (m) of a fibre whose angle varies linearly along the span
/// from `root` to `tip` (radians, measured from +x toward +y), over a span `span` (m):
/// `f64::INFINITY` for a straight fibre (root = tip).
///
/// A fibre path y(x) has dy/dx = tan theta(x), so its curvature is
/// kappa = y'' / (1 + y'^2)^(3/2) = theta'(x) cos theta(x), with the constant
/// theta' = (tip - root) / span. |cos theta| is largest (1) where the path passes through a
/// multiple of pi (a fibre along the span), otherwise at an end of the span, so
/// R_min = span / (|tip - root| max |cos theta|) (docs/model.md section 3).
///
/// ```
/// use towsteer_core::structure::laminate::min_steering_radius;
/// // The paper's C1 optimum, 0-degree ply: T0 = -13.84, T1 = 62.83 deg over 0.3048 m passes
/// // through 0 degrees, so R = s / |T1 - T0| = 0.228 m.
/// let r = min_steering_radius((-13.84f64).to_radians(), 62.83f64.to_radians(), 0.3048);
/// assert!((r - 0.3048 / (62.83f64 + 13.84).to_radians()).abs() < 1e-12);
/// assert_eq!(min_steering_radius(0.3, 0.3, 0.3048), f64::INFINITY);
/// ```
pub fn min_steering_radius(root: f64, tip: f64, span: f64) -> f64 {
    let turn = (tip - root).abs();
    if turn == 0.0 {
        return f64::INFINITY;
    }
    let (lo, hi) = (root.min(tip), root.max(tip));
    // A multiple of pi inside [lo, hi]: the fibre is along the span there.
    let along_span = (lo / std::f64::consts::PI).ceil() <= (hi / std::f64::consts::PI).floor();
    let cos_max = if along_span {
        1.0
    } else {
        root.cos().abs().max(tip.cos().abs())
    };
    span / (turn * cos_max)
}

/// The smallest steering radius (m) of each half-stack ply of `design` over the span `span`
/// (m), outer ply first (a ply and its mirror image share their path): see
/// [`min_steering_radius`]. `f64::INFINITY` for a straight-fibre ply.
pub fn steering_radii(design: &Design, span: f64) -> Vec<f64> {
    design
        .layup
        .iter()
        .enumerate()
        .map(|(k, angle)| {
            let (t0, t1) = design.tow(k);
            min_steering_radius((angle + t0).to_radians(), (angle + t1).to_radians(), span)
        })
        .collect()
}

/// The design's steering radius: the smallest of [`steering_radii`] (m), `None` when every
/// fibre is straight.
pub fn min_steering_radius_of(design: &Design, span: f64) -> Option<f64> {
    let r = steering_radii(design, span)
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    r.is_finite().then_some(r)
}
