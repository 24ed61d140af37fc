//! Lamination parameters at K spanwise stations, D(x) interpolated linearly between them, and
//! the flutter and divergence speeds with their gradients from eigenvalue sensitivities.
//!
//! Stations sit at xi_k = k / (K - 1), k = 0..K-1 (root to tip). With hat functions h_k,
//! D(xi) = sum_k h_k(xi) D(zeta_k), and D is affine in zeta (docs/model.md section 3), so
//! E(zeta) = E_0 + sum_(k,j) zeta_kj E_kj with E_0 the stiffness of zeta = 0 and E_kj that of
//! D = h_k(xi) (D(e_j) - D(0)). The parameters are ordered station-major,
//! `[zeta9, zeta10, zeta11, zeta12]` per station.
//!
//! # Sensitivities
//!
//! *Flutter.* In the balanced modal state of the design (`ModalSystem::state_matrix`, fixed
//! modes Phi and factors W = Omega), S = [0, W; -(rho V^2 Ct + Phi^T E Phi) W^-1, -rho V Bt].
//! For a simple eigenvalue lambda with right and left eigenvectors v, u (S v = lambda v,
//! u^T S = lambda u^T), d lambda = u^T dS v / u^T v, with
//! dS/dp = [0, 0; -Phi^T E_p Phi W^-1, 0] and dS/dV = [0, 0; -2 rho V Ct W^-1, -rho Bt].
//! At the flutter point the margin m = Re lambda + zeta_req |lambda| is zero, so
//! dV_f/dp = -(dm/dp) / (dm/dV) (implicit function theorem, valid when dm/dV != 0, i.e. away
//! from a hump's tangency).
//!
//! *Divergence.* sigma = rho V_d^2 is the smallest positive root of det(Omega^2 + sigma Ct) = 0,
//! a real generalised eigenvalue with right and left eigenvectors x, y. Then
//! d sigma/dp = -(y^T Phi^T E_p Phi x) / (y^T Ct x) and dV_d/dp = (d sigma/dp) / (2 rho V_d).

use faer::Mat;
use num_complex::Complex64;
use towsteer_core::stability::{self, StabilityOptions, StabilityResult};
use towsteer_core::structure::laminate::{Bending, Laminate, LaminationParameters};
use towsteer_core::structure::ritz::{stiffness_matrix_with, Quadrature};
use towsteer_core::{AeroelasticSystem, Design, ModalSystem, PlateModel, Settings};

use crate::error::LpError;
use crate::region::{from_array, to_array};

type C64 = Complex64;

/// The plate with D(x) interpolated between lamination parameters at K stations.
///
/// ```
/// use towsteer_core::{Design, PlateModel, Settings};
/// use towsteer_lp::stations::StationModel;
/// let model = PlateModel::new(Settings::default()).unwrap();
/// let st = StationModel::new(&model, &[0.0, -45.0, 45.0], 5).unwrap();
/// // A straight-fibre laminate has the same parameters everywhere: interpolation is exact.
/// let lp = st.sample(&Design::c1());
/// let r = st.analyse(&lp).unwrap();
/// assert!((r.flutter.unwrap().speed - 31.149).abs() < 0.02); // docs/model.md section 8
/// ```
#[derive(Debug, Clone)]
pub struct StationModel {
    settings: Settings,
    options: StabilityOptions,
    laminate: Laminate,
    stations: usize,
    e0: Mat<f64>,
    basis: Vec<Mat<f64>>,
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
}

/// Flutter and divergence of a station design with the gradients of their speeds with respect
/// to the station lamination parameters (station-major, 4 per station).
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The stability analysis of the full model.
    pub result: StabilityResult,
    /// dV_f/dzeta when there is flutter below the ceiling.
    pub flutter_gradient: Option<Vec<f64>>,
    /// dV_d/dzeta when there is divergence below the ceiling.
    pub divergence_gradient: Option<Vec<f64>>,
}

impl Evaluation {
    /// min(flutter, divergence), `None` when both are above the ceiling.
    pub fn instability_speed(&self) -> Option<f64> {
        self.result.instability_speed()
    }
}

