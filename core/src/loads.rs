//! Root loads of the plate: the shear force, bending moment and torque at the clamped root, by
//! force summation of the Ritz model's distributed aerodynamic and inertial loads
//! (docs/model.md section 13).
//!
//! Per unit span, with the plunge z = sum_k q_k0 f_k (positive down) and the twist
//! theta = sum_k q_k1 f_k / c (nose up) of docs/model.md section 5, the strip carries the lift
//! (up) and the moment (nose up) about the reference axis
//!
//! L = 1/2 rho c a_w (V^2 theta + V z' + V w_g),
//! M = 1/2 rho c^2 [e a_w (V^2 theta + V z' + V w_g) + M_thetadot c V theta' / 4],
//!
//! (' = d/dt here) and the inertial (d'Alembert) loads m z'' (up, m = rho_m h c) and
//! -I theta'' (nose up, I = rho_m h c^3 / 12). The plate transmits to its root
//!
//! shear F = int_0^s (L + m z'') dx          (N, up),
//! bending moment M_b = int_0^s x (L + m z'') dx   (N m, tip up),
//! torque T = int_0^s (M - I theta'') dx      (N m, nose up),
//!
//! the resultants that the clamp must balance: with -F, -M_b and -T applied at the root the
//! whole plate is in equilibrium under the loads of the model, exactly. The integrals use the
//! model's own Gauss rule, on which B, C and G are assembled.
//!
//! With chordwise bending (N > 2 chordwise terms) z and theta are the least-squares heave and
//! pitch of each strip. The chordwise-bending functions g_n (n >= 2) have zero mean and zero
//! first moment over the chord, so they carry no aerodynamic load and their inertia has no
//! resultant force or moment about the axis (docs/model.md section 15): their coefficients in
//! every row are zero, and these are the plate's whole root loads.
//!
//! ```
//! use towsteer_core::{loads::RootLoads, Design, PlateModel, Settings};
//! let model = PlateModel::new(Settings::default()).unwrap();
//! let loads = RootLoads::new(&model, &Design::c1()).unwrap();
//! let n = model.dofs();
//! // A uniform 1 m/s upward gust at 20 m/s on the plate at rest: lift only, F = rho V w_g c int a_w / 2.
//! let (zero, m) = (vec![0.0; n], model.settings().terms);
//! let r = loads.of_motion(20.0, 1.0, &zero, &zero, &zero);
//! let s = model.settings();
//! let lift = 0.5 * s.air_density * 20.0 * s.chord * s.lift_slope * s.span * 0.75;
//! assert!((r.shear - lift).abs() < 1e-12 * lift);
//! assert!(r.torque > 0.0 && m == 12); // nose up: the lift acts ahead of the axis
//! ```

use crate::aero::strip::StripTheory;
use crate::error::{Error, SystemError};
use crate::plate::PlateModel;
use crate::settings::Design;
use crate::structure::basis::SpanwiseBasis;
use crate::structure::laminate::Laminate;

/// The loads at the root: what the plate transmits to its clamp.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RootLoad {
    /// Shear force (N), positive up.
    pub shear: f64,
    /// Bending moment (N m), positive tip up: the moment about the root chord of the upward
    /// loads outboard.
    pub bending_moment: f64,
    /// Torque (N m) about the reference axis (mid-chord), positive nose up.
    pub torque: f64,
}

/// The root loads as linear forms at one airspeed: each load is
/// `q . on_q + q' . on_qd + q'' . on_qdd + gust * on_gust` (rows of length N M, in the order
/// shear, bending moment, torque).
#[derive(Debug, Clone, PartialEq)]
pub struct LoadRows {
    /// Coefficients of the generalised coordinates q.
    pub on_q: [Vec<f64>; 3],
    /// Coefficients of the generalised velocities q'.
    pub on_qd: [Vec<f64>; 3],
    /// Coefficients of the generalised accelerations q''.
    pub on_qdd: [Vec<f64>; 3],
    /// Coefficients of the upward gust velocity w_g (m/s).
    pub on_gust: [f64; 3],
}

/// The root loads of one design: the spanwise integrals of the basis against 1, x, a_w and
/// x a_w, computed once, and the strip and inertia constants.
#[derive(Debug, Clone, PartialEq)]
pub struct RootLoads {
    terms: usize,
    /// Degrees of freedom N M.
    dofs: usize,
    /// int_0^s f_k dx (m).
    f: Vec<f64>,
    /// int_0^s x f_k dx (m^2).
    xf: Vec<f64>,
    /// int_0^s a_w f_k dx (m).
    af: Vec<f64>,
    /// int_0^s x a_w f_k dx (m^2).
    xaf: Vec<f64>,
    /// int_0^s a_w dx (m).
    a: f64,
    /// int_0^s x a_w dx (m^2).
    xa: f64,
    chord: f64,
    eccentricity: f64,
    pitch_damping: f64,
    air_density: f64,
    /// m = rho_m h c (kg/m).
    mass_per_span: f64,
    /// I = rho_m h c^3 / 12 (kg m).
    inertia_per_span: f64,
    /// -D11(0) c f_k''(0) / s^2: the mode-displacement root bending moment per q_k0.
    root_curvature: Vec<f64>,
}

