//! The eigen solver against faer and known spectra.

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn faer_eigs(a: &[f64], n: usize) -> Vec<Complex64> {
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[i * n + j]);
    m.eigenvalues().expect("faer eigenvalues")
}

fn our_eigs(a: &[f64], n: usize) -> Vec<Complex64> {
    let mut ws = EigWorkspace::new(n);
    let mut buf = a.to_vec();
    let mut out = vec![Complex64::new(f64::NAN, f64::NAN); n];
    eigenvalues(&mut buf, n, &mut out, &mut ws).expect("converged");
    out
}

fn frob(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn trace(a: &[f64], n: usize) -> f64 {
    (0..n).map(|i| a[i * n + i]).sum()
}

/// Pairs every eigenvalue in `ours` with its nearest unused one in
/// `reference`; returns the largest pairing distance.
fn max_pair_dist(ours: &[Complex64], reference: &[Complex64]) -> f64 {
    assert_eq!(ours.len(), reference.len());
    let mut used = vec![false; reference.len()];
    let mut worst = 0.0f64;
    for z in ours {
        let (best, d) = reference
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, w)| (j, (z - w).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        used[best] = true;
        worst = worst.max(d);
    }
    worst
}

fn assert_matches_faer(a: &[f64], n: usize, rel_tol: f64) -> Vec<Complex64> {
    let ours = our_eigs(a, n);
    let theirs = faer_eigs(a, n);
    let scale = frob(a).max(f64::MIN_POSITIVE);
    let d = max_pair_dist(&ours, &theirs);
    assert!(
        d <= rel_tol * scale,
        "n={n}: max eigenvalue distance {d:e} > {rel_tol:e} * {scale:e}\nours={ours:?}\nfaer={theirs:?}"
    );
    // Both directions, so that multiplicities agree.
    let d2 = max_pair_dist(&theirs, &ours);
    assert!(d2 <= rel_tol * scale, "n={n}: reverse distance {d2:e}");
    ours
}

fn assert_pair_contract(out: &[Complex64]) {
    let mut j = 0;
    while j < out.len() {
        let z = out[j];
        assert!(z.re.is_finite() && z.im.is_finite(), "non-finite {z}");
        if z.im == 0.0 {
            j += 1;
        } else {
            assert!(
                z.im > 0.0,
                "pair at {j} starts with negative imaginary part: {out:?}"
            );
            assert!(
                j + 1 < out.len(),
                "unpaired complex eigenvalue at end: {out:?}"
            );
            assert_eq!(
                out[j + 1],
                z.conj(),
                "pair at {j} not exactly conjugate: {out:?}"
            );
            j += 2;
        }
    }
}

fn random_matrix(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    (0..n * n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

fn matmul(a: &[f64], b: &[f64], n: usize) -> Vec<f64> {
    let mut c = vec![0.0; n * n];
    for i in 0..n {
        for k in 0..n {
            let aik = a[i * n + k];
            for j in 0..n {
                c[i * n + j] += aik * b[k * n + j];
            }
        }
    }
    c
}

/// Householder reflector `I - 2 u u^T / u^T u` (symmetric and orthogonal).
fn reflector(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    let u: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let uu: f64 = u.iter().map(|x| x * x).sum();
    let mut p = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            p[i * n + j] = f64::from(u8::from(i == j)) - 2.0 * u[i] * u[j] / uu;
        }
    }
    p
}

#[test]
fn eig_random_matches_faer_and_trace() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_e160);
    for n in 1..=40 {
        for _ in 0..3 {
            let a = random_matrix(&mut rng, n);
            let ours = assert_matches_faer(&a, n, 1e-10);
            assert_pair_contract(&ours);
            let sum: Complex64 = ours.iter().sum();
            let tr = trace(&a, n);
            let tol = 1e-12 * (n as f64) * frob(&a);
            assert!((sum.re - tr).abs() <= tol, "n={n}: sum {sum} vs trace {tr}");
            assert!(sum.im.abs() <= tol, "n={n}: imaginary sum {}", sum.im);
        }
    }
}

