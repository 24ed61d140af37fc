//! The study of `towsteer lp-optimise`: the optimum of the lamination-parameter relaxation (a
//! local optimum, climbed from the direct optimum's lamination parameters, of the plate whose
//! D(x) is interpolated linearly between K stations: an estimate of what tow steering reaches,
//! not a bound: with few stations the interpolation cannot follow a tow path, and the relaxation's
//! optimum can lie below the direct one), the fibre angles retrieved from it (one shared T0/T1
//! pair, and one pair per ply) with their true speeds, and the direct T0/T1 optimum by
//! differential evolution ([`towsteer_optim::study::OptimumStudy`]), whose tow path is the
//! relaxation's starting point.

use serde::{Deserialize, Serialize};
use towsteer_core::structure::laminate::min_steering_radius_of;
use towsteer_core::{Design, PlateModel};
use towsteer_optim::problem::MinRadius;
use towsteer_optim::study::{Context, Margins, OptimumReport, OptimumStudy, Search, ACTIVE};
use towsteer_optim::DeOptions;

use crate::error::LpError;
use crate::optimise::{maximise_instability_speed_observed, ContinuousOptimum, ScpOptions};
use crate::retrieve::{retrieve_ply_tow_angles_within, retrieve_tow_angles_within, Retrieved};
use crate::stations::StationModel;

/// The continuous optimum of a laminate's lamination parameters at K spanwise stations, and
/// the fibre angles that realise it best.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LpStudy {
    /// Half stack (degrees, outer ply first).
    pub layup: Vec<f64>,
    /// Spanwise stations K (at least 2) carrying lamination parameters.
    pub stations: usize,
    /// Differential evolution of the direct T0/T1 optimum (the paper's budget by default).
    pub de: DeOptions,
    /// The sequential convex programme.
    pub scp: ScpOptions,
    /// Smallest admissible steering radius of any fibre (m; none: no bound), kept by the
    /// direct optimum (feasibility-first) and by both retrievals (projected). The relaxation
    /// ignores it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_radius: Option<f64>,
}

impl LpStudy {
    /// The study of `layup` with `stations` stations and default options.
    pub fn new(layup: Vec<f64>, stations: usize) -> Self {
        Self {
            layup,
            stations,
            de: DeOptions::default(),
            scp: ScpOptions::default(),
            min_radius: None,
        }
    }

    /// Runs the study. The direct optimum goes through the context's evaluator; the station
    /// model and the retrieval use a plate model of the evaluator's settings.
    pub fn run(&self, ctx: &Context<'_>) -> Result<LpReport, LpError> {
        let layup = &self.layup;
        let base = Design::new(layup.clone(), 0.0, 0.0);
        base.validate().map_err(towsteer_core::Error::from)?;
        if self.stations < 2 {
            return Err(LpError::Option {
                name: "stations",
                expected: "a whole number of at least 2 (root and tip)",
                value: self.stations as f64,
            });
        }
        let plate = PlateModel::new(ctx.evaluator.settings().clone())?;
        let bound = self
            .min_radius
            .map(|r| MinRadius::new(r, plate.settings().span))
            .transpose()?;
        let direct = OptimumStudy {
            de: self.de,
            search: Search {
                min_radius: self.min_radius,
                ..Search::default()
            },
            ..OptimumStudy::new(base)
        }
        .run(ctx)?;
        let st = StationModel::new(&plate, layup, self.stations)?;
        // The relaxation starts from the best tow path, so its optimum is never below that path's
        // lamination parameters interpolated between the stations (`start_speed`).
        let start = st.sample(&Design::new(layup.clone(), direct.t0, direct.t1));
        let opt = maximise_instability_speed_observed(&st, &start, &self.scp, ctx.progress)?;
        let lp: Vec<_> = opt
            .stations
            .iter()
            .map(|z| crate::region::from_array(*z))
            .collect();
        let back = retrieve_tow_angles_within(&plate, &st, layup, &lp, bound)?;
        let per_ply = retrieve_ply_tow_angles_within(&plate, &st, layup, &lp, bound)?;
        let margins = ctx.margins(&[back.design(), per_ply.design()])?;
        Ok(LpReport::new(
            &st,
            opt,
            (back, per_ply),
            margins,
            direct,
            bound,
        ))
    }
}

