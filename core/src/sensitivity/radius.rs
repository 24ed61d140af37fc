//! The gradient of the minimum steering radius (docs/model.md sections 3 and 13).

use super::roots::{l1, minus, Grad};
use super::{Event, NotDifferentiable, TRUST_RADIUS};
use crate::settings::Design;

/// One ply's smallest radius R_k = s / (|Delta| c_k) (Delta = T1_k - T0_k in radians, c_k the
/// largest |cos theta| on its path), its gradient over the design's variables and, when c_k is
/// taken at an end of the path, the gap |cos theta_root| - |cos theta_tip| with its gradient
/// (the ends swap there, a kink).
struct PlyRadius {
    radius: f64,
    gradient: Grad,
    ends: Option<(f64, Grad)>,
}

fn ply_radius(design: &Design, k: usize, span: f64) -> PlyRadius {
    let plies = design.layup.len();
    let (t0, t1) = design.tow(k);
    let a = (design.layup[k] + t0).to_radians();
    let b = (design.layup[k] + t1).to_radians();
    let delta = b - a;
    let zero = vec![[0.0; 2]; plies];
    if delta == 0.0 {
        return PlyRadius {
            radius: f64::INFINITY,
            gradient: zero,
            ends: None,
        };
    }
    let pi = std::f64::consts::PI;
    let (lo, hi) = (a.min(b), a.max(b));
    let along_span = (lo / pi).ceil() <= (hi / pi).floor();
    let per_degree = pi / 180.0;
    let mut gradient = zero.clone();
    // ln R = ln s - ln |Delta| - ln c: d/dT0 of -ln |Delta| is 1 / Delta, d/dT1 is -1 / Delta;
    // at an end, d(-ln |cos theta_e|)/d theta_e = tan theta_e.
    let (ca, cb) = (a.cos().abs(), b.cos().abs());
    let (c, d0, d1, ends) = if along_span {
        (1.0, 1.0 / delta, -1.0 / delta, None)
    } else {
        // The gap |cos a| - |cos b| and its gradient: d|cos t|/dt = -sgn(cos t) sin t.
        let mut g = zero.clone();
        g[k] = [
            -a.cos().signum() * a.sin() * per_degree,
            b.cos().signum() * b.sin() * per_degree,
        ];
        if ca >= cb {
            (ca, 1.0 / delta + a.tan(), -1.0 / delta, Some((ca - cb, g)))
        } else {
            (cb, 1.0 / delta, -1.0 / delta + b.tan(), Some((ca - cb, g)))
        }
    };
    let radius = span / (delta.abs() * c);
    gradient[k] = [radius * d0 * per_degree, radius * d1 * per_degree];
    PlyRadius {
        radius,
        gradient,
        ends,
    }
}

/// The design's steering radius min_k R_k, its gradient per ply and, for a design whose plies
/// share one T0/T1 pair, its gradient with respect to that pair. Not differentiable where every
/// fibre is straight (no finite radius), or when, to first order within [`TRUST_RADIUS`] of the
/// design, the smallest radius passes to another ply or the critical ply's largest |cos theta|
/// passes from one end of its path to the other (the path's kinks; a multiple of 180 degrees
/// entering the path at an end is not one: R is continuously differentiable there). Plies whose
/// radii are the same function of a shared pair (layup angles equal modulo 180 degrees, or paths
/// that both pass through a multiple of 180 degrees) tie for good: the per-ply gradient does not
/// exist, the shared one does.
pub(super) fn min_radius_gradient(design: &Design, span: f64) -> RadiusGradients {
    let plies: Vec<PlyRadius> = (0..design.layup.len())
        .map(|k| ply_radius(design, k, span))
        .collect();
    let Some(k) = (0..plies.len())
        .filter(|&k| plies[k].radius.is_finite())
        .min_by(|&i, &j| plies[i].radius.total_cmp(&plies[j].radius))
    else {
        return RadiusGradients {
            value: None,
            per_ply: Err(NotDifferentiable::StraightFibres),
            shared: Err(NotDifferentiable::StraightFibres),
        };
    };
    let best = &plies[k];
    let near = |event: Event, distance: f64| {
        (distance < TRUST_RADIUS)
            .then(|| NotDifferentiable::near(event, distance).with_local(&best.gradient))
    };
    let sum = |g: &Grad| -> [f64; 2] { g.iter().fold([0.0, 0.0], |[a, b], [c, d]| [a + c, b + d]) };
    let mut ends = None;
    if let Some((gap, g)) = &best.ends {
        ends = near(Event::PathEnds { ply: k }, gap.abs() / l1(g).max(1e-300));
    }
    let mut per_ply = ends.clone().map_or(Ok(best.gradient.clone()), Err);
    let mut shared = ends.map_or(Ok(sum(&best.gradient)), Err);
    for (j, other) in plies.iter().enumerate() {
        if j == k || !other.radius.is_finite() {
            continue;
        }
        let gap = other.radius - best.radius;
        let event = || Event::PlyTie { ply: k, other: j };
        let change = minus(&other.gradient, &best.gradient);
        if per_ply.is_ok() {
            if let Some(e) = near(event(), gap / l1(&change).max(1e-300)) {
                per_ply = Err(e);
            }
        }
        let [c0, c1] = sum(&change);
        // Two plies whose radii are the same function of a shared pair (equal values and
        // derivatives: paths equal modulo 180 degrees, or both through a multiple of 180 degrees,
        // where R = s / |T1 - T0|) do not make a kink of the shared pair.
        let [b0, b1] = sum(&best.gradient);
        let same = gap.abs() <= 1e-12 * best.radius
            && c0.abs() + c1.abs() <= 1e-9 * (b0.abs() + b1.abs()).max(1e-300);
        if shared.is_ok() && !same {
            if let Some(e) = near(event(), gap / (c0.abs() + c1.abs()).max(1e-300)) {
                shared = Err(e);
            }
        }
    }
    RadiusGradients {
        value: Some(best.radius),
        per_ply,
        shared,
    }
}

/// What [`min_radius_gradient`] returns.
pub(super) struct RadiusGradients {
    /// The smallest radius (m), `None` when every fibre is straight.
    pub(super) value: Option<f64>,
    /// Its gradient per ply.
    pub(super) per_ply: Result<Grad, NotDifferentiable>,
    /// Its gradient with respect to a shared T0/T1 pair.
    pub(super) shared: Result<[f64; 2], NotDifferentiable>,
}
