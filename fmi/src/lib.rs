//! # towsteer-fmi
//!
//! What the FMI 2.0 co-simulation FMU of a towsteer design declares: its resources
//! (`resources/model.json`), its variables with their value references, units and ranges, the
//! GUID, the `modelDescription.xml`, and the names of the functions its binary exports.
//!
//! Both shells of the FMU use this crate: the command `towsteer export-fmu` writes the model
//! description and the resources, and the shared library `libtowsteer.so` (crate
//! `towsteer-capi`, module `fmi`) reads the resources at `fmi2Instantiate` and answers for the
//! variables declared here. Neither depends on the other.
//!
//! ```
//! use towsteer_core::{Design, Settings};
//! use towsteer_fmi::{guid, model_description, FmuResources};
//! let res = FmuResources::new(Design::c1(), Settings::default());
//! let xml = model_description(&res, "2026-01-01T00:00:00Z");
//! assert!(xml.contains(&format!("guid=\"{}\"", guid(&res.to_json()))));
//! ```
#![warn(missing_docs)]

use serde::{Deserialize, Serialize};
use towsteer_core::{Aerodynamics, Design, Settings};

/// fmi2ValueReference (`unsigned int`).
pub type ValueReference = u32;

/// CoSimulation element's `modelIdentifier`.
pub const MODEL_IDENTIFIER: &str = "towsteer";

/// The resource file, relative to the FMU's `resources/` directory.
pub const RESOURCE_FILE: &str = "model.json";

/// The format tag of [`FmuResources`].
pub const RESOURCE_FORMAT: &str = "towsteer-fmu/1";

/// Causality of a variable (FMI 2.0 section 2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// A fixed parameter, set before the end of initialisation.
    Parameter,
    /// A fixed quantity computed from the parameters alone (FMI 2.0 `calculatedParameter`).
    CalculatedParameter,
    /// An input held over each communication step.
    Input,
    /// An output.
    Output,
}

/// One scalar variable of the FMU: all of them are Reals.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Value reference.
    pub vr: ValueReference,
    /// Name.
    pub name: String,
    /// Causality.
    pub causality: Causality,
    /// Variability: "fixed" (parameters), "continuous" or "discrete".
    pub variability: &'static str,
    /// Unit (one of [`UNITS`]), "" for none.
    pub unit: &'static str,
    /// Description.
    pub description: String,
    /// Start value (parameters and inputs).
    pub start: Option<f64>,
    /// Smallest value the FMU accepts (declared as `min`), if bounded below.
    pub min: Option<f64>,
    /// Largest value the FMU accepts (declared as `max`), if bounded above.
    pub max: Option<f64>,
}

/// The resources an instance reads at fmi2Instantiate: the design and settings the FMU was
/// exported with (the start values of the parameters).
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
        }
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

// Value references; the plies follow from `VR_PLY0`.
/// Value reference of `T0_deg`.
pub const VR_T0: u32 = 0;
/// Value reference of `T1_deg`.
pub const VR_T1: u32 = 1;
/// Value reference of `air_density`.
pub const VR_AIR_DENSITY: u32 = 2;
/// Value reference of `initial_tip_deflection`.
pub const VR_W0: u32 = 3;
/// Value reference of `airspeed`.
pub const VR_AIRSPEED: u32 = 4;
/// Value reference of `gust_velocity`.
pub const VR_GUST: u32 = 5;
/// Value reference of `tip_deflection`.
pub const VR_TIP_DEFLECTION: u32 = 6;
/// Value reference of `tip_twist`.
pub const VR_TIP_TWIST: u32 = 7;
/// Value reference of `flutter_speed`.
pub const VR_FLUTTER: u32 = 8;
/// Value reference of `divergence_speed`.
pub const VR_DIVERGENCE: u32 = 9;
/// Value reference of `min_damping_ratio`.
pub const VR_MIN_DAMPING: u32 = 10;
/// Value reference of `max_growth_rate`.
pub const VR_MAX_GROWTH: u32 = 11;
/// Value reference of `min_steering_radius`.
pub const VR_MIN_RADIUS: u32 = 12;
/// Value reference of `unconverged_modes_unstable_below`.
pub const VR_UNCONVERGED: u32 = 13;
/// Value reference of `all_roots_min_damping_ratio`.
pub const VR_ALL_MIN_DAMPING: u32 = 14;
/// Value reference of `all_roots_max_growth_rate`.
pub const VR_ALL_MAX_GROWTH: u32 = 15;
/// Value reference of `hump_margin`.
pub const VR_HUMP_MARGIN: u32 = 16;
/// Value reference of `hump_speed`.
pub const VR_HUMP_SPEED: u32 = 17;
/// Value references of `instability_speed_at_damping_0_005`, `_0_01` and `_0_03`, in the
/// order of `towsteer_core::stability::MARGIN_DAMPING_RATIOS`.
pub const VR_SPEEDS_AT_DAMPING: [u32; 3] = [18, 19, 20];
/// Value reference of `aero_model`, declared only by an FMU exported with the unsteady model
/// (a calculated parameter: 1).
pub const VR_AERO_MODEL: u32 = 21;
/// The largest value reference below the plies of an FMU of the quasi-steady model (one of the
/// unsteady model adds [`VR_AERO_MODEL`]).
pub const VR_LAST: u32 = 20;
/// Value reference of `ply1_deg`; ply k (1-based) has VR_PLY0 + k - 1.
pub const VR_PLY0: u32 = 100;

