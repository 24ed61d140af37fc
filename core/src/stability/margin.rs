//! The stability margin at one airspeed, from the roots of the full model: over the converged
//! part of the Ritz spectrum (what the stability answer is about) and over every root.

use serde::{Deserialize, Serialize};

use super::qep::{grown, Workspace};
use crate::eig;
use crate::error::NumericalError;
use crate::linalg;
use crate::system::ModalSystem;

/// The upper end (Hz) of the converged part of the Ritz spectrum of a model with these in-vacuo
/// natural frequencies (ascending): f_{n/2} (0-based) of the n modes. Rayleigh-Ritz frequencies
/// converge from the bottom of the spectrum; those in its upper half are not converged in M
/// (docs/model.md section 10, "Unconverged modes"), and `PlateModel::analyse` checks a flutter
/// above this bound by repeating it at another M.
pub fn converged_bound_hz(natural_frequencies_hz: &[f64]) -> f64 {
    natural_frequencies_hz
        .get(natural_frequencies_hz.len() / 2)
        .copied()
        .unwrap_or(f64::INFINITY)
}

/// The stability margin at one airspeed.
///
/// `min_damping_ratio`, `max_growth_rate` and `dominant_frequency_hz` are taken over the
/// **converged roots**: the oscillatory roots with frequency |Im lambda| / 2 pi at most
/// `converged_below_hz` ([`converged_bound_hz`]) and the real roots with |lambda| / 2 pi at most
/// that (a divergence root passes through 0). The roots above it belong to the upper half of
/// the Ritz spectrum: on the paper's plate at 25 m/s the least-damped root of all is a 29.7 kHz
/// Ritz mode with damping ratio 5e-5 and the slowest decay (Re lambda = -9.7 1/s), while over
/// the converged roots (below 1,203 Hz) the slowest decay is the 39.5 Hz flutter mode
/// (Re lambda = -18.4 1/s, damping ratio 0.074). Strip-theory damping is nearly independent of
/// frequency in absolute terms, so damping *ratios* fall like 1/omega and the least-damped
/// converged root is near the top of the converged band (1,013 Hz, 0.0041, there): the growth
/// rate and its frequency are the figures that pick out the critical mode. The all-roots figures
/// are kept under names that say so.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Margin {
    /// Airspeed (m/s).
    pub speed: f64,
    /// Upper frequency (Hz) of the converged roots.
    pub converged_below_hz: f64,
    /// Smallest damping ratio -Re lambda / |lambda| over the converged oscillatory roots
    /// (+inf when there is none).
    pub min_damping_ratio: f64,
    /// Largest real part (1/s) of any converged root: positive when unstable.
    pub max_growth_rate: f64,
    /// Frequency (Hz) of the converged root with the largest real part (0 for a real root).
    pub dominant_frequency_hz: f64,
    /// Smallest damping ratio over every oscillatory root, converged or not.
    pub all_roots_min_damping_ratio: f64,
    /// Largest real part (1/s) of every root, converged or not.
    pub all_roots_max_growth_rate: f64,
    /// Frequencies (Hz) of every oscillatory root, ascending.
    pub frequencies_hz: Vec<f64>,
}

/// All roots of the full model at speed `v`, from the balanced modal state matrix (similar to
/// S(V) of paper Eq. 20), summarised as a stability margin over the converged roots and over
/// all of them ([`Margin`]).
///
/// ```
/// use towsteer_core::{stability, Design, PlateModel, Settings};
/// let model = PlateModel::new(Settings::default()).unwrap();
/// let modal = model.modal(&Design::c1()).unwrap();
/// let m = stability::margin(&modal, 25.0).unwrap();
/// assert!(m.max_growth_rate < 0.0);
/// // The slowest-decaying converged root is the flutter mode (39.5 Hz); of all roots it is a
/// // 29.7 kHz Ritz mode with damping ratio 5e-5.
/// assert!((m.dominant_frequency_hz - 39.47).abs() < 0.01);
/// assert!(m.all_roots_max_growth_rate > m.max_growth_rate);
/// assert!(m.all_roots_min_damping_ratio < 1e-4 && m.min_damping_ratio > 0.004);
/// assert!(stability::margin(&modal, 35.0).unwrap().max_growth_rate > 0.0); // flutter at 31.15
/// ```
pub fn margin(sys: &ModalSystem, v: f64) -> Result<Margin, NumericalError> {
    linalg::clear_upper_vector_state();
    let n = sys.n;
    let mut ws = Workspace::new(n);
    let s = sys.state_matrix(v, n);
    let a = grown(&mut ws.state, 4 * n * n);
    for i in 0..2 * n {
        for j in 0..2 * n {
            a[i * 2 * n + j] = s[(i, j)];
        }
    }
    eig::eigenvalues(a, 2 * n, &mut ws.eigs[..2 * n], &mut ws.eig)?;
    let bound = converged_bound_hz(&sys.natural_frequencies_hz());
    Ok(margin_of_roots(
        v,
        bound,
        ws.eigs[..2 * n].iter().map(|l| (l.re, l.im)),
    ))
}

/// The [`Margin`] at speed `v` of the roots (Re, Im) of a state matrix, the converged set being
/// the roots at or below `bound` Hz ([`converged_bound_hz`]): the summary of [`margin`], for
/// any state matrix (the C API's unsteady model uses it on the augmented one).
pub fn margin_of_roots(v: f64, bound: f64, roots: impl Iterator<Item = (f64, f64)>) -> Margin {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut out = Margin {
        speed: v,
        converged_below_hz: bound,
        min_damping_ratio: f64::INFINITY,
        max_growth_rate: f64::NEG_INFINITY,
        dominant_frequency_hz: 0.0,
        all_roots_min_damping_ratio: f64::INFINITY,
        all_roots_max_growth_rate: f64::NEG_INFINITY,
        frequencies_hz: Vec::new(),
    };
    for (re, im) in roots {
        let norm = re.hypot(im);
        let frequency = im.abs() / two_pi;
        let converged = if im == 0.0 {
            norm / two_pi <= bound
        } else {
            frequency <= bound
        };
        out.all_roots_max_growth_rate = out.all_roots_max_growth_rate.max(re);
        if converged && re > out.max_growth_rate {
            out.max_growth_rate = re;
            out.dominant_frequency_hz = frequency;
        }
        if im > 0.0 {
            let zeta = -re / norm;
            out.all_roots_min_damping_ratio = out.all_roots_min_damping_ratio.min(zeta);
            if converged {
                out.min_damping_ratio = out.min_damping_ratio.min(zeta);
            }
            out.frequencies_hz.push(frequency);
        }
    }
    out.frequencies_hz.sort_by(f64::total_cmp);
    out
}
