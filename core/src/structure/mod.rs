//! The structure: the plate's laminate and Ritz model, and the uniform wing section beside it.
//!
//! material ([`laminate::Ply`]) -> laminate, tow path, lamination parameters, D(x)
//! ([`laminate`]) -> Ritz functions (spanwise [`basis`] on a Gauss-Legendre rule
//! ([`quadrature`]), [`chordwise`] with exact integrals) ->
//! mass and stiffness matrices ([`ritz`]). [`section`] is the other structural model: a uniform
//! beam-rod wing section (the Goland wing by default). Nothing here knows the air.

pub mod basis;
pub mod chordwise;
pub mod laminate;
pub mod quadrature;
pub mod ritz;
pub mod section;
