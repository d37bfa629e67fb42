//! # sweep — one model simulated over many parameter values and initial states
//!
//! A sweep is a list of runs, each a set of assignments (`k = 60`, `theta = 0.3`:
//! parameters, coordinates or rates), simulated with the same options in
//! parallel on every core (rayon; no interpreter per run). Every run gives one
//! [`Outcome`]: the final state, each state's largest magnitude, the energy
//! balance error, the friction events — or the error that stopped it, with
//! what it had reached. A failed run is a row like any other; a sweep is never
//! lost to one.
//!
//! ```
//! let text = "parameter k = 4\ncoordinate x = 1\nparticle p mass 1 at (x, 0)\nspring stiffness k on x\n";
//! let build = || {
//!     let mut f = model::read_model("spring.lag", text).map_err(|e| e.to_string())?;
//!     let d = mech::derive(&mut f.model).map_err(|e| e.to_string())?;
//!     Ok((f.model, d))
//! };
//! let axes = vec![sweep::Axis::parse("k=1,4,9").unwrap()];
//! let runs = sweep::grid(&axes);
//! let opts = sim::Options { t_end: std::f64::consts::PI, ..Default::default() };
//! let outcomes = sweep::run(&build, &runs, &opts, &|_| {}).unwrap();
//! // x = cos(√k t): at t = π, cos(π) = −1, cos(2π) = 1, cos(3π) = −1
//! for (o, want) in outcomes.iter().zip([-1.0, 1.0, -1.0]) {
//!     assert!((o.final_state[0] - want).abs() < 1e-6);
//! }
//! ```

use mech::{Derivation, Model};
use rayon::prelude::*;
use sim::{Options, Settings, Sink};

/// One swept quantity and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// A parameter, coordinate or rate name.
    pub name: String,
    /// Its values, in order.
    pub values: Vec<f64>,
}

impl Axis {
    /// `name=lo:hi:step` (from lo to hi inclusive, in steps), `name=lo:hi/n` (n
    /// values evenly spaced, ends included) or `name=v1,v2,…`.
    ///
    /// ```
    /// let a = sweep::Axis::parse("k=10:30:10").unwrap();
    /// assert_eq!(a.values, vec![10.0, 20.0, 30.0]);
    /// assert_eq!(sweep::Axis::parse("c=0:1/5").unwrap().values, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    /// assert_eq!(sweep::Axis::parse("m=1,2").unwrap().values, vec![1.0, 2.0]);
    /// assert!(sweep::Axis::parse("k=1:2:0").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Axis, String> {
        let (name, spec) = text.split_once('=').ok_or_else(|| {
            format!("`{text}`: write NAME=LOW:HIGH:STEP, NAME=LOW:HIGH/COUNT or NAME=V1,V2,…")
        })?;
        let name = name.trim().to_string();
        let number = |s: &str| -> Result<f64, String> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("`{text}`: `{}` is not a finite number", s.trim()))
        };
        let values = if let Some((lo, rest)) = spec.split_once(':') {
            let lo = number(lo)?;
            if let Some((hi, count)) = rest.split_once('/') {
                let hi = number(hi)?;
                let count: usize =
                    count
                        .trim()
                        .parse()
                        .ok()
                        .filter(|&c| c >= 2)
                        .ok_or_else(|| {
                            format!("`{text}`: the count after `/` is a whole number ≥ 2")
                        })?;
                (0..count)
                    .map(|i| lo + (hi - lo) * i as f64 / (count - 1) as f64)
                    .collect()
            } else {
                let (hi, step) = rest.split_once(':').ok_or_else(|| {
                    format!("`{text}`: a range is LOW:HIGH:STEP or LOW:HIGH/COUNT")
                })?;
                let (hi, step) = (number(hi)?, number(step)?);
                if step <= 0.0 || hi < lo {
                    return Err(format!(
                        "`{text}`: the step must be positive and HIGH at least LOW"
                    ));
                }
                let count = ((hi - lo) / step * (1.0 + 1e-12)).floor() as usize + 1;
                if count > 10_000_000 {
                    return Err(format!("`{text}`: {count} values are too many"));
                }
                (0..count).map(|i| lo + step * i as f64).collect()
            }
        } else {
            spec.split(',').map(number).collect::<Result<Vec<_>, _>>()?
        };
        if name.is_empty() {
            return Err(format!("`{text}`: the name is missing"));
        }
        Ok(Axis { name, values })
    }
}

