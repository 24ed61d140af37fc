//! Test support (cargo feature `testing`; not an API): designs and settings drawn over the whole
//! accepted range ([`crate::settings::limits`]): scales log-uniformly, the rest uniformly, in a
//! fixed order so that a seed and an index name one design for good. Shared by the flutter
//! oracles of the integration tests and the timing example `core/examples/time_wide.rs`, which
//! differ only in how they choose M.
//!
//! The box of settings is wider than what the interfaces accept: the bounds that involve the
//! layup and the design (thickness over chord, mass ratio, the stiffness ratio at the ceiling;
//! docs/model.md section 11) reject about half of its draws, which [`accepted`] tells.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::error::Error;
use crate::plate::PlateModel;
use crate::settings::{limits, Design, Settings};

/// Whether the interfaces accept the draw `(s, d)`: its settings, and the bounds that involve
/// its layup and its first natural frequency. Panics on any other failure.
pub fn accepted(s: &Settings, d: &Design) -> bool {
    let Ok(model) = PlateModel::new(s.clone()) else {
        return false;
    };
    match model.modal(d) {
        Ok(m) => s.validity_speed(d.plies(), m.omega2[0].sqrt()) >= s.v_max,
        Err(Error::Settings(_)) => false,
        Err(e) => panic!("{e}\n{s:?}\n{d:?}"),
    }
}

/// One draw; `terms` chooses the spanwise terms M from the generator at its place in the order.
pub fn draw(
    rng: &mut ChaCha8Rng,
    terms: impl FnOnce(&mut ChaCha8Rng) -> usize,
) -> (Settings, Design) {
    let log = |rng: &mut ChaCha8Rng, (lo, hi): (f64, f64)| -> f64 {
        rng.random_range(lo.ln()..=hi.ln()).exp()
    };
    let span = log(rng, limits::SPAN);
    let (ar_lo, ar_hi) = limits::ASPECT_RATIO;
    let chord_lo = limits::CHORD.0.max(span / ar_hi);
    let chord_hi = limits::CHORD.1.min(span / ar_lo);
    let chord = log(rng, (chord_lo, chord_hi));
    let ply_thickness = log(rng, limits::PLY_THICKNESS);
    let e1 = log(rng, limits::MODULUS);
    let e2 = log(rng, limits::MODULUS);
    let g12 = log(rng, limits::MODULUS);
    let density = log(rng, limits::DENSITY);
    let air_density = log(rng, limits::AIR_DENSITY);
    let lift_slope = log(rng, limits::LIFT_SLOPE);
    let tip_loss_exponent = log(rng, limits::TIP_LOSS_EXPONENT);
    let v_max = log(rng, limits::V_MAX);
    let nu_max = limits::NU12.1.min(0.999 * (e1 / e2).sqrt());
    let nu12 = rng.random_range(limits::NU12.0..=nu_max);
    let eccentricity = rng.random_range(limits::ECCENTRICITY.0..=limits::ECCENTRICITY.1);
    let pd_hi = limits::pitch_damping_max(eccentricity, lift_slope);
    let pitch_damping = rng.random_range(limits::PITCH_DAMPING.0..pd_hi);
    let terms = terms(rng);
    let plies = rng.random_range(1..=4);
    let layup = (0..plies).map(|_| rng.random_range(-90.0..=90.0)).collect();
    let design = Design::new(
        layup,
        rng.random_range(-90.0..=90.0),
        rng.random_range(-90.0..=90.0),
    );
    let settings = Settings {
        span,
        chord,
        ply_thickness,
        e1,
        e2,
        g12,
        nu12,
        density,
        air_density,
        lift_slope,
        tip_loss_exponent,
        eccentricity,
        pitch_damping,
        terms,
        gauss_points: Settings::default().gauss_points.max(terms + 2),
        v_max,
        ..Settings::default()
    };
    (settings, design)
}
