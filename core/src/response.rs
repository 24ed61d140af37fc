//! Time response of the aeroelastic system to an initial state and a vertical gust: the exact
//! zero-order-hold discretisation of the linear state equation.
//!
//! With an upward vertical gust w_g (m/s) the angle of attack rises by w_g / V everywhere, so
//! paper Eq. 19 becomes
//!
//! A q'' + rho V B q' + (rho V^2 C + E) q = -rho V w_g G,
//! G_i = int_0^s [c a_w Z_i / 2 - c^2 e a_w Theta_i / 2] dx
//!
//! ([`PlateModel::gust_forcing`]). The response is computed in the balanced modal state
//! z = [Omega r; r'] of [`ModalSystem::state_matrix`] (q = Phi r), where z' = S_z(V) z + g(V) w_g
//! with g = [0; -rho V Phi^T G]; S_z is similar to the paper's S(V) (Eq. 20) but well scaled,
//! whereas S(V) in physical coordinates has entries spanning about 1e8.
//!
//! Over a step of length dt with w_g held constant, z(t + dt) = Phi_d z(t) + Gamma_d w_g with
//! Phi_d = exp(S_z dt) and Gamma_d = int_0^dt exp(S_z t) dt g, both read from one matrix
//! exponential of the augmented matrix [[S_z, g], [0, 0]] dt ([`Discretisation`]). This is
//! exact for the linear system whatever the stiffness of its high-frequency modes.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::{Accum, Mat, MatMut, MatRef, Par};
use thiserror::Error;

use crate::error::Error as CoreError;
use crate::plate::PlateModel;
use crate::system::{AeroelasticSystem, ModalSystem};

/// A time-response computation that cannot be done.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ResponseError {
    /// The time step is not positive and finite.
    #[error("time step must be positive and finite, got {0}")]
    TimeStep(f64),
    /// The matrix exponential has non-finite entries (the input was not finite, or the system
    /// grows too fast for this step).
    #[error("the matrix exponential over dt = {dt} s is not finite (the response overflows)")]
    Overflow {
        /// The time step (s).
        dt: f64,
    },
    /// The Pade denominator of the matrix exponential is singular.
    #[error("the Pade denominator of the matrix exponential is singular")]
    Singular,
}

/// Row-major n x n product a b, by faer (`core/benches/kernels.rs` measured it 6 to 10 times faster
/// than the loop it replaces at the orders 25..121 of [`Discretisation`]).
fn matmul(a: &[f64], b: &[f64], n: usize) -> Vec<f64> {
    let mut c = vec![0.0; n * n];
    faer::linalg::matmul::matmul(
        MatMut::from_row_major_slice_mut(&mut c, n, n),
        Accum::Replace,
        MatRef::from_row_major_slice(a, n, n),
        MatRef::from_row_major_slice(b, n, n),
        1.0,
        Par::Seq,
    );
    c
}

/// Solves a x = b in place for n right-hand sides (a and b row-major n x n) by faer's LU with
/// partial pivoting (1.4 to 9 times faster than the elimination it replaces, at the orders
/// 25..121 of [`Discretisation`]).
fn solve_square(mut a: Vec<f64>, b: &mut [f64], n: usize) -> Result<(), ResponseError> {
    use faer::linalg::lu::partial_pivoting::{factor, solve};
    let scratch = factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default())
        .or(solve::solve_in_place_scratch::<usize, f64>(n, n, Par::Seq));
    let mut mem = MemBuffer::new(scratch);
    let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
    let (_, p) = factor::lu_in_place(
        MatMut::from_row_major_slice_mut(&mut a, n, n),
        &mut perm,
        &mut perm_inv,
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    );
    // Partial pivoting takes the largest entry of each column: a zero pivot is a singular matrix.
    if (0..n).any(|k| a[k * n + k] == 0.0 || !a[k * n + k].is_finite()) {
        return Err(ResponseError::Singular);
    }
    let lu = MatRef::from_row_major_slice(&a, n, n);
    solve::solve_in_place(
        lu,
        lu,
        p,
        MatMut::from_row_major_slice_mut(b, n, n),
        Par::Seq,
        MemStack::new(&mut mem),
    );
    Ok(())
}

