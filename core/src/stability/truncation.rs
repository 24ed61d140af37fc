//! Validity of the modal reduction of a scan (issue 17, docs/model.md section 10): the modes
//! left out must stay clear of the boundary and every branch's truncation shift must be small.

use super::qep::Qep;
use super::{mag, Eigenpair, C64, ZERO};
use crate::system::ModalSystem;

/// How far inside the stable side a truncated mode or a branch's truncation estimate must stay:
/// the neglected higher-order terms are taken to be below this fraction of the estimate.
const TRUNCATION_SAFETY: f64 = 4.0;

/// The modes `k..n` left out of a `k`-mode scan that do not stay clear of the boundary at speed
/// `v`, each followed by its block partner when that is left out too (empty when all are clear;
/// indices of `sys`).
///
/// Each one's roots are estimated to second order in the coupling, from the roots mu of its own
/// diagonal term q_jj(lambda) = lambda^2 + lambda rho V Bt_jj + rho V^2 Ct_jj + omega_j^2 plus
/// Delta_j = sum_{l != j} q_jl(mu) q_lj(mu) / (q_jj'(mu) q_ll(mu)) ([`Coupling::correction`]):
/// - an oscillatory pair must keep m(mu) + 4 |Delta_j| (1 + zeta) < 0. A mode near resonance
///   with another (q_ll(mu) small) or strongly coupled has a large Delta_j: the mode with the
///   largest term of the sum is then taken with it as a block ([`pair_clear`], degenerate
///   perturbation theory), and the mode fails only if the block fails too;
/// - a real pair (an overdamped diagonal term) must stay real and stable: both roots r with
///   r + 4 |Delta| < 0 and 4 (|Delta_1| + |Delta_2|) below their distance, so that they cannot
///   meet and become an oscillatory pair (real roots are the divergence search's, section 10).
///
/// A diagonal term with a root at or above zero fails.
pub(super) fn truncated_modes_failing(
    sys: &ModalSystem,
    coupling: &Coupling,
    v: f64,
    zeta: f64,
) -> Vec<usize> {
    let k = coupling.k;
    let mut failing = Vec::new();
    for j in 0..coupling.h {
        if let Err(partner) = left_out_mode_clear(sys, coupling, j, v, zeta) {
            failing.push(k + j);
            failing.extend(partner.filter(|&l| l >= k));
        }
    }
    failing
}

/// Whether the left-out mode `k + j` stays clear of the boundary at speed `v` (see
/// [`truncated_modes_failing`]); if not, its strongest partner when it has one.
fn left_out_mode_clear(
    sys: &ModalSystem,
    coupling: &Coupling,
    j: usize,
    v: f64,
    zeta: f64,
) -> Result<(), Option<usize>> {
    let k = coupling.k;
    let rv = sys.rho * v;
    let rv2 = rv * v;
    let d = rv * coupling.b_hh[j];
    let kk = coupling.omega2_h[j] + rv2 * coupling.c_hh[j];
    let disc = kk - 0.25 * d * d;
    if !(d > 0.0 && kk > 0.0) {
        return Err(None);
    }
    if disc > 0.0 {
        let mu = C64::new(-0.5 * d, disc.sqrt());
        let (sum, partner) = coupling.correction(sys, j, mu, v);
        let delta = mag(sum) / mag(2.0 * mu + d);
        let m = mu.re + zeta * mag(mu);
        // A NaN (an overflowing estimate) fails too.
        let clear = m + TRUNCATION_SAFETY * delta * (1.0 + zeta) < 0.0;
        if clear || partner.is_some_and(|l| pair_clear(sys, [k + j, l], v, zeta)) {
            Ok(())
        } else {
            Err(partner)
        }
    } else {
        // Real roots, r1 < r2 < 0 (kk > 0 and d > 0).
        let root = (-disc).sqrt();
        let (r1, r2) = (-0.5 * d - root, -0.5 * d + root);
        let delta = |r: f64| {
            let (sum, _) = coupling.correction(sys, j, C64::new(r, 0.0), v);
            mag(sum) / (2.0 * r + d).abs()
        };
        let (d1, d2) = (delta(r1), delta(r2));
        if r2 + TRUNCATION_SAFETY * d2 < 0.0 && TRUNCATION_SAFETY * (d1 + d2) < r2 - r1 {
            Ok(())
        } else {
            Err(None)
        }
    }
}

