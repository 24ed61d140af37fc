//! The finite-state form of Theodorsen's strip theory (docs/model.md section 12): R. T. Jones'
//! two-lag approximation of the Wagner function gives each generalised coordinate two lag states,
//! so that stability at each speed is again an eigenvalue problem, of a state of dimension 4n
//! ([`UnsteadySystem`]); eliminating the lag states leaves the nonlinear eigenproblem T(lambda, V)
//! of the n modal coordinates (`ModalMatrices`) that the tracked search solves
//! (`crate::stability::finite_state`). The p-k matrix of the frequency-domain aerodynamics at a
//! reduced frequency is here too ([`UnsteadySystem::pk_matrix`]); the p-k method is
//! `crate::stability::pk`.

use faer::{Mat, Side};
use num_complex::Complex64;

use crate::aero::theodorsen::JONES;
use crate::aero::unsteady::UnsteadyMatrices;
use crate::error::{Error, NumericalError};
use crate::structure::section::WingSection;
use crate::system::{row_major, AeroelasticSystem, ModalSystem};

/// The unsteady aeroelastic system of one structure at one air density, in the mass-normalised
/// in-vacuo modal coordinates q = Phi r of its structure (docs/model.md section 12):
///
/// * finite state: the state x = [Omega r; r'; Omega y1; Omega y2] of dimension 4n with the Jones
///   lag states y_j' = r - beta_j y_j, beta_j = b_j V / b;
/// * p-k: the 2n x 2n state matrix of the frequency-domain aerodynamics at a reduced frequency.
///
/// ```
/// use towsteer_core::{structure::section::WingSection, UnsteadySystem};
/// let sys = UnsteadySystem::section(&WingSection::goland()).unwrap();
/// assert_eq!(sys.state_dim(), 80);
/// let r = sys.analyse(150.0, 0.0).unwrap();
/// let f = r.flutter.unwrap();
/// assert!((f.speed - 137.0).abs() < 1.4); // Goland: 137 m/s (within 1 %)
/// ```
#[derive(Debug, Clone)]
pub struct UnsteadySystem {
    /// The structure with the static aerodynamic stiffness (for divergence and the in-vacuo
    /// modes): B = Wz, C = Wt projected.
    modal: ModalSystem,
    n: usize,
    rho: f64,
    b: f64,
    /// Mt^-1 Omega^2, Mt^-1 Wt, Mt^-1 D, Mt^-1 Da (row-major), Mt = I + rho Ma (modal).
    p_omega: Vec<f64>,
    p_wt: Vec<f64>,
    p_d: Vec<f64>,
    p_da: Vec<f64>,
    omega: Vec<f64>,
    /// The minimal lag realisation [Wt D] = G [P R] (rank r): Mt^-1 G (n x r), P and R (r x n),
    /// row-major.
    lag_rank: usize,
    p_g: Vec<f64>,
    lag_p: Vec<f64>,
    lag_r: Vec<f64>,
    /// The same system as matrices of T(lambda) in the modal coordinates r.
    mats: ModalMatrices,
}

/// What the unsteady flutter search needs of a structure ([`UnsteadySystem::analysis_parts`]).
pub(crate) struct AnalysisParts {
    /// In-vacuo natural frequencies (Hz), ascending.
    pub(crate) natural_frequencies_hz: Vec<f64>,
    /// The wet modes with the static aerodynamic stiffness Wt as C (divergence:
    /// det(Omega^2 + rho V^2 Wt) has the same zeros in any basis).
    pub(crate) wet_modal: ModalSystem,
    /// T(lambda) in the wet modes.
    pub(crate) wet: ModalMatrices,
}

impl ModalMatrices {
    /// The same matrices in the "wet" modes, which diagonalise both Mt and Omega^2
    /// (Psi^T Mt Psi = I, Psi^T Omega^2 Psi = diag, ascending): there every coupling between
    /// modes is aerodynamic and vanishes with V, as the truncation checks of the tracked search
    /// assume (in the in-vacuo modes the apparent mass couples them at every speed).
    pub(crate) fn wet(&self) -> Result<Self, NumericalError> {
        let n = self.n;
        let mut l = self.mt.clone();
        crate::linalg::cholesky(&mut l, n).map_err(|_| NumericalError::SymmetricEigen { n })?;
        let mut om = vec![0.0; n * n];
        for i in 0..n {
            om[i * n + i] = self.omega2[i];
        }
        let mat = |v: &[f64]| Mat::from_fn(n, n, |i, j| v[i * n + j]);
        let w = ModalSystem::with_cholesky(&l, &om, &mat(&self.da), &mat(&self.wt), self.rho)?;
        let dd = row_major(&(w.phi.transpose() * mat(&self.dd) * &w.phi));
        let mt = (0..n * n)
            .map(|ij| f64::from(u8::from(ij / n == ij % n)))
            .collect();
        Ok(Self {
            n,
            mt,
            wt: w.c,
            dd,
            da: w.b,
            omega2: w.omega2,
            rho: self.rho,
            b: self.b,
        })
    }
}

