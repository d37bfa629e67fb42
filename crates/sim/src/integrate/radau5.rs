//! Radau IIA of order 5: the three-stage implicit collocation method, L-stable,
//! for stiff models (stiff springs and dampers). The stage equations are solved
//! by simplified Newton iterations on the transformed system — one real and one
//! complex linear system of the state's size, whose factors are kept while the
//! step size stays and whose Jacobian (by differences) is kept while the
//! iterations converge fast. Error estimate, step-size control (with
//! Gustafsson's predictive controller) and dense output (the collocation
//! polynomial) follow Hairer & Wanner's RADAU5 (Solving Ordinary Differential
//! Equations II, §IV.8), whose constants are used digit for digit.

// Stage arithmetic indexes several arrays by the same component: index loops
// read like the published formulas.
#![allow(clippy::needless_range_loop)]
#![allow(clippy::excessive_precision)]

use super::{cached_derivative, Attempt, OdeRhs, Registration, Scheme, Stats};
use crate::error::SimError;
use crate::linalg::{lu_apply, lu_apply_complex, lu_factor, lu_factor_complex};

pub(crate) const REGISTRATION: Registration = Registration {
    names: &["radau5", "radau"],
    summary: "Radau IIA of order 5, implicit and L-stable, for stiff models",
    stiff: true,
    make: |dim, rtol, atol| Box::new(Radau5::new(dim, rtol, atol)),
};

// the collocation nodes c₁, c₂ (c₃ = 1) and the error estimate's weights
const SQ6: f64 = 2.449489742783178098197284074705891391965947480656670128432692567;
const C1: f64 = (4.0 - SQ6) / 10.0;
const C2: f64 = (4.0 + SQ6) / 10.0;
const C1M1: f64 = C1 - 1.0;
const C2M1: f64 = C2 - 1.0;
const C1MC2: f64 = C1 - C2;
const DD1: f64 = -(13.0 + 7.0 * SQ6) / 3.0;
const DD2: f64 = (-13.0 + 7.0 * SQ6) / 3.0;
const DD3: f64 = -1.0 / 3.0;

/// The eigenvalues of the inverse of the Radau IIA matrix: γ (real) and α ± iβ,
/// from 81^(1/3) and 9^(1/3) as in RADAU5.
fn eigenvalues() -> (f64, f64, f64) {
    let (c81, c9) = (81f64.cbrt(), 9f64.cbrt());
    let u1 = (6.0 + c81 - c9) / 30.0;
    let alph = (12.0 - c81 + c9) / 60.0;
    let beta = (c81 + c9) * 3f64.sqrt() / 60.0;
    let cno = alph * alph + beta * beta;
    (1.0 / u1, alph / cno, beta / cno)
}

// T and T⁻¹, which diagonalize the Radau IIA matrix into γ and the 2×2 block of α ± iβ
const T11: f64 = 9.1232394870892942792e-02;
const T12: f64 = -0.14125529502095420843;
const T13: f64 = -3.0029194105147424492e-02;
const T21: f64 = 0.24171793270710701896;
const T22: f64 = 0.20412935229379993199;
const T23: f64 = 0.38294211275726193779;
const T31: f64 = 0.96604818261509293619;
const TI11: f64 = 4.3255798900631553510;
const TI12: f64 = 0.33919925181580986954;
const TI13: f64 = 0.54177053993587487119;
const TI21: f64 = -4.1787185915519047273;
const TI22: f64 = -0.32768282076106238708;
const TI23: f64 = 0.47662355450055045196;
const TI31: f64 = -0.50287263494578687595;
const TI32: f64 = 2.5719269498556054292;
const TI33: f64 = -0.59603920482822492497;

/// Newton iterations per step at most.
const NIT: usize = 7;
/// Below this contraction rate the Jacobian is kept for the next step (RADAU5
/// suggests 0.1 where Jacobians are costly, as ours by differences are: n
/// evaluations each).
const THET: f64 = 0.1;
const SAFE: f64 = 0.9;
/// h_new / h within [1/FACL, 1/FACR] = [0.2, 8].
const FACL: f64 = 5.0;
const FACR: f64 = 0.125;
/// A new step size within h·[QUOT1, QUOT2] keeps the old one (and its factors).
const QUOT1: f64 = 1.0;
const QUOT2: f64 = 1.2;
const UROUND: f64 = 1e-16;

