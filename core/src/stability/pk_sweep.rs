//! The V-g / V-f sweep of the p-k method ([`UnsteadySystem::pk_sweep`]): each mode's root
//! followed through the speeds by the continuity of its eigenvector.
//!
//! At each speed step a branch's root is the fixed point k = Im p(k) b / V of the p-k matrix
//! (as in [`UnsteadySystem::pk_flutter`]). Its first iterate, at the k of the branch's previous
//! root, is the root of the p-k matrix whose right eigenvector overlaps most with the branch's
//! eigenvector at the previous speed (|x_prev^H x|, both of unit norm), among the
//! [`CANDIDATES`] nearest the previous root; the iterates in k then follow the root nearest the
//! last one, as the flutter point's do (the eigenvectors' overlap, compared at each k, can swap
//! between two close roots from one iterate to the next and keep the fixed point from
//! converging). Two branches whose roots pass close to each other keep their identities, which
//! the nearest root alone need not: the Goland wing's pair at 144.09 and 151.55 Hz, which it
//! merged. A step is halved (down to an eighth of the requested one) while a branch's match is
//! not clear (its best overlap below [`MIN_OVERLAP`], or the next best above [`CLEAR`] times
//! it) or two branches take the same root.

use num_complex::Complex64;

use super::pk::{next_k, unconverged, PK_ITERATIONS};
use super::sweep::SweepPoint;
use crate::aero::finite_state::UnsteadySystem;
use crate::error::{Error, NumericalError, SettingsError};
use crate::linalg::SplitLu;

/// The largest speed step (m/s) between two tracked states.
const MAX_STEP: f64 = 2.0;

/// The step halvings allowed below the requested one (to 1/8 of it).
const HALVINGS: u32 = 3;

/// Roots of the p-k matrix, nearest the branch's last iterate, whose eigenvectors are compared
/// with the branch's.
const CANDIDATES: usize = 4;

/// The least overlap of a clear match.
const MIN_OVERLAP: f64 = 0.5;

/// A match is clear when the next best overlap is at most this fraction of the best.
const CLEAR: f64 = 0.8;

/// A followed root: the eigenvalue p (Im p = 0 once it has become real) and the unit right
/// eigenvector x of the p-k matrix (state [Omega r; r']) at its fixed point.
#[derive(Debug, Clone)]
struct Root {
    p: Complex64,
    x: Vec<Complex64>,
}

/// A branch's root at the end of a step, with the overlaps that chose it.
struct Followed {
    root: Root,
    /// |x_prev^H x| of the chosen root (1 for a root that was already real).
    overlap: f64,
    /// The next best overlap among the candidates (0 when there was none).
    runner_up: f64,
}

impl UnsteadySystem {
    /// A V-g / V-f sweep by the p-k method with lift deficiency `c_of_k`: the lowest `modes`
    /// in-vacuo modes followed through the ascending `speeds` (each > 0), as frequency (Hz)
    /// and damping ratio -Re p / |p| per mode (`None` once a root has become real). Exact on
    /// the axis, so the damping ratio crosses zero at the p-k flutter speed. Each mode is
    /// followed by the continuity of its eigenvector (`stability/pk_sweep.rs`), in steps of at
    /// most 2 m/s.
    ///
    /// ```
    /// use towsteer_core::{structure::section::WingSection, aero::theodorsen::theodorsen, UnsteadySystem};
    /// let sys = UnsteadySystem::section(&WingSection::goland()).unwrap();
    /// let pts = sys.pk_sweep(&theodorsen, 3, &[50.0, 100.0, 130.0, 145.0]).unwrap();
    /// let torsion: Vec<f64> = pts.iter().map(|p| p.modes[1].unwrap().1).collect();
    /// assert!(torsion[2] > 0.0 && torsion[3] < 0.0); // flutter at 136.95 m/s
    /// ```
    pub fn pk_sweep(
        &self,
        c_of_k: &dyn Fn(f64) -> Complex64,
        modes: usize,
        speeds: &[f64],
    ) -> Result<Vec<SweepPoint>, Error> {
        let modes = modes.min(self.dofs());
        let n = self.dofs();
        let mut ws = Workspace::new(2 * n);
        // At rest the p-k matrix is [0, Omega; -Omega, 0]: mode i has the root i omega_i with
        // the eigenvector (e_i + i e_{n + i}) / sqrt 2.
        let mut roots: Vec<Root> = (0..modes)
            .map(|i| {
                let mut x = vec![Complex64::new(0.0, 0.0); 2 * n];
                x[i] = Complex64::new(std::f64::consts::FRAC_1_SQRT_2, 0.0);
                x[n + i] = Complex64::new(0.0, std::f64::consts::FRAC_1_SQRT_2);
                Root {
                    p: Complex64::new(0.0, self.omega()[i]),
                    x,
                }
            })
            .collect();
        let mut out = Vec::with_capacity(speeds.len());
        let mut v_prev = 0.0;
        for &v in speeds {
            let v_top = crate::settings::limits::V_MAX.1;
            if !(v > v_prev && v <= v_top) {
                return Err(SettingsError::OutOfRange {
                    field: "p-k sweep speed (each above the one before, the first above 0)",
                    value: v,
                    // The open bound v_prev as the closed range's first admissible value.
                    min: v_prev.next_up(),
                    max: v_top,
                }
                .into());
            }
            let sub = ((v - v_prev) / MAX_STEP).ceil().max(1.0);
            let base = (v - v_prev) / sub;
            let smallest = base / f64::from(1u32 << HALVINGS);
            let mut va = v_prev;
            let mut h = base;
            while va < v {
                let vb = if va + h >= v - 1e-12 * v { v } else { va + h };
                let next = self.pk_step(vb, &roots, c_of_k, &mut ws)?;
                if !clear(&next) && vb - va > smallest * (1.0 + 1e-9) {
                    h = 0.5 * (vb - va);
                    continue;
                }
                roots = next.into_iter().map(|f| f.root).collect();
                va = vb;
                h = (2.0 * h).min(base);
            }
            out.push(SweepPoint {
                speed: v,
                modes: roots
                    .iter()
                    .map(|r| {
                        (r.p.im > 0.0)
                            .then(|| (r.p.im / std::f64::consts::TAU, -r.p.re / r.p.norm()))
                    })
                    .collect(),
            });
            v_prev = v;
        }
        Ok(out)
    }

