//! Constraints at run time: the Jacobian A and the rest c of A q̈ + c = 0 for the
//! augmented solve, the residuals for the CSV, the projection of the state back
//! onto the constraints after each step (so that nothing drifts), and consistent
//! initial conditions.

use crate::linalg::lu_solve;
use crate::program::Program;

/// The compiled constraints of a system.
pub(crate) struct Constraints {
    /// Names, in the derivation's order.
    pub names: Vec<String>,
    /// Their statements.
    pub origins: Vec<Option<mech::Origin>>,
    /// Which are holonomic (g(q, t) = 0), by index.
    pub holonomic: Vec<usize>,
    /// Outputs: A (m × n, rows first), c (m), the velocity forms A q̇ + b (m), g of
    /// the holonomic ones, and L (n × m) when the forcing depends on λ.
    pub program: Program,
    regs: Vec<f64>,
    pub out: Vec<f64>,
    /// λ of the last solve.
    pub lambda: Vec<f64>,
    /// Where L (n × m, rows first) starts in `out`, when the forcing depends on λ.
    coupling: Option<usize>,
    n: usize,
    // scratch for the projections
    gram: Vec<f64>,
    rhs: Vec<f64>,
    perm: Vec<usize>,
}

/// How far a state is allowed off its constraints before it is projected back.
pub(crate) const PROJECTION_TOLERANCE: f64 = 1e-13;

impl Constraints {
    pub fn new(
        names: Vec<String>,
        origins: Vec<Option<mech::Origin>>,
        holonomic: Vec<usize>,
        program: Program,
        n: usize,
        coupled: bool,
    ) -> Constraints {
        let m = names.len();
        let coupling = coupled.then(|| m * (n + 2) + holonomic.len());
        Constraints {
            coupling,
            regs: program.registers(),
            out: vec![0.0; program.output_count()],
            lambda: vec![0.0; m],
            program,
            n,
            gram: vec![0.0; m * m],
            rhs: vec![0.0; m],
            perm: vec![0; m],
            names,
            origins,
            holonomic,
        }
    }

    /// Number of constraints.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Evaluates A, c, the velocity forms and the holonomic residuals at the
    /// program inputs `[t, q, q̇, …]`.
    pub fn eval(&mut self, inputs: &[f64]) {
        self.program.eval(inputs, &mut self.regs, &mut self.out);
    }

    /// A's entry (row k, column i).
    pub fn a(&self, k: usize, i: usize) -> f64 {
        self.out[k * self.n + i]
    }

    /// L's entry (row i, column k): the coefficient of λ_k in equation i beyond
    /// A's, from friction whose normal force is a constraint force.
    pub fn coupling(&self, i: usize, k: usize) -> f64 {
        match self.coupling {
            Some(base) => self.out[base + i * self.len() + k],
            None => 0.0,
        }
    }

    /// c_k.
    pub fn c(&self, k: usize) -> f64 {
        self.out[self.len() * self.n + k]
    }

    /// (A q̇ + b)_k.
    pub fn velocity(&self, k: usize) -> f64 {
        self.out[self.len() * (self.n + 1) + k]
    }

    /// g of the h-th holonomic constraint.
    pub fn position(&self, h: usize) -> f64 {
        self.out[self.len() * (self.n + 2) + h]
    }

    /// The residual shown for constraint k: g for a holonomic one, A q̇ + b for one
    /// on the rates.
    pub fn residual(&self, k: usize) -> f64 {
        match self.holonomic.iter().position(|&h| h == k) {
            Some(h) => self.position(h),
            None => self.velocity(k),
        }
    }

