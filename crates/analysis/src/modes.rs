//! Natural frequencies and mode shapes of a linearization: undamped from
//! K₀ φ = ω² M₀ φ (M₀ symmetric positive definite: Cholesky, then a symmetric
//! eigenproblem), and with damping the eigenvalues of A with their damping
//! ratios; the stability that follows.

use crate::linear::Linearization;
use nalgebra::DMatrix;

/// One undamped mode.
#[derive(Clone, Debug)]
pub struct Mode {
    /// ω² (negative: a divergent motion, with growth rate √−ω²).
    pub omega_squared: f64,
    /// ω in rad/s (NaN when ω² < 0).
    pub omega: f64,
    /// The shape, its largest component 1.
    pub shape: Vec<f64>,
}

impl Mode {
    /// ω in Hz.
    pub fn hertz(&self) -> f64 {
        self.omega / (2.0 * std::f64::consts::PI)
    }
}

/// One eigenvalue of A.
#[derive(Clone, Copy, Debug)]
pub struct Eigenvalue {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl Eigenvalue {
    /// |λ|, the natural frequency of a damped pair.
    pub fn natural(&self) -> f64 {
        self.re.hypot(self.im)
    }

    /// ζ = −Re λ / |λ| (1 for λ = 0 by convention… reported as NaN).
    pub fn damping_ratio(&self) -> f64 {
        let n = self.natural();
        if n == 0.0 {
            f64::NAN
        } else {
            -self.re / n
        }
    }
}

/// Stability of the linearization.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stability {
    /// Every eigenvalue of A has a negative real part.
    Asymptotic,
    /// No eigenvalue with a positive real part, and K₀ positive definite with
    /// no damping: small oscillations stay small (Lagrange–Dirichlet).
    Stable,
    /// An eigenvalue with a positive real part.
    Unstable,
    /// Eigenvalues on the imaginary axis that the linearization cannot decide
    /// (a zero frequency: a neutral direction).
    Marginal,
}

impl Stability {
    /// For messages.
    pub fn describe(self) -> &'static str {
        match self {
            Stability::Asymptotic => "asymptotically stable",
            Stability::Stable => "stable (undamped oscillations)",
            Stability::Unstable => "unstable",
            Stability::Marginal => "marginal (the linearization cannot decide)",
        }
    }
}

/// The modes of a linearization.
#[derive(Clone, Debug)]
pub struct Modes {
    /// Undamped modes, by increasing ω².
    pub undamped: Vec<Mode>,
    /// Eigenvalues of A, by increasing |λ| then imaginary part.
    pub eigenvalues: Vec<Eigenvalue>,
    /// What they say about the point.
    pub stability: Stability,
    /// `false` when M₀ is not symmetric positive definite (no undamped modes).
    pub symmetric: bool,
}

/// The modes of `lin`.
pub fn modes(lin: &Linearization) -> Modes {
    modes_across(lin, 0)
}

/// The modes of `lin` at a point of a family of equilibria with `neutral`
/// free coordinates: their `neutral` zero frequencies (and up to twice as many
/// zero eigenvalues of A) are the motions along the family, left out; the
/// stability is that across it.
pub(crate) fn modes_across(lin: &Linearization, neutral: usize) -> Modes {
    let n = lin.numeric.mass.len();
    let m = DMatrix::from_fn(n, n, |i, j| lin.numeric.mass[i][j]);
    let k = DMatrix::from_fn(n, n, |i, j| lin.numeric.stiffness[i][j]);
    let c = DMatrix::from_fn(n, n, |i, j| lin.numeric.damping[i][j]);
    let sym_m = (&m - m.transpose()).amax() <= 1e-12 * m.amax().max(1e-300);
    let sym_k = (&k - k.transpose()).amax() <= 1e-9 * k.amax().max(1e-300);
    let mut undamped = Vec::new();
    let chol = if sym_m { m.clone().cholesky() } else { None };
    if let (Some(ch), true) = (&chol, sym_k) {
        // L⁻¹ K L⁻ᵀ v = ω² v, φ = L⁻ᵀ v
        let l = ch.l();
        let li = l
            .clone()
            .try_inverse()
            .unwrap_or_else(|| DMatrix::identity(n, n));
        let w = &li * &k * li.transpose();
        let w = (&w + w.transpose()) * 0.5;
        let eig = w.symmetric_eigen();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        for i in order {
            let lambda = eig.eigenvalues[i];
            let v = eig.eigenvectors.column(i).into_owned();
            let phi = li.transpose() * v;
            let (big, at) = phi.iter().enumerate().fold((0.0f64, 0), |acc, (j, x)| {
                if x.abs() > acc.0 {
                    (x.abs(), j)
                } else {
                    acc
                }
            });
            let s = if big > 0.0 {
                phi[at].signum() / big
            } else {
                1.0
            };
            undamped.push(Mode {
                omega_squared: lambda,
                omega: if lambda >= 0.0 {
                    lambda.sqrt()
                } else {
                    f64::NAN
                },
                shape: phi.iter().map(|x| x * s).collect(),
            });
        }
    }
    let mut eigenvalues: Vec<Eigenvalue> = lin
        .a
        .clone()
        .complex_eigenvalues()
        .iter()
        .map(|z| Eigenvalue { re: z.re, im: z.im })
        .collect();
    eigenvalues.sort_by(|a, b| {
        a.natural()
            .total_cmp(&b.natural())
            .then(a.im.total_cmp(&b.im))
    });
    let scale = eigenvalues
        .iter()
        .fold(1e-300f64, |s, e| s.max(e.natural()));
    drop_smallest(
        &mut undamped,
        neutral,
        |m| m.omega_squared.abs(),
        1e-9 * scale * scale,
    );
    drop_smallest(&mut eigenvalues, 2 * neutral, |e| e.natural(), 1e-6 * scale);
    let tol = 1e-9 * scale;
    let undamped_system = c.amax() == 0.0;
    let stability = if eigenvalues.iter().any(|e| e.re > tol) {
        Stability::Unstable
    } else if eigenvalues.iter().all(|e| e.re < -tol) {
        Stability::Asymptotic
    } else if undamped_system
        && !undamped.is_empty()
        && undamped
            .iter()
            .all(|m| m.omega_squared > 1e-12 * scale * scale)
    {
        Stability::Stable
    } else if undamped
        .iter()
        .any(|m| m.omega_squared < -1e-12 * scale * scale)
    {
        Stability::Unstable
    } else {
        Stability::Marginal
    };
    Modes {
        undamped,
        eigenvalues,
        stability,
        symmetric: chol.is_some() && sym_k,
    }
}

/// Removes up to `count` entries of `xs` whose `size` is at most `tol`, the
/// smallest first, keeping the order of the rest.
fn drop_smallest<T>(xs: &mut Vec<T>, count: usize, size: impl Fn(&T) -> f64, tol: f64) {
    for _ in 0..count {
        let smallest = (0..xs.len())
            .filter(|&i| size(&xs[i]) <= tol)
            .min_by(|&a, &b| size(&xs[a]).total_cmp(&size(&xs[b])));
        match smallest {
            Some(i) => {
                xs.remove(i);
            }
            None => break,
        }
    }
}