/// The finite-state model as the nonlinear eigenproblem of its modal coordinates r alone
/// (docs/model.md section 12): eliminating the lag states z_j = u / (lambda + beta_j) gives
///
/// T(lambda, V) = lambda^2 Mt + lambda rho V Da + Omega^2 + rho V C_J(lambda, V) (V Wt + lambda D),
/// C_J = c0 + sum_j A_j beta_j / (lambda + beta_j),
///
/// Jones' lift deficiency in the Laplace variable, whose roots are the finite-state matrix's
/// eigenvalues other than the lag poles. All matrices n x n, row-major.
#[derive(Debug, Clone)]
pub(crate) struct ModalMatrices {
    pub(crate) n: usize,
    /// Mt = I + rho Ma (symmetric part).
    pub(crate) mt: Vec<f64>,
    pub(crate) wt: Vec<f64>,
    /// D = Wz + d Wt.
    pub(crate) dd: Vec<f64>,
    pub(crate) da: Vec<f64>,
    pub(crate) omega2: Vec<f64>,
    pub(crate) rho: f64,
    /// Semichord b.
    pub(crate) b: f64,
}

impl ModalMatrices {
    /// The same matrices with the modes in the order `order` (a permutation of 0..n): mode i
    /// of the result is mode order[i] of these.
    pub(crate) fn reordered(&self, order: &[usize]) -> Self {
        let permute = |m: &[f64]| crate::linalg::permuted(m, order);
        Self {
            n: self.n,
            mt: permute(&self.mt),
            wt: permute(&self.wt),
            dd: permute(&self.dd),
            da: permute(&self.da),
            omega2: order.iter().map(|&i| self.omega2[i]).collect(),
            rho: self.rho,
            b: self.b,
        }
    }
}

impl UnsteadySystem {
    /// The unsteady system of structure (A, E) with the strip matrices `aero` at density `rho`.
    pub fn new(a: Mat<f64>, e: Mat<f64>, aero: &UnsteadyMatrices, rho: f64) -> Result<Self, Error> {
        let (modal, mats) = Self::modal_parts(a, e, aero, rho)?;
        Self::from_modal(modal, mats)
    }

    /// The in-vacuo modes of the structure (A, E) (with the static aerodynamics Wz, Wt as its
    /// B and C, for divergence) and the matrices of T(lambda) in them: all the flutter search
    /// needs, without the finite-state realisation.
    pub(crate) fn modal_parts(
        a: Mat<f64>,
        e: Mat<f64>,
        aero: &UnsteadyMatrices,
        rho: f64,
    ) -> Result<(ModalSystem, ModalMatrices), Error> {
        let n = a.nrows();
        let sys = AeroelasticSystem::new(a, aero.wz.clone(), aero.wt.clone(), e, rho)?;
        let modal = sys.modal()?;
        let phi = &modal.phi;
        let project = |m: &Mat<f64>| phi.transpose() * m * phi;
        let ma = project(&aero.ma);
        let d = aero.collocation();
        let wt = project(&aero.wt);
        let dd = project(&Mat::from_fn(n, n, |i, j| {
            aero.wz[(i, j)] + d * aero.wt[(i, j)]
        }));
        let da = project(&aero.da);
        let mats = ModalMatrices {
            n,
            mt: row_major(&Mat::from_fn(n, n, |i, j| {
                let s = 0.5 * (ma[(i, j)] + ma[(j, i)]);
                f64::from(u8::from(i == j)) + rho * s
            })),
            wt: row_major(&wt),
            dd: row_major(&dd),
            da: row_major(&da),
            omega2: modal.omega2.clone(),
            rho,
            b: aero.semichord,
        };
        Ok((modal, mats))
    }

