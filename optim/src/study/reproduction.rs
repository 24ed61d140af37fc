//! The paper's results (Tables 2 and 3, Figures 5-9, and the study under a fibre-placement
//! limit) as one study: for each of its two laminates the same list of steps
//! ([`Reproduction::steps`]), each an analysis or one of the other studies.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use towsteer_core::{Aerodynamics, Design, PlateModel, Settings};

use super::{
    ChordwiseBending, Context, FrontMember, FrontReport, FrontStudy, Manufacturable,
    ManufacturableStudy, OptimumReport, OptimumStudy, RobustReport, RobustnessStudy, Sampling,
    CONVERGED_CHORD_TERMS,
};
use crate::de::DeOptions;
use crate::error::OptimError;
use crate::evaluate::RayonEvaluator;

/// J at most this for the robust design picked from a front (issue 6: a C1 design with J at
/// most 0.012; the paper's robust C1: 0.0084).
pub const ROBUST_J_CAP: f64 = 0.012;

/// The damping requirement of the optima "under a damping requirement": MIL-A-8870C (Airplane
/// strength and rigidity: vibration, flutter and divergence, 1993, section 3.1.1) asks for a
/// structural damping coefficient g >= 0.03 on every mode at all speeds up to the limit speed,
/// i.e. a damping ratio zeta = g / 2 >= 0.015 (the threshold of the hump-margin warning,
/// `towsteer_core::stability::HUMP_MARGIN_WARNING`). The instability speed at this required
/// damping ratio is then the highest limit speed the damping criterion allows.
pub const REQUIRED_DAMPING: f64 = towsteer_core::stability::HUMP_MARGIN_WARNING;

/// One of the paper's laminates with the values the paper reports for it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperCase {
    /// "C1" or "C2".
    pub name: String,
    /// Half stack (degrees).
    pub layup: Vec<f64>,
    /// The paper's baseline flutter speed (m/s).
    pub baseline: f64,
    /// The paper's deterministic optimum: T0, T1 (degrees) and its speed (m/s).
    pub optimum: (f64, f64, f64),
    /// The paper's robust design: T0, T1 (degrees).
    pub robust: (f64, f64),
    /// Table 3, the paper's deterministic design: min, max, mean (m/s), J.
    pub table3_deterministic: [f64; 4],
    /// Table 3, the paper's robust design: min, max, mean (m/s), J.
    pub table3_robust: [f64; 4],
}

impl PaperCase {
    /// The paper's two laminates, C1 [0/-45/45]s and C2 [-45/45/45]s.
    pub fn paper() -> Vec<Self> {
        vec![
            Self {
                name: "C1".into(),
                layup: vec![0.0, -45.0, 45.0],
                baseline: 31.0,
                optimum: (-13.84, 62.83, 41.0),
                robust: (-2.005, 35.53),
                table3_deterministic: [31.5, 41.2, 37.98, 0.0698],
                table3_robust: [36.42, 37.86, 37.34, 0.008378],
            },
            Self {
                name: "C2".into(),
                layup: vec![-45.0, 45.0, 45.0],
                baseline: 40.0,
                optimum: (-12.0, 13.69, 43.4),
                robust: (-26.03, 29.28),
                table3_deterministic: [42.5, 43.8, 43.26, 0.0062],
                table3_robust: [39.84, 40.48, 40.19, 0.02488],
            },
        ]
    }

    fn design(&self, t0: f64, t1: f64) -> Design {
        Design::new(self.layup.clone(), t0, t1)
    }
}

/// The paper's study on the embedded default case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reproduction {
    /// Seed of every stochastic step.
    pub seed: u64,
    /// Perturbed samples per design (the paper's robust budget: 100).
    pub samples: usize,
    /// Sampler strategy of the perturbations.
    pub sampler: String,
    /// Also the larger-budget search (jDE 40 x 60) for optima beyond the paper's.
    pub extended: bool,
    /// The laminates.
    pub cases: Vec<PaperCase>,
}

impl Default for Reproduction {
    /// Seed 1, 100 Latin-hypercube samples, the extended search, both of the paper's cases.
    fn default() -> Self {
        Self {
            seed: 1,
            samples: 100,
            sampler: "lhs".into(),
            extended: true,
            cases: PaperCase::paper(),
        }
    }
}

