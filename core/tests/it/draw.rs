//! The draws of the oracles over the accepted range (`towsteer_core::testing`).

pub use towsteer_core::testing::{accepted, draw};
