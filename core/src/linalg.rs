//! Small dense kernels on row-major slices for the hot loops: real Cholesky and complex LU
//! with partial pivoting. They allocate nothing; callers own the buffers.

use multiversion::multiversion;
use num_complex::Complex64;

/// In-place Cholesky factor A = L L^T of the n x n row-major SPD matrix `a`; the lower
/// triangle receives L, the strict upper triangle is zeroed. Returns the failing pivot index
/// when `a` is not positive definite.
pub fn cholesky(a: &mut [f64], n: usize) -> Result<(), usize> {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d.is_nan() || d <= 0.0 || d.is_infinite() {
            return Err(j);
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
        for k in j + 1..n {
            a[j * n + k] = 0.0;
        }
    }
    Ok(())
}

/// Solves L X = B in place for the lower-triangular `l` (n x n) and the n x m row-major `b`.
pub fn solve_lower(l: &[f64], n: usize, b: &mut [f64], m: usize) {
    for i in 0..n {
        for k in 0..i {
            let lik = l[i * n + k];
            if lik != 0.0 {
                for j in 0..m {
                    b[i * m + j] -= lik * b[k * m + j];
                }
            }
        }
        let d = l[i * n + i];
        for j in 0..m {
            b[i * m + j] /= d;
        }
    }
}

/// Solves L^T X = B in place for the lower-triangular `l` (n x n) and the n x m row-major `b`.
pub fn solve_lower_transpose(l: &[f64], n: usize, b: &mut [f64], m: usize) {
    for i in (0..n).rev() {
        for k in i + 1..n {
            let lki = l[k * n + i];
            if lki != 0.0 {
                for j in 0..m {
                    b[i * m + j] -= lki * b[k * m + j];
                }
            }
        }
        let d = l[i * n + i];
        for j in 0..m {
            b[i * m + j] /= d;
        }
    }
}

/// Zeroes the upper halves of the vector registers (`vzeroupper`) where the CPU has AVX.
///
/// faer's kernels run with AVX and can return with the upper halves of the YMM registers
/// still set. Until they are cleared, every legacy SSE instruction, which is all of this
/// crate's own code in a portable build, carries a false dependency on them: measured here, the
/// stiffness assembly ran 4x slower after a faer eigen solve than before it. Call this after
/// faer in a hot path, and on entry to one.
#[inline]
pub fn clear_upper_vector_state() {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: `vzeroupper` needs AVX, which was detected just above. It only zeroes bits
        // 128 and up of the vector registers, which the compiler treats as clobbered by it.
        unsafe { std::arch::x86_64::_mm256_zeroupper() }
    }
}

/// Euclidean norm of a complex vector.
pub fn norm(x: &[Complex64]) -> f64 {
    x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt()
}

/// Scales `x` to unit Euclidean norm (no-op for the zero vector).
pub fn normalize(x: &mut [Complex64]) {
    let nrm = norm(x);
    if nrm > 0.0 && nrm.is_finite() {
        let inv = 1.0 / nrm;
        for v in x.iter_mut() {
            *v *= inv;
        }
    }
}

