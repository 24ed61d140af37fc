//! One FMU instance: its parameters, inputs and model, the FMI 2.0 co-simulation state machine
//! (`Mode`), the logging through the host's logger, and the reading of the resources at
//! fmi2Instantiate.

use std::ffi::{c_void, CStr, CString};
use std::path::PathBuf;

use towsteer_core::stability::{self, Margin};
use towsteer_core::structure::laminate::min_steering_radius_of;
use towsteer_core::{Aerodynamics, Design, Settings};

use super::types::*;
use crate::TsModel;
use towsteer_fmi::*;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Mode {
    Instantiated,
    Initialisation,
    Step,
    Terminated,
    Error,
}

impl Mode {
    pub(super) fn name(self) -> &'static str {
        match self {
            Mode::Instantiated => "instantiated",
            Mode::Initialisation => "initialisation mode",
            Mode::Step => "step mode",
            Mode::Terminated => "terminated",
            Mode::Error => "error",
        }
    }

    pub(super) fn code(self) -> u64 {
        self as u64
    }

    pub(super) fn from_code(c: u64) -> Option<Self> {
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

pub(super) fn fail(message: impl Into<String>) -> Failure {
    Failure {
        message: message.into(),
        enters_error: true,
    }
}

/// A function the FMU does not provide: fmi2Error, but the instance is unchanged.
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
    pub(super) logger: Option<Fmi2CallbackLogger>,
    pub(super) environment: *mut c_void,
    /// Debug logging of the category logEvents.
    pub(super) log_events: bool,
    /// Logging of the category logStatusWarning (the unconverged-mode warning).
    pub(super) log_warnings: bool,
    pub(super) mode: Mode,
    pub(super) resources: FmuResources,
    pub(super) params: Params,
    /// The parameters `model` was built with.
    pub(super) built: Params,
    pub(super) model: TsModel,
    pub(super) start_time: f64,
    /// The stopTime of fmi2SetupExperiment, when defined: no step may end after it.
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
    pub(super) logged: std::cell::RefCell<Vec<(Fmi2Status, String, String)>>,
}

impl Instance {
    pub(super) fn log(&self, status: Fmi2Status, category: &str, message: &str) {
        #[cfg(test)]
        self.logged
            .borrow_mut()
            .push((status, category.to_string(), message.to_string()));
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

    pub(super) fn event(&self, message: &str) {
        if self.log_events {
            self.log(FMI2_OK, "logEvents", message);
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
        callbacks: &Fmi2CallbackFunctions,
        resources: FmuResources,
        log_events: bool,
    ) -> Result<Self, crate::boundary::Failure> {
        let params = Self::default_params(&resources);
        let model = TsModel::with(resources.settings.clone(), resources.design.clone())?;
        let mut inst = Self {
            name,
            logger: callbacks.logger,
            environment: callbacks.component_environment,
            log_events,
            log_warnings: log_events,
            mode: Mode::Instantiated,
            params: params.clone(),
            built: params,
            model,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            stability: None,
            hump_warned: false,
            margin: None,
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
            self.hump_warned = false;
        }
        if matches!(self.mode, Mode::Instantiated | Mode::Initialisation) {
            self.rest_at_initial_deflection();
        }
        Ok(())
    }

    pub(super) fn require(&self, func: &str, allowed: &[Mode]) -> Result<(), Failure> {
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

    pub(super) fn unknown(&self, vr: Fmi2ValueReference) -> Failure {
        let n = self.resources.design.layup.len() as u32;
        let below: String = if self.resources.aero() == Aerodynamics::QuasiSteady {
            format!("0..={VR_LAST}")
        } else {
            let mut vrs: Vec<u32> = variables(&self.resources)
                .iter()
                .map(|v| v.vr)
                .filter(|&v| v < VR_PLY0)
                .collect();
            vrs.sort_unstable();
            let list: Vec<String> = vrs.iter().map(u32::to_string).collect();
            format!(
                "{} (an FMU of the unsteady model declares no gust input and no flutter \
                 margins)",
                list.join(", ")
            )
        };
        fail(format!(
            "unknown value reference {vr} (this FMU has the Real variables {below} \
             and the plies {VR_PLY0}..={})",
            VR_PLY0 + n - 1
        ))
    }

    pub(super) fn variable(&self, vr: Fmi2ValueReference) -> Result<Variable, Failure> {
        variables(&self.resources)
            .into_iter()
            .find(|v| v.vr == vr)
            .ok_or_else(|| self.unknown(vr))
    }

    /// The stability outputs of the parameters' model: the analysis of the C API
    /// (`PlateModel::analyse`, with its convergence check in M), run once per build. When the
    /// first instability is in a mode not converged in M, its warning is logged (status
    /// fmi2Warning, category logStatusWarning) if that logging is on.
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
    /// (an FMI Real is finite); the hump-margin warning is logged (status fmi2Warning, category
    /// logStatusWarning) once per build when that logging is on.
    fn hump(&mut self, name: &str, none: f64) -> Result<f64, Failure> {
        let v = self.model.output(name)?;
        let margin = self.model.output("hump_margin")?;
        if self.log_warnings && !self.hump_warned && margin < stability::HUMP_MARGIN_WARNING {
            self.hump_warned = true;
            let w = format!(
                "warning: hump margin {margin:.2e} below {} (MIL-A-8870C, g = 0.03) at {:.2} m/s: \
                 the instability speed is sensitive to damping",
                stability::HUMP_MARGIN_WARNING,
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

    pub(super) fn get_real(&mut self, vr: Fmi2ValueReference) -> Result<f64, Failure> {
        let unsteady = self.resources.aero() == Aerodynamics::Unsteady;
        if unsteady && VR_NOT_UNSTEADY.contains(&vr) || !unsteady && vr == VR_AERO_MODEL {
            return Err(self.unknown(vr));
        }
        let p = &self.params;
        Ok(match vr {
            VR_AERO_MODEL => 1.0,
            VR_T0 => p.design.t0,
            VR_T1 => p.design.t1,
            VR_AIR_DENSITY => p.air_density,
            VR_W0 => p.initial_tip_deflection,
            VR_AIRSPEED => self.model.airspeed,
            VR_GUST => self.model.gust_velocity,
            VR_TIP_DEFLECTION => self.model.output("tip_deflection")?,
            VR_TIP_TWIST => self.model.output("tip_twist")?,
            VR_FLUTTER => self.stability()?.flutter_speed,
            VR_DIVERGENCE => self.stability()?.divergence_speed,
            VR_UNCONVERGED => self.stability()?.unconverged_below,
            VR_MIN_DAMPING => self.margin()?.min_damping_ratio,
            VR_MAX_GROWTH => self.margin()?.max_growth_rate,
            VR_ALL_MIN_DAMPING => self.margin()?.all_roots_min_damping_ratio,
            VR_ALL_MAX_GROWTH => self.margin()?.all_roots_max_growth_rate,
            VR_HUMP_MARGIN => self.hump("hump_margin", 1.0)?,
            VR_HUMP_SPEED => self.hump("hump_speed", 0.0)?,
            _ if VR_SPEEDS_AT_DAMPING.contains(&vr) => {
                let at = ["0.005", "0.01", "0.03"][(vr - VR_SPEEDS_AT_DAMPING[0]) as usize];
                self.model.output(&format!("speed_at_damping_{at}"))?
            }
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
    pub(super) fn set_real(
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
}

pub(super) fn emit(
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

/// Reads and checks the resources and the GUID for fmi2Instantiate.
pub(super) fn load_resources(location: &str, guid_given: &str) -> Result<FmuResources, String> {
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
