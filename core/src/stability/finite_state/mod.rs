//! The tracked flutter search of the finite-state unsteady model (docs/model.md section 12),
//! built like the quasi-steady search of section 10 but on the model's own eigenproblem.
//!
//! Eliminating the lag states leaves the nonlinear eigenproblem of the n modal coordinates
//! T(lambda, V) r = 0 (`ModalMatrices`), whose roots are the finite-state matrix's eigenvalues
//! other than its lag poles. The search:
//!
//! 1. **Scan** the Galerkin projection on the leading K wet modes (default 6): at each speed
//!    all eigenvalues of its minimal finite-state matrix (order 2K + 2r, dense), matched to the
//!    branches' predictions (a step whose matching is ambiguous is shortened), each polished on
//!    T_K by two-sided Rayleigh-functional iteration, which also gives the left and right vectors
//!    and so dlambda/dV = -y^H T_V x / y^H T_lambda x. The trapezoid residual of every branch that
//!    matters sizes the steps, as in section 10.
//! 2. **Candidates** from the cubic Hermite interpolant of each branch's margin
//!    m = Re lambda + zeta |lambda| on each accepted step: a sign change, an interior maximum within
//!    the hump margin, a branch rising near the boundary at the ceiling.
//! 3. **Confirmation on the full model**: the candidate is lifted to all n modes and followed on
//!    T_n; its maximum and crossing are located there, so the reported speed is a root of the
//!    full model.
//! 4. **Validity of the reduction**: at checkpoints (the first speed, doubling speeds, the
//!    ceiling, every candidate) every left-out mode's root, estimated to second order in its
//!    coupling from its own diagonal term T_jj, must stay clear of the boundary, and every
//!    branch's first-order truncation shift (the Schur complement on the left-out modes) must be
//!    small against its distance from the boundary or the hump margin. When a check fails, the
//!    modes that failed are added to the scanned set (which grows by at least k/4 modes, two at
//!    least, up to all n modes), and the scan on it takes over at the last speed where every
//!    check passed.
//!
//! A real root on the unstable side below the first divergence can only be one of a pair that
//! crossed the axis unseen (too heavily damped to be followed, near the origin): it starts the
//! birth search, by bisection on the full model's dense envelope with the real roots included.

mod birth;
mod checks;
mod confirm;
mod coupling;
mod hump;
mod nep;
mod options;
mod scan;
#[cfg(test)]
mod tests;

use faer::Mat;
use num_complex::Complex64;

use crate::aero::finite_state::{AnalysisParts, ModalMatrices, UnsteadySystem};
use crate::error::Error;
use crate::stability::scan::{grow_scanned, scan_order};
use crate::stability::{divergence_speed, lower, FlutterPoint, StabilityResult};
use crate::system::ModalSystem;
use scan::{Outcome, Resume, Scan};

pub(crate) use hump::hump;
pub(crate) use options::Search;

/// The flutter point of the finite-state model with the matrices `wet` (in the wet modes,
/// [`ModalMatrices::wet`]) and the number of speeds at which an
/// eigenproblem was solved.
pub(crate) fn flutter(
    wet: &ModalMatrices,
    opts: &Search,
) -> Result<(Option<FlutterPoint>, usize), Error> {
    flutter_taking_over(wet, opts).map(|(f, speeds, _)| (f, speeds))
}

/// [`flutter`], with the number of repeated scans that took over from a failed one.
fn flutter_taking_over(
    wet: &ModalMatrices,
    opts: &Search,
) -> Result<(Option<FlutterPoint>, usize, usize), Error> {
    let n = wet.n;
    let k = if opts.scan_modes == 0 {
        n
    } else {
        opts.scan_modes.min(n)
    };
    // As in the quasi-steady search (docs/model.md section 12, step 5): a failed scan's answer
    // stands up to its last passed check, where a scan on more modes takes over, with the modes
    // that failed first in a reordered model.
    let mut scanned: Vec<usize> = (0..k).collect();
    let mut speeds = 0;
    let mut resume: Option<Resume> = None;
    let mut take_overs = 0;
    loop {
        let k = scanned.len();
        let order = scan_order(&scanned, n);
        let reordered = (scanned[k - 1] != k - 1).then(|| wet.reordered(&order));
        let model = reordered.as_ref().unwrap_or(wet);
        let scan_sys = UnsteadySystem::scanning(model, k)?;
        let mut scan = Scan::new(&scan_sys, model, opts);
        let resumed = resume.is_some();
        let outcome = scan.run(resume.as_ref())?;
        speeds += scan.speeds;
        // A scan that took over and went on past its first speed.
        take_overs += usize::from(
            resumed && matches!(outcome, Outcome::Done(_) | Outcome::Refine(Some(_), _)),
        );
        match outcome {
            Outcome::Done(f) => return Ok((f, speeds, take_overs)),
            Outcome::Refine(from, failing) => {
                // A scan that fails before any check of its own passed keeps the earlier
                // take-over point.
                if from.is_some() {
                    resume = from;
                }
                grow_scanned(&mut scanned, failing.into_iter().map(|j| order[j]), n);
            }
            Outcome::FromRest => resume = None,
        }
    }
}

