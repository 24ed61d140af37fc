//! The FMI 2.0 co-simulation interface of the plate: the 34 common and co-simulation functions
//! (`fmi2GetTypesPlatform` .. `fmi2GetStringStatus`, unprefixed, as a shared-library FMU exports
//! them), and the model description and resources that `towsteer export-fmu` packs next to this
//! library in the `.fmu` archive.
//!
//! An instance wraps one [`TsModel`] (the same model, exact zero-order-hold time response and
//! stability analysis as the `ts_*` API). It follows the FMI 2.0 co-simulation state machine:
//!
//! ```text
//! fmi2Instantiate -> instantiated --fmi2EnterInitializationMode--> initialisation mode
//!   --fmi2ExitInitializationMode--> step mode (fmi2DoStep) --fmi2Terminate--> terminated
//! any fmi2Error -> error;  fmi2Reset -> instantiated;  fmi2SetFMUstate -> the saved state
//! ```
//!
//! The parameters (design, air density, initial tip deflection) are `fixed`: they are set
//! before fmi2ExitInitializationMode, which builds the model and puts the plate at rest in the
//! static shape of a tip point load with the given tip deflection. The inputs (airspeed, gust
//! velocity) are held over each communication step, and the step is the exact discretisation
//! of the linear system over that step; a new airspeed or step size is discretised anew.
//!
//! Every export runs inside a panic boundary. A failure returns fmi2Error, logs its reason
//! through the host's `fmi2CallbackFunctions.logger` (category `logStatusError`, always, as
//! the "%s" format with the message as its one argument) and puts the instance in the error
//! state, from which fmi2Reset or fmi2SetFMUstate recover. The functions this FMU does not
//! provide (directional and input/output derivatives, asynchronous steps) return fmi2Error and
//! log why, without changing the state.
//!
//! The GUID of an FMU is a hash of its `resources/model.json` (the design and settings) and
//! of this library's version, so fmi2Instantiate rejects a model description, resources or
//! binary that do not belong together.

// The FMI standard names its functions in camel case (fmi2GetReal, ...).
#![allow(non_snake_case)]

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use towsteer_core::laminate::min_steering_radius_of;
use towsteer_core::stability::{self, Margin};
use towsteer_core::{Design, Settings};

use crate::{panic_message, TsModel};

/// The model identifier: the name of the binary in `binaries/<platform>/` and of the
/// CoSimulation element's `modelIdentifier`.
pub const MODEL_IDENTIFIER: &str = "towsteer";

/// The resource file, relative to the FMU's `resources/` directory.
pub const RESOURCE_FILE: &str = "model.json";

/// The format tag of [`FmuResources`].
pub const RESOURCE_FORMAT: &str = "towsteer-fmu/1";

// ---------------------------------------------------------------------------------------------
// FMI 2.0 types (fmi2TypesPlatform.h, fmi2FunctionTypes.h).

/// fmi2Status.
pub type Fmi2Status = c_int;
/// fmi2OK.
pub const FMI2_OK: Fmi2Status = 0;
/// fmi2Warning.
pub const FMI2_WARNING: Fmi2Status = 1;
/// fmi2Discard.
pub const FMI2_DISCARD: Fmi2Status = 2;
/// fmi2Error.
pub const FMI2_ERROR: Fmi2Status = 3;
/// fmi2Fatal.
pub const FMI2_FATAL: Fmi2Status = 4;

/// fmi2Component: an instance, opaque to the host.
pub type Fmi2Component = *mut c_void;
/// fmi2FMUstate: a saved instance state, opaque to the host.
pub type Fmi2FmuState = *mut c_void;
/// fmi2ValueReference.
pub type Fmi2ValueReference = c_uint;
/// fmi2Boolean (fmi2True = 1, fmi2False = 0).
pub type Fmi2Boolean = c_int;
/// fmi2Type: fmi2ModelExchange = 0, fmi2CoSimulation = 1.
pub type Fmi2Type = c_int;
/// fmi2StatusKind: fmi2DoStepStatus = 0, fmi2PendingStatus = 1, fmi2LastSuccessfulTime = 2,
/// fmi2Terminated = 3.
pub type Fmi2StatusKind = c_int;

/// fmi2CallbackLogger: `void logger(env, instanceName, status, category, message, ...)`.
pub type Fmi2CallbackLogger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Fmi2Status, *const c_char, *const c_char, ...);

/// fmi2CallbackFunctions, as the host passes it to fmi2Instantiate.
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    /// The host's logger (may be NULL: then nothing is logged).
    pub logger: Option<Fmi2CallbackLogger>,
    /// calloc-like allocator (unused: the library allocates with Rust's allocator).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// free-like deallocator (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// Asynchronous step completion (unused: fmi2DoStep never returns fmi2Pending).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Fmi2Status)>,
    /// The host's pointer passed back to the logger.
    pub component_environment: *mut c_void,
}

// ---------------------------------------------------------------------------------------------
// Variables.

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
    pub vr: Fmi2ValueReference,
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

    /// Checks the format tag, design, settings and start values.
    pub fn validate(&self) -> Result<(), String> {
        if self.format != RESOURCE_FORMAT {
            return Err(format!(
                "format is \"{}\", expected \"{RESOURCE_FORMAT}\"",
                self.format
            ));
        }
        towsteer_core::laminate::check_ply_count(self.design.layup.len())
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

/// Value references of the fixed variables; the plies follow from [`VR_PLY0`].
const VR_T0: u32 = 0;
const VR_T1: u32 = 1;
const VR_AIR_DENSITY: u32 = 2;
const VR_W0: u32 = 3;
const VR_AIRSPEED: u32 = 4;
const VR_GUST: u32 = 5;
const VR_TIP_DEFLECTION: u32 = 6;
const VR_TIP_TWIST: u32 = 7;
const VR_FLUTTER: u32 = 8;
const VR_DIVERGENCE: u32 = 9;
const VR_MIN_DAMPING: u32 = 10;
const VR_MAX_GROWTH: u32 = 11;
const VR_MIN_RADIUS: u32 = 12;
/// Value reference of `ply1_deg`; ply k (1-based) has VR_PLY0 + k - 1.
const VR_PLY0: u32 = 100;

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
const ANGLE_RANGE: (f64, f64) = (-360.0, 360.0);

/// Smallest air density (kg/m^3) the FMU accepts: the smallest positive normal double (the
/// density must be positive).
const MIN_AIR_DENSITY: f64 = f64::MIN_POSITIVE;

/// The variables of an FMU exported with `res`, in the order of the model description.
pub fn variables(res: &FmuResources) -> Vec<Variable> {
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
            "Smallest damping ratio of the oscillatory roots at the current airspeed (negative: unstable)",
            None,
        ),
        v(
            VR_MAX_GROWTH,
            "max_growth_rate",
            Output,
            "continuous",
            "1/s",
            "Largest real part of the roots of S(V) at the current airspeed (positive: unstable)",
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
    let mut x = String::new();
    x += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    x += &format!(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"towsteer\" guid=\"{guid}\"\n  \
         description=\"Cantilevered tow-steered composite plate [{}]s, T0 = {} deg, T1 = {} deg \
         (M = {}): Rayleigh-Ritz structure, strip aerodynamics, exact zero-order-hold time response\"\n  \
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
        VR_MIN_DAMPING | VR_MAX_GROWTH => {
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
        "logEvents",
        "Initialisation, re-discretisation, termination and reset",
    ),
];

// ---------------------------------------------------------------------------------------------
// The instance.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Instantiated,
    Initialisation,
    Step,
    Terminated,
    Error,
}

impl Mode {
    fn name(self) -> &'static str {
        match self {
            Mode::Instantiated => "instantiated",
            Mode::Initialisation => "initialisation mode",
            Mode::Step => "step mode",
            Mode::Terminated => "terminated",
            Mode::Error => "error",
        }
    }

    fn code(self) -> u64 {
        self as u64
    }

    fn from_code(c: u64) -> Option<Self> {
        [
            Mode::Instantiated,
            Mode::Initialisation,
            Mode::Step,
            Mode::Terminated,
            Mode::Error,
        ]
        .get(c as usize)
        .copied()
    }
}