/// The row-major n x n matrix `m` with rows and columns in the order `order` (a permutation of
/// 0..n): entry (i, j) of the result is entry (order[i], order[j]) of `m`.
pub(crate) fn permuted(m: &[f64], order: &[usize]) -> Vec<f64> {
    let n = order.len();
    let mut out = Vec::with_capacity(n * n);
    for &i in order {
        out.extend(order.iter().map(|&j| m[i * n + j]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_detects_indefinite() {
        let mut a = vec![4.0, 2.0, 2.0, 3.0];
        cholesky(&mut a, 2).unwrap();
        assert!((a[0] - 2.0).abs() < 1e-15 && (a[2] - 1.0).abs() < 1e-15);
        let mut bad = vec![1.0, 2.0, 2.0, 1.0];
        assert_eq!(cholesky(&mut bad, 2), Err(1));
    }
}

/// y = A x for a real k x k matrix A given by its transpose `at` (row-major, so that the columns
/// of A are its rows) and a complex x in split form (`xr`, `xi`); overwrites the first k entries
/// of `yr`, `yi`. Column by column, so that the inner loop vectorises.
pub fn real_times_split(
    at: &[f64],
    k: usize,
    xr: &[f64],
    xi: &[f64],
    yr: &mut [f64],
    yi: &mut [f64],
) {
    // As for [`SplitLu::factor`]: the scanning model's order unrolled.
    match k {
        8 => fixed::real_times::<8>(at, xr, xi, yr, yi),
        k => real_times_split_n(at, k, xr, xi, yr, yi),
    }
}

#[multiversion(targets("x86_64+avx2+fma"))]
fn real_times_split_n(
    at: &[f64],
    k: usize,
    xr: &[f64],
    xi: &[f64],
    yr: &mut [f64],
    yi: &mut [f64],
) {
    let (yr, yi) = (&mut yr[..k], &mut yi[..k]);
    yr.fill(0.0);
    yi.fill(0.0);
    for ((col, &a), &b) in at[..k * k].chunks_exact(k).zip(&xr[..k]).zip(&xi[..k]) {
        for ((r, i), &c) in yr.iter_mut().zip(yi.iter_mut()).zip(col) {
            *r += c * a;
            *i += c * b;
        }
    }
}

/// A complex n x n matrix stored as separate row-major real and imaginary parts, factorised in
/// place by [`SplitLu::factor`]: the split layout lets the row updates vectorise.
#[derive(Debug, Clone, Default)]
pub struct SplitLu {
    n: usize,
    re: Vec<f64>,
    im: Vec<f64>,
    piv: Vec<usize>,
    /// Reciprocals of the pivots (real, imaginary parts).
    inv_re: Vec<f64>,
    inv_im: Vec<f64>,
}

impl SplitLu {
    /// Storage for matrices up to `capacity` x `capacity`.
    pub fn new(capacity: usize) -> Self {
        Self {
            n: 0,
            re: vec![0.0; capacity * capacity],
            im: vec![0.0; capacity * capacity],
            piv: vec![0; capacity],
            inv_re: vec![0.0; capacity],
            inv_im: vec![0.0; capacity],
        }
    }

    /// Mutable real and imaginary parts of an n x n matrix to fill (row-major).
    pub fn parts_mut(&mut self, n: usize) -> (&mut [f64], &mut [f64]) {
        self.n = n;
        (&mut self.re[..n * n], &mut self.im[..n * n])
    }

    /// LU with partial pivoting of the filled matrix, in place; pivots smaller than `tiny` in
    /// magnitude are replaced by `tiny`, so that inverse iteration at an exact eigenvalue still works:
    /// the solve then returns a vector dominated by the null direction.
    pub fn factor(&mut self, tiny: f64) {
        // The scanning model's order gets a copy with the order known to the compiler (fully
        // unrolled); every other order takes the general loop.
        match self.n {
            8 => factor_8(
                &mut self.re,
                &mut self.im,
                &mut self.piv,
                &mut self.inv_re,
                &mut self.inv_im,
                tiny,
            ),
            n => self.factor_n(n, tiny),
        }
    }

    fn factor_n(&mut self, n: usize, tiny: f64) {
        factor_general(
            &mut self.re[..n * n],
            &mut self.im[..n * n],
            n,
            &mut self.piv[..n],
            &mut self.inv_re[..n],
            &mut self.inv_im[..n],
            tiny,
        );
    }

    /// Solves A x = b in place with the factors, for b in split form (the first n entries of
    /// `br`, `bi`).
    pub fn solve_split(&self, br: &mut [f64], bi: &mut [f64]) {
        match self.n {
            8 => fixed::solve::<8>(self, br, bi),
            n => self.solve_split_n(n, br, bi),
        }
    }

    fn solve_split_n(&self, n: usize, br: &mut [f64], bi: &mut [f64]) {
        solve_general(self, n, br, bi);
    }

    /// Solves A^H y = b in place with the factors, for b in split form (the first n entries of
    /// `br`, `bi`). Both triangular solves run along the rows of the factors.
    pub fn solve_adjoint_split(&self, br: &mut [f64], bi: &mut [f64]) {
        match self.n {
            8 => fixed::solve_adjoint::<8>(self, br, bi),
            n => solve_adjoint_general(self, n, br, bi),
        }
    }

    /// Solves A x = b in place with the factors (complex interleaved: the reference of the split
    /// solves in the tests).
    #[cfg(test)]
    pub fn solve(&self, b: &mut [Complex64]) {
        let n = self.n;
        let (re, im) = (&self.re, &self.im);
        for k in 0..n {
            b.swap(k, self.piv[k]);
        }
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= Complex64::new(re[i * n + k], im[i * n + k]) * b[k];
            }
            b[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..n {
                s -= Complex64::new(re[i * n + k], im[i * n + k]) * b[k];
            }
            b[i] = s / Complex64::new(re[i * n + i], im[i * n + i]);
        }
    }

    /// Solves A^H y = b in place with the factors (the reference of the split adjoint solve).
    #[cfg(test)]
    pub fn solve_adjoint(&self, b: &mut [Complex64]) {
        let n = self.n;
        let (re, im) = (&self.re, &self.im);
        let conj = |i: usize| Complex64::new(re[i], -im[i]);
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= conj(k * n + i) * b[k];
            }
            b[i] = s / conj(i * n + i);
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..n {
                s -= conj(k * n + i) * b[k];
            }
            b[i] = s;
        }
        for k in (0..n).rev() {
            b.swap(k, self.piv[k]);
        }
    }
}

