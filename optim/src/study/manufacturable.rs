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

use serde::{Deserialize, Serialize};
use towsteer_core::Design;

use super::{Context, FrontMember, FrontStudy, OptimumReport, OptimumStudy, Sampling, Search};
use crate::de::DeOptions;
use crate::error::OptimError;

/// A typical automated-fibre-placement minimum steering radius (m): 635 mm for 1/4 in tows.
pub const AFP_RADIUS: f64 = 0.635;
/// A looser limit (m), about that of 1/8 in tows.
pub const LOOSE_RADIUS: f64 = 0.3;
/// The radii (m) of the trade-off curve.
pub const TRADE_OFF_RADII: [f64; 8] = [0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.635, 0.8];

/// The constrained studies of one laminate: a jDE 30 x 40 optimum under each radius of
/// [`TRADE_OFF_RADII`] and a robust front under [`AFP_RADIUS`] and [`LOOSE_RADIUS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManufacturableStudy {
    /// The laminate.
    pub base: Design,
    /// The perturbations of the robust fronts (their seed seeds the optimisers too).
    pub sampling: Sampling,
    /// J cap of the robust pick.
    pub j_cap: f64,
}

impl ManufacturableStudy {
    /// The deterministic optimum under the bound `radius`.
    pub fn optimum(&self, radius: f64) -> OptimumStudy {
        OptimumStudy {
            de: DeOptions {
                population: 30,
                generations: 40,
                jde: true,
                seed: self.sampling.seed,
                ..DeOptions::default()
            },
            search: Search {
                min_radius: Some(radius),
                ..Search::default()
            },
            ..OptimumStudy::new(self.base.clone())
        }
    }

    /// The robust front under the bound `radius`.
    pub fn front(&self, radius: f64) -> FrontStudy {
        FrontStudy {
            min_radius: Some(radius),
            ..FrontStudy::new(self.base.clone(), self.sampling.clone())
        }
    }

    /// Runs the studies; `label` names them on the progress display.
    pub fn run(&self, ctx: &Context<'_>, label: &str) -> Result<Manufacturable, OptimError> {
        let trade_off = TRADE_OFF_RADII
            .iter()
            .map(|&r| {
                self.optimum(r)
                    .run_as(ctx, &format!("{label} optimum, R >= {r} m"))
            })
            .collect::<Result<_, _>>()?;
        let mut robust = Vec::new();
        for r in [AFP_RADIUS, LOOSE_RADIUS] {
            let f = self
                .front(r)
                .run_as(ctx, &format!("{label} Pareto, R >= {r} m"))?;
            robust.push(ConstrainedPick {
                min_radius: r,
                front_size: f.front.len(),
                analyses: f.analyses,
                pick: f.pick(self.j_cap),
            });
        }
        Ok(Manufacturable { trade_off, robust })
    }
}

/// The constrained studies of one laminate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manufacturable {
    /// Deterministic optima (jDE 30 x 40) under each radius of [`TRADE_OFF_RADII`].
    pub trade_off: Vec<OptimumReport>,
    /// The robust pick (highest mean with J below the cap) of a Pareto front under
    /// [`AFP_RADIUS`] and under [`LOOSE_RADIUS`].
    pub robust: Vec<ConstrainedPick>,
}

impl Manufacturable {
    /// Plate analyses the studies ran.
    pub fn analyses(&self) -> usize {
        self.trade_off.iter().map(|o| o.analyses).sum::<usize>()
            + self.robust.iter().map(|p| p.analyses).sum::<usize>()
    }
}

/// The robust design picked from a front under a radius bound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