/// Hat function of station `k` of `stations` at xi.
fn hat(k: usize, stations: usize, xi: f64) -> f64 {
    let t = xi * (stations - 1) as f64 - k as f64;
    (1.0 - t.abs()).max(0.0)
}

impl StationModel {
    /// The station model of `model`'s settings for laminates of the given half stack (its ply
    /// count fixes the thickness and the mass) and `stations` >= 2 stations.
    pub fn new(model: &PlateModel, layup: &[f64], stations: usize) -> Result<Self, LpError> {
        if stations < 2 {
            return Err(LpError::Option {
                name: "stations",
                expected: "at least 2 (root and tip)",
                value: stations as f64,
            });
        }
        let design = Design::new(layup.to_vec(), 0.0, 0.0);
        let sys = model.system(&design)?;
        let settings = model.settings().clone();
        let laminate = Laminate::new(&settings, &design);
        let quad = Quadrature::of(&settings);
        let n = model.dofs();
        let assemble = |d: &dyn Fn(f64) -> Bending| {
            let mut e = Mat::<f64>::zeros(n, n);
            stiffness_matrix_with(&quad, settings.span, settings.chord, d, &mut e);
            e
        };
        let d0 = laminate.bending_from_lp(&LaminationParameters::default());
        let e0 = assemble(&|_| d0);
        let mut basis = Vec::with_capacity(4 * stations);
        for k in 0..stations {
            for j in 0..4 {
                let mut z = [0.0; 4];
                z[j] = 1.0;
                let dj = laminate.bending_from_lp(&from_array(z));
                let delta: Bending = std::array::from_fn(|i| dj[i] - d0[i]);
                basis.push(assemble(&|xi| {
                    let h = hat(k, stations, xi);
                    delta.map(|v| h * v)
                }));
            }
        }
        Ok(Self {
            options: model.stability_options(),
            settings,
            laminate,
            stations,
            e0,
            basis,
            a: sys.mass().clone(),
            b: sys.aero_damping().clone(),
            c: sys.aero_stiffness().clone(),
        })
    }

    /// Number of stations K.
    pub fn stations(&self) -> usize {
        self.stations
    }

    /// Number of design variables 4K.
    pub fn variables(&self) -> usize {
        4 * self.stations
    }

    /// The settings of the underlying plate model.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// xi of station k.
    pub fn station_xi(&self, k: usize) -> f64 {
        k as f64 / (self.stations - 1) as f64
    }

    /// The lamination parameters of a fibre-angle design at the stations.
    pub fn sample(&self, design: &Design) -> Vec<LaminationParameters> {
        let lam = Laminate::new(&self.settings, design);
        (0..self.stations)
            .map(|k| lam.lamination_parameters_at(self.station_xi(k)))
            .collect()
    }

    /// The interpolated lamination parameters at xi.
    pub fn interpolate(&self, lp: &[LaminationParameters], xi: f64) -> LaminationParameters {
        let mut z = [0.0; 4];
        for (k, p) in lp.iter().enumerate() {
            let h = hat(k, self.stations, xi);
            if h != 0.0 {
                for (zj, pj) in z.iter_mut().zip(to_array(p)) {
                    *zj += h * pj;
                }
            }
        }
        from_array(z)
    }

    /// The interpolated bending stiffness D at xi.
    pub fn bending_at(&self, lp: &[LaminationParameters], xi: f64) -> Bending {
        self.laminate.bending_from_lp(&self.interpolate(lp, xi))
    }

    fn check(&self, lp: &[LaminationParameters]) -> Result<(), LpError> {
        if lp.len() != self.stations {
            return Err(LpError::Option {
                name: "number of station lamination parameters",
                expected: "equal to the number of stations",
                value: lp.len() as f64,
            });
        }
        for (k, p) in lp.iter().enumerate() {
            for (name, v) in ["zeta9", "zeta10", "zeta11", "zeta12"]
                .iter()
                .zip(to_array(p))
            {
                if !v.is_finite() {
                    return Err(LpError::NotFinite {
                        name: format!("{name} of station {k}"),
                        value: v,
                    });
                }
            }
        }
        Ok(())
    }

