//! The stability margin at one airspeed, from all roots of the full model.

use serde::{Deserialize, Serialize};

use super::qep::{grown, Workspace};
use crate::eig;
use crate::error::NumericalError;
use crate::linalg;
use crate::system::ModalSystem;

/// The stability margin at one airspeed: every root of the full model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Margin {
    /// Airspeed (m/s).
    pub speed: f64,
    /// Smallest damping ratio -Re lambda / |lambda| over the oscillatory roots.
    pub min_damping_ratio: f64,
    /// Largest real part of any root (1/s): positive when unstable.
    pub max_growth_rate: f64,
    /// Frequency (Hz) of the root with the largest real part (0 for a real root).
    pub dominant_frequency_hz: f64,
    /// Frequencies (Hz) of the oscillatory roots, ascending.
    pub frequencies_hz: Vec<f64>,
}

/// All roots of the full model at speed `v`, from the balanced modal state matrix (similar to
/// S(V) of paper Eq. 20), summarised as a stability margin.
///
/// ```
/// use towsteer_core::{stability, Design, PlateModel, Settings};
/// let model = PlateModel::new(Settings::default()).unwrap();
/// let modal = model.modal(&Design::c1()).unwrap();
/// assert!(stability::margin(&modal, 25.0).unwrap().max_growth_rate < 0.0);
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
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut out = Margin {
        speed: v,
        min_damping_ratio: f64::INFINITY,
        max_growth_rate: f64::NEG_INFINITY,
        dominant_frequency_hz: 0.0,
        frequencies_hz: Vec::with_capacity(n),
    };
    for l in &ws.eigs[..2 * n] {
        if l.re > out.max_growth_rate {
            out.max_growth_rate = l.re;
            out.dominant_frequency_hz = l.im.abs() / two_pi;
        }
        if l.im > 0.0 {
            out.min_damping_ratio = out.min_damping_ratio.min(-l.re / l.norm());
            out.frequencies_hz.push(l.im / two_pi);
        }
    }
    out.frequencies_hz.sort_by(f64::total_cmp);
    Ok(out)
}