#[test]
fn eig_random_badly_scaled_matches_faer() {
    // Entries with magnitudes spread over 1e-3..1e8 (not a similarity of a
    // nice matrix), and diagonal similarities D R D^-1 of a random R.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for n in [3, 5, 8, 12, 16, 24, 33, 40] {
        let a: Vec<f64> = (0..n * n)
            .map(|_| {
                let mag = 10f64.powf(rng.random_range(-3.0..8.0));
                mag * rng.random_range(-1.0..1.0)
            })
            .collect();
        let ours = assert_matches_faer(&a, n, 1e-10);
        assert_pair_contract(&ours);
        let sum: Complex64 = ours.iter().sum();
        let tr = trace(&a, n);
        assert!((sum.re - tr).abs() <= 1e-12 * n as f64 * frob(&a));

        let r = random_matrix(&mut rng, n);
        let d: Vec<f64> = (0..n)
            .map(|_| 10f64.powf(rng.random_range(-4.0..4.0)))
            .collect();
        let mut b = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                b[i * n + j] = d[i] * r[i * n + j] / d[j];
            }
        }
        // The eigenvalues of D R D^-1 are those of R; with balancing we
        // recover them to accuracy relative to ||R||, not ||D R D^-1||.
        let ours = our_eigs(&b, n);
        let theirs = faer_eigs(&r, n);
        let dist = max_pair_dist(&ours, &theirs);
        assert!(
            dist <= 1e-9 * frob(&r),
            "n={n}: scaled similarity distance {dist:e}"
        );
    }
}

#[test]
fn eig_small_orders() {
    let mut ws = EigWorkspace::new(4);
    let mut out = [Complex64::new(0.0, 0.0); 4];
    // n = 0
    eigenvalues(&mut [], 0, &mut [], &mut ws).unwrap();
    // n = 1
    let mut a = [-3.5];
    eigenvalues(&mut a, 1, &mut out, &mut ws).unwrap();
    assert_eq!(out[0], Complex64::new(-3.5, 0.0));
    // n = 2, rotation: +i first.
    let mut a = [0.0, 1.0, -1.0, 0.0];
    eigenvalues(&mut a, 2, &mut out, &mut ws).unwrap();
    assert!((out[0] - Complex64::new(0.0, 1.0)).norm() < 1e-15);
    assert_eq!(out[1], out[0].conj());
    // n = 2, [[a, b], [-b, a]] with unequal |b|, |c|.
    let mut a = [2.0, 8.0, -0.5, 2.0];
    eigenvalues(&mut a, 2, &mut out, &mut ws).unwrap();
    assert!((out[0] - Complex64::new(2.0, 2.0)).norm() < 1e-14);
    assert_eq!(out[1], out[0].conj());
    // n = 2, real: [[1, 2], [3, 4]] -> (5 +- sqrt(33)) / 2.
    let mut a = [1.0, 2.0, 3.0, 4.0];
    eigenvalues(&mut a, 2, &mut out, &mut ws).unwrap();
    let mut re = [out[0].re, out[1].re];
    re.sort_by(f64::total_cmp);
    assert_eq!(out[0].im, 0.0);
    assert_eq!(out[1].im, 0.0);
    assert!((re[0] - (5.0 - 33f64.sqrt()) / 2.0).abs() < 1e-14);
    assert!((re[1] - (5.0 + 33f64.sqrt()) / 2.0).abs() < 1e-14);
    // n = 2, lower triangular and upper triangular.
    let mut a = [1.0, 0.0, 5.0, -2.0];
    eigenvalues(&mut a, 2, &mut out, &mut ws).unwrap();
    let mut re = [out[0].re, out[1].re];
    re.sort_by(f64::total_cmp);
    assert_eq!(re, [-2.0, 1.0]);
    // n = 3, zero matrix.
    let mut a = [0.0; 9];
    eigenvalues(&mut a, 3, &mut out, &mut ws).unwrap();
    assert!(out[..3].iter().all(|z| *z == Complex64::new(0.0, 0.0)));
    // n = 4, upper triangular: eigenvalues are the diagonal.
    let mut a = [
        1.0, 2.0, 3.0, 4.0, //
        0.0, -5.0, 6.0, 7.0, //
        0.0, 0.0, 8.0, 9.0, //
        0.0, 0.0, 0.0, 0.5,
    ];
    eigenvalues(&mut a, 4, &mut out, &mut ws).unwrap();
    let mut re: Vec<f64> = out.iter().map(|z| z.re).collect();
    re.sort_by(f64::total_cmp);
    assert_eq!(re, vec![-5.0, 0.5, 1.0, 8.0]);
    assert!(out.iter().all(|z| z.im == 0.0));
}

