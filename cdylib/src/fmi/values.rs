//! The values of the variables, by what they are ([`Quantity`]), for every FMI version and
//! interface type: reading (scalars and the FMI 3.0 arrays) and setting (parameters and
//! inputs), with their checks.

use towsteer_core::structure::laminate::min_steering_radius_of;

use super::instance::{checked, fail, Failure, Instance, Kind, Mode, Params};
use super::linear::{grid, mode_shapes};
use towsteer_fmi::*;

impl Instance {
    /// Appends the values of `v` to `out`: all its elements, or for an FMI 2.0 element of a
    /// vector quantity that one.
    pub(super) fn read(&mut self, index: usize, out: &mut Vec<f64>) -> Result<(), Failure> {
        let v = &self.vars[index];
        let (quantity, element, len) = (v.quantity, v.element, v.len());
        let start = out.len();
        let p = &self.params;
        let one = |out: &mut Vec<f64>, x: f64| out.push(x);
        match quantity {
            Quantity::AeroModel => one(out, 1.0),
            Quantity::T0 => one(out, p.design.t0),
            Quantity::T1 => one(out, p.design.t1),
            Quantity::Ply(k) => one(out, p.design.layup[k]),
            Quantity::AirDensity => one(out, p.air_density),
            Quantity::InitialTipDeflection => one(out, p.initial_tip_deflection),
            Quantity::Airspeed => one(out, self.model.airspeed),
            Quantity::Gust => one(out, self.model.gust_velocity),
            Quantity::Time => one(out, self.time),
            Quantity::TipDeflection | Quantity::TipTwist => {
                let deflection = quantity == Quantity::TipDeflection;
                let value = match self.kind {
                    Kind::CoSimulation => self.model.output(if deflection {
                        "tip_deflection"
                    } else {
                        "tip_twist"
                    })?,
                    Kind::ModelExchange => {
                        let x = self.x.clone();
                        let (w, t) = self.linear()?.tip(&x);
                        if deflection {
                            w
                        } else {
                            t
                        }
                    }
                };
                one(out, value);
            }
            Quantity::RootShear | Quantity::RootBendingMoment | Quantity::RootTorque => {
                let k = match quantity {
                    Quantity::RootShear => 0,
                    Quantity::RootBendingMoment => 1,
                    _ => 2,
                };
                let value = match self.kind {
                    // The C API's root loads of the stepped state.
                    Kind::CoSimulation => {
                        let r = self.model.root_loads()?;
                        [r.shear, r.bending_moment, r.torque][k]
                    }
                    Kind::ModelExchange => {
                        let x = self.x.clone();
                        let (speed, gust) = (self.model.airspeed, self.model.gust_velocity);
                        self.linear()?.root_loads(speed, gust, &x)[k]
                    }
                };
                one(out, value);
            }
            Quantity::Flutter => one(out, self.stability()?.flutter_speed),
            Quantity::Divergence => one(out, self.stability()?.divergence_speed),
            Quantity::Unconverged => one(out, self.stability()?.unconverged_below),
            Quantity::MinDamping => one(out, self.margin()?.min_damping_ratio),
            Quantity::MaxGrowth => one(out, self.margin()?.max_growth_rate),
            Quantity::AllMinDamping => one(out, self.margin()?.all_roots_min_damping_ratio),
            Quantity::AllMaxGrowth => one(out, self.margin()?.all_roots_max_growth_rate),
            Quantity::HumpMargin => one(out, self.hump("hump_margin", 1.0)?),
            Quantity::HumpSpeed => one(out, self.hump("hump_speed", 0.0)?),
            Quantity::SpeedAtDamping(k) => {
                let at = ["0.005", "0.01", "0.03"][k];
                one(out, self.model.output(&format!("speed_at_damping_{at}"))?)
            }
            Quantity::MinRadius => one(
                out,
                min_steering_radius_of(&p.design, self.resources.settings.span)
                    .unwrap_or(f64::INFINITY),
            ),
            Quantity::StateMatrix => {
                let speed = self.model.airspeed;
                match &self.model.built.unsteady {
                    Some(u) => out.extend(u.state_matrix(speed)),
                    None => out.extend(self.linear()?.state_matrix(speed)),
                }
            }
            Quantity::InputMatrix => {
                let speed = self.model.airspeed;
                out.extend(self.linear()?.input_matrix(speed, false));
            }
            Quantity::NaturalFrequencies => {
                out.extend(self.model.built.response.modal().natural_frequencies_hz())
            }
            Quantity::ModeShapes => out.extend(mode_shapes(
                self.model.built.response.modal(),
                self.resources.settings.terms,
                self.resources.settings.chord_terms,
            )),
            Quantity::GridX | Quantity::GridY => {
                let s = &self.resources.settings;
                let (gx, gy) = grid(s.span, s.chord);
                out.extend(if quantity == Quantity::GridX { gx } else { gy });
            }
            Quantity::Q | Quantity::QDot => {
                let x = self.physical_state();
                let n = x.len() / 2;
                let part = if quantity == Quantity::Q {
                    &x[..n]
                } else {
                    &x[n..]
                };
                out.extend_from_slice(part);
            }
            Quantity::DerQ | Quantity::DerQDot => {
                let x = self.physical_state();
                let (speed, gust) = (self.model.airspeed, self.model.gust_velocity);
                let d = self.linear()?.derivative(speed, gust, &x);
                let n = d.len() / 2;
                out.extend_from_slice(if quantity == Quantity::DerQ {
                    &d[..n]
                } else {
                    &d[n..]
                });
            }
        }
        if let Some(i) = element {
            let value = out[start + i];
            out.truncate(start);
            out.push(value);
        }
        let expected = if element.is_some() { 1 } else { len };
        if out.len() - start != expected {
            return Err(fail(format!(
                "internal: {} has {} values, its declaration {expected}",
                self.vars[index].name,
                out.len() - start
            )));
        }
        Ok(())
    }

