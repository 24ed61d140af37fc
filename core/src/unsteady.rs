//! Unsteady strip theory (Theodorsen) on the Ritz functions, its finite-state form with
//! R. T. Jones' two-lag approximation of the Wagner function, and the p-k method with the exact
//! C(k) (docs/model.md section 12).
//!
//! Per strip, with the plunge h (positive down) and nose-up twist alpha at the reference axis,
//! the semichord b, Theodorsen's a (the axis behind mid-chord in semichords), the arm e_ac of the
//! aerodynamic centre ahead of the axis and the three-quarter-chord point d = b (1/2 - a) behind
//! the axis, the lift (up) and moment (nose up) are
//!
//! L = pi rho b^2 (h'' + V alpha' - b a alpha'') + 1/2 rho V c a_w C(k) w,
//! M = pi rho b^2 (b a h'' - V b (1/2 - a) alpha' - b^2 (1/8 + a^2) alpha'') + e_ac L_c,
//! w = V alpha + h' + d alpha' (the downwash at three-quarter chord),
//!
//! and the virtual work int (-L dh + M dalpha) dy gives, with the strip matrices below,
//!
//! (A + rho Ma) q'' + rho V Da q' + E q = -rho V C(k) [V Wt q + D q'],  D = Wz + d Wt.

use faer::{Mat, Side};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::{Error, NumericalError};
use crate::ritz::Quadrature;
use crate::section::WingSection;
use crate::settings::Settings;
use crate::stability::state::StateScan;
use crate::stability::{self, FlutterPoint, StabilityResult};
use crate::system::{row_major, AeroelasticSystem, ModalSystem};
use crate::theodorsen::JONES;

/// Which aerodynamic model an analysis uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AeroModel {
    /// The paper's quasi-steady strip theory (docs/model.md section 5): the default.
    #[default]
    QuasiSteady,
    /// Theodorsen's unsteady strip theory in finite-state form (Jones' two lags per
    /// generalised coordinate): state dimension 4n instead of 2n.
    Unsteady,
}

impl std::str::FromStr for AeroModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "quasi-steady" => Ok(Self::QuasiSteady),
            "unsteady" => Ok(Self::Unsteady),
            _ => Err(format!(
                "aerodynamic model must be quasi-steady or unsteady, got {s:?}"
            )),
        }
    }
}

impl AeroModel {
    /// The dimension of the state of a model with `dofs` generalised coordinates: 2n
    /// quasi-steady, 4n unsteady ([q; q'] and the two Jones lag states of each coordinate).
    pub fn state_dim(self, dofs: usize) -> usize {
        match self {
            Self::QuasiSteady => 2 * dofs,
            Self::Unsteady => 4 * dofs,
        }
    }
}

/// The strip matrices of unsteady strip theory (all n x n, per unit rho):
///
/// Ma_ij = pi int b^2 [Z_i Z_j - b a (Z_i T_j + T_i Z_j) + b^2 (1/8 + a^2) T_i T_j] dy (apparent mass),
/// Da_ij = pi int b^2 [Z_i T_j + b (1/2 - a) T_i T_j] dy (apparent damping, times V),
/// Wz_ij = int c a_w / 2 (Z_i - e_ac T_i) Z_j dy, Wt_ij = int c a_w / 2 (Z_i - e_ac T_i) T_j dy
/// (circulatory), and Tt_ij = int T_i T_j dy for the quasi-steady pitch damping; Z and T are the
/// plunge and twist of coordinate i along the span.
#[derive(Debug, Clone, PartialEq)]
pub struct UnsteadyMatrices {
    /// Semichord b (m).
    pub semichord: f64,
    /// Chord c (m).
    pub chord: f64,
    /// Theodorsen's a.
    pub a: f64,
    /// Apparent mass Ma.
    pub ma: Mat<f64>,
    /// Apparent damping Da.
    pub da: Mat<f64>,
    /// Circulatory plunge-rate matrix Wz.
    pub wz: Mat<f64>,
    /// Circulatory twist matrix Wt.
    pub wt: Mat<f64>,
    /// int T_i T_j dy.
    pub tt: Mat<f64>,
}

