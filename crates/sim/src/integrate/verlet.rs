//! Störmer–Verlet (leapfrog, drift–kick–drift) with a fixed step (`--dt-out`),
//! for states y = (q, q̇, …) whose first half (rounded down) are the positions
//! and the rest their rates and running integrals: q½ = q + h/2 q̇, then
//! q̇₁ = q̇ + h a(t + h/2, q½, (q̇ + q̇₁)/2), then q₁ = q½ + h/2 q̇₁. For a
//! separable model (a constant mass matrix and forces of q alone) a does not
//! depend on the rates, the kick is explicit and the method is the symplectic
//! Störmer–Verlet of order 2, one evaluation a step; forces of the rates make
//! the kick implicit (solved by fixed-point iteration), and the method stays
//! symmetric. Dense output is the cubic Hermite interpolant of the step's ends,
//! their slopes evaluated only for the steps where a sample falls.

#![allow(clippy::needless_range_loop)]

use super::{cached_derivative, Attempt, OdeRhs, Registration, Scheme, Stats};
use crate::error::SimError;

pub(crate) const REGISTRATION: Registration = Registration {
    names: &["verlet", "stormer-verlet", "leapfrog"],
    summary: "Störmer–Verlet, order 2, fixed step --dt-out, symplectic for separable models",
    stiff: false,
    make: |dim, _, _| Box::new(Verlet::new(dim)),
};

/// Most fixed-point iterations of an implicit kick before the step is halved.
const MAX_ITERATIONS: usize = 60;

struct Verlet {
    n: usize,
    /// Positions: y[..positions]; their rates follow in y[positions..2 positions].
    positions: usize,
    f0: Vec<f64>,
    f0_valid: bool,
    /// Does `k` hold the last kick's f (the next kick's first guess)?
    guess: bool,
    /// Are the dense output's slopes evaluated for the last step?
    dense_ready: bool,
    mid: Vec<f64>,
    k: Vec<f64>,
    y_new: Vec<f64>,
    dense: Vec<Vec<f64>>,
    dense_t: f64,
    dense_h: f64,
}

impl Verlet {
    fn new(n: usize) -> Verlet {
        Verlet {
            n,
            positions: n / 2,
            f0: vec![0.0; n],
            f0_valid: false,
            guess: false,
            dense_ready: false,
            mid: vec![0.0; n],
            k: vec![0.0; n],
            y_new: vec![0.0; n],
            dense: vec![vec![0.0; n]; 4],
            dense_t: 0.0,
            dense_h: 0.0,
        }
    }
}

impl Scheme for Verlet {
    fn order(&self) -> f64 {
        2.0
    }

    fn fixed(&self) -> bool {
        true
    }

    fn start_derivative(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<&[f64], SimError> {
        cached_derivative(f, t, y, &mut self.f0, &mut self.f0_valid, stats)
    }

    fn attempt(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<Attempt, SimError> {
        if !self.guess {
            self.start_derivative(f, t, y, stats)?;
            self.k.copy_from_slice(&self.f0);
            self.guess = true;
        }
        let (n, np) = (self.n, self.positions);
        // the drift to the midpoint; the rest's first guess from the last kick
        for m in 0..np {
            self.mid[m] = y[m] + 0.5 * h * y[np + m];
        }
        for m in np..n {
            self.y_new[m] = y[m] + h * self.k[m];
        }
        let mut converged = false;
        let mut last = f64::INFINITY;
        for _ in 0..MAX_ITERATIONS {
            for m in np..n {
                self.mid[m] = 0.5 * (y[m] + self.y_new[m]);
            }
            stats.evaluations += 1;
            f.eval(t + 0.5 * h, &self.mid, &mut self.k)?;
            let mut change: f64 = 0.0;
            for m in np..n {
                let next = y[m] + h * self.k[m];
                change = change.max((next - self.y_new[m]).abs() / y[m].abs().max(1.0));
                self.y_new[m] = next;
            }
            if !change.is_finite() {
                break;
            }
            // a kick that does not depend on the rates settles at once
            if change <= 16.0 * f64::EPSILON || (change < 1e-12 && change >= last) {
                converged = true;
                break;
            }
            last = change;
        }
        if !converged {
            return Ok(Attempt::Diverged { next: 0.5 * h });
        }
        for m in 0..np {
            self.y_new[m] = self.mid[m] + 0.5 * h * self.y_new[np + m];
        }
        Ok(Attempt::Chosen {
            error: 0.0,
            next: h,
        })
    }

    fn accept(
        &mut self,
        _f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        _stats: &mut Stats,
    ) -> Result<(), SimError> {
        self.dense_t = t;
        self.dense_h = h;
        self.dense[0].copy_from_slice(y);
        self.dense[1].copy_from_slice(&self.y_new);
        self.dense_ready = false;
        self.f0_valid = false;
        Ok(())
    }

    fn prepare_dense(&mut self, f: &mut dyn OdeRhs, stats: &mut Stats) -> Result<(), SimError> {
        if self.dense_ready {
            return Ok(());
        }
        let (t, h) = (self.dense_t, self.dense_h);
        stats.evaluations += 2;
        f.eval(t, &self.dense[0], &mut self.mid)?;
        for m in 0..self.n {
            self.dense[2][m] = h * self.mid[m];
        }
        f.eval(t + h, &self.dense[1], &mut self.mid)?;
        for m in 0..self.n {
            self.dense[3][m] = h * self.mid[m];
        }
        self.dense_ready = true;
        Ok(())
    }

    fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    fn interpolate(&mut self, t: f64, out: &mut [f64]) {
        super::hermite(&self.dense, self.dense_t, self.dense_h, t, out);
    }

    fn reset(&mut self) {
        self.f0_valid = false;
        self.guess = false;
    }
}
