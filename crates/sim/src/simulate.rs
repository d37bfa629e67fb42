//! The integration driver: adaptive steps, evenly spaced samples from dense
//! output, located events (friction, contacts) with exact mode switches and
//! state resets (an impact's velocity jump, written as a row before it and one
//! after), and the bookkeeping (W_nc, energy balance, statistics). Samples are
//! handed to a [`Sink`] as they are computed, so a failed run keeps everything
//! before the failure.

use crate::error::SimError;
use crate::events::{chattering, locate, Event, EventKind, Hybrid};
use crate::integrate::{CanonicalRhs, Method, OdeRhs, Stats, Stepper, StopReason};
use crate::system::System;
use std::time::{Duration, Instant};

/// Options of a run.
#[derive(Clone, Debug)]
pub struct Options {
    /// Start time.
    pub t_start: f64,
    /// End time.
    pub t_end: f64,
    /// Sample spacing of the output.
    pub dt_out: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Integration method.
    pub method: Method,
    /// Smallest step size before giving up, relative to max(1, |t|).
    pub h_min: f64,
    /// Most events (friction, contacts) before giving up.
    pub max_events: usize,
    /// Most accepted steps before giving up (none: the stall watch alone).
    pub max_steps: Option<u64>,
    /// Set from another thread to stop the run after its current step (Ctrl-C
    /// in a host such as Python); the run ends with [`SimError::Interrupted`].
    pub interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            t_start: 0.0,
            t_end: 10.0,
            dt_out: 0.01,
            rtol: 1e-8,
            atol: 1e-10,
            method: Method::DOPRI5,
            h_min: 1e-13,
            max_events: 100_000,
            max_steps: None,
            interrupt: None,
        }
    }
}

/// Receives the output rows.
pub trait Sink {
    /// The column names, once, before any row.
    fn header(&mut self, columns: &[String]) -> Result<(), String>;
    /// One row of values (same order as the header).
    fn row(&mut self, values: &[f64]) -> Result<(), String>;
}

/// A sink that keeps every row in memory.
#[derive(Clone, Debug, Default)]
pub struct VecSink {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<f64>>,
}

impl Sink for VecSink {
    fn header(&mut self, columns: &[String]) -> Result<(), String> {
        self.columns = columns.to_vec();
        Ok(())
    }

    fn row(&mut self, values: &[f64]) -> Result<(), String> {
        self.rows.push(values.to_vec());
        Ok(())
    }
}

impl VecSink {
    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }
}

/// The record of a run.
#[derive(Clone, Debug, Default)]
pub struct Summary {
    /// Steps, rejections, evaluations.
    pub stats: Stats,
    /// Events (friction, contacts), in time order.
    pub events: Vec<Event>,
    /// What the run has to say beyond its events (an accumulation of impacts
    /// that ended in resting contact: Zeno).
    pub notes: Vec<String>,
    /// Output rows written.
    pub rows: usize,
    /// max |E(t) − E(0) − W_nc(t)| over the samples.
    pub max_energy_balance_error: f64,
    /// E(0).
    pub initial_energy: f64,
    /// Time reached.
    pub t_reached: f64,
    /// Wall-clock time.
    pub wall: Duration,
}

/// A run that stopped early: the error, and what was done before it.
#[derive(Clone, Debug)]
pub struct Failure {
    /// Why it stopped.
    pub error: SimError,
    /// The record up to the failure.
    pub summary: Summary,
}

struct Rhs<'a> {
    sys: &'a mut System,
}

impl OdeRhs for Rhs<'_> {
    fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError> {
        self.sys.rhs(t, y, dy)
    }

    fn canonical(&mut self) -> Option<&mut dyn CanonicalRhs> {
        if self.sys.has_canonical() {
            Some(self)
        } else {
            None
        }
    }
}

