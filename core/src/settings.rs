//! Settings of the plate model and of the stability analysis, with the defaults of
//! docs/model.md section 1, and the design (layup and tow path).

use serde::{Deserialize, Serialize};

use crate::aero::kind::{Aerodynamics, MASS_RATIO_MIN};
use crate::error::SettingsError;

/// Every physical and numerical setting of the plate model.
///
/// The defaults are the plate, material and air of the paper (docs/model.md section 1) and the
/// converged numerical settings (M = 12 spanwise terms, 64 Gauss points).
///
/// ```
/// use towsteer_core::Settings;
/// let s = Settings::default();
/// assert_eq!(s.terms, 12);
/// assert!(s.validate().is_ok());
/// let bad = Settings { span: -1.0, ..Settings::default() };
/// assert_eq!(bad.validate().unwrap_err().to_string(), "span must be positive, got -1");
/// let far = Settings { span: 2e3, ..Settings::default() };
/// assert_eq!(far.validate().unwrap_err().to_string(), "span must lie in [0.05, 10], got 2000");
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Settings {
    /// Semi-span s (m); the root is clamped at x = 0.
    pub span: f64,
    /// Chord c (m).
    pub chord: f64,
    /// Thickness of one ply (m).
    pub ply_thickness: f64,
    /// Fibre-direction Young's modulus E1 (Pa).
    pub e1: f64,
    /// Transverse Young's modulus E2 (Pa).
    pub e2: f64,
    /// In-plane shear modulus G12 (Pa).
    pub g12: f64,
    /// Major Poisson ratio nu12.
    pub nu12: f64,
    /// Material density (kg/m^3).
    pub density: f64,
    /// Air density rho (kg/m^3).
    pub air_density: f64,
    /// Two-dimensional lift-curve slope a0 (1/rad); a_w(x) = a0 (1 - (x/s)^p).
    pub lift_slope: f64,
    /// Exponent p of the tip-loss factor 1 - (x/s)^p (paper Eq. 15: 3).
    pub tip_loss_exponent: f64,
    /// Eccentricity e of the aerodynamic centre ahead of the reference axis, in chords (Eq. 16).
    pub eccentricity: f64,
    /// Unsteady pitch-damping derivative M_thetadot (Eq. 14).
    pub pitch_damping: f64,
    /// Number M of spanwise Ritz terms per chordwise order, 1..=20.
    pub terms: usize,
    /// Gauss-Legendre points for the spanwise integrals.
    pub gauss_points: usize,
    /// Number N of chordwise Ritz terms, 2..=12 (N M degrees of freedom): 2 is the paper's
    /// chordwise-rigid plate (w linear in y); more add chordwise bending (docs/model.md
    /// section 15).
    pub chord_terms: usize,
    /// Analysis ceiling (m/s): no instability is reported above it.
    pub v_max: f64,
    /// Required damping ratio: the flutter speed is the lowest speed at which an oscillatory
    /// mode's damping ratio falls to this value from above, or at which a mode that never
    /// reached it goes unstable (0 is the paper's definition; docs/model.md section 6).
    pub damping_required: f64,
    /// The aerodynamic model (JSON `"quasi-steady"`, the default, or `"unsteady"`); left out of
    /// the serialised form when it is the default.
    #[serde(skip_serializing_if = "Aerodynamics::is_default")]
    pub aero: Aerodynamics,
    /// Whether the bounds that involve the design hold (docs/model.md section 11): `true`, the
    /// default, rejects a laminate outside the thin-plate and mass-ratio bounds of
    /// [`Settings::check_laminate`] and stops every search at the validity speed of the
    /// aerodynamics ([`Settings::validity_speed`]) when that is below `v_max`; `false` analyses
    /// any laminate up to `v_max`, for a study of where the model stops holding (its answers
    /// beyond the bounds are outside the model's validity). Left out of the serialised form when
    /// `true`.
    #[serde(skip_serializing_if = "is_true")]
    pub design_bounds: bool,
}