/// Every combination of the axes' values (the last axis varying fastest).
pub fn grid(axes: &[Axis]) -> Vec<Vec<(String, f64)>> {
    let mut runs: Vec<Vec<(String, f64)>> = vec![Vec::new()];
    for a in axes {
        runs = runs
            .into_iter()
            .flat_map(|r| {
                a.values.iter().map(move |&v| {
                    let mut r = r.clone();
                    r.push((a.name.clone(), v));
                    r
                })
            })
            .collect();
    }
    runs
}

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
    /// Friction events.
    pub events: usize,
    /// Accepted integration steps.
    pub steps: u64,
}

/// The names of the state columns (q, then q̇) of a model.
pub fn state_names(model: &Model) -> Vec<String> {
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

/// A fresh model and its derivation, for a worker to compile runs from.
pub type Build<'a> = dyn Fn() -> Result<(Model, Derivation), String> + Sync + 'a;

/// Nodes a worker's context may grow by (every run's compilation adds its
/// substituted expressions) before the worker builds a fresh model.
const REBUILD_AFTER_NODES: usize = 2_000_000;

/// One run on a worker's model.
fn run_one(
    model: &mut Model,
    d: &Derivation,
    assignments: &[(String, f64)],
    opts: &Options,
) -> Outcome {
    let n = model.coordinates.len();
    let names = state_names(model);
    let mut settings = Settings::default();
    for (name, v) in assignments {
        if names.contains(name) {
            settings.initial.push((name.clone(), *v));
        } else {
            settings.parameters.push((name.clone(), *v));
        }
    }
    let mut outcome = Outcome {
        assignments: assignments.to_vec(),
        final_state: vec![f64::NAN; 2 * n],
        maxima: vec![0.0; 2 * n],
        ..Default::default()
    };
    let mut sys = match sim::System::compile(model, d, &settings) {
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

/// Simulates every run in parallel and returns their outcomes in the runs'
/// order; `progress` is called with the number of runs finished so far. Fails
/// only when `build` does (then nothing could run).
pub fn run(
    build: &Build,
    runs: &[Vec<(String, f64)>],
    opts: &Options,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<Outcome>, String> {
    // every worker checks the model once up front, so that a bad model is one error
    let (model, _) = build()?;
    let known = state_names(&model);
    let params: Vec<String> = model
        .parameters
        .iter()
        .map(|p| model.cx.symbol(p.symbol).name.clone())
        .collect();
    for r in runs {
        for (name, _) in r {
            if !known.contains(name) && !params.contains(name) {
                return Err(format!(
                    "`{name}` is neither a parameter nor a coordinate or rate of the model"
                ));
            }
        }
    }
    drop(model);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let outcomes = runs
        .par_iter()
        .map_init(
            || build().map(|(m, d)| (m.cx.node_count(), m, d)),
            |worker, r| {
                let outcome = match worker {
                    Ok((base, model, d)) => {
                        if model.cx.node_count() > *base + REBUILD_AFTER_NODES {
                            if let Ok(fresh) = build() {
                                *base = fresh.0.cx.node_count();
                                (*model, *d) = (fresh.0, fresh.1);
                            }
                        }
                        run_one(model, d, r, opts)
                    }
                    Err(e) => Outcome {
                        assignments: r.clone(),
                        error: Some(e.clone()),
                        ..Default::default()
                    },
                };
                let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(k);
                outcome
            },
        )
        .collect();
    Ok(outcomes)
}

/// The outcomes as CSV: the assignments' columns, then `status` (`ok` or the
/// error in quotes), `t_reached`, `final_<state>` and `max_<state>` for every
/// state component, `energy_error`, `events`, `steps`.
pub fn to_csv(outcomes: &[Outcome], assigned: &[String], states: &[String]) -> String {
    let mut s = String::new();
    let mut header: Vec<String> = assigned.to_vec();
    header.extend(["status".into(), "t_reached".into()]);
    header.extend(states.iter().map(|x| format!("final_{x}")));
    header.extend(states.iter().map(|x| format!("max_{x}")));
    header.extend(["energy_error".into(), "events".into(), "steps".into()]);
    s.push_str(&header.join(","));
    s.push('\n');
    for o in outcomes {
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
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}
