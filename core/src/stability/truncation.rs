//! Validity of the modal reduction of a scan (issue 17, docs/model.md section 10): the modes
//! left out must stay clear of the boundary and every branch's truncation shift must be small.

use super::qep::Qep;
use super::{mag, Eigenpair, C64, ZERO};
use crate::system::ModalSystem;

/// How far inside the stable side a truncated mode or a branch's truncation estimate must stay:
/// the neglected higher-order terms are taken to be below this fraction of the estimate.
const TRUNCATION_SAFETY: f64 = 4.0;

/// Whether the modes `k..n` left out of a `k`-mode scan stay clear of the boundary at speed `v`:
/// each one's root is estimated to second order in the coupling, from the root mu_j of its own
/// diagonal term q_jj(lambda) = lambda^2 + lambda rho V Bt_jj + rho V^2 Ct_jj + omega_j^2 plus
/// Delta_j = sum_{l != j} q_jl(mu_j) q_lj(mu_j) / (q_jj'(mu_j) q_ll(mu_j)), and must keep
/// m(mu_j) + 4 |Delta_j| (1 + zeta) < 0. A mode near resonance with another (q_ll(mu_j) small)
/// or strongly coupled has a large Delta_j and fails, as does a diagonal term without a stable
/// pair of roots.
pub(super) fn truncated_modes_clear(
    sys: &ModalSystem,
    coupling: &Coupling,
    v: f64,
    zeta: f64,
) -> bool {
    let n = sys.n;
    let k = coupling.k;
    let rv = sys.rho * v;
    let rv2 = rv * v;
    let (s2, s1, s0) = (rv * rv, rv * rv2, rv2 * rv2);
    for j in 0..coupling.h {
        let d = rv * coupling.b_hh[j];
        let kk = coupling.omega2_h[j] + rv2 * coupling.c_hh[j];
        let disc = kk - 0.25 * d * d;
        if !(d > 0.0 && disc > 0.0) {
            return false;
        }
        let mu = C64::new(-0.5 * d, disc.sqrt());
        let mu2 = mu * mu;
        let (a2, a1) = (mu2 * s2, mu * s1);
        let row = j * n..(j + 1) * n;
        let mut sum = ZERO;
        for (l, ((&p2, &p1), &p0)) in coupling.p2[row.clone()]
            .iter()
            .zip(&coupling.p1[row.clone()])
            .zip(&coupling.p0[row])
            .enumerate()
        {
            if l == k + j {
                continue;
            }
            let num = a2 * p2 + a1 * p1 + s0 * p0;
            let qll =
                mu2 + mu * (rv * coupling.b_diag[l]) + sys.omega2[l] + rv2 * coupling.c_diag[l];
            sum += num / qll;
        }
        let delta = mag(sum) / mag(2.0 * mu + d);
        let m = mu.re + zeta * mag(mu);
        let bound = m + TRUNCATION_SAFETY * delta * (1.0 + zeta);
        // A NaN (an overflowing estimate) fails too.
        if bound.is_nan() || bound >= 0.0 {
            return false;
        }
    }
    true
}

/// The coupling blocks of a `k`-mode reduction with the modes it leaves out (H = k..n), stored
/// so that every product runs along contiguous rows: B_HL, C_HL and the transposes of B_LH, C_LH
/// (all (n - k) x k), and the diagonals of B and C over H.
pub(super) struct Coupling {
    k: usize,
    h: usize,
    b_hl: Vec<f64>,
    c_hl: Vec<f64>,
    b_lh_t: Vec<f64>,
    c_lh_t: Vec<f64>,
    b_hh: Vec<f64>,
    c_hh: Vec<f64>,
    omega2_h: Vec<f64>,
    /// For each left-out mode j (rows) and every mode l: the coefficients of
    /// q_jl(mu) q_lj(mu) = mu^2 (rho V)^2 p2 + mu rho^2 V^3 p1 + rho^2 V^4 p0, i.e.
    /// p2 = Bt_jl Bt_lj, p1 = Bt_jl Ct_lj + Ct_jl Bt_lj, p0 = Ct_jl Ct_lj ((n - k) x n).
    p2: Vec<f64>,
    p1: Vec<f64>,
    p0: Vec<f64>,
    b_diag: Vec<f64>,
    c_diag: Vec<f64>,
}

impl Coupling {
    pub(super) fn new(sys: &ModalSystem, k: usize) -> Self {
        let n = sys.n;
        let h = n - k;
        let mut c = Self {
            k,
            h,
            b_hl: vec![0.0; h * k],
            c_hl: vec![0.0; h * k],
            b_lh_t: vec![0.0; h * k],
            c_lh_t: vec![0.0; h * k],
            b_hh: (k..n).map(|j| sys.b[j * n + j]).collect(),
            c_hh: (k..n).map(|j| sys.c[j * n + j]).collect(),
            omega2_h: sys.omega2[k..].to_vec(),
            p2: vec![0.0; h * n],
            p1: vec![0.0; h * n],
            p0: vec![0.0; h * n],
            b_diag: (0..n).map(|j| sys.b[j * n + j]).collect(),
            c_diag: (0..n).map(|j| sys.c[j * n + j]).collect(),
        };
        for j in 0..h {
            let jj = k + j;
            for l in 0..n {
                let (bjl, blj) = (sys.b[jj * n + l], sys.b[l * n + jj]);
                let (cjl, clj) = (sys.c[jj * n + l], sys.c[l * n + jj]);
                c.p2[j * n + l] = bjl * blj;
                c.p1[j * n + l] = bjl * clj + cjl * blj;
                c.p0[j * n + l] = cjl * clj;
            }
        }
        for j in 0..h {
            for i in 0..k {
                c.b_hl[j * k + i] = sys.b[(k + j) * n + i];
                c.c_hl[j * k + i] = sys.c[(k + j) * n + i];
                c.b_lh_t[j * k + i] = sys.b[i * n + k + j];
                c.c_lh_t[j * k + i] = sys.c[i * n + k + j];
            }
        }
        c
    }