/// The steps of one case, in the order they run. Two more follow from their results: the
/// robustness of the optimum found (Table 3, "ours") and the re-check of the robust pick on an
/// independent sample set ([`Reproduction::check_sampling`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Steps {
    /// Figure 5: the straight-fibre baseline, analysed.
    pub baseline: Design,
    /// Table 2, Figure 6: the optimum at the paper's budget (DE 20 x 20).
    pub optimum: OptimumStudy,
    /// The paper's optimum, analysed on the converged model.
    pub paper_optimum: Design,
    /// The larger-budget search (jDE 40 x 60), when asked for.
    pub extended: Option<OptimumStudy>,
    /// Table 3, Figure 7: the robustness of the paper's deterministic design.
    pub table3_paper_deterministic: RobustnessStudy,
    /// Table 3: the robustness of the paper's robust design.
    pub table3_paper_robust: RobustnessStudy,
    /// Figure 8: the robust Pareto front (GDE3 15 x 15).
    pub front: FrontStudy,
    /// Under a minimum steering radius (issue 16).
    pub manufacturable: ManufacturableStudy,
    /// The optimum of the instability speed at the required damping ratio [`REQUIRED_DAMPING`]
    /// (the paper's budget, then the extended one when asked for), run on a plate model of the
    /// evaluator's settings with that requirement.
    pub damped: Vec<OptimumStudy>,
}

/// A [`Step`] is one of the studies of this module, or the analysis of one design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Step {
    /// Flutter, divergence and natural frequencies of a design.
    Analysis(Design),
    /// An optimum.
    Optimum(OptimumStudy),
    /// The robustness of a design.
    Robustness(RobustnessStudy),
    /// A robust Pareto front.
    Front(FrontStudy),
    /// The studies under a steering-radius bound.
    Manufacturable(ManufacturableStudy),
    /// An optimum at the required damping ratio [`REQUIRED_DAMPING`].
    DampedOptimum(OptimumStudy),
}

impl Steps {
    /// The steps as a list, in the order they run.
    pub fn list(&self) -> Vec<Step> {
        let mut v = vec![
            Step::Analysis(self.baseline.clone()),
            Step::Optimum(self.optimum.clone()),
            Step::Analysis(self.paper_optimum.clone()),
        ];
        v.extend(self.extended.clone().map(Step::Optimum));
        v.extend([
            Step::Robustness(self.table3_paper_deterministic.clone()),
            Step::Robustness(self.table3_paper_robust.clone()),
            Step::Front(self.front.clone()),
            Step::Manufacturable(self.manufacturable.clone()),
        ]);
        v.extend(self.damped.iter().cloned().map(Step::DampedOptimum));
        v
    }
}

impl Reproduction {
    /// The perturbations of every robust step.
    pub fn sampling(&self) -> Sampling {
        Sampling {
            sampler: self.sampler.clone(),
            samples: self.samples,
            amplitude: 2.0,
            seed: self.seed,
        }
    }

    /// An independent sample set (seed + 1000) to re-check the designs picked from a front.
    pub fn check_sampling(&self) -> Sampling {
        Sampling {
            seed: self.seed.wrapping_add(1000),
            ..self.sampling()
        }
    }

    /// The steps of `case`.
    pub fn steps(&self, case: &PaperCase) -> Steps {
        let base = case.design(0.0, 0.0);
        let optimum = OptimumStudy {
            de: DeOptions {
                seed: self.seed,
                ..DeOptions::default()
            },
            ..OptimumStudy::new(base.clone())
        };
        let extended = self.extended.then(|| OptimumStudy {
            de: DeOptions {
                population: 40,
                generations: 60,
                jde: true,
                seed: self.seed,
                ..DeOptions::default()
            },
            ..OptimumStudy::new(base.clone())
        });
        let paper_optimum = case.design(case.optimum.0, case.optimum.1);
        let robustness = |d: Design| RobustnessStudy::new(d, self.sampling());
        let damped = std::iter::once(optimum.clone())
            .chain(extended.clone())
            .collect();
        Steps {
            baseline: base.clone(),
            optimum,
            extended,
            table3_paper_deterministic: robustness(paper_optimum.clone()),
            table3_paper_robust: robustness(case.design(case.robust.0, case.robust.1)),
            paper_optimum,
            front: FrontStudy::new(base.clone(), self.sampling()),
            manufacturable: ManufacturableStudy {
                base,
                sampling: self.sampling(),
                j_cap: ROBUST_J_CAP,
            },
            damped,
        }
    }

