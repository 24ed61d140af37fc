//! The aeroelastic system A q'' + rho V B q' + (rho V^2 C + E) q = 0 (paper Eq. 19), its state
//! matrix (Eq. 20) and its mass-normalised modal form.

use faer::{Mat, Side};

use crate::error::{NumericalError, SystemError};
use crate::linalg;

/// The matrices of an aeroelastic system and the air density.
///
/// Any structure can be analysed through this type (the "generic entry"): A must be
/// symmetric positive definite and E symmetric positive definite; B and C are arbitrary.
///
/// ```
/// use faer::Mat;
/// use towsteer_core::AeroelasticSystem;
/// let a = Mat::<f64>::identity(1, 1);
/// let e = Mat::<f64>::from_fn(1, 1, |_, _| 4.0);
/// let z = Mat::<f64>::zeros(1, 1);
/// let sys = AeroelasticSystem::new(a, z.clone(), z, e, 1.225).unwrap();
/// let s = sys.state_matrix(10.0);
/// assert_eq!(s[(1, 0)], -4.0);
/// assert_eq!(s[(0, 1)], 1.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct AeroelasticSystem {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    e: Mat<f64>,
    rho: f64,
}

fn check(name: &'static str, m: &Mat<f64>, n: usize) -> Result<(), SystemError> {
    if m.nrows() != n || m.ncols() != n {
        return Err(SystemError::Shape {
            name,
            rows: m.nrows(),
            cols: m.ncols(),
            n,
        });
    }
    for j in 0..n {
        for i in 0..n {
            let v = m[(i, j)];
            if !v.is_finite() {
                return Err(SystemError::NotFinite {
                    name,
                    row: i,
                    col: j,
                    value: v,
                });
            }
        }
    }
    Ok(())
}

fn check_symmetric(name: &'static str, m: &Mat<f64>) -> Result<(), SystemError> {
    let n = m.nrows();
    let scale = (0..n).map(|i| m[(i, i)].abs()).fold(0.0, f64::max);
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (m[(i, j)], m[(j, i)]);
            if (a - b).abs() > 1e-10 * scale.max(a.abs()).max(b.abs()) {
                return Err(SystemError::NotSymmetric {
                    name,
                    row: i,
                    col: j,
                    a,
                    b,
                });
            }
        }
    }
    Ok(())
}

pub(crate) fn row_major(m: &Mat<f64>) -> Vec<f64> {
    let (r, c) = (m.nrows(), m.ncols());
    let mut out = vec![0.0; r * c];
    for i in 0..r {
        for j in 0..c {
            out[i * c + j] = m[(i, j)];
        }
    }
    out
}

impl AeroelasticSystem {
    /// A system from its mass `a`, aerodynamic damping `b`, aerodynamic stiffness `c`,
    /// structural stiffness `e` (all n x n) and air density `rho` (kg/m^3).
    pub fn new(
        a: Mat<f64>,
        b: Mat<f64>,
        c: Mat<f64>,
        e: Mat<f64>,
        rho: f64,
    ) -> Result<Self, SystemError> {
        let n = a.nrows();
        if n == 0 {
            return Err(SystemError::Empty);
        }
        check("A", &a, n)?;
        check("B", &b, n)?;
        check("C", &c, n)?;
        check("E", &e, n)?;
        check_symmetric("A", &a)?;
        check_symmetric("E", &e)?;
        if !(rho > 0.0 && rho.is_finite()) {
            return Err(SystemError::AirDensity(rho));
        }
        for (name, m) in [("A", &a), ("E", &e)] {
            let mut l = row_major(m);
            linalg::cholesky(&mut l, n)
                .map_err(|pivot| SystemError::NotPositiveDefinite { name, pivot })?;
        }
        Ok(Self { a, b, c, e, rho })
    }

    /// Number of degrees of freedom n.
    pub fn dofs(&self) -> usize {
        self.a.nrows()
    }

    /// Mass matrix A.
    pub fn mass(&self) -> &Mat<f64> {
        &self.a
    }