/// The parameter values (staged until the model is built).
#[derive(Debug, Clone, PartialEq)]
struct Params {
    design: Design,
    air_density: f64,
    initial_tip_deflection: f64,
}

/// Everything an FMU state saves: enough to continue bit for bit.
#[derive(Debug, Clone, PartialEq)]
struct Snapshot {
    mode: Mode,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    airspeed: f64,
    gust: f64,
    params: Params,
    /// The model state (balanced modal coordinates of the model built from `params`).
    z: Vec<f64>,
}

/// A failed call: its message, and whether the instance enters the error state.
struct Failure {
    message: String,
    enters_error: bool,
}

fn fail(message: impl Into<String>) -> Failure {
    Failure {
        message: message.into(),
        enters_error: true,
    }
}

/// A function the FMU does not provide: fmi2Error, but the instance is unchanged.
fn unsupported(message: impl Into<String>) -> Failure {
    Failure {
        message: message.into(),
        enters_error: false,
    }
}

impl From<crate::Failure> for Failure {
    fn from(f: crate::Failure) -> Self {
        fail(f.message)
    }
}

/// `value` if it is finite and within the `min` and `max` that the model description declares
/// for `var`; otherwise the error names the variable, the value and the range.
fn checked(var: &Variable, value: f64) -> Result<f64, Failure> {
    let (name, vr, unit) = (&var.name, var.vr, var.unit);
    if !value.is_finite() {
        return Err(fail(format!(
            "{name} (value reference {vr}) must be a finite number, got {value}"
        )));
    }
    let below = var.min.is_some_and(|m| value < m);
    let above = var.max.is_some_and(|m| value > m);
    if below || above {
        let range = match (var.min, var.max) {
            (Some(a), Some(b)) => format!("lie in [{a}, {b}]"),
            (Some(0.0), None) => "be zero or positive".to_string(),
            (Some(MIN_AIR_DENSITY), None) => "be positive".to_string(),
            (Some(a), None) => format!("be at least {a:e}"),
            (None, Some(b)) => format!("be at most {b:e}"),
            (None, None) => String::new(),
        };
        return Err(fail(format!(
            "{name} must {range} ({unit}), got {value} (value reference {vr})"
        )));
    }
    Ok(value)
}

/// One FMU instance.
struct Instance {
    name: CString,
    logger: Option<Fmi2CallbackLogger>,
    environment: *mut c_void,
    /// Debug logging of the categories other than logStatusError.
    log_events: bool,
    mode: Mode,
    resources: FmuResources,
    params: Params,
    /// The parameters `model` was built with.
    built: Params,
    model: TsModel,
    start_time: f64,
    /// The stopTime of fmi2SetupExperiment, when defined: no step may end after it.
    stop_time: Option<f64>,
    time: f64,
    /// (flutter speed, divergence speed) of `built`.
    stability: Option<(f64, f64)>,
    /// The margin at an airspeed.
    margin: Option<Margin>,
}

impl Instance {
    fn log(&self, status: Fmi2Status, category: &str, message: &str) {
        if let Some(logger) = self.logger {
            emit(
                logger,
                self.environment,
                &self.name,
                status,
                category,
                message,
            );
        }
    }

    fn event(&self, message: &str) {
        if self.log_events {
            self.log(FMI2_OK, "logEvents", message);
        }
    }

    fn default_params(res: &FmuResources) -> Params {
        Params {
            design: res.design.clone(),
            air_density: res.settings.air_density,
            initial_tip_deflection: res.initial_tip_deflection,
        }
    }

    fn new(
        name: CString,
        callbacks: &Fmi2CallbackFunctions,
        resources: FmuResources,
        log_events: bool,
    ) -> Result<Self, crate::Failure> {
        let params = Self::default_params(&resources);
        let model = TsModel::with(resources.settings.clone(), resources.design.clone())?;
        let mut inst = Self {
            name,
            logger: callbacks.logger,
            environment: callbacks.component_environment,
            log_events,
            mode: Mode::Instantiated,
            params: params.clone(),
            built: params,
            model,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            stability: None,
            margin: None,
            resources,
        };
        inst.reset_inputs();
        inst.rest_at_initial_deflection();
        Ok(inst)
    }

    fn reset_inputs(&mut self) {
        self.model.airspeed = self.resources.airspeed;
        self.model.gust_velocity = 0.0;
    }

    fn rest_at_initial_deflection(&mut self) {
        self.model.z = self
            .model
            .built
            .response
            .static_tip_state(self.params.initial_tip_deflection);
        self.model.time = 0.0;
        self.time = self.start_time;
    }

    /// Builds the model of the staged parameters if they changed; before the end of the
    /// initialisation the plate is also put at rest at the initial tip deflection.
    fn prepare(&mut self) -> Result<(), Failure> {
        if self.params != self.built {
            let settings = Settings {
                air_density: self.params.air_density,
                ..self.resources.settings.clone()
            };
            settings.validate().map_err(|e| fail(e.to_string()))?;
            self.params
                .design
                .validate()
                .map_err(|e| fail(e.to_string()))?;
            self.model.rebuild(settings, self.params.design.clone())?;
            self.built = self.params.clone();
            self.stability = None;
            self.margin = None;
        }
        if matches!(self.mode, Mode::Instantiated | Mode::Initialisation) {
            self.rest_at_initial_deflection();
        }
        Ok(())
    }

    fn require(&self, func: &str, allowed: &[Mode]) -> Result<(), Failure> {
        if allowed.contains(&self.mode) {
            return Ok(());
        }
        let names: Vec<&str> = allowed.iter().map(|m| m.name()).collect();
        let hint = match self.mode {
            Mode::Instantiated => {
                "; call fmi2EnterInitializationMode and fmi2ExitInitializationMode first"
            }
            Mode::Error => "; call fmi2Reset or fmi2SetFMUstate to recover",
            _ => "",
        };
        Err(fail(format!(
            "{func} is not allowed in the state {} (allowed in: {}){hint}",
            self.mode.name(),
            names.join(", ")
        )))
    }

    fn unknown(&self, vr: Fmi2ValueReference) -> Failure {
        let n = self.resources.design.layup.len() as u32;
        fail(format!(
            "unknown value reference {vr} (this FMU has the Real variables 0..={VR_MIN_RADIUS} \
             and the plies {VR_PLY0}..={})",
            VR_PLY0 + n - 1
        ))
    }

    fn variable(&self, vr: Fmi2ValueReference) -> Result<Variable, Failure> {
        variables(&self.resources)
            .into_iter()
            .find(|v| v.vr == vr)
            .ok_or_else(|| self.unknown(vr))
    }

    fn stability(&mut self) -> Result<(f64, f64), Failure> {
        if let Some(s) = self.stability {
            return Ok(s);
        }
        let modal = self.model.built.response.modal();
        let r = stability::analyse(modal, &self.model.built.plate.stability_options())
            .map_err(|e| fail(format!("stability analysis failed: {e}")))?;
        let s = (
            r.flutter.map_or(f64::INFINITY, |f| f.speed),
            r.divergence_speed.unwrap_or(f64::INFINITY),
        );
        self.stability = Some(s);
        Ok(s)
    }

