//! A user-defined uniform wing section (a cantilevered beam-rod) as a structural model beside the
//! laminate plate, in the same Ritz pipeline (docs/model.md section 12), with the Goland wing as
//! its reference case.
//!
//! Bending w(y) = sum_k q_k f_k(xi) (positive down, at the elastic axis) and nose-up torsion
//! alpha(y) = sum_k q_(M+k) g_k(xi), xi = y / L, with f_k = xi^2 P_k(2 xi - 1) (clamped:
//! w = w' = 0 at the root) and g_k = xi P_k(2 xi - 1) (alpha = 0 at the root). The kinetic and
//! strain energies of the section,
//!
//! T = 1/2 int [m w'^2 + 2 S w' alpha' + I_alpha alpha'^2] dy, S = m x_cg (x_cg = distance of
//! the centre of gravity behind the elastic axis), U = 1/2 int [EI w''^2 + GJ alpha_y^2] dy,
//!
//! give the mass A and stiffness E with I_alpha about the elastic axis.

use faer::Mat;
use serde::{Deserialize, Serialize};

use crate::error::{Error, SettingsError};
use crate::settings::{in_range, within, MAX_GAUSS_POINTS, MAX_TERMS};
use crate::structure::basis::SpanwiseBasis;
use crate::structure::quadrature::gauss_legendre;
use crate::system::AeroelasticSystem;

/// The first three roots beta_n L of the clamped-free beam, 1 + cos(x) cosh(x) = 0.
pub const CANTILEVER_ROOTS: [f64; 3] = [
    1.875_104_068_711_961,
    4.694_091_132_974_175,
    7.854_757_438_237_613,
];

/// A uniform wing section: a straight cantilevered beam-rod with strip aerodynamics.
///
/// The default is the Goland wing (Goland 1945; the data of Patil, Hodges & Cesnik 2001).
///
/// ```
/// use towsteer_core::structure::section::WingSection;
/// let g = WingSection::goland();
/// assert!(g.validate().is_ok());
/// let w = g.natural_frequencies().unwrap();
/// assert!((w[0] - 48.152).abs() < 1e-3); // rad/s, coupled first bending (model.md, 12)
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WingSection {
    /// Half span L (m); the root is clamped at y = 0.
    pub half_span: f64,
    /// Chord c (m).
    pub chord: f64,
    /// Mass per unit length m (kg/m).
    pub mass_per_length: f64,
    /// Mass moment of inertia per unit length about the elastic axis I_alpha (kg m).
    pub inertia_per_length: f64,
    /// Elastic axis, as a fraction of the chord from the leading edge.
    pub elastic_axis: f64,
    /// Centre of gravity, as a fraction of the chord from the leading edge.
    pub centre_of_gravity: f64,
    /// Bending stiffness EI (N m^2).
    pub bending_stiffness: f64,
    /// Torsional stiffness GJ (N m^2).
    pub torsional_stiffness: f64,
    /// Air density rho (kg/m^3).
    pub air_density: f64,
    /// Lift-curve slope a0 (1/rad), the same on every strip (no tip loss).
    pub lift_slope: f64,
    /// Pitch-damping derivative M_thetadot of the quasi-steady model (the unsteady model has
    /// its own pitch damping from Theodorsen's terms and ignores this).
    pub pitch_damping: f64,
    /// Ritz functions per field M (M bending + M torsion degrees of freedom), 1..=20.
    pub terms: usize,
    /// Gauss-Legendre points of the spanwise integrals.
    pub gauss_points: usize,
    /// Analysis ceiling (m/s).
    pub v_max: f64,
}

impl Default for WingSection {
    fn default() -> Self {
        Self::goland()
    }
}

/// Accepted ranges of the section data.
pub mod limits {
    /// Half span (m).
    pub const HALF_SPAN: (f64, f64) = (0.05, 100.0);
    /// Chord (m).
    pub const CHORD: (f64, f64) = (0.005, 20.0);
    /// Aspect ratio L / c: strip theory describes a slender wing.
    pub const ASPECT_RATIO: (f64, f64) = (1.0, 200.0);
    /// Mass per length (kg/m).
    pub const MASS: (f64, f64) = (1e-3, 1e5);
    /// Inertia per length (kg m).
    pub const INERTIA: (f64, f64) = (1e-8, 1e6);
    /// Chord fractions of the elastic axis and the centre of gravity.
    pub const CHORD_FRACTION: (f64, f64) = (0.0, 1.0);
    /// EI and GJ (N m^2).
    pub const STIFFNESS: (f64, f64) = (1e-3, 1e12);
    /// Air density (kg/m^3).
    pub const AIR_DENSITY: (f64, f64) = (1e-3, 10.0);
    /// Lift slope (1/rad).
    pub const LIFT_SLOPE: (f64, f64) = (0.1, 10.0);
    /// Pitch damping.
    pub const PITCH_DAMPING: (f64, f64) = (-10.0, 0.0);
    /// Analysis ceiling (m/s).
    pub const V_MAX: (f64, f64) = (0.1, 400.0);
}

