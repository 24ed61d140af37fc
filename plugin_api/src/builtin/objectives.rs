//! Robustness objectives (paper Eqs. 22-24; docs/model.md section 7).

use crate::export::Params;
use crate::{Objective, PluginError, Sense, StabilitySample};

fn fail(strategy: &str, message: String) -> PluginError {
    PluginError::Strategy {
        strategy: strategy.to_string(),
        message,
    }
}

/// Checks the output length and that every speed is a finite number > 0.
fn check(
    strategy: &str,
    nominal: &StabilitySample,
    samples: &[StabilitySample],
    out: &[f64],
    values: usize,
) -> Result<(), PluginError> {
    if out.len() != values {
        return Err(fail(
            strategy,
            format!(
                "output buffer holds {} values, expected {values}",
                out.len()
            ),
        ));
    }
    let bad = |s: &StabilitySample| !(s.instability_speed.is_finite() && s.instability_speed > 0.0);
    if bad(nominal) {
        return Err(fail(
            strategy,
            format!(
                "nominal instability speed {} is not a finite speed > 0",
                nominal.instability_speed
            ),
        ));
    }
    if let Some(k) = samples.iter().position(bad) {
        return Err(fail(
            strategy,
            format!(
                "sample {k} has instability speed {}, expected a finite speed > 0",
                samples[k].instability_speed
            ),
        ));
    }
    Ok(())
}

/// f_eff (Eq. 22): the sum of the samples' instability speeds in order, divided by N; the
/// nominal speed when there are no samples.
pub fn mean_effective(nominal: &StabilitySample, samples: &[StabilitySample]) -> f64 {
    if samples.is_empty() {
        return nominal.instability_speed;
    }
    let sum: f64 = samples.iter().map(|s| s.instability_speed).sum();
    sum / samples.len() as f64
}

/// J (Eq. 24): the sum over the samples in order of |f_k - f_0| / f_0, divided by N; 0 when
/// there are no samples.
pub fn variation(nominal: &StabilitySample, samples: &[StabilitySample]) -> f64 {
    if samples.is_empty() {
        return 0.0;
    }
    let f0 = nominal.instability_speed;
    let sum: f64 = samples
        .iter()
        .map(|s| (s.instability_speed - f0).abs() / f0)
        .sum();
    sum / samples.len() as f64
}

/// The nominal instability speed.
#[derive(Debug, Clone, Copy, Default)]
pub struct InstabilitySpeed;

impl Objective for InstabilitySpeed {
    fn values(&self) -> Vec<(String, Sense)> {
        vec![("instability_speed".into(), Sense::Maximise)]
    }

    fn evaluate(
        &self,
        nominal: &StabilitySample,
        samples: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        check("instability-speed", nominal, samples, out, 1)?;
        out[0] = nominal.instability_speed;
        Ok(())
    }
}

/// [`mean_effective`], maximised.
#[derive(Debug, Clone, Copy, Default)]
pub struct MeanEffective;

impl Objective for MeanEffective {
    fn values(&self) -> Vec<(String, Sense)> {
        vec![("mean_instability_speed".into(), Sense::Maximise)]
    }

    fn evaluate(
        &self,
        nominal: &StabilitySample,
        samples: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        check("mean-effective", nominal, samples, out, 1)?;
        out[0] = mean_effective(nominal, samples);
        Ok(())
    }
}

/// [`variation`], minimised.
#[derive(Debug, Clone, Copy, Default)]
pub struct Variation;

impl Objective for Variation {
    fn values(&self) -> Vec<(String, Sense)> {
        vec![("variation".into(), Sense::Minimise)]
    }

    fn evaluate(
        &self,
        nominal: &StabilitySample,
        samples: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        check("variation", nominal, samples, out, 1)?;
        out[0] = variation(nominal, samples);
        Ok(())
    }
}

/// The fraction of the samples (the nominal alone when there are none) whose instability
/// speed is at least `required_speed`. A sample with no instability below its ceiling counts
/// as reliable; a required speed above a censored sample's ceiling is an error, since the
/// sample cannot tell.
#[derive(Debug, Clone, Copy)]
pub struct Reliability {
    /// The required instability speed (m/s).
    pub required_speed: f64,
}

impl Objective for Reliability {
    fn values(&self) -> Vec<(String, Sense)> {
        vec![("reliability".into(), Sense::Maximise)]
    }

    fn evaluate(
        &self,
        nominal: &StabilitySample,
        samples: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        check("reliability", nominal, samples, out, 1)?;
        let set = if samples.is_empty() {
            std::slice::from_ref(nominal)
        } else {
            samples
        };
        if let Some(s) = set
            .iter()
            .find(|s| s.censored() && self.required_speed > s.v_max)
        {
            return Err(fail(
                "reliability",
                format!(
                    "required_speed = {} m/s is above the analysis ceiling v_max = {} m/s of a sample without instability; raise v_max",
                    self.required_speed, s.v_max
                ),
            ));
        }
        let ok = set
            .iter()
            .filter(|s| s.instability_speed >= self.required_speed)
            .count();
        out[0] = ok as f64 / set.len() as f64;
        Ok(())
    }
}

/// [`mean_effective`] (maximised) and [`variation`] (minimised).
#[derive(Debug, Clone, Copy, Default)]
pub struct MeanAndVariation;

impl Objective for MeanAndVariation {
    fn values(&self) -> Vec<(String, Sense)> {
        vec![
            ("mean_instability_speed".into(), Sense::Maximise),
            ("variation".into(), Sense::Minimise),
        ]
    }

    fn evaluate(
        &self,
        nominal: &StabilitySample,
        samples: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        check("mean-and-variation", nominal, samples, out, 2)?;
        out[0] = mean_effective(nominal, samples);
        out[1] = variation(nominal, samples);
        Ok(())
    }
}

pub(super) fn create_instability_speed(_: &Params) -> Result<Box<dyn Objective>, String> {
    Ok(Box::new(InstabilitySpeed))
}

pub(super) fn create_mean_effective(_: &Params) -> Result<Box<dyn Objective>, String> {
    Ok(Box::new(MeanEffective))
}

pub(super) fn create_variation(_: &Params) -> Result<Box<dyn Objective>, String> {
    Ok(Box::new(Variation))
}

pub(super) fn create_mean_and_variation(_: &Params) -> Result<Box<dyn Objective>, String> {
    Ok(Box::new(MeanAndVariation))
}

pub(super) fn create_reliability(p: &Params) -> Result<Box<dyn Objective>, String> {
    let required_speed = p.f64("required_speed")?;
    if required_speed <= 0.0 {
        return Err(format!(
            "parameter required_speed={required_speed} must be a speed > 0 in m/s"
        ));
    }
    Ok(Box::new(Reliability { required_speed }))
}