    /// Aerodynamic damping matrix B.
    pub fn aero_damping(&self) -> &Mat<f64> {
        &self.b
    }

    /// Aerodynamic stiffness matrix C.
    pub fn aero_stiffness(&self) -> &Mat<f64> {
        &self.c
    }

    /// Structural stiffness matrix E.
    pub fn stiffness(&self) -> &Mat<f64> {
        &self.e
    }

    /// Air density rho (kg/m^3).
    pub fn air_density(&self) -> f64 {
        self.rho
    }

    /// The same system at another air density.
    pub fn with_air_density(&self, rho: f64) -> Result<Self, SystemError> {
        if !(rho > 0.0 && rho.is_finite()) {
            return Err(SystemError::AirDensity(rho));
        }
        Ok(Self {
            rho,
            ..self.clone()
        })
    }

    /// State matrix S(V) = [0, I; -A^-1 (rho V^2 C + E), -rho V A^-1 B] (paper Eq. 20), of order
    /// 2n, for the state [q; q'].
    pub fn state_matrix(&self, speed: f64) -> Mat<f64> {
        let n = self.dofs();
        let rho = self.rho;
        let k = Mat::from_fn(n, n, |i, j| {
            -(rho * speed * speed * self.c[(i, j)] + self.e[(i, j)])
        });
        let d = Mat::from_fn(n, n, |i, j| -rho * speed * self.b[(i, j)]);
        let llt = self
            .a
            .llt(Side::Lower)
            .expect("A was checked positive definite at construction");
        use faer::linalg::solvers::Solve;
        let ak = llt.solve(&k);
        let ad = llt.solve(&d);
        Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - n == i)),
            (false, true) => ak[(i - n, j)],
            (false, false) => ad[(i - n, j - n)],
        })
    }

    /// The mass-normalised modal form of the system (all n in-vacuo modes).
    pub fn modal(&self) -> Result<ModalSystem, NumericalError> {
        ModalSystem::new(self)
    }
}

/// The system in mass-normalised in-vacuo modal coordinates q = Phi r:
/// r'' + rho V Bt r' + (rho V^2 Ct + Omega^2) r = 0, with Phi^T A Phi = I, Phi^T E Phi = Omega^2,
/// Bt = Phi^T B Phi, Ct = Phi^T C Phi. It has the same eigenvalues as the original system;
/// truncating to the leading K modes is the Galerkin projection onto the first K modes.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalSystem {
    /// Number of modes n.
    pub n: usize,
    /// Squared natural circular frequencies, ascending (rad^2/s^2).
    pub omega2: Vec<f64>,
    /// Bt, row-major n x n.
    pub b: Vec<f64>,
    /// Ct, row-major n x n.
    pub c: Vec<f64>,
    /// Mode shapes Phi (columns) in the original coordinates.
    pub phi: Mat<f64>,
    /// Air density.
    pub rho: f64,
}

/// K = L^-1 E L^-T (symmetrised) for the Cholesky factor `l` of a mass matrix (row-major, lower)
/// and the stiffness `e` (row-major): its eigenvalues are the squared natural frequencies.
fn whitened(l: &[f64], e: &[f64], n: usize) -> Mat<f64> {
    let mut x = e.to_vec();
    linalg::solve_lower(l, n, &mut x, n);
    let mut xt = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            xt[j * n + i] = x[i * n + j];
        }
    }
    linalg::solve_lower(l, n, &mut xt, n);
    Mat::from_fn(n, n, |i, j| 0.5 * (xt[i * n + j] + xt[j * n + i]))
}

/// The squared natural frequencies (ascending) of the mass with Cholesky factor `l` and the
/// stiffness `e` (both row-major), without the mode shapes.
pub(crate) fn natural_omega2(l: &[f64], e: &[f64], n: usize) -> Result<Vec<f64>, NumericalError> {
    let k = whitened(l, e, n);
    let mut w = k
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|_| NumericalError::SymmetricEigen { n })?;
    w.sort_by(f64::total_cmp);
    linalg::clear_upper_vector_state();
    Ok(w)
}

