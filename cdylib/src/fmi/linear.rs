//! The plate's linear state-space model in its generalised coordinates, for Model Exchange,
//! the root loads and the FMI 3.0 arrays.
//!
//! With the state x = [q; q'] (paper Eq. 20) and the upward gust w_g,
//!
//! x' = S(V) x + g(V) w_g,  S(V) = [0, I; K0 + V^2 C2, V B1],  g(V) = [0; V G1],
//!
//! K0 = -A^-1 E, C2 = -rho A^-1 C, B1 = -rho A^-1 B and G1 = -rho A^-1 G (docs/model.md
//! section 5), computed once per model. S and g are polynomials in V of degree 2, so every
//! derivative with respect to the states, the gust and the airspeed is exact:
//! dS/dV = [0, 0; 2 V C2, B1] and dg/dV = [0; G1]. The outputs are linear in (x, x', w_g) at a
//! given V: the tip rows act on q, the root loads ([`RootLoads`]) on q, q', q'' and w_g, with
//! q'' the lower half of x'.
//!
//! The margin outputs are eigenvalue functions of V; their derivatives are those of the roots
//! they pick (first-order perturbation of a simple eigenvalue, d lambda = w^H S'(V) v / w^H v,
//! on the balanced modal state matrix the margins are computed on).

use faer::linalg::solvers::Solve;
use faer::{c64, Mat, Side};
use towsteer_core::loads::RootLoads;
use towsteer_core::stability;
use towsteer_core::structure::basis::SpanwiseBasis;
use towsteer_core::structure::chordwise::ChordwiseBasis;
use towsteer_core::{AeroelasticSystem, Design, ModalSystem, PlateModel};

use towsteer_fmi::{GRID_CHORD_STATIONS, GRID_SPAN_STATIONS};

/// The linear model of one build (quasi-steady aerodynamics).
pub(crate) struct LinearPlate {
    /// Generalised coordinates n = N M.
    n: usize,
    /// K0 = -A^-1 E, C2 = -rho A^-1 C, B1 = -rho A^-1 B, row-major n x n.
    k0: Vec<f64>,
    c2: Vec<f64>,
    b1: Vec<f64>,
    /// G1 = -rho A^-1 G.
    g1: Vec<f64>,
    /// Tip deflection and tip twist as rows on q.
    tip_w: Vec<f64>,
    tip_t: Vec<f64>,
    loads: RootLoads,
}

fn row_major(m: &Mat<f64>) -> Vec<f64> {
    let (r, c) = (m.nrows(), m.ncols());
    (0..r * c).map(|k| m[(k / c, k % c)]).collect()
}