#[test]
fn eig_workspace_reuse_and_oversized_slices() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut ws = EigWorkspace::new(30);
    assert_eq!(ws.capacity(), 30);
    let mut buf = vec![0.0; 30 * 30 + 5];
    let mut out = vec![Complex64::new(0.0, 0.0); 31];
    for n in [30, 3, 17, 1, 0, 25, 2] {
        let a = random_matrix(&mut rng, n);
        buf[..n * n].copy_from_slice(&a);
        eigenvalues(&mut buf, n, &mut out, &mut ws).unwrap();
        let d = max_pair_dist(&out[..n], &faer_eigs(&a, n));
        assert!(d <= 1e-10 * frob(&a).max(1.0), "n={n}: {d:e}");
    }
}

#[test]
#[should_panic(expected = "exceeds workspace capacity")]
fn eig_panics_when_capacity_exceeded() {
    let mut ws = EigWorkspace::new(2);
    let mut a = [0.0; 9];
    let mut out = [Complex64::new(0.0, 0.0); 3];
    let _ = eigenvalues(&mut a, 3, &mut out, &mut ws);
}

#[test]
#[should_panic(expected = "output slice")]
fn eig_panics_when_output_too_short() {
    let mut ws = EigWorkspace::new(3);
    let mut a = [0.0; 9];
    let mut out = [Complex64::new(0.0, 0.0); 2];
    let _ = eigenvalues(&mut a, 3, &mut out, &mut ws);
}

#[test]
fn eig_non_finite_input_is_an_error() {
    let mut ws = EigWorkspace::new(3);
    let mut out = [Complex64::new(0.0, 0.0); 3];
    let mut a = [1.0, 2.0, 3.0, 4.0, f64::NAN, 6.0, 7.0, 8.0, 9.0];
    assert_eq!(
        eigenvalues(&mut a, 3, &mut out, &mut ws),
        Err(NoConvergence { index: 2, n: 3 })
    );
    let mut a = [f64::INFINITY];
    assert!(eigenvalues(&mut a, 1, &mut out, &mut ws).is_err());
    let e = NoConvergence { index: 2, n: 3 };
    assert_eq!(
        e.to_string(),
        "QR iteration did not converge for eigenvalue 2 of a 3x3 matrix"
    );
}

#[test]
fn eig_rotation_blocks_under_similarity() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let pairs = [
        (-0.3, 2.0),
        (1.5, 0.25),
        (0.0, 1.0),
        (-2.0, 4.0),
        (0.7, 0.7),
        (-0.05, 10.0),
    ];
    let reals = [3.0, -1.25];
    let n = 2 * pairs.len() + reals.len();
    let mut b = vec![0.0; n * n];
    let mut expected = Vec::new();
    for (p, &(re, im)) in pairs.iter().enumerate() {
        let r = 2 * p;
        b[r * n + r] = re;
        b[r * n + r + 1] = im;
        b[(r + 1) * n + r] = -im;
        b[(r + 1) * n + r + 1] = re;
        expected.push(Complex64::new(re, im));
        expected.push(Complex64::new(re, -im));
    }
    for (q, &re) in reals.iter().enumerate() {
        let r = 2 * pairs.len() + q;
        b[r * n + r] = re;
        expected.push(Complex64::new(re, 0.0));
    }
    // S = P1 D P2 with Householder reflectors P1, P2 and D in [0.5, 2]:
    // cond(S) <= 4 and S^-1 = P2 D^-1 P1.
    let p1 = reflector(&mut rng, n);
    let p2 = reflector(&mut rng, n);
    let dg: Vec<f64> = (0..n).map(|_| rng.random_range(0.5..2.0)).collect();
    let mut d = vec![0.0; n * n];
    let mut dinv = vec![0.0; n * n];
    for i in 0..n {
        d[i * n + i] = dg[i];
        dinv[i * n + i] = 1.0 / dg[i];
    }
    let s = matmul(&matmul(&p1, &d, n), &p2, n);
    let sinv = matmul(&matmul(&p2, &dinv, n), &p1, n);
    let a = matmul(&matmul(&s, &b, n), &sinv, n);

    let ours = assert_matches_faer(&a, n, 1e-10);
    assert_pair_contract(&ours);
    let dist = max_pair_dist(&ours, &expected);
    assert!(
        dist <= 1e-12 * frob(&a),
        "distance to exact eigenvalues {dist:e}"
    );
    let dist = max_pair_dist(&expected, &ours);
    assert!(dist <= 1e-12 * frob(&a));
}