    /// The minimum-norm correction Δx = −B⁺ r, with B the rows `rows` of A taken
    /// at the columns `cols`; adds Δx to `x` at those columns. The Gram matrix
    /// B Bᵀ is damped by a relative 1e-12 so that a row that involves none of the
    /// columns, or repeats others, still gives the least-squares step (that row
    /// then just stays unsatisfied, for the caller to name). `false` only when
    /// B is zero or not finite.
    pub fn correct(&mut self, rows: &[usize], cols: &[usize], r: &[f64], x: &mut [f64]) -> bool {
        let m = rows.len();
        // (B Bᵀ + εI) y = r, Δx = −Bᵀ y
        let mut largest = 0.0f64;
        for (p, &i) in rows.iter().enumerate() {
            for (q, &j) in rows.iter().enumerate() {
                let s: f64 = cols.iter().map(|&c| self.a(i, c) * self.a(j, c)).sum();
                self.gram[p * m + q] = s;
            }
            largest = largest.max(self.gram[p * m + p]);
            self.rhs[p] = r[p];
        }
        if !(largest.is_finite() && largest > 0.0) {
            return false;
        }
        for p in 0..m {
            self.gram[p * m + p] += 1e-12 * largest;
        }
        if lu_solve(
            &mut self.gram[..m * m],
            m,
            &mut self.rhs[..m],
            &mut self.perm[..m],
        )
        .is_err()
        {
            return false;
        }
        for &c in cols {
            let d: f64 = rows
                .iter()
                .enumerate()
                .map(|(p, &i)| self.a(i, c) * self.rhs[p])
                .sum();
            x[c] -= d;
        }
        true
    }

    /// The length of the part of `v` (n entries) outside the span of A's rows:
    /// |v − Aᵀ y| with (A Aᵀ) y = A v (least squares, lightly damped).
    pub fn off_rows(&mut self, v: &[f64]) -> f64 {
        let (m, n) = (self.len(), self.n);
        let mut largest = 0.0f64;
        for p in 0..m {
            for q in 0..m {
                self.gram[p * m + q] = (0..n).map(|i| self.a(p, i) * self.a(q, i)).sum();
            }
            largest = largest.max(self.gram[p * m + p]);
            self.rhs[p] = (0..n).map(|i| self.a(p, i) * v[i]).sum();
        }
        if !(largest.is_finite() && largest > 0.0) {
            return v.iter().map(|x| x * x).sum::<f64>().sqrt();
        }
        for p in 0..m {
            self.gram[p * m + p] += 1e-14 * largest;
        }
        if lu_solve(
            &mut self.gram[..m * m],
            m,
            &mut self.rhs[..m],
            &mut self.perm[..m],
        )
        .is_err()
        {
            return f64::INFINITY;
        }
        (0..n)
            .map(|i| {
                let r = v[i] - (0..m).map(|p| self.a(p, i) * self.rhs[p]).sum::<f64>();
                r * r
            })
            .sum::<f64>()
            .sqrt()
    }

    /// Does row `k` of A involve none of the columns `cols`?
    pub fn independent_of(&self, k: usize, cols: &[usize]) -> bool {
        let scale = (0..self.n).fold(0.0f64, |s, i| s.max(self.a(k, i).abs()));
        cols.iter()
            .all(|&c| self.a(k, c).abs() <= 1e-12 * scale.max(f64::MIN_POSITIVE))
    }

    /// The first constraint whose row of A is (nearly) a combination of the rows
    /// before it, by elimination with partial pivoting on the current A.
    pub fn redundant(&self) -> Option<usize> {
        let (m, n) = (self.len(), self.n);
        let mut rows: Vec<Vec<f64>> = (0..m)
            .map(|k| (0..n).map(|i| self.a(k, i)).collect())
            .collect();
        let scale = rows
            .iter()
            .flatten()
            .fold(0.0f64, |s, v| s.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        let mut basis: Vec<(usize, Vec<f64>)> = Vec::new();
        for (k, row) in rows.iter_mut().enumerate() {
            for (pivot, b) in &basis {
                let f = row[*pivot] / b[*pivot];
                for i in 0..n {
                    row[i] -= f * b[i];
                }
            }
            let (pivot, big) = row.iter().enumerate().fold((0, 0.0f64), |acc, (i, v)| {
                if v.abs() > acc.1 {
                    (i, v.abs())
                } else {
                    acc
                }
            });
            if big <= 1e-10 * scale {
                return Some(k);
            }
            basis.push((pivot, row.clone()));
        }
        None
    }
}
