//! What the chordwise-rigid model costs a designer (docs/model.md section 15): the paper's
//! laminates and designs analysed with N = 2 chordwise terms (the paper's model) and with the
//! converged [`CONVERGED_CHORD_TERMS`], C2's first frequency against the plate's slenderness,
//! and the paper's deterministic optimisation rerun on the plate with chordwise bending.

use serde::{Deserialize, Serialize};
use towsteer_core::{Design, PlateModel, Settings};

use super::reproduction::PaperCase;
use super::{Context, OptimumReport, OptimumStudy};
use crate::error::OptimError;
use crate::evaluate::RayonEvaluator;

/// The chordwise terms at which the paper's plates are converged: their instability speeds
/// within 1e-4 of N = 12 and their first six frequencies within 0.3 % of a converged full plate
/// (core/tests/it/chordwise.rs).
pub const CONVERGED_CHORD_TERMS: usize = 8;

/// The aspect ratios s/c of the slenderness table.
pub const ASPECT_RATIOS: [f64; 5] = [1.0, 2.0, 4.0, 8.0, 16.0];

/// The first four natural frequencies and the instability speeds of one design on one plate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlateAnswer {
    /// The first four natural frequencies (Hz).
    pub frequencies_hz: Vec<f64>,
    /// Flutter speed (m/s), null when none below v_max.
    pub flutter_speed: Option<f64>,
    /// Divergence speed (m/s), null when none below v_max.
    pub divergence_speed: Option<f64>,
    /// The lower of the two (m/s), null when neither.
    pub instability_speed: Option<f64>,
}

impl PlateAnswer {
    fn of(model: &PlateModel, design: &Design) -> Result<Self, OptimError> {
        let r = model.analyse(design)?;
        Ok(Self {
            frequencies_hz: r.natural_frequencies_hz.iter().take(4).copied().collect(),
            flutter_speed: r.flutter.map(|f| f.speed),
            divergence_speed: r.divergence_speed,
            instability_speed: r.instability_speed(),
        })
    }
}

/// One design with N = 2 and with the converged N.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignRow {
    /// What the design is (`"[0]s"`, `"C1 paper deterministic optimum"`, ...).
    pub name: String,
    /// Half stack (degrees).
    pub layup: Vec<f64>,
    /// Root tow angle (degrees).
    pub t0: f64,
    /// Tip tow angle (degrees).
    pub t1: f64,
    /// The chordwise-rigid plate (N = 2).
    pub rigid: PlateAnswer,
    /// The plate with chordwise bending (the converged N).
    pub flexible: PlateAnswer,
}

/// C2's first natural frequency at one aspect ratio, the chord kept and the span s = (s/c) c.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SlendernessRow {
    /// Aspect ratio s/c.
    pub aspect_ratio: f64,
    /// First natural frequency, chordwise rigid (Hz).
    pub rigid_hz: f64,
    /// First natural frequency with chordwise bending (Hz).
    pub flexible_hz: f64,
}

/// The deterministic optimum of one case on the chordwise-rigid plate (the study's own) and on
/// the plate with chordwise bending (the same search: budget, bounds and seed), each analysed on
/// both plates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MovedOptimum {
    /// "C1" or "C2".
    pub case: String,
    /// Root and tip tow angles of the chordwise-rigid optimum (degrees).
    pub rigid_optimum: (f64, f64),
    /// Its instability speed on the rigid and on the flexible plate (m/s).
    pub rigid_optimum_speeds: (f64, f64),
    /// The optimum on the plate with chordwise bending.
    pub flexible: OptimumReport,
    /// Its instability speed on the rigid and on the flexible plate (m/s).
    pub flexible_optimum_speeds: (f64, f64),
}

/// The section "What the chordwise-rigid model costs a designer" of the reproduction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChordwiseBending {
    /// The chordwise terms of the flexible plate.
    pub chord_terms: usize,
    /// The designs, each on both plates.
    pub designs: Vec<DesignRow>,
    /// C2's first frequency against s/c.
    pub slenderness: Vec<SlendernessRow>,
    /// The deterministic optima on both plates.
    pub optima: Vec<MovedOptimum>,
}

