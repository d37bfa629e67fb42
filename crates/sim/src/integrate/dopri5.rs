//! Dormand–Prince 5(4): seven stages (first same as last), a 4th-order error
//! estimate and 4th-order dense output, computed only for the steps where a
//! sample falls. Coefficients as published by Hairer, Nørsett & Wanner (Solving
//! ODEs I, dopri5).

// Stage arithmetic indexes several arrays by the same component: index loops
// read like the published formulas.
#![allow(clippy::needless_range_loop)]

use super::{cached_derivative, scaled_norm, Attempt, OdeRhs, Registration, Scheme, Stats};
use crate::error::SimError;

pub(crate) const REGISTRATION: Registration = Registration {
    names: &["dopri5", "rk45"],
    summary: "Dormand–Prince 5(4), explicit (the default)",
    stiff: false,
    make: |dim, rtol, atol| Box::new(Dopri5::new(dim, rtol, atol)),
};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

pub(crate) struct Dopri5 {
    n: usize,
    rtol: f64,
    atol: f64,
    /// Stages k1 … k7, and the error vector.
    k: Vec<Vec<f64>>,
    ytmp: Vec<f64>,
    y_new: Vec<f64>,
    /// k[0] holds f at the current point.
    fsal_valid: bool,
    /// k[6] holds f at the new point, to become k[0] when the next step starts.
    fsal_pending: bool,
    dense: Vec<Vec<f64>>,
    dense_t: f64,
    dense_h: f64,
    /// The dense-output coefficients of the last step are still to compute.
    dense_pending: bool,
}

impl Dopri5 {
    fn new(n: usize, rtol: f64, atol: f64) -> Dopri5 {
        Dopri5 {
            n,
            rtol,
            atol,
            k: vec![vec![0.0; n]; 8],
            ytmp: vec![0.0; n],
            y_new: vec![0.0; n],
            fsal_valid: false,
            fsal_pending: false,
            dense: vec![vec![0.0; n]; 5],
            dense_t: 0.0,
            dense_h: 0.0,
            dense_pending: false,
        }
    }

    fn take_fsal(&mut self) {
        if self.fsal_pending {
            self.k.swap(0, 6);
            self.fsal_pending = false;
            self.dense_pending = false;
        }
    }

    /// ytmp = y + h Σ a_j k_j for a fixed number of terms: one pass over the
    /// components with the sum unrolled.
    fn stage<const T: usize>(&mut self, y: &[f64], h: f64, terms: [(usize, f64); T]) {
        let n = self.n;
        let k = &self.k;
        let ks: [&[f64]; T] = std::array::from_fn(|m| &k[terms[m].0][..n]);
        let a: [f64; T] = std::array::from_fn(|m| h * terms[m].1);
        let (y, out) = (&y[..n], &mut self.ytmp[..n]);
        for i in 0..n {
            let mut s = y[i];
            for m in 0..T {
                s += a[m] * ks[m][i];
            }
            out[i] = s;
        }
    }

    fn eval(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        stage: usize,
        stats: &mut Stats,
    ) -> Result<(), SimError> {
        stats.evaluations += 1;
        f.eval(t, &self.ytmp, &mut self.k[stage])
    }

    /// Computes the dense-output coefficients of the last accepted step.
    fn prepare_dense(&mut self) {
        if !self.dense_pending {
            return;
        }
        self.dense_pending = false;
        let (n, h) = (self.n, self.dense_h);
        let k = &self.k;
        let [d0, d1, d2, d3, d4] = &mut self.dense[..] else {
            unreachable!("five dense-output vectors for dopri5")
        };
        for i in 0..n {
            let ydiff = self.y_new[i] - d0[i];
            let bspl = h * k[0][i] - ydiff;
            d1[i] = ydiff;
            d2[i] = bspl;
            d3[i] = ydiff - h * k[6][i] - bspl;
            d4[i] = h
                * (D1 * k[0][i]
                    + D3 * k[2][i]
                    + D4 * k[3][i]
                    + D5 * k[4][i]
                    + D6 * k[5][i]
                    + D7 * k[6][i]);
        }
    }
}

impl Scheme for Dopri5 {
    fn order(&self) -> f64 {
        5.0
    }

    fn start_derivative(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<&[f64], SimError> {
        self.take_fsal();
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
        self.stage(y, h, [(0, A21)]);
        self.eval(f, t + C2 * h, 1, stats)?;
        self.stage(y, h, [(0, A31), (1, A32)]);
        self.eval(f, t + C3 * h, 2, stats)?;
        self.stage(y, h, [(0, A41), (1, A42), (2, A43)]);
        self.eval(f, t + C4 * h, 3, stats)?;
        self.stage(y, h, [(0, A51), (1, A52), (2, A53), (3, A54)]);
        self.eval(f, t + C5 * h, 4, stats)?;
        self.stage(y, h, [(0, A61), (1, A62), (2, A63), (3, A64), (4, A65)]);
        self.eval(f, t + h, 5, stats)?;
        self.stage(y, h, [(0, A71), (2, A73), (3, A74), (4, A75), (5, A76)]);
        self.y_new.copy_from_slice(&self.ytmp);
        self.eval(f, t + h, 6, stats)?;
        let n = self.n;
        let mut err = std::mem::take(&mut self.k[7]);
        for (i, e) in err.iter_mut().enumerate().take(n) {
            let k = &self.k;
            *e = h
                * (E1 * k[0][i]
                    + E3 * k[2][i]
                    + E4 * k[3][i]
                    + E5 * k[4][i]
                    + E6 * k[5][i]
                    + E7 * k[6][i]);
        }
        let e = scaled_norm(self.rtol, self.atol, y, &self.y_new, &err);
        self.k[7] = err;
        Ok(Attempt::Error(e))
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
        // dense output is prepared only when asked for (most steps of a run with
        // sparse output never are); the first stage of the next step is the last
        // of this one, swapped in when that step starts
        self.dense[0][..self.n].copy_from_slice(&y[..self.n]);
        self.dense_pending = true;
        self.fsal_pending = true;
        self.fsal_valid = true;
        Ok(())
    }

    fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    fn interpolate(&mut self, t: f64, out: &mut [f64]) {
        self.prepare_dense();
        let h = self.dense_h;
        let th = if h == 0.0 {
            1.0
        } else {
            (t - self.dense_t) / h
        };
        let th1 = 1.0 - th;
        let d = &self.dense;
        for (i, o) in out.iter_mut().enumerate().take(self.n) {
            *o = d[0][i] + th * (d[1][i] + th1 * (d[2][i] + th * (d[3][i] + th1 * d[4][i])));
        }
    }

    fn reset(&mut self) {
        self.fsal_valid = false;
        self.fsal_pending = false;
        self.dense_pending = false;
    }
}
