//! # sweep — one model simulated over many parameter values and initial states
//!
//! A sweep is a grid of runs, each a set of assignments (`k = 60`, `theta = 0.3`:
//! parameters, coordinates or rates), simulated with the same options in
//! parallel on every core (rayon). The model is compiled once, with the swept
//! parameters as program inputs, and every thread runs that one compiled system
//! through a workspace of its own. Every run gives one [`Outcome`]: the final
//! state, each state's largest magnitude, the energy balance error, the events —
//! or the error that stopped it, with what it had reached. A failed run is a
//! row like any other; a sweep is never lost to one. Outcomes are handed over
//! in the grid's order as soon as they and all before them are done, so that a
//! long sweep's rows can be written as it goes.
//!
//! ```
//! let mut f = pipeline::read("spring.lag", "parameter k = 4\ncoordinate x = 1\nparticle p mass 1 at (x, 0)\nspring stiffness k on x\n").unwrap();
//! let grid = sweep::Grid::new(vec![sweep::Axis::parse("k=1,4,9").unwrap()]).unwrap();
//! let request = pipeline::Request { free: grid.parameters(&f.model), ..Default::default() };
//! let built = pipeline::system(&mut f, &request).unwrap();
//! let opts = sim::Options { t_end: std::f64::consts::PI, ..Default::default() };
//! let outcomes = sweep::run(built.system.compiled(), &grid, &opts, &|_| {});
//! // x = cos(√k t): at t = π, cos(π) = −1, cos(2π) = 1, cos(3π) = −1
//! for (o, want) in outcomes.iter().zip([-1.0, 1.0, -1.0]) {
//!     assert!((o.final_state[0] - want).abs() < 1e-6);
//! }
//! ```

mod grid;

pub use grid::{Axis, Grid, GridError, Runs, MAX_RUNS};

use rayon::prelude::*;
use sim::{CompiledSystem, Options, Sink};
use std::sync::Arc;

/// What one run gave.
#[derive(Clone, Debug, Default)]
pub struct Outcome {
    /// The run's assignments.
    pub assignments: Vec<(String, f64)>,
    /// Why it stopped early, if it did.
    pub error: Option<String>,
    /// Time reached.
    pub t_reached: f64,
    /// The state (q, q̇) at the last sample.
    pub final_state: Vec<f64>,
    /// The largest |value| of each state component over the samples.
    pub maxima: Vec<f64>,
    /// max |E − E(0) − W_nc| over the samples.
    pub energy_error: f64,
    /// Events (friction switches).
    pub events: usize,
    /// Accepted integration steps.
    pub steps: u64,
}

/// The names of the state columns (q, then q̇) of a model.
pub fn state_names(model: &mech::Model) -> Vec<String> {
    let mut v: Vec<String> = model
        .coordinates
        .iter()
        .map(|c| model.cx.symbol(c.symbol).name.clone())
        .collect();
    v.extend(
        model
            .coordinates
            .iter()
            .map(|c| model.cx.symbol(c.velocity).name.clone()),
    );
    v
}

/// Keeps the last sample's state and the running maxima.
struct Extremes {
    n: usize,
    last: Vec<f64>,
    maxima: Vec<f64>,
}

impl Sink for Extremes {
    fn header(&mut self, _: &[String]) -> Result<(), String> {
        Ok(())
    }
    fn row(&mut self, values: &[f64]) -> Result<(), String> {
        let state = &values[1..1 + 2 * self.n];
        self.last.copy_from_slice(state);
        for (m, v) in self.maxima.iter_mut().zip(state) {
            *m = m.max(v.abs());
        }
        Ok(())
    }
}

/// The first name of `grid` that a run of `compiled` cannot assign (neither a
/// free parameter nor a coordinate or rate), with the message to show.
///
/// ```
/// let mut f = pipeline::read("m.lag", "parameter k = 4\ncoordinate x = 1\nparticle p mass 1 at (x, 0)\nspring stiffness k on x").unwrap();
/// let grid = sweep::Grid::new(vec![sweep::Axis::parse("kk=1,2").unwrap()]).unwrap();
/// let built = pipeline::system(&mut f, &Default::default()).unwrap();
/// let e = sweep::unknown_name(built.system.compiled(), &grid).unwrap();
/// assert!(e.contains("`kk` is neither a parameter"), "{e}");
/// ```
pub fn unknown_name(compiled: &CompiledSystem, grid: &dyn Runs) -> Option<String> {
    grid.names()
        .into_iter()
        .find(|n| !compiled.assignable(n))
        .map(|n| format!("`{n}` is neither a parameter nor a coordinate or rate of the model"))
}

