//! The model behind the opaque handle: settings, design, inputs, the model built from them
//! (rebuilt lazily, once, after any number of changes), the time-response state, and the
//! evaluation of the stability and the outputs.

use towsteer_core::laminate::min_steering_radius_of;
use towsteer_core::response::{Discretisation, TimeResponse};
use towsteer_core::{stability, AeroelasticSystem, Design, PlateModel, Settings, StabilityResult};

use crate::boundary::Failure;
use crate::{TsStability, TsStatus, TS_MAX_MODES};

/// Everything derived from (settings, design).
pub(crate) struct Built {
    pub(crate) system: AeroelasticSystem,
    pub(crate) plate: PlateModel,
    pub(crate) response: TimeResponse,
}

impl Built {
    pub(crate) fn new(settings: &Settings, design: &Design) -> Result<Self, Failure> {
        Self::with_plate(PlateModel::new(settings.clone())?, design)
    }

    /// The model of `design` on the design-independent part `plate`.
    pub(crate) fn with_plate(plate: PlateModel, design: &Design) -> Result<Self, Failure> {
        let system = plate.system(design)?;
        let modal = plate.modal(design)?;
        let response = TimeResponse::new(&plate, &system, modal)?;
        Ok(Self {
            system,
            plate,
            response,
        })
    }
}

/// The largest magnitude a state entry may reach (balanced modal coordinates, of the order of
/// m and m/s). Far beyond any motion of a linear plate model, and far enough below the overflow
/// threshold that the physical state and the outputs, sums of such entries times mode-shape
/// values, stay finite: a step or a reset that would exceed it is refused (the fuzzer found
/// `ts_model_reset_tip_deflection(1e308)` giving finite modal entries but an infinite physical
/// state and NaN tip twist).
pub(crate) const STATE_LIMIT: f64 = 1e100;

/// Whether every entry of a state is below [`STATE_LIMIT`] in magnitude (NaN is not).
pub(crate) fn within_state_limit(z: &[f64]) -> bool {
    z.iter().all(|v| v.abs() < STATE_LIMIT)
}

/// An opaque plate model with its design, airspeed, gust input and time-response state.
/// Create it with `ts_model_new`, free it with `ts_model_free`. A model may be moved between
/// threads but not used from two threads at once, not even through the functions that take a
/// `const TsModel *`: those may complete a deferred rebuild (see ts_model_set_parameter).
pub struct TsModel {
    pub(crate) settings: Settings,
    pub(crate) design: Design,
    pub(crate) airspeed: f64,
    pub(crate) gust_velocity: f64,
    /// The model of `settings` and `design` unless `stale`; then the model of the values
    /// before the last changes, the coordinates `z` is in until [`TsModel::ensure_built`].
    pub(crate) built: Built,
    /// `settings` or `design` changed since `built` was built.
    pub(crate) stale: bool,
    /// Number of times a model was built (the lazy rebuild's test and benchmark read it).
    pub(crate) builds: u64,
    /// State in the balanced modal coordinates of [`TimeResponse`].
    pub(crate) z: Vec<f64>,
    pub(crate) scratch: Vec<f64>,
    pub(crate) time: f64,
    /// Discretisation cached for (airspeed, dt).
    pub(crate) disc: Option<(f64, Discretisation)>,
    /// The stability analysis of `built` (`PlateModel::analyse`, with its convergence check in
    /// M), once computed; it does not depend on the airspeed.
    pub(crate) analysis: Option<StabilityResult>,
    /// The flutter margins of `built` (`PlateModel::margins`), once computed.
    pub(crate) margins: Option<stability::FlutterMargins>,
}

impl TsModel {
    pub(crate) fn new() -> Result<Self, Failure> {
        Self::with(Settings::default(), Design::c1())
    }

    /// A model of `settings` and `design` (both valid), at rest, airspeed 0.
    pub(crate) fn with(settings: Settings, design: Design) -> Result<Self, Failure> {
        let built = Built::new(&settings, &design)?;
        let n = built.response.state_dim();
        Ok(Self {
            settings,
            design,
            airspeed: 0.0,
            gust_velocity: 0.0,
            built,
            stale: false,
            builds: 1,
            z: vec![0.0; n],
            scratch: vec![0.0; n],
            time: 0.0,
            disc: None,
            analysis: None,
            margins: None,
        })
    }

    /// Stages validated settings and design; the model is rebuilt once, by the next call that
    /// needs it ([`TsModel::ensure_built`]), however many values change before it.
    pub(crate) fn stage(&mut self, settings: Settings, design: Design) {
        if settings != self.settings || design != self.design {
            self.settings = settings;
            self.design = design;
            self.stale = true;
        }
    }

