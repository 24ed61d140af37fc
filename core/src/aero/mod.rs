//! The aerodynamics: strip theory on the structure's Ritz functions. Which model an analysis
//! uses, and where each is trusted, is [`Aerodynamics`] (a setting).
//!
//! - [`strip`]: the paper's quasi-steady strip theory, the matrices B and C of
//!   A q'' + rho V B q' + (rho V^2 C + E) q = 0 (docs/model.md section 5);
//! - [`theodorsen`]: Theodorsen's lift deficiency C(k) and R. T. Jones' approximation of it;
//! - [`unsteady`]: Theodorsen's unsteady strip theory (apparent mass, circulatory lift weighted
//!   by C(k)), the strip matrices (docs/model.md section 12);
//! - [`finite_state`]: their finite-state form with Jones' two lag states per coordinate.

pub mod finite_state;
pub mod kind;
pub mod strip;
pub mod theodorsen;
pub mod unsteady;

pub use finite_state::UnsteadySystem;
pub use kind::Aerodynamics;
pub use strip::StripTheory;
pub use unsteady::UnsteadyMatrices;