impl CanonicalRhs for Rhs<'_> {
    fn momenta(&mut self, t: f64, y: &[f64], p: &mut [f64]) {
        self.sys.momenta(t, y, p);
    }

    fn rates(
        &mut self,
        t: f64,
        q: &[f64],
        p: &[f64],
        qd: &mut [f64],
        pdot: &mut [f64],
    ) -> Result<f64, SimError> {
        self.sys.canonical_rates(t, q, p, qd, pdot)
    }
}

/// The column names of the output.
pub fn columns(sys: &System) -> Vec<String> {
    let mut c = vec!["t".to_string()];
    c.extend(sys.coordinates().iter().cloned());
    c.extend(sys.coordinates().iter().map(|q| format!("{q}_dot")));
    c.extend(["T", "V", "E", "W_nc"].map(String::from));
    for j in sys.joints() {
        for axis in ["x", "y", "z"].iter().take(sys.reaction_components()) {
            c.push(format!("R_{j}_{axis}"));
        }
    }
    c.extend(sys.rolling_contacts().iter().map(|r| format!("N_{r}")));
    for name in sys.constraint_names() {
        c.push(format!("lambda_{name}"));
        c.push(format!("g_{name}"));
    }
    for f in sys.friction_joints() {
        c.push(format!("mode_{f}"));
        c.push(format!("N_{f}"));
        c.push(format!("tau_{f}"));
    }
    for (k, name) in sys.contact_names().iter().enumerate() {
        c.push(format!("gap_{name}"));
        c.push(format!("impulse_{name}"));
        c.push(format!("lambda_{name}"));
        c.push(format!("mode_{name}"));
        if sys.contact_has_friction(k) {
            c.push(format!("impulse_t_{name}"));
            c.push(format!("lambda_t_{name}"));
        }
    }
    if sys.writes_momenta() {
        c.extend(sys.coordinates().iter().map(|q| format!("p_{q}")));
    }
    c
}

struct Run<'a> {
    sys: &'a mut System,
    sink: &'a mut dyn Sink,
    summary: Summary,
    row: Vec<f64>,
    reactions: Vec<f64>,
    momenta: Vec<f64>,
}

impl Run<'_> {
    /// Writes the sample at (t, y).
    fn sample(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        self.fill(t, y)?;
        self.emit()
    }

    /// Writes the row made last.
    fn emit(&mut self) -> Result<(), SimError> {
        self.summary.rows += 1;
        self.sink.row(&self.row).map_err(SimError::Output)
    }

    /// Makes the row of the sample at (t, y) (and holds its energy balance).
    fn fill(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        let n = self.sys.n();
        self.sys.accelerations(t, y)?;
        let (tk, v) = self.sys.energies(t, y);
        let w = y[2 * n];
        self.row.clear();
        self.row.push(t);
        self.row.extend_from_slice(&y[..2 * n]);
        self.row.extend_from_slice(&[tk, v, tk + v, w]);
        let mut r = std::mem::take(&mut self.reactions);
        self.sys.reaction_forces(t, y, &mut r);
        self.row.extend_from_slice(&r);
        self.reactions = r;
        let k = self.row.len();
        self.row.resize(k + self.sys.rolling_contacts().len(), 0.0);
        self.sys.normal_forces(t, y, &mut self.row[k..]);
        self.sys.constraint_values(t, y, &mut self.row);
        for j in 0..self.sys.friction_joints().len() {
            self.row.push(self.sys.mode(j).value());
            self.row.push(self.sys.normal_force(j));
            self.row.push(self.sys.holding_effort(j));
        }
        for k in 0..self.sys.contact_names().len() {
            let [gap, impulse, lambda, impulse_t, lambda_t] = self.sys.contact_values(t, y, k);
            self.row
                .extend_from_slice(&[gap, impulse, lambda, self.sys.contact_mode(k).value()]);
            if self.sys.contact_has_friction(k) {
                self.row.extend_from_slice(&[impulse_t, lambda_t]);
            }
        }
        if self.sys.writes_momenta() {
            self.sys.momenta(t, y, &mut self.momenta);
            self.row.extend_from_slice(&self.momenta);
        }
        let balance = (tk + v - self.summary.initial_energy - w).abs();
        let worst = &mut self.summary.max_energy_balance_error;
        // a NaN stays: `max` would hide it
        *worst = if balance.is_nan() || worst.is_nan() {
            f64::NAN
        } else {
            worst.max(balance)
        };
        Ok(())
    }
}

