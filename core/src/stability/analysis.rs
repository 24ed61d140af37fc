//! The stability analysis of a modal system: divergence, then the flutter search; and the
//! flutter margins from the branches that search follows.

use super::confirm::Follow;
use super::divergence;
use super::eigenpair::Eigenpair;
use super::margin::converged_bound_hz;
use super::margins::{
    damping, scan_branch, FlutterMargins, Hump, SpeedAtDamping, HUMP_SPEED_FACTOR,
    MARGIN_DAMPING_RATIOS,
};
use super::qep::{Qep, Workspace};
use super::result::{lower, FlutterPoint, StabilityOptions, StabilityResult};
use super::scan::{self, Record, Tracked};
use crate::error::NumericalError;
use crate::linalg;
use crate::system::ModalSystem;

/// Flutter and divergence of a modal system.
///
/// ```
/// use towsteer_core::{Design, PlateModel, Settings, stability};
/// let model = PlateModel::new(Settings::default()).unwrap();
/// let modal = model.system(&Design::c2()).unwrap().modal().unwrap();
/// let r = stability::analyse(&modal, &stability::StabilityOptions::default()).unwrap();
/// assert!((r.flutter.unwrap().speed - 39.470).abs() < 0.02); // docs/model.md section 8
/// assert!(r.divergence_speed.is_none());
/// ```
pub fn analyse(
    sys: &ModalSystem,
    opts: &StabilityOptions,
) -> Result<StabilityResult, NumericalError> {
    // Callers may come straight from faer (see `linalg::clear_upper_vector_state`).
    linalg::clear_upper_vector_state();
    let mut ws = Workspace::new(sys.n);
    let divergence_speed = divergence::divergence(sys, opts.v_max, &mut ws)?;
    analyse_with_divergence(sys, opts, divergence_speed)
}

/// [`analyse`] with the divergence speed computed by the caller (by an equivalent but cheaper
/// route that knows the structure of C).
pub(crate) fn analyse_with_divergence(
    sys: &ModalSystem,
    opts: &StabilityOptions,
    divergence_speed: Option<f64>,
) -> Result<StabilityResult, NumericalError> {
    let mut ws = Workspace::new(sys.n);
    if opts.damping_required == 0.0 {
        let (flutter, scan_speeds) = scan::flutter(sys, &at_zero(opts), &mut ws)?;
        return Ok(result(sys, opts, flutter, divergence_speed, scan_speeds));
    }
    // Under a requirement the branches are followed up to the zero-damping flutter speed, which
    // caps the speed at any requirement, and their falls to the required level located.
    let record = Record {
        divergence: divergence_speed,
        factor: 1.0,
        modes: converged_modes(sys),
    };
    let tracked = scan::search(sys, &at_zero(opts), Some(record), &mut ws)?;
    let found = Found::of(sys, &tracked, &[opts.damping_required], 0.0, &mut ws)?;
    let flutter = lower(found.falls[0], tracked.best);
    Ok(result(sys, opts, flutter, divergence_speed, tracked.speeds))
}

/// The analysis of [`analyse_with_divergence`] and the flutter margins of the design, from one
/// search that follows its branches past the instability speed (docs/model.md section 6,
/// "Flutter margins").
pub(crate) fn analyse_with_margins(
    sys: &ModalSystem,
    opts: &StabilityOptions,
    divergence_speed: Option<f64>,
) -> Result<(StabilityResult, FlutterMargins), NumericalError> {
    let mut ws = Workspace::new(sys.n);
    let zeta = opts.damping_required;
    let record = Record {
        divergence: divergence_speed,
        factor: HUMP_SPEED_FACTOR,
        modes: converged_modes(sys),
    };
    let tracked = scan::search(sys, &at_zero(opts), Some(record), &mut ws)?;
    let mut levels = MARGIN_DAMPING_RATIOS.to_vec();
    if zeta > 0.0 {
        levels.push(zeta);
    }
    let found = Found::of(sys, &tracked, &levels, zeta, &mut ws)?;
    let flutter = if zeta > 0.0 {
        lower(found.falls[levels.len() - 1], tracked.best)
    } else {
        tracked.best
    };
    let r = result(sys, opts, flutter, divergence_speed, tracked.speeds);
    // The zero-damping instability speed over every root caps the speed at any requirement.
    let inst0 = lowest(tracked.best.map(|f| f.speed), divergence_speed);
    let speeds_at_damping = MARGIN_DAMPING_RATIOS
        .iter()
        .zip(&found.falls)
        .map(|(&damping_ratio, fall)| SpeedAtDamping {
            damping_ratio,
            speed: lowest(fall.map(|f| f.speed), inst0),
        })
        .collect();
    // A dip counts below the instability speed, or as the instability itself when its branch
    // recovers before the top of the hump margin's range, min(1.15 V_inst, v_max): the search
    // may follow the branches further (past a divergence speed, up to 1.15 times the flutter
    // speed above it).
    let v_inst = r.instability_speed().unwrap_or(f64::INFINITY);
    let v_top = r
        .instability_speed()
        .map_or(r.v_max, |v| (HUMP_SPEED_FACTOR * v).min(r.v_max));
    let hump = found
        .dips
        .into_iter()
        .filter(|(h, recovers)| {
            h.speed < v_inst
                || (h.speed <= v_top
                    && h.damping_ratio <= zeta
                    && recovers.is_some_and(|v| v <= v_top))
        })
        .map(|(h, _)| h)
        .fold(None, |best: Option<Hump>, h| match best {
            Some(b) if b.damping_ratio <= h.damping_ratio => Some(b),
            _ => Some(h),
        });
    Ok((
        r,
        FlutterMargins {
            speeds_at_damping,
            hump,
        },
    ))
}

