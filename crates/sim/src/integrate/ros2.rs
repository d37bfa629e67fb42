//! ROS2: a 2-stage, L-stable Rosenbrock method of order 2 (Verwer et al.), with
//! its Jacobian by forward differences and a cubic Hermite dense output. For
//! stiff models where Radau IIA's Newton iterations are not worth their cost.

// Stage arithmetic indexes several arrays by the same component: index loops
// read like the published formulas.
#![allow(clippy::needless_range_loop)]

use super::{cached_derivative, scaled_norm, Attempt, OdeRhs, Registration, Scheme, Stats};
use crate::error::SimError;
use crate::linalg::lu_solve;

pub(crate) const REGISTRATION: Registration = Registration {
    names: &["ros2", "stiff"],
    summary: "Rosenbrock 2(1), linearly implicit and L-stable, for stiff models",
    stiff: true,
    make: |dim, rtol, atol| Box::new(Ros2::new(dim, rtol, atol)),
};

/// γ of ROS2: 1 + 1/√2 (L-stable).
const GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

pub(crate) struct Ros2 {
    n: usize,
    rtol: f64,
    atol: f64,
    /// f at the current point, a scratch stage, k1, k2.
    k: Vec<Vec<f64>>,
    ytmp: Vec<f64>,
    y_new: Vec<f64>,
    fsal_valid: bool,
    jac: Vec<f64>,
    w: Vec<f64>,
    ft: Vec<f64>,
    perm: Vec<usize>,
    /// y, y_new, h f(y), h f(y_new) of the last accepted step.
    dense: Vec<Vec<f64>>,
    dense_t: f64,
    dense_h: f64,
}

impl Ros2 {
    fn new(n: usize, rtol: f64, atol: f64) -> Ros2 {
        Ros2 {
            n,
            rtol,
            atol,
            k: vec![vec![0.0; n]; 4],
            ytmp: vec![0.0; n],
            y_new: vec![0.0; n],
            fsal_valid: false,
            jac: vec![0.0; n * n],
            w: vec![0.0; n * n],
            ft: vec![0.0; n],
            perm: vec![0; n],
            dense: vec![vec![0.0; n]; 4],
            dense_t: 0.0,
            dense_h: 0.0,
        }
    }

    fn eval(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        stage: usize,
        from_tmp: bool,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<(), SimError> {
        stats.evaluations += 1;
        let src = if from_tmp { &self.ytmp[..] } else { y };
        f.eval(t, src, &mut self.k[stage])
    }

    /// ∂f/∂y and ∂f/∂t by forward differences at (t, y).
    fn jacobian(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<(), SimError> {
        let n = self.n;
        for j in 0..n {
            self.ytmp.copy_from_slice(y);
            let d = f64::EPSILON.sqrt() * y[j].abs().max(1.0);
            self.ytmp[j] += d;
            self.eval(f, t, 1, true, y, stats)?;
            for i in 0..n {
                self.jac[i * n + j] = (self.k[1][i] - self.k[0][i]) / d;
            }
        }
        let dt = f64::EPSILON.sqrt() * t.abs().max(1.0);
        self.eval(f, t + dt, 1, false, y, stats)?;
        for i in 0..n {
            self.ft[i] = (self.k[1][i] - self.k[0][i]) / dt;
        }
        stats.jacobians += 1;
        Ok(())
    }

    /// W = I − γ h J, factored afresh for each solve; x = W⁻¹ x.
    fn solve_w(&mut self, h: f64, x: &mut [f64], stats: &mut Stats) -> Result<(), ()> {
        let n = self.n;
        for i in 0..n {
            for j in 0..n {
                self.w[i * n + j] =
                    if i == j { 1.0 } else { 0.0 } - GAMMA * h * self.jac[i * n + j];
            }
        }
        stats.factorizations += 1;
        lu_solve(&mut self.w, n, x, &mut self.perm).map_err(|_| ())
    }
}

impl Scheme for Ros2 {
    fn order(&self) -> f64 {
        2.0
    }

    fn start_derivative(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<&[f64], SimError> {
        cached_derivative(f, t, y, &mut self.k[0], &mut self.fsal_valid, stats)
    }

    fn attempt(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<Attempt, SimError> {
        self.start_derivative(f, t, y, stats)?;
        let n = self.n;
        self.jacobian(f, t, y, stats)?;
        let singular = |n: usize| SimError::SingularMassMatrix {
            t,
            state: format!("{:?}", &y[..n]),
        };
        let mut k1 = std::mem::take(&mut self.k[2]);
        for i in 0..n {
            k1[i] = self.k[0][i] + GAMMA * h * self.ft[i];
        }
        self.solve_w(h, &mut k1, stats).map_err(|_| singular(n))?;
        for i in 0..n {
            self.ytmp[i] = y[i] + h * k1[i];
        }
        self.eval(f, t + h, 1, true, y, stats)?;
        let mut k2 = std::mem::take(&mut self.k[3]);
        for i in 0..n {
            k2[i] = self.k[1][i] - 2.0 * k1[i] - GAMMA * h * self.ft[i];
        }
        self.solve_w(h, &mut k2, stats).map_err(|_| singular(n))?;
        let mut err = std::mem::take(&mut self.ytmp);
        for i in 0..n {
            self.y_new[i] = y[i] + h * (1.5 * k1[i] + 0.5 * k2[i]);
            err[i] = 0.5 * h * (k1[i] + k2[i]);
        }
        let e = scaled_norm(self.rtol, self.atol, y, &self.y_new, &err);
        self.ytmp = err;
        self.k[2] = k1;
        self.k[3] = k2;
        Ok(Attempt::Error(e))
    }

    fn accept(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<(), SimError> {
        let n = self.n;
        self.dense_t = t;
        self.dense_h = h;
        // cubic Hermite on (y, f(y)) and (y_new, f(y_new))
        self.ytmp.copy_from_slice(&self.y_new);
        self.eval(f, t + h, 1, true, y, stats)?;
        for i in 0..n {
            self.dense[0][i] = y[i];
            self.dense[1][i] = self.y_new[i];
            self.dense[2][i] = h * self.k[0][i];
            self.dense[3][i] = h * self.k[1][i];
        }
        let last = std::mem::take(&mut self.k[1]);
        self.k[0].copy_from_slice(&last);
        self.k[1] = last;
        self.fsal_valid = true;
        Ok(())
    }

    fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    fn interpolate(&mut self, t: f64, out: &mut [f64]) {
        let h = self.dense_h;
        let th = if h == 0.0 {
            1.0
        } else {
            (t - self.dense_t) / h
        };
        let th1 = 1.0 - th;
        let d = &self.dense;
        let (h00, h10) = ((1.0 + 2.0 * th) * th1 * th1, th * th1 * th1);
        let (h01, h11) = (th * th * (3.0 - 2.0 * th), th * th * (th - 1.0));
        for (i, o) in out.iter_mut().enumerate().take(self.n) {
            *o = h00 * d[0][i] + h10 * d[2][i] + h01 * d[1][i] + h11 * d[3][i];
        }
    }

    fn reset(&mut self) {
        self.fsal_valid = false;
    }
}
