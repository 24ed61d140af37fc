//! Flutter and divergence of A q'' + rho V B q' + (rho V^2 C + E) q = 0 (docs/model.md section 6).
//!
//! The algorithm keeps the answer exact while solving few eigenproblems:
//!
//! 1. **Scan** on the Galerkin projection onto the leading K in-vacuo modes (default 8) at
//!    adaptively chosen speeds. Each branch (and each real root) is followed from its
//!    second-order prediction by two-sided Rayleigh-quotient iteration on the quadratic
//!    eigenproblem, which also gives left and right eigenvectors and so dlambda/dV. The step is
//!    trusted only when the eigenvalues found account for the whole spectrum (sum lambda = tr S
//!    and sum lambda^2 = tr S^2 of the 2K x 2K state matrix) and each branch converged to the
//!    eigenvalue its own prediction points at; otherwise all eigenvalues of the state matrix are
//!    computed (`crate::eig`) and matched to the predictions. A step is rejected and shortened
//!    when the matching is ambiguous or the trapezoid consistency of a branch near the boundary is
//!    out of tolerance; tracking alone rejects such a step, without the dense solve. Both errors
//!    are third order in the step, so the next step is sized from the last one's errors.
//! 2. **Candidates**: on each accepted step the margin m(V) = Re lambda + zeta_req |lambda| of each
//!    branch is a cubic Hermite interpolant (values and derivatives at both ends). A sign change
//!    is a crossing candidate; every interior local maximum that comes within a margin of zero is
//!    a hump candidate. Humps are never skipped because they fall between samples.
//! 3. **Confirmation on the full model**: each candidate is lifted to all n modes and its branch
//!    followed by Rayleigh-quotient iteration on the full quadratic eigenproblem; the local
//!    maximum is located by a secant search on dm/dV = 0 and the crossing by safeguarded Newton
//!    iteration on m(V) = 0. The reported speed is a root of the full model to ~1e-10.
//! 4. **Validity of the reduction** (issue 17): at checkpoints of the reduced scan (doubling
//!    speeds, the ceiling, every step with a candidate) every mode left out is estimated to second
//!    order in its coupling and must stay clear of the boundary, and every branch's first-order
//!    truncation shift (a Schur complement on the left-out modes) must be small against its
//!    distance from the boundary or the hump margin. When a check fails the reduced answer is
//!    discarded and the scan is repeated on 2K modes, up to all n, where no truncation is left to
//!    check. docs/model.md section 10 gives the argument and its assumptions.
//!
//! Divergence is the lowest V with det(E + rho V^2 C) = 0, from one eigen solve:
//! mu = eig(-Omega^-1 Ct Omega^-1), V_div = 1 / sqrt(rho max mu) over real positive mu.
//!
//! The code follows these steps, one file each: `qep.rs` (the quadratic eigenproblem on k modes,
//! Rayleigh-quotient iteration, the dense solve of its state matrix), `scan.rs` (the adaptive
//! scan and its step control), `branches.rs` (branch tracking and matching), `hermite.rs` (the
//! margin between two speeds), `truncation.rs` (validity of the reduction), `confirm.rs`
//! (confirmation on the full model), `divergence.rs`, and the full-model summaries
//! `margin.rs` and `sweep.rs`, and the flutter margins of a design `margins.rs`.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::NumericalError;
use crate::linalg;
use crate::system::ModalSystem;

mod branches;
mod confirm;
mod divergence;
mod eigenpair;
pub(crate) mod finite_state;
mod hermite;
mod margin;
mod margins;
mod qep;
mod scan;
pub mod state;
mod sweep;
mod truncation;

pub(crate) use divergence::divergence_from_eigenvalues;
pub use divergence::divergence_speed;
pub use eigenpair::eigenpair_near;
pub use margin::{converged_bound_hz, margin, margin_of_roots, Margin};
pub use margins::{
    hump, FlutterMargins, Hump, SpeedAtDamping, HUMP_MARGIN_WARNING, MARGIN_DAMPING_RATIOS,
};
pub use sweep::{sweep, SweepPoint};

