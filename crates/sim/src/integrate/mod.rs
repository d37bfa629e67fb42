//! Adaptive one-step integrators with dense output behind one interface: each
//! method is a [`Scheme`] in a file of its own (its tableau, its stages, its
//! error estimate, its dense output) and one line of [`REGISTRY`]; the
//! [`Stepper`] holds the one step-size control every method shares — the
//! limits, the retries after a failed evaluation, rejection and acceptance —
//! and stops with a [`StopReason`].
//!
//! Every buffer is allocated once, at construction.

mod dop853;
mod dopri5;
mod gauss;
mod radau5;
mod ros2;
mod verlet;

use crate::error::SimError;

/// The right-hand side ẏ = f(t, y).
pub trait OdeRhs {
    /// Writes f(t, y) into `dy`.
    fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError>;

    /// Hamilton's form of the same equations, for y = (q, q̇, extras), when the
    /// system has one.
    fn canonical(&mut self) -> Option<&mut dyn CanonicalRhs> {
        None
    }
}

/// Hamilton's form of a mechanical system whose state is y = (q, q̇, w), w the
/// work of the nonconservative forces: the methods symplectic in (q, p) step in
/// these variables.
pub trait CanonicalRhs {
    /// p = ∂L/∂q̇ at (t, y).
    fn momenta(&mut self, t: f64, y: &[f64], p: &mut [f64]);

    /// q̇ and ṗ at (t, q, p) into `qd` and `pdot`; the nonconservative power
    /// (the rate of w) returned.
    fn rates(
        &mut self,
        t: f64,
        q: &[f64],
        p: &[f64],
        qd: &mut [f64],
        pdot: &mut [f64],
    ) -> Result<f64, SimError>;
}

/// Counters of the work done.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
    /// Jacobians formed (implicit methods).
    pub jacobians: u64,
    /// LU factorizations (implicit methods).
    pub factorizations: u64,
}

/// What an attempted step gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Attempt {
    /// The scaled error norm (accept when ≤ 1); the controller picks the next h
    /// from it and the method's order.
    Error(f64),
    /// The error norm and the next step the method chose itself (an implicit
    /// method's own control, which knows its Newton iterations).
    Chosen {
        /// The scaled error norm.
        error: f64,
        /// The next step size, accepted or not.
        next: f64,
    },
    /// The stage equations could not be solved (Newton diverged): retry with `next`.
    Diverged {
        /// The step size to retry with.
        next: f64,
    },
}

/// One integration method: its stages, error estimate and dense output.
pub(crate) trait Scheme: Send {
    /// Order of the propagated solution (for the step-size control).
    fn order(&self) -> f64;

