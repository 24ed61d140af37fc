//! The model behind the opaque handle: settings, design, inputs, the model built from them
//! (rebuilt lazily, once, after any number of changes), the time-response state, and the
//! evaluation of the stability and the outputs.

use towsteer_core::loads::{RootLoad, RootLoads};
use towsteer_core::response::{Discretisation, TimeResponse};
use towsteer_core::structure::laminate::min_steering_radius_of;
use towsteer_core::{
    stability, Aerodynamics, AeroelasticSystem, Design, PlateModel, Settings, StabilityResult,
    UnsteadySystem,
};

use crate::boundary::Failure;
use crate::{TsStability, TsStatus, TS_MAX_MODES};

/// Everything derived from (settings, design, aerodynamic model).
pub(crate) struct Built {
    pub(crate) system: AeroelasticSystem,
    pub(crate) plate: PlateModel,
    /// The time-response model of the quasi-steady state [Omega r; r'], or with the unsteady
    /// model the outputs and maps of the first 2n entries of its state (the in-vacuo modes of
    /// the unsteady system, so that both act on the same coordinates r).
    pub(crate) response: TimeResponse,
    /// The unsteady (finite-state) system, with aero_model 1; its state is
    /// [Omega r; r'; Omega y1; Omega y2] (docs/architecture.md, "The unsteady model from a
    /// shell").
    pub(crate) unsteady: Option<UnsteadySystem>,
    /// The root loads of the quasi-steady model (force summation, docs/model.md section 13).
    pub(crate) loads: Option<RootLoads>,
}

impl Built {
    pub(crate) fn new(settings: &Settings, design: &Design) -> Result<Self, Failure> {
        Self::with_plate(PlateModel::new(settings.clone())?, design)
    }

    /// The model of `design` on the design-independent part `plate`.
    pub(crate) fn with_plate(plate: PlateModel, design: &Design) -> Result<Self, Failure> {
        let system = plate.system(design)?;
        let aero = plate.settings().aero;
        let (modal, unsteady) = match aero {
            Aerodynamics::QuasiSteady => (plate.modal(design)?, None),
            Aerodynamics::Unsteady => {
                let u = plate.unsteady_system(design)?;
                (u.modal().clone(), Some(u))
            }
        };
        let response = TimeResponse::new(&plate, &system, modal)?;
        let loads = match aero {
            Aerodynamics::QuasiSteady => Some(RootLoads::new(&plate, design)?),
            Aerodynamics::Unsteady => None,
        };
        Ok(Self {
            system,
            plate,
            response,
            unsteady,
            loads,
        })
    }

    /// The aerodynamic model this was built with.
    pub(crate) fn aero(&self) -> Aerodynamics {
        self.plate.settings().aero
    }

    /// Dimension of the time-response state: 2n, or 4n with the lag states.
    pub(crate) fn state_dim(&self) -> usize {
        self.aero().state_dim(self.system.dofs())
    }

    /// The exact (zero-order-hold) discretisation of the time-response state at `v` over `dt`.
    /// The unsteady model has no gust input yet: its input column is zero (the step refuses a
    /// gust velocity other than 0).
    pub(crate) fn discretise(&self, v: f64, dt: f64) -> Result<Discretisation, Failure> {
        let numerical = |e: towsteer_core::response::ResponseError| {
            Failure::new(TsStatus::TS_ERR_NUMERICAL, e.to_string())
        };
        match &self.unsteady {
            None => self.response.discretise(v, dt).map_err(numerical),
            Some(u) => {
                let n = u.state_dim();
                Discretisation::zero_order_hold(&u.state_matrix(v), &vec![0.0; n], n, dt)
                    .map_err(numerical)
            }
        }
    }

