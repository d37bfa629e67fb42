//! Dense factorizations in caller-provided storage (no allocation): Cholesky (in
//! its square-root-free LDLᵀ form) for the symmetric positive definite mass
//! matrix, LU with partial pivoting for the
//! non-symmetric ones (joint friction, locked joints). Written here rather than
//! taken from nalgebra/faer because the systems are small (n ≲ 50), the hot loop
//! must not allocate, and each routine is a dozen lines.

// Factorizations index several arrays by the same row and column: index loops
// read like the textbook algorithms.
#![allow(clippy::needless_range_loop)]

/// The matrix is singular (or not positive definite, for Cholesky) at this pivot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Singular {
    /// Row of the failing pivot.
    pub row: usize,
    /// Cholesky only: the pivot is clearly negative, so the matrix is not positive
    /// definite (rather than singular).
    pub negative: bool,
}

impl Singular {
    fn at(row: usize, pivot: f64, scale: f64) -> Singular {
        Singular {
            row,
            negative: pivot < -1e-14 * scale,
        }
    }
}

/// Solves A x = b in place (b becomes x) for symmetric positive definite A,
/// row-major n×n, by the LDLᵀ form of Cholesky (no square roots); A is
/// overwritten by L (below the diagonal) and D (on it). A pivot that is not
/// positive — A singular or not positive definite — is an error.
pub fn cholesky_solve(a: &mut [f64], n: usize, b: &mut [f64]) -> Result<(), Singular> {
    // the one- and two-coordinate systems are common enough for a closed form
    if n == 1 {
        let d = a[0];
        if d.is_nan() || d <= 0.0 {
            return Err(Singular::at(0, d, 0.0));
        }
        b[0] /= d;
        return Ok(());
    }
    if n == 2 {
        let (a11, a12, a22) = (a[0], a[1], a[3]);
        let scale = a11.abs().max(a22.abs());
        let d2 = a22 - a12 * a12 / a11;
        if a11.is_nan() || a11 <= 1e-14 * scale || d2.is_nan() || d2 <= 1e-14 * scale {
            return Err(if a11.is_nan() || a11 <= 1e-14 * scale {
                Singular::at(0, a11, scale)
            } else {
                Singular::at(1, d2, scale)
            });
        }
        let det = a11 * a22 - a12 * a12;
        let (b1, b2) = (b[0], b[1]);
        b[0] = (a22 * b1 - a12 * b2) / det;
        b[1] = (a11 * b2 - a12 * b1) / det;
        return Ok(());
    }
    let mut scale = 0.0f64;
    for i in 0..n {
        scale = scale.max(a[i * n + i].abs());
    }
    // LDLᵀ in place: L below the diagonal, D on it. The loops index a[i n + k] with
    // i, k < n, which the assert below makes sound without per-access checks.
    assert!(
        a.len() >= n * n && b.len() >= n,
        "matrix or vector too short"
    );
    let p = a.as_mut_ptr();
    // SAFETY: every index used is i * n + k with i, k < n, below n * n ≤ a.len().
    let at = |i: usize, k: usize| unsafe { *p.add(i * n + k) };
    let set = |i: usize, k: usize, v: f64| unsafe { *p.add(i * n + k) = v };
    for j in 0..n {
        let mut d = at(j, j);
        for k in 0..j {
            let l = at(j, k);
            d -= l * l * at(k, k);
        }
        if d.is_nan() || d <= 1e-14 * scale {
            return Err(Singular::at(j, d, scale));
        }
        set(j, j, d);
        for i in (j + 1)..n {
            let mut s = at(i, j);
            for k in 0..j {
                s -= at(i, k) * at(j, k) * at(k, k);
            }
            set(i, j, s / d);
        }
    }
    // forward: L z = b; scale: y = z / D; back: Lᵀ x = y
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= at(i, k) * b[k];
        }
        b[i] = s;
    }
    for i in 0..n {
        b[i] /= at(i, i);
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= at(k, i) * b[k];
        }
        b[i] = s;
    }
    Ok(())
}