/// What the branches of a recording search show, on the converged branches: the first fall to
/// each required level and the dips.
struct Found {
    falls: Vec<Option<FlutterPoint>>,
    dips: Vec<(Hump, Option<f64>)>,
}

impl Found {
    fn of(
        sys: &ModalSystem,
        tracked: &Tracked,
        levels: &[f64],
        zeta_req: f64,
        ws: &mut Workspace,
    ) -> Result<Self, NumericalError> {
        let system = tracked.system.as_ref().unwrap_or(sys);
        let bound = converged_bound_hz(&sys.natural_frequencies_hz());
        let full = Qep::new(system, system.n, 1e-6);
        let mut follow = |v: f64, s: &Eigenpair| full.follow(v, s, ws);
        let follow: &mut Follow = &mut follow;
        let mut falls: Vec<Option<FlutterPoint>> = vec![None; levels.len()];
        let mut dips = Vec::new();
        for b in &tracked.branches {
            let history: Vec<Eigenpair> = b
                .history
                .iter()
                .take_while(|p| p.speed <= tracked.top)
                .cloned()
                .collect();
            let mode = tracked.order.get(b.mode).copied().unwrap_or(usize::MAX);
            let m = scan_branch(&history, levels, zeta_req, follow)?;
            for (slot, fall) in falls.iter_mut().zip(m.falls) {
                let Some(f) = fall.filter(|f| f.frequency_hz <= bound) else {
                    continue;
                };
                if slot.is_none_or(|s| f.speed < s.speed) {
                    *slot = Some(FlutterPoint { mode, ..f });
                }
            }
            for (p, recovers) in m.dips {
                let (z, _) = damping(&p);
                if p.frequency_hz() <= bound {
                    let hump = Hump {
                        damping_ratio: z,
                        speed: p.speed,
                        frequency_hz: p.frequency_hz(),
                        mode,
                    };
                    dips.push((hump, recovers));
                }
            }
        }
        Ok(Self { falls, dips })
    }
}

/// The number of modes in the converged part of the Ritz spectrum ([`converged_bound_hz`]).
fn converged_modes(sys: &ModalSystem) -> usize {
    let f = sys.natural_frequencies_hz();
    let bound = converged_bound_hz(&f);
    f.iter().filter(|&&x| x <= bound).count()
}

/// The lower of two speeds, either of which may be absent.
fn lowest(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// `opts` at zero damping: the searches run there and derive the requirements from the branches.
fn at_zero(opts: &StabilityOptions) -> StabilityOptions {
    StabilityOptions {
        damping_required: 0.0,
        ..*opts
    }
}

fn result(
    sys: &ModalSystem,
    opts: &StabilityOptions,
    flutter: Option<FlutterPoint>,
    divergence_speed: Option<f64>,
    scan_speeds: usize,
) -> StabilityResult {
    StabilityResult {
        flutter,
        divergence_speed,
        natural_frequencies_hz: sys.natural_frequencies_hz(),
        v_max: opts.v_max,
        scan_speeds,
        unconverged: None,
        limited_by: None,
    }
}
