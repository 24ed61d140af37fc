//! One FMU instance, for every FMI version and interface type: its parameters, inputs and
//! model, the state machine (`Mode`), the logging through the host's logger, and the reading
//! of the resources at instantiation. The values of the variables are in `values`.

use std::collections::HashMap;
use std::ffi::{c_void, CStr, CString};
use std::path::PathBuf;

use towsteer_core::stability::Margin;
use towsteer_core::{Aerodynamics, Design, Settings};

use super::linear::LinearPlate;
use super::types::*;
use crate::TsModel;
use towsteer_fmi::*;

/// The states of the FMI 2.0 and 3.0 state machines for Co-Simulation and Model Exchange.
/// FMI 3.0 has no separate error state (an error leads to Terminated, FMI 3.0 section 2.3.1);
/// `Error` stands for "terminated by an error" there and allows what Terminated allows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Mode {
    Instantiated,
    Initialisation,
    Step,
    Terminated,
    Error,
    Event,
    ContinuousTime,
}

const MODES: [Mode; 7] = [
    Mode::Instantiated,
    Mode::Initialisation,
    Mode::Step,
    Mode::Terminated,
    Mode::Error,
    Mode::Event,
    Mode::ContinuousTime,
];

impl Mode {
    pub(super) fn name(self) -> &'static str {
        match self {
            Mode::Instantiated => "instantiated",
            Mode::Initialisation => "initialisation mode",
            Mode::Step => "step mode",
            Mode::Terminated => "terminated",
            Mode::Error => "error",
            Mode::Event => "event mode",
            Mode::ContinuousTime => "continuous-time mode",
        }
    }

    pub(super) fn code(self) -> u64 {
        MODES.iter().position(|&m| m == self).unwrap_or(0) as u64
    }

    pub(super) fn from_code(c: u64) -> Option<Self> {
        MODES.get(c as usize).copied()
    }
}

/// The interface type of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    CoSimulation,
    ModelExchange,
}

/// The host's logger of the FMI version the instance was created by.
#[derive(Clone, Copy)]
pub(super) enum Logger {
    None,
    Fmi2(Fmi2CallbackLogger, *mut c_void),
    Fmi3(Fmi3LogMessage, *mut c_void),
}

/// The parameter values (staged until the model is built).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Params {
    pub(super) design: Design,
    pub(super) air_density: f64,
    pub(super) initial_tip_deflection: f64,
}

/// A failed call: its message, and whether the instance enters the error state.
pub(super) struct Failure {
    pub(super) message: String,
    pub(super) enters_error: bool,
}

/// fmi2FreeInstance and fmi3FreeInstance: frees an instance; NULL is a no-op.
///
/// # Safety
/// `instance` is NULL or an instance from fmi2Instantiate or fmi3Instantiate* not yet freed.
pub(super) unsafe fn free(instance: *mut c_void) {
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        if !instance.is_null() {
            drop(Box::from_raw(instance.cast::<Instance>()));
        }
    }));
}

pub(super) fn fail(message: impl Into<String>) -> Failure {
    Failure {
        message: message.into(),
        enters_error: true,
    }
}

/// A function the FMU does not provide: an error status, but the instance is unchanged.
pub(super) fn unsupported(message: impl Into<String>) -> Failure {
    Failure {
        message: message.into(),
        enters_error: false,
    }
}

impl From<crate::boundary::Failure> for Failure {
    fn from(f: crate::boundary::Failure) -> Self {
        fail(f.message)
    }
}