    /// What the flutter search needs of the structure (A, E) under the strip matrices `aero`,
    /// computed directly (without the in-vacuo mode shapes or the finite-state realisation):
    /// the in-vacuo natural frequencies, and T(lambda) in the wet modes (A + rho Ma) with their
    /// static aerodynamic stiffness Wt (for divergence).
    pub(crate) fn analysis_parts(
        a: Mat<f64>,
        e: Mat<f64>,
        aero: &UnsteadyMatrices,
        rho: f64,
    ) -> Result<AnalysisParts, Error> {
        let n = a.nrows();
        // Validates the structure (shapes, symmetry, positive definiteness, density).
        AeroelasticSystem::new(a.clone(), aero.wz.clone(), aero.wt.clone(), e.clone(), rho)?;
        let chol = |m: &Mat<f64>| {
            let mut l = row_major(m);
            crate::linalg::cholesky(&mut l, n).map(|()| l)
        };
        let e_rm = row_major(&e);
        let la = chol(&a).map_err(|_| NumericalError::SymmetricEigen { n })?;
        let omega2 = crate::system::natural_omega2(&la, &e_rm, n)?;
        let mt = Mat::from_fn(n, n, |i, j| {
            a[(i, j)] + rho * 0.5 * (aero.ma[(i, j)] + aero.ma[(j, i)])
        });
        let lw = chol(&mt).map_err(|_| NumericalError::SymmetricEigen { n })?;
        let wet_modal = ModalSystem::with_cholesky(&lw, &e_rm, &aero.da, &aero.wt, rho)?;
        let d = aero.collocation();
        let phi = &wet_modal.phi;
        let dd = row_major(
            &(phi.transpose()
                * Mat::from_fn(n, n, |i, j| aero.wz[(i, j)] + d * aero.wt[(i, j)])
                * phi),
        );
        let wet = ModalMatrices {
            n,
            mt: (0..n * n)
                .map(|ij| f64::from(u8::from(ij / n == ij % n)))
                .collect(),
            wt: wet_modal.c.clone(),
            dd,
            da: wet_modal.b.clone(),
            omega2: wet_modal.omega2.clone(),
            rho,
            b: aero.semichord,
        };
        Ok(AnalysisParts {
            natural_frequencies_hz: omega2
                .iter()
                .map(|w2| w2.max(0.0).sqrt() / std::f64::consts::TAU)
                .collect(),
            wet_modal,
            wet,
        })
    }

    /// The system of the modal matrices `mats` on the modes of `modal`: the solves with
    /// Mt = I + rho Ma and the minimal lag realisation.
    fn from_modal(modal: ModalSystem, mats: ModalMatrices) -> Result<Self, Error> {
        let n = mats.n;
        let mat = |v: &[f64]| Mat::from_fn(n, n, |i, j| v[i * n + j]);
        let llt = mat(&mats.mt)
            .llt(Side::Lower)
            .map_err(|_| NumericalError::SymmetricEigen { n })?;
        use faer::linalg::solvers::Solve;
        let (wt, dd, da) = (mat(&mats.wt), mat(&mats.dd), mat(&mats.da));
        let om2 = Mat::from_fn(n, n, |i, j| if i == j { mats.omega2[i] } else { 0.0 });
        let solve = |m: &Mat<f64>| row_major(&llt.solve(m));
        let omega = modal.balancing();
        // The downwash the lag filter acts on, V Wt r + D r', lies in the column space of
        // [Wt D]: from its thin SVD U S V^T, G = U_r S_r, [P R] = V_r^T over the singular values
        // above 1e-11 of the largest (the rest are round-off: for the plate the rank is M = n/2).
        let wd = Mat::from_fn(
            n,
            2 * n,
            |i, j| {
                if j < n {
                    wt[(i, j)]
                } else {
                    dd[(i, j - n)]
                }
            },
        );
        let svd = wd
            .thin_svd()
            .map_err(|_| NumericalError::SymmetricEigen { n })?;
        let sv = svd.S();
        let top = sv[0].abs();
        let lag_rank = (0..n).filter(|&i| sv[i].abs() > 1e-11 * top).count();
        let g = Mat::from_fn(n, lag_rank, |i, k| svd.U()[(i, k)] * sv[k]);
        let lag_p = row_major(&Mat::from_fn(lag_rank, n, |k, c| svd.V()[(c, k)]));
        let lag_r = row_major(&Mat::from_fn(lag_rank, n, |k, c| svd.V()[(n + c, k)]));
        let p_g = solve(&g);
        crate::linalg::clear_upper_vector_state();
        Ok(Self {
            lag_rank,
            p_g,
            lag_p,
            lag_r,
            n,
            rho: mats.rho,
            b: mats.b,
            p_omega: solve(&om2),
            p_wt: solve(&wt),
            p_d: solve(&dd),
            p_da: solve(&da),
            omega,
            modal,
            mats,
        })
    }