impl WingSection {
    /// The Goland wing: L = 6.096 m, c = 1.8288 m, m = 35.71 kg/m, I_alpha = 8.64 kg m about the
    /// elastic axis, elastic axis at 33 % and centre of gravity at 43 % of the chord,
    /// EI = 9.77e6 N m^2, GJ = 0.987e6 N m^2, sea level, a0 = 2 pi, M = 10, v_max = 250 m/s.
    pub fn goland() -> Self {
        Self {
            half_span: 6.096,
            chord: 1.8288,
            mass_per_length: 35.71,
            inertia_per_length: 8.64,
            elastic_axis: 0.33,
            centre_of_gravity: 0.43,
            bending_stiffness: 9.77e6,
            torsional_stiffness: 0.987e6,
            air_density: 1.225,
            lift_slope: 2.0 * std::f64::consts::PI,
            pitch_damping: -1.2,
            terms: 10,
            gauss_points: 32,
            v_max: 250.0,
        }
    }

    /// Checks every value against its accepted range; the error names the first bad field.
    pub fn validate(&self) -> Result<(), SettingsError> {
        within("half_span", self.half_span, limits::HALF_SPAN)?;
        within("chord", self.chord, limits::CHORD)?;
        within(
            "aspect ratio half_span/chord",
            self.half_span / self.chord,
            limits::ASPECT_RATIO,
        )?;
        within("mass_per_length", self.mass_per_length, limits::MASS)?;
        within(
            "inertia_per_length",
            self.inertia_per_length,
            limits::INERTIA,
        )?;
        in_range("elastic_axis", self.elastic_axis, 0.0, 1.0)?;
        in_range("centre_of_gravity", self.centre_of_gravity, 0.0, 1.0)?;
        within(
            "bending_stiffness",
            self.bending_stiffness,
            limits::STIFFNESS,
        )?;
        within(
            "torsional_stiffness",
            self.torsional_stiffness,
            limits::STIFFNESS,
        )?;
        within("air_density", self.air_density, limits::AIR_DENSITY)?;
        within("lift_slope", self.lift_slope, limits::LIFT_SLOPE)?;
        in_range(
            "pitch_damping",
            self.pitch_damping,
            limits::PITCH_DAMPING.0,
            limits::PITCH_DAMPING.1,
        )?;
        let e = self.eccentricity();
        let max = crate::settings::limits::pitch_damping_max(e, self.lift_slope);
        if self.pitch_damping >= max {
            return Err(SettingsError::PitchDampingNotDissipative {
                value: self.pitch_damping,
                max,
                eccentricity: e,
                lift_slope: self.lift_slope,
            });
        }
        in_range("terms", self.terms as f64, 1.0, MAX_TERMS as f64)?;
        in_range(
            "gauss_points",
            self.gauss_points as f64,
            (self.terms + 2) as f64,
            MAX_GAUSS_POINTS as f64,
        )?;
        within("v_max", self.v_max, limits::V_MAX)?;
        // The mass matrix is positive definite exactly when I_alpha > m x_cg^2 (the inertia
        // about the centre of gravity is positive).
        let x = self.cg_offset();
        let i_cg = self.inertia_per_length - self.mass_per_length * x * x;
        if i_cg <= 0.0 {
            return Err(SettingsError::OutOfRange {
                field: "inertia_per_length (about the elastic axis)",
                value: self.inertia_per_length,
                min: self.mass_per_length * x * x,
                max: limits::INERTIA.1,
            });
        }
        Ok(())
    }

    /// Semichord b = c / 2 (m).
    pub fn semichord(&self) -> f64 {
        self.chord / 2.0
    }

