//! Error types of the core, one enum per concern, converted upward with `#[from]`.

use thiserror::Error;

pub use crate::eig::NoConvergence;

/// A number as messages print it: six significant digits at most, trailing zeros dropped, in
/// scientific notation below 1e-4 or from 1e6 on in magnitude.
///
/// ```
/// use towsteer_core::error::Sig;
/// assert_eq!(Sig(60.138742).to_string(), "60.1387");
/// assert_eq!(Sig(2000.0).to_string(), "2000");
/// assert_eq!(Sig(0.0001).to_string(), "0.0001");
/// assert_eq!(Sig(1e300).to_string(), "1e300");
/// assert_eq!(Sig(-2.2250738585072014e-308).to_string(), "-2.22507e-308");
/// assert_eq!(Sig(1e-12).to_string(), "1e-12");
/// assert_eq!(Sig(0.0).to_string(), "0");
/// assert_eq!(Sig(f64::NAN).to_string(), "NaN");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sig(pub f64);

impl std::fmt::Display for Sig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if !x.is_finite() || x == 0.0 {
            return write!(f, "{x}");
        }
        let a = x.abs();
        if (1e-4..1e6).contains(&a) {
            // Six significant digits: decimals = 5 - floor(log10 |x|).
            let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
            let s = format!("{x:.decimals$}");
            let s = if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_owned()
            } else {
                s
            };
            f.write_str(&s)
        } else {
            let s = format!("{x:.5e}");
            let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            write!(f, "{mantissa}e{exponent}")
        }
    }
}

/// A setting or design value that is not acceptable.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SettingsError {
    /// A value that must be finite is NaN or infinite.
    #[error("{field} must be a finite number, got {}", Sig(*.value))]
    NotFinite {
        /// Name of the setting.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A value that must be strictly positive is zero or negative.
    #[error("{field} must be positive, got {}", Sig(*.value))]
    NotPositive {
        /// Name of the setting.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A value outside its admissible interval.
    #[error("{field} must lie in [{}, {}], got {}", Sig(*.min), Sig(*.max), Sig(*.value))]
    OutOfRange {
        /// Name of the setting.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// Smallest admissible value.
        min: f64,
        /// Largest admissible value.
        max: f64,
    },
    /// The layup has no plies.
    #[error(
        "layup must list at least one ply (the half stack, outer ply first), got an empty list"
    )]
    EmptyLayup,
    /// Per-ply tow angles whose count differs from the number of half-stack plies.
    #[error("ply_tow must give one [T0, T1] pair per half-stack ply ({plies}), got {pairs}")]
    PlyTowCount {
        /// Plies of the half stack.
        plies: usize,
        /// Pairs given.
        pairs: usize,
    },
    /// Poisson's ratio and moduli that do not give a positive-definite ply stiffness.
    #[error("nu12 = {} is not admissible with E1 = {}, E2 = {}: need nu12^2 < E1/E2", Sig(*.nu12), Sig(*.e1), Sig(*.e2))]
    InadmissiblePoisson {
        /// Major Poisson ratio.
        nu12: f64,
        /// Fibre-direction modulus.
        e1: f64,
        /// Transverse modulus.
        e2: f64,
    },
    /// A pitch-damping derivative that makes the strip aerodynamic damping B indefinite.
    #[error(
        "pitch_damping = {} makes the strip aerodynamic damping negative in torsion with \
         eccentricity {} and lift slope {}: it must lie in [-10, {}) (M_thetadot < -e^2 a0)",
        Sig(*.value), Sig(*.eccentricity), Sig(*.lift_slope), Sig(*.max)
    )]
    PitchDampingNotDissipative {
        /// The rejected value.
        value: f64,
        /// The bound -e^2 a0 it must stay below.
        max: f64,
        /// Eccentricity e.
        eccentricity: f64,
        /// Lift slope a0.
        lift_slope: f64,
    },
    /// A computation the chosen settings do not provide.
    #[error("{what} is not provided")]
    Unsupported {
        /// What was asked for.
        what: &'static str,
    },
    /// A laminate too thick for thin-plate and thin-aerofoil theory.
    #[error(
        "the laminate is {} m thick ({plies} plies), {} chords (chord {} m): thickness over \
         chord must be at most {} (thin-plate and thin-aerofoil theory); use fewer or thinner \
         plies or a wider chord",
        Sig(*.thickness), Sig(*.ratio), Sig(*.chord), Sig(*.max)
    )]
    TooThick {
        /// Thickness over chord h / c.
        ratio: f64,
        /// Plies in all.
        plies: usize,
        /// Thickness h (m).
        thickness: f64,
        /// Chord (m).
        chord: f64,
        /// The largest accepted h / c.
        max: f64,
    },
    /// A laminate too light for strip theory that neglects the air's apparent mass.
    #[error(
        "mass ratio mu = 4 rho_m h / (pi rho c) = {} ({plies} plies) is below {}: \
         quasi-steady strip theory neglects the air's apparent mass, 1/mu of the plate's (the \
         unsteady model takes the same bound, so that both apply to the same plates); use more \
         plies, a denser material, a narrower chord or thinner air",
        Sig(*.mu), Sig(*.min)
    )]
    TooLight {
        /// The mass ratio.
        mu: f64,
        /// Plies in all.
        plies: usize,
        /// The smallest accepted mass ratio.
        min: f64,
    },
}