    /// The finite-state system of the leading `k` coordinates of the modal matrices `mats`
    /// (all of them when `k >= n`): the scanning model of the tracked flutter search. Only its
    /// state matrices and matrices are meaningful (its `modal` carries the frequencies alone).
    pub(crate) fn scanning(mats: &ModalMatrices, k: usize) -> Result<Self, Error> {
        let n = mats.n;
        let k = k.min(n);
        let block = |v: &[f64]| -> Vec<f64> {
            (0..k)
                .flat_map(|i| v[i * n..i * n + k].iter().copied())
                .collect()
        };
        let modal = ModalSystem {
            n: k,
            omega2: mats.omega2[..k].to_vec(),
            b: block(&mats.da),
            c: block(&mats.wt),
            phi: Mat::zeros(0, k),
            rho: mats.rho,
        };
        let mats = ModalMatrices {
            n: k,
            mt: block(&mats.mt),
            wt: block(&mats.wt),
            dd: block(&mats.dd),
            da: block(&mats.da),
            omega2: mats.omega2[..k].to_vec(),
            rho: mats.rho,
            b: mats.b,
        };
        Self::from_modal(modal, mats)
    }

    /// The modal matrices of T(lambda) (the tracked search's nonlinear eigenproblem).
    pub(crate) fn matrices(&self) -> &ModalMatrices {
        &self.mats
    }

    /// The unsteady system of a wing section.
    pub fn section(section: &WingSection) -> Result<Self, Error> {
        let (a, e) = section.structure()?;
        Self::new(
            a,
            e,
            &UnsteadyMatrices::section(section),
            section.air_density,
        )
    }

    /// The in-vacuo natural frequencies omega_i (rad/s) that scale the state [Omega r; r'].
    pub(crate) fn omega(&self) -> &[f64] {
        &self.omega
    }

    /// Semichord b (m).
    pub(crate) fn semichord(&self) -> f64 {
        self.b
    }

    /// Air density rho (kg/m^3).
    pub(crate) fn air_density(&self) -> f64 {
        self.rho
    }

    /// Generalised coordinates n.
    pub fn dofs(&self) -> usize {
        self.n
    }

    /// State dimension of the finite-state model, 4n.
    pub fn state_dim(&self) -> usize {
        4 * self.n
    }

    /// The modal structure with the static (zero-frequency) aerodynamic stiffness Wt as its C.
    pub fn modal(&self) -> &ModalSystem {
        &self.modal
    }

    /// Natural frequencies (Hz), ascending.
    pub fn natural_frequencies_hz(&self) -> Vec<f64> {
        self.modal.natural_frequencies_hz()
    }

    /// The finite-state matrix at speed `v` (row-major, 4n x 4n), for the state
    /// [Omega r; r'; Omega y1; Omega y2]:
    ///
    /// r'' = -Mt^-1 [(Omega^2 + rho V (c0 V Wt + S1 D)) r + rho V (Da + c0 D) r'
    ///        + sum_j rho V A_j beta_j (V Wt - beta_j D) y_j],
    /// y_j' = r - beta_j y_j, c0 = 1 - A1 - A2, S1 = A1 beta1 + A2 beta2.
    pub fn state_matrix(&self, v: f64) -> Vec<f64> {
        let mut s = vec![0.0; self.state_dim() * self.state_dim()];
        self.write_state_matrix(v, &mut s);
        s
    }

    fn write_state_matrix(&self, v: f64, s: &mut [f64]) {
        let n = self.n;
        let big = 4 * n;
        let rho = self.rho;
        let beta = JONES.map(|(_, bj)| bj * v / self.b);
        let c0 = 1.0 - JONES[0].0 - JONES[1].0;
        let s1 = JONES[0].0 * beta[0] + JONES[1].0 * beta[1];
        s.fill(0.0);
        for i in 0..n {
            s[i * big + n + i] = self.omega[i];
            for (j, &bj) in beta.iter().enumerate() {
                let row = (2 + j) * n + i;
                s[row * big + i] = 1.0;
                s[row * big + (2 + j) * n + i] = -bj;
            }
            let row = (n + i) * big;
            for c in 0..n {
                let ic = i * n + c;
                let (w, dd) = (self.p_wt[ic], self.p_d[ic]);
                let fr = self.p_omega[ic] + rho * v * (c0 * v * w + s1 * dd);
                s[row + c] = -fr / self.omega[c];
                s[row + n + c] = -rho * v * (self.p_da[ic] + c0 * dd);
                for (j, &bj) in beta.iter().enumerate() {
                    let fj = rho * v * JONES[j].0 * bj * (v * w - bj * dd);
                    s[row + (2 + j) * n + c] = -fj / self.omega[c];
                }
            }
        }
    }