/// Units of the variables: (name, SI base-unit exponents kg, m, s, rad, factor).
pub const UNITS: &[(&str, [i32; 4], f64)] = &[
    ("m", [0, 1, 0, 0], 1.0),
    ("rad", [0, 0, 0, 1], 1.0),
    ("deg", [0, 0, 0, 1], std::f64::consts::PI / 180.0),
    ("m/s", [0, 1, -1, 0], 1.0),
    ("kg/m3", [1, -3, 0, 0], 1.0),
    ("1/s", [0, 0, -1, 0], 1.0),
];

/// Smallest and largest tow and ply angle (deg) the FMU accepts.
pub const ANGLE_RANGE: (f64, f64) = (-360.0, 360.0);

/// Smallest air density (kg/m^3) the FMU accepts: the smallest positive normal double (the
/// density must be positive).
pub const MIN_AIR_DENSITY: f64 = f64::MIN_POSITIVE;

/// The value references an FMU exported with the unsteady model does not declare: the gust
/// input (a gust input for the unsteady model is not provided yet). Its flutter margins are the
/// finite-state model's (docs/model.md section 12).
pub const VR_NOT_UNSTEADY: [u32; 1] = [VR_GUST];

/// The variables of an FMU exported with `res`, in the order of the model description. With the
/// unsteady model: without [`VR_NOT_UNSTEADY`], with the calculated parameter `aero_model` (1)
/// last, and the margins at the current airspeed over the roots of the finite-state matrix.
pub fn variables(res: &FmuResources) -> Vec<Variable> {
    let mut out = quasi_steady_variables(res);
    if res.aero() == Aerodynamics::Unsteady {
        out.retain(|v| !VR_NOT_UNSTEADY.contains(&v.vr));
        for v in &mut out {
            if matches!(
                v.vr,
                VR_MIN_DAMPING | VR_MAX_GROWTH | VR_ALL_MIN_DAMPING | VR_ALL_MAX_GROWTH
            ) {
                v.description = v.description.replace(
                    "roots of S(V)",
                    "roots of the unsteady finite-state matrix (8M roots, the lag roots real)",
                );
            }
            if matches!(v.vr, VR_FLUTTER | VR_DIVERGENCE) {
                v.description += " (unsteady strip theory, finite-state)";
            }
        }
        out.push(Variable {
            vr: VR_AERO_MODEL,
            name: "aero_model".to_string(),
            causality: Causality::CalculatedParameter,
            variability: "fixed",
            unit: "",
            description: "Aerodynamic model fixed at export: 1 = unsteady (Theodorsen strip theory \
                          with R. T. Jones' two lag states per generalised coordinate, docs/model.md \
                          section 12; the state has 8M entries); an FMU of the quasi-steady model \
                          does not declare it"
                .to_string(),
            start: None,
            min: None,
            max: None,
        });
    }
    out
}