/// User-supplied aeroelastic matrices that cannot be analysed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SystemError {
    /// Matrices of inconsistent or non-square shape.
    #[error("matrix {name} is {rows}x{cols}, expected {n}x{n}")]
    Shape {
        /// Which matrix (A, B, C or E).
        name: &'static str,
        /// Its rows.
        rows: usize,
        /// Its columns.
        cols: usize,
        /// The expected order.
        n: usize,
    },
    /// The system has no degrees of freedom.
    #[error("the system must have at least one degree of freedom")]
    Empty,
    /// A NaN or infinite entry.
    #[error("matrix {name} has a non-finite entry {} at ({row}, {col})", Sig(*.value))]
    NotFinite {
        /// Which matrix.
        name: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// The entry.
        value: f64,
    },
    /// A matrix that must be symmetric is not.
    #[error(
        "matrix {name} must be symmetric: entry ({row}, {col}) = {} but ({col}, {row}) = {}",
        Sig(*.a),
        Sig(*.b)
    )]
    NotSymmetric {
        /// Which matrix.
        name: &'static str,
        /// Row.
        row: usize,
        /// Column.
        col: usize,
        /// Entry (row, col).
        a: f64,
        /// Entry (col, row).
        b: f64,
    },
    /// A matrix that must be positive definite is not.
    #[error("matrix {name} must be positive definite (Cholesky failed at pivot {pivot})")]
    NotPositiveDefinite {
        /// Which matrix.
        name: &'static str,
        /// Index of the failing pivot.
        pivot: usize,
    },
    /// The air density is not positive and finite.
    #[error("air density must be positive and finite, got {}", Sig(*.0))]
    AirDensity(f64),
}

/// A numerical procedure that did not produce an answer.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum NumericalError {
    /// The dense eigenvalue iteration did not converge.
    #[error(transparent)]
    Eigen(#[from] NoConvergence),
    /// The symmetric eigen solver failed.
    #[error("symmetric eigen decomposition failed for the {n}x{n} modal problem")]
    SymmetricEigen {
        /// Order of the problem.
        n: usize,
    },
    /// A flutter scan took more steps than its bound without reaching its ceiling.
    #[error("the {scan} scan took more than {steps} steps without reaching the ceiling (stopped at V = {} m/s)", Sig(*.speed))]
    ScanSteps {
        /// Which scan.
        scan: &'static str,
        /// The bound on its steps.
        steps: usize,
        /// Where it stopped (m/s).
        speed: f64,
    },
    /// Eigenvector refinement did not converge.
    #[error("eigenpair refinement did not converge at V = {} m/s near lambda = {} + {}i", Sig(*.speed), Sig(*.re), Sig(*.im))]
    Refinement {
        /// Airspeed.
        speed: f64,
        /// Real part of the starting eigenvalue.
        re: f64,
        /// Imaginary part of the starting eigenvalue.
        im: f64,
    },
}

/// Any error of the core.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// Bad settings or design.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// Bad user-supplied system matrices.
    #[error(transparent)]
    System(#[from] SystemError),
    /// A numerical failure.
    #[error(transparent)]
    Numerical(#[from] NumericalError),
}