/// The lamination parameters of one station.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Station {
    /// Spanwise position x / span.
    pub xi: f64,
    /// Bending lamination parameter zeta9.
    pub zeta9: f64,
    /// zeta10.
    pub zeta10: f64,
    /// zeta11.
    pub zeta11: f64,
    /// zeta12.
    pub zeta12: f64,
}

/// The optimum of the relaxation: a local optimum, an estimate (not a bound).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Continuous {
    /// Instability speed (m/s).
    pub instability_speed: f64,
    /// Instability speed (m/s) of the starting point: the direct optimum's lamination
    /// parameters at the stations, interpolated between them.
    #[serde(default)]
    pub start_speed: f64,
    /// Flutter speed (m/s) or null.
    pub flutter_speed: Option<f64>,
    /// Divergence speed (m/s) or null.
    pub divergence_speed: Option<f64>,
    /// Per station, root to tip.
    pub lamination_parameters: Vec<Station>,
    /// Subproblems solved.
    pub iterations: usize,
    /// Why the iteration stopped.
    pub stop: String,
}

/// The fibre angles retrieved from the continuous optimum, one T0/T1 pair for every ply.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RetrievedReport {
    /// Half stack (degrees).
    pub layup: Vec<f64>,
    /// Root tow angle (degrees).
    pub t0: f64,
    /// Tip tow angle (degrees).
    pub t1: f64,
    /// Its true instability speed (m/s).
    pub instability_speed: f64,
    /// Flutter speed (m/s) or null.
    pub flutter_speed: Option<f64>,
    /// Divergence speed (m/s) or null.
    pub divergence_speed: Option<f64>,
    /// Root-mean-square lamination-parameter mismatch.
    pub rms_mismatch: f64,
    /// Smallest fibre radius of curvature (m), null when straight.
    pub min_steering_radius: Option<f64>,
    /// Whether the design lies on the steering-radius bound (within 1 %); absent without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_radius_active: Option<bool>,
    /// Its flutter margins (`speeds_at_damping`, `hump_margin`, `hump_margin_warning`).
    #[serde(flatten)]
    pub margins: Margins,
}

/// The fibre angles retrieved per ply.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerPlyReport {
    /// Half stack (degrees).
    pub layup: Vec<f64>,
    /// [T0_k, T1_k] of each ply (degrees).
    pub ply_tow: Vec<[f64; 2]>,
    /// Its true instability speed (m/s).
    pub instability_speed: f64,
    /// Flutter speed (m/s) or null.
    pub flutter_speed: Option<f64>,
    /// Divergence speed (m/s) or null.
    pub divergence_speed: Option<f64>,
    /// Root-mean-square lamination-parameter mismatch.
    pub rms_mismatch: f64,
    /// Smallest fibre radius of curvature (m), null when straight.
    pub min_steering_radius: Option<f64>,
    /// Whether the design lies on the steering-radius bound (within 1 %); absent without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_radius_active: Option<bool>,
    /// Its flutter margins (`speeds_at_damping`, `hump_margin`, `hump_margin_warning`).
    #[serde(flatten)]
    pub margins: Margins,
}

/// The direct T0/T1 optimum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Direct {
    /// Root tow angle (degrees).
    pub t0: f64,
    /// Tip tow angle (degrees).
    pub t1: f64,
    /// Instability speed (m/s).
    pub instability_speed: f64,
    /// Flutter speed (m/s) or null.
    pub flutter_speed: Option<f64>,
    /// Divergence speed (m/s) or null.
    pub divergence_speed: Option<f64>,
    /// Designs evaluated.
    pub evaluations: usize,
    /// Smallest fibre radius of curvature (m), null when straight.
    #[serde(default)]
    pub min_steering_radius: Option<f64>,
    /// Whether the design lies on the steering-radius bound (within 1 %); absent without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_radius_active: Option<bool>,
    /// Its flutter margins (`speeds_at_damping`, `hump_margin`, `hump_margin_warning`).
    #[serde(flatten)]
    pub margins: Margins,
}