    /// Theodorsen's a: the elastic axis behind mid-chord in semichords (Goland: -0.34).
    pub fn theodorsen_a(&self) -> f64 {
        2.0 * self.elastic_axis - 1.0
    }

    /// x_cg: the distance (m) of the centre of gravity behind the elastic axis.
    pub fn cg_offset(&self) -> f64 {
        (self.centre_of_gravity - self.elastic_axis) * self.chord
    }

    /// The aerodynamic centre (quarter chord) ahead of the elastic axis, in chords, the e of the
    /// quasi-steady strip theory.
    pub fn eccentricity(&self) -> f64 {
        self.elastic_axis - 0.25
    }

    /// Degrees of freedom 2M.
    pub fn dofs(&self) -> usize {
        2 * self.terms
    }

    /// The bending and torsion functions at the Gauss points, and the Gauss weights on [0, 1].
    pub fn tables(&self) -> (SpanwiseBasis, SpanwiseBasis, Vec<f64>) {
        let (x, w) = gauss_legendre(self.gauss_points);
        (
            SpanwiseBasis::new(self.terms, &x),
            SpanwiseBasis::torsion(self.terms, &x),
            w,
        )
    }

    /// Mass A and stiffness E (2M x 2M), dofs ordered [bending; torsion].
    ///
    /// A = L int [m f f^T, S f g^T; S g f^T, I_alpha g g^T] dxi,
    /// E = int [EI/L^3 f'' f''^T, 0; 0, GJ/L g' g'^T] dxi.
    pub fn structure(&self) -> Result<(Mat<f64>, Mat<f64>), SettingsError> {
        self.validate()?;
        let (f, g, w) = self.tables();
        let m = self.terms;
        let l = self.half_span;
        let s = self.mass_per_length * self.cg_offset();
        let mut a = Mat::<f64>::zeros(2 * m, 2 * m);
        let mut e = Mat::<f64>::zeros(2 * m, 2 * m);
        let ei = self.bending_stiffness / (l * l * l);
        let gj = self.torsional_stiffness / l;
        for (p, &wp) in w.iter().enumerate() {
            let (fp, gp) = (&f.f[p * m..(p + 1) * m], &g.f[p * m..(p + 1) * m]);
            let f2 = &f.d2f[p * m..(p + 1) * m];
            let g1 = &g.df[p * m..(p + 1) * m];
            for i in 0..m {
                for j in 0..m {
                    a[(i, j)] += wp * l * self.mass_per_length * fp[i] * fp[j];
                    a[(i, m + j)] += wp * l * s * fp[i] * gp[j];
                    a[(m + i, j)] += wp * l * s * gp[i] * fp[j];
                    a[(m + i, m + j)] += wp * l * self.inertia_per_length * gp[i] * gp[j];
                    e[(i, j)] += wp * ei * f2[i] * f2[j];
                    e[(m + i, m + j)] += wp * gj * g1[i] * g1[j];
                }
            }
        }
        Ok((a, e))
    }

    /// Coupled natural frequencies (rad/s), ascending.
    pub fn natural_frequencies(&self) -> Result<Vec<f64>, Error> {
        let (a, e) = self.structure()?;
        let n = a.nrows();
        let none = Mat::<f64>::zeros(n, n);
        let modal = AeroelasticSystem::new(a, none.clone(), none, e, self.air_density)?.modal()?;
        Ok(modal.omega2.iter().map(|w| w.max(0.0).sqrt()).collect())
    }

    /// The uncoupled closed-form frequencies (rad/s) of the uniform cantilever: bending
    /// (beta_n L)^2 sqrt(EI / (m L^4)) for the first three roots of 1 + cos cosh = 0, and
    /// torsion (2n - 1) pi / 2 sqrt(GJ / (I_alpha L^2)), n = 1..3 (I_alpha about the elastic
    /// axis, which is the rotation axis of uncoupled torsion only when x_cg = 0).
    pub fn uncoupled_frequencies(&self) -> ([f64; 3], [f64; 3]) {
        let l = self.half_span;
        let bend = (self.bending_stiffness / (self.mass_per_length * l.powi(4))).sqrt();
        let tors = (self.torsional_stiffness / (self.inertia_per_length * l * l)).sqrt();
        let pi = std::f64::consts::PI;
        (
            CANTILEVER_ROOTS.map(|r| r * r * bend),
            [1.0, 3.0, 5.0].map(|n| n * pi / 2.0 * tors),
        )
    }
}