    /// |delta| of [`truncation_clear`] for the branch state `p` of the reduced model `scan`.
    fn shift(&self, scan: &Qep, p: &Eigenpair) -> f64 {
        let k = self.k;
        let rho = scan.sys.rho;
        let (rv, rv2) = (rho * p.speed, rho * p.speed * p.speed);
        let l = p.lambda;
        let lrv = l * rv;
        let mut num = ZERO;
        for j in 0..self.h {
            let row = j * k..(j + 1) * k;
            let (mut bx, mut cx, mut by, mut cy) = (ZERO, ZERO, ZERO, ZERO);
            for (((((&b, &c), &bt), &ct), &x), &y) in self.b_hl[row.clone()]
                .iter()
                .zip(&self.c_hl[row.clone()])
                .zip(&self.b_lh_t[row.clone()])
                .zip(&self.c_lh_t[row])
                .zip(&p.x)
                .zip(&p.y)
            {
                bx += b * x;
                cx += c * x;
                let yc = y.conj();
                by += bt * yc;
                cy += ct * yc;
            }
            let qx = lrv * bx + rv2 * cx;
            let yq = lrv * by + rv2 * cy;
            let qjj = l * l + lrv * self.b_hh[j] + self.omega2_h[j] + rv2 * self.c_hh[j];
            num += yq * qx / qjj;
        }
        // y^H Q'(lambda) x = 2 lambda y^H x + rho V y^H Bt x on the reduced model.
        let mut den = ZERO;
        for i in 0..k {
            let row = &scan.bt[i * k..(i + 1) * k];
            let bx: C64 = row.iter().zip(&p.x).map(|(&b, &x)| b * x).sum();
            den += p.y[i].conj() * (2.0 * l * p.x[i] + rv * bx);
        }
        mag(num) / mag(den)
    }
}

/// Safety factor on the first-order truncation shift of a branch.
const SHIFT_SAFETY: f64 = 2.0;

/// Whether the truncation of a `k`-mode scan is valid for a branch state `p`: the eigenvalue of
/// the Schur complement Q_LL - Q_LH Q_HH^-1 Q_HL (Q_HH by its diagonal) moves to first order by
/// delta = -y^H Q_LH Q_HH^-1 Q_HL x / y^H Q_LL'(lambda) x, and 2 |delta| (1 + zeta) must stay
/// below the larger of the hump margin and the branch's distance from the boundary: the full
/// model's root is then on the same side of the boundary as the scan's, or near enough to be
/// confirmed on the full model as a candidate.
pub(super) fn truncation_clear(
    coupling: &Coupling,
    scan: &Qep,
    p: &Eigenpair,
    zeta: f64,
    hump: f64,
) -> bool {
    let delta = coupling.shift(scan, p);
    let (m, _) = p.margin(zeta);
    let allowed = (hump * mag(p.lambda)).max(-m);
    SHIFT_SAFETY * delta * (1.0 + zeta) <= allowed
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::qep::Workspace;
    use crate::stability::StabilityOptions;
    use crate::{Design, PlateModel, Settings};

    /// The hump margin is what makes the reduced scan safe: along the low branches of random
    /// designs, wherever a branch is near the boundary (damping ratio below 0.05),
    /// |Re lambda_K - Re lambda_full| / |lambda| of the default K-mode scanning model stays well
    /// inside it. Measured on these designs: K = 6: 2.8e-2, K = 8: 6.3e-3, K = 10: 2.8e-3,
    /// K = 12: 1.5e-4; the defaults (K = 8, margin 0.02) leave a factor of 3.
    #[test]
    fn reduced_model_damping_error_is_inside_the_hump_margin() {
        let model = PlateModel::new(Settings::default()).unwrap();
        let opts = StabilityOptions::default();
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12345);
        let mut rnd = || rng.random::<f64>() * 180.0 - 90.0;
        let k = opts.scan_modes;
        let mut worst: f64 = 0.0;
        for d in 0..30 {
            let layup = if d % 2 == 0 {
                vec![0.0, -45.0, 45.0]
            } else {
                vec![-45.0, 45.0, 45.0]
            };
            let modal = model.modal(&Design::new(layup, rnd(), rnd())).unwrap();
            let red = Qep::new(&modal, k, 1e-6);
            let full = Qep::new(&modal, modal.n, 1e-6);
            let mut ws = Workspace::new(modal.n);
            let mut states = red.at_rest();
            for step in 1..=12 {
                let v = 5.0 * step as f64;
                for st in states.iter_mut().take(4) {
                    if let Ok(p) = red.follow(v, st, &mut ws) {
                        if let Ok(f) = full.follow(v, &p, &mut ws) {
                            let same_branch = (f.lambda - p.lambda).norm() < 0.05 * p.lambda.norm();
                            // Only branches near the boundary can hide a crossing.
                            if same_branch && f.damping_ratio() < 0.05 {
                                worst =
                                    worst.max((f.lambda.re - p.lambda.re).abs() / p.lambda.norm());
                            }
                        }
                        *st = p;
                    }
                }
            }
        }
        println!("K = {k}: worst |dRe|/|lambda| = {worst:.3e}");
        assert!(worst < 0.5 * opts.hump_margin, "{worst}");
    }
}
