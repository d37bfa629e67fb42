//! Gauss–Legendre implicit Runge–Kutta methods of s = 1, 2, 3 stages and
//! order 2s (`gauss2` the implicit midpoint rule, `gauss4`, `gauss6`): the
//! collocation methods at the Gauss points, symmetric, A-stable and
//! symplectic. A mechanical system with Hamilton's form ([`CanonicalRhs`]: no
//! constraints, no friction) is stepped in (q, p), p = ∂L/∂q̇ — symplectic even
//! where M depends on q, so that over long runs of a conservative model the
//! energy error stays bounded instead of drifting; any other system in its own
//! variables. They take a fixed step (`--dt-out`); the stage equations are
//! solved by fixed-point iteration down to rounding, since symplecticity and
//! symmetry hold only for the exact stage values, and a step whose iteration
//! does not settle is halved. Dense output is the cubic Hermite interpolant of
//! the step's ends.

// Stage arithmetic indexes several arrays by the same component: index loops
// read like the published formulas.
#![allow(clippy::needless_range_loop)]

use super::{cached_derivative, Attempt, CanonicalRhs, OdeRhs, Registration, Scheme, Stats};
use crate::error::SimError;

pub(crate) const GAUSS2: Registration = Registration {
    names: &["gauss2", "midpoint"],
    summary: "Gauss–Legendre, 1 stage, order 2 (implicit midpoint), fixed step --dt-out, symmetric",
    stiff: false,
    make: |dim, _, _| Box::new(Gauss::new(dim, &TABLEAU_1)),
};

pub(crate) const GAUSS4: Registration = Registration {
    names: &["gauss4"],
    summary: "Gauss–Legendre, 2 stages, order 4, fixed step --dt-out, symmetric",
    stiff: false,
    make: |dim, _, _| Box::new(Gauss::new(dim, &TABLEAU_2)),
};

pub(crate) const GAUSS6: Registration = Registration {
    names: &["gauss6"],
    summary: "Gauss–Legendre, 3 stages, order 6, fixed step --dt-out, symmetric",
    stiff: false,
    make: |dim, _, _| Box::new(Gauss::new(dim, &TABLEAU_3)),
};

/// A Butcher tableau of at most 3 stages.
struct Tableau {
    s: usize,
    a: [[f64; 3]; 3],
    b: [f64; 3],
    c: [f64; 3],
}

const SQRT3: f64 = 1.732_050_807_568_877_2;
const SQRT15: f64 = 3.872_983_346_207_417;

/// The implicit midpoint rule.
const TABLEAU_1: Tableau = Tableau {
    s: 1,
    a: [[0.5, 0.0, 0.0], [0.0; 3], [0.0; 3]],
    b: [1.0, 0.0, 0.0],
    c: [0.5, 0.0, 0.0],
};

/// Hairer, Lubich & Wanner, Geometric Numerical Integration, Table II.1.1.
const TABLEAU_2: Tableau = Tableau {
    s: 2,
    a: [
        [0.25, 0.25 - SQRT3 / 6.0, 0.0],
        [0.25 + SQRT3 / 6.0, 0.25, 0.0],
        [0.0; 3],
    ],
    b: [0.5, 0.5, 0.0],
    c: [0.5 - SQRT3 / 6.0, 0.5 + SQRT3 / 6.0, 0.0],
};

/// Hairer, Lubich & Wanner, Geometric Numerical Integration, Table II.1.2.
const TABLEAU_3: Tableau = Tableau {
    s: 3,
    a: [
        [
            5.0 / 36.0,
            2.0 / 9.0 - SQRT15 / 15.0,
            5.0 / 36.0 - SQRT15 / 30.0,
        ],
        [
            5.0 / 36.0 + SQRT15 / 24.0,
            2.0 / 9.0,
            5.0 / 36.0 - SQRT15 / 24.0,
        ],
        [
            5.0 / 36.0 + SQRT15 / 30.0,
            2.0 / 9.0 + SQRT15 / 15.0,
            5.0 / 36.0,
        ],
    ],
    b: [5.0 / 18.0, 4.0 / 9.0, 5.0 / 18.0],
    c: [0.5 - SQRT15 / 10.0, 0.5, 0.5 + SQRT15 / 10.0],
};

