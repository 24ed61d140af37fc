//! The tow-steered plate: settings + design -> aeroelastic system -> stability.

use faer::Mat;
use num_complex::Complex64;

use crate::aero::finite_state::{AnalysisParts, UnsteadySystem};
use crate::aero::strip::StripTheory;
use crate::aero::unsteady::UnsteadyMatrices;
use crate::aero::Aerodynamics;
use crate::eig;
use crate::error::{Error, NumericalError};
use crate::linalg;
use crate::settings::{Design, Settings, ValidSettings};
use crate::stability::finite_state;
use crate::stability::{self, StabilityOptions, StabilityResult, ValidityLimit};
use crate::structure::laminate::Laminate;
use crate::structure::ritz::{mass_matrix, stiffness_matrix, Quadrature};
use crate::system::{row_major, AeroelasticSystem, ModalSystem};

/// A plate model for one set of [`Settings`]: everything that does not depend on the design
/// (quadrature, basis, aerodynamic matrices, the mass matrix per unit surface density and its
/// Cholesky factor) is computed once; [`PlateModel::analyse`] then evaluates designs.
///
/// ```
/// use towsteer_core::{Design, PlateModel, Settings};
/// let model = PlateModel::new(Settings::default()).unwrap();
/// let r = model.analyse(&Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83)).unwrap();
/// assert!((r.instability_speed().unwrap() - 40.543).abs() < 0.02); // docs/model.md section 8
/// ```
#[derive(Debug, Clone)]
pub struct PlateModel {
    settings: ValidSettings,
    quad: Quadrature,
    /// Mass matrix for unit surface density.
    unit_mass: Mat<f64>,
    /// Its Cholesky factor, row-major lower.
    unit_chol: Vec<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    /// The columns of C that are not identically zero (the twist terms: strip theory has no
    /// lift from plunge displacement), on which divergence is solved.
    c_columns: Vec<usize>,
    /// The unsteady strip matrices (design-independent), built at the first unsteady analysis.
    unsteady: std::sync::OnceLock<UnsteadyMatrices>,
}

impl PlateModel {
    /// Validates `settings` and precomputes the design-independent parts of the model.
    pub fn new(settings: Settings) -> Result<Self, Error> {
        Self::from_valid(ValidSettings::new(settings)?)
    }

    /// Precomputes the design-independent parts of the model of `settings`.
    pub fn from_valid(settings: ValidSettings) -> Result<Self, Error> {
        let quad = Quadrature::of(&settings);
        let n = settings.dofs();
        let unit_mass = mass_matrix(&quad, settings.span, settings.chord, 1.0);
        let mut unit_chol = row_major(&unit_mass);
        linalg::cholesky(&mut unit_chol, n).map_err(|_| NumericalError::SymmetricEigen { n })?;
        let (b, c) = StripTheory::of(&settings).matrices(&quad);
        let c_columns = (0..n)
            .filter(|&j| (0..n).any(|i| c[(i, j)] != 0.0))
            .collect();
        Ok(Self {
            settings,
            quad,
            unit_mass,
            unit_chol,
            b,
            c,
            c_columns,
            unsteady: std::sync::OnceLock::new(),
        })
    }

    /// What the unsteady flutter and hump searches need of `design` (its frequencies and
    /// T(lambda) in its wet modes).
    pub(crate) fn unsteady_parts(&self, design: &Design) -> Result<AnalysisParts, Error> {
        let sys = self.system(design)?;
        UnsteadySystem::analysis_parts(
            sys.mass().clone(),
            sys.stiffness().clone(),
            self.unsteady_matrices(),
            self.settings.air_density,
        )
    }

    /// The unsteady strip matrices of these settings (computed once).
    fn unsteady_matrices(&self) -> &UnsteadyMatrices {
        self.unsteady
            .get_or_init(|| UnsteadyMatrices::plate(&self.settings, &self.quad))
    }

    /// The settings of this model.
    pub fn settings(&self) -> &Settings {
        self.settings.get()
    }

    /// The settings of this model, validated.
    pub fn valid_settings(&self) -> &ValidSettings {
        &self.settings
    }

    /// The Gauss rule and the Ritz functions tabulated on it, on which the matrices are
    /// assembled.
    pub fn quadrature(&self) -> &Quadrature {
        &self.quad
    }