#[test]
fn eig_companion_matrix_known_roots() {
    let roots = [
        Complex64::new(-1.0, 0.0),
        Complex64::new(-2.0, 0.0),
        Complex64::new(0.5, 0.0),
        Complex64::new(3.0, 0.0),
        Complex64::new(1.0, 2.0),
        Complex64::new(1.0, -2.0),
        Complex64::new(-0.5, 0.5),
        Complex64::new(-0.5, -0.5),
        Complex64::new(2.5, 0.3),
        Complex64::new(2.5, -0.3),
    ];
    let n = roots.len();
    // Monic polynomial coefficients c[0..=n], c[k] multiplies x^k.
    let mut c = vec![Complex64::new(0.0, 0.0); n + 1];
    c[0] = Complex64::new(1.0, 0.0);
    for (deg, r) in roots.iter().enumerate() {
        // Multiply by (x - r): new[k] = old[k-1] - r old[k].
        for k in (0..=deg + 1).rev() {
            let lower = if k > 0 {
                c[k - 1]
            } else {
                Complex64::new(0.0, 0.0)
            };
            c[k] = lower - r * c[k];
        }
    }
    assert!(c.iter().all(|z| z.im.abs() < 1e-12));
    // Companion matrix: ones on the subdiagonal, last column -c[0..n].
    let mut a = vec![0.0; n * n];
    for i in 1..n {
        a[i * n + i - 1] = 1.0;
    }
    for i in 0..n {
        a[i * n + n - 1] = -c[i].re;
    }
    let ours = assert_matches_faer(&a, n, 1e-10);
    assert_pair_contract(&ours);
    let mut used = [false; 10];
    for z in &ours {
        let (j, d) = roots
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, r)| (j, (z - r).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        used[j] = true;
        assert!(
            d <= 1e-9 * roots[j].norm().max(1.0),
            "root {} found as {z}: {d:e}",
            roots[j]
        );
    }
}

/// State matrix `[[0, I], [-K, -D]]` of order `2 * k.len() / ndof`.
fn state_matrix(k: &[f64], d: &[f64], ndof: usize) -> Vec<f64> {
    let n = 2 * ndof;
    let mut a = vec![0.0; n * n];
    for i in 0..ndof {
        a[i * n + ndof + i] = 1.0;
        for j in 0..ndof {
            a[(ndof + i) * n + j] = -k[i * ndof + j];
            a[(ndof + i) * n + ndof + j] = -d[i * ndof + j];
        }
    }
    a
}

/// Eigenvalues of `lambda^2 + c lambda + w2 = 0` (underdamped assumed).
fn mode_pair(c: f64, w2: f64) -> [Complex64; 2] {
    let disc = c * c - 4.0 * w2;
    assert!(disc < 0.0);
    let re = -0.5 * c;
    let im = 0.5 * (-disc).sqrt();
    [Complex64::new(re, im), Complex64::new(re, -im)]
}

fn assert_relative_match(ours: &[Complex64], expected: &[Complex64], tol: f64) {
    let mut used = vec![false; expected.len()];
    for z in ours {
        let (j, d) = expected
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, r)| (j, (z - r).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        used[j] = true;
        let rel = d / expected[j].norm();
        assert!(
            rel <= tol,
            "eigenvalue {} found as {z}: relative error {rel:e}",
            expected[j]
        );
    }
}

#[test]
fn eig_badly_scaled_mechanical_decoupled() {
    let ndof = 12;
    let zeta = 0.02;
    let kd: Vec<f64> = (0..ndof)
        .map(|i| 10f64.powf(2.0 + 6.0 * i as f64 / (ndof - 1) as f64))
        .collect();
    let mut k = vec![0.0; ndof * ndof];
    let mut d = vec![0.0; ndof * ndof];
    let mut expected = Vec::new();
    for i in 0..ndof {
        k[i * ndof + i] = kd[i];
        d[i * ndof + i] = 2.0 * zeta * kd[i].sqrt();
        expected.extend(mode_pair(d[i * ndof + i], kd[i]));
    }
    let a = state_matrix(&k, &d, ndof);
    let n = 2 * ndof;
    let ours = assert_matches_faer(&a, n, 1e-10);
    assert_pair_contract(&ours);
    // Balancing gives accuracy relative to each eigenvalue, far better
    // than the norm-relative bound (||A|| ~ 1e8, smallest |lambda| ~ 10).
    assert_relative_match(&ours, &expected, 1e-11);
}