/// [`SplitLu::solve_split`] at any order, compiled also for AVX2 (as [`factor_general`]).
#[multiversion(targets("x86_64+avx2+fma"))]
fn solve_general(lu: &SplitLu, n: usize, br: &mut [f64], bi: &mut [f64]) {
    let (br, bi) = (&mut br[..n], &mut bi[..n]);
    for k in 0..n {
        br.swap(k, lu.piv[k]);
        bi.swap(k, lu.piv[k]);
    }
    // L (unit lower) forward, row by row.
    for i in 1..n {
        let (lr, li) = (&lu.re[i * n..i * n + i], &lu.im[i * n..i * n + i]);
        let (mut sr, mut si) = (br[i], bi[i]);
        for ((&a, &b), (&xr, &xi)) in lr.iter().zip(li).zip(br[..i].iter().zip(&bi[..i])) {
            sr -= a * xr - b * xi;
            si -= a * xi + b * xr;
        }
        br[i] = sr;
        bi[i] = si;
    }
    // U backward.
    for i in (0..n).rev() {
        let row = i * n + i + 1..(i + 1) * n;
        let (ur, ui) = (&lu.re[row.clone()], &lu.im[row]);
        let (mut sr, mut si) = (br[i], bi[i]);
        for ((&a, &b), (&xr, &xi)) in ur.iter().zip(ui).zip(br[i + 1..].iter().zip(&bi[i + 1..])) {
            sr -= a * xr - b * xi;
            si -= a * xi + b * xr;
        }
        let (pr, pi) = (lu.inv_re[i], lu.inv_im[i]);
        br[i] = sr * pr - si * pi;
        bi[i] = sr * pi + si * pr;
    }
}

