//! One eigenpair of the quadratic eigenproblem at one speed, with its speed derivative.

use num_complex::Complex64;

/// A complex number.
pub(crate) type C64 = Complex64;

/// |z| without the overflow guard of `norm()` (hypot), which the magnitudes here never need.
#[inline]
pub(crate) fn mag(z: C64) -> f64 {
    (z.re * z.re + z.im * z.im).sqrt()
}

/// Zero.
pub(crate) const ZERO: C64 = C64::new(0.0, 0.0);

/// One eigenpair of the quadratic eigenproblem at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Eigenpair {
    /// Airspeed (m/s).
    pub speed: f64,
    /// Eigenvalue lambda (1/s).
    pub lambda: C64,
    /// dlambda/dV.
    pub dlambda: C64,
    /// Right eigenvector (modal coordinates, unit norm).
    pub x: Vec<C64>,
    /// Left eigenvector (modal coordinates, unit norm).
    pub y: Vec<C64>,
}

impl Eigenpair {
    /// The margin m = Re lambda + zeta |lambda| and its speed derivative.
    pub(crate) fn margin(&self, zeta: f64) -> (f64, f64) {
        let r = mag(self.lambda);
        let dr = if r > 0.0 {
            (self.lambda.conj() * self.dlambda).re / r
        } else {
            0.0
        };
        (self.lambda.re + zeta * r, self.dlambda.re + zeta * dr)
    }

    /// Damping ratio zeta = -Re lambda / |lambda|.
    pub fn damping_ratio(&self) -> f64 {
        -self.lambda.re / mag(self.lambda)
    }

    /// Frequency Im lambda / 2 pi (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.lambda.im / (2.0 * std::f64::consts::PI)
    }
}