/// Integrates `sys` from its initial state over `[t_start, t_end]`.
pub fn simulate(
    sys: &mut System,
    opts: &Options,
    sink: &mut dyn Sink,
) -> Result<Summary, Box<Failure>> {
    let started = Instant::now();
    let mut y = sys.initial().to_vec();
    y.push(0.0);
    let reactions = vec![0.0; sys.reaction_components() * sys.joints().len()];
    let momenta = vec![0.0; sys.n()];
    let mut run = Run {
        sys,
        sink,
        summary: Summary::default(),
        row: Vec::new(),
        reactions,
        momenta,
    };
    let result = drive(&mut run, opts, &mut y);
    run.summary.wall = started.elapsed();
    match result {
        Ok(()) => Ok(run.summary),
        Err(error) => Err(Box::new(Failure {
            error,
            summary: run.summary,
        })),
    }
}

fn drive(run: &mut Run, opts: &Options, y: &mut [f64]) -> Result<(), SimError> {
    let n = run.sys.n();
    let mut t = opts.t_start;
    run.summary.t_reached = t;
    run.sys.start_modes(t, y)?;
    let (t0, v0) = run.sys.energies(t, y);
    run.summary.initial_energy = t0 + v0;
    let cols = columns(run.sys);
    run.sink.header(&cols).map_err(SimError::Output)?;
    run.sample(t, y)?;
    if opts.t_end <= t {
        return Ok(());
    }
    let dim = 2 * n + 1;
    let mut stepper = Stepper::new(opts.method, dim, opts.rtol, opts.atol, opts.h_min);
    // a fixed-step method steps by the sample spacing
    stepper.fix_step(opts.dt_out);
    let span = opts.t_end - t;
    stepper.start(&mut Rhs { sys: run.sys }, t, y, span)?;
    let mut k_out = 1u64;
    let next_out = |k: u64| opts.t_start + k as f64 * opts.dt_out;
    let mut ye = vec![0.0; dim];
    let mut g_start = vec![0.0; run.sys.guard_count()];
    let mut stall = StallWatch::new(t, opts.t_end, run.sys.switch_labels().len(), opts.max_steps);
    loop {
        let remaining = opts.t_end - t;
        if remaining <= 1e-14 * t.abs().max(1.0) {
            break;
        }
        let limit = remaining.min(run.sys.step_bound(t, y)?);
        let h = match stepper.step(&mut Rhs { sys: run.sys }, t, y, limit) {
            Ok(h) => h,
            Err(stop) => return Err(stopped(run.sys, stop, opts, y)),
        };
        let t1 = t + h;
        let first = first_event(run.sys, &mut stepper, &mut g_start, (t, y), t1)?;
        stall.accepted(run.sys, t1, stepper.y_new(), opts)?;
        if opts.max_steps.is_some_and(|m| stepper.stats.steps >= m) {
            return Err(SimError::TooManySteps {
                t: t1,
                limit: stepper.stats.steps,
            });
        }
        if opts
            .interrupt
            .as_ref()
            .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
        {
            return Err(SimError::Interrupted { t });
        }
        let t_stop = first.map_or(t1, |(te, _)| te);
        let sample_due = |k: u64| {
            next_out(k) <= t_stop + 1e-12 * t_stop.abs().max(1.0) && next_out(k) <= opts.t_end
        };
        if sample_due(k_out) {
            stepper.prepare_dense(&mut Rhs { sys: run.sys })?;
        }
        while sample_due(k_out) {
            let ts = next_out(k_out).min(opts.t_end);
            stepper.interpolate(ts, &mut ye);
            run.sample(ts, &ye)?;
            k_out += 1;
        }
        match first {
            None => {
                t = t1;
                y.copy_from_slice(stepper.y_new());
                // back onto the constraints: the state moved, so its derivative must
                // be evaluated afresh
                if run.sys.project(t, y) {
                    stepper.reset();
                }
            }
            Some((te, j)) => {
                stepper.interpolate(te, &mut ye);
                if switch_at(run, opts, span, te, &mut ye, j)? == EventKind::Impact {
                    // impacts accumulating (Zeno) advance little by nature
                    stall.restart(te);
                }
                t = te;
                y.copy_from_slice(&ye);
                stepper.reset();
            }
        }
        run.summary.t_reached = t;
        run.summary.stats = stepper.stats;
        run.summary.stats.evaluations = run.sys.evaluations();
    }
    // the end point, when the sample grid did not land on it
    let last_sample = next_out(k_out - 1);
    if (last_sample - opts.t_end).abs() > 1e-12 * opts.t_end.abs().max(1.0) {
        run.sample(opts.t_end, y)?;
    }
    run.summary.t_reached = t;
    run.summary.stats = stepper.stats;
    run.summary.stats.evaluations = run.sys.evaluations();
    Ok(())
}