    fn margin(&mut self) -> Result<&Margin, Failure> {
        let v = self.model.airspeed;
        if self.margin.as_ref().is_none_or(|m| m.speed != v) {
            let m = stability::margin(self.model.built.response.modal(), v)
                .map_err(|e| fail(format!("eigenvalues at {v} m/s failed: {e}")))?;
            self.margin = Some(m);
        }
        self.margin
            .as_ref()
            .ok_or_else(|| fail("internal: margin missing"))
    }

    fn get_real(&mut self, vr: Fmi2ValueReference) -> Result<f64, Failure> {
        let p = &self.params;
        Ok(match vr {
            VR_T0 => p.design.t0,
            VR_T1 => p.design.t1,
            VR_AIR_DENSITY => p.air_density,
            VR_W0 => p.initial_tip_deflection,
            VR_AIRSPEED => self.model.airspeed,
            VR_GUST => self.model.gust_velocity,
            VR_TIP_DEFLECTION => self.model.output("tip_deflection")?,
            VR_TIP_TWIST => self.model.output("tip_twist")?,
            VR_FLUTTER => self.stability()?.0,
            VR_DIVERGENCE => self.stability()?.1,
            VR_MIN_DAMPING => self.margin()?.min_damping_ratio,
            VR_MAX_GROWTH => self.margin()?.max_growth_rate,
            VR_MIN_RADIUS => min_steering_radius_of(&p.design, self.resources.settings.span)
                .unwrap_or(f64::INFINITY),
            _ => match vr
                .checked_sub(VR_PLY0)
                .and_then(|k| p.design.layup.get(k as usize))
            {
                Some(a) => *a,
                None => return Err(self.unknown(vr)),
            },
        })
    }

    /// Checks and stages one value; `params` is the candidate set, committed by the caller.
    fn set_real(
        &self,
        vr: Fmi2ValueReference,
        value: f64,
        params: &mut Params,
        inputs: &mut (f64, f64),
    ) -> Result<(), Failure> {
        let var = self.variable(vr)?;
        let name = &var.name;
        match var.causality {
            Causality::Output | Causality::CalculatedParameter => {
                return Err(fail(format!(
                    "{name} (value reference {vr}) is calculated by the FMU and cannot be set"
                )))
            }
            Causality::Parameter
                if !matches!(self.mode, Mode::Instantiated | Mode::Initialisation) =>
            {
                return Err(fail(format!(
                    "{name} (value reference {vr}) is a fixed parameter: set it before \
                     fmi2ExitInitializationMode (the state is {})",
                    self.mode.name()
                )))
            }
            _ => {}
        }
        let value = checked(&var, value)?;
        match vr {
            VR_T0 => params.design.t0 = value,
            VR_T1 => params.design.t1 = value,
            VR_AIR_DENSITY => params.air_density = value,
            VR_W0 => params.initial_tip_deflection = value,
            VR_AIRSPEED => inputs.0 = value,
            VR_GUST => inputs.1 = value,
            _ => params.design.layup[(vr - VR_PLY0) as usize] = value,
        }
        Ok(())
    }

    fn do_step(&mut self, current: f64, h: f64) -> Result<(), Failure> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(fail(format!(
                "communicationStepSize must be positive and finite, got {h}"
            )));
        }
        // The rounding of the master's own sum of step sizes: relative to the time, whatever
        // the step size (a tolerance that grew with h let a huge step start anywhere).
        let tol = 1e-9 * self.time.abs().max(1.0);
        if !current.is_finite() || (current - self.time).abs() > tol {
            return Err(fail(format!(
                "currentCommunicationPoint {current} is not the FMU's time {} (the end of the \
                 last step)",
                self.time
            )));
        }
        if let Some(stop) = self.stop_time {
            let end = current + h;
            if end > stop + 1e-9 * stop.abs().max(1.0) {
                return Err(fail(format!(
                    "the step from {current} s by {h} s ends at {end} s, after the stopTime \
                     {stop} s of fmi2SetupExperiment"
                )));
            }
        }
        let fresh =
            matches!(&self.model.disc, Some((v, d)) if *v == self.model.airspeed && d.dt == h);
        if !fresh && self.log_events {
            self.event(&format!(
                "discretising exactly at V = {} m/s over h = {h} s (t = {current} s)",
                self.model.airspeed
            ));
        }
        self.model.step(h)?;
        self.time = current + h;
        Ok(())
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            mode: self.mode,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            airspeed: self.model.airspeed,
            gust: self.model.gust_velocity,
            params: self.params.clone(),
            z: self.model.z.clone(),
        }
    }

    /// Checks a saved state against this FMU before anything is restored: the mode, the times,
    /// every parameter and input within the range the model description declares, the ply
    /// count and the state length of this FMU, and a finite state.
    fn check_snapshot(&self, s: &Snapshot) -> Result<(), Failure> {
        let bad = |what: String| fail(format!("the FMU state cannot be restored: {what}"));
        if s.mode == Mode::Error {
            return Err(bad(
                "it was saved in the error state (recover with fmi2Reset instead)".into(),
            ));
        }
        if !(s.start_time.is_finite() && s.time.is_finite() && s.time >= s.start_time) {
            return Err(bad(format!(
                "time {} and start time {} must be finite with time >= start time",
                s.time, s.start_time
            )));
        }
        if let Some(stop) = s.stop_time {
            if stop.is_nan() || stop < s.start_time || s.time > stop + 1e-9 * stop.abs().max(1.0) {
                return Err(bad(format!(
                    "stop time {stop} must not be before the start time {} or the time {}",
                    s.start_time, s.time
                )));
            }
        }
        let plies = self.resources.design.layup.len();
        if s.params.design.layup.len() != plies {
            return Err(bad(format!(
                "it has {} plies but this FMU has {plies}",
                s.params.design.layup.len()
            )));
        }
        if s.params.design.ply_tow.is_some() {
            return Err(bad(
                "it has per-ply tow angles, which this FMU does not".into()
            ));
        }
        let p = &s.params;
        let mut values = vec![
            (VR_T0, p.design.t0),
            (VR_T1, p.design.t1),
            (VR_AIR_DENSITY, p.air_density),
            (VR_W0, p.initial_tip_deflection),
            (VR_AIRSPEED, s.airspeed),
            (VR_GUST, s.gust),
        ];
        values.extend((0..).zip(&p.design.layup).map(|(k, a)| (VR_PLY0 + k, *a)));
        for (vr, value) in values {
            checked(&self.variable(vr)?, value).map_err(|e| bad(e.message))?;
        }
        let n = 4 * self.resources.settings.terms;
        if s.z.len() != n {
            return Err(bad(format!(
                "it has {} state entries but the model has {n}",
                s.z.len()
            )));
        }
        if let Some(v) = s.z.iter().find(|v| !v.is_finite()) {
            return Err(bad(format!("its state has the non-finite entry {v}")));
        }
        Ok(())
    }

    fn restore(&mut self, s: &Snapshot) -> Result<(), Failure> {
        self.check_snapshot(s)?;
        self.params = s.params.clone();
        // Build the model of the saved parameters, without the initialisation-mode reset.
        self.mode = Mode::Terminated;
        self.prepare()?;
        self.model.z.copy_from_slice(&s.z);
        self.model.airspeed = s.airspeed;
        self.model.gust_velocity = s.gust;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.mode = s.mode;
        Ok(())
    }
}

/// The first 8 bytes of a serialised state.
const STATE_MAGIC: &[u8; 8] = b"TSFMUSTE";

