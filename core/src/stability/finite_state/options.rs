//! The options of the tracked finite-state search and its constants.

/// Options of the tracked finite-state search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Search {
    /// Analysis ceiling (m/s).
    pub(crate) v_max: f64,
    /// Required damping ratio zeta_req.
    pub(crate) damping_required: f64,
    /// Modes K of the scanning model.
    pub(crate) scan_modes: usize,
    /// Damping-ratio margin within which a local maximum is confirmed on the full model.
    pub(crate) hump_margin: f64,
    /// Largest scan step (m/s).
    pub(crate) max_step: f64,
    /// Relative trapezoid consistency required of each branch that matters on a step.
    pub(crate) step_tolerance: f64,
    /// The full model's lowest divergence speed below `v_max` (`None`: none). Below it a real
    /// root can reach the unstable side only as one of a pair that crossed the axis.
    pub(crate) divergence: Option<f64>,
}

impl Search {
    /// The quasi-steady search's defaults (section 10) at the ceiling `v_max` and required
    /// damping ratio `zeta`, for a model whose lowest divergence speed below `v_max` is
    /// `divergence`.
    pub(crate) fn new(v_max: f64, zeta: f64, divergence: Option<f64>) -> Self {
        Self {
            v_max,
            damping_required: zeta,
            scan_modes: 6,
            hump_margin: 0.02,
            max_step: 15.0,
            step_tolerance: 2e-3,
            divergence,
        }
    }

    /// The smallest step (m/s): steps are not shortened below it, and a matching that is still
    /// ambiguous there is taken nearest-first.
    pub(super) fn min_step(&self) -> f64 {
        (1e-3f64).min(1e-5 * self.v_max)
    }

    /// Whether a step of `step` m/s may still be shortened: above the smallest step by more
    /// than round-off (V + min_step - V can exceed min_step by an ulp of V: a comparison
    /// without the margin rejected such a step, shortened it to the smallest step and rejected
    /// it again, 100,000 times, on draw 91 of `a_scan_at_the_smallest_step_goes_on`).
    pub(super) fn can_refine(&self, step: f64) -> bool {
        step > self.min_step() * (1.0 + 1e-9)
    }

    /// The first speed scanned: the lag poles -beta_j are proportional to V, so V = 0 is
    /// degenerate; below it every branch leaves the axis into the left half plane.
    pub(super) fn v_start(&self) -> f64 {
        1e-4 * self.v_max
    }
}

/// Iterations of the Rayleigh-functional iteration on T (it converges cubically: 2 to 4 from a
/// dense eigenvalue, up to about 10 from a prediction).
pub(super) const NEP_ITERATIONS: usize = 40;
/// Relative change of lambda at which the iteration stops.
pub(super) const NEP_TOLERANCE: f64 = 1e-13;
/// Relative step below which an iteration whose steps stopped shrinking is taken as converged
/// to round-off (see [`NEP_TOLERANCE`]).
pub(super) const NEP_STAGNATION: f64 = 1e-10;
/// Scan steps at most (each at least the smallest step: a bound, never reached in practice).
pub(super) const MAX_SCAN_STEPS: usize = 100_000;
/// How far inside the stable side a left-out mode's estimate must stay (as in section 10).
pub(super) const TRUNCATION_SAFETY: f64 = 4.0;
/// A root whose polishing fails is dropped when its damping ratio exceeds this (it is far from
/// the boundary and is followed again once it can be polished).
pub(super) const DROP_DAMPING: f64 = 0.5;
/// The largest relative size of the neglected terms at which a left-out mode's second-order
/// estimate is trusted (beyond it the mode is too strongly coupled: scan on more modes).
pub(super) const MAX_MIXING: f64 = 0.25;
/// Safety factor on the first-order truncation shift of a branch.
pub(super) const SHIFT_SAFETY: f64 = 2.0;
/// Bisection steps locating the birth of a root on the unstable side.
pub(super) const REFINE_ITERATIONS: usize = 60;