/// [`UnsteadySystem::analyse`] on the parts of the search.
pub(crate) fn analyse_parts(
    parts: &AnalysisParts,
    v_max: f64,
    zeta: f64,
) -> Result<StabilityResult, Error> {
    analyse_parts_with(parts, v_max, zeta, None)
}

/// What the analyses at every required damping ratio share (up to one ceiling): the divergence
/// speed, the search at zero damping (its flutter point and speeds), which caps the speed at
/// any requirement, and the first damping peak of every branch below the zero-damping
/// instability ([`hump::first_peaks`]).
pub(crate) struct ZeroDamping {
    divergence: Option<f64>,
    flutter: Option<FlutterPoint>,
    speeds: usize,
    peaks: Vec<(f64, FlutterPoint)>,
}

impl ZeroDamping {
    /// The zero-damping search of `parts` up to `v_max`, and the peaks below its instability.
    pub(crate) fn of(parts: &AnalysisParts, v_max: f64) -> Result<Self, Error> {
        let divergence = divergence_speed(&parts.wet_modal, v_max)?;
        let (flutter, speeds) = flutter_given(parts, v_max, 0.0, divergence)?;
        let v_top = flutter
            .map(|f| f.speed)
            .into_iter()
            .chain(divergence)
            .fold(v_max, f64::min);
        let peaks = hump::first_peaks(
            &parts.wet,
            crate::stability::converged_bound_hz(&parts.natural_frequencies_hz),
            v_top,
        )?;
        Ok(Self {
            divergence,
            flutter,
            speeds,
            peaks,
        })
    }
}

/// [`analyse_parts`] with what the analyses at every requirement share already computed
/// (`zero`, of the same `v_max`; computed here when `None` and `zeta` > 0), as when the speeds
/// at several requirements are wanted.
pub(crate) fn analyse_parts_with(
    parts: &AnalysisParts,
    v_max: f64,
    zeta: f64,
    zero: Option<&ZeroDamping>,
) -> Result<StabilityResult, Error> {
    let computed;
    let zero = match zero {
        None if zeta > 0.0 => {
            computed = ZeroDamping::of(parts, v_max)?;
            Some(&computed)
        }
        z => z,
    };
    let divergence_speed = match zero {
        Some(z) => z.divergence,
        None => divergence_speed(&parts.wet_modal, v_max)?,
    };
    let zero = zero.filter(|_| zeta > 0.0);
    let (flutter, scan_speeds) = match zero {
        // Under a requirement the speed is the lowest at which a branch is at most zeta_req
        // while losing damping (docs/model.md section 12, "Under a requirement"): a fall to
        // zeta_req from above (the tracked search), or a peak at or below zeta_req of a branch
        // that never rose above it (on the full model's grid up to the zero-damping
        // instability); capped by the zero-damping instability, so the speed never exceeds the
        // one at zeta = 0 and never rises with zeta_req.
        Some(zero) => {
            let at_zero = zero.flutter;
            let (flutter, more) = match flutter_given(parts, v_max, zeta, divergence_speed) {
                Ok(found) => found,
                // Failed somewhere below the ceiling: when the plate flutters at zero damping
                // below that, only the speeds up to there matter, and the failure stands only if
                // it recurs in the search repeated with that ceiling.
                Err(e) => match at_zero {
                    Some(f0) => {
                        flutter_given(parts, f0.speed, zeta, divergence_speed).map_err(|_| e)?
                    }
                    None => return Err(e),
                },
            };
            let peak = hump::peak_below(&zero.peaks, zeta);
            (lower(lower(flutter, peak), at_zero), zero.speeds + more)
        }
        None => flutter_given(parts, v_max, zeta, divergence_speed)?,
    };
    Ok(StabilityResult {
        flutter,
        divergence_speed,
        natural_frequencies_hz: parts.natural_frequencies_hz.clone(),
        v_max,
        scan_speeds,
        unconverged: None,
        limited_by: None,
    })
}