    /// The physical state of the time-response state `z`: [q; q'], or with the unsteady model
    /// [q; q'; Phi y1; Phi y2] (the lag states in the generalised coordinates q).
    pub(crate) fn to_physical(&self, z: &[f64]) -> Vec<f64> {
        let n = self.system.dofs();
        let mut x = self.response.to_physical(&z[..2 * n]);
        for lag in z[2 * n..].chunks_exact(n) {
            let mut w = lag.to_vec();
            w.resize(2 * n, 0.0);
            x.extend_from_slice(&self.response.to_physical(&w)[..n]);
        }
        x
    }

    /// The time-response state of the physical state `x` (the inverse of
    /// [`Built::to_physical`]).
    pub(crate) fn state_from_physical(&self, x: &[f64]) -> Vec<f64> {
        let n = self.system.dofs();
        let mut z = self.response.from_physical(&x[..2 * n]);
        for lag in x[2 * n..].chunks_exact(n) {
            let mut w = lag.to_vec();
            w.resize(2 * n, 0.0);
            z.extend_from_slice(&self.response.from_physical(&w)[..n]);
        }
        z
    }

    /// The state at rest in the static tip-load shape of tip deflection `w` (the lag states
    /// zero with the unsteady model).
    pub(crate) fn static_tip_state(&self, w: f64) -> Vec<f64> {
        let mut z = self.response.static_tip_state(w);
        z.resize(self.state_dim(), 0.0);
        z
    }