    /// f(t, y) at the start of the next attempt, evaluated unless the method
    /// holds it already (first same as last, or a new start); the next attempt
    /// uses it.
    fn start_derivative(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<&[f64], SimError>;

    /// Attempts one step of size h from (t, y); the proposal is in
    /// [`Scheme::y_new`].
    fn attempt(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<Attempt, SimError>;

    /// Accepts the last attempt: dense output over [t, t + h], and what the
    /// next step starts from.
    fn accept(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<(), SimError>;

    /// The proposed new state of the last attempt.
    fn y_new(&self) -> &[f64];

    /// Makes the dense output of the last accepted step ready (a method whose
    /// dense output needs extra stages evaluates them here, only for the steps
    /// where a sample or an event falls).
    fn prepare_dense(&mut self, _f: &mut dyn OdeRhs, _stats: &mut Stats) -> Result<(), SimError> {
        Ok(())
    }

    /// The dense-output state at `t` inside the last accepted step (after
    /// [`Scheme::prepare_dense`]).
    fn interpolate(&mut self, t: f64, out: &mut [f64]);

    /// Forgets what it holds about the current point (the state or the
    /// right-hand side changed discontinuously, at an event or a projection).
    fn reset(&mut self);

    /// Does it take a fixed step (no error estimate; the [`Stepper`] keeps the
    /// step it was given by [`Stepper::fix_step`])?
    fn fixed(&self) -> bool {
        false
    }
}

/// A method's entry in [`REGISTRY`].
pub struct Registration {
    /// The names `--method` takes (the first is the method's own).
    pub names: &'static [&'static str],
    /// One line for help texts.
    pub summary: &'static str,
    /// Meant for stiff problems (named in advice when a run stalls).
    pub stiff: bool,
    make: fn(dim: usize, rtol: f64, atol: f64) -> Box<dyn Scheme>,
}

/// Every method, in the order help texts list them.
pub const REGISTRY: &[&Registration] = &[
    &dopri5::REGISTRATION,
    &dop853::REGISTRATION,
    &ros2::REGISTRATION,
    &radau5::REGISTRATION,
    &gauss::GAUSS2,
    &gauss::GAUSS4,
    &gauss::GAUSS6,
    &verlet::REGISTRATION,
];

/// An integration method (an entry of [`REGISTRY`]).
#[derive(Clone, Copy)]
pub struct Method(&'static Registration);

impl Method {
    /// Dormand–Prince 5(4), the default.
    pub const DOPRI5: Method = Method(&dopri5::REGISTRATION);
    /// Dormand–Prince 8(5,3), for tight tolerances.
    pub const DOP853: Method = Method(&dop853::REGISTRATION);
    /// Rosenbrock 2(1), L-stable, for stiff models.
    pub const ROS2: Method = Method(&ros2::REGISTRATION);
    /// Radau IIA of order 5, implicit and L-stable, for stiff models.
    pub const RADAU5: Method = Method(&radau5::REGISTRATION);
    /// Gauss–Legendre of 1 stage, order 2 (the implicit midpoint rule), fixed step.
    pub const GAUSS2: Method = Method(&gauss::GAUSS2);
    /// Gauss–Legendre of 2 stages, order 4, fixed step.
    pub const GAUSS4: Method = Method(&gauss::GAUSS4);
    /// Gauss–Legendre of 3 stages, order 6, fixed step.
    pub const GAUSS6: Method = Method(&gauss::GAUSS6);
    /// Störmer–Verlet (leapfrog), order 2, fixed step.
    pub const VERLET: Method = Method(&verlet::REGISTRATION);

    /// The method named `name` (`dopri5`, `dop853`, `ros2`, `radau5`, or an alias).
    ///
    /// ```
    /// assert_eq!(sim::Method::from_name("radau5").unwrap().name(), "radau5");
    /// assert_eq!(sim::Method::from_name("rk45").unwrap(), sim::Method::DOPRI5);
    /// assert!(sim::Method::from_name("euler").is_none());
    /// ```
    pub fn from_name(name: &str) -> Option<Method> {
        REGISTRY
            .iter()
            .find(|r| r.names.contains(&name))
            .map(|r| Method(r))
    }

    /// Every method's name, in the registry's order.
    pub fn names() -> Vec<&'static str> {
        REGISTRY.iter().map(|r| r.names[0]).collect()
    }

    /// The method's name.
    pub fn name(self) -> &'static str {
        self.0.names[0]
    }

    /// One line on what it is.
    pub fn summary(self) -> &'static str {
        self.0.summary
    }

    /// Is it meant for stiff problems?
    pub fn is_stiff(self) -> bool {
        self.0.stiff
    }

    /// Does it take a fixed step (`--dt-out`) instead of controlling it?
    ///
    /// ```
    /// assert!(sim::Method::GAUSS4.is_fixed_step());
    /// assert!(!sim::Method::DOPRI5.is_fixed_step());
    /// ```
    pub fn is_fixed_step(self) -> bool {
        (self.0.make)(1, 1e-6, 1e-6).fixed()
    }

    /// The stiff methods' names, for advice.
    pub fn stiff_names() -> Vec<&'static str> {
        REGISTRY
            .iter()
            .filter(|r| r.stiff)
            .map(|r| r.names[0])
            .collect()
    }
}

impl PartialEq for Method {
    fn eq(&self, o: &Method) -> bool {
        self.name() == o.name()
    }
}

impl Eq for Method {}

impl std::fmt::Debug for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Why [`Stepper::step`] could not take a step.
#[derive(Clone, Debug, PartialEq)]
pub enum StopReason {
    /// The step size fell below the floor.
    StepSizeTooSmall {
        /// Where.
        t: f64,
        /// The step size.
        h: f64,
    },
    /// The error estimate is not a number at the floor of retries.
    ErrorNotFinite {
        /// Where.
        t: f64,
    },
    /// An evaluation failed in a way retrying smaller cannot mend.
    Failed(SimError),
}

