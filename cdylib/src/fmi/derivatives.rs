//! Directional derivatives of a Model Exchange instance (fmi2GetDirectionalDerivative,
//! fmi3GetDirectionalDerivative): the sensitivities of the state derivatives and the continuous
//! outputs to a seed on the continuous states and the inputs, from the exact linear system of
//! `linear` (no finite differences).

use super::instance::{fail, unsupported, Failure, Instance, Kind, Mode};
use super::linear::margin_derivatives;
use towsteer_fmi::*;

impl Instance {
    /// The sensitivity, serialised as the unknowns are (FMI 3.0; FMI 2.0: one value each), of
    /// `unknowns` to the `seed` on `knowns` (serialised as they are) at the current state and
    /// inputs.
    pub(super) fn directional_derivative(
        &mut self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        seed: &[f64],
    ) -> Result<Vec<f64>, Failure> {
        self.directional_available()?;
        self.directional(unknowns, knowns, seed)
    }

    /// Whether directional derivatives are available: Model Exchange, from event mode on; an
    /// unsupported call otherwise (the state unchanged).
    pub(super) fn directional_available(&self) -> Result<(), Failure> {
        let p = self.prefix();
        if self.kind != Kind::ModelExchange {
            let flag = match self.version {
                FmiVersion::Fmi2 => "providesDirectionalDerivative",
                FmiVersion::Fmi3 => "providesDirectionalDerivatives",
            };
            return Err(unsupported(format!(
                "not provided by this FMU for Co-Simulation ({flag}=\"false\" in its \
                 CoSimulation element; the Model Exchange interface provides them)"
            )));
        }
        if !matches!(
            self.mode,
            Mode::Event | Mode::ContinuousTime | Mode::Terminated | Mode::Error
        ) {
            return Err(unsupported(format!(
                "directional derivatives are provided in event and continuous-time mode (of \
                 the state derivatives and the continuous outputs with respect to the states \
                 and the inputs), not in the state {}; call {p}ExitInitializationMode first",
                self.mode.name()
            )));
        }
        Ok(())
    }

    fn directional(
        &mut self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        seed: &[f64],
    ) -> Result<Vec<f64>, Failure> {
        let (n, _) = sizes(&self.resources);
        let mut dx = vec![0.0; 2 * n];
        let (mut dv, mut dw) = (0.0, 0.0);
        let mut at = 0;
        for &vr in knowns {
            let v = self.variable(vr)?.clone();
            let len = if v.element.is_some() { 1 } else { v.len() };
            let part = seed.get(at..at + len).ok_or_else(|| {
                fail(format!(
                    "the seed has {} values but the knowns have at least {}",
                    seed.len(),
                    at + len
                ))
            })?;
            at += len;
            let offset = match v.quantity {
                Quantity::Q => 0,
                Quantity::QDot => n,
                Quantity::Airspeed => {
                    dv += part[0];
                    continue;
                }
                Quantity::Gust => {
                    dw += part[0];
                    continue;
                }
                _ => {
                    return Err(fail(format!(
                        "{} (value reference {vr}) is not a known of the model equations: the \
                         knowns are the continuous states (q, q_dot) and the inputs airspeed \
                         and gust_velocity",
                        v.name
                    )))
                }
            };
            match v.element {
                Some(i) => dx[offset + i] += part[0],
                None => {
                    for (d, s) in dx[offset..offset + n].iter_mut().zip(part) {
                        *d += s;
                    }
                }
            }
        }
        if at != seed.len() {
            return Err(fail(format!(
                "the seed has {} values but the knowns have {at}",
                seed.len()
            )));
        }
        let (speed, gust) = (self.model.airspeed, self.model.gust_velocity);
        let x = self.x.clone();
        let mut margins: Option<[f64; 4]> = None;
        let mut out = Vec::new();
        for &vr in unknowns {
            let v = self.variable(vr)?.clone();
            let lin = self.linear()?;
            let start = out.len();
            match v.quantity {
                Quantity::DerQ | Quantity::DerQDot => {
                    let d = lin.derivative_sensitivity(speed, gust, &x, &dx, dv, dw);
                    let half = if v.quantity == Quantity::DerQ {
                        &d[..n]
                    } else {
                        &d[n..]
                    };
                    match v.element {
                        Some(i) => out.push(half[i]),
                        None => out.extend_from_slice(half),
                    }
                }
                Quantity::TipDeflection | Quantity::TipTwist => {
                    let (w, t) = lin.tip_rows();
                    let row = if v.quantity == Quantity::TipDeflection {
                        w
                    } else {
                        t
                    };
                    out.push(row.iter().zip(&dx).map(|(a, b)| a * b).sum());
                }
                Quantity::RootShear | Quantity::RootBendingMoment | Quantity::RootTorque => {
                    let k = match v.quantity {
                        Quantity::RootShear => 0,
                        Quantity::RootBendingMoment => 1,
                        _ => 2,
                    };
                    let (row, by_gust, by_airspeed) = &lin.root_load_jacobian(speed, gust, &x)[k];
                    let by_state: f64 = row.iter().zip(&dx).map(|(a, b)| a * b).sum();
                    out.push(by_state + by_gust * dw + by_airspeed * dv);
                }
                Quantity::StateMatrix => out.extend(
                    lin.state_matrix_by_airspeed(speed)
                        .into_iter()
                        .map(|s| s * dv),
                ),
                Quantity::InputMatrix => {
                    out.extend(lin.input_matrix(speed, true).into_iter().map(|g| g * dv))
                }
                Quantity::MinDamping
                | Quantity::MaxGrowth
                | Quantity::AllMinDamping
                | Quantity::AllMaxGrowth => {
                    let k = match v.quantity {
                        Quantity::MinDamping => 0,
                        Quantity::MaxGrowth => 1,
                        Quantity::AllMinDamping => 2,
                        _ => 3,
                    };
                    if dv == 0.0 {
                        out.push(0.0);
                    } else {
                        if margins.is_none() {
                            let modal = self.model.built.response.modal();
                            margins = Some(margin_derivatives(modal, speed).map_err(fail)?);
                        }
                        out.push(margins.map_or(0.0, |m| m[k]) * dv);
                    }
                }
                _ => {
                    return Err(fail(format!(
                        "{} (value reference {vr}) is not an unknown of the model equations: \
                         the unknowns are the state derivatives (der(q), der(q_dot)) and the \
                         continuous outputs",
                        v.name
                    )))
                }
            }
            let expected = if v.element.is_some() { 1 } else { v.len() };
            if out.len() - start != expected {
                return Err(fail(format!(
                    "internal: {} gave {} values",
                    v.name,
                    out.len() - start
                )));
            }
        }
        Ok(out)
    }
}
