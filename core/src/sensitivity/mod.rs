//! Design sensitivities: the analytic gradients of the flutter, divergence and instability
//! speeds, of the speed at a required damping ratio, of the hump margin and of the minimum
//! steering radius with respect to the tow angles T0_k and T1_k of every ply
//! (docs/model.md section 14).
//!
//! Only the structural stiffness E depends on the tow angles (the mass depends on the ply count
//! only, the strip aerodynamics on the planform), so every eigenvalue sensitivity is
//! dlambda/dp = -(y^H dE/dp x) / (y^H dT/dlambda x) at a root of
//! T(lambda) = lambda^2 A + lambda rho V B + rho V^2 C + E, with dE/dp from dD/dtheta_k of the
//! laminate (`stiffness.rs`); the speeds follow by the implicit-function theorem on the margin
//! that defines them, the hump margin by the envelope theorem at its dip.
//!
//! A quantity is reported as differentiable only when, to first order, no point where it is
//! not differentiable (a kink or a jump: the critical branch switching, a hump tangency, flutter
//! and divergence exchanging, a knife-edge dip, the steering radius changing plies or path
//! ends) lies within [`TRUST_RADIUS`] degrees of the design in every tow angle; otherwise its
//! gradient is [`NotDifferentiable`] with the reason, never a number.

mod dips;
mod radius;
mod roots;
mod speeds;
mod stiffness;

use std::fmt;

use crate::aero::Aerodynamics;
use crate::error::{Error, SettingsError};
use crate::settings::{limits, within, Design, Settings};
use crate::stability::FlutterPoint;
use crate::PlateModel;

use dips::Extremum;
use roots::{l1, minus, Ctx, Grad};
use stiffness::StiffnessDerivatives;

/// Degrees: a gradient is reported only when no point where the quantity is not differentiable
/// lies within this distance of the design in every tow angle (to first order), so that it
/// describes the quantity over that neighbourhood, not only at the point.
pub const TRUST_RADIUS: f64 = 0.05;

/// The outputs with gradients, by the JSON keys of `towsteer analyse --json` (and
/// `speed_at_damping`, the instability speed at the required damping ratio of the request).
pub const OUTPUTS: [&str; 6] = [
    "flutter_speed",
    "divergence_speed",
    "instability_speed",
    "speed_at_damping",
    "hump_margin",
    "min_steering_radius",
];

/// One output's value and its gradient with respect to the tow angles.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// The value (m/s for the speeds, a damping ratio for the hump margin, m for the radius);
    /// `None` when there is none (no instability below the ceiling, no dip, straight fibres).
    pub value: Option<f64>,
    /// d value / d(T0_k, T1_k) per degree, one pair per half-stack ply; or why there is none.
    pub gradient: Result<Vec<[f64; 2]>, NotDifferentiable>,
    /// d value / d(T0, T1) per degree when every ply follows one shared (T0, T1) pair: the sums
    /// over the plies of `gradient` (defined also where a tie between plies with the same path
    /// makes the per-ply gradient undefined).
    pub shared: Result<[f64; 2], NotDifferentiable>,
}

impl Sensitivity {
    fn new(value: Option<f64>, gradient: Result<Grad, NotDifferentiable>) -> Self {
        let shared = gradient.as_ref().map(|g| sum(g)).map_err(Clone::clone);
        Self {
            value,
            gradient,
            shared,
        }
    }
}

fn sum(g: &[[f64; 2]]) -> [f64; 2] {
    g.iter().fold([0.0, 0.0], |[a, b], [c, d]| [a + c, b + d])
}

/// The gradients of a design ([`PlateModel::gradients`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Gradients {
    /// The required damping ratio of `speed_at_damping`.
    pub damping_ratio: f64,
    /// The flutter speed (at the settings' required damping ratio).
    pub flutter_speed: Sensitivity,
    /// The divergence speed.
    pub divergence_speed: Sensitivity,
    /// The instability speed min(flutter, divergence).
    pub instability_speed: Sensitivity,
    /// The instability speed at the required damping ratio `damping_ratio`.
    pub speed_at_damping: Sensitivity,
    /// The hump margin (the damping ratio of the least dip, docs/model.md section 6).
    pub hump_margin: Sensitivity,
    /// The smallest steering radius of any fibre.
    pub min_steering_radius: Sensitivity,
}