/// An integrator with its step-size control.
pub struct Stepper {
    scheme: Box<dyn Scheme>,
    method: Method,
    rtol: f64,
    atol: f64,
    /// The step size the next step tries.
    h: f64,
    /// The smallest step size, relative to max(1, |t|).
    h_min: f64,
    /// The step of a fixed-step method.
    fixed: Option<f64>,
    /// Work counters.
    pub stats: Stats,
}

impl Stepper {
    /// A stepper for states of `dim` components.
    pub fn new(method: Method, dim: usize, rtol: f64, atol: f64, h_min: f64) -> Stepper {
        Stepper {
            scheme: (method.0.make)(dim, rtol, atol),
            method,
            rtol,
            atol,
            h: 0.0,
            h_min,
            fixed: None,
            stats: Stats::default(),
        }
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Makes a fixed-step method step by `h` (shorter only where a step limit
    /// asks, at the end of the run or before an event; after a stage iteration
    /// that did not settle, halved for that step). Nothing for the others.
    ///
    /// ```
    /// struct Decay;
    /// impl sim::OdeRhs for Decay {
    ///     fn eval(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), sim::SimError> {
    ///         dy[0] = -y[0];
    ///         Ok(())
    ///     }
    /// }
    /// let mut s = sim::Stepper::new(sim::Method::GAUSS4, 1, 1e-6, 1e-6, 1e-14);
    /// s.fix_step(0.25);
    /// s.start(&mut Decay, 0.0, &[1.0], 1.0).unwrap();
    /// assert_eq!(s.step(&mut Decay, 0.0, &[1.0], 1.0).unwrap(), 0.25);
    /// assert!((s.y_new()[0] - (-0.25f64).exp()).abs() < 1e-5);
    /// ```
    pub fn fix_step(&mut self, h: f64) {
        if self.scheme.fixed() {
            self.fixed = Some(h);
            self.h = h;
        }
    }

    /// Chooses the first step size for a run over `span` from (t, y) (Hairer's
    /// heuristic).
    pub fn start(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        span: f64,
    ) -> Result<(), SimError> {
        let (rtol, atol, order) = (self.rtol, self.atol, self.scheme.order());
        let n = y.len();
        let f0 = self
            .scheme
            .start_derivative(f, t, y, &mut self.stats)?
            .to_vec();
        let sc = |i: usize| atol + rtol * y[i].abs();
        let d0 = ((0..n).map(|i| (y[i] / sc(i)).powi(2)).sum::<f64>() / n as f64).sqrt();
        let d1 = ((0..n).map(|i| (f0[i] / sc(i)).powi(2)).sum::<f64>() / n as f64).sqrt();
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let h0 = h0.min(span.abs());
        let y1: Vec<f64> = (0..n).map(|i| y[i] + h0 * f0[i]).collect();
        let mut f1 = vec![0.0; n];
        self.stats.evaluations += 1;
        f.eval(t + h0, &y1, &mut f1)?;
        let d2 = ((0..n)
            .map(|i| ((f1[i] - f0[i]) / sc(i)).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt()
            / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / order)
        };
        self.h = (100.0 * h0).min(h1).min(span.abs());
        if let Some(h) = self.fixed {
            self.h = h;
        }
        Ok(())
    }

    /// Takes one accepted step from (t, y) of at most `h_limit`, retrying smaller
    /// after rejections and failed evaluations: the step size it took, with the
    /// new state in [`Stepper::y_new`] and dense output over it.
    pub fn step(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h_limit: f64,
    ) -> Result<f64, StopReason> {
        let floor = self.h_min * t.abs().max(1.0);
        loop {
            let mut h = self.h.min(h_limit);
            // a fixed step takes the sliver of rounding left before a limit with it
            if self.fixed.is_some() && h_limit > h && h_limit - h <= 1e-9 * h {
                h = h_limit;
            }
            if h < floor {
                return Err(StopReason::StepSizeTooSmall { t, h });
            }
            let attempt = self.scheme.attempt(f, t, y, h, &mut self.stats);
            let (err, next) = match attempt {
                Ok(Attempt::Error(e)) if e.is_finite() => (e, self.next_step(h, e)),
                Ok(Attempt::Chosen { error, next }) if error.is_finite() => (error, next),
                Ok(Attempt::Diverged { next }) => {
                    self.stats.rejected += 1;
                    self.h = next;
                    continue;
                }
                // a failed evaluation inside a trial step: retry smaller; a genuine
                // failure persists down to the step-size floor and is reported there
                Ok(_)
                | Err(SimError::NotFinite { .. })
                | Err(SimError::SingularMassMatrix { .. })
                    if h > 1e3 * floor =>
                {
                    self.stats.rejected += 1;
                    self.h = h * 0.25;
                    continue;
                }
                Ok(_) => return Err(StopReason::ErrorNotFinite { t }),
                Err(e) => return Err(StopReason::Failed(e)),
            };
            if err > 1.0 {
                self.stats.rejected += 1;
                self.h = next;
                continue;
            }
            self.stats.steps += 1;
            self.scheme
                .accept(f, t, y, h, &mut self.stats)
                .map_err(StopReason::Failed)?;
            self.h = self.fixed.unwrap_or(next);
            return Ok(h);
        }
    }

    /// The step-size control of methods that leave it to the controller: the
    /// error norm's root of the method's order, within a factor 0.2 … 10.
    fn next_step(&self, h: f64, err: f64) -> f64 {
        let fac = if err == 0.0 {
            10.0
        } else {
            0.9 * err.powf(-1.0 / self.scheme.order())
        };
        let fac = if err > 1.0 {
            fac.clamp(0.2, 1.0)
        } else {
            fac.clamp(0.2, 10.0)
        };
        h * fac
    }

    /// The new state of the last accepted step.
    pub fn y_new(&self) -> &[f64] {
        self.scheme.y_new()
    }

    /// Makes the dense output over the last accepted step ready, for
    /// [`Stepper::interpolate`].
    pub fn prepare_dense(&mut self, f: &mut dyn OdeRhs) -> Result<(), SimError> {
        self.scheme.prepare_dense(f, &mut self.stats)
    }

    /// The dense-output state at time `t` inside the last accepted step (after
    /// [`Stepper::prepare_dense`]).
    pub fn interpolate(&mut self, t: f64, out: &mut [f64]) {
        self.scheme.interpolate(t, out)
    }

    /// Forgets the derivative at the current point (after the state or the
    /// right-hand side changed discontinuously, at an event).
    pub fn reset(&mut self) {
        self.scheme.reset()
    }
}

/// The cubic Hermite interpolant at `t` of a step [t0, t0 + h] from its ends
/// `dense[0]`, `dense[1]` and their slopes times h, `dense[2]`, `dense[3]`.
/// f(t, y) into `out` unless `valid` says it already holds it (the first
/// stage a previous step left, first-same-as-last), counting the evaluation.
pub(crate) fn cached_derivative<'a>(
    f: &mut dyn OdeRhs,
    t: f64,
    y: &[f64],
    out: &'a mut [f64],
    valid: &mut bool,
    stats: &mut Stats,
) -> Result<&'a [f64], SimError> {
    if !*valid {
        stats.evaluations += 1;
        f.eval(t, y, out)?;
        *valid = true;
    }
    Ok(out)
}

pub(crate) fn hermite(dense: &[Vec<f64>], t0: f64, h: f64, t: f64, out: &mut [f64]) {
    let th = if h == 0.0 { 1.0 } else { (t - t0) / h };
    let th1 = 1.0 - th;
    let (h00, h10) = ((1.0 + 2.0 * th) * th1 * th1, th * th1 * th1);
    let (h01, h11) = (th * th * (3.0 - 2.0 * th), th * th * (th - 1.0));
    for (i, o) in out.iter_mut().enumerate().take(dense[0].len()) {
        *o = h00 * dense[0][i] + h10 * dense[2][i] + h01 * dense[1][i] + h11 * dense[3][i];
    }
}

/// The RMS norm of `err` scaled by atol + rtol max(|y|, |y_new|).
pub(crate) fn scaled_norm(rtol: f64, atol: f64, y: &[f64], y_new: &[f64], err: &[f64]) -> f64 {
    let n = y.len();
    let s: f64 = (0..n)
        .map(|i| {
            let sc = atol + rtol * y[i].abs().max(y_new[i].abs());
            (err[i] / sc).powi(2)
        })
        .sum();
    (s / n as f64).sqrt()
}

#[cfg(test)]
mod tests;
