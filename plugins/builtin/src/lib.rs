//! # towsteer-builtin-strategies
//!
//! The built-in strategies of towsteer as a plugin library: samplers `monte-carlo`, `lhs` and
//! `sobol`; objectives `instability-speed`, `mean-effective`, `variation`, `reliability` and
//! `mean-and-variation`. The registry of `towsteer-plugin-api` links the same source statically
//! (`Registry::with_builtins`); this `cdylib` exports it through the plugin ABI, so that loading
//! it gives the same strategies as the built-ins, bit for bit.
#![warn(missing_docs)]

mod strategies;

pub use strategies::*;

towsteer_plugin_api::export_plugin!(name: "towsteer-builtin", strategies: STRATEGIES);