    /// Runs the study. The analyses of single designs (with their natural frequencies) use a
    /// plate model of the evaluator's settings; everything else goes through the evaluator.
    pub fn run(&self, ctx: &Context<'_>) -> Result<ReproductionReport, OptimError> {
        let start = Instant::now();
        self.sampling().options().validate()?;
        // Check the sampler before any work.
        ctx.sampler(&self.sampler)?;
        let settings = ctx.evaluator.settings().clone();
        let model = PlateModel::new(settings.clone())?;
        let mut clock = Clock::new();
        let mut cases = Vec::new();
        for case in &self.cases {
            cases.push(self.run_case(ctx, &model, case, &mut clock)?);
        }
        let searches: Vec<OptimumStudy> =
            self.cases.iter().map(|c| self.steps(c).optimum).collect();
        let rigid_optima: Vec<&OptimumReport> = cases.iter().map(|c| &c.optimum).collect();
        let chordwise = ChordwiseBending::run(ctx, &model, &self.cases, &searches, &rigid_optima)?;
        clock.mark(format!(
            "chordwise bending (N = 2 and {CONVERGED_CHORD_TERMS}: {} designs, {} aspect ratios, \
             {} optima)",
            chordwise.designs.len(),
            chordwise.slenderness.len(),
            chordwise.optima.len()
        ));
        let samples = self.samples;
        let analyses = cases
            .iter()
            .map(|c| {
                c.optimum.analyses
                    + c.extended_optimum.as_ref().map_or(0, |e| e.analyses)
                    + c.front.analyses
                    + 3 * (samples + 1)
                    + c.robust_pick_check.as_ref().map_or(0, |r| r.samples + 1)
                    + c.manufacturable.analyses()
                    + c.damping_requirement.as_ref().map_or(0, |d| d.analyses())
                    + c.unsteady
                        .as_ref()
                        .map_or(0, |u| 3 + usize::from(u.extended_optimum.is_some()))
                    + 2
            })
            .sum::<usize>()
            + chordwise.analyses();
        Ok(ReproductionReport {
            settings,
            seed: self.seed,
            samples,
            sampler: self.sampler.clone(),
            cases,
            chordwise: Some(chordwise),
            seconds: clock.seconds,
            total_seconds: start.elapsed().as_secs_f64(),
            analyses,
        })
    }