/// What an [`LpStudy`] found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LpReport {
    /// Stations K.
    pub stations: usize,
    /// Ritz terms M.
    pub terms: usize,
    /// The analysis ceiling (m/s).
    pub v_max: f64,
    /// The steering-radius bound (m) the designs keep to; absent without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_radius: Option<f64>,
    /// The optimum of the relaxation (a local optimum: an estimate, not a bound).
    pub continuous: Continuous,
    /// Retrieved, one shared T0/T1 pair.
    pub retrieved: RetrievedReport,
    /// Retrieved, a pair per ply.
    pub retrieved_per_ply: PerPlyReport,
    /// The direct optimum.
    pub direct: Direct,
    /// Warnings of the relaxation (projections of the start, reduced-accuracy solves).
    pub warnings: Vec<String>,
}

impl LpReport {
    fn new(
        st: &StationModel,
        opt: ContinuousOptimum,
        (back, per_ply): (Retrieved, Retrieved),
        margins: Vec<Margins>,
        direct: OptimumReport,
        bound: Option<MinRadius>,
    ) -> Self {
        let span = st.settings().span;
        let (shared, own) = (back.design(), per_ply.design());
        let mut margins = margins.into_iter();
        let mut next = || margins.next().expect("the margins of both retrievals");
        Self {
            stations: st.stations(),
            terms: st.settings().terms,
            v_max: st.settings().v_max,
            min_radius: bound.map(|b| b.radius),
            continuous: Continuous {
                instability_speed: opt.instability_speed,
                start_speed: opt.start_speed,
                flutter_speed: opt.flutter_speed,
                divergence_speed: opt.divergence_speed,
                lamination_parameters: opt
                    .stations
                    .iter()
                    .enumerate()
                    .map(|(k, z)| Station {
                        xi: st.station_xi(k),
                        zeta9: z[0],
                        zeta10: z[1],
                        zeta11: z[2],
                        zeta12: z[3],
                    })
                    .collect(),
                iterations: opt.iterations,
                stop: opt.stop,
            },
            retrieved: RetrievedReport {
                layup: back.layup,
                t0: back.t0,
                t1: back.t1,
                instability_speed: back.instability_speed,
                flutter_speed: back.flutter_speed,
                divergence_speed: back.divergence_speed,
                rms_mismatch: back.rms_mismatch,
                min_steering_radius: min_steering_radius_of(&shared, span),
                min_radius_active: bound.map(|b| b.active(&shared, ACTIVE)),
                margins: next(),
            },
            retrieved_per_ply: PerPlyReport {
                layup: per_ply.layup,
                ply_tow: per_ply.ply_tow.unwrap_or_default(),
                instability_speed: per_ply.instability_speed,
                flutter_speed: per_ply.flutter_speed,
                divergence_speed: per_ply.divergence_speed,
                rms_mismatch: per_ply.rms_mismatch,
                min_steering_radius: min_steering_radius_of(&own, span),
                min_radius_active: bound.map(|b| b.active(&own, ACTIVE)),
                margins: next(),
            },
            direct: Direct {
                t0: direct.t0,
                t1: direct.t1,
                instability_speed: direct.instability_speed,
                flutter_speed: direct.flutter_speed,
                divergence_speed: direct.divergence_speed,
                evaluations: direct.evaluations,
                min_steering_radius: direct.min_steering_radius,
                min_radius_active: direct.min_radius_active,
                margins: direct.margins,
            },
            warnings: opt.warnings,
        }
    }
}