/// Most fixed-point sweeps over the stages before a step is halved.
const MAX_SWEEPS: usize = 60;

struct Gauss {
    n: usize,
    tableau: &'static Tableau,
    /// f at the current point.
    f0: Vec<f64>,
    f0_valid: bool,
    /// The stage derivatives Kᵢ = f(t + cᵢ h, Yᵢ), and the previous sweep's.
    k: Vec<Vec<f64>>,
    k_old: Vec<Vec<f64>>,
    stage: Vec<f64>,
    /// The start in (q, p, w), for Hamilton's form.
    z: Vec<f64>,
    y_new: Vec<f64>,
    /// y, y_new, h f(y), h f(y_new) of the last accepted step.
    dense: Vec<Vec<f64>>,
    dense_t: f64,
    dense_h: f64,
}

impl Gauss {
    fn new(n: usize, tableau: &'static Tableau) -> Gauss {
        Gauss {
            n,
            tableau,
            f0: vec![0.0; n],
            f0_valid: false,
            k: vec![vec![0.0; n]; tableau.s],
            k_old: vec![vec![0.0; n]; tableau.s],
            stage: vec![0.0; n],
            z: vec![0.0; n],
            y_new: vec![0.0; n],
            dense: vec![vec![0.0; n]; 4],
            dense_t: 0.0,
            dense_h: 0.0,
        }
    }