    fn run_case(
        &self,
        ctx: &Context<'_>,
        model: &PlateModel,
        case: &PaperCase,
        clock: &mut Clock,
    ) -> Result<CaseResults, OptimError> {
        let name = &case.name;
        let steps = self.steps(case);
        let baseline = Baseline::of(model, case, &steps.baseline, case.baseline)?;
        clock.mark(format!("{name} baseline"));
        let optimum = steps.optimum.run_as(ctx, &format!("{name} optimum"))?;
        let paper_optimum_converged =
            Baseline::of(model, case, &steps.paper_optimum, case.optimum.2)?;
        clock.mark(format!("{name} deterministic optimum (DE 20 x 20)"));
        let extended_optimum = match &steps.extended {
            Some(e) => {
                let e = e.run_as(ctx, &format!("{name} extended"))?;
                clock.mark(format!("{name} extended optimum (jDE 40 x 60)"));
                Some(e)
            }
            None => None,
        };
        let table3_paper_deterministic = steps.table3_paper_deterministic.run(ctx)?;
        let table3_paper_robust = steps.table3_paper_robust.run(ctx)?;
        let table3_our_optimum =
            RobustnessStudy::new(case.design(optimum.t0, optimum.t1), self.sampling()).run(ctx)?;
        clock.mark(format!("{name} perturbation study"));
        let front = steps.front.run_as(ctx, &format!("{name} Pareto"))?;
        clock.mark(format!(
            "{name} Pareto front (GDE3 15 x 15, N = {})",
            self.samples
        ));
        let robust_pick = front.pick(ROBUST_J_CAP);
        let robust_pick_check = robust_pick
            .as_ref()
            .map(|m| RobustnessStudy::new(case.design(m.t0, m.t1), self.check_sampling()).run(ctx))
            .transpose()?;
        clock.mark(format!("{name} robust pick"));
        let manufacturable = steps.manufacturable.run(ctx, name)?;
        clock.mark(format!(
            "{name} under a minimum steering radius ({} radii, 2 fronts)",
            super::TRADE_OFF_RADII.len()
        ));
        let unsteady_model = PlateModel::new(Settings {
            aero: Aerodynamics::Unsteady,
            ..model.settings().clone()
        })?;
        let unsteady = UnsteadyColumn::of(
            &unsteady_model,
            &steps.baseline,
            &steps.paper_optimum,
            &case.design(optimum.t0, optimum.t1),
            extended_optimum
                .as_ref()
                .map(|e| case.design(e.t0, e.t1))
                .as_ref(),
        )?;
        clock.mark(format!("{name} unsteady aerodynamics (4 designs)"));
        let zero_damping: Vec<&OptimumReport> =
            std::iter::once(&optimum).chain(&extended_optimum).collect();
        let damping_requirement =
            DampingRequirement::run(ctx, model, name, &steps.damped, &zero_damping)?;
        clock.mark(format!(
            "{name} under the damping requirement zeta >= {REQUIRED_DAMPING}"
        ));
        Ok(CaseResults {
            case: name.clone(),
            baseline,
            paper_optimum_converged,
            optimum,
            extended_optimum,
            table3_paper_deterministic,
            table3_paper_robust,
            table3_our_optimum,
            front,
            robust_pick,
            robust_pick_check,
            manufacturable,
            damping_requirement: Some(damping_requirement),
            unsteady: Some(unsteady),
        })
    }
}

/// The instability of one design under the unsteady aerodynamics (Theodorsen strip theory in
/// R. T. Jones' finite-state form, docs/model.md section 12).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UnsteadySpeeds {
    /// Root tow angle (degrees).
    pub t0: f64,
    /// Tip tow angle (degrees).
    pub t1: f64,
    /// Flutter speed (m/s) or null.
    pub flutter_speed: Option<f64>,
    /// Flutter frequency (Hz) or null.
    pub flutter_frequency_hz: Option<f64>,
    /// Divergence speed (m/s) or null.
    pub divergence_speed: Option<f64>,
    /// min(flutter, divergence), v_max when neither.
    pub instability_speed: f64,
}

impl UnsteadySpeeds {
    /// The speeds of `design` on `model`, a model under the unsteady aerodynamics.
    fn of(model: &PlateModel, design: &Design) -> Result<Self, OptimError> {
        let r = model.analyse(design)?;
        Ok(Self {
            t0: design.tow(0).0,
            t1: design.tow(0).1,
            flutter_speed: r.flutter.map(|f| f.speed),
            flutter_frequency_hz: r.flutter.map(|f| f.frequency_hz),
            divergence_speed: r.divergence_speed,
            instability_speed: r.instability_speed().unwrap_or(r.v_max),
        })
    }
}

/// The paper's designs and our optima under the unsteady aerodynamics, beside the quasi-steady
/// results of the other steps (the designs are those of the quasi-steady study, not optima of
/// the unsteady model).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnsteadyColumn {
    /// The straight-fibre baseline.
    pub baseline: UnsteadySpeeds,
    /// The paper's deterministic optimum.
    pub paper_optimum: UnsteadySpeeds,
    /// Our optimum at the paper's budget.
    pub optimum: UnsteadySpeeds,
    /// The extended search's optimum, when run.
    pub extended_optimum: Option<UnsteadySpeeds>,
}