/// The version of the serialised layout (1: the unversioned layout of towsteer 0.1.0 before
/// issue 18, with magic "TSFMUST1", no stop time and no digest, is not read).
const STATE_VERSION: u64 = 2;

/// 64-bit FNV-1a of `bytes`: the digest of a serialised state. It detects corruption (any
/// single-byte change, truncation, splicing by mistake), not deliberate forgery.
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl Snapshot {
    /// Little-endian 8-byte words: magic, version, mode, stop time defined (0 or 1), then time,
    /// start time, stop time, airspeed, gust, T0, T1, air density, initial tip deflection, the
    /// ply count and angles, the state length and entries, and last the FNV-1a digest of all
    /// the bytes before it.
    fn serialise(&self) -> Vec<u8> {
        let mut b = STATE_MAGIC.to_vec();
        b.extend_from_slice(&STATE_VERSION.to_le_bytes());
        b.extend_from_slice(&self.mode.code().to_le_bytes());
        b.extend_from_slice(&u64::from(self.stop_time.is_some()).to_le_bytes());
        let p = &self.params;
        for v in [
            self.time,
            self.start_time,
            self.stop_time.unwrap_or(0.0),
            self.airspeed,
            self.gust,
            p.design.t0,
            p.design.t1,
            p.air_density,
            p.initial_tip_deflection,
        ] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        for list in [&p.design.layup, &self.z] {
            b.extend_from_slice(&(list.len() as u64).to_le_bytes());
            for v in list.iter() {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        let digest = fnv1a64(&b);
        b.extend_from_slice(&digest.to_le_bytes());
        b
    }

    /// The state of `bytes`, checked for its form (magic, version, digest, lengths); the
    /// values are checked against the FMU by [`Instance::check_snapshot`].
    fn deserialise(bytes: &[u8]) -> Result<Self, Failure> {
        let bad = |what: String| fail(format!("not a serialised towsteer FMU state: {what}"));
        let body = bytes
            .strip_prefix(STATE_MAGIC.as_slice())
            .ok_or_else(|| bad("wrong header (expected \"TSFMUSTE\")".into()))?;
        let (body, digest) = body
            .split_last_chunk::<8>()
            .ok_or_else(|| bad(format!("truncated ({} bytes)", bytes.len())))?;
        let expected = fnv1a64(&bytes[..bytes.len() - 8]);
        if u64::from_le_bytes(*digest) != expected {
            return Err(bad(format!(
                "the digest {:016x} does not match the content ({expected:016x}): the state \
                 is corrupted",
                u64::from_le_bytes(*digest)
            )));
        }
        let mut rest = body;
        let mut word = || -> Result<[u8; 8], Failure> {
            let (w, r) = rest
                .split_first_chunk::<8>()
                .ok_or_else(|| bad("truncated".into()))?;
            rest = r;
            Ok(*w)
        };
        let version = u64::from_le_bytes(word()?);
        if version != STATE_VERSION {
            return Err(bad(format!(
                "layout version {version}, this FMU reads version {STATE_VERSION}"
            )));
        }
        let code = u64::from_le_bytes(word()?);
        let mode = Mode::from_code(code).ok_or_else(|| bad(format!("bad mode {code}")))?;
        let stop_defined = match u64::from_le_bytes(word()?) {
            0 => false,
            1 => true,
            other => return Err(bad(format!("bad stop-time flag {other}"))),
        };
        let mut f = [0.0; 9];
        for v in &mut f {
            *v = f64::from_le_bytes(word()?);
        }
        let mut lists = [Vec::new(), Vec::new()];
        for list in &mut lists {
            let n = u64::from_le_bytes(word()?);
            if n > 100_000 {
                return Err(bad(format!("implausible length {n}")));
            }
            for _ in 0..n {
                list.push(f64::from_le_bytes(word()?));
            }
        }
        if !rest.is_empty() {
            return Err(bad("trailing bytes".into()));
        }
        let [layup, z] = lists;
        Ok(Self {
            mode,
            time: f[0],
            start_time: f[1],
            stop_time: stop_defined.then_some(f[2]),
            airspeed: f[3],
            gust: f[4],
            params: Params {
                design: Design::new(layup, f[5], f[6]),
                air_density: f[7],
                initial_tip_deflection: f[8],
            },
            z,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Logging and the panic boundary.

fn emit(
    logger: Fmi2CallbackLogger,
    environment: *mut c_void,
    instance: &CStr,
    status: Fmi2Status,
    category: &str,
    message: &str,
) {
    let category = CString::new(category).unwrap_or_default();
    let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
    // SAFETY: the host's logger takes a printf format and its arguments: "%s" and one string.
    unsafe {
        logger(
            environment,
            instance.as_ptr(),
            status,
            category.as_ptr(),
            c"%s".as_ptr(),
            message.as_ptr(),
        );
    }
}

/// Runs `f` on the instance `c` inside the panic boundary. A failure is logged, returns
/// fmi2Error and (unless the function is merely unsupported) puts the instance in the error
/// state.
///
/// # Safety
/// `c` is NULL or an instance from fmi2Instantiate not yet freed.
unsafe fn guarded(
    c: Fmi2Component,
    func: &str,
    f: impl FnOnce(&mut Instance) -> Result<Fmi2Status, Failure>,
) -> Fmi2Status {
    let Some(inst) = c.cast::<Instance>().as_mut() else {
        return FMI2_ERROR;
    };
    let result = catch_unwind(AssertUnwindSafe(|| f(&mut *inst)));
    let failure = match result {
        Ok(Ok(status)) => return status,
        Ok(Err(e)) => e,
        Err(payload) => fail(format!(
            "internal error (panic): {}",
            panic_message(&*payload)
        )),
    };
    // The logger is the host's C code; logging cannot unwind, but keep the boundary whole.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if failure.enters_error {
            inst.mode = Mode::Error;
        }
        inst.log(
            FMI2_ERROR,
            "logStatusError",
            &format!("{func}: {}", failure.message),
        );
    }));
    FMI2_ERROR
}

/// # Safety
/// `p` is NULL or valid for `n` reads.
unsafe fn in_slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Failure> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(fail(format!("{what} is NULL but its length is {n}")));
    }
    Ok(std::slice::from_raw_parts(p, n))
}

/// # Safety
/// `p` is NULL or valid for `n` writes.
unsafe fn out_slice<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(fail(format!("{what} is NULL but its length is {n}")));
    }
    Ok(std::slice::from_raw_parts_mut(p, n))
}

