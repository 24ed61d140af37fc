//! # towsteer-fmi
//!
//! What the FMUs of a towsteer design declare, for FMI 2.0 and 3.0, Co-Simulation and Model
//! Exchange: their resources (`resources/model.json`, with the interfaces they were exported
//! for), one set of variables with their value references, units and ranges ([`variables`]),
//! the GUID (FMI 3.0: the instantiation token), the `modelDescription.xml` of each interface
//! ([`model_description`]), and the names of the functions the binary exports.
//!
//! Both shells of the FMU use this crate: the command `towsteer export-fmu` writes the model
//! description and the resources, and the shared library `libtowsteer.so` (crate
//! `towsteer-capi`, module `fmi`) reads the resources at instantiation and answers for the
//! variables declared here. Neither depends on the other.
//!
//! ```
//! use towsteer_core::{Design, Settings};
//! use towsteer_fmi::{guid, model_description, FmiVersion, FmuResources, Interfaces};
//! let res = FmuResources::new(Design::c1(), Settings::default());
//! let xml = model_description(&res, "2026-01-01T00:00:00Z");
//! assert!(xml.contains(&format!("guid=\"{}\"", guid(&res.to_json()))));
//! let both = res.with_interfaces(Interfaces { fmi_version: FmiVersion::Fmi3, co_simulation: true, model_exchange: true });
//! let xml = model_description(&both, "2026-01-01T00:00:00Z");
//! assert!(xml.contains("fmiVersion=\"3.0\"") && xml.contains("<ModelExchange"));
//! ```
#![warn(missing_docs)]

mod description;
mod variables;

use serde::{Deserialize, Serialize};
use towsteer_core::{Aerodynamics, Design, Settings};

pub use description::{model_description, UNITS};
pub use variables::*;

/// The `modelIdentifier` of every interface: the binary is `binaries/<platform>/towsteer.so`.
pub const MODEL_IDENTIFIER: &str = "towsteer";

/// The resource file, relative to the FMU's `resources/` directory.
pub const RESOURCE_FILE: &str = "model.json";

/// The format tag of [`FmuResources`].
pub const RESOURCE_FORMAT: &str = "towsteer-fmu/1";

/// The FMI version of an FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FmiVersion {
    /// FMI 2.0.
    #[serde(rename = "2.0")]
    Fmi2,
    /// FMI 3.0.
    #[serde(rename = "3.0")]
    Fmi3,
}

/// The FMI version and the interface types (Co-Simulation, Model Exchange or both) an FMU was
/// exported for: what its model description declares and what the binary instantiates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interfaces {
    /// FMI version.
    pub fmi_version: FmiVersion,
    /// Whether the FMU declares Co-Simulation.
    pub co_simulation: bool,
    /// Whether the FMU declares Model Exchange.
    pub model_exchange: bool,
}

impl Default for Interfaces {
    /// FMI 2.0 Co-Simulation, the FMU `towsteer export-fmu` writes by default.
    fn default() -> Self {
        Self {
            fmi_version: FmiVersion::Fmi2,
            co_simulation: true,
            model_exchange: false,
        }
    }
}

impl Interfaces {
    fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// At least one interface type.
    pub fn validate(&self) -> Result<(), String> {
        if self.co_simulation || self.model_exchange {
            Ok(())
        } else {
            Err("interfaces must declare Co-Simulation, Model Exchange or both".to_string())
        }
    }
}

/// The resources an instance reads at instantiation: the design and settings the FMU was
/// exported with (the start values of the parameters) and its interfaces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FmuResources {
    /// [`RESOURCE_FORMAT`].
    pub format: String,
    /// Design: layup and tow angles (the parameters' start values).
    pub design: Design,
    /// Settings (terms, material, geometry; `air_density` is the parameter's start value).
    pub settings: Settings,
    /// Start value of the input `airspeed` (m/s).
    pub airspeed: f64,
    /// Start value of the parameter `initial_tip_deflection` (m).
    pub initial_tip_deflection: f64,
    /// The FMI version and interface types (`towsteer export-fmu --fmi --kind`). Left out of
    /// the JSON for FMI 2.0 Co-Simulation (the default), whose resources and GUID are those of
    /// before the other interfaces.
    #[serde(default, skip_serializing_if = "Interfaces::is_default")]
    pub interfaces: Interfaces,
}