impl ChordwiseBending {
    /// Runs the section on `model` (the study's chordwise-rigid plate) for the paper's `cases`,
    /// beside their chordwise-rigid optima `rigid_optima` found by `searches` (the same order).
    /// The flexible optimisations run on a local evaluator of the flexible plate.
    pub(crate) fn run(
        ctx: &Context<'_>,
        model: &PlateModel,
        cases: &[PaperCase],
        searches: &[OptimumStudy],
        rigid_optima: &[&OptimumReport],
    ) -> Result<Self, OptimError> {
        let with_n = |settings: &Settings, n: usize| {
            PlateModel::new(Settings {
                chord_terms: n,
                ..settings.clone()
            })
        };
        let rigid = with_n(model.settings(), 2)?;
        let flexible = with_n(model.settings(), CONVERGED_CHORD_TERMS)?;
        let mut named = vec![
            ("[0]s".to_string(), Design::new(vec![0.0], 0.0, 0.0)),
            ("[90]s".to_string(), Design::new(vec![90.0], 0.0, 0.0)),
            ("[45]s".to_string(), Design::new(vec![45.0], 0.0, 0.0)),
        ];
        for case in cases {
            let layup = case.layup.clone();
            named.push((
                format!("{} straight", case.name),
                Design::new(layup.clone(), 0.0, 0.0),
            ));
            let (t0, t1, _) = case.optimum;
            named.push((
                format!("{} paper deterministic optimum", case.name),
                Design::new(layup.clone(), t0, t1),
            ));
            let (t0, t1) = case.robust;
            named.push((
                format!("{} paper robust design", case.name),
                Design::new(layup, t0, t1),
            ));
        }
        let designs = named
            .into_iter()
            .map(|(name, d)| {
                Ok(DesignRow {
                    layup: d.layup.clone(),
                    t0: d.tow(0).0,
                    t1: d.tow(0).1,
                    rigid: PlateAnswer::of(&rigid, &d)?,
                    flexible: PlateAnswer::of(&flexible, &d)?,
                    name,
                })
            })
            .collect::<Result<Vec<_>, OptimError>>()?;
        let c2 = Design::new(vec![-45.0, 45.0, 45.0], 0.0, 0.0);
        let slenderness = ASPECT_RATIOS
            .iter()
            .map(|&aspect_ratio| {
                let s = Settings {
                    span: aspect_ratio * model.settings().chord,
                    ..model.settings().clone()
                };
                let first = |n: usize| -> Result<f64, OptimError> {
                    Ok(with_n(&s, n)?.modal(&c2)?.natural_frequencies_hz()[0])
                };
                Ok(SlendernessRow {
                    aspect_ratio,
                    rigid_hz: first(2)?,
                    flexible_hz: first(CONVERGED_CHORD_TERMS)?,
                })
            })
            .collect::<Result<Vec<_>, OptimError>>()?;
        let evaluator = RayonEvaluator::new(flexible.clone());
        let flexible_ctx = Context {
            evaluator: &evaluator,
            ..*ctx
        };
        let speed = |m: &PlateModel, d: &Design| -> Result<f64, OptimError> {
            let r = m.analyse(d)?;
            Ok(r.instability_speed().unwrap_or(r.v_max))
        };
        let mut optima = Vec::new();
        for ((case, search), fixed) in cases.iter().zip(searches).zip(rigid_optima) {
            let label = format!("{} optimum with chordwise bending", case.name);
            let found = search.run_as(&flexible_ctx, &label)?;
            let at_rigid = Design::new(case.layup.clone(), fixed.t0, fixed.t1);
            let at_flexible = Design::new(case.layup.clone(), found.t0, found.t1);
            optima.push(MovedOptimum {
                case: case.name.clone(),
                rigid_optimum: (fixed.t0, fixed.t1),
                rigid_optimum_speeds: (speed(&rigid, &at_rigid)?, speed(&flexible, &at_rigid)?),
                flexible_optimum_speeds: (
                    speed(&rigid, &at_flexible)?,
                    speed(&flexible, &at_flexible)?,
                ),
                flexible: found,
            });
        }
        Ok(Self {
            chord_terms: CONVERGED_CHORD_TERMS,
            designs,
            slenderness,
            optima,
        })
    }

    /// Plate analyses run: two per design, the optimisations and four analyses per optimum.
    pub fn analyses(&self) -> usize {
        2 * self.designs.len()
            + self
                .optima
                .iter()
                .map(|o| o.flexible.analyses + 4)
                .sum::<usize>()
    }
}