    /// Degrees of freedom N M (2M for the chordwise-rigid plate).
    pub fn dofs(&self) -> usize {
        self.settings.dofs()
    }

    /// Options of the stability analysis implied by the settings.
    pub fn stability_options(&self) -> StabilityOptions {
        StabilityOptions {
            v_max: self.settings.v_max,
            damping_required: self.settings.damping_required,
            ..StabilityOptions::default()
        }
    }

    /// Structural stiffness E of a design.
    pub fn stiffness(&self, design: &Design) -> Result<Mat<f64>, Error> {
        design.validate()?;
        self.settings.check_laminate(design.plies())?;
        let lam = Laminate::new(&self.settings, design);
        let n = self.dofs();
        let mut e = Mat::<f64>::zeros(n, n);
        stiffness_matrix(
            &self.quad,
            &lam,
            self.settings.span,
            self.settings.chord,
            &mut e,
        );
        Ok(e)
    }

    /// The aeroelastic system (A, B, C, E, rho) of a design.
    pub fn system(&self, design: &Design) -> Result<AeroelasticSystem, Error> {
        let e = self.stiffness(design)?;
        let rho_h = self.settings.surface_density(design.plies());
        let a = Mat::from_fn(self.dofs(), self.dofs(), |i, j| {
            rho_h * self.unit_mass[(i, j)]
        });
        Ok(AeroelasticSystem::new(
            a,
            self.b.clone(),
            self.c.clone(),
            e,
            self.settings.air_density,
        )?)
    }

    /// The modal form of a design's system (the cached Cholesky factor of the mass is reused).
    pub fn modal(&self, design: &Design) -> Result<ModalSystem, Error> {
        let e = self.stiffness(design)?;
        self.modal_of(design, &e)
    }

    fn modal_of(&self, design: &Design, e: &Mat<f64>) -> Result<ModalSystem, Error> {
        let scale = self.settings.surface_density(design.plies()).sqrt();
        let l: Vec<f64> = self.unit_chol.iter().map(|v| v * scale).collect();
        Ok(ModalSystem::with_cholesky(
            &l,
            &row_major(e),
            &self.b,
            &self.c,
            self.settings.air_density,
        )?)
    }

    /// Flutter, divergence and natural frequencies of a design, under the aerodynamics of the
    /// settings ([`Settings::aero`]).
    ///
    /// The search runs up to the lower of `v_max` and the speed up to which the aerodynamics is
    /// trusted for this design ([`Settings::validity_speed`]); when that limit is the lower,
    /// [`StabilityResult::limited_by`] says so and a design stable up to it is reported as
    /// [`StabilityResult::stable_to`] that speed, with [`StabilityResult::validity_warning`].
    ///
    /// The reported speeds are the first instability of the model's own S(V) at the chosen M
    /// (every root). When that first instability is a flutter in the upper half of the Ritz
    /// spectrum (where the Rayleigh-Ritz frequencies are not converged), the analysis is repeated
    /// at M +- 4 spanwise terms; if the instability moves by more than 1 % in speed or 5 % in
    /// frequency there, or disappears, the result carries [`StabilityResult::unconverged`] and
    /// [`StabilityResult::warning`] says so.
    ///
    /// ```
    /// use towsteer_core::{aero::Aerodynamics, Design, PlateModel, Settings};
    /// let d = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    /// let unsteady = PlateModel::new(Settings { aero: Aerodynamics::Unsteady, ..Settings::default() });
    /// let r = unsteady.unwrap().analyse(&d).unwrap();
    /// assert!((r.instability_speed().unwrap() - 36.050).abs() < 1e-3); // docs/model.md section 12
    /// ```
    pub fn analyse(&self, design: &Design) -> Result<StabilityResult, Error> {
        let mut r = self.analyse_at_m(design, self.settings.damping_required, None)?;
        if let (Some(f), Some(v)) = (r.flutter, r.instability_speed()) {
            let upper = stability::converged_bound_hz(&r.natural_frequencies_hz);
            if f.speed <= v && f.frequency_hz > upper {
                r.unconverged = self.convergence_check(design, f, r.v_max)?;
            }
        }
        Ok(r)
    }