/// One spanwise quadrature point of the strip integrals.
struct Strip {
    /// dy weight (m).
    weight: f64,
    /// Lift slope a_w.
    lift_slope: f64,
    /// Tip-loss factor of the strip (1 without tip loss), which scales the apparent-mass terms.
    tip_factor: f64,
    /// Plunge of each coordinate.
    z: Vec<f64>,
    /// Twist of each coordinate.
    t: Vec<f64>,
}

impl UnsteadyMatrices {
    fn assemble(n: usize, chord: f64, a: f64, e_ac: f64, strips: &[Strip]) -> Self {
        let b = chord / 2.0;
        let pi = std::f64::consts::PI;
        let z0 = || Mat::<f64>::zeros(n, n);
        let (mut ma, mut da, mut wz, mut wt, mut tt) = (z0(), z0(), z0(), z0(), z0());
        for s in strips {
            let w = s.weight;
            let pb2 = w * s.tip_factor * pi * b * b;
            let half = w * chord * s.lift_slope / 2.0;
            for i in 0..n {
                let (zi, ti) = (s.z[i], s.t[i]);
                let fi = half * (zi - e_ac * ti);
                for j in 0..n {
                    let (zj, tj) = (s.z[j], s.t[j]);
                    ma[(i, j)] += pb2
                        * (zi * zj - b * a * (zi * tj + ti * zj)
                            + b * b * (0.125 + a * a) * ti * tj);
                    da[(i, j)] += pb2 * (zi * tj + b * (0.5 - a) * ti * tj);
                    wz[(i, j)] += fi * zj;
                    wt[(i, j)] += fi * tj;
                    tt[(i, j)] += w * ti * tj;
                }
            }
        }
        Self {
            semichord: b,
            chord,
            a,
            ma,
            da,
            wz,
            wt,
            tt,
        }
    }

    /// The matrices of the paper's plate (docs/model.md section 12): the reference axis at
    /// mid-chord (a = 0), the aerodynamic centre e c ahead of it, and the tip-loss factor
    /// 1 - (x/s)^p on the whole strip loading (the lift slope a_w of the circulatory terms and the
    /// apparent-mass terms alike, so that each strip stays a scaled two-dimensional section: with
    /// the factor on the circulatory terms only, the strip damping is indefinite near the tip and
    /// the highest Ritz modes flutter at any speed).
    pub fn plate(settings: &Settings, quad: &Quadrature) -> Self {
        let m = quad.terms();
        let n = 2 * m;
        let strip = crate::plate::strip_theory(settings);
        let (s, c) = (settings.span, settings.chord);
        let mut z = vec![0.0; n];
        let mut t = vec![0.0; n];
        let rows: Vec<Strip> = quad
            .basis
            .points
            .iter()
            .zip(&quad.weights)
            .enumerate()
            .map(|(p, (&xi, &w))| {
                for k in 0..m {
                    let f = quad.basis.value(p, k);
                    z[k] = f;
                    t[m + k] = f / c;
                }
                Strip {
                    weight: s * w,
                    lift_slope: strip.lift_slope_at(xi),
                    tip_factor: 1.0 - xi.powf(settings.tip_loss_exponent),
                    z: z.clone(),
                    t: t.clone(),
                }
            })
            .collect();
        Self::assemble(n, c, 0.0, settings.eccentricity * c, &rows)
    }

    /// The matrices of a uniform wing section (no tip loss; the aerodynamic centre at the
    /// quarter chord).
    pub fn section(section: &WingSection) -> Self {
        let (f, g, w) = section.tables();
        let m = section.terms;
        let n = 2 * m;
        let rows: Vec<Strip> = (0..w.len())
            .map(|p| {
                let mut z = vec![0.0; n];
                let mut t = vec![0.0; n];
                z[..m].copy_from_slice(&f.f[p * m..(p + 1) * m]);
                t[m..].copy_from_slice(&g.f[p * m..(p + 1) * m]);
                Strip {
                    weight: w[p] * section.half_span,
                    lift_slope: section.lift_slope,
                    tip_factor: 1.0,
                    z,
                    t,
                }
            })
            .collect();
        Self::assemble(
            n,
            section.chord,
            section.theodorsen_a(),
            section.eccentricity() * section.chord,
            &rows,
        )
    }

    /// Number of generalised coordinates n.
    pub fn dofs(&self) -> usize {
        self.ma.nrows()
    }