/// `value` if it is finite and within the `min` and `max` that the model description declares
/// for `var`; otherwise the error names the variable, the value and the range.
pub(super) fn checked(var: &Variable, value: f64) -> Result<f64, Failure> {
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

/// The calculated parameters of the stability analysis.
#[derive(Debug, Clone, Copy)]
pub(super) struct Stability {
    /// `flutter_speed` (m/s), +inf when none below v_max.
    pub(super) flutter_speed: f64,
    /// `divergence_speed` (m/s), +inf when none below v_max.
    pub(super) divergence_speed: f64,
    /// `unconverged_modes_unstable_below` (m/s): the flagged instability speed, 0 when not
    /// flagged (an FMI Real is finite; 0 is no airspeed of an instability).
    pub(super) unconverged_below: f64,
}

/// One FMU instance.
pub(super) struct Instance {
    pub(super) name: CString,
    pub(super) version: FmiVersion,
    pub(super) kind: Kind,
    pub(super) logger: Logger,
    /// Debug logging of the category logEvents.
    pub(super) log_events: bool,
    /// Logging of the category logStatusWarning (the unconverged-mode warning).
    pub(super) log_warnings: bool,
    pub(super) mode: Mode,
    pub(super) resources: FmuResources,
    /// The variables the model description declares, and their positions by value reference.
    pub(super) vars: Vec<Variable>,
    pub(super) by_vr: HashMap<ValueReference, usize>,
    pub(super) params: Params,
    /// The parameters `model` was built with.
    pub(super) built: Params,
    pub(super) model: TsModel,
    /// The linear model of the build in the generalised coordinates (quasi-steady
    /// aerodynamics), made on first use.
    pub(super) linear: Option<LinearPlate>,
    /// Model Exchange: the continuous state x = [q; q'] as the host set it.
    pub(super) x: Vec<f64>,
    pub(super) start_time: f64,
    /// The stop time of the experiment, when defined: no Co-Simulation step may end after it.
    pub(super) stop_time: Option<f64>,
    pub(super) time: f64,
    /// The stability outputs of `built`.
    pub(super) stability: Option<Stability>,
    /// Whether the hump-margin warning of the current build has been logged.
    pub(super) hump_warned: bool,
    /// The margin at an airspeed.
    pub(super) margin: Option<Margin>,
    /// What [`Instance::log`] passed to the logger (status, category, message), for the unit
    /// tests, which have no C logger to capture it.
    #[cfg(test)]
    pub(super) logged: std::cell::RefCell<Vec<(i32, String, String)>>,
}

impl Instance {
    pub(super) fn log(&self, status: i32, category: &str, message: &str) {
        #[cfg(test)]
        self.logged
            .borrow_mut()
            .push((status, category.to_string(), message.to_string()));
        emit(self.logger, &self.name, status, category, message);
    }

    pub(super) fn event(&self, message: &str) {
        if self.log_events {
            self.log(FMI2_OK, "logEvents", message);
        }
    }

    /// "fmi2" or "fmi3": the prefix of the functions of this instance's FMI version.
    pub(super) fn prefix(&self) -> &'static str {
        match self.version {
            FmiVersion::Fmi2 => "fmi2",
            FmiVersion::Fmi3 => "fmi3",
        }
    }

    /// The name of the function that restores a saved state in this FMI version.
    fn set_state_function(&self) -> &'static str {
        match self.version {
            FmiVersion::Fmi2 => "fmi2SetFMUstate",
            FmiVersion::Fmi3 => "fmi3SetFMUState",
        }
    }

    pub(super) fn default_params(res: &FmuResources) -> Params {
        Params {
            design: res.design.clone(),
            air_density: res.settings.air_density,
            initial_tip_deflection: res.initial_tip_deflection,
        }
    }

    pub(super) fn new(
        name: CString,
        version: FmiVersion,
        kind: Kind,
        logger: Logger,
        resources: FmuResources,
        log_events: bool,
    ) -> Result<Self, crate::boundary::Failure> {
        let params = Self::default_params(&resources);
        let model = TsModel::with(resources.settings.clone(), resources.design.clone())?;
        let vars = variables(&resources);
        let by_vr = vars.iter().enumerate().map(|(i, v)| (v.vr, i)).collect();
        let mut inst = Self {
            name,
            version,
            kind,
            logger,
            log_events,
            log_warnings: log_events,
            mode: Mode::Instantiated,
            params: params.clone(),
            built: params,
            model,
            linear: None,
            x: Vec::new(),
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            stability: None,
            hump_warned: false,
            margin: None,
            vars,
            by_vr,
            resources,
            #[cfg(test)]
            logged: Default::default(),
        };
        inst.reset_inputs();
        inst.rest_at_initial_deflection();
        Ok(inst)
    }

    pub(super) fn reset_inputs(&mut self) {
        self.model.airspeed = self.resources.airspeed;
        self.model.gust_velocity = 0.0;
    }

    pub(super) fn rest_at_initial_deflection(&mut self) {
        self.model.z = self
            .model
            .built
            .static_tip_state(self.params.initial_tip_deflection);
        self.model.time = 0.0;
        self.time = self.start_time;
        if self.kind == Kind::ModelExchange {
            self.x = self.model.built.to_physical(&self.model.z);
        }
    }

    /// Builds the model of the staged parameters if they changed; before the end of the
    /// initialisation the plate is also put at rest at the initial tip deflection.
    pub(super) fn prepare(&mut self) -> Result<(), Failure> {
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
            self.linear = None;
            self.hump_warned = false;
        }
        if matches!(self.mode, Mode::Instantiated | Mode::Initialisation) {
            self.rest_at_initial_deflection();
        }
        Ok(())
    }

    /// The linear model of the current build (quasi-steady aerodynamics only).
    pub(super) fn linear(&mut self) -> Result<&LinearPlate, Failure> {
        if self.linear.is_none() {
            if self.resources.aero() != Aerodynamics::QuasiSteady {
                return Err(fail(
                    "internal: the generalised-coordinate model is that of the quasi-steady \
                     aerodynamics",
                ));
            }
            let b = &self.model.built;
            let l = LinearPlate::new(&b.plate, &b.system, &self.model.design)
                .map_err(|e| fail(format!("the linear model cannot be built: {e}")))?;
            self.linear = Some(l);
        }
        self.linear
            .as_ref()
            .ok_or_else(|| fail("internal: linear model missing"))
    }

    /// fmi2Terminate and fmi3Terminate (`func`): step, event or continuous-time mode ->
    /// terminated.
    pub(super) fn terminate(&mut self, func: &str) -> Result<(), Failure> {
        self.require(func, &[Mode::Step, Mode::Event, Mode::ContinuousTime])?;
        self.mode = Mode::Terminated;
        self.event(&format!("terminated at t = {} s", self.time));
        Ok(())
    }

    /// fmi2Reset and fmi3Reset: any state -> instantiated, with the parameters and inputs at
    /// their start values.
    pub(super) fn reset(&mut self) -> Result<(), Failure> {
        self.mode = Mode::Instantiated;
        self.params = Instance::default_params(&self.resources);
        self.start_time = 0.0;
        self.stop_time = None;
        self.reset_inputs();
        self.prepare()?;
        self.event("reset");
        Ok(())
    }

    pub(super) fn require(&self, func: &str, allowed: &[Mode]) -> Result<(), Failure> {
        if allowed.contains(&self.mode) {
            return Ok(());
        }
        let names: Vec<&str> = allowed.iter().map(|m| m.name()).collect();
        let p = self.prefix();
        let hint = match self.mode {
            Mode::Instantiated => {
                format!("; call {p}EnterInitializationMode and {p}ExitInitializationMode first")
            }
            Mode::Error => format!(
                "; call {p}Reset or {} to recover",
                self.set_state_function()
            ),
            _ => String::new(),
        };
        Err(fail(format!(
            "{func} is not allowed in the state {} (allowed in: {}){hint}",
            self.mode.name(),
            names.join(", ")
        )))
    }

    /// The value references of this FMU as ranges, for the message of an unknown one.
    fn declared(&self) -> String {
        let mut vrs: Vec<u32> = self.vars.iter().map(|v| v.vr).collect();
        vrs.sort_unstable();
        let mut parts: Vec<String> = Vec::new();
        let mut i = 0;
        while i < vrs.len() {
            let mut j = i;
            while j + 1 < vrs.len() && vrs[j + 1] == vrs[j] + 1 {
                j += 1;
            }
            parts.push(if j == i {
                vrs[i].to_string()
            } else {
                format!("{}..={}", vrs[i], vrs[j])
            });
            i = j + 1;
        }
        parts.join(", ")
    }

    pub(super) fn unknown(&self, vr: ValueReference) -> Failure {
        let unsteady = if self.resources.aero() == Aerodynamics::Unsteady {
            " (an FMU of the unsteady model declares no gust input and no root loads)"
        } else {
            ""
        };
        fail(format!(
            "unknown value reference {vr} (this FMU has the value references {}{unsteady})",
            self.declared()
        ))
    }

    pub(super) fn variable(&self, vr: ValueReference) -> Result<&Variable, Failure> {
        self.by_vr
            .get(&vr)
            .map(|&i| &self.vars[i])
            .ok_or_else(|| self.unknown(vr))
    }

    /// The stability outputs of the parameters' model: the analysis of the C API
    /// (`PlateModel::analyse`, with its convergence check in M), run once per build. When the
    /// first instability is in a mode not converged in M, its warning is logged (status
    /// Warning, category logStatusWarning) if that logging is on.
    pub(super) fn stability(&mut self) -> Result<Stability, Failure> {
        if let Some(s) = self.stability {
            return Ok(s);
        }
        let r = self
            .model
            .analysis()
            .map_err(|e| fail(format!("stability analysis failed: {}", e.message)))?;
        let s = Stability {
            flutter_speed: r.flutter.map_or(f64::INFINITY, |f| f.speed),
            divergence_speed: r.divergence_speed.unwrap_or(f64::INFINITY),
            unconverged_below: r.unconverged.map_or(0.0, |u| u.speed),
        };
        let warning = r.warning();
        self.stability = Some(s);
        if let Some(w) = warning.filter(|_| self.log_warnings) {
            self.log(FMI2_WARNING, "logStatusWarning", &w);
        }
        Ok(s)
    }

    /// A hump output of the C API (`hump_margin`, `hump_speed`), `none` when there is no hump
    /// (an FMI Real is finite); the hump-margin warning is logged (status Warning, category
    /// logStatusWarning) once per build when that logging is on.
    pub(super) fn hump(&mut self, name: &str, none: f64) -> Result<f64, Failure> {
        let v = self.model.output(name)?;
        let margin = self.model.output("hump_margin")?;
        let threshold = towsteer_core::stability::HUMP_MARGIN_WARNING;
        if self.log_warnings && !self.hump_warned && margin < threshold {
            self.hump_warned = true;
            let w = format!(
                "warning: hump margin {margin:.2e} below {threshold} (MIL-A-8870C, g = 0.03) at \
                 {:.2} m/s: the instability speed is sensitive to damping",
                self.model.output("hump_speed")?
            );
            self.log(FMI2_WARNING, "logStatusWarning", &w);
        }
        Ok(if v.is_nan() { none } else { v })
    }

    pub(super) fn margin(&mut self) -> Result<&Margin, Failure> {
        let v = self.model.airspeed;
        if self.margin.as_ref().is_none_or(|m| m.speed != v) {
            let m = self
                .model
                .built
                .margin(v)
                .map_err(|e| fail(format!("eigenvalues at {v} m/s failed: {}", e.message)))?;
            self.margin = Some(m);
        }
        self.margin
            .as_ref()
            .ok_or_else(|| fail("internal: margin missing"))
    }

    /// Advances a Co-Simulation instance by `h` from `current` (the end of the last step).
    pub(super) fn do_step(&mut self, current: f64, h: f64) -> Result<(), Failure> {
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
                     {stop} s of the experiment"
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

    /// The physical state [q; q'] (quasi-steady): the host's state in Model Exchange, the
    /// stepped modal state mapped back in Co-Simulation.
    pub(super) fn physical_state(&self) -> Vec<f64> {
        match self.kind {
            Kind::ModelExchange => self.x.clone(),
            Kind::CoSimulation => self.model.built.to_physical(&self.model.z),
        }
    }
}