/// [`SplitLu::solve_adjoint_split`] at any order, compiled also for AVX2.
#[multiversion(targets("x86_64+avx2+fma"))]
fn solve_adjoint_general(lu: &SplitLu, n: usize, br: &mut [f64], bi: &mut [f64]) {
    let (br, bi) = (&mut br[..n], &mut bi[..n]);
    // U^H z = b: z_i = b_i / conj(u_ii), then b_j -= conj(u_ij) z_i for j > i.
    for i in 0..n {
        let (sr, si) = (br[i], bi[i]);
        let (pr, pi) = (lu.inv_re[i], -lu.inv_im[i]);
        let (zr, zi) = (sr * pr - si * pi, sr * pi + si * pr);
        br[i] = zr;
        bi[i] = zi;
        let row = i * n + i + 1..(i + 1) * n;
        let (ur, ui) = (&lu.re[row.clone()], &lu.im[row]);
        let rest = br[i + 1..].iter_mut().zip(bi[i + 1..].iter_mut());
        for ((r, im), (&a, &b)) in rest.zip(ur.iter().zip(ui)) {
            *r -= a * zr + b * zi;
            *im -= a * zi - b * zr;
        }
    }
    // L^H w = z (unit diagonal): z_j -= conj(l_ij) w_i for j < i.
    for i in (1..n).rev() {
        let (wr, wi) = (br[i], bi[i]);
        let (lr, li) = (&lu.re[i * n..i * n + i], &lu.im[i * n..i * n + i]);
        let rest = br[..i].iter_mut().zip(bi[..i].iter_mut());
        for ((r, im), (&a, &b)) in rest.zip(lr.iter().zip(li)) {
            *r -= a * wr + b * wi;
            *im -= a * wi - b * wr;
        }
    }
    for k in (0..n).rev() {
        br.swap(k, lu.piv[k]);
        bi.swap(k, lu.piv[k]);
    }
}

/// [`factor_general`] at order 8 (the scanning model's), on the matrix copied into local rows
/// of 8 so that the compiler knows every length: each row update is two vector operations per
/// part against a copy of the pivot row that is zero up to the pivot (x - (f 0 - g 0) is x), the
/// same arithmetic as [`factor_general`].
#[multiversion(targets("x86_64+avx2+fma"))]
fn factor_8(
    re: &mut [f64],
    im: &mut [f64],
    piv: &mut [usize],
    inv_re: &mut [f64],
    inv_im: &mut [f64],
    tiny: f64,
) {
    const N: usize = 8;
    let (mut ar, mut ai) = ([[0.0; N]; N], [[0.0; N]; N]);
    for (i, (r, m)) in ar.iter_mut().zip(ai.iter_mut()).enumerate() {
        r.copy_from_slice(&re[i * N..(i + 1) * N]);
        m.copy_from_slice(&im[i * N..(i + 1) * N]);
    }
    let (piv, inv_re, inv_im) = (&mut piv[..N], &mut inv_re[..N], &mut inv_im[..N]);
    for k in 0..N {
        let mut p = k;
        let mut best = ar[k][k] * ar[k][k] + ai[k][k] * ai[k][k];
        for i in k + 1..N {
            let v = ar[i][k] * ar[i][k] + ai[i][k] * ai[i][k];
            if v > best {
                best = v;
                p = i;
            }
        }
        piv[k] = p;
        if p != k {
            ar.swap(k, p);
            ai.swap(k, p);
        }
        if best < tiny * tiny {
            ar[k][k] = tiny;
            ai[k][k] = 0.0;
        }
        let inv = Complex64::new(ar[k][k], ai[k][k]).inv();
        inv_re[k] = inv.re;
        inv_im[k] = inv.im;
        let (mut ur, mut ui) = (ar[k], ai[k]);
        for j in 0..=k {
            ur[j] = 0.0;
            ui[j] = 0.0;
        }
        for i in k + 1..N {
            let f = Complex64::new(ar[i][k], ai[i][k]) * inv;
            if f.re != 0.0 || f.im != 0.0 {
                let (rr, ri) = (&mut ar[i], &mut ai[i]);
                for j in 0..N {
                    rr[j] -= f.re * ur[j] - f.im * ui[j];
                    ri[j] -= f.re * ui[j] + f.im * ur[j];
                }
            }
            ar[i][k] = f.re;
            ai[i][k] = f.im;
        }
    }
    for (i, (r, m)) in ar.iter().zip(ai.iter()).enumerate() {
        re[i * N..(i + 1) * N].copy_from_slice(r);
        im[i * N..(i + 1) * N].copy_from_slice(m);
    }
}

/// Lanes of the row updates: rows of an order that is a multiple of this are updated in whole
/// groups (see [`factor_general`]).
const LANES: usize = 4;