/// The local path of a `file:` URI (file:///a/b, file://localhost/a/b or file:/a/b), with
/// percent escapes decoded.
fn file_uri_path(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file://localhost/")
        .map(|r| format!("/{r}"))
        .or_else(|| uri.strip_prefix("file:///").map(|r| format!("/{r}")))
        .or_else(|| {
            uri.strip_prefix("file:/")
                .filter(|r| !r.starts_with('/'))
                .map(|r| format!("/{r}"))
        })
        .ok_or_else(|| {
            format!("fmuResourceLocation \"{uri}\" is not a local file URI (file:///...)")
        })?;
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = rest
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("fmuResourceLocation \"{uri}\" has a bad % escape"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(out)
        .map_err(|_| format!("fmuResourceLocation \"{uri}\" is not UTF-8 once decoded"))?;
    Ok(PathBuf::from(text))
}

/// Reads and checks the resources and the GUID for fmi2Instantiate.
fn load_resources(location: &str, guid_given: &str) -> Result<FmuResources, String> {
    let dir = file_uri_path(location)?;
    let path = dir.join(RESOURCE_FILE);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let expected = guid(&text);
    if guid_given != expected {
        return Err(format!(
            "fmuGUID \"{guid_given}\" does not match the GUID \"{expected}\" of {} and this \
             binary (towsteer {}): the model description, resources and binary come from \
             different exports",
            path.display(),
            env!("CARGO_PKG_VERSION")
        ));
    }
    let res: FmuResources = serde_json::from_str(&text)
        .map_err(|e| format!("{} is not a towsteer FMU resource: {e}", path.display()))?;
    res.validate()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(res)
}

// ---------------------------------------------------------------------------------------------
// The 34 exports.

/// "default": the standard FMI 2.0 types (double, int, const char*, ...).
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// "2.0".
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// Switches debug logging of the categories (all when `n_categories` is 0) on or off. Errors
/// (logStatusError) are always logged.
///
/// # Safety
/// `c` is an instance; `categories` holds `n_categories` NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n_categories: usize,
    categories: *const *const c_char,
) -> Fmi2Status {
    guarded(c, "fmi2SetDebugLogging", |inst| {
        let list = in_slice(categories, n_categories, "categories")?;
        let mut events = n_categories == 0;
        for &p in list {
            if p.is_null() {
                return Err(fail("a category is NULL"));
            }
            let name = CStr::from_ptr(p).to_string_lossy();
            match name.as_ref() {
                "logEvents" => events = true,
                "logStatusError" => {}
                other => {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|c| c.0).collect();
                    return Err(fail(format!(
                        "unknown log category \"{other}\" (known: {})",
                        known.join(", ")
                    )));
                }
            }
        }
        if events {
            inst.log_events = logging_on != 0;
        }
        Ok(FMI2_OK)
    })
}

/// A new co-simulation instance of the FMU whose resources are at `fmu_resource_location` (a
/// file URI); NULL, with the reason logged, when the type is not co-simulation, the GUID does
/// not match the resources, or they cannot be read.
///
/// # Safety
/// The strings are NULL or NUL-terminated; `functions` is NULL or a valid
/// fmi2CallbackFunctions.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: Fmi2Type,
    fmu_guid: *const c_char,
    fmu_resource_location: *const c_char,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let functions = functions.as_ref();
        let name = if instance_name.is_null() {
            CString::default()
        } else {
            CStr::from_ptr(instance_name).to_owned()
        };
        let report = |message: &str| {
            if let Some(logger) = functions.and_then(|f| f.logger) {
                let env = functions.map_or(std::ptr::null_mut(), |f| f.component_environment);
                emit(
                    logger,
                    env,
                    &name,
                    FMI2_ERROR,
                    "logStatusError",
                    &format!("fmi2Instantiate: {message}"),
                );
            }
            std::ptr::null_mut()
        };
        let Some(functions) = functions else {
            return std::ptr::null_mut();
        };
        if instance_name.is_null() || name.as_bytes().is_empty() {
            return report("instanceName must be a non-empty string");
        }
        if fmu_type != 1 {
            return report(&format!(
                "fmuType {fmu_type} is not supported: this FMU is co-simulation only \
                 (fmi2CoSimulation = 1)"
            ));
        }
        if fmu_guid.is_null() || fmu_resource_location.is_null() {
            return report("fmuGUID and fmuResourceLocation must not be NULL");
        }
        let given = CStr::from_ptr(fmu_guid).to_string_lossy();
        let location = CStr::from_ptr(fmu_resource_location).to_string_lossy();
        let res = match load_resources(&location, &given) {
            Ok(r) => r,
            Err(e) => return report(&e),
        };
        match Instance::new(name.clone(), functions, res, logging_on != 0) {
            Ok(inst) => {
                inst.event(&format!(
                    "instantiated from {location} (M = {})",
                    inst.resources.settings.terms
                ));
                Box::into_raw(Box::new(inst)).cast::<c_void>()
            }
            Err(e) => report(&e.message),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// Frees an instance; NULL is a no-op.
///
/// # Safety
/// `c` is NULL or an instance from fmi2Instantiate not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if !c.is_null() {
            drop(Box::from_raw(c.cast::<Instance>()));
        }
    }));
}

/// Sets the start time (finite; a stop time, if given, not before it). The tolerance is not
/// used: the step is exact.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Fmi2Status {
    guarded(c, "fmi2SetupExperiment", |inst| {
        inst.require("fmi2SetupExperiment", &[Mode::Instantiated])?;
        if !start_time.is_finite() {
            return Err(fail(format!("startTime must be finite, got {start_time}")));
        }
        if stop_time_defined != 0 && (stop_time.is_nan() || stop_time < start_time) {
            return Err(fail(format!(
                "stopTime {stop_time} is before startTime {start_time}"
            )));
        }
        inst.start_time = start_time;
        inst.stop_time = (stop_time_defined != 0).then_some(stop_time);
        inst.time = start_time;
        Ok(FMI2_OK)
    })
}

/// instantiated -> initialisation mode.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    guarded(c, "fmi2EnterInitializationMode", |inst| {
        inst.require("fmi2EnterInitializationMode", &[Mode::Instantiated])?;
        inst.mode = Mode::Initialisation;
        Ok(FMI2_OK)
    })
}

/// initialisation mode -> step mode: builds the model of the parameters and puts the plate at
/// rest at the initial tip deflection.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    guarded(c, "fmi2ExitInitializationMode", |inst| {
        inst.require("fmi2ExitInitializationMode", &[Mode::Initialisation])?;
        inst.prepare()?;
        inst.mode = Mode::Step;
        inst.event(&format!(
            "initialised: V = {} m/s, initial tip deflection {} m, t = {} s",
            inst.model.airspeed, inst.params.initial_tip_deflection, inst.time
        ));
        Ok(FMI2_OK)
    })
}

/// step mode -> terminated.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    guarded(c, "fmi2Terminate", |inst| {
        inst.require("fmi2Terminate", &[Mode::Step])?;
        inst.mode = Mode::Terminated;
        inst.event(&format!("terminated at t = {} s", inst.time));
        Ok(FMI2_OK)
    })
}

/// Any state -> instantiated, with the parameters and inputs at their start values.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    guarded(c, "fmi2Reset", |inst| {
        inst.mode = Mode::Instantiated;
        inst.params = Instance::default_params(&inst.resources);
        inst.start_time = 0.0;
        inst.stop_time = None;
        inst.reset_inputs();
        inst.prepare()?;
        inst.event("reset");
        Ok(FMI2_OK)
    })
}

/// Reads Real variables: allowed from initialisation mode on (and in the error state, for
/// diagnosis).
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut f64,
) -> Fmi2Status {
    guarded(c, "fmi2GetReal", |inst| {
        inst.require(
            "fmi2GetReal",
            &[
                Mode::Initialisation,
                Mode::Step,
                Mode::Terminated,
                Mode::Error,
            ],
        )?;
        let vr = in_slice(vr, nvr, "vr")?;
        let value = out_slice(value, nvr, "value")?;
        if inst.mode == Mode::Initialisation {
            inst.prepare()?;
        }
        for (r, v) in vr.iter().zip(value.iter_mut()) {
            *v = inst.get_real(*r)?;
        }
        Ok(FMI2_OK)
    })
}

/// Sets Real variables: parameters and inputs before the end of the initialisation, inputs in
/// step mode. Every value must be finite and in range; on error none is set.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const f64,
) -> Fmi2Status {
    guarded(c, "fmi2SetReal", |inst| {
        inst.require(
            "fmi2SetReal",
            &[Mode::Instantiated, Mode::Initialisation, Mode::Step],
        )?;
        let vr = in_slice(vr, nvr, "vr")?;
        let value = in_slice(value, nvr, "value")?;
        let mut params = inst.params.clone();
        let mut inputs = (inst.model.airspeed, inst.model.gust_velocity);
        for (r, v) in vr.iter().zip(value) {
            inst.set_real(*r, *v, &mut params, &mut inputs)?;
        }
        inst.params = params;
        (inst.model.airspeed, inst.model.gust_velocity) = inputs;
        Ok(FMI2_OK)
    })
}