/// A step that could not be taken, as the run's error at (t, y).
fn stopped(sys: &System, stop: StopReason, opts: &Options, y: &[f64]) -> SimError {
    match stop {
        StopReason::StepSizeTooSmall { t, h } => SimError::StepSizeTooSmall {
            t,
            h,
            state: sys.describe_state(y),
            stiff_solver: opts.method.is_stiff(),
        },
        StopReason::ErrorNotFinite { t } => SimError::NotFinite {
            what: "the error estimate".into(),
            t,
            state: sys.describe_state(y),
        },
        StopReason::Failed(e) => e,
    }
}

/// The earliest guard that changes sign inside (t, t1] of the step just accepted
/// (whose end is [`Stepper::y_new`]), located: its time and index.
fn first_event(
    sys: &mut System,
    stepper: &mut Stepper,
    g_start: &mut [f64],
    (t, y): (f64, &[f64]),
    t1: f64,
) -> Result<Option<(f64, usize)>, SimError> {
    for (j, g) in g_start.iter_mut().enumerate() {
        *g = sys.guard(t, y, j)?;
    }
    let mut first: Option<(f64, usize)> = None;
    let dim = stepper.y_new().len();
    for (j, &g0) in g_start.iter().enumerate() {
        let g1 = sys.guard(t1, stepper.y_new(), j)?;
        if g1 < 0.0 {
            stepper.prepare_dense(&mut Rhs { sys })?;
            let sys = &mut *sys;
            let stepper = &mut *stepper;
            let te = {
                let mut guard = |c: f64, y: &[f64]| sys.guard(c, y, j);
                let mut at = |c: f64, out: &mut [f64]| stepper.interpolate(c, out);
                locate(&mut guard, &mut at, dim, (t, g0.max(0.0)), (t1, g1))?
            };
            if first.is_none_or(|(tf, _)| te < tf) {
                first = Some((te, j));
            }
        }
    }
    Ok(first)
}

/// The event of guard `j` at `te` (state `ye`, which a switch may reset): the
/// mode switched, the event recorded and sampled — where the rates jumped (an
/// impact), with a row just before the jump and one after it.
fn switch_at(
    run: &mut Run,
    opts: &Options,
    span: f64,
    te: f64,
    ye: &mut [f64],
    j: usize,
) -> Result<EventKind, SimError> {
    let n = run.sys.n();
    let before = ye[n..2 * n].to_vec();
    run.fill(te, ye)?;
    let pre = run.row.clone();
    let event: Event = run.sys.switch(te, ye, j)?;
    let kind = event.kind;
    if ye[n..2 * n] != before[..] {
        run.row.clone_from(&pre);
        run.emit()?;
    }
    run.summary.events.push(event);
    run.summary.notes.extend(run.sys.take_notes());
    if run.summary.events.len() > opts.max_events {
        return Err(SimError::TooManyEvents {
            t: te,
            limit: opts.max_events,
        });
    }
    chattering(&run.summary.events, te, span)?;
    run.sample(te, ye)?;
    run.sys.clear_impulses();
    Ok(kind)
}