fn is_true(b: &bool) -> bool {
    *b
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            span: 0.3048,
            chord: 0.0762,
            ply_thickness: 0.134e-3,
            e1: 98.0e9,
            e2: 7.9e9,
            g12: 5.6e9,
            nu12: 0.28,
            density: 1520.0,
            air_density: 1.225,
            lift_slope: 2.0 * std::f64::consts::PI,
            tip_loss_exponent: 3.0,
            eccentricity: 0.25,
            pitch_damping: -1.2,
            terms: 12,
            gauss_points: 64,
            chord_terms: 2,
            v_max: 150.0,
            damping_required: 0.0,
            aero: Aerodynamics::QuasiSteady,
            design_bounds: true,
        }
    }
}

/// Largest number of spanwise terms accepted (plates and uniform sections): on the accepted
/// designs drawn, M = 20 agrees with M = 30 to 1e-3 on 653 of 654 (docs/model.md section 11),
/// and the cost grows as M^3 to M^4.
pub const MAX_TERMS: usize = 20;
/// Largest number of Gauss points accepted.
pub const MAX_GAUSS_POINTS: usize = 1024;
/// Fewest chordwise terms accepted: the chordwise-rigid plate (plunge and twist).
pub const MIN_CHORD_TERMS: usize = 2;
/// Largest number of chordwise terms accepted: the paper's plates converge to 0.05 % in the
/// instability speed by N = 8 (docs/model.md section 15), and the cost grows as N^3 to N^4.
pub const MAX_CHORD_TERMS: usize = 12;

/// The accepted range [min, max] of every physical setting (docs/model.md section 11 gives the
/// reasons). [`Settings::validate`] rejects a value outside it with an error naming the value and
/// the range, so that every interface (CLI, C API, FMU) accepts exactly these.
pub mod limits {
    /// Semi-span s (m).
    pub const SPAN: (f64, f64) = (0.05, 10.0);
    /// Chord c (m).
    pub const CHORD: (f64, f64) = (0.005, 2.0);
    /// Aspect ratio s / c of the semi-span: strip theory and the chordwise-rigid Ritz space
    /// (w linear in y) describe a slender plate.
    pub const ASPECT_RATIO: (f64, f64) = (1.0, 200.0);
    /// Ply thickness (m).
    pub const PLY_THICKNESS: (f64, f64) = (1e-5, 1e-2);
    /// E1, E2 and G12 (Pa).
    pub const MODULUS: (f64, f64) = (1e8, 1e12);
    /// Major Poisson ratio nu12 (also nu12^2 < E1 / E2).
    pub const NU12: (f64, f64) = (0.0, 0.6);
    /// Material density (kg/m^3).
    pub const DENSITY: (f64, f64) = (100.0, 25_000.0);
    /// Air density (kg/m^3): from about 30 km altitude to well above sea level.
    pub const AIR_DENSITY: (f64, f64) = (1e-3, 10.0);
    /// Lift-curve slope a0 (1/rad).
    pub const LIFT_SLOPE: (f64, f64) = (0.1, 10.0);
    /// Exponent of the tip-loss factor.
    pub const TIP_LOSS_EXPONENT: (f64, f64) = (0.5, 20.0);
    /// Eccentricity e (chords): the aerodynamic centre lies on the chord, whose midpoint is the
    /// reference axis.
    pub const ECCENTRICITY: (f64, f64) = (-0.5, 0.5);
    /// Pitch-damping derivative M_thetadot; the upper end is further limited by
    /// [`pitch_damping_max`].
    pub const PITCH_DAMPING: (f64, f64) = (-10.0, 0.0);
    /// Analysis ceiling v_max (m/s): quasi-steady incompressible strip theory is a low-speed
    /// model (Mach ~1 at the top end already).
    pub const V_MAX: (f64, f64) = (0.1, 400.0);
    /// Required damping ratio.
    pub const DAMPING_REQUIRED: (f64, f64) = (0.0, 0.5);
    /// Largest laminate thickness over chord, h / c (h = plies x ply thickness): Kirchhoff plate
    /// theory and thin-aerofoil strip theory both describe a thin plate.
    pub const THICKNESS_TO_CHORD_MAX: f64 = 0.1;
    pub use crate::aero::kind::{MASS_RATIO_MIN, STIFFNESS_RATIO_MAX};