fn no_variables(kind: &str, vr: &[Fmi2ValueReference]) -> Result<Fmi2Status, Failure> {
    match vr.first() {
        None => Ok(FMI2_OK),
        Some(r) => Err(fail(format!(
            "unknown value reference {r}: this FMU has no {kind} variables (all are Real)"
        ))),
    }
}

/// This FMU has no Integer variables: fmi2Error for any value reference.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut c_int,
) -> Fmi2Status {
    guarded(c, "fmi2GetInteger", |_| {
        no_variables("Integer", in_slice(vr, nvr, "vr")?)
    })
}

/// This FMU has no Boolean variables: fmi2Error for any value reference.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut Fmi2Boolean,
) -> Fmi2Status {
    guarded(c, "fmi2GetBoolean", |_| {
        no_variables("Boolean", in_slice(vr, nvr, "vr")?)
    })
}

/// This FMU has no String variables: fmi2Error for any value reference.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut *const c_char,
) -> Fmi2Status {
    guarded(c, "fmi2GetString", |_| {
        no_variables("String", in_slice(vr, nvr, "vr")?)
    })
}

/// This FMU has no Integer variables: fmi2Error for any value reference.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const c_int,
) -> Fmi2Status {
    guarded(c, "fmi2SetInteger", |_| {
        no_variables("Integer", in_slice(vr, nvr, "vr")?)
    })
}

/// This FMU has no Boolean variables: fmi2Error for any value reference.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const Fmi2Boolean,
) -> Fmi2Status {
    guarded(c, "fmi2SetBoolean", |_| {
        no_variables("Boolean", in_slice(vr, nvr, "vr")?)
    })
}

/// This FMU has no String variables: fmi2Error for any value reference.
///
/// # Safety
/// `c` is an instance; `vr` and `value` hold `nvr` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const *const c_char,
) -> Fmi2Status {
    guarded(c, "fmi2SetString", |_| {
        no_variables("String", in_slice(vr, nvr, "vr")?)
    })
}

/// Saves the instance state (into `*state` if it already holds one, else a new one).
///
/// # Safety
/// `c` is an instance; `state` is valid for one read and write, `*state` NULL or a state of
/// this instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    guarded(c, "fmi2GetFMUstate", |inst| {
        let slot = state.as_mut().ok_or_else(|| fail("FMUstate is NULL"))?;
        let snap = inst.snapshot();
        match (*slot).cast::<Snapshot>().as_mut() {
            Some(existing) => *existing = snap,
            None => *slot = Box::into_raw(Box::new(snap)).cast(),
        }
        Ok(FMI2_OK)
    })
}

/// Restores a state saved by fmi2GetFMUstate or fmi2DeSerializeFMUstate.
///
/// # Safety
/// `c` is an instance; `state` is NULL or a state of this FMU not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    guarded(c, "fmi2SetFMUstate", |inst| {
        let snap = state
            .cast::<Snapshot>()
            .as_ref()
            .ok_or_else(|| fail("FMUstate is NULL"))?;
        inst.restore(&snap.clone())?;
        Ok(FMI2_OK)
    })
}

/// Frees a saved state and sets `*state` to NULL; a NULL `*state` is a no-op.
///
/// # Safety
/// `c` is an instance; `state` is valid for one read and write, `*state` NULL or a state of
/// this FMU not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    guarded(c, "fmi2FreeFMUstate", |_| {
        let slot = state.as_mut().ok_or_else(|| fail("FMUstate is NULL"))?;
        if !slot.is_null() {
            drop(Box::from_raw(slot.cast::<Snapshot>()));
            *slot = std::ptr::null_mut();
        }
        Ok(FMI2_OK)
    })
}

/// The size in bytes of the serialised form of `state`.
///
/// # Safety
/// `c` is an instance; `state` is NULL or a live state; `size` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    guarded(c, "fmi2SerializedFMUstateSize", |_| {
        let snap = state
            .cast::<Snapshot>()
            .as_ref()
            .ok_or_else(|| fail("FMUstate is NULL"))?;
        let size = size.as_mut().ok_or_else(|| fail("size is NULL"))?;
        *size = snap.serialise().len();
        Ok(FMI2_OK)
    })
}

/// Writes the serialised form of `state` into `serialized` (exactly `size` bytes, the value of
/// fmi2SerializedFMUstateSize).
///
/// # Safety
/// `c` is an instance; `state` is NULL or a live state; `serialized` holds `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    serialized: *mut c_char,
    size: usize,
) -> Fmi2Status {
    guarded(c, "fmi2SerializeFMUstate", |_| {
        let snap = state
            .cast::<Snapshot>()
            .as_ref()
            .ok_or_else(|| fail("FMUstate is NULL"))?;
        let bytes = snap.serialise();
        if size != bytes.len() {
            return Err(fail(format!(
                "size is {size} but the serialised state has {} bytes",
                bytes.len()
            )));
        }
        out_slice(serialized.cast::<u8>(), size, "serializedState")?.copy_from_slice(&bytes);
        Ok(FMI2_OK)
    })
}

/// A state from its serialised form (into `*state` if it already holds one, else a new one);
/// free it with fmi2FreeFMUstate.
///
/// # Safety
/// `c` is an instance; `serialized` holds `size` bytes; `state` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    serialized: *const c_char,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    guarded(c, "fmi2DeSerializeFMUstate", |inst| {
        let bytes = in_slice(serialized.cast::<u8>(), size, "serializedState")?;
        let slot = state.as_mut().ok_or_else(|| fail("FMUstate is NULL"))?;
        let snap = Snapshot::deserialise(bytes)?;
        inst.check_snapshot(&snap)?;
        match (*slot).cast::<Snapshot>().as_mut() {
            Some(existing) => *existing = snap,
            None => *slot = Box::into_raw(Box::new(snap)).cast(),
        }
        Ok(FMI2_OK)
    })
}

/// Not provided (providesDirectionalDerivative="false"): fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _v_unknown_ref: *const Fmi2ValueReference,
    _n_unknown: usize,
    _v_known_ref: *const Fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> Fmi2Status {
    guarded(c, "fmi2GetDirectionalDerivative", |_| {
        Err(unsupported(
            "not provided by this FMU (providesDirectionalDerivative=\"false\")",
        ))
    })
}

/// Not provided (canInterpolateInputs="false": inputs are held over each step): fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Fmi2Status {
    guarded(c, "fmi2SetRealInputDerivatives", |_| {
        Err(unsupported(
            "not provided by this FMU (canInterpolateInputs=\"false\": inputs are held over \
             each communication step)",
        ))
    })
}

/// Not provided (maxOutputDerivativeOrder="0"): fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Fmi2Status {
    guarded(c, "fmi2GetRealOutputDerivatives", |_| {
        Err(unsupported(
            "not provided by this FMU (maxOutputDerivativeOrder=\"0\")",
        ))
    })
}

/// Advances by `communication_step_size` (positive) from `current_communication_point` (the
/// end of the last step) with the inputs held: exact for the linear system.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: Fmi2Boolean,
) -> Fmi2Status {
    guarded(c, "fmi2DoStep", |inst| {
        inst.require("fmi2DoStep", &[Mode::Step])?;
        inst.do_step(current_communication_point, communication_step_size)?;
        Ok(FMI2_OK)
    })
}

