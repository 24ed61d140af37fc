//! The paper's study under a fibre-placement limit (issue 16): deterministic optima over a sweep
//! of minimum steering radii (the speed-versus-radius trade-off) and robust Pareto fronts under
//! a typical automated-fibre-placement radius and a looser one.
//!
//! The radii: automated fibre placement steers 6.35 mm (1/4 in) tows down to radii of the
//! order of 0.5-0.6 m; the variable-stiffness studies of Gürdal and co-workers (for example
//! Blom, Tatting, Hol and Gürdal, "Fiber path definitions for elastically tailored conical
//! shells", Composites Part B 40, 2009) work with a minimum turning radius of 635 mm (25 in),
//! which is [`AFP_RADIUS`]. Narrower tows (3.175 mm) halve it roughly, [`LOOSE_RADIUS`];
//! continuous tow shearing reaches tighter radii still (tens of millimetres: Kim, Potter and
//! Weaver, Composites Part A 43, 2012). These are inputs a user should set from their machine
//! (`--min-radius`); the study shows what each costs on the paper's 0.3 m plate.

use serde::Serialize;
use towsteer_core::{Design, PlateModel};
use towsteer_optim::de::DeOptions;
use towsteer_optim::pareto::ParetoOptions;
use towsteer_optim::problem::MinRadius;
use towsteer_optim::robust::RobustOptions;
use towsteer_plugin_api::{Objective, Registry};

use std::sync::Arc;

use crate::optimise::{front, optimum, FrontMember, OptimumReport, Search};
use crate::svg::{figure, Panel, Series};
use crate::Failure;

/// A typical automated-fibre-placement minimum steering radius (m): 635 mm for 1/4 in tows.
pub const AFP_RADIUS: f64 = 0.635;
/// A looser limit (m), about that of 1/8 in tows.
pub const LOOSE_RADIUS: f64 = 0.3;
/// The radii (m) of the trade-off curve.
pub const TRADE_OFF_RADII: [f64; 8] = [0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.635, 0.8];

/// The constrained studies of one laminate.
#[derive(Debug, Serialize)]
pub struct Manufacturable {
    /// Deterministic optima (jDE 30 x 40) under each radius of [`TRADE_OFF_RADII`].
    pub trade_off: Vec<OptimumReport>,
    /// The robust pick (highest mean with J below the cap) of a Pareto front under
    /// [`AFP_RADIUS`] and under [`LOOSE_RADIUS`].
    pub robust: Vec<ConstrainedPick>,
}

/// The robust design picked from a front under a radius bound.
#[derive(Debug, Serialize)]
pub struct ConstrainedPick {
    /// The bound (m).
    pub min_radius: f64,
    /// Designs on the front.
    pub front_size: usize,
    /// Plate analyses of the front.
    pub analyses: usize,
    /// The pick, none when the front is empty.
    pub pick: Option<FrontMember>,
}

/// What the constrained studies need besides the laminate.
pub struct Study<'a> {
    /// The plate model.
    pub model: &'a PlateModel,
    /// Strategies.
    pub registry: &'a Registry,
    /// The instability-speed objective.
    pub instability: Arc<dyn Objective>,
    /// Sampler name and options of the robust fronts.
    pub sampler: &'a str,
    /// Robustness options (samples, amplitude, seed).
    pub robust: RobustOptions,
    /// J cap of the robust pick.
    pub j_cap: f64,
}

impl Study<'_> {
    /// Runs the constrained studies of `base`.
    pub fn run(&self, base: &Design, label: &str) -> Result<Manufacturable, Failure> {
        let span = self.model.settings().span;
        let de = DeOptions {
            population: 30,
            generations: 40,
            jde: true,
            seed: self.robust.seed,
            ..DeOptions::default()
        };
        let mut trade_off = Vec::new();
        for r in TRADE_OFF_RADII {
            let search = Search {
                min_radius: Some(MinRadius::new(r, span)?),
                ..Search::paper()
            };
            trade_off.push(optimum(
                self.model,
                base,
                &de,
                &search,
                "instability-speed",
                self.instability.clone(),
                Vec::new(),
                None,
                &format!("{label} optimum, R >= {r} m"),
            )?);
        }
        let po = ParetoOptions {
            seed: self.robust.seed,
            ..ParetoOptions::default()
        };
        let mut robust = Vec::new();
        for r in [AFP_RADIUS, LOOSE_RADIUS] {
            let f = front(
                self.model,
                self.registry,
                base,
                &po,
                self.sampler,
                &self.robust,
                [0.0, 1.0],
                Some(MinRadius::new(r, span)?),
                None,
                &format!("{label} Pareto, R >= {r} m"),
            )?;
            let pick = f
                .front
                .iter()
                .filter(|m| m.j <= self.j_cap)
                .max_by(|a, b| a.mean.total_cmp(&b.mean))
                .or_else(|| f.front.iter().min_by(|a, b| a.j.total_cmp(&b.j)))
                .cloned();
            robust.push(ConstrainedPick {
                min_radius: r,
                front_size: f.front.len(),
                analyses: f.analyses,
                pick,
            });
        }
        Ok(Manufacturable { trade_off, robust })
    }
}

/// The trade-off figure: the constrained optimum's instability speed against the bound, one
/// curve per laminate, with the unconstrained optimum as a level line.
pub fn trade_off_svg(cases: &[(&str, &Manufacturable, f64)]) -> String {
    let mut series = Vec::new();
    for (name, m, unconstrained) in cases {
        series.push(Series::line(
            format!("{name} optimum under the bound"),
            m.trade_off
                .iter()
                .map(|o| o.min_radius.map(|r| (r, o.instability_speed)))
                .collect(),
        ));
        let (lo, hi) = (
            TRADE_OFF_RADII[0],
            TRADE_OFF_RADII[TRADE_OFF_RADII.len() - 1],
        );
        series.push(Series::line(
            format!("{name} unconstrained"),
            vec![Some((lo, *unconstrained)), Some((hi, *unconstrained))],
        ));
    }
    figure(
        "Instability speed of the optimum against the minimum steering radius",
        "minimum steering radius (m)",
        &[Panel {
            y_label: "instability speed (m/s)".into(),
            series,
            zero_line: false,
        }],
    )
}

impl Manufacturable {
    /// Plate analyses the studies ran.
    pub fn analyses(&self) -> usize {
        self.trade_off.iter().map(|o| o.analyses).sum::<usize>()
            + self.robust.iter().map(|p| p.analyses).sum::<usize>()
    }
}