    /// One sweep: Kᵢ ← f(t + cᵢ h, y + h Σⱼ aᵢⱼ Kⱼ) from the previous sweep's K
    /// (Jacobi order, so that the sweep does not depend on the stages' order);
    /// the largest change of h Kᵢ relative to max(1, |y|).
    fn sweep(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<f64, SimError> {
        let tab = self.tableau;
        for i in 0..tab.s {
            self.k_old[i].copy_from_slice(&self.k[i]);
        }
        let mut change: f64 = 0.0;
        for i in 0..tab.s {
            for m in 0..self.n {
                let mut z = 0.0;
                for j in 0..tab.s {
                    z += tab.a[i][j] * self.k_old[j][m];
                }
                self.stage[m] = y[m] + h * z;
            }
            stats.evaluations += 1;
            f.eval(t + tab.c[i] * h, &self.stage, &mut self.k[i])?;
            for m in 0..self.n {
                let d = h * (self.k[i][m] - self.k_old[i][m]) / y[m].abs().max(1.0);
                change = change.max(d.abs());
            }
        }
        Ok(change)
    }

    /// The stage derivatives in (q, p, w) at stage values `self.stage`: q̇, ṗ
    /// and the power, into `self.k[i]`.
    fn canonical_stage(
        &mut self,
        c: &mut dyn CanonicalRhs,
        t: f64,
        i: usize,
        stats: &mut Stats,
    ) -> Result<(), SimError> {
        let np = self.n / 2;
        let (q, rest) = self.stage.split_at(np);
        let (qd, k_rest) = self.k[i].split_at_mut(np);
        let (pdot, w) = k_rest.split_at_mut(np);
        stats.evaluations += 1;
        let power = c.rates(t, q, &rest[..np], qd, pdot)?;
        w.fill(power);
        Ok(())
    }

    /// One step in (q, p, w); `None` when the stage iteration does not settle.
    fn attempt_canonical(
        &mut self,
        c: &mut dyn CanonicalRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<bool, SimError> {
        let (n, np, tab) = (self.n, self.n / 2, self.tableau);
        self.z.copy_from_slice(y);
        c.momenta(t, y, &mut self.z[np..2 * np]);
        self.stage.copy_from_slice(&self.z);
        self.canonical_stage(c, t, 0, stats)?;
        for i in 1..tab.s {
            let (first, rest) = self.k.split_at_mut(i);
            rest[0].copy_from_slice(&first[0]);
        }
        let settled = 16.0 * f64::EPSILON;
        let mut last = f64::INFINITY;
        for _ in 0..MAX_SWEEPS {
            for i in 0..tab.s {
                self.k_old[i].copy_from_slice(&self.k[i]);
            }
            let mut change: f64 = 0.0;
            for i in 0..tab.s {
                for m in 0..n {
                    let mut z = 0.0;
                    for j in 0..tab.s {
                        z += tab.a[i][j] * self.k_old[j][m];
                    }
                    self.stage[m] = self.z[m] + h * z;
                }
                self.canonical_stage(c, t + tab.c[i] * h, i, stats)?;
                for m in 0..n {
                    let d = h * (self.k[i][m] - self.k_old[i][m]) / self.z[m].abs().max(1.0);
                    change = change.max(d.abs());
                }
            }
            if !change.is_finite() {
                return Ok(false);
            }
            if change <= settled || (change < 1e-12 && change >= last) {
                for m in 0..n {
                    let mut z = 0.0;
                    for i in 0..tab.s {
                        z += tab.b[i] * self.k[i][m];
                    }
                    self.stage[m] = self.z[m] + h * z;
                }
                // back to (q, q̇, w): q̇ = M⁻¹ (p − b) at the new point
                self.y_new.copy_from_slice(&self.stage);
                let (q, rest) = self.stage.split_at(np);
                let (qd, _) = self.y_new[np..].split_at_mut(np);
                stats.evaluations += 1;
                c.rates(t + h, q, &rest[..np], qd, &mut self.k_old[0][np..2 * np])?;
                return Ok(true);
            }
            last = change;
        }
        Ok(false)
    }
}

impl Scheme for Gauss {
    fn order(&self) -> f64 {
        2.0 * self.tableau.s as f64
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
        // f at the start: the dense output's first slope (and the stages' first
        // guess in the system's own variables)
        self.start_derivative(f, t, y, stats)?;
        // Hamilton's form for a state (q, q̇, w) with w the one running integral
        if self.n % 2 == 1 {
            if let Some(c) = f.canonical() {
                return Ok(if self.attempt_canonical(c, t, y, h, stats)? {
                    Attempt::Chosen {
                        error: 0.0,
                        next: h,
                    }
                } else {
                    Attempt::Diverged { next: 0.5 * h }
                });
            }
        }
        let tab = self.tableau;
        for i in 0..tab.s {
            self.k[i].copy_from_slice(&self.f0);
        }
        // iterate until the change stops shrinking at rounding level: the
        // method's symmetry holds for the exact stage values only
        let settled = 16.0 * f64::EPSILON;
        let mut last = f64::INFINITY;
        let mut converged = false;
        for _ in 0..MAX_SWEEPS {
            let change = self.sweep(f, t, y, h, stats)?;
            if !change.is_finite() {
                break;
            }
            if change <= settled || (change < 1e-12 && change >= last) {
                converged = true;
                break;
            }
            last = change;
        }
        if !converged {
            return Ok(Attempt::Diverged { next: 0.5 * h });
        }
        for m in 0..self.n {
            let mut z = 0.0;
            for i in 0..tab.s {
                z += tab.b[i] * self.k[i][m];
            }
            self.y_new[m] = y[m] + h * z;
        }
        Ok(Attempt::Chosen {
            error: 0.0,
            next: h,
        })
    }

    fn accept(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<(), SimError> {
        self.dense_t = t;
        self.dense_h = h;
        for m in 0..self.n {
            self.dense[0][m] = y[m];
            self.dense[1][m] = self.y_new[m];
            self.dense[2][m] = h * self.f0[m];
        }
        // f at the new point: the dense output's end slope and the next start
        stats.evaluations += 1;
        f.eval(t + h, &self.y_new, &mut self.f0)?;
        self.f0_valid = true;
        for m in 0..self.n {
            self.dense[3][m] = h * self.f0[m];
        }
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
    }
}