    /// The stability margin at airspeed `v` from the roots of the time-response state matrix:
    /// [`stability::margin`] for the quasi-steady model; for the unsteady model the same
    /// quantities over the 4n roots of its finite-state matrix, with the same converged bound
    /// (the in-vacuo f_{n/2}): a real root counts as converged when |lambda| / 2 pi is below it,
    /// as in [`stability::margin`]. The lag roots are real (-b_j V / b at the start); at V = 0
    /// they are 0, so the growth rates are 0 there.
    pub(crate) fn margin(&self, v: f64) -> Result<stability::Margin, Failure> {
        let Some(u) = &self.unsteady else {
            return stability::margin(self.response.modal(), v)
                .map_err(|e| Failure::new(TsStatus::TS_ERR_NUMERICAL, e.to_string()));
        };
        let dim = u.state_dim();
        let s = u.state_matrix(v);
        if let Some(bad) = s.iter().find(|x| !x.is_finite()) {
            return Err(Failure::new(
                TsStatus::TS_ERR_NUMERICAL,
                format!("the unsteady state matrix at {v} m/s has the entry {bad}"),
            ));
        }
        let eigs = faer::Mat::from_fn(dim, dim, |i, j| s[i * dim + j])
            .eigenvalues()
            .map_err(|e| {
                Failure::new(
                    TsStatus::TS_ERR_NUMERICAL,
                    format!("eigenvalues of the unsteady state matrix at {v} m/s: {e:?}"),
                )
            })?;
        let bound = stability::converged_bound_hz(&u.natural_frequencies_hz());
        Ok(stability::margin_of_roots(
            v,
            bound,
            eigs.iter().map(|l| (l.re, l.im)),
        ))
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
        let n = built.state_dim();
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
            // A new design alone keeps the design-independent part.
            let built = if self.built.plate.settings() == &self.settings {
                Built::with_plate(self.built.plate.clone(), &self.design)?
            } else {
                Built::new(&self.settings, &self.design)?
            };
            self.builds += 1;
            let n = built.state_dim();
            let carried = (n == self.z.len()).then(|| {
                let x = self.built.to_physical(&self.z);
                built.state_from_physical(&x)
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

    /// Stages the aerodynamic model; the model is rebuilt when next needed, and the state
    /// (whose dimension changes) starts again at rest.
    pub(crate) fn stage_aero(&mut self, aero: Aerodynamics) {
        if aero != self.settings.aero {
            self.settings.aero = aero;
            self.stale = true;
        }
    }

    /// Dimension of the state of the current settings and aerodynamic model (2n for the n = N M
    /// generalised coordinates, or 4n with the unsteady model's lag states; built or not).
    pub(crate) fn state_dim(&self) -> usize {
        self.settings.aero.state_dim(self.settings.dofs())
    }

    /// The stability analysis of the current settings and design: flutter, divergence, natural
    /// frequencies and the unconverged-mode flag (computed once per build).
    pub(crate) fn analysis(&mut self) -> Result<&StabilityResult, Failure> {
        self.ensure_built()?;
        if self.analysis.is_none() {
            // The core's `PlateModel::analyse`, so both report the same digits.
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
    ///
    /// With the unsteady model they are the finite-state model's ([`PlateModel::margins`]).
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
            searched_to: r.v_max,
            limited_by_validity: std::os::raw::c_int::from(r.limited_by.is_some()),
        };
        for (slot, f) in out
            .natural_frequencies_hz
            .iter_mut()
            .zip(&r.natural_frequencies_hz)
        {
            *slot = *f;
            out.n_natural_frequencies += 1;
        }
        // The margin at the current airspeed: the converged roots, and every root (of the
        // augmented finite-state matrix with the unsteady model).
        let m = self.built.margin(self.airspeed)?;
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
        if self.settings.aero == Aerodynamics::Unsteady && self.gust_velocity != 0.0 {
            return Err(Failure::invalid(format!(
                "gust_velocity {} m/s is not accepted with aero_model 1 (unsteady): a gust input \
                 for the unsteady model is not provided yet; set gust_velocity to 0 (state left \
                 unchanged)",
                self.gust_velocity
            )));
        }
        let fresh = matches!(&self.disc, Some((v, d)) if *v == self.airspeed && d.dt == dt);
        if !fresh {
            let d = self.built.discretise(self.airspeed, dt)?;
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

    /// The root loads of the current state, airspeed and gust (quasi-steady model): the
    /// accelerations from the state equation z' = S_z(V) z + g(V) w_g, mapped with the state to
    /// the generalised coordinates.
    pub(crate) fn root_loads(&mut self) -> Result<RootLoad, Failure> {
        self.ensure_built()?;
        let b = &self.built;
        let Some(loads) = &b.loads else {
            return Err(Failure::invalid(
                "the root loads are not provided with aero_model 1 (unsteady) yet: the \
                 unsteady strip loads (apparent mass, circulation through the lag states) are \
                 not summed; set aero_model 0",
            ));
        };
        let (v, w) = (self.airspeed, self.gust_velocity);
        let r = &b.response;
        let dim = r.state_dim();
        let s = r.state_matrix(v);
        let g = r.gust_input(v);
        let zdot: Vec<f64> = (0..dim)
            .map(|i| {
                let row = &s[i * dim..(i + 1) * dim];
                row.iter().zip(&self.z).map(|(a, b)| a * b).sum::<f64>() + g[i] * w
            })
            .collect();
        let n = dim / 2;
        let (x, xdot) = (r.to_physical(&self.z), r.to_physical(&zdot));
        Ok(loads.of_motion(v, w, &x[..n], &x[n..], &xdot[n..]))
    }

    pub(crate) fn output(&mut self, name: &str) -> Result<f64, Failure> {
        self.ensure_built()?;
        let r = &self.built.response;
        match name {
            "tip_deflection" => Ok(r.tip_deflection(&self.z)),
            "tip_twist" => Ok(r.tip_twist(&self.z)),
            "root_shear" => Ok(self.root_loads()?.shear),
            "root_bending_moment" => Ok(self.root_loads()?.bending_moment),
            "root_torque" => Ok(self.root_loads()?.torque),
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
                        "unknown output \"{name}\" (known: tip_deflection, tip_twist, \
                         root_shear, root_bending_moment, root_torque, time, \
                         min_steering_radius, unconverged_modes_unstable_below, hump_margin, \
                         hump_speed, hump_frequency_hz, speed_at_damping_0.005, \
                         speed_at_damping_0.01, speed_at_damping_0.03)"
                    ),
                )
            }),
        }
    }
}