impl Gradients {
    /// The outputs with their JSON keys, in the order of [`OUTPUTS`].
    pub fn outputs(&self) -> [(&'static str, &Sensitivity); 6] {
        [
            (OUTPUTS[0], &self.flutter_speed),
            (OUTPUTS[1], &self.divergence_speed),
            (OUTPUTS[2], &self.instability_speed),
            (OUTPUTS[3], &self.speed_at_damping),
            (OUTPUTS[4], &self.hump_margin),
            (OUTPUTS[5], &self.min_steering_radius),
        ]
    }
}

/// Why a gradient is not given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NotDifferentiable {
    /// There is no such instability below the ceiling.
    #[error("no {what} below v_max = {v_max} m/s")]
    Missing {
        /// "flutter", "divergence", "instability".
        what: &'static str,
        /// The ceiling (m/s).
        v_max: f64,
    },
    /// No branch dips below the instability speed: there is no hump margin.
    #[error("no branch dips below the instability speed: there is no hump margin")]
    NoDip,
    /// Every fibre is straight: the steering radius is infinite.
    #[error("every fibre is straight: the steering radius is infinite")]
    StraightFibres,
    /// A point where the quantity is not differentiable lies near the design.
    #[error(
        "{event}, {distance:.3e} deg from the design to first order (gradients are given only \
         beyond {TRUST_RADIUS} deg)"
    )]
    Near {
        /// What happens there.
        event: Event,
        /// Its distance (degrees, in every tow angle) to first order.
        distance: f64,
        /// The gradient at the design itself when the quantity is differentiable there (the
        /// point is not on the kink, only near it), per ply: it does not describe the quantity
        /// over the neighbourhood, but an optimiser that handles the kink may use it.
        local: Option<Vec<[f64; 2]>>,
    },
    /// The quantity is the output `output` here, which is not differentiable.
    #[error("{output}: {reason}")]
    Through {
        /// The output it is at this design.
        output: &'static str,
        /// Why that one is not differentiable.
        reason: Box<NotDifferentiable>,
    },
    /// A root the gradient needs could not be computed.
    #[error("numerical failure: {what}")]
    Numerical {
        /// What could not be computed.
        what: String,
    },
}

impl NotDifferentiable {
    /// A point near the design where the quantity is not differentiable (no local gradient yet).
    fn near(event: Event, distance: f64) -> Self {
        Self::Near {
            event,
            distance,
            local: None,
        }
    }

    /// This reason with the gradient `g` at the design as its local gradient, when the kink is
    /// not at the design itself.
    fn with_local(self, g: &[[f64; 2]]) -> Self {
        match self {
            Self::Near {
                event,
                distance,
                local: None,
            } if distance > 0.0 => Self::Near {
                event,
                distance,
                local: Some(g.to_vec()),
            },
            other => other,
        }
    }

    /// The gradient at the design itself, when the quantity is differentiable there but not
    /// near it ([`NotDifferentiable::Near`]'s `local`).
    pub fn local(&self) -> Option<&[[f64; 2]]> {
        match self {
            Self::Near { local, .. } => local.as_deref(),
            Self::Through { reason, .. } => reason.local(),
            _ => None,
        }
    }
}

impl Sensitivity {
    /// The gradient at the design itself, per ply: the gradient when differentiable, else the
    /// local one of a kink nearby ([`NotDifferentiable::local`]), `None` when there is none.
    pub fn local(&self) -> Option<Vec<[f64; 2]>> {
        match &self.gradient {
            Ok(g) => Some(g.clone()),
            Err(e) => e.local().map(<[_]>::to_vec),
        }
    }

    /// [`Sensitivity::local`] with respect to a shared (T0, T1) pair.
    pub fn local_shared(&self) -> Option<[f64; 2]> {
        match &self.shared {
            Ok(g) => Some(*g),
            Err(e) => e.local().map(sum),
        }
    }
}

