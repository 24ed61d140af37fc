//! The report of one design's analysis, field for field that of `towsteer analyse --json`, which
//! the command-line tool prints and the Python package returns.

use serde::Serialize;
use towsteer_core::stability::{FlutterMargins, Hump, SpeedAtDamping, ValidityLimit};
use towsteer_core::structure::laminate::{min_steering_radius_of, steering_radii};
use towsteer_core::{Aerodynamics, Design, Settings, StabilityResult};

/// The report of one design's analysis.
#[derive(Debug, Clone, Serialize)]
pub struct AnalysisReport {
    /// The half stack (degrees).
    pub layup: Vec<f64>,
    /// Tow angle at the root (degrees).
    pub t0: f64,
    /// Tow angle at the tip (degrees).
    pub t1: f64,
    /// Per-ply tow angles, for the designs that have them (the command line cannot give such
    /// designs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ply_tow: Option<Vec<[f64; 2]>>,
    /// Ritz terms M.
    pub terms: usize,
    /// The chordwise terms N; absent for the chordwise-rigid plate (N = 2, the default).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub chord_terms: Option<usize>,
    /// The requested ceiling of the search (m/s).
    pub v_max: f64,
    /// m/s, null when none below v_max.
    pub flutter_speed: Option<f64>,
    /// The flutter frequency (Hz).
    pub flutter_frequency_hz: Option<f64>,
    /// m/s, null when none below v_max.
    pub divergence_speed: Option<f64>,
    /// The lower of the two (m/s).
    pub instability_speed: Option<f64>,
    /// The eight lowest in-vacuo frequencies (Hz).
    pub natural_frequencies_hz: Vec<f64>,
    /// Smallest radius of curvature of any fibre (m); null for straight fibres (infinite).
    pub min_steering_radius: Option<f64>,
    /// The smallest radius of each half-stack ply, outer first (m; null when straight).
    pub steering_radii: Vec<Option<f64>>,
    /// Present when the first instability is in a mode not converged in M (docs/model.md,
    /// "Unconverged modes"): the reported speed, which is the model's at this M.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unconverged_modes_unstable_below: Option<f64>,
    /// The text printed with such a result.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warning: Option<String>,
    /// Present when the search stopped at the validity limit of the aerodynamics, below
    /// `v_max`, with no instability below it: the speed (m/s) up to which the design is proven
    /// stable (docs/model.md, "Validity limits").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stable_to: Option<f64>,
    /// Present when the search stopped at the validity limit of the aerodynamics: where, the
    /// `v_max` asked for, and why.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limited_by: Option<ValidityLimit>,
    /// The warning printed with a result that is stable up to the validity limit.
    #[serde(skip)]
    pub validity_warning: Option<String>,
    /// The flutter margins (of the chosen aerodynamic model); absent without margins.
    #[serde(flatten)]
    pub margins: Option<MarginReport>,
    /// `unsteady` under the unsteady model; absent for the default quasi-steady model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aero_model: Option<Aerodynamics>,
}

/// The flutter margins of a report (docs/model.md section 6, "Flutter margins").
#[derive(Debug, Clone, Serialize)]
pub struct MarginReport {
    /// The instability speed at required damping ratios 0.005, 0.01, 0.03.
    pub speeds_at_damping: Vec<SpeedAtDamping>,
    /// The least damping ratio of a branch dip below the instability speed, with its speed,
    /// frequency and branch; null when none.
    pub hump_margin: Option<Hump>,
    /// Present when the hump margin is below 0.015 (MIL-A-8870C, g = 0.03): the text printed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hump_margin_warning: Option<String>,
}

impl AnalysisReport {
    /// The report of `design`'s analysis `r` under `settings` and `aero`, with its margins when
    /// given.
    pub fn new(
        design: &Design,
        settings: &Settings,
        aero: Aerodynamics,
        r: &StabilityResult,
        margins: Option<&FlutterMargins>,
    ) -> Self {
        Self {
            layup: design.layup.clone(),
            t0: design.t0,
            t1: design.t1,
            ply_tow: design.ply_tow.clone(),
            terms: settings.terms,
            chord_terms: (settings.chord_terms != 2).then_some(settings.chord_terms),
            v_max: settings.v_max,
            flutter_speed: r.flutter.map(|f| f.speed),
            flutter_frequency_hz: r.flutter.map(|f| f.frequency_hz),
            divergence_speed: r.divergence_speed,
            instability_speed: r.instability_speed(),
            natural_frequencies_hz: r.natural_frequencies_hz.iter().take(8).copied().collect(),
            min_steering_radius: min_steering_radius_of(design, settings.span),
            steering_radii: steering_radii(design, settings.span)
                .into_iter()
                .map(|r| r.is_finite().then_some(r))
                .collect(),
            unconverged_modes_unstable_below: r.unconverged.map(|u| u.speed),
            warning: r.warning(),
            stable_to: r.limited_by.as_ref().and(r.stable_to()),
            limited_by: r.limited_by.clone(),
            validity_warning: r.validity_warning(),
            margins: margins.map(|m| MarginReport {
                speeds_at_damping: m.speeds_at_damping.clone(),
                hump_margin: m.hump,
                hump_margin_warning: m.warning(),
            }),
            aero_model: (aero != Aerodynamics::QuasiSteady).then_some(aero),
        }
    }

    /// The warnings of the report: the unconverged-mode one, the validity limit's, then the
    /// hump margin's, each once.
    pub fn warnings(&self) -> impl Iterator<Item = &String> {
        let hump = self
            .margins
            .as_ref()
            .and_then(|m| m.hump_margin_warning.as_ref());
        self.warning
            .iter()
            .chain(self.validity_warning.iter())
            .chain(hump)
    }

    /// The speed the search ran to: `v_max`, or the validity limit when that is lower.
    pub fn searched_to(&self) -> f64 {
        self.limited_by.as_ref().map_or(self.v_max, |l| l.speed)
    }
}
