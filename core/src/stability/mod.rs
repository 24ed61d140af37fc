//! Flutter and divergence of A q'' + rho V B q' + (rho V^2 C + E) q = 0 (docs/model.md section 6).
//!
//! The algorithm keeps the answer exact while solving few eigenproblems:
//!
//! 1. **Scan** on the Galerkin projection onto the leading K in-vacuo modes (default 8) at
//!    adaptively chosen speeds. Each branch (and each real root) is followed from its
//!    second-order prediction by two-sided Rayleigh-quotient iteration on the quadratic
//!    eigenproblem, which also gives left and right eigenvectors and so dlambda/dV. The step is
//!    trusted only when the eigenvalues found account for the whole spectrum (sum lambda = tr S
//!    and sum lambda^2 = tr S^2 of the 2K x 2K state matrix) and each branch converged to the
//!    eigenvalue its own prediction points at; otherwise all eigenvalues of the state matrix are
//!    computed (`crate::eig`) and matched to the predictions. A step is rejected and shortened
//!    when the matching is ambiguous or the trapezoid consistency of a branch near the boundary is
//!    out of tolerance; tracking alone rejects such a step, without the dense solve. Both errors
//!    are third order in the step, so the next step is sized from the last one's errors.
//! 2. **Candidates**: on each accepted step the margin m(V) = Re lambda + zeta_req |lambda| of each
//!    branch is a cubic Hermite interpolant (values and derivatives at both ends). A sign change
//!    is a crossing candidate; every interior local maximum that comes within a margin of zero is
//!    a hump candidate. Humps are never skipped because they fall between samples.
//! 3. **Confirmation on the full model**: each candidate is lifted to all n modes and its branch
//!    followed by Rayleigh-quotient iteration on the full quadratic eigenproblem; the local
//!    maximum is located by a secant search on dm/dV = 0 and the crossing by safeguarded Newton
//!    iteration on m(V) = 0. The reported speed is a root of the full model to ~1e-10.
//! 4. **Validity of the reduction** (issue 17): at checkpoints of the reduced scan (doubling
//!    speeds, the ceiling, every step with a candidate) every mode left out is estimated to second
//!    order in its coupling and must stay clear of the boundary, and every branch's first-order
//!    truncation shift (a Schur complement on the left-out modes) must be small against its
//!    distance from the boundary or the hump margin. When a check fails the reduced answer is
//!    discarded and the scan is repeated on 2K modes, up to all n, where no truncation is left to
//!    check. docs/model.md section 10 gives the argument and its assumptions.
//!
//! Divergence is the lowest V with det(E + rho V^2 C) = 0, from one eigen solve:
//! mu = eig(-Omega^-1 Ct Omega^-1), V_div = 1 / sqrt(rho max mu) over real positive mu.
//!
//! The code follows these steps, one file each: `analysis.rs` (the entry), `qep.rs` (the quadratic eigenproblem on k modes,
//! Rayleigh-quotient iteration, the dense solve of its state matrix), `scan.rs` (the adaptive
//! scan and its step control), `branches.rs` (branch tracking and matching), `hermite.rs` (the
//! margin between two speeds), `truncation.rs` (validity of the reduction), `confirm.rs`
//! (confirmation on the full model), `divergence.rs`, and the full-model summaries
//! `margin.rs` and `sweep.rs`, and the flutter margins of a design `margins.rs`.

mod analysis;
mod branches;
mod confirm;
mod divergence;
mod eigenpair;
pub(crate) mod finite_state;
mod grid;
mod hermite;
mod margin;
mod margins;
mod near;
pub mod pk;
mod pk_sweep;
mod qep;
mod result;
mod scan;
#[cfg(feature = "testing")]
pub mod state;
mod sweep;
mod truncation;

pub use analysis::analyse;
pub(crate) use analysis::{analyse_with_divergence, analyse_with_margins};
pub(crate) use divergence::divergence_from_eigenvalues;
pub use divergence::divergence_speed;
pub use eigenpair::Eigenpair;
pub(crate) use eigenpair::{mag, C64, ZERO};
pub(crate) use grid::golden_extremum;
pub use grid::grid_hump;
pub use margin::{converged_bound_hz, margin, margin_of_roots, Margin};
pub use margins::{
    FlutterMargins, Hump, SpeedAtDamping, HUMP_MARGIN_WARNING, HUMP_SPEED_FACTOR,
    MARGIN_DAMPING_RATIOS,
};
pub use near::eigenpair_near;
pub(crate) use result::lower;
pub use result::{
    FlutterPoint, StabilityOptions, StabilityResult, UnconvergedInstability, ValidityLimit,
};
pub use sweep::{sweep, SweepPoint};