    /// The spanwise and chordwise terms of the convergence check: M + 4 (M - 4 at the top of
    /// the range), and with chordwise bending N + 2 (N - 2 at the top of the range; the
    /// chordwise-rigid plate keeps N = 2).
    fn check_terms(&self) -> (usize, usize) {
        let m = self.settings.terms;
        let terms = if m + 4 <= crate::settings::MAX_TERMS {
            m + 4
        } else {
            m.saturating_sub(4).max(1)
        };
        let n = self.settings.chord_terms;
        let chord_terms = if n <= crate::settings::MIN_CHORD_TERMS {
            n
        } else if n + 2 <= crate::settings::MAX_CHORD_TERMS {
            n + 2
        } else {
            n - 2
        };
        (terms, chord_terms)
    }

    /// The same analysis at [`PlateModel::check_terms`] up to the ceiling `v_top` of the analysis
    /// at M (and N); `None` when its first instability `f` is converged.
    fn convergence_check(
        &self,
        design: &Design,
        f: stability::FlutterPoint,
        v_top: f64,
    ) -> Result<Option<stability::UnconvergedInstability>, Error> {
        let (terms, chord_terms) = self.check_terms();
        let check = PlateModel::new(Settings {
            terms,
            chord_terms,
            gauss_points: self.settings.gauss_points.max(terms + 2),
            ..self.settings().clone()
        })?;
        let other = check.analyse_at_m(design, self.settings.damping_required, Some(v_top))?;
        let converged = match (other.instability_speed(), other.flutter) {
            (Some(v), Some(g)) => {
                (v - f.speed).abs() <= 0.01 * f.speed
                    && (g.frequency_hz - f.frequency_hz).abs() <= 0.05 * f.frequency_hz
            }
            _ => false,
        };
        Ok((!converged).then_some(stability::UnconvergedInstability {
            speed: f.speed,
            frequency_hz: f.frequency_hz,
            terms: self.settings.terms,
            check_terms: terms,
            check_speed: other.instability_speed(),
            chord_terms: self.settings.chord_terms,
            check_chord_terms: chord_terms,
        }))
    }

    /// The search ceiling of `design`, whose smallest squared natural frequency is `omega2_1`:
    /// the lower of `v_max` and the validity speed of the aerodynamics, with the limit when it is
    /// the latter.
    fn ceiling(&self, design: &Design, omega2_1: f64) -> (f64, Option<ValidityLimit>) {
        let v_max = self.settings.v_max;
        let valid = self
            .settings
            .validity_speed(design.plies(), omega2_1.max(0.0).sqrt());
        if valid < v_max {
            let limit = ValidityLimit {
                speed: valid,
                requested_v_max: v_max,
                reason: self.settings.aero.validity_reason(),
            };
            (valid, Some(limit))
        } else {
            (v_max, None)
        }
    }

    /// The analysis at this M (no convergence check) at the required damping ratio `zeta`, up to
    /// `cap`, or to the design's own ceiling ([`PlateModel::ceiling`]) when `None`.
    fn analyse_at_m(
        &self,
        design: &Design,
        zeta: f64,
        cap: Option<f64>,
    ) -> Result<StabilityResult, Error> {
        match self.settings.aero {
            Aerodynamics::QuasiSteady => {
                // The caller may have left AVX state behind (see the function).
                linalg::clear_upper_vector_state();
                let e = self.stiffness(design)?;
                let modal = self.modal_of(design, &e)?;
                let (v_top, limited_by) = match cap {
                    Some(v) => (v, None),
                    None => self.ceiling(design, modal.omega2[0]),
                };
                let opts = StabilityOptions {
                    v_max: v_top,
                    damping_required: zeta,
                    ..StabilityOptions::default()
                };
                let mut r = match self.divergence(&e, v_top)? {
                    Some(divergence_speed) => {
                        stability::analyse_with_divergence(&modal, &opts, divergence_speed)?
                    }
                    None => stability::analyse(&modal, &opts)?,
                };
                r.limited_by = limited_by;
                Ok(r)
            }
            Aerodynamics::Unsteady => {
                // The search needs the frequencies and T(lambda) only, not the finite-state
                // realisation.
                let parts = self.unsteady_parts(design)?;
                let omega_1 = parts.natural_frequencies_hz[0] * std::f64::consts::TAU;
                let (v_top, limited_by) = match cap {
                    Some(v) => (v, None),
                    None => self.ceiling(design, omega_1 * omega_1),
                };
                let mut r = finite_state::analyse_parts(&parts, v_top, zeta)?;
                r.limited_by = limited_by;
                Ok(r)
            }
        }
    }