    /// The largest accepted pitch damping for eccentricity `e` and lift slope `a0`: strip
    /// aerodynamic damping is dissipative (B positive definite) exactly when the strip quadratic
    /// form c a_w z^2 / 2 - c^2 e a_w z theta / 2 - c^3 M_thetadot theta^2 / 8 is, i.e. when
    /// -M_thetadot > e^2 a_w for every a_w in (0, a0]. Beyond it a torsion mode has negative
    /// aerodynamic damping at every speed and the model flutters at V = 0+.
    pub fn pitch_damping_max(e: f64, a0: f64) -> f64 {
        -e * e * a0
    }
}

fn finite(field: &'static str, value: f64) -> Result<f64, SettingsError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SettingsError::NotFinite { field, value })
    }
}

pub(crate) fn in_range(
    field: &'static str,
    value: f64,
    min: f64,
    max: f64,
) -> Result<f64, SettingsError> {
    finite(field, value)?;
    if (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(SettingsError::OutOfRange {
            field,
            value,
            min,
            max,
        })
    }
}

/// [`in_range`] for a range of [`limits`]; a zero or negative value of a quantity whose range is
/// positive is reported as not positive (the message the interfaces have always given).
pub(crate) fn within(
    field: &'static str,
    value: f64,
    (min, max): (f64, f64),
) -> Result<f64, SettingsError> {
    finite(field, value)?;
    if min > 0.0 && value <= 0.0 {
        return Err(SettingsError::NotPositive { field, value });
    }
    in_range(field, value, min, max)
}