impl RootLoads {
    /// The root loads of `design` on the plate `model` (its settings, Gauss rule and strip
    /// theory).
    ///
    /// The Ritz space must be the one of docs/model.md sections 4 and 15 (N M coordinates:
    /// plunge, twist, then chordwise bending); any other is refused with [`SystemError::Shape`].
    pub fn new(model: &PlateModel, design: &Design) -> Result<Self, Error> {
        design.validate()?;
        let s = model.settings();
        let m = s.terms;
        if model.dofs() != s.dofs() || model.quadrature().dofs() != s.dofs() {
            return Err(SystemError::Shape {
                name: "the Ritz space of the root loads (N M: plunge, twist, chordwise bending)",
                rows: model.dofs(),
                cols: model.dofs(),
                n: s.dofs(),
            }
            .into());
        }
        let quad = model.quadrature();
        let strip = StripTheory::of(s);
        let (span, chord) = (s.span, s.chord);
        let (mut f, mut xf, mut af, mut xaf) =
            (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        let (mut a, mut xa) = (0.0, 0.0);
        for (p, (&xi, &w)) in quad.basis.points.iter().zip(&quad.weights).enumerate() {
            // dx = s dxi, x = s xi.
            let (w1, wx) = (w * span, w * span * span * xi);
            let aw = strip.lift_slope_at(xi);
            a += w1 * aw;
            xa += wx * aw;
            for k in 0..m {
                let fk = quad.basis.value(p, k);
                f[k] += w1 * fk;
                xf[k] += wx * fk;
                af[k] += w1 * aw * fk;
                xaf[k] += wx * aw * fk;
            }
        }
        let rho_h = s.surface_density(design.plies());
        let d11 = Laminate::new(s, design).bending_at(0.0)[0];
        let root = SpanwiseBasis::new(m, &[0.0]);
        let root_curvature = root
            .d2f
            .iter()
            .map(|d2| -d11 * chord * d2 / (span * span))
            .collect();
        Ok(Self {
            terms: m,
            dofs: s.dofs(),
            f,
            xf,
            af,
            xaf,
            a,
            xa,
            chord,
            eccentricity: s.eccentricity,
            pitch_damping: s.pitch_damping,
            air_density: s.air_density,
            mass_per_span: rho_h * chord,
            inertia_per_span: rho_h * chord.powi(3) / 12.0,
            root_curvature,
        })
    }

    /// Number of generalised coordinates N M.
    pub fn dofs(&self) -> usize {
        self.dofs
    }

    /// The loads at airspeed `speed` (m/s) as linear forms of q, q', q'' and the gust.
    pub fn rows(&self, speed: f64) -> LoadRows {
        let m = self.terms;
        let n = self.dofs;
        let (rho, c, e, v) = (self.air_density, self.chord, self.eccentricity, speed);
        let half = 0.5 * rho * c;
        let mut on_q = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut on_qd = on_q.clone();
        let mut on_qdd = on_q.clone();
        for k in 0..m {
            // Lift from the twist q_k1 (theta = f_k / c) and from the plunge rate q_k0'.
            let (lift_q, lift_qd) = (half * v * v / c * self.af[k], half * v * self.af[k]);
            let (moment_q, moment_qd) = (half * v * v / c * self.xaf[k], half * v * self.xaf[k]);
            on_q[0][m + k] = lift_q;
            on_q[1][m + k] = moment_q;
            on_q[2][m + k] = c * e * lift_q;
            on_qd[0][k] = lift_qd;
            on_qd[1][k] = moment_qd;
            on_qd[2][k] = c * e * lift_qd;
            // Pitch damping: 1/2 rho c^3 M_thetadot V theta' / 4, theta' = f_k q_k1' / c.
            on_qd[2][m + k] = half * c * self.pitch_damping * v / 4.0 * self.f[k];
            // Inertia: m z'' up, -I theta'' nose up.
            on_qdd[0][k] = self.mass_per_span * self.f[k];
            on_qdd[1][k] = self.mass_per_span * self.xf[k];
            on_qdd[2][m + k] = -self.inertia_per_span / c * self.f[k];
        }
        let gust_lift = half * v * self.a;
        let on_gust = [gust_lift, half * v * self.xa, c * e * gust_lift];
        LoadRows {
            on_q,
            on_qd,
            on_qdd,
            on_gust,
        }
    }

    /// The root loads of the motion q, q', q'' (each of length N M) at airspeed `speed` (m/s) in
    /// the upward gust `gust` (m/s).
    pub fn of_motion(&self, speed: f64, gust: f64, q: &[f64], qd: &[f64], qdd: &[f64]) -> RootLoad {
        let r = self.rows(speed);
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let load = |i: usize| {
            dot(&r.on_q[i], q) + dot(&r.on_qd[i], qd) + dot(&r.on_qdd[i], qdd) + r.on_gust[i] * gust
        };
        RootLoad {
            shear: load(0),
            bending_moment: load(1),
            torque: load(2),
        }
    }

    /// The root bending moment by the mode-displacement method: -(D11 c z'' + 2 D16 c theta')
    /// at x = 0 from the basis's second derivatives (theta' = 0 at the clamp, where every f_k'
    /// vanishes), in the sign of [`RootLoad::bending_moment`]. It is not what [`RootLoads`]
    /// reports: the Ritz solution satisfies equilibrium only in the weak sense, so this moment
    /// differs from the resultant of the model's loads at finite M (docs/model.md section 13).
    pub fn mode_displacement_bending_moment(&self, q: &[f64]) -> f64 {
        self.root_curvature.iter().zip(q).map(|(a, b)| a * b).sum()
    }
}