/// Not provided (canRunAsynchronuously="false": fmi2DoStep never returns fmi2Pending):
/// fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    guarded(c, "fmi2CancelStep", |_| {
        Err(unsupported(
            "no step to cancel: fmi2DoStep is synchronous and never returns fmi2Pending",
        ))
    })
}

fn no_status(func: &str, kind: Fmi2StatusKind) -> Failure {
    unsupported(format!(
        "status kind {kind} is not available from {func} (fmi2DoStep is synchronous; \
         available: fmi2GetRealStatus(fmi2LastSuccessfulTime = 2), \
         fmi2GetBooleanStatus(fmi2Terminated = 3))"
    ))
}

/// Not provided (fmi2DoStep is synchronous): fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    _value: *mut Fmi2Status,
) -> Fmi2Status {
    guarded(c, "fmi2GetStatus", |_| {
        Err(no_status("fmi2GetStatus", kind))
    })
}

/// fmi2LastSuccessfulTime (2): the time at the end of the last successful step.
///
/// # Safety
/// `c` is an instance; `value` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut f64,
) -> Fmi2Status {
    guarded(c, "fmi2GetRealStatus", |inst| {
        if kind != 2 {
            return Err(no_status("fmi2GetRealStatus", kind));
        }
        *value.as_mut().ok_or_else(|| fail("value is NULL"))? = inst.time;
        Ok(FMI2_OK)
    })
}

/// Not provided (there are no Integer statuses): fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    _value: *mut c_int,
) -> Fmi2Status {
    guarded(c, "fmi2GetIntegerStatus", |_| {
        Err(no_status("fmi2GetIntegerStatus", kind))
    })
}

/// fmi2Terminated (3): always fmi2False, the slave never asks to stop.
///
/// # Safety
/// `c` is an instance; `value` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    guarded(c, "fmi2GetBooleanStatus", |_| {
        if kind != 3 {
            return Err(no_status("fmi2GetBooleanStatus", kind));
        }
        *value.as_mut().ok_or_else(|| fail("value is NULL"))? = 0;
        Ok(FMI2_OK)
    })
}

/// Not provided (fmi2PendingStatus needs asynchronous steps): fmi2Error.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    _value: *mut *const c_char,
) -> Fmi2Status {
    guarded(c, "fmi2GetStringStatus", |_| {
        Err(no_status("fmi2GetStringStatus", kind))
    })
}

/// The names of the 34 exported FMI 2.0 functions.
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

#[cfg(test)]
mod tests {
    //! The exports called directly, as a host would (no logger: failures are read from the
    //! returned status; the instance's mode shows whether it entered the error state).
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh directory holding the resources of the C1 FMU; returns (location URI, GUID).
    fn resources() -> (String, CString) {
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "towsteer-fmi-test-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let json = FmuResources::new(Design::c1(), Settings::default()).to_json();
        std::fs::write(dir.join(RESOURCE_FILE), &json).unwrap();
        (
            format!("file://{}", dir.display()),
            CString::new(guid(&json)).unwrap(),
        )
    }