pub(crate) struct Radau5 {
    n: usize,
    /// The tolerances as RADAU5 takes them (its error estimate is of order 3).
    rtol: f64,
    atol: f64,
    /// Newton's stopping tolerance.
    fnewt: f64,
    /// (1/γ, α, β) of the transformed stage systems.
    eig: (f64, f64, f64),
    /// f at the step's start, and whether it is current.
    y0: Vec<f64>,
    y0_valid: bool,
    jac: Vec<f64>,
    /// The Jacobian is to be formed afresh before the next attempt.
    need_jacobian: bool,
    /// It was formed for the current point (a rejection then only refactors).
    fresh_jacobian: bool,
    e1: Vec<f64>,
    e2r: Vec<f64>,
    e2i: Vec<f64>,
    perm1: Vec<usize>,
    perm2: Vec<usize>,
    /// The step size the factors belong to.
    factored: Option<f64>,
    z: [Vec<f64>; 3],
    f: [Vec<f64>; 3],
    tmp: Vec<f64>,
    work: [Vec<f64>; 2],
    scal: Vec<f64>,
    y_new: Vec<f64>,
    /// The collocation polynomial of the last accepted step: y_new and three
    /// coefficients, in s = (t − t_end)/h ∈ [−1, 0].
    cont: [Vec<f64>; 4],
    t_end: f64,
    hold: f64,
    /// Starting values from the last step's polynomial are available.
    extrapolate: bool,
    first: bool,
    reject: bool,
    theta: f64,
    faccon: f64,
    /// Gustafsson's controller: the last accepted step and its error.
    hacc: f64,
    erracc: f64,
    accepted: u64,
    /// The error norm of the last attempt.
    last_error: f64,
}

impl Radau5 {
    fn new(n: usize, rtol: f64, atol: f64) -> Radau5 {
        // RADAU5's transformation of the tolerances: its embedded estimate is of
        // order 3, so 0.1 rtol^(2/3) asks for the accuracy rtol asks of others
        let quot = if rtol > 0.0 { atol / rtol } else { 1.0 };
        let rt = 0.1 * rtol.max(1e-14).powf(2.0 / 3.0);
        let at = if rtol > 0.0 { rt * quot } else { atol };
        let v = || vec![0.0; n];
        Radau5 {
            n,
            rtol: rt,
            atol: at,
            fnewt: (10.0 * UROUND / rt).max(0.03f64.min(rt.sqrt())),
            eig: eigenvalues(),
            y0: v(),
            y0_valid: false,
            jac: vec![0.0; n * n],
            need_jacobian: true,
            fresh_jacobian: false,
            e1: vec![0.0; n * n],
            e2r: vec![0.0; n * n],
            e2i: vec![0.0; n * n],
            perm1: vec![0; n],
            perm2: vec![0; n],
            factored: None,
            z: [v(), v(), v()],
            f: [v(), v(), v()],
            tmp: v(),
            work: [v(), v()],
            scal: v(),
            y_new: v(),
            cont: [v(), v(), v(), v()],
            t_end: 0.0,
            hold: 0.0,
            extrapolate: false,
            first: true,
            reject: false,
            theta: THET,
            faccon: 1.0,
            hacc: 0.0,
            erracc: 1e-2,
            accepted: 0,
            last_error: 0.0,
        }
    }