impl Settings {
    /// Checks every setting against its accepted range ([`limits`]); the error names the first
    /// bad field, its value and the range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        within("span", self.span, limits::SPAN)?;
        within("chord", self.chord, limits::CHORD)?;
        within(
            "aspect ratio span/chord",
            self.span / self.chord,
            limits::ASPECT_RATIO,
        )?;
        within("ply_thickness", self.ply_thickness, limits::PLY_THICKNESS)?;
        within("e1", self.e1, limits::MODULUS)?;
        within("e2", self.e2, limits::MODULUS)?;
        within("g12", self.g12, limits::MODULUS)?;
        finite("nu12", self.nu12)?;
        if self.nu12 * self.nu12 >= self.e1 / self.e2 {
            return Err(SettingsError::InadmissiblePoisson {
                nu12: self.nu12,
                e1: self.e1,
                e2: self.e2,
            });
        }
        within("nu12", self.nu12, limits::NU12)?;
        within("density", self.density, limits::DENSITY)?;
        within("air_density", self.air_density, limits::AIR_DENSITY)?;
        within("lift_slope", self.lift_slope, limits::LIFT_SLOPE)?;
        within(
            "tip_loss_exponent",
            self.tip_loss_exponent,
            limits::TIP_LOSS_EXPONENT,
        )?;
        within("eccentricity", self.eccentricity, limits::ECCENTRICITY)?;
        within("pitch_damping", self.pitch_damping, limits::PITCH_DAMPING)?;
        let pd_max = limits::pitch_damping_max(self.eccentricity, self.lift_slope);
        if self.pitch_damping >= pd_max {
            return Err(SettingsError::PitchDampingNotDissipative {
                value: self.pitch_damping,
                max: pd_max,
                eccentricity: self.eccentricity,
                lift_slope: self.lift_slope,
            });
        }
        in_range("terms", self.terms as f64, 1.0, MAX_TERMS as f64)?;
        let min_points = self.terms + 2;
        in_range(
            "gauss_points",
            self.gauss_points as f64,
            min_points as f64,
            MAX_GAUSS_POINTS as f64,
        )?;
        in_range(
            "chord_terms",
            self.chord_terms as f64,
            MIN_CHORD_TERMS as f64,
            MAX_CHORD_TERMS as f64,
        )?;
        within("v_max", self.v_max, limits::V_MAX)?;
        within(
            "damping_required",
            self.damping_required,
            limits::DAMPING_REQUIRED,
        )?;
        Ok(())
    }

    /// Degrees of freedom of the plate's Ritz model, N M (`chord_terms` x `terms`).
    pub fn dofs(&self) -> usize {
        self.chord_terms * self.terms
    }

    /// Surface density rho0 * h (kg/m^2) of a laminate of `plies` plies in all.
    pub fn surface_density(&self, plies: usize) -> f64 {
        self.density * self.ply_thickness * plies as f64
    }

    /// The mass ratio mu = 4 rho_m h / (pi rho c) of a laminate of `plies` plies in all: its mass
    /// per unit span over the air's apparent mass rho pi b^2.
    pub fn mass_ratio(&self, plies: usize) -> f64 {
        4.0 * self.surface_density(plies) / (std::f64::consts::PI * self.air_density * self.chord)
    }

    /// Checks a laminate of `plies` plies in all against the bounds that involve the layup:
    /// thickness over chord at most [`limits::THICKNESS_TO_CHORD_MAX`] and mass ratio at least
    /// [`limits::MASS_RATIO_MIN`] (docs/model.md section 11). With [`Settings::design_bounds`]
    /// off, every laminate passes.
    pub fn check_laminate(&self, plies: usize) -> Result<(), SettingsError> {
        if !self.design_bounds {
            return Ok(());
        }
        let thickness = self.ply_thickness * plies as f64;
        let ratio = thickness / self.chord;
        if ratio.is_nan() || ratio > limits::THICKNESS_TO_CHORD_MAX {
            return Err(SettingsError::TooThick {
                ratio,
                plies,
                thickness,
                chord: self.chord,
                max: limits::THICKNESS_TO_CHORD_MAX,
            });
        }
        let mu = self.mass_ratio(plies);
        if mu.is_nan() || mu < MASS_RATIO_MIN {
            return Err(SettingsError::TooLight {
                mu,
                plies,
                min: MASS_RATIO_MIN,
            });
        }
        Ok(())
    }

    /// The aerodynamic stiffness ratio Lambda = pi rho V^2 / (m omega_1^2) at airspeed `v` of a
    /// laminate of `plies` plies in all whose first natural frequency is `omega_1` (rad/s); see
    /// [`limits::STIFFNESS_RATIO_MAX`].
    pub fn stiffness_ratio(&self, v: f64, plies: usize, omega_1: f64) -> f64 {
        let m = self.mass_per_span(plies);
        std::f64::consts::PI * self.air_density * v * v / (m * omega_1 * omega_1)
    }

    /// The mass per unit span m = rho_m h c (kg/m) of a laminate of `plies` plies in all.
    pub fn mass_per_span(&self, plies: usize) -> f64 {
        self.surface_density(plies) * self.chord
    }

    /// The highest speed (m/s) at which the chosen aerodynamics is trusted for a laminate of
    /// `plies` plies in all whose first natural frequency is `omega_1` (rad/s):
    /// [`Aerodynamics::validity_speed`] (`+inf` with [`Settings::design_bounds`] off). A search
    /// stops at the lower of it and `v_max`.
    pub fn validity_speed(&self, plies: usize, omega_1: f64) -> f64 {
        if !self.design_bounds {
            return f64::INFINITY;
        }
        self.aero
            .validity_speed(self.air_density, self.mass_per_span(plies), omega_1)
    }
}

/// Settings that have passed [`Settings::validate`]: the only way to make one is
/// [`ValidSettings::new`], so a value of this type is valid. It reads as the [`Settings`] it holds.
///
/// ```
/// use towsteer_core::settings::{Settings, ValidSettings};
/// let s = ValidSettings::new(Settings::default()).unwrap();
/// assert_eq!(s.terms, 12);
/// assert!(ValidSettings::new(Settings { terms: 0, ..Settings::default() }).is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ValidSettings(Settings);

impl ValidSettings {
    /// `settings` once they have passed [`Settings::validate`].
    pub fn new(settings: Settings) -> Result<Self, SettingsError> {
        settings.validate()?;
        Ok(Self(settings))
    }

