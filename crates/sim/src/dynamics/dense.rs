//! The dense equations M q̈ = f: one program for M and f (with the power of the
//! nonconservative forces as its second stage where it does not depend on q̈),
//! and for small systems the same program with the LDLᵀ solve unrolled into it,
//! which machine code runs.

use crate::backend::MachineCode;
use crate::linalg::{cholesky_solve, lu_solve, Singular};
use crate::program::Program;

/// Largest system whose LDLᵀ solve is unrolled into the compiled program.
pub const MAX_UNROLLED_SOLVE: usize = 12;

/// The compiled dense equations.
pub(crate) struct Dense {
    /// Outputs M (n², row by row), f (n); the power as a second stage when
    /// `power_in_main`.
    pub main: Program,
    /// M and f with the solve unrolled (outputs q̈, the pivots, diag M, and the
    /// power), for machine code of small unconstrained systems without friction.
    pub solved: Option<Program>,
    /// Machine code for `solved` when there is one, else for `main`.
    pub machine: Option<MachineCode>,
    /// Is the power of the nonconservative forces `main`'s second stage?
    pub power_in_main: bool,
    /// Is M symmetric positive definite (no friction slides or sticks)?
    pub symmetric: bool,
    n: usize,
}

/// What evaluating the dense equations writes.
pub(crate) struct DenseScratch {
    regs: Vec<f64>,
    /// M (n², row by row) then f, as the program wrote them; with the solve
    /// unrolled: q̈, the pivots, diag M, the power.
    pub mf: Vec<f64>,
    perm: Vec<usize>,
}

impl Dense {
    pub fn new(
        main: Program,
        solved: Option<Program>,
        power_in_main: bool,
        symmetric: bool,
        n: usize,
    ) -> Dense {
        Dense {
            main,
            solved,
            machine: None,
            power_in_main,
            symmetric,
            n,
        }
    }

    pub fn scratch(&self) -> DenseScratch {
        let n = self.n;
        DenseScratch {
            regs: self.main.registers(),
            mf: vec![0.0; (n * n + n).max(3 * n) + 1],
            perm: vec![0; n],
        }
    }

    /// The program machine code runs: the one with the solve unrolled, where
    /// there is one.
    pub fn machine_program(&self) -> &Program {
        self.solved.as_ref().unwrap_or(&self.main)
    }

    /// Does the machine code compute q̈ itself (the solve unrolled)?
    pub fn solves_in_program(&self) -> bool {
        self.machine.is_some() && self.solved.is_some()
    }

    /// Evaluates M and f at `inputs` (every slot loaded) into `s.mf`.
    pub fn evaluate(&self, s: &mut DenseScratch, inputs: &[f64]) {
        match &self.machine {
            // with the power too when it is a second stage: one call per evaluation
            Some(code) => code.eval_all(inputs, &mut s.mf),
            None => self.main.eval_first(inputs, &mut s.regs, &mut s.mf),
        }
    }

    /// Like [`Dense::evaluate`] for a system without friction: only the state
    /// changes between calls, and it goes straight into the program's registers
    /// (the hot path). `inputs` holds the other slots (free parameters).
    pub fn evaluate_state(&self, s: &mut DenseScratch, inputs: &mut [f64], t: f64, y: &[f64]) {
        let n = self.n;
        if let Some(code) = &self.machine {
            inputs[0] = t;
            inputs[1..1 + 2 * n].copy_from_slice(&y[..2 * n]);
            code.eval_all(inputs, &mut s.mf);
            return;
        }
        let n_in = self.main.input_count();
        if n_in > 0 {
            s.regs[0] = t;
        }
        let m = n_in.saturating_sub(1).min(2 * n);
        s.regs[1..1 + m].copy_from_slice(&y[..m]);
        // the other slots (free parameters) sit in the registers from `prime`
        self.main.eval_first_prefilled(&mut s.regs, &mut s.mf);
    }

    /// Writes the slots beyond the state (free parameters) into the registers
    /// once per run, for [`Dense::evaluate_state`].
    pub fn prime(&self, s: &mut DenseScratch, inputs: &[f64]) {
        let n_in = self.main.input_count();
        let from = (1 + 2 * self.n).min(n_in);
        s.regs[from..n_in].copy_from_slice(&inputs[from..n_in]);
    }

    /// q̈ from the evaluated M and f, for a system with no constraint and no stuck
    /// joint; `lu` when M is not symmetric (friction slides).
    pub fn solve(&self, s: &mut DenseScratch, qdd: &mut [f64], lu: bool) -> Result<(), Singular> {
        let n = self.n;
        if self.solves_in_program() {
            // pivots of the unrolled LDLᵀ against the diagonal of M
            let scale = s.mf[2 * n..3 * n]
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let pivots = &s.mf[n..2 * n];
            if let Some(row) = pivots
                .iter()
                .position(|&d| d.is_nan() || d <= 1e-14 * scale)
            {
                let negative = pivots.iter().any(|&d| d < -1e-14 * scale);
                return Err(Singular { row, negative });
            }
            qdd.copy_from_slice(&s.mf[..n]);
            return Ok(());
        }
        qdd.copy_from_slice(&s.mf[n * n..n * n + n]);
        let a = &mut s.mf[..n * n];
        if self.symmetric && !lu {
            cholesky_solve(a, n, qdd)
        } else {
            lu_solve(a, n, qdd, &mut s.perm)
        }
    }

    /// The power of the nonconservative forces, after an evaluation, when it is
    /// `main`'s second stage.
    pub fn power(&self, s: &mut DenseScratch) -> f64 {
        let n = self.n;
        if self.machine.is_some() {
            return s.mf[if self.solves_in_program() {
                3 * n
            } else {
                n * n + n
            }];
        }
        let mut p = [0.0];
        self.main.eval_rest(&mut s.regs, &mut p);
        p[0]
    }

    /// M at `inputs` (row-major into `out`, n² values).
    pub fn mass_matrix(&self, s: &mut DenseScratch, inputs: &[f64], out: &mut [f64]) {
        let n = self.n;
        self.main.eval_first(inputs, &mut s.regs, &mut s.mf);
        out[..n * n].copy_from_slice(&s.mf[..n * n]);
    }
}
