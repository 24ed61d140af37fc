//! Which aerodynamic model an analysis uses ([`Aerodynamics`], a setting), and where each
//! model's answer stops being trustworthy (its validity limits, docs/model.md section 11).

use serde::{Deserialize, Serialize};

/// The aerodynamic model of an analysis: a setting (`Settings::aero`, JSON key `aero`).
///
/// Each model brings its own matrices, its own state dimension and its own validity limits:
///
/// - [`Aerodynamics::QuasiSteady`], the paper's quasi-steady strip theory (docs/model.md
///   section 5, [`crate::aero::strip`]): B and C of A q'' + rho V B q' + (rho V^2 C + E) q = 0,
///   state [q; q'] of dimension 2n;
/// - [`Aerodynamics::Unsteady`], Theodorsen's unsteady strip theory in R. T. Jones' finite-state
///   form (docs/model.md section 12, [`crate::aero::unsteady`]): apparent mass, the circulatory
///   lift weighted by C(k), two lag states per coordinate, state dimension 4n. The p-k method with
///   Theodorsen's exact C(k) checks it ([`crate::aero::theodorsen`]).
///
/// ```
/// use towsteer_core::aero::Aerodynamics;
/// assert_eq!("unsteady".parse::<Aerodynamics>(), Ok(Aerodynamics::Unsteady));
/// assert_eq!(Aerodynamics::Unsteady.state_dim(24), 96);
/// assert_eq!(Aerodynamics::default(), Aerodynamics::QuasiSteady);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Aerodynamics {
    /// The paper's quasi-steady strip theory (docs/model.md section 5): the default.
    #[default]
    QuasiSteady,
    /// Theodorsen's unsteady strip theory in finite-state form (Jones' two lags per
    /// generalised coordinate): state dimension 4n instead of 2n.
    Unsteady,
}

impl std::str::FromStr for Aerodynamics {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "quasi-steady" => Ok(Self::QuasiSteady),
            "unsteady" => Ok(Self::Unsteady),
            _ => Err(format!(
                "aerodynamic model must be quasi-steady or unsteady, got {s:?}"
            )),
        }
    }
}

impl std::fmt::Display for Aerodynamics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::QuasiSteady => "quasi-steady",
            Self::Unsteady => "unsteady",
        })
    }
}

/// Largest aerodynamic stiffness ratio Lambda = pi rho V^2 / (m omega_1^2) at which either model
/// is trusted (m the mass per unit span, omega_1 the first natural frequency in rad/s): the lift
/// per unit span of a strip pitched by an angle alpha over the fundamental mode's restoring force
/// at a deflection alpha c, the reduced velocity squared over the mass ratio. The paper's C1
/// reaches 10 at its flutter speed, 60 at its divergence speed and 236 at 150 m/s; beyond 1e4 a
/// scan runs through dynamic pressures far past any divergence of the plate (docs/model.md
/// section 11).
pub const STIFFNESS_RATIO_MAX: f64 = 1e4;

/// Smallest mass ratio mu = 4 rho_m h / (pi rho c) (the plate's mass per unit span over the air's
/// apparent mass rho pi b^2): quasi-steady strip theory neglects that apparent mass, 1/mu of the
/// plate's (20 % at the bound). The unsteady model keeps the same bound, so that the two models
/// are compared on the same designs.
pub const MASS_RATIO_MIN: f64 = 5.0;

impl Aerodynamics {
    /// Whether this is the default, quasi-steady model (which the serialised settings leave out).
    pub fn is_default(&self) -> bool {
        *self == Self::QuasiSteady
    }

    /// The dimension of the state of a model with `dofs` generalised coordinates: 2n
    /// quasi-steady, 4n unsteady ([q; q'] and the two Jones lag states of each coordinate).
    pub fn state_dim(self, dofs: usize) -> usize {
        match self {
            Self::QuasiSteady => 2 * dofs,
            Self::Unsteady => 4 * dofs,
        }
    }

    /// How the model is named to users, with its method.
    pub fn description(self) -> &'static str {
        match self {
            Self::QuasiSteady => "quasi-steady strip theory",
            Self::Unsteady => "unsteady strip theory (Theodorsen, finite state)",
        }
    }

    /// The highest airspeed (m/s) at which this model is trusted for a plate of mass per unit
    /// span `mass_per_span` (kg/m) and first natural frequency `omega_1` (rad/s) in air of
    /// density `rho`: where the aerodynamic stiffness ratio reaches [`STIFFNESS_RATIO_MAX`]
    /// (the same bound for both models). `+inf` for a plate with no stiffness to compare with
    /// is never returned: a zero or NaN frequency gives 0.
    ///
    /// ```
    /// use towsteer_core::aero::Aerodynamics;
    /// // C1: m = 1.22208 kg/m^2 x 0.0762 m, f1 = 9.997 Hz: 1e4 at 977 m/s.
    /// let w1 = 2.0 * std::f64::consts::PI * 9.997;
    /// let v = Aerodynamics::QuasiSteady.validity_speed(1.225, 1.22208 * 0.0762, w1);
    /// assert!((v - 977.0).abs() < 1.0, "{v}");
    /// ```
    pub fn validity_speed(self, rho: f64, mass_per_span: f64, omega_1: f64) -> f64 {
        let v = (STIFFNESS_RATIO_MAX * mass_per_span * omega_1 * omega_1
            / (std::f64::consts::PI * rho))
            .sqrt();
        if v.is_nan() {
            0.0
        } else {
            v
        }
    }

    /// Why the answer stops at [`Aerodynamics::validity_speed`], for a report.
    pub fn validity_reason(self) -> String {
        format!(
            "the aerodynamic stiffness ratio pi rho V^2 / (m omega_1^2) reaches {STIFFNESS_RATIO_MAX:.0e} \
             there, beyond which the {} is not trusted (docs/model.md section 11)",
            self.description()
        )
    }
}