/// A point where an output is not differentiable (see [`NotDifferentiable::Near`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// The critical branch turns back from the boundary: the crossing disappears (a hump
    /// tangency) and the speed jumps.
    Tangent {
        /// The speed (m/s).
        speed: f64,
    },
    /// Another branch reaches the boundary first.
    BranchSwitch {
        /// The speed (m/s).
        speed: f64,
        /// That branch's frequency (Hz).
        frequency_hz: f64,
    },
    /// The speed passes the ceiling.
    Ceiling {
        /// The speed (m/s).
        speed: f64,
        /// The ceiling (m/s).
        v_max: f64,
    },
    /// Flutter and divergence exchange as the instability.
    Exchange {
        /// Flutter speed (m/s).
        flutter: f64,
        /// Divergence speed (m/s).
        divergence: f64,
    },
    /// Two roots of the divergence problem meet (a real pair turning complex, or the reverse).
    DivergenceRoots {
        /// The divergence speed (m/s).
        speed: f64,
        /// The other root's speed (m/s) when it is real.
        other: Option<f64>,
    },
    /// A branch's dip (or, under a requirement, its peak) reaches the damping ratio at which it
    /// would become the instability: the speed jumps there (a knife edge).
    KnifeEdge {
        /// The extremum's speed (m/s).
        speed: f64,
        /// Its frequency (Hz).
        frequency_hz: f64,
        /// Its damping ratio.
        damping_ratio: f64,
        /// The required damping ratio.
        required: f64,
    },
    /// The hump margin's dip flattens out (its minimum meets the neighbouring maximum).
    FlatDip {
        /// The dip's speed (m/s).
        speed: f64,
    },
    /// The hump margin's dip leaves the speeds where it counts.
    DipAtInstability {
        /// The dip's speed (m/s).
        speed: f64,
        /// The instability speed (m/s).
        instability: f64,
    },
    /// Another dip becomes the least.
    DipTie {
        /// The dip's speed (m/s).
        speed: f64,
        /// The other dip's speed (m/s).
        other_speed: f64,
    },
    /// The smallest steering radius passes to another ply.
    PlyTie {
        /// The critical ply (from 0, outer first).
        ply: usize,
        /// The other ply.
        other: usize,
    },
    /// The critical ply's largest |cos theta| passes from one end of its path to the other.
    PathEnds {
        /// The ply (from 0, outer first).
        ply: usize,
    },
}

impl fmt::Display for Event {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Tangent { speed } => write!(
                f,
                "the critical branch turns back from the stability boundary at {speed:.4} m/s \
                 (a hump tangency: the crossing can disappear and the speed jump)"
            ),
            Self::BranchSwitch {
                speed,
                frequency_hz,
            } => write!(
                f,
                "another branch ({frequency_hz:.3} Hz) reaches the boundary first near \
                 {speed:.4} m/s (the critical branch switches)"
            ),
            Self::Ceiling { speed, v_max } => {
                write!(
                    f,
                    "the speed {speed:.4} m/s passes the ceiling v_max = {v_max} m/s"
                )
            }
            Self::Exchange {
                flutter,
                divergence,
            } => write!(
                f,
                "flutter ({flutter:.4} m/s) and divergence ({divergence:.4} m/s) exchange as the \
                 instability"
            ),
            Self::DivergenceRoots { speed, other } => match other {
                Some(o) => write!(
                    f,
                    "two real roots of the divergence problem meet ({speed:.4} and {o:.4} m/s)"
                ),
                None => write!(
                    f,
                    "a complex pair of roots of the divergence problem turns real beside the \
                     critical one ({speed:.4} m/s)"
                ),
            },
            Self::KnifeEdge {
                speed,
                frequency_hz,
                damping_ratio,
                required,
            } => write!(
                f,
                "a branch's damping ratio reaches {damping_ratio:.4e} at {speed:.4} m/s \
                 ({frequency_hz:.3} Hz), next to the required {required}: the speed can jump \
                 there (a knife edge)"
            ),
            Self::FlatDip { speed } => write!(
                f,
                "the dip at {speed:.4} m/s flattens out (its minimum meets the neighbouring \
                 maximum)"
            ),
            Self::DipAtInstability { speed, instability } => write!(
                f,
                "the dip at {speed:.4} m/s meets the instability ({instability:.4} m/s), where \
                 it stops counting"
            ),
            Self::DipTie { speed, other_speed } => write!(
                f,
                "the dip at {other_speed:.4} m/s becomes the least instead of the one at \
                 {speed:.4} m/s"
            ),
            Self::PlyTie { ply, other } => write!(
                f,
                "the smallest steering radius passes from ply {} to ply {}",
                ply + 1,
                other + 1
            ),
            Self::PathEnds { ply } => write!(
                f,
                "ply {}'s tightest turn passes from one end of its path to the other",
                ply + 1
            ),
        }
    }
}