/// LU with partial pivoting of the n x n split matrix (`re`, `im`), in place: the kernel of
/// [`SplitLu::factor`]. Compiled also for AVX2 and chosen at run time; the arithmetic is the
/// same element by element in both (no fused multiply-adds, no reordering), so both give
/// identical factors.
#[multiversion(targets("x86_64+avx2+fma"))]
fn factor_general(
    re: &mut [f64],
    im: &mut [f64],
    n: usize,
    piv: &mut [usize],
    inv_re: &mut [f64],
    inv_im: &mut [f64],
    tiny: f64,
) {
    let (re, im) = (&mut re[..n * n], &mut im[..n * n]);
    // The pivot row from the group that holds column k + 1 on, zero up to column k: the update
    // of a row below then runs over whole groups of LANES columns and leaves its multipliers
    // (columns up to k) as they are, x - (f 0 - g 0) being x.
    let grouped = n.is_multiple_of(LANES);
    let (mut ur, mut ui) = ([0.0; 64], [0.0; 64]);
    let grouped = grouped && n <= 64;
    for k in 0..n {
        let mut p = k;
        let mut best = re[k * n + k] * re[k * n + k] + im[k * n + k] * im[k * n + k];
        for i in k + 1..n {
            let v = re[i * n + k] * re[i * n + k] + im[i * n + k] * im[i * n + k];
            if v > best {
                best = v;
                p = i;
            }
        }
        piv[k] = p;
        if p != k {
            let (top, bottom) = re.split_at_mut(p * n);
            top[k * n..(k + 1) * n].swap_with_slice(&mut bottom[..n]);
            let (top, bottom) = im.split_at_mut(p * n);
            top[k * n..(k + 1) * n].swap_with_slice(&mut bottom[..n]);
        }
        if best < tiny * tiny {
            re[k * n + k] = tiny;
            im[k * n + k] = 0.0;
        }
        let inv = Complex64::new(re[k * n + k], im[k * n + k]).inv();
        inv_re[k] = inv.re;
        inv_im[k] = inv.im;
        let (rtop, rbot) = re.split_at_mut((k + 1) * n);
        let (itop, ibot) = im.split_at_mut((k + 1) * n);
        if grouped {
            let j0 = (k + 1) / LANES * LANES;
            for j in j0..n {
                let keep = j > k;
                ur[j] = if keep { rtop[k * n + j] } else { 0.0 };
                ui[j] = if keep { itop[k * n + j] } else { 0.0 };
            }
            let (urc, _) = ur[j0..n].as_chunks::<LANES>();
            let (uic, _) = ui[j0..n].as_chunks::<LANES>();
            let groups = urc.len();
            for (rrow, irow) in rbot.chunks_exact_mut(n).zip(ibot.chunks_exact_mut(n)) {
                let f = Complex64::new(rrow[k], irow[k]) * inv;
                if f.re != 0.0 || f.im != 0.0 {
                    let (rrc, _) = rrow[j0..].as_chunks_mut::<LANES>();
                    let (ric, _) = irow[j0..].as_chunks_mut::<LANES>();
                    let (rrc, ric) = (&mut rrc[..groups], &mut ric[..groups]);
                    for g in 0..groups {
                        let (rr, ri, cr, ci) = (&mut rrc[g], &mut ric[g], &urc[g], &uic[g]);
                        for l in 0..LANES {
                            let (c, d) = (cr[l], ci[l]);
                            rr[l] -= f.re * c - f.im * d;
                            ri[l] -= f.re * d + f.im * c;
                        }
                    }
                }
                rrow[k] = f.re;
                irow[k] = f.im;
            }
        } else {
            let len = n - k - 1;
            let ur = &rtop[k * n + k + 1..][..len];
            let ui = &itop[k * n + k + 1..][..len];
            for (rrow, irow) in rbot.chunks_exact_mut(n).zip(ibot.chunks_exact_mut(n)) {
                let f = Complex64::new(rrow[k], irow[k]) * inv;
                rrow[k] = f.re;
                irow[k] = f.im;
                if f.re == 0.0 && f.im == 0.0 {
                    continue;
                }
                let rr = &mut rrow[k + 1..][..len];
                let ri = &mut irow[k + 1..][..len];
                for j in 0..len {
                    let (c, d) = (ur[j], ui[j]);
                    rr[j] -= f.re * c - f.im * d;
                    ri[j] -= f.re * d + f.im * c;
                }
            }
        }
    }
}