impl ModalSystem {
    /// The same system with its modes in the order `order` (a permutation of 0..n): mode i of
    /// the result is mode `order[i]` of this one. Its eigenvalues are the same; a scan on its
    /// leading K modes is the Galerkin projection onto the modes `order[..K]`.
    pub(crate) fn reordered(&self, order: &[usize]) -> Self {
        let n = self.n;
        Self {
            n,
            omega2: order.iter().map(|&i| self.omega2[i]).collect(),
            b: linalg::permuted(&self.b, order),
            c: linalg::permuted(&self.c, order),
            phi: Mat::from_fn(self.phi.nrows(), n, |r, i| self.phi[(r, order[i])]),
            rho: self.rho,
        }
    }

    /// Modal form of `sys` from the generalised symmetric eigenproblem E phi = omega^2 A phi.
    pub fn new(sys: &AeroelasticSystem) -> Result<Self, NumericalError> {
        let n = sys.dofs();
        let mut l = row_major(&sys.a);
        linalg::cholesky(&mut l, n).map_err(|_| NumericalError::SymmetricEigen { n })?;
        Self::with_cholesky(&l, &row_major(&sys.e), &sys.b, &sys.c, sys.rho)
    }

    /// Modal form from the Cholesky factor `l` of A (row-major, lower), E (row-major), B, C.
    pub(crate) fn with_cholesky(
        l: &[f64],
        e: &[f64],
        b: &Mat<f64>,
        c: &Mat<f64>,
        rho: f64,
    ) -> Result<Self, NumericalError> {
        let n = b.nrows();
        let evd = whitened(l, e, n)
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| NumericalError::SymmetricEigen { n })?;
        let omega2: Vec<f64> = (0..n).map(|i| evd.S()[i]).collect();
        // Phi = L^-T U.
        let u = evd.U();
        let mut phi_rm = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                phi_rm[i * n + j] = u[(i, j)];
            }
        }
        linalg::solve_lower_transpose(l, n, &mut phi_rm, n);
        let phi = Mat::from_fn(n, n, |i, j| phi_rm[i * n + j]);
        let project = |m: &Mat<f64>| {
            let t = phi.transpose() * m * &phi;
            row_major(&t)
        };
        let (b, c) = (project(b), project(c));
        linalg::clear_upper_vector_state();
        Ok(Self {
            n,
            b,
            c,
            omega2,
            phi,
            rho,
        })
    }

    /// The state matrix of the leading `k` modes at speed `v` in the balanced modal state
    /// z = [Omega r; r']: [0, Omega; -(rho V^2 Ct + Omega^2) Omega^-1, -rho V Bt]. It is similar to
    /// the paper's S(V) for k = n (same eigenvalues) but well scaled for any M.
    pub fn state_matrix(&self, v: f64, k: usize) -> Mat<f64> {
        let k = k.min(self.n);
        let n = self.n;
        let w = self.balancing();
        Mat::from_fn(2 * k, 2 * k, |i, j| match (i < k, j < k) {
            (true, true) => 0.0,
            (true, false) => {
                if j - k == i {
                    w[i]
                } else {
                    0.0
                }
            }
            (false, true) => {
                let (r, c) = (i - k, j);
                let mut kij = self.rho * v * v * self.c[r * n + c];
                if r == c {
                    kij += self.omega2[r];
                }
                -kij / w[c]
            }
            (false, false) => -self.rho * v * self.b[(i - k) * n + (j - k)],
        })
    }

    /// The balancing factors Omega_i = sqrt(|omega_i^2|) of the modal state z = [Omega r; r']
    /// (never zero, so that Omega^-1 exists).
    pub fn balancing(&self) -> Vec<f64> {
        self.omega2
            .iter()
            .map(|x| x.abs().sqrt().max(f64::MIN_POSITIVE))
            .collect()
    }

    /// Natural frequencies (Hz), ascending.
    pub fn natural_frequencies_hz(&self) -> Vec<f64> {
        self.omega2
            .iter()
            .map(|w2| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect()
    }
}