impl PlateModel {
    /// The gradients of a design's flutter, divergence and instability speeds, of its
    /// instability speed at the required damping ratio `damping_ratio`, of its hump margin and
    /// of its minimum steering radius, with respect to T0_k and T1_k of every half-stack ply
    /// (per degree), with the values they belong to: those of [`PlateModel::analyse`],
    /// [`PlateModel::margins`] (the hump margin) and the analysis at `damping_ratio` (the speed
    /// [`PlateModel::margins`] reports at its ratios). Quasi-steady aerodynamics. Derivation:
    /// docs/model.md section 14; an output that is not differentiable near the design (see the
    /// module [`crate::sensitivity`]) carries the reason instead of a gradient.
    ///
    /// Cost: the analysis, the analysis at `damping_ratio`, the hump margin's V-g grid and one
    /// more for the checks of differentiability (about 50 ms at M = 12).
    ///
    /// ```
    /// use towsteer_core::{Design, PlateModel, Settings};
    /// let model = PlateModel::new(Settings::default()).unwrap();
    /// let g = model.gradients(&Design::c1(), 0.01).unwrap();
    /// let dv = g.flutter_speed.shared.clone().unwrap(); // d V_f / d(T0, T1), m/s per degree
    /// assert!((g.flutter_speed.value.unwrap() - 31.149).abs() < 0.01);
    /// assert!(dv[0].is_finite() && dv[1].is_finite());
    /// // Straight C1 has no finite steering radius: no gradient, and the reason says why.
    /// assert!(g.min_steering_radius.gradient.is_err());
    /// ```
    pub fn gradients(&self, design: &Design, damping_ratio: f64) -> Result<Gradients, Error> {
        within("damping_ratio", damping_ratio, limits::DAMPING_REQUIRED)?;
        let s = self.settings().clone();
        if s.aero != Aerodynamics::QuasiSteady {
            return Err(SettingsError::Unsupported {
                what: "design gradients under the unsteady aerodynamics (quasi-steady only)",
            }
            .into());
        }
        let result = self.analyse(design)?;
        let at_zeta = if damping_ratio == s.damping_required {
            result.clone()
        } else {
            PlateModel::new(Settings {
                damping_required: damping_ratio,
                ..s.clone()
            })?
            .analyse(design)?
        };
        let hump = self.hump(design, &result)?;
        let modal = self.modal(design)?;
        let dd = StiffnessDerivatives::new(&s, design);
        let ctx = Ctx {
            sys: &modal,
            dd: &dd,
        };
        let v_max = s.v_max;
        let top = [
            result.instability_speed(),
            result.flutter.map(|f| f.speed),
            at_zeta.instability_speed(),
            at_zeta.flutter.map(|f| f.speed),
        ]
        .into_iter()
        .flatten()
        .fold(0.0, f64::max);
        let v_top = if top > 0.0 {
            (1.15 * top).min(v_max)
        } else {
            v_max
        };
        let mut references = vec![0.0, s.damping_required, damping_ratio];
        references.extend(hump.map(|h| h.damping_ratio));
        let extrema = dips::extrema(&ctx, v_top, &references)?;

        let divergence = match result.divergence_speed {
            Some(v) => speeds::divergence(&ctx, v, v_max),
            None => Err(NotDifferentiable::Missing {
                what: "divergence",
                v_max,
            }),
        };
        let flutter = flutter_of(&ctx, result.flutter, s.damping_required, v_max, &extrema);
        let instability = lowest(
            &ctx,
            (result.flutter.map(|f| f.speed), &flutter),
            (result.divergence_speed, &divergence),
            s.damping_required,
            v_max,
            &extrema,
        );
        let at_zeta_flutter = flutter_of(&ctx, at_zeta.flutter, damping_ratio, v_max, &extrema);
        let speed_at_damping = lowest(
            &ctx,
            (at_zeta.flutter.map(|f| f.speed), &at_zeta_flutter),
            (at_zeta.divergence_speed, &divergence),
            damping_ratio,
            v_max,
            &extrema,
        );
        let hump_margin = match &hump {
            Some(h) => {
                let v_inst = result
                    .instability_speed()
                    .map(|v| (v, instability.as_ref().ok()));
                dips::hump_gradient(&ctx, h, v_inst, s.damping_required, &extrema)
            }
            None => Err(NotDifferentiable::NoDip),
        };
        let radius = radius::min_radius_gradient(design, s.span);
        Ok(Gradients {
            damping_ratio,
            flutter_speed: Sensitivity::new(result.flutter.map(|f| f.speed), flutter),
            divergence_speed: Sensitivity::new(result.divergence_speed, divergence),
            instability_speed: Sensitivity::new(result.instability_speed(), instability),
            speed_at_damping: Sensitivity::new(at_zeta.instability_speed(), speed_at_damping),
            hump_margin: Sensitivity::new(hump.map(|h| h.damping_ratio), hump_margin),
            min_steering_radius: Sensitivity {
                value: radius.value,
                gradient: radius.per_ply,
                shared: radius.shared,
            },
        })
    }
}