/// The solves of [`SplitLu`] and [`real_times_split`] for an order N known to the compiler
/// (the scanning model's), with loops of constant length that it unrolls: at order 8 the general
/// loops spend more on their own control than on arithmetic. Compiled also for AVX2 and chosen
/// at run time, with the same arithmetic.
mod fixed {
    use super::SplitLu;
    use multiversion::multiversion;

    #[multiversion(targets("x86_64+avx2+fma"))]
    pub(super) fn real_times<const N: usize>(
        at: &[f64],
        xr: &[f64],
        xi: &[f64],
        yr: &mut [f64],
        yi: &mut [f64],
    ) {
        let at = &at[..N * N];
        let (mut accr, mut acci) = ([0.0; N], [0.0; N]);
        for j in 0..N {
            let (a, b) = (xr[j], xi[j]);
            for i in 0..N {
                accr[i] += at[j * N + i] * a;
                acci[i] += at[j * N + i] * b;
            }
        }
        yr[..N].copy_from_slice(&accr);
        yi[..N].copy_from_slice(&acci);
    }

    #[multiversion(targets("x86_64+avx2+fma"))]
    pub(super) fn solve<const N: usize>(lu: &SplitLu, br: &mut [f64], bi: &mut [f64]) {
        let (re, im) = (&lu.re[..N * N], &lu.im[..N * N]);
        let (br, bi) = (&mut br[..N], &mut bi[..N]);
        for k in 0..N {
            br.swap(k, lu.piv[k]);
            bi.swap(k, lu.piv[k]);
        }
        for i in 1..N {
            let (mut sr, mut si) = (br[i], bi[i]);
            for j in 0..i {
                let (a, b) = (re[i * N + j], im[i * N + j]);
                sr -= a * br[j] - b * bi[j];
                si -= a * bi[j] + b * br[j];
            }
            br[i] = sr;
            bi[i] = si;
        }
        for i in (0..N).rev() {
            let (mut sr, mut si) = (br[i], bi[i]);
            for j in i + 1..N {
                let (a, b) = (re[i * N + j], im[i * N + j]);
                sr -= a * br[j] - b * bi[j];
                si -= a * bi[j] + b * br[j];
            }
            let (pr, pi) = (lu.inv_re[i], lu.inv_im[i]);
            br[i] = sr * pr - si * pi;
            bi[i] = sr * pi + si * pr;
        }
    }

    #[multiversion(targets("x86_64+avx2+fma"))]
    pub(super) fn solve_adjoint<const N: usize>(lu: &SplitLu, br: &mut [f64], bi: &mut [f64]) {
        let (re, im) = (&lu.re[..N * N], &lu.im[..N * N]);
        let (br, bi) = (&mut br[..N], &mut bi[..N]);
        for i in 0..N {
            let (sr, si) = (br[i], bi[i]);
            let (pr, pi) = (lu.inv_re[i], -lu.inv_im[i]);
            let (zr, zi) = (sr * pr - si * pi, sr * pi + si * pr);
            br[i] = zr;
            bi[i] = zi;
            for j in i + 1..N {
                let (a, b) = (re[i * N + j], im[i * N + j]);
                br[j] -= a * zr + b * zi;
                bi[j] -= a * zi - b * zr;
            }
        }
        for i in (1..N).rev() {
            let (wr, wi) = (br[i], bi[i]);
            for j in 0..i {
                let (a, b) = (re[i * N + j], im[i * N + j]);
                br[j] -= a * wr + b * wi;
                bi[j] -= a * wi - b * wr;
            }
        }
        for k in (0..N).rev() {
            br.swap(k, lu.piv[k]);
            bi.swap(k, lu.piv[k]);
        }
    }
}