/// One run of the shared compiled system.
pub fn run_one(
    compiled: &Arc<CompiledSystem>,
    assignments: Vec<(String, f64)>,
    opts: &Options,
) -> Outcome {
    let n = compiled.n();
    let mut outcome = Outcome {
        assignments,
        final_state: vec![f64::NAN; 2 * n],
        maxima: vec![0.0; 2 * n],
        ..Default::default()
    };
    let mut sys = match sim::System::from_compiled(compiled.clone(), &outcome.assignments) {
        Ok(s) => s,
        Err(e) => {
            outcome.error = Some(e.to_string());
            outcome.t_reached = opts.t_start;
            outcome.maxima.fill(f64::NAN);
            return outcome;
        }
    };
    let mut sink = Extremes {
        n,
        last: vec![f64::NAN; 2 * n],
        maxima: vec![0.0; 2 * n],
    };
    let summary = match sim::simulate(&mut sys, opts, &mut sink) {
        Ok(s) => s,
        Err(failure) => {
            outcome.error = Some(format!(
                "at t = {}: {}",
                failure.summary.t_reached, failure.error
            ));
            failure.summary
        }
    };
    outcome.t_reached = summary.t_reached;
    outcome.final_state = sink.last;
    outcome.maxima = sink.maxima;
    outcome.energy_error = summary.max_energy_balance_error;
    outcome.events = summary.events.len();
    outcome.steps = summary.stats.steps;
    outcome
}

/// Simulates every run of `grid` (a [`Grid`], or a list of assignments) in
/// parallel on `compiled` and returns their outcomes in order; `progress` is
/// called with the number of runs finished so far.
pub fn run(
    compiled: &Arc<CompiledSystem>,
    grid: &dyn Runs,
    opts: &Options,
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<Outcome> {
    let mut outcomes = Vec::with_capacity(grid.len());
    stream(compiled, grid, opts, progress, &mut |o| {
        outcomes.push(o);
        Ok(())
    })
    .unwrap_or_else(|e: std::convert::Infallible| match e {});
    outcomes
}

/// Like [`run`], handing each outcome to `each` in the grid's order as soon as
/// it and every run before it are done (so that rows can be written as the sweep
/// goes, and an interrupted sweep keeps what it finished). The first error of
/// `each` stops the sweep.
pub fn stream<E: Send>(
    compiled: &Arc<CompiledSystem>,
    grid: &dyn Runs,
    opts: &Options,
    progress: &(dyn Fn(usize) + Sync),
    each: &mut dyn FnMut(Outcome) -> Result<(), E>,
) -> Result<(), E> {
    let (tx, rx) = std::sync::mpsc::channel::<(usize, Outcome)>();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let stop = std::sync::atomic::AtomicBool::new(false);
    let total = grid.len();
    std::thread::scope(|scope| {
        let done = &done;
        let stop = &stop;
        scope.spawn(move || {
            (0..total).into_par_iter().for_each_with(tx, |tx, k| {
                if stop.load(std::sync::atomic::Ordering::Relaxed)
                    || opts
                        .interrupt
                        .as_ref()
                        .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
                {
                    return;
                }
                let outcome = run_one(compiled, grid.assignments(k), opts);
                let _ = tx.send((k, outcome));
                let finished = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(finished);
            });
        });
        // the outcomes in order: a run that finishes early waits for those before it
        let mut pending = std::collections::BTreeMap::new();
        let mut next = 0usize;
        for (k, o) in rx {
            pending.insert(k, o);
            while let Some(o) = pending.remove(&next) {
                next += 1;
                if let Err(e) = each(o) {
                    stop.store(true, std::sync::atomic::Ordering::Relaxed);
                    return Err(e);
                }
            }
        }
        Ok(())
    })
}

/// The CSV header of a sweep's outcomes: the assignments' columns, then
/// `status`, `t_reached`, `final_<state>` and `max_<state>` for every state
/// component, `energy_error`, `events`, `steps`.
pub fn csv_header(assigned: &[String], states: &[String]) -> String {
    let mut header: Vec<String> = assigned.to_vec();
    header.extend(["status".into(), "t_reached".into()]);
    header.extend(states.iter().map(|x| format!("final_{x}")));
    header.extend(states.iter().map(|x| format!("max_{x}")));
    header.extend(["energy_error".into(), "events".into(), "steps".into()]);
    let mut s = header.join(",");
    s.push('\n');
    s
}

/// One outcome as a CSV row: `status` is `ok` or the error in quotes.
pub fn csv_row(o: &Outcome, assigned: &[String]) -> String {
    let mut row: Vec<String> = assigned
        .iter()
        .map(|a| {
            o.assignments
                .iter()
                .find(|(n, _)| n == a)
                .map_or(String::new(), |(_, v)| format!("{v:?}"))
        })
        .collect();
    row.push(match &o.error {
        None => "ok".into(),
        Some(e) => format!("\"{}\"", e.replace('"', "\"\"").replace('\n', " ")),
    });
    row.push(format!("{:?}", o.t_reached));
    row.extend(o.final_state.iter().map(|v| format!("{v:?}")));
    row.extend(o.maxima.iter().map(|v| format!("{v:?}")));
    row.push(format!("{:?}", o.energy_error));
    row.push(o.events.to_string());
    row.push(o.steps.to_string());
    let mut s = row.join(",");
    s.push('\n');
    s
}

/// The outcomes as CSV ([`csv_header`] and a [`csv_row`] each).
pub fn to_csv(outcomes: &[Outcome], assigned: &[String], states: &[String]) -> String {
    let mut s = csv_header(assigned, states);
    for o in outcomes {
        s.push_str(&csv_row(o, assigned));
    }
    s
}

/// The worker threads a sweep runs on (rayon's pool: `RAYON_NUM_THREADS` if
/// set, else every core).
pub fn threads() -> usize {
    rayon::current_num_threads()
}