/// The gradient of the flutter point `f` of an analysis at required damping ratio `zeta_req`:
/// the crossing's ([`speeds::crossing`]) when no knife edge lies below it.
fn flutter_of(
    ctx: &Ctx,
    f: Option<FlutterPoint>,
    zeta_req: f64,
    v_max: f64,
    extrema: &[Extremum],
) -> Result<Grad, NotDifferentiable> {
    let f = f.ok_or(NotDifferentiable::Missing {
        what: "flutter",
        v_max,
    })?;
    let c = speeds::crossing(ctx, f, zeta_req, v_max)?;
    dips::knife_edges(ctx, c.speed, zeta_req, extrema).map_err(|e| e.with_local(&c.gradient))?;
    Ok(c.gradient)
}

/// The gradient of min(flutter, divergence), each given with its gradient: the lower one's,
/// when the two do not exchange and no knife edge lies below it.
fn lowest(
    ctx: &Ctx,
    flutter: (Option<f64>, &Result<Grad, NotDifferentiable>),
    divergence: (Option<f64>, &Result<Grad, NotDifferentiable>),
    zeta_req: f64,
    v_max: f64,
    extrema: &[Extremum],
) -> Result<Grad, NotDifferentiable> {
    let through = |output: &'static str, g: &Result<Grad, NotDifferentiable>| {
        g.clone().map_err(|reason| NotDifferentiable::Through {
            output,
            reason: Box::new(reason),
        })
    };
    match (flutter.0, divergence.0) {
        (None, None) => Err(NotDifferentiable::Missing {
            what: "instability",
            v_max,
        }),
        (Some(_), None) => through("flutter_speed", flutter.1),
        (None, Some(vd)) => {
            let g = through("divergence_speed", divergence.1)?;
            dips::knife_edges(ctx, vd, zeta_req, extrema).map_err(|e| e.with_local(&g))?;
            Ok(g)
        }
        (Some(vf), Some(vd)) => {
            let (lower, other, v) = if vf <= vd {
                (through("flutter_speed", flutter.1)?, divergence.1, vf)
            } else {
                (through("divergence_speed", divergence.1)?, flutter.1, vd)
            };
            let change = match other {
                Ok(g) => l1(&minus(&lower, g)),
                Err(_) => l1(&lower),
            };
            let distance = (vf - vd).abs() / change.max(1e-300);
            if distance < TRUST_RADIUS {
                let event = Event::Exchange {
                    flutter: vf,
                    divergence: vd,
                };
                return Err(NotDifferentiable::near(event, distance).with_local(&lower));
            }
            dips::knife_edges(ctx, v, zeta_req, extrema).map_err(|e| e.with_local(&lower))?;
            Ok(lower)
        }
    }
}