    /// The values of the variables `vrs`, concatenated (FMI 3.0 serialisation, FMI 2.0 one
    /// each). Reads are allowed from the initialisation on, which first builds the model of the
    /// parameters set.
    pub(super) fn read_all(&mut self, vrs: &[ValueReference]) -> Result<Vec<f64>, Failure> {
        if self.mode == Mode::Initialisation {
            self.prepare()?;
        }
        let mut out = Vec::new();
        for &vr in vrs {
            let index = *self.by_vr.get(&vr).ok_or_else(|| self.unknown(vr))?;
            self.read(index, &mut out)?;
        }
        Ok(out)
    }

    /// Checks and stages one value; `params` is the candidate set, committed by the caller.
    pub(super) fn set_value(
        &self,
        vr: ValueReference,
        value: f64,
        params: &mut Params,
        inputs: &mut (f64, f64),
    ) -> Result<(), Failure> {
        let var = self.variable(vr)?;
        let name = &var.name;
        let p = self.prefix();
        match var.causality {
            Causality::Output | Causality::CalculatedParameter | Causality::Independent => {
                return Err(fail(format!(
                    "{name} (value reference {vr}) is calculated by the FMU and cannot be set"
                )))
            }
            Causality::Local => {
                return Err(fail(format!(
                    "{name} (value reference {vr}) is a continuous state or derivative: set the \
                     states with {p}SetContinuousStates"
                )))
            }
            Causality::Parameter
                if !matches!(self.mode, Mode::Instantiated | Mode::Initialisation) =>
            {
                return Err(fail(format!(
                    "{name} (value reference {vr}) is a fixed parameter: set it before \
                     {p}ExitInitializationMode (the state is {})",
                    self.mode.name()
                )))
            }
            _ => {}
        }
        if var.element.is_some() || !var.dims.is_empty() {
            return Err(fail(format!("internal: {name} is not a settable scalar")));
        }
        let value = checked(var, value)?;
        match var.quantity {
            Quantity::T0 => params.design.t0 = value,
            Quantity::T1 => params.design.t1 = value,
            Quantity::AirDensity => params.air_density = value,
            Quantity::InitialTipDeflection => params.initial_tip_deflection = value,
            Quantity::Airspeed => inputs.0 = value,
            Quantity::Gust => inputs.1 = value,
            Quantity::Ply(k) => params.design.layup[k] = value,
            _ => return Err(fail(format!("internal: {name} cannot be set"))),
        }
        Ok(())
    }

    /// Sets the values of `vrs` (all scalars); every value must be finite and in range; on
    /// error none is set.
    pub(super) fn write_all(
        &mut self,
        vrs: &[ValueReference],
        values: &[f64],
    ) -> Result<(), Failure> {
        let mut params = self.params.clone();
        let mut inputs = (self.model.airspeed, self.model.gust_velocity);
        for (r, v) in vrs.iter().zip(values) {
            self.set_value(*r, *v, &mut params, &mut inputs)?;
        }
        self.params = params;
        (self.model.airspeed, self.model.gust_velocity) = inputs;
        Ok(())
    }
}