    /// Every branch's root at speed `v` from its root `roots` at the previous speed; a root
    /// that has become real stays as it is (it is no longer followed).
    fn pk_step(
        &self,
        v: f64,
        roots: &[Root],
        c_of_k: &dyn Fn(f64) -> Complex64,
        ws: &mut Workspace,
    ) -> Result<Vec<Followed>, Error> {
        roots
            .iter()
            .map(|r| {
                if r.p.im > 0.0 {
                    self.pk_follow(v, r, c_of_k, ws)
                } else {
                    Ok(Followed {
                        root: r.clone(),
                        overlap: 1.0,
                        runner_up: 0.0,
                    })
                }
            })
            .collect()
    }

    /// The root at speed `v` of the branch whose root at the previous speed is `prev`: the p-k
    /// fixed point in k (fixed-point steps, then safeguarded secant steps, as in
    /// [`UnsteadySystem::pk_flutter`]), the first iterate the root of the p-k matrix whose
    /// eigenvector overlaps most with `prev`'s among the [`CANDIDATES`] nearest `prev`'s root,
    /// each later one the root nearest the last iterate. A root that becomes real is put on
    /// the axis.
    fn pk_follow(
        &self,
        v: f64,
        prev: &Root,
        c_of_k: &dyn Fn(f64) -> Complex64,
        ws: &mut Workspace,
    ) -> Result<Followed, Error> {
        let dim = 2 * self.dofs();
        let b = self.semichord();
        let mut p = prev.p;
        let mut k = p.im * b / v;
        let mut prev_k: Option<(f64, f64)> = None;
        let mut converged = false;
        let (mut overlap, mut runner_up) = (0.0, 0.0);
        let mut x = prev.x.clone();
        for it in 0..PK_ITERATIONS {
            self.pk_matrix(v, k, c_of_k(k), &mut ws.s);
            ws.a.copy_from_slice(&ws.s);
            crate::eig::eigenvalues(&mut ws.a, dim, &mut ws.eigs, &mut ws.eig)
                .map_err(NumericalError::from)?;
            let mut candidates: Vec<Complex64> = ws.eigs[..dim]
                .iter()
                .copied()
                .filter(|z| z.im > 0.0)
                .collect();
            if candidates.is_empty() {
                // Every root of the p-k matrix is real: so is the branch's.
                return Ok(Followed {
                    root: Root {
                        p: Complex64::new(p.re, 0.0),
                        x: prev.x.clone(),
                    },
                    overlap: 1.0,
                    runner_up: 0.0,
                });
            }
            candidates.sort_by(|a, c| (a - p).norm().total_cmp(&(c - p).norm()));
            if it == 0 {
                // The branch's root at this speed: the candidate whose eigenvector continues
                // the branch's.
                candidates.truncate(CANDIDATES);
                let mut scored: Vec<(f64, Complex64, Vec<Complex64>)> = candidates
                    .into_iter()
                    .map(|lambda| {
                        let x = ws.eigenvector(dim, lambda, &prev.x);
                        (dot(&prev.x, &x).norm(), lambda, x)
                    })
                    .collect();
                scored.sort_by(|a, c| c.0.total_cmp(&a.0));
                runner_up = scored.get(1).map_or(0.0, |s| s.0);
                (overlap, p, x) = scored.swap_remove(0);
            } else {
                // Then continuity in k: the root nearest the last iterate.
                p = candidates[0];
            }
            let h = p.im * b / v - k;
            if h.abs() <= 1e-11 * k.max(1e-3) {
                converged = true;
                break;
            }
            (k, prev_k) = next_k(k, h, prev_k, it);
        }
        unconverged(v, p, converged)?;
        // The eigenvector at the fixed point (the p-k matrix at the last k is in `ws.s`).
        let x = ws.eigenvector(dim, p, &x);
        Ok(Followed {
            root: Root { p, x },
            overlap,
            runner_up,
        })
    }
}

