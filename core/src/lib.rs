//! # towsteer-core
//!
//! The aeroelastic model of a cantilevered, symmetric, variable-angle-tow composite plate of the
//! paper "Robust Optimization of the Aeroelastic Behavior of Tow Steered Composite Plates", with
//! the conventions and errata of the project's docs/model.md:
//!
//! material ([`structure::laminate::Ply`]) -> laminate, tow path, lamination parameters, D(x)
//! ([`structure::laminate`]) -> Rayleigh-Ritz mass and stiffness ([`structure::ritz`]) -> strip
//! aerodynamics ([`aero`]) -> the aeroelastic system and its state matrix ([`system`]) -> flutter,
//! divergence and V-g sweeps ([`stability`]).
//!
//! ```
//! use towsteer_core::{Design, PlateModel, Settings};
//! let model = PlateModel::new(Settings::default()).unwrap();
//! let r = model.analyse(&Design::c1()).unwrap();
//! let vf = r.flutter.unwrap().speed;
//! assert!((vf - 31.149).abs() < 0.02); // docs/model.md section 8
//! ```
#![warn(missing_docs)]
// Dense kernels index several arrays with the same subscripts, as the formulas do.
#![allow(clippy::needless_range_loop)]

pub mod aero;
#[cfg(feature = "bench-internals")]
#[doc(hidden)]
pub mod bench_internals;
pub(crate) mod eig;
pub mod error;
pub(crate) mod linalg;
pub mod loads;
pub mod plate;
pub mod response;
pub mod sensitivity;
pub mod settings;
pub mod stability;
pub mod structure;
pub mod system;
#[cfg(feature = "testing")]
pub mod testing;

pub use aero::{Aerodynamics, UnsteadyMatrices, UnsteadySystem};
pub use error::{Error, NumericalError, SettingsError, SystemError};
pub use plate::PlateModel;
pub use settings::{Design, Settings};
pub use stability::{FlutterPoint, StabilityOptions, StabilityResult, UnconvergedInstability};
pub use structure::section::WingSection;
pub use system::{AeroelasticSystem, ModalSystem};