    /// Builds and commits the model of the current settings and design if they changed since
    /// the last build; on error nothing changes (the values stay staged). The state is carried
    /// over in physical coordinates when its dimension is unchanged, and reset to zero (time 0)
    /// otherwise.
    pub(crate) fn ensure_built(&mut self) -> Result<(), Failure> {
        if self.stale {
            // A new design alone keeps the design-independent part of the model.
            let built = if self.built.plate.settings() == &self.settings {
                Built::with_plate(self.built.plate.clone(), &self.design)?
            } else {
                Built::new(&self.settings, &self.design)?
            };
            self.builds += 1;
            let n = built.response.state_dim();
            let carried = (n == self.z.len()).then(|| {
                let x = self.built.response.to_physical(&self.z);
                built.response.from_physical(&x)
            });
            // A state that the new model cannot hold below the limit starts again at rest.
            self.z = if let Some(z) = carried.filter(|z| within_state_limit(z)) {
                z
            } else {
                self.time = 0.0;
                vec![0.0; n]
            };
            self.scratch = vec![0.0; n];
            self.built = built;
            self.disc = None;
            self.analysis = None;
            self.margins = None;
            self.stale = false;
        }
        Ok(())
    }

    /// Sets the settings and design and builds their model now (the FMU's parameters).
    pub(crate) fn rebuild(&mut self, settings: Settings, design: Design) -> Result<(), Failure> {
        let (old_settings, old_design, old_stale) =
            (self.settings.clone(), self.design.clone(), self.stale);
        self.stage(settings, design);
        if let Err(e) = self.ensure_built() {
            (self.settings, self.design, self.stale) = (old_settings, old_design, old_stale);
            return Err(e);
        }
        Ok(())
    }

    /// Dimension of the state of the current settings (4M, built or not).
    pub(crate) fn state_dim(&self) -> usize {
        2 * 2 * self.settings.terms
    }

    /// The stability analysis of the current settings and design: flutter, divergence, natural
    /// frequencies and the unconverged-mode flag (computed once per build).
    pub(crate) fn analysis(&mut self) -> Result<&StabilityResult, Failure> {
        self.ensure_built()?;
        if self.analysis.is_none() {
            // The same route as the core's `PlateModel::analyse`, so both report the same digits.
            let r = self
                .built
                .plate
                .analyse(&self.design)
                .map_err(|e| match e {
                    towsteer_core::Error::Numerical(e) => {
                        Failure::new(TsStatus::TS_ERR_NUMERICAL, e.to_string())
                    }
                    other => Failure::from(other),
                })?;
            self.analysis = Some(r);
        }
        self.analysis
            .as_ref()
            .ok_or_else(|| Failure::new(TsStatus::TS_ERR_PANIC, "internal: analysis missing"))
    }

    /// The flutter margins of the current settings and design (computed once per build; about
    /// 35 ms on the paper's plate, so only when an output asks for them).
    fn margins(&mut self) -> Result<&stability::FlutterMargins, Failure> {
        if self.margins.is_none() {
            let r = self.analysis()?.clone();
            let m = self
                .built
                .plate
                .margins(&self.design, &r)
                .map_err(|e| Failure::new(TsStatus::TS_ERR_NUMERICAL, e.to_string()))?;
            self.margins = Some(m);
        }
        self.margins
            .as_ref()
            .ok_or_else(|| Failure::new(TsStatus::TS_ERR_PANIC, "internal: margins missing"))
    }

    /// The value of a margin output, `None` when `name` is not one: `hump_margin`,
    /// `hump_speed`, `hump_frequency_hz` (NAN when there is no hump) and
    /// `speed_at_damping_Z` for Z in [`stability::MARGIN_DAMPING_RATIOS`] (+INFINITY when none
    /// below v_max, as `instability_speed`).
    fn margin_output(&mut self, name: &str) -> Result<Option<f64>, Failure> {
        let hump = |m: &stability::FlutterMargins, f: fn(&stability::Hump) -> f64| {
            m.hump.as_ref().map_or(f64::NAN, f)
        };
        let at = name.strip_prefix("speed_at_damping_");
        if !matches!(name, "hump_margin" | "hump_speed" | "hump_frequency_hz") && at.is_none() {
            return Ok(None);
        }
        let m = self.margins()?;
        Ok(match name {
            "hump_margin" => Some(hump(m, |h| h.damping_ratio)),
            "hump_speed" => Some(hump(m, |h| h.speed)),
            "hump_frequency_hz" => Some(hump(m, |h| h.frequency_hz)),
            _ => m
                .speeds_at_damping
                .iter()
                .find(|s| at == Some(s.damping_ratio.to_string().as_str()))
                .map(|s| s.speed.unwrap_or(f64::INFINITY)),
        })
    }