    /// The analysis of [`PlateModel::analyse`] and the flutter margins of [`PlateModel::margins`]
    /// together, from one search that follows the branches past the instability speed: about
    /// the cost of the analysis alone (docs/model.md section 6, "Flutter margins"; BENCHMARKS.md).
    ///
    /// ```
    /// use towsteer_core::{Design, PlateModel, Settings};
    /// let model = PlateModel::new(Settings::default()).unwrap();
    /// let design = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    /// let (r, m) = model.analyse_with_margins(&design).unwrap();
    /// assert_eq!(r, model.analyse(&design).unwrap());
    /// assert_eq!(m, model.margins(&design, &r).unwrap());
    /// ```
    pub fn analyse_with_margins(
        &self,
        design: &Design,
    ) -> Result<(StabilityResult, stability::FlutterMargins), Error> {
        match self.settings.aero {
            Aerodynamics::QuasiSteady => {
                let (mut r, m) = self.quasi_steady_margins(design, None)?;
                if let (Some(f), Some(v)) = (r.flutter, r.instability_speed()) {
                    let upper = stability::converged_bound_hz(&r.natural_frequencies_hz);
                    if f.speed <= v && f.frequency_hz > upper {
                        r.unconverged = self.convergence_check(design, f, r.v_max)?;
                    }
                }
                Ok((r, m))
            }
            Aerodynamics::Unsteady => {
                let r = self.analyse(design)?;
                let m = self.margins(design, &r)?;
                Ok((r, m))
            }
        }
    }

    /// The flutter margins of a design whose analysis (by [`PlateModel::analyse`]) is `result`:
    /// the instability speed at each of [`stability::MARGIN_DAMPING_RATIOS`] and the hump margin
    /// below `result`'s instability speed, up to the ceiling `result` was searched to.
    /// docs/model.md section 6, "Flutter margins"; under the unsteady aerodynamics the
    /// finite-state model's (section 12).
    ///
    /// ```
    /// use towsteer_core::{Design, PlateModel, Settings};
    /// let model = PlateModel::new(Settings::default()).unwrap();
    /// let design = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    /// let m = model.margins(&design, &model.analyse(&design).unwrap()).unwrap();
    /// let hump = m.hump.unwrap(); // a 47.6 Hz branch falls back to 0.016 at 33.5 m/s
    /// assert!((hump.damping_ratio - 0.016).abs() < 1e-3);
    /// // More damping asked, never more speed granted.
    /// let speeds: Vec<f64> = m.speeds_at_damping.iter().map(|s| s.speed.unwrap()).collect();
    /// assert!(speeds.windows(2).all(|w| w[1] <= w[0]));
    /// ```
    pub fn margins(
        &self,
        design: &Design,
        result: &StabilityResult,
    ) -> Result<stability::FlutterMargins, Error> {
        let v_top = result.v_max;
        match self.settings.aero {
            Aerodynamics::QuasiSteady => Ok(self.quasi_steady_margins(design, Some(v_top))?.1),
            Aerodynamics::Unsteady => {
                let parts = self.unsteady_parts(design)?;
                // The zero-damping search caps every requirement's speed: done once for all.
                let zero = finite_state::ZeroDamping::of(&parts, v_top)?;
                let speeds_at_damping = stability::MARGIN_DAMPING_RATIOS
                    .iter()
                    .map(|&damping_ratio| {
                        let r = finite_state::analyse_parts_with(
                            &parts,
                            v_top,
                            damping_ratio,
                            Some(&zero),
                        )?;
                        Ok(stability::SpeedAtDamping {
                            damping_ratio,
                            speed: r.instability_speed(),
                        })
                    })
                    .collect::<Result<Vec<_>, Error>>()?;
                let hump = finite_state::hump(
                    &parts.wet,
                    stability::converged_bound_hz(&parts.natural_frequencies_hz),
                    result.instability_speed(),
                    v_top,
                    self.settings.damping_required,
                )?;
                Ok(stability::FlutterMargins {
                    speeds_at_damping,
                    hump,
                })
            }
        }
    }