    /// The three-quarter-chord point behind the axis, d = b (1/2 - a) (m).
    pub fn collocation(&self) -> f64 {
        self.semichord * (0.5 - self.a)
    }

    /// The quasi-steady limit (B, C): C(k) = 1, no apparent mass, the downwash at the
    /// aerodynamic centre instead of the three-quarter chord (no pitch-rate lift), and the
    /// empirical pitch damping M_thetadot in its place: B = Wz - c^3 M_thetadot / 8 Tt, C = Wt.
    /// For the plate these are the matrices of [`crate::aero::StripTheory::matrices`] (the same
    /// integrals summed in another order: equal to round-off).
    pub fn quasi_steady(&self, pitch_damping: f64) -> (Mat<f64>, Mat<f64>) {
        let c3 = self.chord.powi(3);
        let b = Mat::from_fn(self.dofs(), self.dofs(), |i, j| {
            self.wz[(i, j)] - c3 * pitch_damping / 8.0 * self.tt[(i, j)]
        });
        (b, self.wt.clone())
    }
}

/// The unsteady aeroelastic system of one structure at one air density, in the mass-normalised
/// in-vacuo modal coordinates q = Phi r of its structure (docs/model.md section 12):
///
/// * finite state: the state x = [Omega r; r'; Omega y1; Omega y2] of dimension 4n with the Jones
///   lag states y_j' = r - beta_j y_j, beta_j = b_j V / b;
/// * p-k: the 2n x 2n state matrix of the frequency-domain aerodynamics at a reduced frequency.
///
/// ```
/// use towsteer_core::{section::WingSection, unsteady::UnsteadySystem, theodorsen};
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

/// [`UnsteadySystem::analyse`] on the parts of the search.
pub(crate) fn analyse_parts(
    parts: &AnalysisParts,
    v_max: f64,
    zeta: f64,
) -> Result<StabilityResult, Error> {
    analyse_parts_with(parts, v_max, zeta, None)
}

/// [`analyse_parts`] with the search at zero damping already done (`zero`: its flutter point
/// and speeds), as when the speeds at several requirements are wanted.
pub(crate) fn analyse_parts_with(
    parts: &AnalysisParts,
    v_max: f64,
    zeta: f64,
    zero: Option<(Option<FlutterPoint>, usize)>,
) -> Result<StabilityResult, Error> {
    use crate::settings::{limits, within};
    within("v_max", v_max, limits::V_MAX)?;
    crate::settings::in_range(
        "damping_required",
        zeta,
        limits::DAMPING_REQUIRED.0,
        limits::DAMPING_REQUIRED.1,
    )?;
    let divergence_speed = stability::divergence_speed(&parts.wet_modal, v_max)?;
    let (flutter, scan_speeds) = if zeta > 0.0 {
        // Under a requirement only a branch's fall to zeta_req from above counts; one that
        // never rises above zeta_req before it goes unstable counts at its instability (its
        // damping ratio is 0 < zeta_req there), so the speed never exceeds the one at zeta = 0.
        let (at_zero, speeds) = match zero {
            Some(z) => z,
            None => flutter_given(parts, v_max, 0.0, divergence_speed)?,
        };
        let (flutter, more) = match flutter_given(parts, v_max, zeta, divergence_speed) {
            Ok(found) => found,
            // Failed somewhere below the ceiling: when the plate flutters at zero damping below
            // that, only the speeds up to there matter, and the failure stands only if it
            // recurs in the search repeated with that ceiling.
            Err(e) => match at_zero {
                Some(f0) => {
                    flutter_given(parts, f0.speed, zeta, divergence_speed).map_err(|_| e)?
                }
                None => return Err(e),
            },
        };
        (stability::lower(flutter, at_zero), speeds + more)
    } else {
        flutter_given(parts, v_max, zeta, divergence_speed)?
    };
    Ok(StabilityResult {
        flutter,
        divergence_speed,
        natural_frequencies_hz: parts.natural_frequencies_hz.clone(),
        v_max,
        scan_speeds,
        unconverged: None,
    })
}