fn mat_vec(a: &[f64], x: &[f64], n: usize, out: &mut [f64], scale: f64) {
    for (i, o) in out.iter_mut().enumerate().take(n) {
        *o += scale
            * a[i * n..(i + 1) * n]
                .iter()
                .zip(x)
                .map(|(a, b)| a * b)
                .sum::<f64>();
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl LinearPlate {
    pub(crate) fn new(
        plate: &PlateModel,
        system: &AeroelasticSystem,
        design: &Design,
    ) -> Result<Self, String> {
        let n = system.dofs();
        let rho = system.air_density();
        let llt = system
            .mass()
            .llt(Side::Lower)
            .map_err(|e| format!("Cholesky factor of the mass matrix: {e:?}"))?;
        let solve = |m: &Mat<f64>, scale: f64| -> Vec<f64> {
            row_major(&llt.solve(m))
                .into_iter()
                .map(|v| scale * v)
                .collect()
        };
        let g = plate.gust_forcing();
        let (tip_w, tip_t) = plate.tip_rows();
        Ok(Self {
            n,
            k0: solve(system.stiffness(), -1.0),
            c2: solve(system.aero_stiffness(), -rho),
            b1: solve(system.aero_damping(), -rho),
            g1: solve(&Mat::from_fn(n, 1, |i, _| g[i]), -rho),
            tip_w,
            tip_t,
            loads: RootLoads::new(plate, design).map_err(|e| e.to_string())?,
        })
    }

    /// q'' = (K0 + V^2 C2) q + V B1 q' + V G1 w_g.
    pub(crate) fn acceleration(&self, v: f64, gust: f64, x: &[f64]) -> Vec<f64> {
        let n = self.n;
        let (q, qd) = (&x[..n], &x[n..2 * n]);
        let mut a: Vec<f64> = self.g1.iter().map(|g| v * gust * g).collect();
        mat_vec(&self.k0, q, n, &mut a, 1.0);
        mat_vec(&self.c2, q, n, &mut a, v * v);
        mat_vec(&self.b1, qd, n, &mut a, v);
        a
    }

    /// dq''/dV = 2 V C2 q + B1 q' + G1 w_g.
    fn acceleration_by_airspeed(&self, v: f64, gust: f64, x: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut a: Vec<f64> = self.g1.iter().map(|g| gust * g).collect();
        mat_vec(&self.c2, &x[..n], n, &mut a, 2.0 * v);
        mat_vec(&self.b1, &x[n..2 * n], n, &mut a, 1.0);
        a
    }

    /// x' = [q'; q''].
    pub(crate) fn derivative(&self, v: f64, gust: f64, x: &[f64]) -> Vec<f64> {
        let mut d = x[self.n..2 * self.n].to_vec();
        d.extend(self.acceleration(v, gust, x));
        d
    }

    /// S(V), row-major N x N.
    pub(crate) fn state_matrix(&self, v: f64) -> Vec<f64> {
        let (n, nn) = (self.n, 2 * self.n);
        let mut s = vec![0.0; nn * nn];
        for i in 0..n {
            s[i * nn + n + i] = 1.0;
            for j in 0..n {
                s[(n + i) * nn + j] = self.k0[i * n + j] + v * v * self.c2[i * n + j];
                s[(n + i) * nn + n + j] = v * self.b1[i * n + j];
            }
        }
        s
    }

    /// dS/dV, row-major N x N.
    pub(crate) fn state_matrix_by_airspeed(&self, v: f64) -> Vec<f64> {
        let (n, nn) = (self.n, 2 * self.n);
        let mut s = vec![0.0; nn * nn];
        for i in 0..n {
            for j in 0..n {
                s[(n + i) * nn + j] = 2.0 * v * self.c2[i * n + j];
                s[(n + i) * nn + n + j] = self.b1[i * n + j];
            }
        }
        s
    }

    /// g(V) = [0; V G1], and with `by_airspeed` its derivative [0; G1].
    pub(crate) fn input_matrix(&self, v: f64, by_airspeed: bool) -> Vec<f64> {
        let scale = if by_airspeed { 1.0 } else { v };
        let mut g = vec![0.0; self.n];
        g.extend(self.g1.iter().map(|x| scale * x));
        g
    }

    /// Tip deflection (m, down) and tip twist (rad, nose up) of the physical state.
    pub(crate) fn tip(&self, x: &[f64]) -> (f64, f64) {
        (dot(&self.tip_w, x), dot(&self.tip_t, x))
    }

    /// The rows of the tip outputs on q.
    pub(crate) fn tip_rows(&self) -> (&[f64], &[f64]) {
        (&self.tip_w, &self.tip_t)
    }

    /// Root shear, bending moment and torque of the physical state at V and w_g.
    pub(crate) fn root_loads(&self, v: f64, gust: f64, x: &[f64]) -> [f64; 3] {
        let n = self.n;
        let a = self.acceleration(v, gust, x);
        let r = self.loads.of_motion(v, gust, &x[..n], &x[n..2 * n], &a);
        [r.shear, r.bending_moment, r.torque]
    }

    /// The root loads' derivatives: (d/dx as rows of length N, d/dw_g, d/dV), at x, V, w_g.
    pub(crate) fn root_load_jacobian(
        &self,
        v: f64,
        gust: f64,
        x: &[f64],
    ) -> [(Vec<f64>, f64, f64); 3] {
        let n = self.n;
        let r = self.loads.rows(v);
        // The rows are polynomials of degree 2 in V: their central difference is exact.
        let (rp, rm) = (self.loads.rows(v + 1.0), self.loads.rows(v - 1.0));
        let a = self.acceleration(v, gust, x);
        let da = self.acceleration_by_airspeed(v, gust, x);
        let (q, qd) = (&x[..n], &x[n..2 * n]);
        std::array::from_fn(|i| {
            let mut row = vec![0.0; 2 * n];
            // q'' = (K0 + V^2 C2) q + V B1 q' + V G1 w: d/dq and d/dq' through the rows on q''.
            for j in 0..n {
                let mut on_q = r.on_q[i][j];
                let mut on_qd = r.on_qd[i][j];
                for k in 0..n {
                    let w = r.on_qdd[i][k];
                    on_q += w * (self.k0[k * n + j] + v * v * self.c2[k * n + j]);
                    on_qd += w * v * self.b1[k * n + j];
                }
                row[j] = on_q;
                row[n + j] = on_qd;
            }
            let by_gust = r.on_gust[i] + v * dot(&r.on_qdd[i], &self.g1);
            let half = |p: &[f64], m: &[f64], y: &[f64]| {
                p.iter()
                    .zip(m)
                    .zip(y)
                    .map(|((p, m), y)| 0.5 * (p - m) * y)
                    .sum::<f64>()
            };
            let by_airspeed = half(&rp.on_q[i], &rm.on_q[i], q)
                + half(&rp.on_qd[i], &rm.on_qd[i], qd)
                + 0.5 * (rp.on_gust[i] - rm.on_gust[i]) * gust
                + dot(&r.on_qdd[i], &da)
                + half(&rp.on_qdd[i], &rm.on_qdd[i], &a);
            (row, by_gust, by_airspeed)
        })
    }

    /// The directional derivative of x' for the seed (dx, dV, dw_g) at x, V, w_g.
    pub(crate) fn derivative_sensitivity(
        &self,
        v: f64,
        gust: f64,
        x: &[f64],
        dx: &[f64],
        dv: f64,
        dw: f64,
    ) -> Vec<f64> {
        let n = self.n;
        let mut d = dx[n..2 * n].to_vec();
        // The acceleration is linear in (x, w_g) at fixed V.
        let mut a = self.acceleration(v, dw, dx);
        if dv != 0.0 {
            for (a, b) in a.iter_mut().zip(self.acceleration_by_airspeed(v, gust, x)) {
                *a += dv * b;
            }
        }
        d.append(&mut a);
        d
    }
}

/// The grid nodes (x, y) of the mode shapes (m): span-major, leading edge, mid-chord, trailing
/// edge at each of the spanwise stations.
pub(crate) fn grid(span: f64, chord: f64) -> (Vec<f64>, Vec<f64>) {
    let mut gx = Vec::new();
    let mut gy = Vec::new();
    for i in 0..GRID_SPAN_STATIONS {
        for j in 0..GRID_CHORD_STATIONS {
            gx.push(span * i as f64 / (GRID_SPAN_STATIONS - 1) as f64);
            gy.push(chord * j as f64 / (GRID_CHORD_STATIONS - 1) as f64);
        }
    }
    (gx, gy)
}

/// The in-vacuo mode shapes at the grid nodes, row j mode j, each scaled so that its largest
/// entry in magnitude is +1: w = sum_n sum_k phi_(kn, j) f_k(xi) g_n(eta) of the `terms`
/// spanwise and `chord_terms` chordwise functions (docs/model.md sections 4 and 15).
pub(crate) fn mode_shapes(modal: &ModalSystem, terms: usize, chord_terms: usize) -> Vec<f64> {
    let n = modal.n;
    let xi: Vec<f64> = (0..GRID_SPAN_STATIONS)
        .map(|i| i as f64 / (GRID_SPAN_STATIONS - 1) as f64)
        .collect();
    let basis = SpanwiseBasis::new(terms, &xi);
    let chordwise = ChordwiseBasis::new(chord_terms);
    let g: Vec<Vec<f64>> = (0..GRID_CHORD_STATIONS)
        .map(|c| {
            chordwise
                .values(c as f64 / (GRID_CHORD_STATIONS - 1) as f64 - 0.5)
                .0
        })
        .collect();
    let nodes = GRID_SPAN_STATIONS * GRID_CHORD_STATIONS;
    let mut out = vec![0.0; n * nodes];
    let mut along = vec![0.0; chord_terms];
    for j in 0..n {
        let row = &mut out[j * nodes..(j + 1) * nodes];
        for (p, _) in xi.iter().enumerate() {
            // The spanwise sum of each chordwise order: plunge, twist, chordwise bending.
            for (order, a) in along.iter_mut().enumerate() {
                *a = 0.0;
                for k in 0..terms {
                    *a += modal.phi[(order * terms + k, j)] * basis.value(p, k);
                }
            }
            for (c, gc) in g.iter().enumerate() {
                // g_0 = 1 and g_1 = eta: the chordwise-rigid plunge + twist * eta first.
                let mut w = along[0];
                for order in 1..chord_terms {
                    w += along[order] * gc[order];
                }
                row[p * GRID_CHORD_STATIONS + c] = w;
            }
        }
        let peak = row
            .iter()
            .copied()
            .fold(0.0, |m: f64, v| if v.abs() > m.abs() { v } else { m });
        if peak != 0.0 {
            row.iter_mut().for_each(|v| *v /= peak);
        }
    }
    out
}

/// The derivatives with respect to the airspeed of the margin outputs (min_damping_ratio,
/// max_growth_rate, all_roots_min_damping_ratio, all_roots_max_growth_rate) at `v`: the
/// derivative of the root each one picks (the roots and the converged bound of
/// [`stability::margin`]), by first-order perturbation of that simple eigenvalue of the
/// balanced modal state matrix. Where two roots give the same margin (a kink of the margin in
/// V) the derivative is that of one of them.
pub(crate) fn margin_derivatives(modal: &ModalSystem, v: f64) -> Result<[f64; 4], String> {
    let n = modal.n;
    let s = modal.state_matrix(v, n);
    let evd = s
        .eigen()
        .map_err(|e| format!("eigen decomposition of S(V) at {v} m/s: {e:?}"))?;
    let (u, lam) = (evd.U(), evd.S());
    let dim = 2 * n;
    // S(V) is quadratic in V: its central difference is its derivative.
    let (sp, sm) = (
        modal.state_matrix(v + 1.0, n),
        modal.state_matrix(v - 1.0, n),
    );
    let ds = Mat::<c64>::from_fn(dim, dim, |i, j| {
        c64::new(0.5 * (sp[(i, j)] - sm[(i, j)]), 0.0)
    });
    let uc = Mat::<c64>::from_fn(dim, dim, |i, j| u[(i, j)]);
    // d lambda_k = (U^-1 S' U)_kk.
    let y = uc.partial_piv_lu().solve(&(&ds * &uc));
    let bound = stability::converged_bound_hz(&modal.natural_frequencies_hz());
    let two_pi = std::f64::consts::TAU;
    let converged = |l: c64| {
        if l.im == 0.0 {
            l.norm() / two_pi <= bound
        } else {
            l.im.abs() / two_pi <= bound
        }
    };
    let zeta = |l: c64| -l.re / l.norm();
    let dzeta = |l: c64, dl: c64| {
        let r = l.norm();
        let dr = (l.re * dl.re + l.im * dl.im) / r;
        -(dl.re * r - l.re * dr) / (r * r)
    };
    // (value, derivative) of the four picks, as margin_of_roots picks them (of a conjugate
    // pair the derivatives of the real part are the same).
    let mut picks = [
        (f64::INFINITY, 0.0),
        (f64::NEG_INFINITY, 0.0),
        (f64::INFINITY, 0.0),
        (f64::NEG_INFINITY, 0.0),
    ];
    let mut take = |slot: usize, value: f64, d: f64, smaller: bool| {
        let best = picks[slot].0;
        if (smaller && value < best) || (!smaller && value > best) {
            picks[slot] = (value, d);
        }
    };
    for k in 0..dim {
        let (l, dl) = (lam[k], y[(k, k)]);
        if !(l.re.is_finite() && l.im.is_finite() && dl.re.is_finite() && dl.im.is_finite()) {
            return Err(format!(
                "a root of S(V) at {v} m/s or its derivative is not finite"
            ));
        }
        let c = converged(l);
        take(3, l.re, dl.re, false);
        if c {
            take(1, l.re, dl.re, false);
        }
        if l.im > 0.0 {
            take(2, zeta(l), dzeta(l, dl), true);
            if c {
                take(0, zeta(l), dzeta(l, dl), true);
            }
        }
    }
    Ok(std::array::from_fn(|k| picks[k].1))
}