    fn callbacks() -> Fmi2CallbackFunctions {
        Fmi2CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        }
    }

    /// An instance in step mode, experiment from 0 with the stop time `stop` if given.
    fn stepping(stop: Option<f64>) -> Fmi2Component {
        let (location, guid) = resources();
        let location = CString::new(location).unwrap();
        let functions = callbacks();
        let c = unsafe {
            fmi2Instantiate(
                c"test".as_ptr(),
                1,
                guid.as_ptr(),
                location.as_ptr(),
                &functions,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        unsafe {
            let (defined, t) = stop.map_or((0, 0.0), |t| (1, t));
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, defined, t), FMI2_OK);
            assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
            assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        }
        c
    }

    fn mode(c: Fmi2Component) -> Mode {
        unsafe { (*c.cast::<Instance>()).mode }
    }

    fn real(c: Fmi2Component, vr: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(unsafe { fmi2GetReal(c, &vr, 1, &mut v) }, FMI2_OK);
        v
    }

    /// Issue 18: a step past stopTime (with stopTimeDefined) returned fmi2OK; FMI 2.0 section
    /// 4.2.4 requires fmi2Error.
    #[test]
    fn a_step_past_the_stop_time_is_an_error() {
        let c = stepping(Some(0.01));
        unsafe {
            for k in 0..10 {
                assert_eq!(
                    fmi2DoStep(c, f64::from(k) * 1e-3, 1e-3, 1),
                    FMI2_OK,
                    "step {k}"
                );
            }
            assert_eq!(fmi2DoStep(c, 0.01, 1e-3, 1), FMI2_ERROR);
            assert_eq!(mode(c), Mode::Error);
            fmi2FreeInstance(c);
        }
        // Without a stop time, the same steps are fine.
        let c = stepping(None);
        unsafe {
            for k in 0..11 {
                assert_eq!(fmi2DoStep(c, f64::from(k) * 1e-3, 1e-3, 1), FMI2_OK);
            }
            fmi2FreeInstance(c);
        }
    }

    /// Issue 18: the time-match tolerance of fmi2DoStep grew with the step size, so
    /// currentCommunicationPoint = 1000 s was accepted at time 0 with h = 1e12 s.
    #[test]
    fn the_communication_point_must_match_whatever_the_step_size() {
        let c = stepping(None);
        unsafe {
            assert_eq!(fmi2DoStep(c, 1000.0, 1e12, 1), FMI2_ERROR);
            assert_eq!(mode(c), Mode::Error);
            fmi2FreeInstance(c);
        }
        // The master's own rounding of its time is accepted.
        let c = stepping(None);
        unsafe {
            let mut t = 0.0;
            for _ in 0..1000 {
                assert_eq!(fmi2DoStep(c, t, 0.1, 1), FMI2_OK);
                t += 0.1;
            }
            assert_eq!(fmi2DoStep(c, 100.0, 0.1, 1), FMI2_OK);
            fmi2FreeInstance(c);
        }
    }

    /// Saves the state of `c`, changes it with `edit`, and returns the status of restoring it
    /// directly and of restoring it through its serialised form (the instance is reset to step
    /// mode between the two).
    fn restore_edited(c: Fmi2Component, edit: impl Fn(&mut Snapshot)) -> (Fmi2Status, Fmi2Status) {
        unsafe {
            let mut state: Fmi2FmuState = std::ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(c, &mut state), FMI2_OK);
            let good = (*state.cast::<Snapshot>()).clone();
            edit(&mut *state.cast::<Snapshot>());
            let direct = fmi2SetFMUstate(c, state);
            let mut size = 0;
            assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), FMI2_OK);
            let mut bytes = vec![0 as c_char; size];
            assert_eq!(
                fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size),
                FMI2_OK
            );
            // Back to the good state for the second route.
            *state.cast::<Snapshot>() = good;
            assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
            let mut restored: Fmi2FmuState = std::ptr::null_mut();
            let mut via_bytes = fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut restored);
            if via_bytes == FMI2_OK {
                via_bytes = fmi2SetFMUstate(c, restored);
                fmi2FreeFMUstate(c, &mut restored);
            }
            // Recover for the next case.
            assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
            fmi2FreeFMUstate(c, &mut state);
            (direct, via_bytes)
        }
    }

    /// Issue 18: restored FMU states were not validated (airspeed -1, NaN gust, mode = Error,
    /// time = inf were accepted).
    #[test]
    fn restored_states_are_validated() {
        let c = stepping(None);
        unsafe { assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), FMI2_OK) };
        type Edit = Box<dyn Fn(&mut Snapshot)>;
        let cases: Vec<(&str, Edit)> = vec![
            ("airspeed -1", Box::new(|s| s.airspeed = -1.0)),
            ("NaN gust", Box::new(|s| s.gust = f64::NAN)),
            ("mode = Error", Box::new(|s| s.mode = Mode::Error)),
            ("time = inf", Box::new(|s| s.time = f64::INFINITY)),
            ("time before the start", Box::new(|s| s.time = -1.0)),
            ("T0 = 500 deg", Box::new(|s| s.params.design.t0 = 500.0)),
            (
                "ply 2 = NaN",
                Box::new(|s| s.params.design.layup[1] = f64::NAN),
            ),
            ("air density 0", Box::new(|s| s.params.air_density = 0.0)),
            ("infinite state", Box::new(|s| s.z[3] = f64::INFINITY)),
            ("short state", Box::new(|s| s.z.truncate(8))),
            ("extra ply", Box::new(|s| s.params.design.layup.push(0.0))),
        ];
        for (what, edit) in cases {
            let (direct, via_bytes) = restore_edited(c, edit);
            assert_eq!(direct, FMI2_ERROR, "fmi2SetFMUstate accepted {what}");
            assert_eq!(
                via_bytes, FMI2_ERROR,
                "fmi2DeSerializeFMUstate accepted {what}"
            );
        }
        // An unedited state still restores, through both routes.
        assert_eq!(restore_edited(c, |_| {}), (FMI2_OK, FMI2_OK));
        unsafe { fmi2FreeInstance(c) };
    }

    /// Issue 18: 466 of 504 single-byte flips of a serialised state were accepted. Every
    /// single-byte change is now rejected (a changed byte always changes the FNV-1a digest:
    /// each step of it is a bijection of the 64-bit state).
    #[test]
    fn every_single_byte_flip_of_a_serialised_state_is_rejected() {
        let c = stepping(None);
        unsafe {
            assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), FMI2_OK);
            let mut state: Fmi2FmuState = std::ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(c, &mut state), FMI2_OK);
            let mut size = 0;
            assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), FMI2_OK);
            let mut bytes = vec![0 as c_char; size];
            assert_eq!(
                fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size),
                FMI2_OK
            );
            let mut accepted = Vec::new();
            for k in 0..size {
                for flip in [0x01u8, 0x80, 0xff] {
                    let mut b = bytes.clone();
                    b[k] = (b[k] as u8 ^ flip) as c_char;
                    let mut s: Fmi2FmuState = std::ptr::null_mut();
                    if fmi2DeSerializeFMUstate(c, b.as_ptr(), size, &mut s) == FMI2_OK {
                        accepted.push((k, flip));
                        fmi2FreeFMUstate(c, &mut s);
                    }
                    // A rejected state puts the instance in the error state: recover.
                    assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
                }
            }
            assert!(
                accepted.is_empty(),
                "{} of {} flips accepted: {accepted:?}",
                accepted.len(),
                3 * size
            );
            // The unchanged bytes still deserialise.
            let mut s: Fmi2FmuState = std::ptr::null_mut();
            assert_eq!(
                fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut s),
                FMI2_OK
            );
            assert_eq!(fmi2SetFMUstate(c, s), FMI2_OK);
            fmi2FreeFMUstate(c, &mut s);
            fmi2FreeFMUstate(c, &mut state);
            fmi2FreeInstance(c);
        }
    }

    /// Issue 18: flutter_speed and divergence_speed depend only on fixed parameters: they are
    /// calculated parameters (FMI 2.0 section 2.2.7: variability fixed or tunable, initial
    /// calculated, no start; listed in InitialUnknowns, not in Outputs). And the model
    /// description declares the min and max that fmi2SetReal enforces.
    #[test]
    fn the_model_description_declares_what_the_fmu_does() {
        let res = FmuResources::new(Design::c1(), Settings::default());
        let xml = model_description(&res, "2026-01-01T00:00:00Z");
        let element = |name: &str| -> String {
            let at = xml
                .find(&format!("name=\"{name}\""))
                .unwrap_or_else(|| panic!("{name} missing"));
            xml[at..at + xml[at..].find("</ScalarVariable>").unwrap()].to_string()
        };
        for name in ["flutter_speed", "divergence_speed"] {
            let e = element(name);
            assert!(e.contains("causality=\"calculatedParameter\""), "{e}");
            assert!(e.contains("variability=\"fixed\""), "{e}");
            assert!(e.contains("initial=\"calculated\""), "{e}");
            assert!(!e.contains("start="), "{e}");
        }
        let vars = variables(&res);
        let index = |name: &str| vars.iter().position(|v| v.name == name).unwrap() + 1;
        let outputs = &xml[xml.find("<Outputs>").unwrap()..xml.find("</Outputs>").unwrap()];
        let initial =
            &xml[xml.find("<InitialUnknowns>").unwrap()..xml.find("</InitialUnknowns>").unwrap()];
        for name in ["flutter_speed", "divergence_speed"] {
            let tag = format!("<Unknown index=\"{}\"", index(name));
            assert!(!outputs.contains(&tag), "{name} listed as an output");
            assert!(initial.contains(&tag), "{name} not an initial unknown");
        }
        assert!(outputs.contains(&format!("<Unknown index=\"{}\"", index("tip_deflection"))));
        let t0 = element("T0_deg");
        assert!(
            t0.contains("min=\"-3.6e2\"") && t0.contains("max=\"3.6e2\""),
            "{t0}"
        );
        assert!(element("airspeed").contains("min=\"0e0\""));
        assert!(element("air_density").contains("min=\""));
        assert!(element("ply1_deg").contains("max=\"3.6e2\""));
        let w0 = element("initial_tip_deflection");
        assert!(
            w0.contains(&format!("max=\"{:e}\"", res.settings.span)),
            "{w0}"
        );

        // Each declared bound is enforced, and a value on it is accepted.
        let c = stepping(None);
        unsafe { fmi2Reset(c) };
        for v in &vars {
            let settable = matches!(v.causality, Causality::Parameter | Causality::Input);
            for (bound, step) in [(v.min, -1.0), (v.max, 1.0)] {
                let Some(b) = bound else { continue };
                assert!(settable, "{} declares a bound but cannot be set", v.name);
                let outside = if b == 0.0 {
                    step * 1e-300
                } else {
                    b + step * b.abs() * 1e-9
                };
                let outside = if b == f64::MIN_POSITIVE { 0.0 } else { outside };
                let status = unsafe { fmi2SetReal(c, &v.vr, 1, &outside) };
                assert_eq!(status, FMI2_ERROR, "{} = {outside} accepted", v.name);
                unsafe { fmi2Reset(c) };
                assert_eq!(
                    unsafe { fmi2SetReal(c, &v.vr, 1, &b) },
                    FMI2_OK,
                    "{} = {b}",
                    v.name
                );
                unsafe { fmi2Reset(c) };
            }
        }
        // The calculated parameters are read like any other variable.
        unsafe {
            assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
            assert!((real(c, VR_FLUTTER) - 31.149).abs() < 0.02);
            // Straight fibres; steered, the C1 optimum's R = s / |T1 - T0| (docs/model.md s. 3).
            assert_eq!(real(c, VR_MIN_RADIUS), f64::INFINITY);
            assert_eq!(fmi2Reset(c), FMI2_OK);
            for (vr, deg) in [(VR_T0, -13.84), (VR_T1, 62.83)] {
                assert_eq!(fmi2SetReal(c, &vr, 1, &deg), FMI2_OK);
            }
            assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
            let want = 0.3048 / 76.67f64.to_radians();
            assert!((real(c, VR_MIN_RADIUS) - want).abs() < 1e-12);
            fmi2FreeInstance(c);
        }
    }
}