    /// The settings.
    pub fn get(&self) -> &Settings {
        &self.0
    }
}

impl std::ops::Deref for ValidSettings {
    type Target = Settings;
    fn deref(&self) -> &Settings {
        &self.0
    }
}

/// A design: the symmetric half stack and the linear tow path of paper Eq. 6.
///
/// Ply k follows theta_k(x) = theta_k0 + T0 + (T1 - T0) x / s, with one (T0, T1) shared by all
/// plies or, when [`Design::ply_tow`] is given, a pair (T0_k, T1_k) per ply.
///
/// ```
/// use towsteer_core::Design;
/// let c1 = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
/// assert!(c1.validate().is_ok());
/// assert!(Design::new(vec![], 0.0, 0.0).validate().is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// Ply angles of the half stack in degrees, outer ply first (the laminate is symmetric).
    pub layup: Vec<f64>,
    /// Tow-steering angle at the root T0 (degrees).
    #[serde(default)]
    pub t0: f64,
    /// Tow-steering angle at the tip T1 (degrees).
    #[serde(default)]
    pub t1: f64,
    /// Per-ply tow angles [T0_k, T1_k] (degrees), one pair per half-stack ply; when given they
    /// replace the shared `t0` and `t1`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ply_tow: Option<Vec<[f64; 2]>>,
}

impl Design {
    /// A design from its half stack (degrees, outer ply first) and tow angles (degrees).
    pub fn new(layup: Vec<f64>, t0: f64, t1: f64) -> Self {
        Self {
            layup,
            t0,
            t1,
            ply_tow: None,
        }
    }

    /// A design whose half-stack ply k follows its own tow path (T0_k, T1_k) (degrees).
    ///
    /// ```
    /// use towsteer_core::Design;
    /// let d = Design::with_ply_tow(vec![0.0, -45.0, 45.0], vec![[-13.84, 62.83]; 3]);
    /// assert!(d.validate().is_ok());
    /// assert_eq!(d.tow(2), (-13.84, 62.83));
    /// assert!(Design::with_ply_tow(vec![0.0, 45.0], vec![[0.0, 0.0]]).validate().is_err());
    /// ```
    pub fn with_ply_tow(layup: Vec<f64>, ply_tow: Vec<[f64; 2]>) -> Self {
        Self {
            layup,
            t0: 0.0,
            t1: 0.0,
            ply_tow: Some(ply_tow),
        }
    }

    /// The tow angles (T0, T1) in degrees of half-stack ply `k`.
    pub fn tow(&self, k: usize) -> (f64, f64) {
        match &self.ply_tow {
            Some(pairs) => (pairs[k][0], pairs[k][1]),
            None => (self.t0, self.t1),
        }
    }

    /// The paper's baseline C1 = [0/-45/45]s with straight fibres.
    pub fn c1() -> Self {
        Self::new(vec![0.0, -45.0, 45.0], 0.0, 0.0)
    }

    /// The paper's baseline C2 = [-45/45/45]s with straight fibres.
    pub fn c2() -> Self {
        Self::new(vec![-45.0, 45.0, 45.0], 0.0, 0.0)
    }

    /// Checks the layup and the tow angles.
    pub fn validate(&self) -> Result<(), SettingsError> {
        if self.layup.is_empty() {
            return Err(SettingsError::EmptyLayup);
        }
        for &angle in &self.layup {
            in_range("layup", angle, -360.0, 360.0)?;
        }
        in_range("t0", self.t0, -360.0, 360.0)?;
        in_range("t1", self.t1, -360.0, 360.0)?;
        if let Some(pairs) = &self.ply_tow {
            if pairs.len() != self.layup.len() {
                return Err(SettingsError::PlyTowCount {
                    plies: self.layup.len(),
                    pairs: pairs.len(),
                });
            }
            for &[a, b] in pairs {
                in_range("ply_tow T0", a, -360.0, 360.0)?;
                in_range("ply_tow T1", b, -360.0, 360.0)?;
            }
        }
        Ok(())
    }