/// The tracked finite-state search alone at required damping `zeta` (no zero-damping cap) for a
/// model whose lowest divergence speed below `v_max` is `divergence`.
fn flutter_given(
    parts: &AnalysisParts,
    v_max: f64,
    zeta: f64,
    divergence: Option<f64>,
) -> Result<(Option<FlutterPoint>, usize), Error> {
    flutter(&parts.wet, &Search::new(v_max, zeta, divergence))
}

impl UnsteadySystem {
    /// Flutter (the tracked search of the finite-state model on its leading modes with
    /// checks of the reduction and confirmation on all modes, docs/model.md section 12),
    /// divergence (the static problem, where C(0) = 1: det(Omega^2 + rho V^2 Wt) = 0) and the
    /// natural frequencies, with the ceiling `v_max` and required damping ratio `zeta`.
    pub fn analyse(&self, v_max: f64, zeta: f64) -> Result<StabilityResult, Error> {
        use crate::settings::{in_range, limits, within};
        within("v_max", v_max, limits::V_MAX)?;
        let (lo, hi) = limits::DAMPING_REQUIRED;
        in_range("damping_required", zeta, lo, hi)?;
        let wet = self.matrices().wet()?;
        let wet_modal = ModalSystem {
            n: self.dofs(),
            omega2: wet.omega2.clone(),
            b: wet.da.clone(),
            c: wet.wt.clone(),
            phi: Mat::zeros(0, self.dofs()),
            rho: self.air_density(),
        };
        let parts = AnalysisParts {
            natural_frequencies_hz: self.natural_frequencies_hz(),
            wet_modal,
            wet,
        };
        analyse_parts(&parts, v_max, zeta)
    }

    /// The root of the finite-state model at speed `v` nearest `lambda` (an eigenvalue of the
    /// state matrix from a dense solve), polished on the model's nonlinear eigenproblem
    /// T(lambda) r = 0 of the n modal coordinates (docs/model.md section 12), whose round-off is
    /// near the backward error of T rather than of the dense solve: `None` when the iteration
    /// does not converge (keep the dense root then).
    pub fn polish_root(&self, v: f64, lambda: Complex64) -> Option<Complex64> {
        nep::polish(self.matrices(), v, lambda)
    }
}

/// The brute-force references of the tracked search, for the tests (cargo feature `testing`).
#[cfg(feature = "testing")]
impl UnsteadySystem {
    /// The brute-force reference of the tracked search: the dense scan
    /// ([`crate::stability::state::state_flutter`]) of
    /// the full minimal realisation on a uniform grid of step `step` from `step` to `v_max`,
    /// every root near the boundary polished on T(lambda) ([`UnsteadySystem::polish_root`]),
    /// with the number of eigen solves. Slow (one dense solve of order 2n + 2r a speed); the
    /// tests compare [`UnsteadySystem::analyse`] with it.
    pub fn dense_flutter(
        &self,
        v_max: f64,
        zeta: f64,
        step: f64,
    ) -> Result<(Option<FlutterPoint>, usize), Error> {
        use crate::stability::state::{state_flutter_polished, StateScan};
        let scan = StateScan {
            v_min: step,
            v_max,
            step,
            damping_required: zeta,
        };
        let dim = self.minimal_state_dim();
        Ok(state_flutter_polished(
            dim,
            |v, s| self.write_minimal_state_matrix(v, s),
            |v, z| self.polish_root(v, z).unwrap_or(z),
            &scan,
        )?)
    }

    /// The largest Re lambda + zeta |lambda| over the oscillatory roots of the minimal
    /// finite-state matrix at `v` (dense, the roots within 1e-6 of the spectrum's scale of the
    /// boundary polished by [`UnsteadySystem::polish_root`]), with that scale.
    pub fn envelope(&self, v: f64, zeta: f64) -> Result<(f64, f64), Error> {
        use crate::error::NumericalError;
        let dim = self.minimal_state_dim();
        let mut s = self.minimal_state_matrix(v);
        let mut eigs = vec![Complex64::new(0.0, 0.0); dim];
        crate::eig::eigenvalues(
            &mut s,
            dim,
            &mut eigs,
            &mut crate::eig::EigWorkspace::new(dim),
        )
        .map_err(NumericalError::from)?;
        let scale = eigs.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let g = eigs
            .iter()
            .filter(|z| z.im > 1e-9 * scale.max(1.0))
            .map(|&z| {
                let z = if z.re + zeta * z.norm() > -1e-6 * scale {
                    self.polish_root(v, z).unwrap_or(z)
                } else {
                    z
                };
                z.re + zeta * z.norm()
            })
            .fold(f64::NEG_INFINITY, f64::max);
        Ok((g, scale))
    }
}