impl UnsteadyColumn {
    fn of(
        model: &PlateModel,
        baseline: &Design,
        paper_optimum: &Design,
        optimum: &Design,
        extended: Option<&Design>,
    ) -> Result<Self, OptimError> {
        Ok(Self {
            baseline: UnsteadySpeeds::of(model, baseline)?,
            paper_optimum: UnsteadySpeeds::of(model, paper_optimum)?,
            optimum: UnsteadySpeeds::of(model, optimum)?,
            extended_optimum: extended.map(|d| UnsteadySpeeds::of(model, d)).transpose()?,
        })
    }
}

/// The optima under the damping requirement [`REQUIRED_DAMPING`] beside those of the paper's
/// definition (zero damping), each design analysed under both definitions, with its margins.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DampingRequirement {
    /// The required damping ratio.
    pub damping_ratio: f64,
    /// Where it comes from.
    pub source: String,
    /// One row per budget (the paper's, then the extended one): the two optima.
    pub budgets: Vec<DampedPair>,
}

/// The optimum of the paper's definition and the optimum under the requirement, at one budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DampedPair {
    /// "DE 20 x 20" or "jDE 40 x 60".
    pub budget: String,
    /// The zero-damping optimum (its report, with margins, is the deterministic optimum's).
    pub zero_damping: DesignUnderBoth,
    /// The optimum of the instability speed at the required damping ratio (its
    /// `instability_speed`), with its margins on the model of the paper's definition.
    pub damped: OptimumReport,
    /// The damped optimum's speeds under both definitions.
    pub damped_speeds: DesignUnderBoth,
}

/// A design's instability speed under both definitions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DesignUnderBoth {
    /// Root tow angle (degrees).
    pub t0: f64,
    /// Tip tow angle (degrees).
    pub t1: f64,
    /// Instability speed with zero required damping, the paper's definition (m/s; v_max when
    /// none below it).
    pub at_zero_damping: f64,
    /// Instability speed at the required damping ratio (m/s; v_max when none below it).
    pub at_required_damping: f64,
}

impl DampingRequirement {
    /// Runs `studies` (one per budget) on a plate model of the evaluator's settings with the
    /// requirement, beside the zero-damping optima `zero_damping` of the same budgets. The
    /// evaluator's model is the zero-damping one, so these optimisations run on a local
    /// evaluator (about 1-4 ms a design; their answer does not depend on where they run).
    fn run(
        ctx: &Context<'_>,
        model: &PlateModel,
        name: &str,
        studies: &[OptimumStudy],
        zero_damping: &[&OptimumReport],
    ) -> Result<Self, OptimError> {
        let damped_model = PlateModel::new(Settings {
            damping_required: REQUIRED_DAMPING,
            ..model.settings().clone()
        })?;
        let evaluator = RayonEvaluator::new(damped_model.clone());
        let damped_ctx = Context {
            evaluator: &evaluator,
            ..*ctx
        };
        let both = |design: &Design| -> Result<DesignUnderBoth, OptimError> {
            let speed = |m: &PlateModel| -> Result<f64, OptimError> {
                let r = m.analyse(design)?;
                Ok(r.instability_speed().unwrap_or(r.v_max))
            };
            Ok(DesignUnderBoth {
                t0: design.tow(0).0,
                t1: design.tow(0).1,
                at_zero_damping: speed(model)?,
                at_required_damping: speed(&damped_model)?,
            })
        };
        let mut budgets = Vec::new();
        for (study, free) in studies.iter().zip(zero_damping) {
            let budget = format!(
                "{} {} x {}",
                if study.de.jde { "jDE" } else { "DE" },
                study.de.population,
                study.de.generations
            );
            let mut damped = study.run_as(&damped_ctx, &format!("{name} damped {budget}"))?;
            let free_design = Design::new(study.base.layup.clone(), free.t0, free.t1);
            let damped_design = Design::new(study.base.layup.clone(), damped.t0, damped.t1);
            // Margins on the model of the paper's definition, as for every other optimum, so
            // that the two rows compare.
            damped.margins = ctx.margins(std::slice::from_ref(&damped_design))?.remove(0);
            budgets.push(DampedPair {
                budget,
                zero_damping: both(&free_design)?,
                damped_speeds: both(&damped_design)?,
                damped,
            });
        }
        Ok(Self {
            damping_ratio: REQUIRED_DAMPING,
            source: "MIL-A-8870C section 3.1.1: structural damping g >= 0.03 on every mode up \
                     to the limit speed, zeta = g / 2"
                .into(),
            budgets,
        })
    }