    /// ∂f/∂y at (t, y) by forward differences against y0 = f(t, y).
    fn jacobian(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<(), SimError> {
        let n = self.n;
        self.tmp.copy_from_slice(y);
        let mut column = std::mem::take(&mut self.work[0]);
        for j in 0..n {
            let delta = (UROUND * y[j].abs().max(1e-5)).sqrt();
            self.tmp[j] = y[j] + delta;
            stats.evaluations += 1;
            f.eval(t, &self.tmp, &mut column)?;
            for i in 0..n {
                self.jac[i * n + j] = (column[i] - self.y0[i]) / delta;
            }
            self.tmp[j] = y[j];
        }
        self.work[0] = column;
        stats.jacobians += 1;
        self.need_jacobian = false;
        self.fresh_jacobian = true;
        self.factored = None;
        Ok(())
    }

    /// Factors E₁ = (γ/h) I − J and E₂ = ((α + iβ)/h) I − J.
    fn factor(&mut self, h: f64, stats: &mut Stats) -> bool {
        let n = self.n;
        let (g, a, b) = self.eig;
        for i in 0..n {
            for j in 0..n {
                let d = if i == j { 1.0 } else { 0.0 };
                self.e1[i * n + j] = d * g / h - self.jac[i * n + j];
                self.e2r[i * n + j] = d * a / h - self.jac[i * n + j];
                self.e2i[i * n + j] = d * b / h;
            }
        }
        stats.factorizations += 2;
        let ok = lu_factor(&mut self.e1, n, &mut self.perm1).is_ok()
            && lu_factor_complex(&mut self.e2r, &mut self.e2i, n, &mut self.perm2).is_ok();
        self.factored = ok.then_some(h);
        ok
    }

    /// The Newton iterations' starting values: zero, or the last step's
    /// collocation polynomial extrapolated.
    fn starting_values(&mut self, h: f64) {
        let n = self.n;
        if !self.extrapolate {
            for k in 0..3 {
                self.z[k].iter_mut().for_each(|v| *v = 0.0);
                self.f[k].iter_mut().for_each(|v| *v = 0.0);
            }
            return;
        }
        let c3q = h / self.hold;
        let (c1q, c2q) = (C1 * c3q, C2 * c3q);
        for i in 0..n {
            let (ak1, ak2, ak3) = (self.cont[1][i], self.cont[2][i], self.cont[3][i]);
            let z1 = c1q * (ak1 + (c1q - C2M1) * (ak2 + (c1q - C1M1) * ak3));
            let z2 = c2q * (ak1 + (c2q - C2M1) * (ak2 + (c2q - C1M1) * ak3));
            let z3 = c3q * (ak1 + (c3q - C2M1) * (ak2 + (c3q - C1M1) * ak3));
            self.z[0][i] = z1;
            self.z[1][i] = z2;
            self.z[2][i] = z3;
            self.f[0][i] = TI11 * z1 + TI12 * z2 + TI13 * z3;
            self.f[1][i] = TI21 * z1 + TI22 * z2 + TI23 * z3;
            self.f[2][i] = TI31 * z1 + TI32 * z2 + TI33 * z3;
        }
    }

    /// One simplified Newton iteration: the stage values' right-hand sides, the
    /// transformed linear systems solved; returns the scaled increment.
    fn newton_step(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<f64, SimError> {
        let n = self.n;
        for (k, c) in [C1, C2, 1.0].into_iter().enumerate() {
            for i in 0..n {
                self.tmp[i] = y[i] + self.z[k][i];
            }
            stats.evaluations += 1;
            f.eval(t + c * h, &self.tmp, &mut self.z[k])?;
        }
        let (g, a, b) = self.eig;
        let (fac1, alphn, betan) = (g / h, a / h, b / h);
        for i in 0..n {
            let (a1, a2, a3) = (self.z[0][i], self.z[1][i], self.z[2][i]);
            let z1 = TI11 * a1 + TI12 * a2 + TI13 * a3;
            let z2 = TI21 * a1 + TI22 * a2 + TI23 * a3;
            let z3 = TI31 * a1 + TI32 * a2 + TI33 * a3;
            let (s2, s3) = (-self.f[1][i], -self.f[2][i]);
            self.z[0][i] = z1 - self.f[0][i] * fac1;
            self.z[1][i] = z2 + s2 * alphn - s3 * betan;
            self.z[2][i] = z3 + s3 * alphn + s2 * betan;
        }
        let [w0, w1] = &mut self.work;
        lu_apply(&self.e1, n, &self.perm1, &mut self.z[0], w0);
        let [_, z2, z3] = &mut self.z;
        lu_apply_complex(&self.e2r, &self.e2i, n, &self.perm2, (z2, z3), (w0, w1));
        let mut dyno = 0.0;
        for i in 0..n {
            let s = self.scal[i];
            dyno += (self.z[0][i] / s).powi(2)
                + (self.z[1][i] / s).powi(2)
                + (self.z[2][i] / s).powi(2);
        }
        Ok((dyno / (3 * n) as f64).sqrt())
    }

    /// The simplified Newton iterations; `Err(next h)` when they diverge or
    /// converge too slowly to finish.
    fn iterate(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<Result<usize, f64>, SimError> {
        let n = self.n;
        self.faccon = self.faccon.max(UROUND).powf(0.8);
        self.theta = THET;
        let (mut dynold, mut thqold) = (0.0f64, 0.0f64);
        for newt in 1..=NIT {
            let dyno = self.newton_step(f, t, y, h, stats)?;
            if newt > 1 && newt < NIT {
                let thq = dyno / dynold;
                self.theta = if newt == 2 {
                    thq
                } else {
                    (thq * thqold).sqrt()
                };
                thqold = thq;
                if self.theta >= 0.99 {
                    return Ok(Err(0.5 * h));
                }
                self.faccon = self.theta / (1.0 - self.theta);
                let rest = (NIT - 1 - newt) as i32;
                let dyth = self.faccon * dyno * self.theta.powi(rest) / self.fnewt;
                if dyth >= 1.0 {
                    let qnewt = dyth.clamp(1e-4, 20.0);
                    return Ok(Err(0.8 * qnewt.powf(-1.0 / (4.0 + f64::from(rest))) * h));
                }
            }
            dynold = dyno.max(UROUND);
            for i in 0..n {
                let f1 = self.f[0][i] + self.z[0][i];
                let f2 = self.f[1][i] + self.z[1][i];
                let f3 = self.f[2][i] + self.z[2][i];
                self.f[0][i] = f1;
                self.f[1][i] = f2;
                self.f[2][i] = f3;
                self.z[0][i] = T11 * f1 + T12 * f2 + T13 * f3;
                self.z[1][i] = T21 * f1 + T22 * f2 + T23 * f3;
                self.z[2][i] = T31 * f1 + f2;
            }
            if self.faccon * dyno <= self.fnewt {
                return Ok(Ok(newt));
            }
        }
        Ok(Err(0.5 * h))
    }

    /// The embedded error estimate, filtered through E₁ (and once more from a
    /// corrected start where the first estimate of a fresh start fails).
    fn error(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<f64, SimError> {
        let n = self.n;
        let (hee1, hee2, hee3) = (DD1 / h, DD2 / h, DD3 / h);
        let mut f2 = std::mem::take(&mut self.f[1]);
        let mut e = std::mem::take(&mut self.tmp);
        for i in 0..n {
            f2[i] = hee1 * self.z[0][i] + hee2 * self.z[1][i] + hee3 * self.z[2][i];
            e[i] = f2[i] + self.y0[i];
        }
        lu_apply(&self.e1, n, &self.perm1, &mut e, &mut self.work[0]);
        let norm = |e: &[f64], scal: &[f64]| {
            let s: f64 = (0..n).map(|i| (e[i] / scal[i]).powi(2)).sum();
            (s / n as f64).sqrt().max(1e-10)
        };
        let mut err = norm(&e, &self.scal);
        if err >= 1.0 && (self.first || self.reject) {
            let mut f1 = std::mem::take(&mut self.work[1]);
            for i in 0..n {
                e[i] += y[i];
            }
            stats.evaluations += 1;
            f.eval(t, &e, &mut f1)?;
            for i in 0..n {
                e[i] = f1[i] + f2[i];
            }
            lu_apply(&self.e1, n, &self.perm1, &mut e, &mut self.work[0]);
            err = norm(&e, &self.scal);
            self.work[1] = f1;
        }
        self.f[1] = f2;
        self.tmp = e;
        Ok(err)
    }
}

impl Scheme for Radau5 {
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
        cached_derivative(f, t, y, &mut self.y0, &mut self.y0_valid, stats)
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
        if self.need_jacobian {
            self.jacobian(f, t, y, stats)?;
        }
        if self.factored != Some(h) && !self.factor(h, stats) {
            self.need_jacobian = !self.fresh_jacobian;
            return Ok(Attempt::Diverged { next: 0.5 * h });
        }
        for i in 0..self.n {
            self.scal[i] = self.atol + self.rtol * y[i].abs();
        }
        self.starting_values(h);
        let newt = match self.iterate(f, t, y, h, stats)? {
            Ok(newt) => newt,
            Err(next) => {
                self.reject = true;
                // a Jacobian of this point is only refactored; an older one is renewed
                self.need_jacobian = !self.fresh_jacobian;
                return Ok(Attempt::Diverged { next });
            }
        };
        let err = self.error(f, t, y, h, stats)?;
        self.last_error = err;
        let fac = SAFE.min(SAFE * (1 + 2 * NIT) as f64 / (newt + 2 * NIT) as f64);
        let mut quot = (err.powf(0.25) / fac).clamp(FACR, FACL);
        if err < 1.0 {
            if self.accepted > 0 {
                let gus = (self.hacc / h) * (err * err / self.erracc).powf(0.25) / SAFE;
                quot = quot.max(gus.clamp(FACR, FACL));
            }
            let mut next = h / quot;
            if self.reject {
                next = next.min(h);
            }
            // a new step close to this one keeps the factors (and the Jacobian)
            let qt = next / h;
            if self.theta <= THET && (QUOT1..=QUOT2).contains(&qt) {
                next = h;
            }
            for i in 0..self.n {
                self.y_new[i] = y[i] + self.z[2][i];
            }
            return Ok(Attempt::Chosen { error: err, next });
        }
        self.reject = true;
        let next = if self.first { 0.1 * h } else { h / quot };
        self.need_jacobian = !self.fresh_jacobian;
        // rejected: strictly above the controller's threshold
        Ok(Attempt::Chosen {
            error: err.max(1.0 + f64::EPSILON),
            next,
        })
    }

    fn accept(
        &mut self,
        _f: &mut dyn OdeRhs,
        t: f64,
        _y: &[f64],
        h: f64,
        _stats: &mut Stats,
    ) -> Result<(), SimError> {
        let n = self.n;
        self.hacc = h;
        self.erracc = self.last_error.max(1e-2);
        self.accepted += 1;
        for i in 0..n {
            let (z1, z2, z3) = (self.z[0][i], self.z[1][i], self.z[2][i]);
            self.cont[0][i] = self.y_new[i];
            self.cont[1][i] = (z2 - z3) / C2M1;
            let ak = (z1 - z2) / C1MC2;
            let acont3 = (ak - z1 / C1) / C2;
            self.cont[2][i] = (ak - self.cont[1][i]) / C1M1;
            self.cont[3][i] = self.cont[2][i] - acont3;
        }
        self.t_end = t + h;
        self.hold = h;
        self.extrapolate = true;
        self.first = false;
        self.reject = false;
        self.fresh_jacobian = false;
        // a fast contraction keeps the Jacobian for the next step
        self.need_jacobian = self.theta > THET;
        self.y0_valid = false;
        Ok(())
    }

    fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    fn interpolate(&mut self, t: f64, out: &mut [f64]) {
        let s = if self.hold == 0.0 {
            0.0
        } else {
            (t - self.t_end) / self.hold
        };
        let c = &self.cont;
        for (i, o) in out.iter_mut().enumerate().take(self.n) {
            *o = c[0][i] + s * (c[1][i] + (s - C2M1) * (c[2][i] + (s - C1M1) * c[3][i]));
        }
    }

    fn reset(&mut self) {
        // a discontinuity: f, its Jacobian and the last polynomial no longer hold
        self.y0_valid = false;
        self.need_jacobian = true;
        self.extrapolate = false;
        self.first = true;
        self.accepted = 0;
    }
}