/// Passes a message to the host's logger, if any: FMI 2.0's variadic logger with the format
/// "%s" and the message as its one argument, or FMI 3.0's logMessage.
pub(super) fn emit(logger: Logger, instance: &CStr, status: i32, category: &str, message: &str) {
    let category = CString::new(category).unwrap_or_default();
    let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
    match logger {
        Logger::None => {}
        // SAFETY: the host's logger takes a printf format and its arguments: "%s" and one
        // string.
        Logger::Fmi2(f, env) => unsafe {
            f(
                env,
                instance.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        },
        // SAFETY: logMessage(instanceEnvironment, status, category, message), strings valid for
        // the call.
        Logger::Fmi3(f, env) => unsafe { f(env, status, category.as_ptr(), message.as_ptr()) },
    }
}

/// The local path of a `file:` URI (file:///a/b, file://localhost/a/b or file:/a/b), with
/// percent escapes decoded.
pub(super) fn file_uri_path(uri: &str) -> Result<PathBuf, String> {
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

/// Reads and checks the resources in `dir` and the GUID (FMI 3.0: the instantiation token)
/// `guid_given`; `token` names that argument in messages.
pub(super) fn load_resources_in(
    dir: &std::path::Path,
    guid_given: &str,
    token: &str,
) -> Result<FmuResources, String> {
    let path = dir.join(RESOURCE_FILE);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let expected = guid(&text);
    if guid_given != expected {
        return Err(format!(
            "{token} \"{guid_given}\" does not match the GUID \"{expected}\" of {} and this \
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

/// Reads and checks the resources and the GUID for fmi2Instantiate.
pub(super) fn load_resources(location: &str, guid_given: &str) -> Result<FmuResources, String> {
    load_resources_in(&file_uri_path(location)?, guid_given, "fmuGUID")
}

/// Whether the FMU of `res` declares the interface `kind` in FMI `version`; otherwise the
/// message that says what it declares.
pub(super) fn check_interface(
    res: &FmuResources,
    version: FmiVersion,
    kind: Kind,
) -> Result<(), String> {
    let i = &res.interfaces;
    let declared = match kind {
        Kind::CoSimulation => i.co_simulation,
        Kind::ModelExchange => i.model_exchange,
    };
    if i.fmi_version == version && declared {
        return Ok(());
    }
    let mut kinds = Vec::new();
    if i.co_simulation {
        kinds.push("Co-Simulation");
    }
    if i.model_exchange {
        kinds.push("Model Exchange");
    }
    let wanted = match kind {
        Kind::CoSimulation => "Co-Simulation",
        Kind::ModelExchange => "Model Exchange",
    };
    let v = |v: FmiVersion| match v {
        FmiVersion::Fmi2 => "FMI 2.0",
        FmiVersion::Fmi3 => "FMI 3.0",
    };
    Err(format!(
        "this FMU was exported for {} {} only, not {} {wanted} (towsteer export-fmu --fmi \
         --kind chooses)",
        v(i.fmi_version),
        kinds.join(" and "),
        v(version),
    ))
}