/// exp(a) of the row-major n x n matrix `a` by scaling and squaring with the [13/13] Pade
/// approximant (Higham, "The scaling and squaring method for the matrix exponential
/// revisited", SIAM J. Matrix Anal. Appl. 26, 2005, Algorithm 2.3 with m = 13 throughout).
///
/// ```
/// // exp([[0, 1], [-1, 0]] t) is the rotation by t.
/// let t = 0.7_f64;
/// let e = towsteer_core::response::expm(&[0.0, t, -t, 0.0], 2).unwrap();
/// assert!((e[0] - t.cos()).abs() < 1e-15 && (e[1] - t.sin()).abs() < 1e-15);
/// ```
pub fn expm(a: &[f64], n: usize) -> Result<Vec<f64>, ResponseError> {
    const B: [f64; 14] = [
        64764752532480000.0,
        32382376266240000.0,
        7771770303897600.0,
        1187353796428800.0,
        129060195264000.0,
        10559470521600.0,
        670442572800.0,
        33522128640.0,
        1323241920.0,
        40840800.0,
        960960.0,
        16380.0,
        182.0,
        1.0,
    ];
    const THETA13: f64 = 5.371920351148152;
    let a = &a[..n * n];
    if !a.iter().all(|v| v.is_finite()) {
        return Err(ResponseError::Overflow { dt: f64::NAN });
    }
    let norm1 = (0..n)
        .map(|j| (0..n).map(|i| a[i * n + j].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let squarings = if norm1 > THETA13 {
        (norm1 / THETA13).log2().ceil().max(0.0) as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(squarings);
    let a1: Vec<f64> = a.iter().map(|v| v * scale).collect();
    let a2 = matmul(&a1, &a1, n);
    let a4 = matmul(&a2, &a2, n);
    let a6 = matmul(&a4, &a2, n);
    let eye = |i: usize| if i.is_multiple_of(n + 1) { 1.0 } else { 0.0 };
    let comb = |c6: f64, c4: f64, c2: f64| -> Vec<f64> {
        (0..n * n)
            .map(|i| c6 * a6[i] + c4 * a4[i] + c2 * a2[i])
            .collect()
    };
    // U = A [A6 (b13 A6 + b11 A4 + b9 A2) + b7 A6 + b5 A4 + b3 A2 + b1 I].
    let mut u_inner = matmul(&a6, &comb(B[13], B[11], B[9]), n);
    for i in 0..n * n {
        u_inner[i] += B[7] * a6[i] + B[5] * a4[i] + B[3] * a2[i] + B[1] * eye(i);
    }
    let u = matmul(&a1, &u_inner, n);
    // V = A6 (b12 A6 + b10 A4 + b8 A2) + b6 A6 + b4 A4 + b2 A2 + b0 I.
    let mut v = matmul(&a6, &comb(B[12], B[10], B[8]), n);
    for i in 0..n * n {
        v[i] += B[6] * a6[i] + B[4] * a4[i] + B[2] * a2[i] + B[0] * eye(i);
    }
    // (V - U) R = V + U.
    let den: Vec<f64> = v.iter().zip(&u).map(|(v, u)| v - u).collect();
    let mut r: Vec<f64> = v.iter().zip(&u).map(|(v, u)| v + u).collect();
    solve_square(den, &mut r, n)?;
    for _ in 0..squarings {
        r = matmul(&r, &r, n);
    }
    Ok(r)
}

/// Magnitude below which [`Discretisation`] flushes the entries of Phi, Gamma and of each new
/// state to zero.
///
/// In the balanced modal coordinates of [`TimeResponse`] a state entry of 1e-150 (of the order
/// of m/s) is more than a hundred orders of magnitude below any physical motion (the Planck
/// length is 1.6e-35 m), and an entry of Phi (dimensionless) or Gamma below it changes a step
/// by less than 1e-150 of the state. Flushing keeps every product of a step a normal double
/// (at least 1e-300 in magnitude, or zero): a free response that decays for long enough would
/// otherwise reach subnormal numbers (below 2.2e-308), on which each step costs about 100 times
/// as much (issue 18: 0.47 us normally, 44 us after 200 s of free decay).
pub const FLUSH_BELOW: f64 = 1e-150;

/// `v`, or zero when its magnitude is below [`FLUSH_BELOW`].
#[inline(always)]
fn flush(v: f64) -> f64 {
    if v.abs() < FLUSH_BELOW {
        0.0
    } else {
        v
    }
}

/// The zero-order-hold discretisation x(t + dt) = phi x(t) + gamma u of x' = S x + g u.
#[derive(Debug, Clone, PartialEq)]
pub struct Discretisation {
    /// State dimension N.
    pub n: usize,
    /// Time step (s).
    pub dt: f64,
    /// Phi = exp(S dt), row-major N x N.
    pub phi: Vec<f64>,
    /// Gamma = int_0^dt exp(S t) dt g, length N.
    pub gamma: Vec<f64>,
}

impl Discretisation {
    /// Discretises x' = S x + g u (S row-major n x n) over `dt` from one exponential of the
    /// augmented matrix [[S, g], [0, 0]] dt, whose top row blocks are [Phi, Gamma].
    ///
    /// ```
    /// use towsteer_core::response::Discretisation;
    /// // x' = -x + u: one step of dt from x = 0 with u = 1 gives 1 - exp(-dt).
    /// let d = Discretisation::zero_order_hold(&[-1.0], &[1.0], 1, 0.5).unwrap();
    /// assert!((d.gamma[0] - (1.0 - (-0.5f64).exp())).abs() < 1e-15);
    /// ```
    pub fn zero_order_hold(s: &[f64], g: &[f64], n: usize, dt: f64) -> Result<Self, ResponseError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(ResponseError::TimeStep(dt));
        }
        let m = n + 1;
        let mut aug = vec![0.0; m * m];
        for i in 0..n {
            for j in 0..n {
                aug[i * m + j] = s[i * n + j] * dt;
            }
            aug[i * m + n] = g[i] * dt;
        }
        let e = expm(&aug, m).map_err(|e| match e {
            ResponseError::Overflow { .. } => ResponseError::Overflow { dt },
            other => other,
        })?;
        if !e.iter().all(|v| v.is_finite()) {
            return Err(ResponseError::Overflow { dt });
        }
        let mut phi = vec![0.0; n * n];
        let mut gamma = vec![0.0; n];
        for i in 0..n {
            for j in 0..n {
                phi[i * n + j] = flush(e[i * m + j]);
            }
            gamma[i] = flush(e[i * m + n]);
        }
        Ok(Self { n, dt, phi, gamma })
    }

    /// One step: `out` = Phi `x` + Gamma `u`, each entry flushed to zero below
    /// [`FLUSH_BELOW`]. No allocation.
    ///
    /// # Panics
    ///
    /// Panics if `x` or `out` is shorter than N.
    pub fn step(&self, x: &[f64], u: f64, out: &mut [f64]) {
        let n = self.n;
        let x = &x[..n];
        for (i, o) in out[..n].iter_mut().enumerate() {
            let row = &self.phi[i * n..(i + 1) * n];
            let mut acc = [0.0f64; 4];
            let mut chunks = row.chunks_exact(4).zip(x.chunks_exact(4));
            for (r, x) in &mut chunks {
                acc[0] += r[0] * x[0];
                acc[1] += r[1] * x[1];
                acc[2] += r[2] * x[2];
                acc[3] += r[3] * x[3];
            }
            let tail = n - n % 4;
            let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
            for j in tail..n {
                s += row[j] * x[j];
            }
            *o = flush(s + self.gamma[i] * u);
        }
    }
}

/// The time-response model of one design: the balanced modal state equation with its gust
/// input, the tip outputs and the maps to and from the physical state [q; q'] of Eq. 20.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeResponse {
    modal: ModalSystem,
    /// Natural circular frequencies omega_j (rad/s).
    omega: Vec<f64>,
    /// Phi^T G.
    gust_modal: Vec<f64>,
    /// Phi^-1 = Phi^T A, row-major.
    phi_inv: Vec<f64>,
    /// Tip deflection as a row acting on z.
    tip_deflection_row: Vec<f64>,
    /// Tip twist as a row acting on z.
    tip_twist_row: Vec<f64>,
    /// The static state (z) of a unit tip deflection under a tip point load.
    unit_tip_state: Vec<f64>,
}

