//! Error types of the core, one enum per concern, converted upward with `#[from]`.

use thiserror::Error;

pub use crate::eig::NoConvergence;

/// A setting or design value that is not acceptable.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SettingsError {
    /// A value that must be finite is NaN or infinite.
    #[error("{field} must be a finite number, got {value}")]
    NotFinite {
        /// Name of the setting.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A value that must be strictly positive is zero or negative.
    #[error("{field} must be positive, got {value}")]
    NotPositive {
        /// Name of the setting.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A value outside its admissible interval.
    #[error("{field} must lie in [{min}, {max}], got {value}")]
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
    #[error("nu12 = {nu12} is not admissible with E1 = {e1}, E2 = {e2}: need nu12^2 < E1/E2")]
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
        "pitch_damping = {value} makes the strip aerodynamic damping negative in torsion with \
         eccentricity {eccentricity} and lift slope {lift_slope}: it must lie in [-10, {max}) \
         (M_thetadot < -e^2 a0)"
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
    /// A laminate too thick for thin-plate and thin-aerofoil theory.
    #[error(
        "the laminate is {thickness} m thick ({plies} plies), {ratio} chords (chord {chord} m): \
         thickness over chord must be at most {max} (thin-plate and thin-aerofoil theory); use \
         fewer or thinner plies or a wider chord"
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
        "mass ratio mu = 4 rho_m h / (pi rho c) = {mu} ({plies} plies) is below {min}: \
         quasi-steady strip theory neglects the air's apparent mass, 1/mu of the plate's (the \
         unsteady model takes the same bound, so that both apply to the same plates); use more \
         plies, a denser material, a narrower chord or thinner air"
    )]
    TooLight {
        /// The mass ratio.
        mu: f64,
        /// Plies in all.
        plies: usize,
        /// The smallest accepted mass ratio.
        min: f64,
    },
    /// An analysis ceiling at which the air's stiffness far exceeds the plate's.
    #[error(
        "v_max = {v_max} m/s gives an aerodynamic stiffness ratio pi rho v_max^2 / (m omega_1^2) \
         = {ratio} for this design (mass per unit span m = {mass_per_span} kg/m, first natural \
         frequency {frequency_hz} Hz): it must be at most {max}, i.e. v_max at most {largest} m/s \
         for this plate, or a stiffer or heavier plate"
    )]
    StiffnessRatio {
        /// The ceiling (m/s).
        v_max: f64,
        /// Its stiffness ratio.
        ratio: f64,
        /// First natural frequency (Hz).
        frequency_hz: f64,
        /// Mass per unit span m (kg/m).
        mass_per_span: f64,
        /// The largest accepted ratio.
        max: f64,
        /// The largest accepted ceiling for this design (m/s).
        largest: f64,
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
    #[error("matrix {name} has a non-finite entry {value} at ({row}, {col})")]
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
        "matrix {name} must be symmetric: entry ({row}, {col}) = {a} but ({col}, {row}) = {b}"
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
    #[error("air density must be positive and finite, got {0}")]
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
    #[error("the {scan} scan took more than {steps} steps without reaching the ceiling (stopped at V = {speed} m/s)")]
    ScanSteps {
        /// Which scan.
        scan: &'static str,
        /// The bound on its steps.
        steps: usize,
        /// Where it stopped (m/s).
        speed: f64,
    },
    /// Eigenvector refinement did not converge.
    #[error("eigenpair refinement did not converge at V = {speed} m/s near lambda = {re} + {im}i")]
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