/// The tracked finite-state search alone at required damping `zeta` (no zero-damping cap).
pub(crate) fn flutter_at(
    parts: &AnalysisParts,
    v_max: f64,
    zeta: f64,
) -> Result<(Option<FlutterPoint>, usize), Error> {
    let divergence = stability::divergence_speed(&parts.wet_modal, v_max)?;
    flutter_given(parts, v_max, zeta, divergence)
}

/// [`flutter_at`] for a model whose lowest divergence speed below `v_max` is `divergence`.
fn flutter_given(
    parts: &AnalysisParts,
    v_max: f64,
    zeta: f64,
    divergence: Option<f64>,
) -> Result<(Option<FlutterPoint>, usize), Error> {
    stability::finite_state::flutter(
        &parts.wet,
        &stability::finite_state::Search::new(v_max, zeta, divergence),
    )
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

    /// Flutter (the tracked search of the finite-state model on its leading modes with
    /// checks of the reduction and confirmation on all modes, docs/model.md section 12),
    /// divergence (the static problem, where C(0) = 1: det(Omega^2 + rho V^2 Wt) = 0) and the
    /// natural frequencies, with the ceiling `v_max` and required damping ratio `zeta`.
    pub fn analyse(&self, v_max: f64, zeta: f64) -> Result<StabilityResult, Error> {
        let wet = self.mats.wet()?;
        let wet_modal = ModalSystem {
            n: self.n,
            omega2: wet.omega2.clone(),
            b: wet.da.clone(),
            c: wet.wt.clone(),
            phi: Mat::zeros(0, self.n),
            rho: self.rho,
        };
        let parts = AnalysisParts {
            natural_frequencies_hz: self.natural_frequencies_hz(),
            wet_modal,
            wet,
        };
        analyse_parts(&parts, v_max, zeta)
    }

    /// The brute-force reference of the tracked search: the dense scan
    /// ([`crate::stability::state::state_flutter`]) of
    /// the full minimal realisation on a uniform grid of step `step` from `step` to `v_max`,
    /// every root near the boundary polished on T(lambda) ([`UnsteadySystem::polish_root`]),
    /// with the number of eigen solves. Slow (one dense solve of order 2n + 2r a speed); the
    /// tests compare [`UnsteadySystem::analyse`] with it.
    pub fn dense_flutter(
        &self,
        v_max: f64,
        zeta: f64,
        step: f64,
    ) -> Result<(Option<FlutterPoint>, usize), Error> {
        let scan = StateScan {
            v_min: step,
            v_max,
            step,
            damping_required: zeta,
        };
        let dim = self.minimal_state_dim();
        Ok(crate::stability::state::state_flutter_polished(
            dim,
            |v, s| self.write_minimal_state_matrix(v, s),
            |v, z| self.polish_root(v, z).unwrap_or(z),
            &scan,
        )?)
    }

    /// The root of the finite-state model at speed `v` nearest `lambda` (an eigenvalue of the
    /// state matrix from a dense solve), polished on the model's nonlinear eigenproblem
    /// T(lambda) r = 0 of the n modal coordinates (docs/model.md section 12), whose round-off is
    /// near the backward error of T rather than of the dense solve: `None` when the iteration
    /// does not converge (keep the dense root then).
    pub fn polish_root(&self, v: f64, lambda: Complex64) -> Option<Complex64> {
        stability::finite_state::polish(&self.mats, v, lambda)
    }

    /// The largest Re lambda + zeta |lambda| over the oscillatory roots of the minimal
    /// finite-state matrix at `v` (dense, the roots within 1e-6 of the spectrum's scale of the
    /// boundary polished by [`UnsteadySystem::polish_root`]), with that scale.
    pub fn envelope(&self, v: f64, zeta: f64) -> Result<(f64, f64), Error> {
        let dim = self.minimal_state_dim();
        let mut s = self.minimal_state_matrix(v);
        let mut eigs = vec![Complex64::new(0.0, 0.0); dim];
        crate::eig::eigenvalues(
            &mut s,
            dim,
            &mut eigs,
            &mut crate::eig::EigWorkspace::new(dim),
        )
        .map_err(NumericalError::from)?;
        let scale = eigs.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let g = eigs
            .iter()
            .filter(|z| z.im > 1e-9 * scale.max(1.0))
            .map(|&z| {
                let z = if z.re + zeta * z.norm() > -1e-6 * scale {
                    self.polish_root(v, z).unwrap_or(z)
                } else {
                    z
                };
                z.re + zeta * z.norm()
            })
            .fold(f64::NEG_INFINITY, f64::max);
        Ok((g, scale))
    }

    /// The p-k roots at speed `v`: for each `start` eigenvalue (the previous speed's roots), the
    /// root of the p-k matrix at k = Im(p) b / V iterated to a fixed point with `c_of_k`.
    fn pk_roots(
        &self,
        v: f64,
        start: &[Complex64],
        c_of_k: &dyn Fn(f64) -> Complex64,
        ws: &mut PkWorkspace,
    ) -> Result<Vec<Complex64>, Error> {
        let mut out = Vec::with_capacity(start.len());
        for &p0 in start {
            let mut p = p0;
            let mut k = p.im * self.b / v;
            let mut converged = false;
            // h(k) = Im p(k) b / V - k = 0: fixed-point steps first, then secant steps (with
            // the last two iterates), which also converge where the fixed point oscillates.
            let mut prev: Option<(f64, f64)> = None;
            for it in 0..PK_ITERATIONS {
                self.pk_matrix(v, k, c_of_k(k), &mut ws.s);
                crate::eig::eigenvalues(&mut ws.s, 2 * self.n, &mut ws.eigs, &mut ws.eig)
                    .map_err(NumericalError::from)?;
                // The root nearest the last one (continuity in k), from the previous speed's root.
                p = ws
                    .eigs
                    .iter()
                    .filter(|z| z.im > 0.0)
                    .min_by(|a, b| (**a - p).norm().total_cmp(&(**b - p).norm()))
                    .copied()
                    .unwrap_or(Complex64::new(p.re, 0.0));
                let h = p.im * self.b / v - k;
                if h.abs() <= 1e-11 * k.max(1e-3) {
                    converged = true;
                    break;
                }
                let next = match prev {
                    Some((k1, h1)) if it >= 3 && (h - h1).abs() > 0.0 => {
                        let step = -h * (k - k1) / (h - h1);
                        // Keep the secant step within a factor of the fixed-point step.
                        k + step.clamp(-4.0 * h.abs(), 4.0 * h.abs())
                    }
                    _ => k + h,
                };
                prev = Some((k, h));
                k = next.max(1e-9);
            }
            // A strongly damped root (damping ratio above 0.05) may have no p-k fixed point
            // (the method is exact only on the axis); its last iterate is kept, since it cannot
            // be a crossing. A root near the axis must converge.
            if !converged && p.re > -0.05 * p.norm() {
                return Err(NumericalError::Refinement {
                    speed: v,
                    re: p.re,
                    im: p.im,
                }
                .into());
            }
            out.push(p);
        }
        Ok(out)
    }

    /// The p-k flutter point with lift deficiency `c_of_k` ([`crate::theodorsen::theodorsen`]
    /// for the exact C(k)), following the lowest `modes` in-vacuo modes from `step` m/s in steps
    /// of `step` up to `v_max`, the crossing located by bisection to 1e-9 relative. A mode whose
    /// root becomes real stops being followed (divergence is a static question,
    /// [`UnsteadySystem::analyse`]).
    pub fn pk_flutter(
        &self,
        c_of_k: &dyn Fn(f64) -> Complex64,
        modes: usize,
        step: f64,
        v_max: f64,
    ) -> Result<Option<FlutterPoint>, Error> {
        use crate::settings::{in_range, limits, within};
        within("v_max", v_max, limits::V_MAX)?;
        // At most 10^5 speeds: the step is bounded below by v_max / 1e5.
        in_range("p-k speed step", step, v_max * 1e-5, v_max)?;
        in_range("p-k modes", modes as f64, 1.0, self.n as f64)?;
        let modes = modes.min(self.n);
        let mut ws = PkWorkspace::new(2 * self.n);
        let mut roots: Vec<Complex64> = (0..modes)
            .map(|i| Complex64::new(0.0, self.omega[i]))
            .collect();
        let mut v_prev = step;
        roots = self.pk_roots(v_prev, &roots, c_of_k, &mut ws)?;
        let steps = (v_max / step).ceil() as usize;
        for i in 2..=steps {
            let v = (i as f64 * step).min(v_max);
            let next = self.pk_roots(v, &roots, c_of_k, &mut ws)?;
            if let Some(m) = (0..modes).find(|&m| {
                roots[m].im > 0.0 && next[m].im > 0.0 && roots[m].re < 0.0 && next[m].re >= 0.0
            }) {
                let (mut lo, mut hi) = (v_prev, v);
                let (mut p_lo, mut p_hi) = (roots[m], next[m]);
                for _ in 0..80 {
                    if hi - lo <= 1e-9 * hi {
                        break;
                    }
                    let mid = 0.5 * (lo + hi);
                    let p = self.pk_roots(mid, &[p_lo], c_of_k, &mut ws)?[0];
                    if p.re >= 0.0 {
                        hi = mid;
                        p_hi = p;
                    } else {
                        lo = mid;
                        p_lo = p;
                    }
                }
                return Ok(Some(FlutterPoint {
                    speed: hi,
                    frequency_hz: p_hi.im / std::f64::consts::TAU,
                    mode: m,
                }));
            }
            // Roots that became real are no longer followed.
            roots = on_axis_when_real(next);
            v_prev = v;
        }
        Ok(None)
    }
}

