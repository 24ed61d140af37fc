//! # towsteer-builtin-strategies
//!
//! The built-in strategies of towsteer as a plugin library: samplers `monte-carlo`, `lhs` and
//! `sobol`; objectives `instability-speed`, `mean-effective`, `variation`, `reliability` and
//! `mean-and-variation`. They live in `towsteer_plugin_api::builtin`, which the registry links
//! statically (`Registry::with_builtins`); this `cdylib` exports the same table through the
//! plugin ABI, so that loading it gives the same strategies as the built-ins, bit for bit.
#![warn(missing_docs)]

pub use towsteer_plugin_api::builtin::*;

towsteer_plugin_api::export_plugin!(name: "towsteer-builtin", strategies: STRATEGIES);
