//! The stability analysis of a modal system: divergence, then the flutter search.

use super::divergence;
use super::qep::Workspace;
use super::result::{lower, StabilityOptions, StabilityResult};
use super::scan;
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
    analyse_flutter(sys, opts, divergence_speed, ws)
}

/// [`analyse`] with the divergence speed computed by the caller (by an equivalent but cheaper
/// route that knows the structure of C).
pub(crate) fn analyse_with_divergence(
    sys: &ModalSystem,
    opts: &StabilityOptions,
    divergence_speed: Option<f64>,
) -> Result<StabilityResult, NumericalError> {
    analyse_flutter(sys, opts, divergence_speed, Workspace::new(sys.n))
}

fn analyse_flutter(
    sys: &ModalSystem,
    opts: &StabilityOptions,
    divergence_speed: Option<f64>,
    mut ws: Workspace,
) -> Result<StabilityResult, NumericalError> {
    let zeta = opts.damping_required;
    let at = |zeta: f64, v_max: f64| StabilityOptions {
        damping_required: zeta,
        v_max,
        ..*opts
    };
    let (flutter, scan_speeds) = match scan::flutter(sys, opts, &mut ws) {
        // Under a requirement only a branch's fall to zeta_req from above counts. A branch that
        // never rises above zeta_req before it goes unstable counts at its instability (its
        // damping ratio is 0 < zeta_req there), so the speed never exceeds the one at zeta = 0:
        // the zero-damping search up to the speed found caps it (docs/model.md section 6).
        Ok((flutter, speeds)) if zeta > 0.0 => {
            let top = flutter.map_or(opts.v_max, |f| f.speed.min(opts.v_max));
            let (f0, more) = scan::flutter(sys, &at(0.0, top), &mut ws)?;
            (lower(flutter, f0), speeds + more)
        }
        Ok(found) => found,
        // The search under a requirement failed somewhere below the ceiling. When the plate
        // flutters at zero damping below that, only the speeds up to there matter: the search
        // under the requirement is repeated with that ceiling, and the failure stands only if
        // it recurs there.
        Err(e) if zeta > 0.0 => {
            let Ok((Some(f0), speeds)) = scan::flutter(sys, &at(0.0, opts.v_max), &mut ws) else {
                return Err(e);
            };
            let Ok((flutter, more)) = scan::flutter(sys, &at(zeta, f0.speed), &mut ws) else {
                return Err(e);
            };
            (lower(flutter, Some(f0)), speeds + more)
        }
        Err(e) => return Err(e),
    };
    Ok(StabilityResult {
        flutter,
        divergence_speed,
        natural_frequencies_hz: sys.natural_frequencies_hz(),
        v_max: opts.v_max,
        scan_speeds,
        unconverged: None,
        limited_by: None,
    })
}