    pub(crate) fn evaluate(&mut self) -> Result<TsStability, Failure> {
        let r = self.analysis()?.clone();
        let inf = f64::INFINITY;
        let mut out = TsStability {
            flutter_speed: r.flutter.map_or(inf, |f| f.speed),
            flutter_frequency_hz: r.flutter.map_or(f64::NAN, |f| f.frequency_hz),
            divergence_speed: r.divergence_speed.unwrap_or(inf),
            instability_speed: r.instability_speed().unwrap_or(inf),
            airspeed: self.airspeed,
            min_damping_ratio: inf,
            max_growth_rate: -inf,
            dominant_frequency_hz: 0.0,
            n_frequencies: 0,
            frequencies_hz: [0.0; TS_MAX_MODES],
            n_natural_frequencies: 0,
            natural_frequencies_hz: [0.0; TS_MAX_MODES],
            min_steering_radius: min_steering_radius_of(&self.design, self.settings.span)
                .unwrap_or(inf),
            converged_below_hz: inf,
            all_roots_min_damping_ratio: inf,
            all_roots_max_growth_rate: -inf,
        };
        for (slot, f) in out
            .natural_frequencies_hz
            .iter_mut()
            .zip(&r.natural_frequencies_hz)
        {
            *slot = *f;
            out.n_natural_frequencies += 1;
        }
        // The margin at the current airspeed: the converged roots, and every root.
        let m = stability::margin(self.built.response.modal(), self.airspeed)
            .map_err(|e| Failure::new(TsStatus::TS_ERR_NUMERICAL, e.to_string()))?;
        out.min_damping_ratio = m.min_damping_ratio;
        out.max_growth_rate = m.max_growth_rate;
        out.dominant_frequency_hz = m.dominant_frequency_hz;
        out.converged_below_hz = m.converged_below_hz;
        out.all_roots_min_damping_ratio = m.all_roots_min_damping_ratio;
        out.all_roots_max_growth_rate = m.all_roots_max_growth_rate;
        for (slot, f) in out.frequencies_hz.iter_mut().zip(&m.frequencies_hz) {
            *slot = *f;
            out.n_frequencies += 1;
        }
        Ok(out)
    }

    pub(crate) fn step(&mut self, dt: f64) -> Result<(), Failure> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Failure::invalid(format!(
                "dt must be positive and finite, got {dt}"
            )));
        }
        self.ensure_built()?;
        let fresh = matches!(&self.disc, Some((v, d)) if *v == self.airspeed && d.dt == dt);
        if !fresh {
            let d = self
                .built
                .response
                .discretise(self.airspeed, dt)
                .map_err(|e| Failure::new(TsStatus::TS_ERR_NUMERICAL, e.to_string()))?;
            self.disc = Some((self.airspeed, d));
        }
        let Some((_, d)) = &self.disc else {
            unreachable!("the discretisation was just cached")
        };
        d.step(&self.z, self.gust_velocity, &mut self.scratch);
        if !within_state_limit(&self.scratch) {
            return Err(Failure::new(
                TsStatus::TS_ERR_NUMERICAL,
                format!(
                    "the response grows beyond {STATE_LIMIT:e} (it overflows) at t = {} s \
                     (V = {} m/s); state left unchanged",
                    self.time + dt,
                    self.airspeed
                ),
            ));
        }
        std::mem::swap(&mut self.z, &mut self.scratch);
        self.time += dt;
        Ok(())
    }

    pub(crate) fn output(&mut self, name: &str) -> Result<f64, Failure> {
        self.ensure_built()?;
        let r = &self.built.response;
        match name {
            "tip_deflection" => Ok(r.tip_deflection(&self.z)),
            "tip_twist" => Ok(r.tip_twist(&self.z)),
            "time" => Ok(self.time),
            "min_steering_radius" => {
                Ok(min_steering_radius_of(&self.design, self.settings.span)
                    .unwrap_or(f64::INFINITY))
            }
            "unconverged_modes_unstable_below" => {
                Ok(self.analysis()?.unconverged.map_or(f64::NAN, |u| u.speed))
            }
            _ => self.margin_output(name)?.ok_or_else(|| {
                Failure::new(
                    TsStatus::TS_ERR_UNKNOWN_NAME,
                    format!(
                        "unknown output \"{name}\" (known: tip_deflection, tip_twist, time, \
                         min_steering_radius, unconverged_modes_unstable_below, hump_margin, \
                         hump_speed, hump_frequency_hz, speed_at_damping_0.005, \
                         speed_at_damping_0.01, speed_at_damping_0.03)"
                    ),
                )
            }),
        }
    }
}