impl UnsteadySystem {
    /// A V-g / V-f sweep by the p-k method with lift deficiency `c_of_k`: the lowest `modes`
    /// in-vacuo modes followed through the ascending `speeds` (each > 0), as frequency (Hz)
    /// and damping ratio -Re p / |p| per mode (`None` once a root has become real). Exact on
    /// the axis, so the damping ratio crosses zero at the p-k flutter speed.
    ///
    /// ```
    /// use towsteer_core::{section::WingSection, theodorsen::theodorsen, UnsteadySystem};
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
    ) -> Result<Vec<stability::SweepPoint>, Error> {
        let modes = modes.min(self.n);
        let mut ws = PkWorkspace::new(2 * self.n);
        let mut roots: Vec<Complex64> = (0..modes)
            .map(|i| Complex64::new(0.0, self.omega[i]))
            .collect();
        let mut out = Vec::with_capacity(speeds.len());
        let mut v_prev = 0.0;
        for &v in speeds {
            let v_top = crate::settings::limits::V_MAX.1;
            if !(v > v_prev && v <= v_top) {
                return Err(crate::error::SettingsError::OutOfRange {
                    field: "p-k sweep speed (each above the one before, the first above 0)",
                    value: v,
                    // The open bound v_prev as the closed range's first admissible value.
                    min: v_prev.next_up(),
                    max: v_top,
                }
                .into());
            }
            // Steps of at most 1 % of the largest frequency's k change keep the roots followed:
            // substeps of at most 2 m/s between the requested speeds.
            let sub = ((v - v_prev) / 2.0).ceil().max(1.0) as usize;
            for i in 1..=sub {
                let vi = v_prev + (v - v_prev) * i as f64 / sub as f64;
                roots = on_axis_when_real(self.pk_roots(vi, &roots, c_of_k, &mut ws)?);
            }
            out.push(stability::SweepPoint {
                speed: v,
                modes: roots
                    .iter()
                    .map(|p| (p.im > 0.0).then(|| (p.im / std::f64::consts::TAU, -p.re / p.norm())))
                    .collect(),
            });
            v_prev = v;
        }
        Ok(out)
    }
}

/// The p-k roots to follow at the next speed: a root that became real (Im <= 0) is put on the
/// real axis, where it is no longer followed as an oscillation.
fn on_axis_when_real(roots: Vec<Complex64>) -> Vec<Complex64> {
    roots
        .into_iter()
        .map(|p| {
            if p.im > 0.0 {
                p
            } else {
                Complex64::new(p.re, 0.0)
            }
        })
        .collect()
}

/// Iterations of the p-k fixed point in k (it contracts fast: 5-10 are typical).
const PK_ITERATIONS: usize = 200;

struct PkWorkspace {
    s: Vec<f64>,
    eigs: Vec<Complex64>,
    eig: crate::eig::EigWorkspace,
}

impl PkWorkspace {
    fn new(dim: usize) -> Self {
        Self {
            s: vec![0.0; dim * dim],
            eigs: vec![Complex64::new(0.0, 0.0); dim],
            eig: crate::eig::EigWorkspace::new(dim),
        }
    }
}