use qep::Workspace;

type C64 = Complex64;

/// |z| without the overflow guard of `norm()` (hypot), which the magnitudes here never need.
#[inline]
fn mag(z: C64) -> f64 {
    (z.re * z.re + z.im * z.im).sqrt()
}
const ZERO: C64 = C64::new(0.0, 0.0);

/// Options of the stability analysis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StabilityOptions {
    /// Analysis ceiling (m/s).
    pub v_max: f64,
    /// Required damping ratio zeta_req (0: the paper's flutter definition).
    pub damping_required: f64,
    /// Modes K of the scanning model (0 or more than n: all modes).
    pub scan_modes: usize,
    /// Damping-ratio margin within which a local maximum of a branch's margin is confirmed on
    /// the full model.
    pub hump_margin: f64,
    /// Largest scan step (m/s).
    pub max_step: f64,
    /// Smallest scan step (m/s); the scan uses the smaller of this and 1e-5 v_max.
    pub min_step: f64,
    /// Relative trapezoid consistency required of each branch on a scan step.
    pub step_tolerance: f64,
}

impl Default for StabilityOptions {
    fn default() -> Self {
        Self {
            v_max: 150.0,
            damping_required: 0.0,
            scan_modes: 8,
            hump_margin: 0.02,
            max_step: 15.0,
            min_step: 1e-3,
            step_tolerance: 2e-3,
        }
    }
}

/// The onset of flutter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlutterPoint {
    /// Flutter speed (m/s).
    pub speed: f64,
    /// Flutter frequency (Hz).
    pub frequency_hz: f64,
    /// Index (from 0, ascending frequency) of the in-vacuo mode the fluttering branch starts from
    /// at V = 0, or `usize::MAX` for a branch born later from real roots.
    pub mode: usize,
}

/// Outcome of a stability analysis. Instabilities above the ceiling are `None`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StabilityResult {
    /// Lowest flutter point below the ceiling.
    pub flutter: Option<FlutterPoint>,
    /// Divergence speed (m/s) below the ceiling.
    pub divergence_speed: Option<f64>,
    /// All natural frequencies (Hz), ascending.
    pub natural_frequencies_hz: Vec<f64>,
    /// The ceiling used (m/s).
    pub v_max: f64,
    /// Speeds at which the scanning model was solved.
    pub scan_speeds: usize,
    /// Set when the reported first instability is in a root that is not converged in M (see
    /// [`UnconvergedInstability`]); the reported speeds are still those of the model at this M.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unconverged: Option<UnconvergedInstability>,
}

/// The reported first instability is in a root that is not converged in M: the Ritz space
/// resolves it poorly, and raising M moves or removes it (issue 17, item 2).
///
/// The decision: the reported flutter and divergence speeds stay those of the model at the
/// chosen M (the first instability of its own S(V), every root), which is the conservative
/// answer; this flag says that the answer is a property of the discretisation rather than of
/// the plate, and [`StabilityResult::warning`] gives the text every interface prints.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UnconvergedInstability {
    /// The reported instability speed (m/s) at M = `terms`.
    pub speed: f64,
    /// Its frequency (Hz).
    pub frequency_hz: f64,
    /// The spanwise terms M of the analysis.
    pub terms: usize,
    /// The spanwise terms of the convergence check.
    pub check_terms: usize,
    /// The first instability speed (m/s) at `check_terms`, `None` when none below the ceiling.
    pub check_speed: Option<f64>,
}