impl FmuResources {
    /// Resources of a design and settings with the default start values: airspeed 25 m/s,
    /// initial tip deflection 1 mm (so that the default experiment shows a decaying response
    /// of C1, whose flutter speed is 31.15 m/s).
    pub fn new(design: Design, settings: Settings) -> Self {
        Self {
            format: RESOURCE_FORMAT.to_string(),
            design,
            settings,
            airspeed: 25.0,
            initial_tip_deflection: 1e-3,
            interfaces: Interfaces::default(),
        }
    }

    /// These resources with the FMI version and interface types `interfaces`.
    pub fn with_interfaces(self, interfaces: Interfaces) -> Self {
        Self { interfaces, ..self }
    }

    /// The aerodynamic model, fixed at export (`towsteer export-fmu --aero`): a setting.
    pub fn aero(&self) -> Aerodynamics {
        self.settings.aero
    }

    /// Checks the format tag, design, settings and start values.
    pub fn validate(&self) -> Result<(), String> {
        if self.format != RESOURCE_FORMAT {
            return Err(format!(
                "format is \"{}\", expected \"{RESOURCE_FORMAT}\"",
                self.format
            ));
        }
        towsteer_core::structure::laminate::check_ply_count(self.design.layup.len())
            .map_err(|e| e.to_string())?;
        self.design.validate().map_err(|e| e.to_string())?;
        self.settings.validate().map_err(|e| e.to_string())?;
        if !(self.airspeed.is_finite() && self.airspeed >= 0.0) {
            return Err(format!(
                "airspeed must be finite and >= 0, got {}",
                self.airspeed
            ));
        }
        self.interfaces.validate()?;
        if self.aero() == Aerodynamics::Unsteady && self.interfaces.model_exchange {
            return Err(
                "Model Exchange is not provided for the unsteady model (its state holds the \
                 aerodynamic lag states in modal coordinates, not the generalised coordinates \
                 and velocities): export the unsteady model for Co-Simulation"
                    .to_string(),
            );
        }
        if !self.initial_tip_deflection.is_finite() {
            return Err(format!(
                "initial_tip_deflection must be finite, got {}",
                self.initial_tip_deflection
            ));
        }
        Ok(())
    }

    /// The JSON text of `resources/model.json` (the GUID is a hash of exactly these bytes).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }
}

/// The Ritz discretisation of `settings` in words: "M = 12", with chordwise bending
/// "M = 12, N = 8".
pub fn discretisation(settings: &Settings) -> String {
    if settings.chord_terms == 2 {
        format!("M = {}", settings.terms)
    } else {
        format!("M = {}, N = {}", settings.terms, settings.chord_terms)
    }
}

/// A 128-bit FNV-1a hash of `bytes`, as a GUID "{8-4-4-4-12}".
fn fnv_guid(bytes: &[u8]) -> String {
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for &b in bytes {
        h ^= b as u128;
        h = h.wrapping_mul(PRIME);
    }
    let x = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &x[0..8],
        &x[8..12],
        &x[12..16],
        &x[16..20],
        &x[20..32]
    )
}

/// The GUID of an FMU whose `resources/model.json` holds `resource_json`: a hash of it and of
/// the library version.
pub fn guid(resource_json: &str) -> String {
    let mut bytes = format!("towsteer {}\n", env!("CARGO_PKG_VERSION")).into_bytes();
    bytes.extend_from_slice(resource_json.as_bytes());
    fnv_guid(&bytes)
}

/// The log categories (name, description) of the model description.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logStatusError",
        "Calls that return fmi2Error or fmi3Error (always logged)",
    ),
    (
        "logStatusWarning",
        "Results that come with a warning: a first instability in a mode not converged in M",
    ),
    (
        "logEvents",
        "Initialisation, re-discretisation, termination and reset",
    ),
];

/// The names of the 44 FMI 2.0 functions (common, Co-Simulation and Model Exchange) that the
/// FMU binary exports, unprefixed.
pub const FMI2_EXPORTS: [&str; 44] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// The names of the 75 functions of FMI 3.0's `fmi3Functions.h`, every one of which the FMU
/// binary exports (FMI 3.0 section 2.5: an FMU implements them all, those of interface types
/// and capabilities it does not declare returning fmi3Error).
pub const FMI3_EXPORTS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];