/// Whether every branch of a step was matched clearly and no two took the same root.
fn clear(step: &[Followed]) -> bool {
    let matched = step
        .iter()
        .all(|f| f.overlap >= MIN_OVERLAP && f.runner_up <= CLEAR * f.overlap);
    let oscillating: Vec<Complex64> = step
        .iter()
        .map(|f| f.root.p)
        .filter(|p| p.im > 0.0)
        .collect();
    let distinct = oscillating.iter().enumerate().all(|(i, a)| {
        oscillating[i + 1..]
            .iter()
            .all(|c| (a - c).norm() > 1e-9 * a.norm())
    });
    matched && distinct
}

/// x^H y.
fn dot(x: &[Complex64], y: &[Complex64]) -> Complex64 {
    x.iter().zip(y).map(|(a, b)| a.conj() * b).sum()
}

/// Storage of the sweep: the p-k matrix and a copy for the eigenvalue solver, the roots, and
/// the complex LU of the inverse iteration.
struct Workspace {
    s: Vec<f64>,
    a: Vec<f64>,
    eigs: Vec<Complex64>,
    eig: crate::eig::EigWorkspace,
    lu: SplitLu,
    re: Vec<f64>,
    im: Vec<f64>,
}

impl Workspace {
    fn new(dim: usize) -> Self {
        Self {
            s: vec![0.0; dim * dim],
            a: vec![0.0; dim * dim],
            eigs: vec![Complex64::new(0.0, 0.0); dim],
            eig: crate::eig::EigWorkspace::new(dim),
            lu: SplitLu::new(dim),
            re: vec![0.0; dim],
            im: vec![0.0; dim],
        }
    }

    /// The unit right eigenvector of the p-k matrix `self.s` (order `dim`) at its eigenvalue
    /// `lambda`, by two steps of inverse iteration from `start` on the LU factors of
    /// S - lambda I (whose tiny pivots are replaced, so that the solve returns a vector
    /// dominated by the null direction).
    fn eigenvector(
        &mut self,
        dim: usize,
        lambda: Complex64,
        start: &[Complex64],
    ) -> Vec<Complex64> {
        let scale = self.s[..dim * dim]
            .chunks_exact(dim)
            .map(|row| row.iter().map(|v| v.abs()).sum::<f64>())
            .fold(lambda.norm(), f64::max);
        let (re, im) = self.lu.parts_mut(dim);
        re.copy_from_slice(&self.s[..dim * dim]);
        im.fill(0.0);
        for i in 0..dim {
            re[i * dim + i] -= lambda.re;
            im[i * dim + i] = -lambda.im;
        }
        self.lu.factor(1e-15 * scale.max(1e-300));
        for (i, z) in start.iter().enumerate() {
            self.re[i] = z.re;
            self.im[i] = z.im;
        }
        for _ in 0..2 {
            self.lu.solve_split(&mut self.re, &mut self.im);
            let norm = self
                .re
                .iter()
                .zip(&self.im)
                .map(|(a, b)| a * a + b * b)
                .sum::<f64>()
                .sqrt();
            if norm > 0.0 && norm.is_finite() {
                self.re.iter_mut().for_each(|v| *v /= norm);
                self.im.iter_mut().for_each(|v| *v /= norm);
            }
        }
        self.re
            .iter()
            .zip(&self.im)
            .map(|(&a, &b)| Complex64::new(a, b))
            .collect()
    }
}