    /// Order of the minimal finite-state realisation, 2n + 2r (r = rank [Wt D]): the one the
    /// flutter scan solves ([`UnsteadySystem::minimal_state_matrix`]).
    pub fn minimal_state_dim(&self) -> usize {
        2 * self.n + 2 * self.lag_rank
    }

    /// The finite-state matrix in its minimal realisation (row-major, 2n + 2r), for the state
    /// [Omega r; r'; z1; z2] with lag states on the r-vector u = V P r + R r' of the downwash
    /// coordinates ([Wt D] = G [P R]): z_j' = u - beta_j z_j and
    /// r'' = -Mt^-1 [(Omega^2 + rho V^2 c0 Wt) r + rho V (Da + c0 D) r' + rho V sum_j A_j beta_j G z_j].
    /// It has the eigenvalues of [`UnsteadySystem::state_matrix`] less 2 (n - r) real lag roots
    /// -beta_j that no coordinate excites, so the same flutter points.
    pub fn minimal_state_matrix(&self, v: f64) -> Vec<f64> {
        let dim = self.minimal_state_dim();
        let mut s = vec![0.0; dim * dim];
        self.write_minimal_state_matrix(v, &mut s);
        s
    }

    pub(crate) fn write_minimal_state_matrix(&self, v: f64, s: &mut [f64]) {
        let (n, r) = (self.n, self.lag_rank);
        let big = 2 * n + 2 * r;
        let rho = self.rho;
        let beta = JONES.map(|(_, bj)| bj * v / self.b);
        let c0 = 1.0 - JONES[0].0 - JONES[1].0;
        s.fill(0.0);
        for i in 0..n {
            s[i * big + n + i] = self.omega[i];
            let row = (n + i) * big;
            for c in 0..n {
                let ic = i * n + c;
                let fr = self.p_omega[ic] + rho * v * v * c0 * self.p_wt[ic];
                s[row + c] = -fr / self.omega[c];
                s[row + n + c] = -rho * v * (self.p_da[ic] + c0 * self.p_d[ic]);
            }
            for (j, &bj) in beta.iter().enumerate() {
                let f = rho * v * JONES[j].0 * bj;
                for k in 0..r {
                    s[row + 2 * n + j * r + k] = -f * self.p_g[i * r + k];
                }
            }
        }
        for (j, &bj) in beta.iter().enumerate() {
            for k in 0..r {
                let row = (2 * n + j * r + k) * big;
                for c in 0..n {
                    s[row + c] = v * self.lag_p[k * n + c] / self.omega[c];
                    s[row + n + c] = self.lag_r[k * n + c];
                }
                s[row + 2 * n + j * r + k] = -bj;
            }
        }
    }

    /// The p-k state matrix (row-major, 2n x 2n, state [Omega r; r']) at speed `v`, reduced
    /// frequency `k` and lift deficiency `c = F + iG`: the frequency-domain aerodynamics split
    /// into a real stiffness rho V^2 [F Wt - G k / b D] and damping rho V [Da + F D + G b / k Wt],
    /// exact at p = i k V / b.
    pub fn pk_matrix(&self, v: f64, k: f64, c: Complex64, s: &mut [f64]) {
        let n = self.n;
        let big = 2 * n;
        let rho = self.rho;
        let k = k.max(1e-9);
        let (f, g) = (c.re, c.im);
        s.fill(0.0);
        for i in 0..n {
            s[i * big + n + i] = self.omega[i];
            let row = (n + i) * big;
            for col in 0..n {
                let ic = i * n + col;
                let (w, dd) = (self.p_wt[ic], self.p_d[ic]);
                let stiff = self.p_omega[ic] + rho * v * v * (f * w - g * k / self.b * dd);
                let damp = rho * v * (self.p_da[ic] + f * dd + g * self.b / k * w);
                s[row + col] = -stiff / self.omega[col];
                s[row + n + col] = -damp;
            }
        }
    }
}