impl StabilityResult {
    /// The warning an interface prints with the result, `None` when there is nothing to warn
    /// about.
    ///
    /// ```
    /// use towsteer_core::{Design, PlateModel, Settings};
    /// let model = PlateModel::new(Settings::default()).unwrap();
    /// assert!(model.analyse(&Design::c1()).unwrap().warning().is_none());
    /// ```
    pub fn warning(&self) -> Option<String> {
        self.unconverged.map(|u| {
            let check = match u.check_speed {
                Some(v) => format!("{v:.2} m/s"),
                None => format!("none below {} m/s", self.v_max),
            };
            format!(
                "warning: the first instability ({:.2} m/s, {:.1} Hz) is in a mode that is not \
                 converged in M: with M = {} it is at {:.2} m/s, with M = {} {check}; the speed \
                 reported is the model's at M = {} (conservative) but depends on the Ritz \
                 discretisation, not only on the plate",
                u.speed, u.frequency_hz, u.terms, u.speed, u.check_terms, u.terms
            )
        })
    }

    /// The instability speed min(flutter, divergence), `None` when both are above the ceiling.
    pub fn instability_speed(&self) -> Option<f64> {
        match (self.flutter.map(|f| f.speed), self.divergence_speed) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
}

/// One eigenpair of the quadratic eigenproblem at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Eigenpair {
    /// Airspeed (m/s).
    pub speed: f64,
    /// Eigenvalue lambda (1/s).
    pub lambda: C64,
    /// dlambda/dV.
    pub dlambda: C64,
    /// Right eigenvector (modal coordinates, unit norm).
    pub x: Vec<C64>,
    /// Left eigenvector (modal coordinates, unit norm).
    pub y: Vec<C64>,
}

impl Eigenpair {
    /// The margin m = Re lambda + zeta |lambda| and its speed derivative.
    fn margin(&self, zeta: f64) -> (f64, f64) {
        let r = mag(self.lambda);
        let dr = if r > 0.0 {
            (self.lambda.conj() * self.dlambda).re / r
        } else {
            0.0
        };
        (self.lambda.re + zeta * r, self.dlambda.re + zeta * dr)
    }

    /// Damping ratio zeta = -Re lambda / |lambda|.
    pub fn damping_ratio(&self) -> f64 {
        -self.lambda.re / mag(self.lambda)
    }

    /// Frequency Im lambda / 2 pi (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.lambda.im / (2.0 * std::f64::consts::PI)
    }
}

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
    })
}

/// The lower of two flutter points (either may be absent).
pub(crate) fn lower(a: Option<FlutterPoint>, b: Option<FlutterPoint>) -> Option<FlutterPoint> {
    match (a, b) {
        (Some(a), Some(b)) => Some(if b.speed < a.speed { b } else { a }),
        (a, b) => a.or(b),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unconverged-mode flag is serialised only when set, and its warning names the speeds
    /// at both M.
    #[test]
    fn unconverged_flag_serialises_and_warns() {
        let mut r = StabilityResult {
            flutter: Some(FlutterPoint {
                speed: 4.8,
                frequency_hz: 2800.0,
                mode: usize::MAX,
            }),
            divergence_speed: None,
            natural_frequencies_hz: vec![1.0],
            v_max: 150.0,
            scan_speeds: 3,
            unconverged: None,
        };
        assert!(r.warning().is_none());
        let plain = serde_json::to_string(&r).unwrap();
        assert!(!plain.contains("unconverged"), "{plain}");
        r.unconverged = Some(UnconvergedInstability {
            speed: 4.8,
            frequency_hz: 2800.0,
            terms: 12,
            check_terms: 16,
            check_speed: None,
        });
        let flagged = serde_json::to_string(&r).unwrap();
        assert!(
            flagged.contains("\"unconverged\":{\"speed\":4.8"),
            "{flagged}"
        );
        let back: StabilityResult = serde_json::from_str(&flagged).unwrap();
        assert_eq!(back, r);
        let w = r.warning().unwrap();
        assert!(w.contains("not converged in M"), "{w}");
        assert!(
            w.contains("M = 12 it is at 4.80 m/s, with M = 16 none below 150 m/s"),
            "{w}"
        );
    }
}