#[test]
fn eig_badly_scaled_mechanical_coupled() {
    let mut rng = ChaCha8Rng::seed_from_u64(31337);
    for ndof in [4, 8, 12, 20] {
        // K = G C G with G = diag(sqrt(k_i)), k_i from 1e2 to 1e8, and C a
        // diagonally dominant symmetric matrix (so K is SPD and graded).
        let g: Vec<f64> = (0..ndof)
            .map(|i| 10f64.powf(1.0 + 3.0 * i as f64 / (ndof - 1) as f64))
            .collect();
        let mut cm = vec![0.0; ndof * ndof];
        for i in 0..ndof {
            cm[i * ndof + i] = 1.0;
            for j in 0..i {
                let x = rng.random_range(-0.4..0.4) / ndof as f64;
                cm[i * ndof + j] = x;
                cm[j * ndof + i] = x;
            }
        }
        let (alpha, beta) = (0.1, 1e-5);
        let mut k = vec![0.0; ndof * ndof];
        let mut d = vec![0.0; ndof * ndof];
        for i in 0..ndof {
            for j in 0..ndof {
                k[i * ndof + j] = g[i] * cm[i * ndof + j] * g[j];
                d[i * ndof + j] = beta * k[i * ndof + j] + if i == j { alpha } else { 0.0 };
            }
        }
        let a = state_matrix(&k, &d, ndof);
        let n = 2 * ndof;
        let ours = assert_matches_faer(&a, n, 1e-10);
        assert_pair_contract(&ours);
        let sum: Complex64 = ours.iter().sum();
        let tr = trace(&a, n);
        assert!(
            (sum.re - tr).abs() <= 1e-10 * tr.abs(),
            "sum {sum} vs trace {tr}"
        );

        // Rayleigh damping decouples in the modes of K: each squared
        // frequency w2 gives lambda^2 + (alpha + beta w2) lambda + w2 = 0.
        let km = faer::Mat::<f64>::from_fn(ndof, ndof, |i, j| k[i * ndof + j]);
        let w2 = km.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        let expected: Vec<Complex64> = w2
            .iter()
            .flat_map(|&w2| mode_pair(alpha + beta * w2, w2))
            .collect();
        assert_relative_match(&ours, &expected, 1e-8);
    }
}

#[test]
fn eig_conjugate_pair_ordering_contract() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut ws = EigWorkspace::new(48);
    let mut out = vec![Complex64::new(0.0, 0.0); 48];
    let mut complex_pairs = 0;
    for n in 1..=48 {
        for _ in 0..4 {
            let mut a = random_matrix(&mut rng, n);
            eigenvalues(&mut a, n, &mut out, &mut ws).unwrap();
            assert_pair_contract(&out[..n]);
            complex_pairs += out[..n].iter().filter(|z| z.im > 0.0).count();
        }
    }
    assert!(complex_pairs > 100);
    // Purely rotational matrices: every eigenvalue is complex.
    for m in 1..=10 {
        let n = 2 * m;
        let mut a = vec![0.0; n * n];
        for p in 0..m {
            let r = 2 * p;
            let w = (p + 1) as f64;
            a[r * n + r + 1] = w;
            a[(r + 1) * n + r] = -w;
        }
        let p = reflector(&mut rng, n);
        let mut a = matmul(&matmul(&p, &a, n), &p, n);
        eigenvalues(&mut a, n, &mut out, &mut ws).unwrap();
        assert_pair_contract(&out[..n]);
        assert!(out[..n].iter().all(|z| z.im != 0.0), "{:?}", &out[..n]);
    }
}

