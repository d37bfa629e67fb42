//! Constraints at run time: the Jacobian A and the rest c of A q̈ + c = 0 for the
//! augmented solve, the residuals for the CSV, the projection of the state back
//! onto the constraints after each step (so that nothing drifts), and consistent
//! initial conditions.
//!
//! [`ConstraintSet`] is what is compiled (shared by every thread of a sweep);
//! [`ConstraintScratch`] holds one evaluation's numbers and the projections'
//! scratch (one per thread).

use crate::error::SetupError;
use crate::linalg::lu_solve;
use crate::program::Program;

/// The compiled constraints of a system.
pub(crate) struct ConstraintSet {
    /// Names, in the derivation's order.
    pub names: Vec<String>,
    /// Their statements.
    pub origins: Vec<Option<mech::Origin>>,
    /// Which are holonomic (g(q, t) = 0), by index.
    pub holonomic: Vec<usize>,
    /// Which change with time (b = ∂g/∂t not identically 0), by index: only
    /// their forces do work on the motion.
    working: Vec<usize>,
    /// Outputs: A (m × n, rows first), c (m), the velocity forms A q̇ + b (m), g of
    /// the holonomic ones, and L (n × m) when the forcing depends on λ.
    program: Program,
    /// Does the forcing depend on λ (friction whose normal force is a constraint force)?
    coupled: bool,
    n: usize,
    /// The first program input that holds a free parameter (kept when the other
    /// inputs are cleared).
    parameters_from: usize,
}

/// How far a state is allowed off its constraints before it is projected back.
pub(crate) const PROJECTION_TOLERANCE: f64 = 1e-13;

impl ConstraintSet {
    pub fn new(
        names: Vec<String>,
        origins: Vec<Option<mech::Origin>>,
        holonomic: Vec<usize>,
        working: Vec<usize>,
        program: Program,
        slots: &crate::slots::Slots,
        coupled: bool,
    ) -> ConstraintSet {
        ConstraintSet {
            names,
            origins,
            holonomic,
            working,
            program,
            coupled,
            n: slots.coordinates,
            parameters_from: slots.parameters().start,
        }
    }

    /// Number of constraints.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Scratch for one thread's evaluations.
    pub fn scratch(&self) -> ConstraintScratch {
        let (m, n) = (self.len(), self.n);
        ConstraintScratch {
            n,
            m,
            holonomic: self.holonomic.clone(),
            working: self.working.clone(),
            coupling: self.coupled.then(|| m * (n + 2) + self.holonomic.len()),
            regs: self.program.registers(),
            out: vec![0.0; self.program.output_count()],
            lambda: vec![0.0; m],
            gram: vec![0.0; m * m],
            rhs: vec![0.0; m],
            perm: vec![0; m],
        }
    }

    /// Evaluates A, c, the velocity forms and the holonomic residuals at the
    /// program inputs `[t, q, q̇, …]`.
    pub fn eval(&self, s: &mut ConstraintScratch, inputs: &[f64]) {
        self.program.eval(inputs, &mut s.regs, &mut s.out);
    }

    /// The error for constraint `k` with `problem`.
    pub fn error(&self, k: usize, problem: String) -> SetupError {
        SetupError::Constraint {
            name: self.names[k].clone(),
            origin: self.origins[k],
            problem,
        }
    }
}

/// One thread's numbers of a [`ConstraintSet`].
pub(crate) struct ConstraintScratch {
    n: usize,
    m: usize,
    holonomic: Vec<usize>,
    working: Vec<usize>,
    /// Where L (n × m, rows first) starts in `out`, when the forcing depends on λ.
    coupling: Option<usize>,
    regs: Vec<f64>,
    out: Vec<f64>,
    /// λ of the last solve.
    pub lambda: Vec<f64>,
    // scratch for the projections
    gram: Vec<f64>,
    rhs: Vec<f64>,
    perm: Vec<usize>,
}

impl ConstraintScratch {
    /// Number of constraints.
    pub fn len(&self) -> usize {
        self.m
    }