#[cfg(test)]
mod split_tests {
    use super::*;

    /// A x = b and A^H y = b are solved backward stably: residual <= 1e-13 |A| |x|, at the
    /// orders of the general loops and of the fixed-order kernels (8).
    #[test]
    fn split_lu_solves_and_adjoint_solves() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(99);
        let mut rnd = || rng.random::<f64>() - 0.5;
        for n in [1, 2, 3, 8, 24, 48] {
            let a: Vec<Complex64> = (0..n * n).map(|_| Complex64::new(rnd(), rnd())).collect();
            let b: Vec<Complex64> = (0..n).map(|_| Complex64::new(rnd(), rnd())).collect();
            let mut s = SplitLu::new(n);
            let (re, im) = s.parts_mut(n);
            for (k, z) in a.iter().enumerate() {
                re[k] = z.re;
                im[k] = z.im;
            }
            s.factor(1e-300);
            let (mut x, mut y) = (b.clone(), b.clone());
            s.solve(&mut x);
            s.solve_adjoint(&mut y);
            // The split-form solves (general and fixed-order kernels) agree with them.
            let split = |z: &[Complex64]| -> (Vec<f64>, Vec<f64>) {
                (
                    z.iter().map(|v| v.re).collect(),
                    z.iter().map(|v| v.im).collect(),
                )
            };
            let (mut xr, mut xi) = split(&b);
            let (mut yr, mut yi) = split(&b);
            s.solve_split(&mut xr, &mut xi);
            s.solve_adjoint_split(&mut yr, &mut yi);
            for i in 0..n {
                assert!((Complex64::new(xr[i], xi[i]) - x[i]).norm() <= 1e-13 * norm(&x));
                assert!((Complex64::new(yr[i], yi[i]) - y[i]).norm() <= 1e-13 * norm(&y));
            }
            // A real matrix (the real part of a) times a split vector, against the direct sum.
            let at: Vec<f64> = (0..n * n).map(|k| a[(k % n) * n + k / n].re).collect();
            let (br, bi) = split(&b);
            let (mut pr, mut pi) = (vec![0.0; n], vec![0.0; n]);
            real_times_split(&at, n, &br, &bi, &mut pr, &mut pi);
            for i in 0..n {
                let direct: Complex64 = (0..n).map(|j| a[i * n + j].re * b[j]).sum();
                assert!((Complex64::new(pr[i], pi[i]) - direct).norm() <= 1e-14 * n as f64);
            }
            let anorm = a.iter().map(|z| z.norm()).fold(0.0, f64::max) * n as f64;
            for i in 0..n {
                let (mut ax, mut ahy) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
                for j in 0..n {
                    ax += a[i * n + j] * x[j];
                    ahy += a[j * n + i].conj() * y[j];
                }
                assert!((ax - b[i]).norm() <= 1e-13 * anorm * norm(&x), "n = {n}");
                assert!((ahy - b[i]).norm() <= 1e-13 * anorm * norm(&y), "n = {n}");
            }
        }
    }

    /// An exactly singular matrix still factors (tiny pivot replaced), and the solve returns a
    /// vector dominated by the null direction, as inverse iteration needs.
    #[test]
    fn singular_matrix_gives_null_vector() {
        let mut s = SplitLu::new(2);
        let (re, im) = s.parts_mut(2);
        re.copy_from_slice(&[1.0, 2.0, 2.0, 4.0]);
        im.fill(0.0);
        s.factor(1e-12);
        let mut x = vec![Complex64::new(1.0, 0.0), Complex64::new(0.3, 0.0)];
        s.solve(&mut x);
        normalize(&mut x);
        // Null vector of [[1, 2], [2, 4]] is (2, -1) / sqrt(5).
        assert!(
            (x[0].re.abs() - 2.0 / 5f64.sqrt()).abs() < 1e-9
                && (x[0].re + 2.0 * x[1].re).abs() < 1e-9
        );
    }
}