    /// The structural stiffness E(zeta) = E_0 + sum zeta_kj E_kj.
    pub fn stiffness(&self, lp: &[LaminationParameters]) -> Result<Mat<f64>, LpError> {
        self.check(lp)?;
        let mut e = self.e0.clone();
        for (k, p) in lp.iter().enumerate() {
            for (j, z) in to_array(p).into_iter().enumerate() {
                if z != 0.0 {
                    e += z * &self.basis[4 * k + j];
                }
            }
        }
        Ok(e)
    }

    /// The aeroelastic system of the station design.
    pub fn system(&self, lp: &[LaminationParameters]) -> Result<AeroelasticSystem, LpError> {
        let e = self.stiffness(lp)?;
        let sys = AeroelasticSystem::new(
            self.a.clone(),
            self.b.clone(),
            self.c.clone(),
            e,
            self.settings.air_density,
        )
        .map_err(towsteer_core::Error::from)?;
        Ok(sys)
    }

    fn modal(&self, lp: &[LaminationParameters]) -> Result<ModalSystem, LpError> {
        Ok(self
            .system(lp)?
            .modal()
            .map_err(towsteer_core::Error::from)?)
    }

    /// Flutter and divergence of the station design (the core's hump-safe analysis).
    pub fn analyse(&self, lp: &[LaminationParameters]) -> Result<StabilityResult, LpError> {
        let modal = self.modal(lp)?;
        Ok(stability::analyse(&modal, &self.options).map_err(towsteer_core::Error::from)?)
    }

    /// Flutter and divergence with the gradients of their speeds.
    pub fn evaluate(&self, lp: &[LaminationParameters]) -> Result<Evaluation, LpError> {
        let modal = self.modal(lp)?;
        let result =
            stability::analyse(&modal, &self.options).map_err(towsteer_core::Error::from)?;
        let flutter_gradient = match result.flutter {
            Some(f) => Some(self.flutter_gradient(&modal, f.speed, f.frequency_hz)?),
            None => None,
        };
        let divergence_gradient = match result.divergence_speed {
            Some(v) => Some(self.divergence_gradient(&modal, v)?),
            None => None,
        };
        Ok(Evaluation {
            result,
            flutter_gradient,
            divergence_gradient,
        })
    }

    /// (Phi h)^T E_kj (Phi g) for every basis matrix, for modal-coordinate vectors h, g.
    fn bilinear(&self, modal: &ModalSystem, h: &[C64], g: &[C64]) -> Vec<C64> {
        let n = modal.n;
        let lift = |v: &[C64]| -> Vec<C64> {
            (0..n)
                .map(|i| (0..n).map(|j| v[j] * modal.phi[(i, j)]).sum())
                .collect()
        };
        let (ph, pg) = (lift(h), lift(g));
        self.basis
            .iter()
            .map(|e| {
                let mut s = C64::new(0.0, 0.0);
                for a in 0..n {
                    let mut row = C64::new(0.0, 0.0);
                    for b in 0..n {
                        row += e[(a, b)] * pg[b];
                    }
                    s += ph[a] * row;
                }
                s
            })
            .collect()
    }

