//! The design space: a box of variables over a base design.

use serde::{Deserialize, Serialize};
use towsteer_core::Design;

use crate::error::OptimError;

/// One design variable (degrees).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Variable {
    /// The shared root tow angle T0.
    T0,
    /// The shared tip tow angle T1.
    T1,
    /// The root tow angle of half-stack ply k (0 = outer ply).
    PlyT0(usize),
    /// The tip tow angle of half-stack ply k.
    PlyT1(usize),
    /// The base angle theta_k0 of half-stack ply k.
    PlyAngle(usize),
}

impl Variable {
    /// A short name: `t0`, `t1`, `ply2_t0`, `ply2_t1`, `ply2_angle` (plies counted from 1).
    pub fn name(&self) -> String {
        match self {
            Self::T0 => "t0".into(),
            Self::T1 => "t1".into(),
            Self::PlyT0(k) => format!("ply{}_t0", k + 1),
            Self::PlyT1(k) => format!("ply{}_t1", k + 1),
            Self::PlyAngle(k) => format!("ply{}_angle", k + 1),
        }
    }
}

/// A box of variables over a base design: a point x of the box is the base design with
/// variable i set to x_i.
///
/// ```
/// use towsteer_core::Design;
/// use towsteer_optim::DesignSpace;
/// let space = DesignSpace::tow_angles(Design::c1());
/// let d = space.design(&[-13.84, 62.83]);
/// assert_eq!((d.t0, d.t1), (-13.84, 62.83));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignSpace {
    base: Design,
    variables: Vec<Variable>,
    bounds: Vec<(f64, f64)>,
}

impl DesignSpace {
    /// A space of the given variables and bounds (degrees) over `base`. Errors name a bound that
    /// is not finite or empty and a ply index outside the layup.
    pub fn new(base: Design, variables: Vec<(Variable, f64, f64)>) -> Result<Self, OptimError> {
        if variables.is_empty() {
            return Err(OptimError::option(
                "variables",
                0,
                "at least one design variable",
            ));
        }
        let plies = base.layup.len();
        let mut base = base;
        let per_ply = variables
            .iter()
            .any(|(v, _, _)| matches!(v, Variable::PlyT0(_) | Variable::PlyT1(_)));
        if per_ply && base.ply_tow.is_none() {
            base.ply_tow = Some(vec![[base.t0, base.t1]; plies]);
        }
        for (v, lo, hi) in &variables {
            if let Variable::PlyT0(k) | Variable::PlyT1(k) | Variable::PlyAngle(k) = v {
                if *k >= plies {
                    return Err(OptimError::option(
                        "variable ply index",
                        k + 1,
                        "a ply of the half stack (1..=number of plies)",
                    ));
                }
            }
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(OptimError::option(
                    "bounds",
                    format!("[{lo}, {hi}] for {}", v.name()),
                    "finite bounds with lower < upper",
                ));
            }
        }
        let (variables, bounds) = variables
            .into_iter()
            .map(|(v, lo, hi)| (v, (lo, hi)))
            .unzip();
        Ok(Self {
            base,
            variables,
            bounds,
        })
    }

    /// The paper's space: T0 and T1 in [-90, 90] degrees.
    pub fn tow_angles(base: Design) -> Self {
        Self {
            base,
            variables: vec![Variable::T0, Variable::T1],
            bounds: vec![(-90.0, 90.0); 2],
        }
    }

    /// The variables.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// The bounds (degrees), one pair per variable.
    pub fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    /// The base design.
    pub fn base(&self) -> &Design {
        &self.base
    }

    /// The design at point `x` (one value per variable).
    pub fn design(&self, x: &[f64]) -> Design {
        let mut d = self.base.clone();
        for (v, &value) in self.variables.iter().zip(x) {
            match *v {
                Variable::T0 => d.t0 = value,
                Variable::T1 => d.t1 = value,
                Variable::PlyAngle(k) => d.layup[k] = value,
                Variable::PlyT0(k) => {
                    if let Some(p) = d.ply_tow.as_mut() {
                        p[k][0] = value;
                    }
                }
                Variable::PlyT1(k) => {
                    if let Some(p) = d.ply_tow.as_mut() {
                        p[k][1] = value;
                    }
                }
            }
        }
        d
    }
}

/// `design` with its tow angles perturbed by d0 (root) and d1 (tip) degrees, all plies alike
/// (docs/model.md section 7).
pub fn perturb(design: &Design, d0: f64, d1: f64) -> Design {
    let mut d = design.clone();
    match d.ply_tow.as_mut() {
        Some(pairs) => {
            for p in pairs {
                p[0] += d0;
                p[1] += d1;
            }
        }
        None => {
            d.t0 += d0;
            d.t1 += d1;
        }
    }
    d
}
