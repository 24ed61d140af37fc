//! Scrambled Sobol sequences.
//!
//! Direction numbers: S. Joe and F. Y. Kuo, "Constructing Sobol sequences with better
//! two-dimensional projections", SIAM J. Sci. Comput. 30 (2008) 2635-2654, file
//! new-joe-kuo-6.21201 (dimensions 2 to 21; dimension 1 is van der Corput). Points are produced
//! in Gray-code order from X_0 = 0, as in Joe and Kuo's reference generator, with 32 bits.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha20Rng;

use crate::export::Params;
use crate::{PluginError, Sampler};

use super::check_len;

/// The number of dimensions the built-in direction numbers cover.
pub const SOBOL_MAX_DIMS: usize = 21;

const BITS: usize = 32;

/// (s, a, m_1..m_s) of dimensions 2..=21, from new-joe-kuo-6.21201.
const JOE_KUO: [(u32, u32, &[u32]); SOBOL_MAX_DIMS - 1] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
    (6, 19, &[1, 1, 1, 15, 7, 5]),
    (6, 22, &[1, 3, 1, 15, 13, 25]),
    (6, 25, &[1, 1, 5, 5, 19, 61]),
    (7, 1, &[1, 3, 7, 11, 23, 15, 103]),
    (7, 4, &[1, 3, 7, 13, 13, 15, 69]),
];

/// How the sequence is randomised from the seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scramble {
    /// The plain sequence (the seed is ignored).
    None,
    /// Random digital shift: every coordinate XOR one random 32-bit word per dimension.
    Shift,
    /// Random linear matrix scramble (a random lower-triangular binary matrix with unit diagonal
    /// per dimension applied to the direction numbers, after Matousek) and a digital shift.
    Lms,
}

/// Sobol points in [0, 1)^d, d <= [`SOBOL_MAX_DIMS`], n < 2^32. The scramble's random words
/// come from `ChaCha20Rng::seed_from_u64(seed)`: with `Lms` the 32 matrix rows of every
/// dimension first, then one shift word per dimension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sobol {
    /// The randomisation.
    pub scramble: Scramble,
}

/// The 32 direction numbers v_1..v_32 (as 32-bit integers, v_k = m_k 2^(32-k)) of every
/// dimension below `dims`.
pub fn direction_numbers(dims: usize) -> Vec<[u32; BITS]> {
    let mut all = Vec::with_capacity(dims);
    for j in 0..dims {
        let mut v = [0u32; BITS];
        if j == 0 {
            for (k, vk) in v.iter_mut().enumerate() {
                *vk = 1 << (31 - k);
            }
        } else {
            let (s, a, m) = JOE_KUO[j - 1];
            let s = s as usize;
            for k in 0..BITS {
                v[k] = if k < s {
                    m[k] << (31 - k)
                } else {
                    let mut x = v[k - s] ^ (v[k - s] >> s);
                    for l in 1..s {
                        if (a >> (s - 1 - l)) & 1 == 1 {
                            x ^= v[k - l];
                        }
                    }
                    x
                };
            }
        }
        all.push(v);
    }
    all
}

/// L v for a lower-triangular binary matrix L given by its rows (bit 31 - c of row r is
/// L[r][c]; bit 31 is the most significant digit).
fn matrix_times(rows: &[u32; BITS], v: u32) -> u32 {
    let mut y = 0;
    for (r, row) in rows.iter().enumerate() {
        if (row & v).count_ones() % 2 == 1 {
            y |= 1 << (31 - r);
        }
    }
    y
}

impl Sampler for Sobol {
    fn sample(&self, n: usize, dims: usize, seed: u64, out: &mut [f64]) -> Result<(), PluginError> {
        check_len("sobol", n, dims, out)?;
        let fail = |message: String| PluginError::Strategy {
            strategy: "sobol".to_string(),
            message,
        };
        if dims > SOBOL_MAX_DIMS {
            return Err(fail(format!(
                "dims = {dims} exceeds the {SOBOL_MAX_DIMS} dimensions of the built-in Joe-Kuo direction numbers"
            )));
        }
        if n as u64 > u64::from(u32::MAX) {
            return Err(fail(format!(
                "n = {n} exceeds the 2^32 - 1 points of a 32-bit Sobol sequence"
            )));
        }
        let mut v = direction_numbers(dims);
        let mut shift = vec![0u32; dims];
        if self.scramble != Scramble::None {
            let mut rng = ChaCha20Rng::seed_from_u64(seed);
            if self.scramble == Scramble::Lms {
                for vj in v.iter_mut() {
                    let mut rows = [0u32; BITS];
                    for (r, row) in rows.iter_mut().enumerate() {
                        let below_diagonal = if r == 0 { 0 } else { !(u32::MAX >> r) };
                        *row = (rng.next_u32() & below_diagonal) | (1 << (31 - r));
                    }
                    for vk in vj.iter_mut() {
                        *vk = matrix_times(&rows, *vk);
                    }
                }
            }
            for s in shift.iter_mut() {
                *s = rng.next_u32();
            }
        }
        let scale = 1.0 / (1u64 << 32) as f64;
        let mut x = vec![0u32; dims];
        for i in 0..n {
            if i > 0 {
                // Gray code: the bit that changes is the lowest zero bit of i - 1.
                let c = (i - 1).trailing_ones() as usize;
                for (xj, vj) in x.iter_mut().zip(&v) {
                    *xj ^= vj[c];
                }
            }
            for j in 0..dims {
                out[i * dims + j] = f64::from(x[j] ^ shift[j]) * scale;
            }
        }
        Ok(())
    }
}

pub(super) fn create(p: &Params) -> Result<Box<dyn Sampler>, String> {
    let scramble = match p.choice("scramble", &["shift", "lms", "none"])? {
        "none" => Scramble::None,
        "lms" => Scramble::Lms,
        _ => Scramble::Shift,
    };
    Ok(Box::new(Sobol { scramble }))
}