    /// Number of plies of the full symmetric laminate.
    pub fn plies(&self) -> usize {
        2 * self.layup.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(s: Settings) -> String {
        s.validate().unwrap_err().to_string()
    }

    #[test]
    fn every_kind_of_bad_setting_is_named() {
        let d = Settings::default;
        assert_eq!(
            err(Settings { chord: 0.0, ..d() }),
            "chord must be positive, got 0"
        );
        assert_eq!(
            err(Settings {
                ply_thickness: -1e-4,
                ..d()
            }),
            "ply_thickness must be positive, got -0.0001"
        );
        assert_eq!(
            err(Settings {
                e1: f64::NAN,
                ..d()
            }),
            "e1 must be a finite number, got NaN"
        );
        assert_eq!(
            err(Settings {
                g12: f64::INFINITY,
                ..d()
            }),
            "g12 must be a finite number, got inf"
        );
        assert_eq!(
            err(Settings {
                density: 0.0,
                ..d()
            }),
            "density must be positive, got 0"
        );
        assert_eq!(
            err(Settings { terms: 0, ..d() }),
            "terms must lie in [1, 20], got 0"
        );
        assert_eq!(
            err(Settings { terms: 21, ..d() }),
            "terms must lie in [1, 20], got 21"
        );
        assert_eq!(
            err(Settings {
                terms: 20,
                gauss_points: 21,
                ..d()
            }),
            "gauss_points must lie in [22, 1024], got 21"
        );
        assert_eq!(
            err(Settings {
                eccentricity: 2.0,
                ..d()
            }),
            "eccentricity must lie in [-0.5, 0.5], got 2"
        );
        assert_eq!(
            err(Settings {
                pitch_damping: f64::NAN,
                ..d()
            }),
            "pitch_damping must be a finite number, got NaN"
        );
        assert_eq!(
            err(Settings {
                damping_required: -0.1,
                ..d()
            }),
            "damping_required must lie in [0, 0.5], got -0.1"
        );
        assert!(err(Settings { nu12: 4.0, ..d() }).contains("nu12 = 4 is not admissible"));
        // Issue 18: values far outside the model's validity are named with their range.
        assert_eq!(
            err(Settings {
                air_density: 1e-12,
                ..d()
            }),
            "air_density must lie in [0.001, 10], got 1e-12"
        );
        assert_eq!(
            err(Settings { v_max: 1e7, ..d() }),
            "v_max must lie in [0.1, 400], got 1e7"
        );
        // Issue 31: six significant digits at most, whatever the magnitude.
        assert_eq!(
            err(Settings { span: 2e77, ..d() }),
            "span must lie in [0.05, 10], got 2e77"
        );
        assert_eq!(
            err(Settings {
                v_max: 1e300,
                ..d()
            }),
            "v_max must lie in [0.1, 400], got 1e300"
        );
        assert_eq!(
            err(Settings {
                chord: 2.123456789,
                ..d()
            }),
            "chord must lie in [0.005, 2], got 2.12346"
        );
        assert_eq!(
            err(Settings {
                span: 5.0,
                chord: 0.01,
                ..d()
            }),
            "aspect ratio span/chord must lie in [1, 200], got 500"
        );
        assert!(err(Settings {
            pitch_damping: -0.3,
            ..d()
        })
        .starts_with("pitch_damping = -0.3 makes the strip aerodynamic damping"));
        assert!(Settings {
            terms: 1,
            gauss_points: 3,
            ..d()
        }
        .validate()
        .is_ok());
    }

    #[test]
    fn bad_designs_are_named() {
        assert_eq!(
            Design::new(vec![], 0.0, 0.0).validate().unwrap_err(),
            SettingsError::EmptyLayup
        );
        let e = Design::new(vec![0.0, f64::NAN], 0.0, 0.0)
            .validate()
            .unwrap_err();
        assert_eq!(e.to_string(), "layup must be a finite number, got NaN");
        let e = Design::new(vec![0.0], 0.0, 720.0).validate().unwrap_err();
        assert_eq!(e.to_string(), "t1 must lie in [-360, 360], got 720");
    }

    /// The bounds that involve the layup, on either side of their values: the paper's C1 (six
    /// plies) is far inside, a half stack of 29 plies is thicker than a tenth of the chord, and a
    /// two-ply laminate in air twice as dense as at sea level is lighter than five times its
    /// apparent mass.
    #[test]
    fn laminates_outside_the_thin_and_heavy_plate_bounds_are_named() {
        let s = Settings::default();
        assert!(s.check_laminate(6).is_ok());
        assert!(
            (s.mass_ratio(6) - 16.669).abs() < 1e-3,
            "{}",
            s.mass_ratio(6)
        );
        // 56 plies: h / c = 0.0985; 58 plies: 0.102.
        assert!(s.check_laminate(56).is_ok());
        let e = s.check_laminate(58).unwrap_err();
        assert!(
            matches!(e, SettingsError::TooThick { plies: 58, .. }),
            "{e:?}"
        );
        assert!(
            e.to_string()
                .contains("thickness over chord must be at most 0.1"),
            "{e}"
        );
        let heavy_air = Settings {
            air_density: 2.0 * 1.225,
            ..Settings::default()
        };
        assert!(heavy_air.check_laminate(6).is_ok()); // mu = 16.67 / 2
        let e = heavy_air.check_laminate(2).unwrap_err();
        assert!(
            matches!(e, SettingsError::TooLight { plies: 2, .. }),
            "{e:?}"
        );
        assert!(e.to_string().contains("is below 5"), "{e}");
    }

    /// The validity speed is where the aerodynamic stiffness ratio pi rho V^2 / (m omega_1^2)
    /// reaches 1e4: for C1 (six plies, f1 = 9.997 Hz) 236 at the default ceiling, 1e4 at 977 m/s.
    #[test]
    fn the_validity_speed_is_where_the_stiffness_ratio_reaches_its_bound() {
        let s = Settings::default(); // six plies: m = 1.22208 kg/m^2 x 0.0762 m
        let omega_1 = 2.0 * std::f64::consts::PI * 9.997; // C1
        assert!((s.stiffness_ratio(150.0, 6, omega_1) - 235.7).abs() < 0.05);
        let v = s.validity_speed(6, omega_1);
        assert!((s.stiffness_ratio(v, 6, omega_1) - 1e4).abs() < 1e-8, "{v}");
        assert!((v - 977.0).abs() < 0.5, "{v}");
        // Both models share the bound; a plate without stiffness has no validity range.
        let unsteady = Settings {
            aero: Aerodynamics::Unsteady,
            ..Settings::default()
        };
        assert_eq!(unsteady.validity_speed(6, omega_1), v);
        assert_eq!(s.validity_speed(6, 0.0), 0.0);
        assert_eq!(s.validity_speed(6, f64::NAN), 0.0);
    }

    /// The aerodynamics and the design bounds are settings whose defaults leave the serialised
    /// form as it was.
    #[test]
    fn default_aerodynamics_and_design_bounds_are_not_serialised() {
        let plain = serde_json::to_string(&Settings::default()).unwrap();
        assert!(
            !plain.contains("aero") && !plain.contains("design_bounds"),
            "{plain}"
        );
        let s: Settings =
            serde_json::from_str(r#"{"aero": "unsteady", "design_bounds": false}"#).unwrap();
        assert_eq!(s.aero, Aerodynamics::Unsteady);
        assert!(!s.design_bounds);
        assert!(s.check_laminate(200).is_ok());
        let back = serde_json::to_string(&s).unwrap();
        assert!(back.contains(r#""aero":"unsteady""#), "{back}");
        assert!(back.contains(r#""design_bounds":false"#), "{back}");
    }

    #[test]
    fn settings_round_trip_through_json_with_defaults() {
        let s: Settings = serde_json::from_str(r#"{"terms": 8}"#).unwrap();
        assert_eq!(
            s,
            Settings {
                terms: 8,
                ..Settings::default()
            }
        );
        assert!(serde_json::from_str::<Settings>(r#"{"wingspan": 1}"#).is_err());
    }
}
