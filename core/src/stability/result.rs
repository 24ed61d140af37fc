//! What a stability analysis is asked ([`StabilityOptions`]) and what it answers
//! ([`StabilityResult`]).

use serde::{Deserialize, Serialize};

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
    /// Set when the search stopped below the requested ceiling, at the validity limit of the
    /// aerodynamics ([`ValidityLimit`]): `v_max` is then that limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limited_by: Option<ValidityLimit>,
}

/// The search stopped below the requested ceiling because the aerodynamic model is not trusted
/// beyond this speed (`crate::aero::Aerodynamics::validity_speed`): the answer holds up to
/// [`ValidityLimit::speed`], and says nothing above it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidityLimit {
    /// Where the search stopped (m/s): the model's validity limit for this design.
    pub speed: f64,
    /// The ceiling that was asked for (m/s).
    pub requested_v_max: f64,
    /// Why the model is not trusted above `speed`.
    pub reason: String,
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
    /// The chordwise terms N of the analysis (left out of the serialised form when 2, the
    /// chordwise-rigid plate, whose check changes M only).
    #[serde(default = "rigid_chord", skip_serializing_if = "is_rigid_chord")]
    pub chord_terms: usize,
    /// The chordwise terms of the convergence check (N + 2 with chordwise bending).
    #[serde(default = "rigid_chord", skip_serializing_if = "is_rigid_chord")]
    pub check_chord_terms: usize,
}

fn rigid_chord() -> usize {
    2
}

fn is_rigid_chord(n: &usize) -> bool {
    *n == 2
}

impl UnconvergedInstability {
    /// The discretisation of the analysis ("M = 12") and of the check, in words: with chordwise
    /// bending, the chordwise terms too ("M = 12, N = 8").
    fn discretisations(&self) -> (String, String) {
        if self.chord_terms == 2 && self.check_chord_terms == 2 {
            (
                format!("M = {}", self.terms),
                format!("M = {}", self.check_terms),
            )
        } else {
            (
                format!("M = {}, N = {}", self.terms, self.chord_terms),
                format!("M = {}, N = {}", self.check_terms, self.check_chord_terms),
            )
        }
    }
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
            let (at, other) = u.discretisations();
            format!(
                "warning: the first instability ({:.2} m/s, {:.1} Hz) is in a mode that is not \
                 converged in M: with {at} it is at {:.2} m/s, with {other} {check}; the speed \
                 reported is the model's at {at} (conservative) but depends on the Ritz \
                 discretisation, not only on the plate",
                u.speed, u.frequency_hz, u.speed
            )
        })
    }

    /// The speed up to which the design is proven stable when no instability was found below
    /// the ceiling searched (`v_max`, the validity limit when [`StabilityResult::limited_by`]
    /// is set); `None` when there is an instability.
    pub fn stable_to(&self) -> Option<f64> {
        self.instability_speed().is_none().then_some(self.v_max)
    }

    /// The warning an interface prints when the search stopped at the validity limit of the
    /// aerodynamics with no instability below it, `None` otherwise.
    pub fn validity_warning(&self) -> Option<String> {
        let limit = self.limited_by.as_ref()?;
        self.stable_to().map(|v| {
            format!(
                "warning: stable up to {} m/s, the validity limit of the model for this design \
                 (below the requested v_max {} m/s): {}",
                crate::error::Sig(v),
                crate::error::Sig(limit.requested_v_max),
                limit.reason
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
            limited_by: None,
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
            chord_terms: 2,
            check_chord_terms: 2,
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
