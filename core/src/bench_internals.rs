//! Internal kernels for the criterion benchmarks of `core/benches/kernels.rs`; not an API.
//!
//! A benchmark is a crate of its own and sees only public items, while the hand-written
//! kernels it measures against faer are internal to the core. Rather than make them public
//! (and so part of the API) for a benchmark, this module re-exports them, and it exists only
//! with the cargo feature `bench-internals`, which nothing but the benchmark's
//! `required-features` turns on:
//!
//! ```text
//! cargo bench -p towsteer-core --features bench-internals --bench kernels
//! ```
//!
//! It is hidden from the documentation; nothing outside `core/benches/` may use it.

pub use crate::eig::{eigenvalues, EigWorkspace};
pub use crate::linalg::SplitLu;