    /// The hump margin alone (the hump of [`PlateModel::margins`]) of `design`, for the `result`
    /// of [`PlateModel::analyse`].
    pub fn hump(
        &self,
        design: &Design,
        result: &StabilityResult,
    ) -> Result<Option<stability::Hump>, Error> {
        Ok(self.margins(design, result)?.hump)
    }

    /// The quasi-steady analysis and margins of `design` from one recording search, up to `cap`
    /// or the design's own ceiling.
    fn quasi_steady_margins(
        &self,
        design: &Design,
        cap: Option<f64>,
    ) -> Result<(StabilityResult, stability::FlutterMargins), Error> {
        linalg::clear_upper_vector_state();
        let e = self.stiffness(design)?;
        let modal = self.modal_of(design, &e)?;
        let (v_top, limited_by) = match cap {
            Some(v) => (v, None),
            None => self.ceiling(design, modal.omega2[0]),
        };
        let opts = StabilityOptions {
            v_max: v_top,
            damping_required: self.settings.damping_required,
            ..StabilityOptions::default()
        };
        let divergence = match self.divergence(&e, v_top)? {
            Some(d) => d,
            None => stability::divergence_speed(&modal, v_top)?,
        };
        let (mut r, m) = stability::analyse_with_margins(&modal, &opts, divergence)?;
        r.limited_by = limited_by;
        Ok((r, m))
    }

    /// Divergence on the columns S of C that are not zero, or `None` when that is no smaller
    /// than the whole problem: with C = C_S P_S^T, the nonzero eigenvalues mu = 1 / (rho V^2) of
    /// -E^-1 C are those of the |S| x |S| matrix -(E^-1 C_S)_S (rows S), a half-size eigen solve
    /// for strip theory, whose C has no plunge columns. The result is the one of
    /// [`stability::divergence_speed`] on the modal form, by a cheaper route.
    fn divergence(&self, e: &Mat<f64>, v_max: f64) -> Result<Option<Option<f64>>, Error> {
        let n = self.dofs();
        let cols = &self.c_columns;
        let m = cols.len();
        if m == n {
            return Ok(None);
        }
        let mut l = row_major(e);
        if linalg::cholesky(&mut l, n).is_err() {
            return Ok(None);
        }
        // X = E^-1 C_S (n x m) by the Cholesky factor of E.
        let mut x = vec![0.0; n * m];
        for i in 0..n {
            for (k, &j) in cols.iter().enumerate() {
                x[i * m + k] = self.c[(i, j)];
            }
        }
        linalg::solve_lower(&l, n, &mut x, m);
        linalg::solve_lower_transpose(&l, n, &mut x, m);
        let mut g = vec![0.0; m * m];
        for (r, &i) in cols.iter().enumerate() {
            for k in 0..m {
                g[r * m + k] = -x[i * m + k];
            }
        }
        let mut mu = vec![Complex64::new(0.0, 0.0); m];
        eig::eigenvalues(&mut g, m, &mut mu, &mut eig::EigWorkspace::new(m))
            .map_err(NumericalError::from)?;
        Ok(Some(stability::divergence_from_eigenvalues(
            &mu,
            self.settings.air_density,
            v_max,
        )))
    }
}

impl PlateModel {
    /// The unsteady (Theodorsen, finite-state) system of a design: the plate's A and E with the
    /// strip matrices of [`UnsteadyMatrices::plate`] (docs/model.md section 12).
    ///
    /// ```
    /// use towsteer_core::{Design, PlateModel, Settings};
    /// let model = PlateModel::new(Settings { terms: 6, ..Settings::default() }).unwrap();
    /// let sys = model.unsteady_system(&Design::c1()).unwrap();
    /// assert_eq!(sys.state_dim(), 48); // 4n: [q; q'] and two Jones lag states per coordinate
    /// ```
    pub fn unsteady_system(&self, design: &Design) -> Result<UnsteadySystem, Error> {
        let sys = self.system(design)?;
        UnsteadySystem::new(
            sys.mass().clone(),
            sys.stiffness().clone(),
            self.unsteady_matrices(),
            self.settings.air_density,
        )
    }
}