    /// A's entry (row k, column i).
    pub fn a(&self, k: usize, i: usize) -> f64 {
        self.out[k * self.n + i]
    }

    /// L's entry (row i, column k): the coefficient of λ_k in equation i beyond
    /// A's, from friction whose normal force is a constraint force.
    pub fn coupling(&self, i: usize, k: usize) -> f64 {
        match self.coupling {
            Some(base) => self.out[base + i * self.m + k],
            None => 0.0,
        }
    }

    /// c_k.
    pub fn c(&self, k: usize) -> f64 {
        self.out[self.m * self.n + k]
    }

    /// (A q̇ + b)_k.
    pub fn velocity(&self, k: usize) -> f64 {
        self.out[self.m * (self.n + 1) + k]
    }

    /// g of the h-th holonomic constraint.
    pub fn position(&self, h: usize) -> f64 {
        self.out[self.m * (self.n + 2) + h]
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
        let (m, n) = (self.m, self.n);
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
        let (m, n) = (self.m, self.n);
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

    /// The power of the constraint forces −Aᵀ λ at the rates `qd`: −λ·(A q̇) over
    /// the constraints that change with time. A scleronomic one (b ≡ 0) has
    /// A q̇ = 0 on the motion, so its force does no work: it is left out rather
    /// than its round-off integrated into W_nc.
    pub fn power(&self, qd: &[f64]) -> f64 {
        let mut p = 0.0;
        for &k in &self.working {
            let aq: f64 = (0..self.n).map(|i| self.a(k, i) * qd[i]).sum();
            p -= self.lambda[k] * aq;
        }
        p
    }
}

/// Loads the state (q, q̇) into the program inputs, the rest zero, and evaluates.
fn load(set: &ConstraintSet, s: &mut ConstraintScratch, inputs: &mut [f64], y: &[f64]) {
    let n = set.n;
    // everything but the free parameters, which hold for the whole run
    inputs[..set.parameters_from]
        .iter_mut()
        .for_each(|v| *v = 0.0);
    inputs[1..1 + 2 * n].copy_from_slice(&y[..2 * n]);
    set.eval(s, inputs);
}

/// Makes the initial state `y` satisfy the constraints: the coordinates and rates
/// not given (`given[i]` false) are solved for, from their default values, by
/// the minimum-norm corrections of Gauss–Newton; given ones stay. An error says
/// which constraint cannot be met, and how.
pub(crate) fn make_consistent(
    set: &ConstraintSet,
    s: &mut ConstraintScratch,
    inputs: &mut [f64],
    given: &[bool],
    y: &mut [f64],
) -> Result<(), SetupError> {
    let n = set.n;
    let free_q: Vec<usize> = (0..n).filter(|&i| !given[i]).collect();
    let free_v: Vec<usize> = (0..n).filter(|&i| !given[n + i]).collect();
    settle_positions(set, s, inputs, &free_q, y)?;
    load(set, s, inputs, y);
    if let Some(k) = s.redundant() {
        return Err(set.error(
            k,
            "it repeats the constraints before it (its gradient is a combination of theirs): remove it".into(),
        ));
    }
    let all: Vec<usize> = (0..set.len()).collect();
    let v: Vec<f64> = all.iter().map(|&k| s.velocity(k)).collect();
    let vscale = 1.0 + y[n..2 * n].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if v.iter().any(|x| x.abs() > 1e-12 * vscale) {
        let worst = (0..v.len())
            .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
            .unwrap_or(0);
        if free_v.is_empty() || !s.correct(&all, &free_v, &v, &mut y[n..2 * n]) {
            return Err(set.error(
                worst,
                format!(
                    "the initial rates do not satisfy it (A q̇ + b = {:.3e}); leave out the initial rates it should determine, and they are solved for",
                    v[worst]
                ),
            ));
        }
        load(set, s, inputs, y);
        let left = (0..set.len())
            .map(|k| s.velocity(k).abs())
            .fold(0.0, f64::max);
        if left > 1e-9 * vscale {
            return Err(set.error(worst, "the rates it leaves free cannot satisfy it".into()));
        }
    }
    Ok(())
}

/// The positions part of [`make_consistent`]: Gauss–Newton on the holonomic
/// constraints over the coordinates `free_q`.
fn settle_positions(
    set: &ConstraintSet,
    s: &mut ConstraintScratch,
    inputs: &mut [f64],
    free_q: &[usize],
    y: &mut [f64],
) -> Result<(), SetupError> {
    let n = set.n;
    let every: Vec<usize> = (0..n).collect();
    let holonomic = &set.holonomic;
    let scale = 1.0 + y[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if holonomic.is_empty() {
        return Ok(());
    }
    for _ in 0..60 {
        load(set, s, inputs, y);
        let r: Vec<f64> = (0..holonomic.len()).map(|h| s.position(h)).collect();
        let worst = r.iter().enumerate().fold((0, 0.0f64), |acc, (h, v)| {
            if v.abs() > acc.1 || v.is_nan() {
                (h, v.abs())
            } else {
                acc
            }
        });
        if worst.1 <= 1e-12 * scale {
            return Ok(());
        }
        if free_q.is_empty() {
            return Err(set.error(
                holonomic[worst.0],
                format!(
                    "the initial state does not satisfy it (it is {:.3e}, not 0); leave out the initial values of the coordinates it should determine, and they are solved for",
                    r[worst.0]
                ),
            ));
        }
        let stuck = (0..holonomic.len())
            .any(|h| r[h].abs() > 1e-12 * scale && s.independent_of(holonomic[h], &every));
        if stuck || !s.correct(holonomic, free_q, &r, &mut y[..n]) {
            // a stationary point of the constraints (the default 0 often is):
            // step off it and try again
            for &i in free_q {
                y[i] += 0.1 * (1.0 + y[i].abs());
            }
        }
    }
    load(set, s, inputs, y);
    let h = (0..holonomic.len())
        .max_by(|&a, &b| s.position(a).abs().total_cmp(&s.position(b).abs()))
        .unwrap_or(0);
    let k = holonomic.get(h).copied().unwrap_or(0);
    let problem = if !s.independent_of(k, &every) && s.independent_of(k, free_q) {
        format!(
            "the initial state does not satisfy it (it is {:.3e}, not 0), and it involves none of the coordinates whose initial values are left out; leave out one it should determine",
            s.position(h)
        )
    } else {
        "no coordinates near the initial state satisfy it (is it possible at all?)".into()
    };
    Err(set.error(k, problem))
}

/// Projects (t, y) back onto the constraints — positions, then rates — when it
/// has drifted more than the tolerance; returns whether it moved the state.
pub(crate) fn project(
    set: &ConstraintSet,
    s: &mut ConstraintScratch,
    inputs: &mut [f64],
    t: f64,
    y: &mut [f64],
) -> bool {
    let n = set.n;
    let tol = PROJECTION_TOLERANCE;
    let mut moved = false;
    let every: Vec<usize> = (0..n).collect();
    for _ in 0..4 {
        inputs[0] = t;
        inputs[1..1 + 2 * n].copy_from_slice(&y[..2 * n]);
        set.eval(s, inputs);
        let r: Vec<f64> = (0..set.holonomic.len()).map(|h| s.position(h)).collect();
        let scale = 1.0 + y[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if r.iter().all(|v| v.abs() <= tol * scale)
            || !s.correct(&set.holonomic, &every, &r, &mut y[..n])
        {
            break;
        }
        moved = true;
    }
    inputs[1..1 + 2 * n].copy_from_slice(&y[..2 * n]);
    set.eval(s, inputs);
    let all: Vec<usize> = (0..set.len()).collect();
    let v: Vec<f64> = all.iter().map(|&k| s.velocity(k)).collect();
    let scale = 1.0 + y[n..2 * n].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if v.iter().any(|x| x.abs() > tol * scale) && s.correct(&all, &every, &v, &mut y[n..2 * n]) {
        moved = true;
    }
    moved
}