    /// Plate analyses run: the optimisations and four analyses per budget.
    pub fn analyses(&self) -> usize {
        self.budgets.iter().map(|b| b.damped.analyses + 4).sum()
    }
}

/// The time of each step.
struct Clock {
    lap: Instant,
    seconds: Vec<(String, f64)>,
}

impl Clock {
    fn new() -> Self {
        Self {
            lap: Instant::now(),
            seconds: Vec::new(),
        }
    }

    /// The step `what` ends now.
    fn mark(&mut self, what: String) {
        self.seconds.push((what, self.lap.elapsed().as_secs_f64()));
        self.lap = Instant::now();
    }
}

/// The analysis of one design beside the paper's flutter speed for it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// The case.
    pub case: String,
    /// Flutter speed (m/s) or null.
    pub flutter_speed: Option<f64>,
    /// Divergence speed (m/s) or null.
    pub divergence_speed: Option<f64>,
    /// min(flutter, divergence), v_max when neither.
    pub instability_speed: f64,
    /// The four lowest natural frequencies (Hz).
    pub natural_frequencies_hz: Vec<f64>,
    /// The paper's value (m/s).
    pub paper_flutter_speed: f64,
}

impl Baseline {
    fn of(
        model: &PlateModel,
        case: &PaperCase,
        design: &Design,
        paper: f64,
    ) -> Result<Self, OptimError> {
        let r = model.analyse(design)?;
        Ok(Self {
            case: case.name.clone(),
            flutter_speed: r.flutter.map(|f| f.speed),
            divergence_speed: r.divergence_speed,
            instability_speed: r.instability_speed().unwrap_or(r.v_max),
            natural_frequencies_hz: r.natural_frequencies_hz.iter().take(4).copied().collect(),
            paper_flutter_speed: paper,
        })
    }
}

/// The results of one case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseResults {
    /// The case.
    pub case: String,
    /// Figure 5: the straight-fibre baseline.
    pub baseline: Baseline,
    /// The paper's optimum on the converged model.
    pub paper_optimum_converged: Baseline,
    /// Table 2: the optimum at the paper's budget.
    pub optimum: OptimumReport,
    /// The larger-budget optimum.
    pub extended_optimum: Option<OptimumReport>,
    /// Table 3: the paper's deterministic design.
    pub table3_paper_deterministic: RobustReport,
    /// Table 3: the paper's robust design.
    pub table3_paper_robust: RobustReport,
    /// Table 3: our optimum.
    pub table3_our_optimum: RobustReport,
    /// Figure 8: the robust front.
    pub front: FrontReport,
    /// Figure 9: the robust pick (highest mean with J at most [`ROBUST_J_CAP`]).
    pub robust_pick: Option<FrontMember>,
    /// The pick on an independent sample set.
    pub robust_pick_check: Option<RobustReport>,
    /// The study under a fibre-placement limit (issue 16).
    pub manufacturable: Manufacturable,
    /// The optima under the damping requirement [`REQUIRED_DAMPING`] (issue 16).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_requirement: Option<DampingRequirement>,
    /// The baseline, the paper's optimum and ours under the unsteady aerodynamics (issue 15).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unsteady: Option<UnsteadyColumn>,
}

/// What `towsteer reproduce` writes as results.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReproductionReport {
    /// The model settings.
    pub settings: Settings,
    /// Seed.
    pub seed: u64,
    /// Samples per design.
    pub samples: usize,
    /// Sampler.
    pub sampler: String,
    /// One entry per case.
    pub cases: Vec<CaseResults>,
    /// What the chordwise-rigid model costs a designer (docs/model.md section 15).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chordwise: Option<ChordwiseBending>,
    /// Wall time of each step (s).
    pub seconds: Vec<(String, f64)>,
    /// Wall time of the study (s).
    pub total_seconds: f64,
    /// Plate analyses run.
    pub analyses: usize,
}