fn quasi_steady_variables(res: &FmuResources) -> Vec<Variable> {
    use Causality::*;
    let v = |vr, name: &str, causality, variability, unit, description: &str, start| {
        let (min, max) = match vr {
            VR_T0 | VR_T1 => (Some(ANGLE_RANGE.0), Some(ANGLE_RANGE.1)),
            VR_AIR_DENSITY => (Some(MIN_AIR_DENSITY), None),
            VR_W0 => (Some(-res.settings.span), Some(res.settings.span)),
            VR_AIRSPEED => (Some(0.0), None),
            vr if vr >= VR_PLY0 => (Some(ANGLE_RANGE.0), Some(ANGLE_RANGE.1)),
            _ => (None, None),
        };
        Variable {
            vr,
            name: name.to_string(),
            causality,
            variability,
            unit,
            description: description.to_string(),
            start,
            min,
            max,
        }
    };
    let d = &res.design;
    let mut out = vec![
        v(
            VR_T0,
            "T0_deg",
            Parameter,
            "fixed",
            "deg",
            "Tow angle at the root T0 (added to every ply angle)",
            Some(d.t0),
        ),
        v(
            VR_T1,
            "T1_deg",
            Parameter,
            "fixed",
            "deg",
            "Tow angle at the tip T1 (added to every ply angle)",
            Some(d.t1),
        ),
    ];
    for (k, &angle) in d.layup.iter().enumerate() {
        out.push(v(
            VR_PLY0 + k as u32,
            &format!("ply{}_deg", k + 1),
            Parameter,
            "fixed",
            "deg",
            &format!(
                "Angle of ply {} of the half stack, counted from the outer ply",
                k + 1
            ),
            Some(angle),
        ));
    }
    out.extend([
        v(
            VR_AIR_DENSITY,
            "air_density",
            Parameter,
            "fixed",
            "kg/m3",
            "Air density rho",
            Some(res.settings.air_density),
        ),
        v(
            VR_W0,
            "initial_tip_deflection",
            Parameter,
            "fixed",
            "m",
            "Tip deflection (positive down) of the static tip-load shape the plate starts from, at rest; at most the span in magnitude",
            Some(res.initial_tip_deflection),
        ),
        v(
            VR_AIRSPEED,
            "airspeed",
            Input,
            "continuous",
            "m/s",
            "Airspeed V, held over each communication step",
            Some(res.airspeed),
        ),
        v(
            VR_GUST,
            "gust_velocity",
            Input,
            "continuous",
            "m/s",
            "Upward vertical gust velocity at the plate, held over each communication step",
            Some(0.0),
        ),
        v(
            VR_TIP_DEFLECTION,
            "tip_deflection",
            Output,
            "continuous",
            "m",
            "Tip deflection at the reference axis (mid-chord), positive down",
            None,
        ),
        v(
            VR_TIP_TWIST,
            "tip_twist",
            Output,
            "continuous",
            "rad",
            "Tip twist, nose up",
            None,
        ),
        v(
            VR_FLUTTER,
            "flutter_speed",
            CalculatedParameter,
            "fixed",
            "m/s",
            "Flutter speed of the design, from the parameters alone (+inf when none below v_max)",
            None,
        ),
        v(
            VR_DIVERGENCE,
            "divergence_speed",
            CalculatedParameter,
            "fixed",
            "m/s",
            "Divergence speed of the design, from the parameters alone (+inf when none below v_max)",
            None,
        ),
        v(
            VR_MIN_DAMPING,
            "min_damping_ratio",
            Output,
            "continuous",
            "",
            "Smallest damping ratio of the converged oscillatory roots of S(V) at the current airspeed (negative: unstable); converged: frequency at most the in-vacuo natural frequency f_{n/2} of the n = 2M modes, the lower half of the Ritz spectrum",
            None,
        ),
        v(
            VR_MAX_GROWTH,
            "max_growth_rate",
            Output,
            "continuous",
            "1/s",
            "Largest real part of the converged roots of S(V) at the current airspeed (positive: unstable; converged as for min_damping_ratio)",
            None,
        ),
        v(
            VR_ALL_MIN_DAMPING,
            "all_roots_min_damping_ratio",
            Output,
            "continuous",
            "",
            "Smallest damping ratio of every oscillatory root of S(V) at the current airspeed, converged or not (the top of the Ritz spectrum is a property of the discretisation)",
            None,
        ),
        v(
            VR_ALL_MAX_GROWTH,
            "all_roots_max_growth_rate",
            Output,
            "continuous",
            "1/s",
            "Largest real part of every root of S(V) at the current airspeed, converged or not: the rate a long simulated free response follows",
            None,
        ),
        v(
            VR_MIN_RADIUS,
            "min_steering_radius",
            CalculatedParameter,
            "fixed",
            "m",
            "Smallest radius of curvature of any fibre of the tow paths (+inf for straight fibres)",
            None,
        ),
        v(
            VR_UNCONVERGED,
            "unconverged_modes_unstable_below",
            CalculatedParameter,
            "fixed",
            "m/s",
            "When the first instability is in a mode not converged in M (its speed moves by more than 1 % or its frequency by more than 5 %, or it vanishes, with M + 4 terms): that speed, which flutter_speed still reports, and a warning is logged (logStatusWarning); 0 when the instability is converged or there is none",
            None,
        ),
        v(
            VR_HUMP_MARGIN,
            "hump_margin",
            CalculatedParameter,
            "fixed",
            "",
            "Hump margin: the least damping ratio to which an oscillatory branch falls back after having risen, below the instability speed (docs/model.md section 6, Flutter margins); below 0.015 (MIL-A-8870C, g = 0.03) a warning is logged (logStatusWarning); 1 when no branch has such a dip",
            None,
        ),
        v(
            VR_HUMP_SPEED,
            "hump_speed",
            CalculatedParameter,
            "fixed",
            "m/s",
            "Airspeed of the hump margin; 0 when no branch has such a dip",
            None,
        ),
        v(
            VR_SPEEDS_AT_DAMPING[0],
            "instability_speed_at_damping_0_005",
            CalculatedParameter,
            "fixed",
            "m/s",
            "Instability speed with a required damping ratio of 0.005 (+inf when none below v_max, as flutter_speed)",
            None,
        ),
        v(
            VR_SPEEDS_AT_DAMPING[1],
            "instability_speed_at_damping_0_01",
            CalculatedParameter,
            "fixed",
            "m/s",
            "Instability speed with a required damping ratio of 0.01 (+inf when none below v_max, as flutter_speed)",
            None,
        ),
        v(
            VR_SPEEDS_AT_DAMPING[2],
            "instability_speed_at_damping_0_03",
            CalculatedParameter,
            "fixed",
            "m/s",
            "Instability speed with a required damping ratio of 0.03 (+inf when none below v_max, as flutter_speed)",
            None,
        ),
    ]);
    out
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

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The `modelDescription.xml` of an FMU exported with `res` and the GUID
/// `guid(&res.to_json())`.
pub fn model_description(res: &FmuResources, generation_date: &str) -> String {
    let guid = guid(&res.to_json());
    let d = &res.design;
    let layup: Vec<String> = d.layup.iter().map(|a| format!("{a}")).collect();
    let aero = match res.aero() {
        Aerodynamics::QuasiSteady => "strip aerodynamics".to_string(),
        Aerodynamics::Unsteady => format!(
            "unsteady strip aerodynamics (aero_model = 1: Theodorsen, finite-state with \
             R. T. Jones' two lag states per coordinate, {} states)",
            Aerodynamics::Unsteady.state_dim(2 * res.settings.terms)
        ),
    };
    let mut x = String::new();
    x += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    x += &format!(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"towsteer\" guid=\"{guid}\"\n  \
         description=\"Cantilevered tow-steered composite plate [{}]s, T0 = {} deg, T1 = {} deg \
         (M = {}): Rayleigh-Ritz structure, {aero}, exact zero-order-hold time response\"\n  \
         generationTool=\"towsteer {}\" generationDateAndTime=\"{}\"\n  \
         variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">\n",
        layup.join("/"),
        d.t0,
        d.t1,
        res.settings.terms,
        env!("CARGO_PKG_VERSION"),
        xml_escape(generation_date),
    );
    x += &format!(
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" \
         canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
         maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
         canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
         providesDirectionalDerivative=\"false\"/>\n"
    );
    x += "  <UnitDefinitions>\n";
    for (name, [kg, m, s, rad], factor) in UNITS {
        let mut base = String::new();
        for (sym, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
            if *e != 0 {
                base += &format!(" {sym}=\"{e}\"");
            }
        }
        if *factor != 1.0 {
            base += &format!(" factor=\"{factor:e}\"");
        }
        x += &format!("    <Unit name=\"{name}\"><BaseUnit{base}/></Unit>\n");
    }
    x += "  </UnitDefinitions>\n";
    x += "  <LogCategories>\n";
    for (name, what) in LOG_CATEGORIES {
        x += &format!("    <Category name=\"{name}\" description=\"{what}\"/>\n");
    }
    x += "  </LogCategories>\n";
    x += "  <DefaultExperiment startTime=\"0\" stopTime=\"2\" stepSize=\"0.001\"/>\n";
    x += "  <ModelVariables>\n";
    let vars = variables(res);
    for (i, v) in vars.iter().enumerate() {
        let (causality, initial) = match v.causality {
            Causality::Parameter => ("parameter", " initial=\"exact\""),
            Causality::CalculatedParameter => ("calculatedParameter", " initial=\"calculated\""),
            Causality::Input => ("input", ""),
            Causality::Output => ("output", " initial=\"calculated\""),
        };
        x += &format!(
            "    <!-- {} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{}\" \
             description=\"{}\" causality=\"{causality}\" variability=\"{}\"{initial}>\n      <Real",
            i + 1,
            v.name,
            v.vr,
            xml_escape(&v.description),
            v.variability,
        );
        if !v.unit.is_empty() {
            x += &format!(" unit=\"{}\"", v.unit);
        }
        if let Some(m) = v.min {
            x += &format!(" min=\"{m:e}\"");
        }
        if let Some(m) = v.max {
            x += &format!(" max=\"{m:e}\"");
        }
        if let Some(s) = v.start {
            x += &format!(" start=\"{s}\"");
        }
        x += "/>\n    </ScalarVariable>\n";
    }
    x += "  </ModelVariables>\n";
    // Indices are 1-based positions in ModelVariables. Outputs do not depend on the inputs at
    // the same communication point (the state carries them), except the margin at the
    // current airspeed.
    let index = |vr: u32| vars.iter().position(|v| v.vr == vr).map_or(0, |i| i + 1);
    let airspeed = index(VR_AIRSPEED);
    let deps = |v: &Variable| match v.vr {
        VR_MIN_DAMPING | VR_MAX_GROWTH | VR_ALL_MIN_DAMPING | VR_ALL_MAX_GROWTH => {
            format!(" dependencies=\"{airspeed}\" dependenciesKind=\"dependent\"")
        }
        _ => " dependencies=\"\"".to_string(),
    };
    let outputs: Vec<(usize, &Variable)> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| (i + 1, v))
        .collect();
    x += "  <ModelStructure>\n    <Outputs>\n";
    for (i, v) in &outputs {
        x += &format!("      <Unknown index=\"{i}\"{}/>\n", deps(v));
    }
    // FMI 2.0 section 3.3.1: the initial unknowns of a co-simulation FMU are its outputs and
    // calculated parameters, in the order of ModelVariables.
    x += "    </Outputs>\n    <InitialUnknowns>\n";
    for (i, v) in vars.iter().enumerate() {
        if matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter
        ) {
            x += &format!("      <Unknown index=\"{}\"/>\n", i + 1);
        }
    }
    x += "    </InitialUnknowns>\n  </ModelStructure>\n";
    x += "</fmiModelDescription>\n";
    x
}

/// The log categories (name, description) of the model description.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logStatusError",
        "Calls that return fmi2Error (always logged)",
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

/// The names of the 34 FMI 2.0 functions (common and co-simulation) that the FMU binary
/// exports, unprefixed.
pub const EXPORTS: [&str; 34] = [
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
];