    fn flutter_gradient(
        &self,
        modal: &ModalSystem,
        speed: f64,
        frequency_hz: f64,
    ) -> Result<Vec<f64>, LpError> {
        let n = modal.n;
        let s = modal.state_matrix(speed, n);
        let target = C64::new(0.0, 2.0 * std::f64::consts::PI * frequency_hz);
        let (lambda, v) = nearest_eigenpair(&s, target)?;
        let (lambda_left, u) = nearest_eigenpair(&s.transpose().to_owned(), target)?;
        if (lambda - lambda_left).norm() > 1e-6 * lambda.norm().max(1.0) {
            return Err(LpError::Sensitivity(format!(
                "left and right flutter eigenvalues differ at V = {speed} m/s: {lambda} vs {lambda_left}"
            )));
        }
        let w = modal.balancing();
        let rho = modal.rho;
        let (v1, v2) = v.split_at(n);
        let (_, u2) = u.split_at(n);
        let denom: C64 = u.iter().zip(&v).map(|(a, b)| a * b).sum();
        // dS/dV v, lower half: -(2 rho V Ct W^-1 v1 + rho Bt v2).
        let mut dlambda_dv = C64::new(0.0, 0.0);
        for i in 0..n {
            let mut r = C64::new(0.0, 0.0);
            for j in 0..n {
                r += 2.0 * rho * speed * modal.c[i * n + j] * v1[j] / w[j]
                    + rho * modal.b[i * n + j] * v2[j];
            }
            dlambda_dv -= u2[i] * r;
        }
        dlambda_dv /= denom;
        let g: Vec<C64> = (0..n).map(|j| v1[j] / w[j]).collect();
        let zeta = self.options.damping_required;
        let dm = |dl: C64| {
            let r = lambda.norm();
            dl.re + zeta * (lambda.conj() * dl).re / r
        };
        let dm_dv = dm(dlambda_dv);
        if dm_dv.abs() < 1e-12 * lambda.norm() {
            return Err(LpError::Sensitivity(format!(
                "the flutter branch is tangent to the stability boundary at V = {speed} m/s: dV/dp is undefined"
            )));
        }
        Ok(self
            .bilinear(modal, u2, &g)
            .into_iter()
            .map(|b| {
                let dl = -b / denom;
                -dm(dl) / dm_dv
            })
            .collect())
    }

    fn divergence_gradient(&self, modal: &ModalSystem, speed: f64) -> Result<Vec<f64>, LpError> {
        let n = modal.n;
        let w = modal.balancing();
        let rho = modal.rho;
        // mu = 1 / sigma is an eigenvalue of M = -W^-1 Ct W^-1 (as in the core's divergence).
        let m = Mat::from_fn(n, n, |i, j| -modal.c[i * n + j] / (w[i] * w[j]));
        let mu = C64::new(1.0 / (rho * speed * speed), 0.0);
        let (mu_r, xi) = nearest_eigenpair(&m, mu)?;
        let (mu_l, eta) = nearest_eigenpair(&m.transpose().to_owned(), mu)?;
        if (mu_r - mu).norm() > 1e-6 * mu.norm() || (mu_l - mu).norm() > 1e-6 * mu.norm() {
            return Err(LpError::Sensitivity(format!(
                "no real divergence root near V = {speed} m/s (found mu = {mu_r}, {mu_l}, expected {mu})"
            )));
        }
        let x: Vec<C64> = (0..n).map(|i| xi[i] / w[i]).collect();
        let y: Vec<C64> = (0..n).map(|i| eta[i] / w[i]).collect();
        let mut ytcx = C64::new(0.0, 0.0);
        for i in 0..n {
            for j in 0..n {
                ytcx += y[i] * modal.c[i * n + j] * x[j];
            }
        }
        Ok(self
            .bilinear(modal, &y, &x)
            .into_iter()
            .map(|b| {
                let dsigma = -(b / ytcx).re;
                dsigma / (2.0 * rho * speed)
            })
            .collect())
    }
}

/// The eigenvalue of `m` nearest `target` and its eigenvector.
fn nearest_eigenpair(m: &Mat<f64>, target: C64) -> Result<(C64, Vec<C64>), LpError> {
    let evd = m
        .eigen()
        .map_err(|e| LpError::Sensitivity(format!("eigen decomposition failed: {e:?}")))?;
    let s = evd.S();
    let u = evd.U();
    let k = (0..m.nrows())
        .min_by(|&a, &b| {
            let da = (C64::new(s[a].re, s[a].im) - target).norm();
            let db = (C64::new(s[b].re, s[b].im) - target).norm();
            da.total_cmp(&db)
        })
        .ok_or_else(|| LpError::Sensitivity("empty matrix".into()))?;
    let lambda = C64::new(s[k].re, s[k].im);
    let v = (0..m.nrows())
        .map(|i| C64::new(u[(i, k)].re, u[(i, k)].im))
        .collect();
    Ok((lambda, v))
}