#[test]
fn eig_exact_power_of_two_scaling() {
    // The internal prescaling makes the computation invariant under
    // scaling by powers of two (away from the over/underflow guards of
    // the balancing), so the eigenvalues must scale exactly.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for n in [3, 9, 20] {
        let a = random_matrix(&mut rng, n);
        let base = our_eigs(&a, n);
        for k in [-600, -37, 1, 450] {
            let f = pow2(k);
            let b: Vec<f64> = a.iter().map(|x| x * f).collect();
            let scaled = our_eigs(&b, n);
            for (z, w) in scaled.iter().zip(&base) {
                assert_eq!(*z, w * f, "n={n}, k={k}");
            }
        }
        // Near the limits of the exponent range: still accurate.
        for f in [1e-300, 1e300] {
            let b: Vec<f64> = a.iter().map(|x| x * f).collect();
            let scaled = our_eigs(&b, n);
            assert_pair_contract(&scaled);
            let expected: Vec<Complex64> = base.iter().map(|z| z * f).collect();
            let d = max_pair_dist(&scaled, &expected);
            assert!(d <= 1e-12 * f * frob(&a), "n={n}, f={f:e}: {d:e}");
        }
    }
}

#[test]
fn eig_block_triangular_with_tiny_block() {
    // [[R1, C], [0, s R2]] has the eigenvalues of R1 and s times those of
    // R2; for tiny s the QR iteration on the lower block runs on numbers
    // whose products underflow, exercising the scaled fallbacks. (Only
    // normwise accuracy is promised in general; for s below ~1e-210 the
    // balancing itself flushes parts of the lower block to zero.)
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for s in [1e-60, 1e-150, 1e-200] {
        let (n1, n2) = (7, 6);
        let n = n1 + n2;
        let r1 = random_matrix(&mut rng, n1);
        let r2 = random_matrix(&mut rng, n2);
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = if i < n1 && j < n1 {
                    r1[i * n1 + j]
                } else if i < n1 {
                    rng.random_range(-1.0..1.0)
                } else if j >= n1 {
                    s * r2[(i - n1) * n2 + j - n1]
                } else {
                    0.0
                };
            }
        }
        let ours = our_eigs(&a, n);
        assert_pair_contract(&ours);
        let mut expected = faer_eigs(&r1, n1);
        let small: Vec<Complex64> = faer_eigs(&r2, n2).iter().map(|z| z * s).collect();
        expected.extend(&small);
        // Small eigenvalues to relative accuracy, large ones to absolute.
        let (mut big_ours, mut small_ours) = (Vec::new(), Vec::new());
        for z in &ours {
            if z.norm() < 1e-20 {
                small_ours.push(*z);
            } else {
                big_ours.push(*z);
            }
        }
        assert_eq!(small_ours.len(), n2, "s={s:e}: {ours:?}");
        let d = max_pair_dist(&small_ours, &small);
        assert!(
            d <= 1e-10 * s * frob(&r2),
            "s={s:e}: small block distance {d:e}"
        );
        let d = max_pair_dist(&big_ours, &expected[..n1]);
        assert!(
            d <= 1e-10 * frob(&r1),
            "s={s:e}: large block distance {d:e}"
        );
    }
}

#[test]
fn eig_order_64_matches_faer() {
    let mut rng = ChaCha8Rng::seed_from_u64(64);
    for _ in 0..3 {
        let a = random_matrix(&mut rng, 64);
        let ours = assert_matches_faer(&a, 64, 1e-10);
        assert_pair_contract(&ours);
    }
}

#[test]
fn eig_defective_and_repeated() {
    // Jordan-like and repeated eigenvalues must converge (accuracy is
    // limited by the conditioning, ~eps^(1/k) for a k x k Jordan block).
    let n = 6;
    let mut a = vec![0.0; n * n];
    for i in 0..n {
        a[i * n + i] = 2.0;
        if i + 1 < n {
            a[i * n + i + 1] = 1.0;
        }
    }
    let ours = our_eigs(&a, n);
    assert_pair_contract(&ours);
    assert!(ours.iter().all(|z| (z - 2.0).norm() < 1e-2), "{ours:?}");
    // Identity and permutation matrices.
    let mut id = vec![0.0; 25];
    for i in 0..5 {
        id[i * 5 + i] = 1.0;
    }
    assert!(our_eigs(&id, 5)
        .iter()
        .all(|z| *z == Complex64::new(1.0, 0.0)));
    let n = 7;
    let mut perm = vec![0.0; n * n];
    for i in 0..n {
        perm[i * n + (i + 1) % n] = 1.0;
    }
    let ours = our_eigs(&perm, n);
    assert_pair_contract(&ours);
    let expected: Vec<Complex64> = (0..n)
        .map(|k| Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * k as f64 / n as f64))
        .collect();
    assert!(max_pair_dist(&ours, &expected) < 1e-13);
}
