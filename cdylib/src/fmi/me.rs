//! Model Exchange, shared by FMI 2.0 and 3.0: the continuous states x = [q; q'] (the
//! generalised coordinates and velocities of the Ritz basis), their derivatives from the exact
//! linear system (`linear`), their nominal values, time, and the event mode.
//!
//! The model has no events: its right-hand side S(V) x + g(V) w_g is a polynomial in the
//! inputs, continuous however they change, so an input set in continuous-time mode needs no
//! event (FMI 3.0 section 3.1: events are for discontinuities); there are no event indicators,
//! no time events, and fmi2CompletedIntegratorStep / fmi3CompletedIntegratorStep never ask for
//! event mode (completedIntegratorStepNotNeeded / needsCompletedIntegratorStep="false").

use super::instance::{fail, Failure, Instance, Kind, Mode};
use crate::model::{within_state_limit, STATE_LIMIT};
use towsteer_fmi::{sizes, NOMINAL_Q, NOMINAL_QDOT};

/// Where the continuous states and their derivatives may be read.
pub(super) const READ_STATES: [Mode; 5] = [
    Mode::Initialisation,
    Mode::Event,
    Mode::ContinuousTime,
    Mode::Terminated,
    Mode::Error,
];

impl Instance {
    fn model_exchange(&self, func: &str) -> Result<(), Failure> {
        if self.kind == Kind::ModelExchange {
            Ok(())
        } else {
            Err(fail(format!(
                "{func} is a Model Exchange function; this instance is Co-Simulation"
            )))
        }
    }

    /// The number of continuous states 2n (n = N M), checked against the host's `n`.
    pub(super) fn check_state_count(&self, func: &str, n: usize) -> Result<usize, Failure> {
        self.model_exchange(func)?;
        let (_, expected) = sizes(&self.resources);
        if n != expected {
            return Err(fail(format!(
                "{func}: the FMU has {expected} continuous states (q and q_dot, 2 x N M), got \
                 n = {n}"
            )));
        }
        Ok(expected)
    }

    /// fmi2SetTime / fmi3SetTime.
    pub(super) fn set_time(&mut self, func: &str, t: f64) -> Result<(), Failure> {
        self.model_exchange(func)?;
        self.require(func, &[Mode::Event, Mode::ContinuousTime])?;
        if !t.is_finite() {
            return Err(fail(format!("time must be finite, got {t}")));
        }
        self.time = t;
        Ok(())
    }

    /// fmi2SetContinuousStates / fmi3SetContinuousStates.
    pub(super) fn set_states(&mut self, func: &str, x: &[f64]) -> Result<(), Failure> {
        self.check_state_count(func, x.len())?;
        self.require(func, &[Mode::ContinuousTime])?;
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(fail(format!(
                "continuous state {i} must be a finite number, got {v}"
            )));
        }
        if !within_state_limit(x) {
            return Err(fail(format!(
                "a continuous state exceeds {STATE_LIMIT:e} in magnitude (the response \
                 overflows); the states are unchanged"
            )));
        }
        self.x.copy_from_slice(x);
        Ok(())
    }

    /// The continuous states (from the initialisation on, which first builds the model).
    pub(super) fn states(&mut self, func: &str, n: usize) -> Result<Vec<f64>, Failure> {
        self.check_state_count(func, n)?;
        self.require(func, &READ_STATES)?;
        if self.mode == Mode::Initialisation {
            self.prepare()?;
        }
        Ok(self.x.clone())
    }

    /// The derivatives of the continuous states at the current states and inputs.
    pub(super) fn derivatives(&mut self, func: &str, n: usize) -> Result<Vec<f64>, Failure> {
        let x = self.states(func, n)?;
        let (v, w) = (self.model.airspeed, self.model.gust_velocity);
        let d = self.linear()?.derivative(v, w, &x);
        if let Some(bad) = d.iter().find(|v| !v.is_finite()) {
            return Err(fail(format!(
                "the derivative {bad} at V = {v} m/s is not finite (the inputs or the states \
                 overflow a double)"
            )));
        }
        Ok(d)
    }

    /// The nominal values: NOMINAL_Q for q, NOMINAL_QDOT for q' (those the model description
    /// declares; they never change).
    pub(super) fn nominals(&self, func: &str, n: usize) -> Result<Vec<f64>, Failure> {
        let n = self.check_state_count(func, n)?;
        let mut out = vec![NOMINAL_Q; n / 2];
        out.resize(n, NOMINAL_QDOT);
        Ok(out)
    }

    /// No event indicators: `n` must be 0.
    pub(super) fn event_indicators(&self, func: &str, n: usize) -> Result<(), Failure> {
        self.model_exchange(func)?;
        self.require(func, &READ_STATES)?;
        if n != 0 {
            return Err(fail(format!(
                "{func}: the FMU has no event indicators, got n = {n}"
            )));
        }
        Ok(())
    }

    /// Continuous-time mode -> event mode.
    pub(super) fn enter_event_mode(&mut self, func: &str) -> Result<(), Failure> {
        if self.kind != Kind::ModelExchange {
            return Err(fail(format!(
                "{func}: this Co-Simulation FMU has no event mode (hasEventMode=\"false\")"
            )));
        }
        self.require(func, &[Mode::Event, Mode::ContinuousTime])?;
        self.mode = Mode::Event;
        Ok(())
    }

    /// Event mode -> continuous-time mode.
    pub(super) fn enter_continuous_time_mode(&mut self, func: &str) -> Result<(), Failure> {
        self.model_exchange(func)?;
        self.require(func, &[Mode::Event])?;
        self.mode = Mode::ContinuousTime;
        Ok(())
    }

    /// fmi2NewDiscreteStates / fmi3UpdateDiscreteStates: nothing to update, no next event.
    pub(super) fn update_discrete_states(&mut self, func: &str) -> Result<(), Failure> {
        self.model_exchange(func)?;
        self.require(func, &[Mode::Event])?;
        Ok(())
    }

    /// fmi2CompletedIntegratorStep / fmi3CompletedIntegratorStep: never an event.
    pub(super) fn completed_integrator_step(&mut self, func: &str) -> Result<(), Failure> {
        self.model_exchange(func)?;
        self.require(func, &[Mode::ContinuousTime])?;
        Ok(())
    }
}