/// The damping ratio of the left-out mode `k + j` at speed `v` on its own (the root of its
/// diagonal term q_jj, as [`diagonal_root`]) and its shift by the coupling with every other
/// mode, estimated to second order as in [`truncated_modes_failing`]. `None` when the diagonal
/// term is overdamped (two real roots).
pub(super) fn left_out_damping(
    sys: &ModalSystem,
    coupling: &Coupling,
    j: usize,
    v: f64,
) -> Option<(f64, f64)> {
    let rv = sys.rho * v;
    let d = rv * coupling.b_hh[j];
    let kk = coupling.omega2_h[j] + rv * v * coupling.c_hh[j];
    let disc = kk - 0.25 * d * d;
    if disc.is_nan() || disc <= 0.0 {
        return None;
    }
    let mu = C64::new(-0.5 * d, disc.sqrt());
    let (sum, _) = coupling.correction(sys, j, mu, v);
    let root = mu + sum / (2.0 * mu + d);
    let zeta = |z: C64| -z.re / mag(z);
    Some((zeta(mu), zeta(root) - zeta(mu)))
}

/// Whether the damping ratio of a left-out mode rises over a step, from its diagonal damping
/// ratio and coupling shift at both ends ([`left_out_damping`]): the diagonal damping ratio
/// rho V Bt_jj / (2 sqrt(omega_j^2 + rho V^2 Ct_jj)) rises with V wherever the mode oscillates,
/// and the step's rise of it must exceed TRUNCATION_SAFETY times the change of the shift, so
/// that the coupling cannot turn the mode's damping ratio down within the step (a dip, or a
/// fall to a required level, needs it to).
pub(super) fn left_out_rises(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> bool {
    match (a, b) {
        (Some((za, sa)), Some((zb, sb))) => zb - za > TRUNCATION_SAFETY * (sb - sa).abs(),
        (None, None) => true,
        _ => false,
    }
}

/// The upper root of mode `m`'s diagonal term q_mm(lambda) = lambda^2 + lambda rho V Bt_mm +
/// rho V^2 Ct_mm + omega_m^2 at speed `v` (the larger one when both are real): the root of the
/// mode on its own, as [`left_out_mode_clear`] starts from.
pub(super) fn diagonal_root(sys: &ModalSystem, m: usize, v: f64) -> C64 {
    let n = sys.n;
    let rv = sys.rho * v;
    let d = rv * sys.b[m * n + m];
    let disc = sys.omega2[m] + rv * v * sys.c[m * n + m] - 0.25 * d * d;
    if disc >= 0.0 {
        C64::new(-0.5 * d, disc.sqrt())
    } else {
        C64::new(-0.5 * d + (-disc).sqrt(), 0.0)
    }
}

/// Whether the roots that continue a near-resonant pair of modes `pair` (a left-out mode and
/// its strongest partner, scanned or not) stay clear of the boundary at speed `v`: the estimate
/// of [`truncated_modes_failing`] with the pair as a block (degenerate perturbation theory,
/// [`pair_roots`]). m(mu) + 4 |Delta| (1 + zeta) < 0 is required of both roots of the block (of
/// the scanned partner's too, which is stricter than need be when the partner is scanned but
/// spares telling the two roots apart). A block with a real root fails.
fn pair_clear(sys: &ModalSystem, pair: [usize; 2], v: f64, zeta: f64) -> bool {
    pair_roots(sys, pair, v).is_some_and(|roots| {
        roots.iter().all(|r| {
            let m = r.mu.re + zeta * mag(r.mu);
            // A NaN (an overflowing estimate or a degenerate block) fails too.
            m + TRUNCATION_SAFETY * r.delta * (1.0 + zeta) < 0.0
        })
    })
}

/// A root of a 2-mode block ([`pair_roots`]).
#[derive(Debug, Clone, Copy)]
struct BlockRoot {
    /// The root of the block's own quadratic eigenproblem.
    mu: C64,
    /// |Delta|, its second-order shift by the coupling with the other modes.
    delta: f64,
    /// Right null vector x of Q_P(mu) and u = conj(y) for the left one (unnormalised); read by
    /// the test that follows the root on the whole model.
    #[cfg_attr(not(test), allow(dead_code))]
    x: [C64; 2],
    #[cfg_attr(not(test), allow(dead_code))]
    u: [C64; 2],
}

/// The two oscillatory roots (Im > 0) of the 2-mode block `pair` at speed `v`, or `None` when
/// the block has a real root or its eigenvalues fail. The block's quadratic eigenproblem
/// Q_P(lambda) = lambda^2 I + lambda rho V Bt_P + rho V^2 Ct_P + Omega_P^2 is solved exactly
/// (its 4 x 4 state matrix); each root mu, with right and left null vectors x, y of Q_P(mu), is
/// corrected to second order in the coupling with the other modes r by
/// Delta = sum_{r not in P} (y^H Q_Pr(mu) e_r) (e_r^T Q_rP(mu) x) / (y^H Q_P'(mu) x q_rr(mu)),
/// the one-mode estimate of [`truncated_modes_failing`] with the pair in place of the mode.
fn pair_roots(sys: &ModalSystem, pair: [usize; 2], v: f64) -> Option<[BlockRoot; 2]> {
    let n = sys.n;
    let rv = sys.rho * v;
    let rv2 = rv * v;
    let b = |i: usize, r: usize| sys.b[i * n + r];
    let c = |i: usize, r: usize| sys.c[i * n + r];
    // The balanced 4 x 4 state matrix [0, W; -K W^-1, -D] of the block (as
    // `Qep::oscillatory_eigenvalues`), K = rho V^2 Ct_P + Omega_P^2, D = rho V Bt_P.
    let w = pair.map(|i| sys.omega2[i].abs().sqrt().max(f64::MIN_POSITIVE));
    let mut s = [0.0; 16];
    for (a, &i) in pair.iter().enumerate() {
        s[a * 4 + 2 + a] = w[a];
        for (e, &l) in pair.iter().enumerate() {
            let mut kil = rv2 * c(i, l);
            if i == l {
                kil += sys.omega2[i];
            }
            s[(2 + a) * 4 + e] = -kil / w[e];
            s[(2 + a) * 4 + 2 + e] = -rv * b(i, l);
        }
    }
    let mut roots = [ZERO; 4];
    crate::eig::eigenvalues(&mut s, 4, &mut roots, &mut crate::eig::EigWorkspace::new(4)).ok()?;
    // Conjugate pairs are adjacent with the positive imaginary part first.
    if !(roots[0].im > 0.0 && roots[2].im > 0.0) {
        return None;
    }
    // q_il(lambda) of the whole model.
    let q = |i: usize, l: usize, lambda: C64| -> C64 {
        let mut e = lambda * (rv * b(i, l)) + rv2 * c(i, l);
        if i == l {
            e += lambda * lambda + sys.omega2[i];
        }
        e
    };
    let [i, l] = pair;
    let root = |mu: C64| {
        let (q11, q12, q21, q22) = (q(i, i, mu), q(i, l, mu), q(l, i, mu), q(l, l, mu));
        // Null vectors of the singular 2 x 2 Q_P(mu), from its larger row and column.
        let x = if mag(q11) + mag(q12) >= mag(q21) + mag(q22) {
            [-q12, q11]
        } else {
            [q22, -q21]
        };
        let u = if mag(q11) + mag(q21) >= mag(q12) + mag(q22) {
            [-q21, q11]
        } else {
            [q22, -q12]
        };
        // y^H Q_P'(mu) x = u^T (2 mu I + rho V Bt_P) x.
        let mut den = ZERO;
        for (a, &ia) in pair.iter().enumerate() {
            for (e, &ie) in pair.iter().enumerate() {
                let mut d = C64::new(rv * b(ia, ie), 0.0);
                if a == e {
                    d += 2.0 * mu;
                }
                den += u[a] * d * x[e];
            }
        }
        let mut sum = ZERO;
        for r in (0..n).filter(|r| !pair.contains(r)) {
            let ar = u[0] * q(i, r, mu) + u[1] * q(l, r, mu);
            let br = q(r, i, mu) * x[0] + q(r, l, mu) * x[1];
            sum += ar * br / q(r, r, mu);
        }
        BlockRoot {
            mu,
            delta: mag(sum) / mag(den),
            x,
            u,
        }
    };
    Some([root(roots[0]), root(roots[2])])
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

    /// sum_{l != j} q_jl(mu) q_lj(mu) / q_ll(mu) over every mode l, for the left-out mode
    /// `k + j` at speed `v` (see [`truncated_modes_failing`]), and the mode l of its largest term.
    fn correction(&self, sys: &ModalSystem, j: usize, mu: C64, v: f64) -> (C64, Option<usize>) {
        let n = sys.n;
        let rv = sys.rho * v;
        let rv2 = rv * v;
        let mu2 = mu * mu;
        let (a2, a1, a0) = (mu2 * (rv * rv), mu * (rv * rv2), rv2 * rv2);
        let row = j * n..(j + 1) * n;
        let mut sum = ZERO;
        let (mut top, mut partner) = (0.0, None);
        for (l, ((&p2, &p1), &p0)) in self.p2[row.clone()]
            .iter()
            .zip(&self.p1[row.clone()])
            .zip(&self.p0[row])
            .enumerate()
        {
            if l == self.k + j {
                continue;
            }
            let num = a2 * p2 + a1 * p1 + a0 * p0;
            let qll = mu2 + mu * (rv * self.b_diag[l]) + sys.omega2[l] + rv2 * self.c_diag[l];
            let term = num / qll;
            if mag(term) > top {
                (top, partner) = (mag(term), Some(l));
            }
            sum += term;
        }
        (sum, partner)
    }

    /// |delta| of [`truncation_failing`] for the branch state `p` of the reduced model `scan`;
    /// with `terms`, also the size of each left-out mode's term of its numerator.
    fn shift(&self, scan: &Qep, p: &Eigenpair, mut terms: Option<&mut Vec<f64>>) -> f64 {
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
            let term = yq * qx / qjj;
            if let Some(t) = terms.as_deref_mut() {
                t.push(mag(term));
            }
            num += term;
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

/// Share of the largest term of a failing truncation shift from which a left-out mode is taken
/// into the next scan ([`truncation_failing`]).
const SHIFT_CONTRIBUTOR: f64 = 0.1;

/// The left-out modes to add to a `k`-mode scan for the branch state `p` (empty when its
/// truncation is valid): the eigenvalue of the Schur complement Q_LL - Q_LH Q_HH^-1 Q_HL (Q_HH by
/// its diagonal) moves to first order by
/// delta = -y^H Q_LH Q_HH^-1 Q_HL x / y^H Q_LL'(lambda) x, and 2 |delta| (1 + zeta) must stay
/// below the larger of the hump margin and the branch's distance from the boundary: the full
/// model's root is then on the same side of the boundary as the scan's, or near enough to be
/// confirmed on the full model as a candidate. When it does not, the modes whose terms of the
/// sum reach a tenth of the largest are returned (indices of the scanned system).
pub(super) fn truncation_failing(
    coupling: &Coupling,
    scan: &Qep,
    p: &Eigenpair,
    zeta: f64,
    hump: f64,
) -> Vec<usize> {
    let delta = coupling.shift(scan, p, None);
    let (m, _) = p.margin(zeta);
    let allowed = (hump * mag(p.lambda)).max(-m);
    if SHIFT_SAFETY * delta * (1.0 + zeta) <= allowed {
        return Vec::new();
    }
    let mut terms = Vec::with_capacity(coupling.h);
    coupling.shift(scan, p, Some(&mut terms));
    let top = terms.iter().copied().fold(0.0, f64::max);
    let mut modes: Vec<usize> = (0..coupling.h)
        .filter(|&j| terms[j] >= SHIFT_CONTRIBUTOR * top)
        .map(|j| coupling.k + j)
        .collect();
    if modes.is_empty() {
        // A NaN estimate: no term stands out.
        modes.push(coupling.k);
    }
    modes
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::qep::Workspace;
    use crate::stability::StabilityOptions;
    use crate::{Design, PlateModel, Settings};

    /// The worst design of `time_wide` (seed 18, draw 12) before the pair blocks: a foam plate
    /// (157 kg/m^3, three 22 um plies) at M = 29 whose left-out modes come in near-resonant
    /// pairs (e.g. modes 32 and 33 at 222.2 and 224.2 rad/s): its 8-, 16- and 32-mode scans
    /// failed the one-mode check and the 116-state whole model was scanned. Here at M = 20, the
    /// top of the accepted range (17 pair blocks, 9 clear, worst ratio 2.4; at M = 29 the same
    /// premise holds).
    fn foam_plate() -> crate::system::ModalSystem {
        let settings = Settings {
            span: 1.8334121497695024,
            chord: 0.10719083619475928,
            ply_thickness: 2.1507313787923385e-5,
            e1: 90775078990.06451,
            e2: 5554839348.959241,
            g12: 201920071.69331098,
            nu12: 0.13154129183489283,
            density: 156.69050215555762,
            air_density: 1.4801589861182178,
            lift_slope: 9.021949400747332,
            tip_loss_exponent: 0.6553650951986562,
            eccentricity: 0.4030315404432123,
            pitch_damping: -2.146362738469418,
            terms: 20,
            gauss_points: 64,
            v_max: 47.68376364142459,
            ..Settings::default()
        };
        let design = Design::new(
            vec![-82.64061863278023, -64.11577032592197, -89.2720154150786],
            -87.48859808583266,
            -34.52896478363432,
        );
        // A draw outside the bounds that involve the design (docs/model.md section 11).
        PlateModel::new(Settings {
            design_bounds: false,
            ..settings
        })
        .unwrap()
        .modal(&design)
        .unwrap()
    }

    /// The premise of the pair blocks (assumption A3 for them): wherever the one-mode estimate
    /// of a left-out mode fails and its block with the strongest partner is used, each root of
    /// the block is within 4 |Delta| of the full model's root that continues it (found by
    /// Rayleigh-quotient iteration on the whole model from the block's root and vectors), and
    /// the blocks that pass have every such root on the stable side. Measured here: the worst
    /// |lambda_full - mu| / |Delta| is printed; the check fails if it reaches 4.
    #[test]
    fn pair_block_estimates_bound_the_full_model_roots() {
        let sys = foam_plate();
        let n = sys.n;
        let full = Qep::new(&sys, n, 1e-6);
        let mut ws = Workspace::new(n);
        let (mut blocks, mut passed, mut worst) = (0, 0, 0.0_f64);
        for k in [8, 16, 32] {
            let coupling = Coupling::new(&sys, k);
            for v in [0.1, 0.2, 0.4, 0.8] {
                let rv = sys.rho * v;
                for j in 0..coupling.h {
                    let d = rv * coupling.b_hh[j];
                    let kk = coupling.omega2_h[j] + rv * v * coupling.c_hh[j];
                    let disc = kk - 0.25 * d * d;
                    if disc <= 0.0 {
                        continue;
                    }
                    let mu = C64::new(-0.5 * d, disc.sqrt());
                    let (sum, partner) = coupling.correction(&sys, j, mu, v);
                    let delta = mag(sum) / mag(2.0 * mu + d);
                    let Some(l) = partner else { continue };
                    if mu.re + TRUNCATION_SAFETY * delta < 0.0 {
                        continue;
                    }
                    let Some(roots) = pair_roots(&sys, [k + j, l], v) else {
                        continue;
                    };
                    blocks += 1;
                    let clear = pair_clear(&sys, [k + j, l], v, 0.0);
                    passed += usize::from(clear);
                    for r in roots {
                        let (mut x, mut y) = (vec![ZERO; n], vec![ZERO; n]);
                        (x[k + j], x[l]) = (r.x[0], r.x[1]);
                        (y[k + j], y[l]) = (r.u[0].conj(), r.u[1].conj());
                        crate::linalg::normalize(&mut x);
                        crate::linalg::normalize(&mut y);
                        let p = full.eigenpair(v, r.mu, x, y, &mut ws).unwrap();
                        let ratio = mag(p.lambda - r.mu) / r.delta;
                        worst = worst.max(ratio);
                        assert!(
                            ratio < TRUNCATION_SAFETY,
                            "k {k} v {v} mode {} {ratio}",
                            k + j
                        );
                        if clear {
                            assert!(p.lambda.re < 0.0, "k {k} v {v} mode {}", k + j);
                        }
                    }
                }
            }
        }
        println!(
            "{blocks} pair blocks, {passed} clear, worst |lambda - mu| / |Delta| = {worst:.3}"
        );
        assert!(passed > 0 && blocks > passed);
    }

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