/// Accepted steps per window of the stall watch.
const STALL_WINDOW: u64 = 2000;

/// A window of steps at whose pace the rest of the run would take more steps than
/// this is a stall (about a minute of work even for the smallest systems).
const STALL_STEPS: f64 = 1e8;

/// Watches for integration that takes steps without getting anywhere (a
/// discontinuous force chattering, a stiff or singular problem), so that it stops
/// within a few thousand steps with a reason instead of running for hours: a
/// window is stalled when, at its pace, the rest of the run would take more than
/// [`STALL_STEPS`] steps. A first
/// stalled window arms it; during the second it counts how often each sign(…) or
/// abs(…) argument changes sign between steps, to name the one that chatters.
struct StallWatch {
    t_end: f64,
    /// The steps a run may take ([`STALL_STEPS`], or `--max-steps`).
    limit: f64,
    /// The longest mean step of any window so far.
    longest_mean_step: f64,
    window_t: f64,
    steps: u64,
    armed: bool,
    signs: Vec<f64>,
    previous: Vec<f64>,
    flips: Vec<u64>,
}

impl StallWatch {
    fn new(t: f64, t_end: f64, switches: usize, max_steps: Option<u64>) -> StallWatch {
        StallWatch {
            t_end,
            limit: max_steps.map_or(STALL_STEPS, |m| m as f64),
            longest_mean_step: 0.0,
            window_t: t,
            steps: 0,
            armed: false,
            signs: vec![0.0; switches],
            previous: vec![0.0; switches],
            flips: vec![0; switches],
        }
    }

    /// Starts a new window at `t` (after an impact: accumulating impacts are
    /// progress, however little time they take).
    fn restart(&mut self, t: f64) {
        self.window_t = t;
        self.steps = 0;
        self.armed = false;
    }

    /// Records an accepted step ending at (t, y).
    fn accepted(
        &mut self,
        sys: &mut System,
        t: f64,
        y: &[f64],
        opts: &Options,
    ) -> Result<(), SimError> {
        self.steps += 1;
        if self.armed && !self.signs.is_empty() {
            sys.switch_signs(t, y, &mut self.signs);
            for ((f, &s), &p) in self.flips.iter_mut().zip(&self.signs).zip(&self.previous) {
                if self.steps > 1 && s != p {
                    *f += 1;
                }
            }
            std::mem::swap(&mut self.signs, &mut self.previous);
        }
        if self.steps < STALL_WINDOW {
            return Ok(());
        }
        let advance = t - self.window_t;
        let mean_step = advance / self.steps as f64;
        self.longest_mean_step = self.longest_mean_step.max(mean_step);
        let stalled = (self.t_end - t) * self.steps as f64 > self.limit * advance;
        if stalled && self.armed {
            let switch = self
                .flips
                .iter()
                .enumerate()
                .max_by_key(|&(_, &f)| f)
                .filter(|&(_, &f)| f >= STALL_WINDOW / 10)
                .map(|(i, _)| sys.switch_labels()[i].clone());
            // steps as long as they have been, nothing chattering: not a
            // stall, a run longer than its step budget
            if switch.is_none() && mean_step >= 1e-3 * self.longest_mean_step {
                return Err(SimError::StepBudget {
                    t,
                    mean_step,
                    needed: (self.t_end - t) / mean_step,
                    limit: self.limit,
                    t_end: self.t_end,
                    stiff_solver: opts.method.is_stiff(),
                });
            }
            return Err(SimError::Stalled {
                t,
                steps: self.steps,
                advance,
                switch,
                stiff_solver: opts.method.is_stiff(),
            });
        }
        self.armed = stalled;
        self.flips.iter_mut().for_each(|f| *f = 0);
        self.window_t = t;
        self.steps = 0;
        Ok(())
    }
}