/// Solves A x = b in place by LU with partial pivoting; `perm` is scratch of n.
pub fn lu_solve(
    a: &mut [f64],
    n: usize,
    b: &mut [f64],
    perm: &mut [usize],
) -> Result<(), Singular> {
    let scale = a.iter().take(n * n).fold(0.0f64, |m, v| m.max(v.abs()));
    for (i, p) in perm.iter_mut().enumerate().take(n) {
        *p = i;
    }
    for k in 0..n {
        let mut p = k;
        let mut best = a[k * n + k].abs();
        for i in (k + 1)..n {
            let v = a[i * n + k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best.is_nan() || best <= 1e-14 * scale {
            return Err(Singular {
                row: k,
                negative: false,
            });
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            b.swap(k, p);
            perm.swap(k, p);
        }
        let pivot = a[k * n + k];
        for i in (k + 1)..n {
            let f = a[i * n + k] / pivot;
            a[i * n + k] = f;
            for j in (k + 1)..n {
                a[i * n + j] -= f * a[k * n + j];
            }
            b[i] -= f * b[k];
        }
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in (i + 1)..n {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s / a[i * n + i];
    }
    Ok(())
}

/// Factors A = P L U in place by partial pivoting, for solving with the same
/// matrix many times ([`lu_apply`]); `perm` receives the row order.
pub fn lu_factor(a: &mut [f64], n: usize, perm: &mut [usize]) -> Result<(), Singular> {
    let scale = a.iter().take(n * n).fold(0.0f64, |m, v| m.max(v.abs()));
    for (i, p) in perm.iter_mut().enumerate().take(n) {
        *p = i;
    }
    for k in 0..n {
        let mut p = k;
        let mut best = a[k * n + k].abs();
        for i in (k + 1)..n {
            let v = a[i * n + k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best.is_nan() || best <= 1e-14 * scale {
            return Err(Singular {
                row: k,
                negative: false,
            });
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            perm.swap(k, p);
        }
        let pivot = a[k * n + k];
        for i in (k + 1)..n {
            let f = a[i * n + k] / pivot;
            a[i * n + k] = f;
            for j in (k + 1)..n {
                a[i * n + j] -= f * a[k * n + j];
            }
        }
    }
    Ok(())
}

/// Solves A x = b in place (b becomes x) with the factors of [`lu_factor`];
/// `work` is scratch of n.
pub fn lu_apply(a: &[f64], n: usize, perm: &[usize], b: &mut [f64], work: &mut [f64]) {
    for i in 0..n {
        work[i] = b[perm[i]];
    }
    for i in 0..n {
        let mut s = work[i];
        for j in 0..i {
            s -= a[i * n + j] * work[j];
        }
        work[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = work[i];
        for j in (i + 1)..n {
            s -= a[i * n + j] * work[j];
        }
        work[i] = s / a[i * n + i];
    }
    b[..n].copy_from_slice(&work[..n]);
}

/// [`lu_factor`] for a complex matrix held as its real and imaginary parts.
pub fn lu_factor_complex(
    re: &mut [f64],
    im: &mut [f64],
    n: usize,
    perm: &mut [usize],
) -> Result<(), Singular> {
    let scale = re
        .iter()
        .zip(im.iter())
        .take(n * n)
        .fold(0.0f64, |m, (a, b)| m.max(a.hypot(*b)));
    for (i, p) in perm.iter_mut().enumerate().take(n) {
        *p = i;
    }
    for k in 0..n {
        let mut p = k;
        let mut best = re[k * n + k].hypot(im[k * n + k]);
        for i in (k + 1)..n {
            let v = re[i * n + k].hypot(im[i * n + k]);
            if v > best {
                best = v;
                p = i;
            }
        }
        if best.is_nan() || best <= 1e-14 * scale {
            return Err(Singular {
                row: k,
                negative: false,
            });
        }
        if p != k {
            for j in 0..n {
                re.swap(k * n + j, p * n + j);
                im.swap(k * n + j, p * n + j);
            }
            perm.swap(k, p);
        }
        let (pr, pi) = (re[k * n + k], im[k * n + k]);
        let d = pr * pr + pi * pi;
        for i in (k + 1)..n {
            // f = a_ik / pivot
            let (ar, ai) = (re[i * n + k], im[i * n + k]);
            let (fr, fi) = ((ar * pr + ai * pi) / d, (ai * pr - ar * pi) / d);
            re[i * n + k] = fr;
            im[i * n + k] = fi;
            for j in (k + 1)..n {
                let (br, bi) = (re[k * n + j], im[k * n + j]);
                re[i * n + j] -= fr * br - fi * bi;
                im[i * n + j] -= fr * bi + fi * br;
            }
        }
    }
    Ok(())
}

/// [`lu_apply`] for the factors of [`lu_factor_complex`]: b = br + i bi.
pub fn lu_apply_complex(
    re: &[f64],
    im: &[f64],
    n: usize,
    perm: &[usize],
    (br, bi): (&mut [f64], &mut [f64]),
    (wr, wi): (&mut [f64], &mut [f64]),
) {
    for i in 0..n {
        wr[i] = br[perm[i]];
        wi[i] = bi[perm[i]];
    }
    for i in 0..n {
        let (mut sr, mut si) = (wr[i], wi[i]);
        for j in 0..i {
            let (lr, li) = (re[i * n + j], im[i * n + j]);
            sr -= lr * wr[j] - li * wi[j];
            si -= lr * wi[j] + li * wr[j];
        }
        wr[i] = sr;
        wi[i] = si;
    }
    for i in (0..n).rev() {
        let (mut sr, mut si) = (wr[i], wi[i]);
        for j in (i + 1)..n {
            let (ur, ui) = (re[i * n + j], im[i * n + j]);
            sr -= ur * wr[j] - ui * wi[j];
            si -= ur * wi[j] + ui * wr[j];
        }
        let (dr, di) = (re[i * n + i], im[i * n + i]);
        let d = dr * dr + di * di;
        wr[i] = (sr * dr + si * di) / d;
        wi[i] = (si * dr - sr * di) / d;
    }
    br[..n].copy_from_slice(&wr[..n]);
    bi[..n].copy_from_slice(&wi[..n]);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded random matrices at several sizes: the residual ‖A x − b‖ is tiny.
    #[test]
    fn residuals_are_small() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in [1, 2, 3, 5, 8, 20] {
            let g: Vec<f64> = (0..n * n).map(|_| rnd()).collect();
            // A = G Gᵀ + n I is SPD; B = G + n I is a general nonsingular matrix
            let mut spd = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    spd[i * n + j] = (0..n).map(|k| g[i * n + k] * g[j * n + k]).sum::<f64>()
                        + if i == j { n as f64 } else { 0.0 };
                }
            }
            let general: Vec<f64> = (0..n * n)
                .map(|k| g[k] + if k % (n + 1) == 0 { 0.5 } else { 0.0 })
                .collect();
            let b: Vec<f64> = (0..n).map(|_| rnd()).collect();
            for (a0, chol) in [(spd.clone(), true), (general.clone(), false)] {
                let mut a = a0.clone();
                let mut x = b.clone();
                let mut perm = vec![0; n];
                if chol {
                    cholesky_solve(&mut a, n, &mut x).unwrap();
                } else {
                    lu_solve(&mut a, n, &mut x, &mut perm).unwrap();
                }
                for i in 0..n {
                    let r: f64 = (0..n).map(|j| a0[i * n + j] * x[j]).sum::<f64>() - b[i];
                    assert!(r.abs() < 1e-12, "n={n} chol={chol} residual {r}");
                }
            }
        }
    }

    /// Factor once, solve many: the residuals of real and complex systems at
    /// several sizes (complex residuals by complex arithmetic written out).
    #[test]
    fn factored_solves_have_small_residuals() {
        let mut seed = 99u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in [1, 2, 3, 7, 13] {
            let a0: Vec<f64> = (0..n * n)
                .map(|k| rnd() + if k % (n + 1) == 0 { 1.0 } else { 0.0 })
                .collect();
            let ai0: Vec<f64> = (0..n * n).map(|_| rnd()).collect();
            let (mut a, mut perm, mut work) = (a0.clone(), vec![0; n], vec![0.0; n]);
            lu_factor(&mut a, n, &mut perm).unwrap();
            for _ in 0..3 {
                let b: Vec<f64> = (0..n).map(|_| rnd()).collect();
                let mut x = b.clone();
                lu_apply(&a, n, &perm, &mut x, &mut work);
                for i in 0..n {
                    let r: f64 = (0..n).map(|j| a0[i * n + j] * x[j]).sum::<f64>() - b[i];
                    assert!(r.abs() < 1e-12, "real n={n}: {r}");
                }
            }
            let (mut re, mut im) = (a0.clone(), ai0.clone());
            lu_factor_complex(&mut re, &mut im, n, &mut perm).unwrap();
            let (mut wr, mut wi) = (vec![0.0; n], vec![0.0; n]);
            let br: Vec<f64> = (0..n).map(|_| rnd()).collect();
            let bi: Vec<f64> = (0..n).map(|_| rnd()).collect();
            let (mut xr, mut xi) = (br.clone(), bi.clone());
            lu_apply_complex(&re, &im, n, &perm, (&mut xr, &mut xi), (&mut wr, &mut wi));
            for i in 0..n {
                let (mut rr, mut ri) = (-br[i], -bi[i]);
                for j in 0..n {
                    let (p, q) = (a0[i * n + j], ai0[i * n + j]);
                    rr += p * xr[j] - q * xi[j];
                    ri += p * xi[j] + q * xr[j];
                }
                assert!(rr.hypot(ri) < 1e-12, "complex n={n}: {rr} {ri}");
            }
        }
    }

    #[test]
    fn singular_matrices_are_reported() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        let mut b = vec![1.0, 1.0];
        assert_eq!(
            lu_solve(&mut a, 2, &mut b, &mut [0, 0]),
            Err(Singular {
                row: 1,
                negative: false
            })
        );
        // diag(1, −1) is regular but not positive definite; diag(1, 0) is singular
        let mut a = vec![1.0, 0.0, 0.0, -1.0];
        assert_eq!(
            cholesky_solve(&mut a, 2, &mut b),
            Err(Singular {
                row: 1,
                negative: true
            })
        );
        let mut a = vec![1.0, 0.0, 0.0, 0.0];
        assert_eq!(
            cholesky_solve(&mut a, 2, &mut b),
            Err(Singular {
                row: 1,
                negative: false
            })
        );
    }
}