impl PlateModel {
    /// The gust forcing vector G of A q'' + rho V B q' + (rho V^2 C + E) q = -rho V w_g G for an
    /// upward vertical gust w_g (m/s), which raises the angle of attack by w_g / V:
    /// G_i = int_0^s [c a_w Z_i / 2 - c^2 e a_w Theta_i / 2] dx (the strip terms of the first
    /// two terms of B, docs/model.md section 5), length N M (zero on the chordwise-bending
    /// coordinates, whose least-squares heave and pitch vanish: section 15).
    ///
    /// ```
    /// use towsteer_core::{PlateModel, Settings};
    /// let model = PlateModel::new(Settings::default()).unwrap();
    /// let g = model.gust_forcing();
    /// assert_eq!(g.len(), 24);
    /// assert!(g[0] > 0.0 && g[12] < 0.0); // lift on plunge, nose-down moment ahead of the axis
    /// ```
    pub fn gust_forcing(&self) -> Vec<f64> {
        let m = self.settings.terms;
        let strip = StripTheory::of(&self.settings);
        let (s, c, e) = (
            self.settings.span,
            self.settings.chord,
            self.settings.eccentricity,
        );
        let mut g = vec![0.0; self.dofs()];
        for (p, (&xi, &w)) in self
            .quad
            .basis
            .points
            .iter()
            .zip(&self.quad.weights)
            .enumerate()
        {
            let aw = w * strip.lift_slope_at(xi);
            for k in 0..m {
                let f = self.quad.basis.value(p, k);
                // dx = s dxi; Z_k0 = f_k, Theta_k1 = f_k / c.
                g[k] += c * s / 2.0 * aw * f;
                g[m + k] -= c * e * s / 2.0 * aw * f;
            }
        }
        g
    }

    /// The tip outputs as rows acting on q (length N M): the plunge at the reference axis at the
    /// tip, sum_k q_k0 f_k(1) (m, positive down), and the tip twist sum_k q_k1 f_k(1) / c (rad,
    /// nose up). With chordwise bending (N > 2) these are the least-squares heave and pitch of
    /// the tip chord (docs/model.md section 15), on which the aerodynamics acts.
    pub fn tip_rows(&self) -> (Vec<f64>, Vec<f64>) {
        let m = self.settings.terms;
        let tip = crate::structure::basis::SpanwiseBasis::new(m, &[1.0]);
        let mut w = vec![0.0; self.dofs()];
        let mut t = vec![0.0; self.dofs()];
        for k in 0..m {
            w[k] = tip.value(0, k);
            t[m + k] = tip.value(0, k) / self.settings.chord;
        }
        (w, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The half-size divergence route of [`PlateModel::analyse`] (the nonzero columns of C) gives
    /// the divergence speed of the full eigen solve on the modal form
    /// ([`stability::divergence_speed`]), for random steered designs, at M = 6, 12 and 20, to
    /// 1e-9 relative; and C has exactly the M plunge columns zero.
    #[test]
    fn divergence_on_the_twist_columns_equals_the_full_solve() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4321);
        let mut rnd = || rng.random::<f64>() * 180.0 - 90.0;
        for terms in [6, 12, 20] {
            let model = PlateModel::new(Settings {
                terms,
                v_max: 400.0,
                ..Settings::default()
            })
            .unwrap();
            assert_eq!(model.c_columns, (terms..2 * terms).collect::<Vec<_>>());
            let mut found = 0;
            for case in 0..12 {
                let layup = if case % 2 == 0 {
                    vec![0.0, -45.0, 45.0]
                } else {
                    vec![15.0, 15.0, 0.0]
                };
                let design = Design::new(layup, rnd(), rnd());
                let e = model.stiffness(&design).unwrap();
                let cheap = model.divergence(&e, 400.0).unwrap().unwrap();
                let modal = model.modal(&design).unwrap();
                let full = stability::divergence_speed(&modal, 400.0).unwrap();
                match (cheap, full) {
                    (Some(a), Some(b)) => {
                        found += 1;
                        assert!((a - b).abs() <= 1e-9 * b, "M = {terms}: {a} vs {b}");
                    }
                    (None, None) => {}
                    other => panic!("M = {terms}, {design:?}: {other:?}"),
                }
            }
            assert!(found >= 4, "M = {terms}: only {found} designs diverge");
        }
    }
}