impl TimeResponse {
    /// The time-response model of the design whose system is `system` (from `model`) and
    /// modal form `modal`.
    ///
    /// ```
    /// use towsteer_core::{response::TimeResponse, Design, PlateModel, Settings};
    /// let model = PlateModel::new(Settings::default()).unwrap();
    /// let sys = model.system(&Design::c1()).unwrap();
    /// let resp = TimeResponse::new(&model, &sys, model.modal(&Design::c1()).unwrap()).unwrap();
    /// let z = resp.static_tip_state(1e-3);
    /// assert!((resp.tip_deflection(&z) - 1e-3).abs() < 1e-15);
    /// ```
    pub fn new(
        model: &PlateModel,
        system: &AeroelasticSystem,
        modal: ModalSystem,
    ) -> Result<Self, CoreError> {
        let n = modal.n;
        let omega = modal.balancing();
        let g = model.gust_forcing();
        let (hw, ht) = model.tip_rows();
        let phi = &modal.phi;
        let phit = |v: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|j| (0..n).map(|i| phi[(i, j)] * v[i]).sum())
                .collect()
        };
        let gust_modal = phit(&g);
        let pa: Mat<f64> = phi.transpose() * system.mass();
        let mut phi_inv = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                phi_inv[i * n + j] = pa[(i, j)];
            }
        }
        // q = Phi r = Phi Omega^-1 z1: the output rows act on z1.
        let row = |h: &[f64]| -> Vec<f64> {
            let p = phit(h);
            let mut out = vec![0.0; 2 * n];
            for j in 0..n {
                out[j] = p[j] / omega[j];
            }
            out
        };
        let tip_deflection_row = row(&hw);
        let tip_twist_row = row(&ht);
        // Static tip point load F = hw: E q = F, r = Omega^-2 Phi^T F, z1 = Omega^-1 Phi^T F.
        let pf = phit(&hw);
        let mut unit_tip_state = vec![0.0; 2 * n];
        for j in 0..n {
            unit_tip_state[j] = pf[j] / omega[j];
        }
        let w: f64 = unit_tip_state
            .iter()
            .zip(&tip_deflection_row)
            .map(|(a, b)| a * b)
            .sum();
        for v in &mut unit_tip_state {
            *v /= w;
        }
        Ok(Self {
            modal,
            omega,
            gust_modal,
            phi_inv,
            tip_deflection_row,
            tip_twist_row,
            unit_tip_state,
        })
    }

    /// The modal system.
    pub fn modal(&self) -> &ModalSystem {
        &self.modal
    }

    /// State dimension 2n.
    pub fn state_dim(&self) -> usize {
        2 * self.modal.n
    }

    /// The balanced modal state matrix S_z(V), row-major.
    pub fn state_matrix(&self, speed: f64) -> Vec<f64> {
        let s = self.modal.state_matrix(speed, self.modal.n);
        let m = s.nrows();
        let mut out = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                out[i * m + j] = s[(i, j)];
            }
        }
        out
    }

    /// The gust input g(V) = [0; -rho V Phi^T G]: dz/dt per unit upward gust velocity.
    pub fn gust_input(&self, speed: f64) -> Vec<f64> {
        let n = self.modal.n;
        let mut g = vec![0.0; 2 * n];
        for j in 0..n {
            g[n + j] = -self.modal.rho * speed * self.gust_modal[j];
        }
        g
    }

    /// The exact discretisation at airspeed `speed` over `dt` (s).
    ///
    /// ```
    /// use towsteer_core::{response::TimeResponse, Design, PlateModel, Settings};
    /// let model = PlateModel::new(Settings::default()).unwrap();
    /// let d = Design::c1();
    /// let resp = TimeResponse::new(&model, &model.system(&d).unwrap(), model.modal(&d).unwrap())
    ///     .unwrap();
    /// let disc = resp.discretise(25.0, 1e-4).unwrap();
    /// let (mut z, mut next) = (resp.static_tip_state(1e-3), vec![0.0; resp.state_dim()]);
    /// disc.step(&z, 0.0, &mut next);
    /// std::mem::swap(&mut z, &mut next);
    /// assert!(resp.tip_deflection(&z) < 1e-3);
    /// ```
    pub fn discretise(&self, speed: f64, dt: f64) -> Result<Discretisation, ResponseError> {
        let s = self.state_matrix(speed);
        let g = self.gust_input(speed);
        Discretisation::zero_order_hold(&s, &g, self.state_dim(), dt)
    }

    /// Tip deflection (m, positive down, docs/model.md section 2) at the reference axis of state `z`.
    pub fn tip_deflection(&self, z: &[f64]) -> f64 {
        z.iter()
            .zip(&self.tip_deflection_row)
            .map(|(a, b)| a * b)
            .sum()
    }

    /// Tip twist (rad, nose up) of state `z`.
    pub fn tip_twist(&self, z: &[f64]) -> f64 {
        z.iter().zip(&self.tip_twist_row).map(|(a, b)| a * b).sum()
    }

    /// The state at rest in the static shape of a point load at the tip (on the reference
    /// axis) that gives the tip deflection `w_tip` (m): q = w_tip E^-1 F / (F^T E^-1 F), q' = 0.
    pub fn static_tip_state(&self, w_tip: f64) -> Vec<f64> {
        self.unit_tip_state.iter().map(|v| v * w_tip).collect()
    }

    /// The physical state x = [q; q'] (Eq. 20) of the modal state z.
    pub fn to_physical(&self, z: &[f64]) -> Vec<f64> {
        let n = self.modal.n;
        let phi = &self.modal.phi;
        let mut x = vec![0.0; 2 * n];
        for i in 0..n {
            let (mut q, mut qd) = (0.0, 0.0);
            for j in 0..n {
                q += phi[(i, j)] * z[j] / self.omega[j];
                qd += phi[(i, j)] * z[n + j];
            }
            x[i] = q;
            x[n + i] = qd;
        }
        x
    }

    /// The modal state z of the physical state x = [q; q'].
    pub fn from_physical(&self, x: &[f64]) -> Vec<f64> {
        let n = self.modal.n;
        let mut z = vec![0.0; 2 * n];
        for j in 0..n {
            let (mut r, mut rd) = (0.0, 0.0);
            for i in 0..n {
                r += self.phi_inv[j * n + i] * x[i];
                rd += self.phi_inv[j * n + i] * x[n + i];
            }
            z[j] = self.omega[j] * r;
            z[n + j] = rd;
        }
        z
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::{Design, Settings};
    use num_complex::Complex64;

    #[test]
    fn damped_oscillator_matches_the_analytic_solution() {
        // x'' + 2 zeta w x' + w^2 x = 0, x(0) = 1, x'(0) = 0, over a long step (squarings).
        let (w, zeta) = (30.0_f64, 0.05_f64);
        for dt in [1e-4, 0.01, 0.3, 2.0] {
            let s = [0.0, 1.0, -w * w, -2.0 * zeta * w];
            let d = Discretisation::zero_order_hold(&s, &[0.0, 1.0], 2, dt).unwrap();
            let wd = w * (1.0 - zeta * zeta).sqrt();
            let env = (-zeta * w * dt).exp();
            let x = env * ((wd * dt).cos() + zeta * w / wd * (wd * dt).sin());
            let v = -env * w * w / wd * (wd * dt).sin();
            let mut out = [0.0; 2];
            d.step(&[1.0, 0.0], 0.0, &mut out);
            assert!((out[0] - x).abs() < 1e-12, "dt {dt}: {} vs {x}", out[0]);
            assert!((out[1] - v).abs() < 1e-12 * w, "dt {dt}: {} vs {v}", out[1]);
            // Unit force from rest: x = (1 - env (cos + zeta w / wd sin)) / w^2.
            d.step(&[0.0, 0.0], 1.0, &mut out);
            assert!((out[0] - (1.0 - x) / (w * w)).abs() < 1e-14, "dt {dt}");
        }
    }

    /// Issue 18: a free decay reached subnormal numbers (tip deflection ~1e-323 m after 200 s),
    /// on which each step costs about 100 times as much. The state now stays normal or zero.
    #[test]
    fn a_long_free_decay_never_leaves_subnormal_numbers_in_the_state() {
        let model = PlateModel::new(Settings::default()).unwrap();
        let d = Design::c1();
        let resp = TimeResponse::new(&model, &model.system(&d).unwrap(), model.modal(&d).unwrap())
            .unwrap();
        let disc = resp.discretise(25.0, 1e-2).unwrap();
        let is_subnormal = |v: &f64| *v != 0.0 && v.abs() < f64::MIN_POSITIVE;
        assert!(!disc.phi.iter().chain(&disc.gamma).any(is_subnormal));
        let (mut z, mut next) = (resp.static_tip_state(1e-3), vec![0.0; resp.state_dim()]);
        let mut first_subnormal = None;
        // 400 s of free decay at 25 m/s (below the flutter speed, 31.15 m/s).
        for k in 0..40_000 {
            disc.step(&z, 0.0, &mut next);
            std::mem::swap(&mut z, &mut next);
            if first_subnormal.is_none() && z.iter().any(is_subnormal) {
                first_subnormal = Some(k);
            }
        }
        assert_eq!(
            first_subnormal, None,
            "the state became subnormal at step k"
        );
        assert!(z.iter().all(|&v| v == 0.0 || v.abs() >= FLUSH_BELOW));
        assert_eq!(resp.tip_deflection(&z), 0.0, "the decay reaches rest");
    }

    #[test]
    fn plate_exponential_matches_an_eigen_decomposition() {
        let model = PlateModel::new(Settings::default()).unwrap();
        let d = Design::c1();
        let resp = TimeResponse::new(&model, &model.system(&d).unwrap(), model.modal(&d).unwrap())
            .unwrap();
        let n = resp.state_dim();
        let (v, dt) = (25.0, 2e-4);
        let s = resp.state_matrix(v);
        let disc = resp.discretise(v, dt).unwrap();
        let sm = Mat::from_fn(n, n, |i, j| s[i * n + j]);
        let evd = sm.eigen().unwrap();
        let (u, lam) = (evd.U(), evd.S());
        // exp(S dt) = U exp(L dt) U^-1, checked as exp(S dt) U = U exp(L dt).
        let mut worst: f64 = 0.0;
        for k in 0..n {
            let e = (lam[k] * dt).exp();
            for i in 0..n {
                let mut lhs = Complex64::new(0.0, 0.0);
                for j in 0..n {
                    lhs += disc.phi[i * n + j] * u[(j, k)];
                }
                worst = worst.max((lhs - u[(i, k)] * e).norm());
            }
        }
        assert!(worst < 1e-9, "{worst}");
    }

    #[test]
    fn physical_and_modal_states_round_trip() {
        let model = PlateModel::new(Settings {
            terms: 6,
            ..Settings::default()
        })
        .unwrap();
        let d = Design::c2();
        let sys = model.system(&d).unwrap();
        let resp = TimeResponse::new(&model, &sys, model.modal(&d).unwrap()).unwrap();
        let z: Vec<f64> = (0..resp.state_dim()).map(|i| (i as f64).sin()).collect();
        let back = resp.from_physical(&resp.to_physical(&z));
        for (a, b) in z.iter().zip(&back) {
            assert!((a - b).abs() < 1e-9, "{a} {b}");
        }
        // The static tip state satisfies E q = P F with q' = 0.
        let x = resp.to_physical(&resp.static_tip_state(1e-3));
        let e = sys.stiffness();
        let (hw, _) = model.tip_rows();
        let n = sys.dofs();
        let eq: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| e[(i, j)] * x[j]).sum())
            .collect();
        let p = eq[0] / hw[0];
        for i in 0..n {
            assert!((eq[i] - p * hw[i]).abs() < 1e-8 * p.abs(), "{i}");
            assert!(x[n + i].abs() < 1e-15);
        }
    }
}
