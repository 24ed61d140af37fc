//! The named parameters of `ts_model_set_parameter` and `ts_model_get_parameter`: one table,
//! [`PARAMETERS`], from which the lookup by name, the reading, the setting with its check and
//! the list of known names in the error message all derive. The header's documentation of
//! `ts_model_set_parameter` is checked against it (`tests.rs`).

use towsteer_core::{Aerodynamics, Settings};

use crate::boundary::{count, finite, non_negative, Failure};
use crate::model::TsModel;
use crate::TsStatus;

/// Where a parameter's value lives, and so how it is checked.
#[derive(Clone, Copy)]
enum Slot {
    /// The current airspeed: finite and >= 0; no rebuild.
    Airspeed,
    /// The gust velocity: finite; no rebuild.
    GustVelocity,
    /// The aerodynamic model: 0 (quasi-steady) or 1 (unsteady); a rebuild.
    Aero,
    /// The tow angle at the root: finite (the design checks its range).
    T0,
    /// The tow angle at the tip.
    T1,
    /// A real setting: finite (the settings check its range).
    Real(fn(&Settings) -> f64, fn(&mut Settings, f64)),
    /// A whole-number setting: a whole number in [0, 1e6] (the settings check its range).
    Count(fn(&Settings) -> usize, fn(&mut Settings, usize)),
}

/// One named parameter.
pub(crate) struct Parameter {
    /// The name callers pass.
    pub(crate) name: &'static str,
    slot: Slot,
}

macro_rules! real {
    ($field:ident) => {
        Slot::Real(|s| s.$field, |s, v| s.$field = v)
    };
}

macro_rules! count {
    ($field:ident) => {
        Slot::Count(|s| s.$field, |s, v| s.$field = v)
    };
}

const fn p(name: &'static str, slot: Slot) -> Parameter {
    Parameter { name, slot }
}

/// Every parameter, in the order of the error message's list of known names.
pub(crate) const PARAMETERS: &[Parameter] = &[
    p("T0_deg", Slot::T0),
    p("T1_deg", Slot::T1),
    p("airspeed", Slot::Airspeed),
    p("air_density", real!(air_density)),
    p("terms", count!(terms)),
    p("gauss_points", count!(gauss_points)),
    p("chord_terms", count!(chord_terms)),
    p("v_max", real!(v_max)),
    p("span", real!(span)),
    p("chord", real!(chord)),
    p("ply_thickness", real!(ply_thickness)),
    p("E1", real!(e1)),
    p("E2", real!(e2)),
    p("G12", real!(g12)),
    p("nu12", real!(nu12)),
    p("density", real!(density)),
    p("damping_required", real!(damping_required)),
    p("gust_velocity", Slot::GustVelocity),
    p("lift_slope", real!(lift_slope)),
    p("tip_loss_exponent", real!(tip_loss_exponent)),
    p("eccentricity", real!(eccentricity)),
    p("pitch_damping", real!(pitch_damping)),
    p("aero_model", Slot::Aero),
];

/// The aerodynamic model of the value of `aero_model`: 0 quasi-steady, 1 unsteady; any other
/// value is TS_ERR_INVALID_VALUE naming it and the accepted set.
fn aero_model(value: f64) -> Result<Aerodynamics, Failure> {
    if value == 0.0 {
        Ok(Aerodynamics::QuasiSteady)
    } else if value == 1.0 {
        Ok(Aerodynamics::Unsteady)
    } else {
        Err(Failure::invalid(format!(
            "aero_model must be 0 (quasi-steady) or 1 (unsteady), got {value}"
        )))
    }
}

/// The value of `aero_model` for an aerodynamic model.
pub(crate) fn aero_model_value(aero: Aerodynamics) -> f64 {
    match aero {
        Aerodynamics::QuasiSteady => 0.0,
        Aerodynamics::Unsteady => 1.0,
    }
}

/// The parameter called `name`, or TS_ERR_UNKNOWN_NAME listing the known names.
fn find(name: &str) -> Result<&'static Parameter, Failure> {
    PARAMETERS.iter().find(|p| p.name == name).ok_or_else(|| {
        let known: Vec<&str> = PARAMETERS.iter().map(|p| p.name).collect();
        Failure::new(
            TsStatus::TS_ERR_UNKNOWN_NAME,
            format!("unknown parameter \"{name}\" (known: {})", known.join(", ")),
        )
    })
}

impl TsModel {
    /// Checks `value` and stages it; settings and design are validated as a whole, and on
    /// error nothing changes.
    pub(crate) fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), Failure> {
        let p = find(name)?;
        let mut s = self.settings.clone();
        let mut d = self.design.clone();
        match p.slot {
            Slot::Airspeed => {
                self.airspeed = non_negative(name, value)?;
                return Ok(());
            }
            Slot::GustVelocity => {
                self.gust_velocity = finite(name, value)?;
                return Ok(());
            }
            Slot::Aero => {
                let aero = aero_model(value)?;
                self.stage_aero(aero);
                return Ok(());
            }
            Slot::T0 => d.t0 = finite(name, value)?,
            Slot::T1 => d.t1 = finite(name, value)?,
            Slot::Real(_, set) => set(&mut s, finite(name, value)?),
            Slot::Count(_, set) => set(&mut s, count(name, value)?),
        }
        s.validate().map_err(|e| Failure::invalid(e.to_string()))?;
        d.validate().map_err(|e| Failure::invalid(e.to_string()))?;
        self.stage(s, d);
        Ok(())
    }

    /// The value of the parameter called `name`.
    pub(crate) fn get_parameter(&self, name: &str) -> Result<f64, Failure> {
        Ok(match find(name)?.slot {
            Slot::Airspeed => self.airspeed,
            Slot::GustVelocity => self.gust_velocity,
            Slot::Aero => aero_model_value(self.settings.aero),
            Slot::T0 => self.design.t0,
            Slot::T1 => self.design.t1,
            Slot::Real(get, _) => get(&self.settings),
            Slot::Count(get, _) => get(&self.settings) as f64,
        })
    }
}
