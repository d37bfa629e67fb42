//! Exact solution of small symbolic linear systems by Cramer's rule (used to
//! eliminate q̈ from reactions and holding moments of systems with few degrees of
//! freedom; larger systems are solved numerically by the simulator).

use sym::{Context, Id};

/// Largest system solved symbolically.
pub const MAX_SYMBOLIC_SOLVE: usize = 3;

/// Determinant by cofactor expansion along the first row, simplified.
pub fn determinant(cx: &mut Context, a: &[Vec<Id>]) -> Id {
    let n = a.len();
    match n {
        0 => cx.one(),
        1 => a[0][0],
        _ => {
            let mut terms = Vec::with_capacity(n);
            for j in 0..n {
                let minor: Vec<Vec<Id>> = a[1..]
                    .iter()
                    .map(|row| {
                        row.iter()
                            .enumerate()
                            .filter(|&(k, _)| k != j)
                            .map(|(_, &x)| x)
                            .collect()
                    })
                    .collect();
                let m = determinant(cx, &minor);
                let t = cx.mul2(a[0][j], m);
                terms.push(if j % 2 == 0 { t } else { cx.neg(t) });
            }
            let d = cx.add(&terms);
            cx.simplify(d)
        }
    }
}

/// x with A x = b, each xᵢ = det(Aᵢ)/det(A) with simplified numerator and
/// denominator; `None` when the system is too large or det(A) simplifies to 0.
pub fn solve(cx: &mut Context, a: &[Vec<Id>], b: &[Id]) -> Option<Vec<Id>> {
    let n = a.len();
    if n == 0 || n > MAX_SYMBOLIC_SOLVE {
        return None;
    }
    let det = determinant(cx, a);
    if cx.is_zero(det) {
        return None;
    }
    let inv = cx.powi(det, -1);
    let mut x = Vec::with_capacity(n);
    for i in 0..n {
        let ai: Vec<Vec<Id>> = a
            .iter()
            .zip(b)
            .map(|(row, &bi)| {
                let mut r = row.clone();
                r[i] = bi;
                r
            })
            .collect();
        let num = determinant(cx, &ai);
        x.push(cx.mul2(num, inv));
    }
    Some(x)
}
