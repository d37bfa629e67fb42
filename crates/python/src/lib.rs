//! The native module `lagrange._lagrange` behind the Python package: every
//! function takes a model as its file text and name, reads and derives it in
//! Rust, and returns plain Python data (the package's Python layer wraps it in
//! classes, NumPy arrays and pandas frames). Simulations and sweeps run with the
//! GIL released; Ctrl-C stops them after the current step.

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

create_exception!(
    _lagrange,
    LagrangeError,
    PyException,
    "Base of lagrange's errors."
);
create_exception!(
    _lagrange,
    ModelError,
    LagrangeError,
    "A model file that cannot be read: `.file`, `.line`, `.column`, `.message`, `.hint` and `.report` (what the CLI prints)."
);
create_exception!(
    _lagrange,
    DerivationError,
    LagrangeError,
    "A model whose equations cannot be derived (a budget exhausted, an inconsistent constraint)."
);
create_exception!(
    _lagrange,
    SimulationError,
    LagrangeError,
    "A simulation that stopped early: `.t`, `.state` and the data computed so far in `.partial`."
);

/// A model error as a `ModelError` with its place as attributes.
fn model_error(py: Python<'_>, e: &model::ModelError) -> PyErr {
    let report = format!(
        "{:?}",
        miette::Report::new(model::LoadError::Model(Box::new(e.clone())))
    );
    let err = ModelError::new_err(e.one_line());
    let value = err.value(py);
    let _ = value.setattr("file", e.file.clone());
    let _ = value.setattr("line", e.line);
    let _ = value.setattr("column", e.column);
    let _ = value.setattr("message", e.message.clone());
    let _ = value.setattr("hint", e.hint.clone());
    let _ = value.setattr("report", report);
    err
}

/// A pipeline error as the Python exception for it.
fn pipeline_error(py: Python<'_>, e: pipeline::Error) -> PyErr {
    match e {
        pipeline::Error::Model(m) => model_error(py, &m),
        pipeline::Error::Derive { .. } => DerivationError::new_err(e.to_string()),
        pipeline::Error::Invalid { .. } => PyValueError::new_err(e.to_string()),
        other => LagrangeError::new_err(other.to_string()),
    }
}

/// Reads and derives a model.
fn derived(
    py: Python<'_>,
    text: &str,
    file: &str,
) -> PyResult<(model::ModelFile, mech::Derivation)> {
    let mut f = pipeline::read(file, text).map_err(|e| pipeline_error(py, e))?;
    let d = pipeline::derive(&mut f, &Default::default()).map_err(|e| pipeline_error(py, e))?;
    Ok((f, d))
}

/// `read(text, file)`: the model's names (coordinates, rates, parameters with
/// values, inputs), or `ModelError`.
#[pyfunction]
fn read<'py>(py: Python<'py>, text: &str, file: &str) -> PyResult<Bound<'py, PyDict>> {
    let mut f = model::read_model(file, text).map_err(|e| model_error(py, &e))?;
    let m = &mut f.model;
    let out = PyDict::new(py);
    out.set_item("name", m.name.clone())?;
    out.set_item("states", sweep::state_names(m))?;
    let values = m.parameter_values(&[]);
    let params = PyDict::new(py);
    for p in &m.parameters {
        params.set_item(
            m.cx.symbol(p.symbol).name.clone(),
            values.get(&p.symbol).copied().unwrap_or(f64::NAN),
        )?;
    }
    out.set_item("parameters", params)?;
    let inputs: Vec<String> = m
        .inputs
        .iter()
        .map(|i| m.cx.symbol(i.symbol).name.clone())
        .collect();
    out.set_item("inputs", inputs)?;
    Ok(out)
}

/// `derive(text, file, independent)`: the derivation in every format (the
/// CLI's JSON as a string, text, LaTeX, Markdown, HTML); with `independent` (a list
/// of coordinate names, empty for lagrange's choice) the minimal equations of a
/// constrained model too, as `derive --eliminate` / `--independent` give them.
#[pyfunction]
#[pyo3(signature = (text, file, independent=None))]
fn derive<'py>(
    py: Python<'py>,
    text: &str,
    file: &str,
    independent: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (mut f, mut d) = derived(py, text, file)?;
    if let Some(names) = independent {
        let mut chosen = Vec::new();
        for name in &names {
            let i = f
                .model
                .coordinates
                .iter()
                .position(|c| f.model.cx.symbol(c.symbol).name == *name)
                .ok_or_else(|| PyValueError::new_err(format!("`{name}` is not a coordinate")))?;
            chosen.push(i);
        }
        let chosen = (!chosen.is_empty()).then_some(chosen);
        mech::constraints::eliminate_dependent(&mut f.model, &mut d, chosen.as_deref())
            .map_err(|e| DerivationError::new_err(e.to_string()))?;
    }
    let doc = report::document(&mut f.model, &d);
    formats(py, &mut f.model.cx, &doc)
}

/// A document in every format, by the format's name (`text`, `latex`,
/// `markdown`, `json`, `html`).
fn formats<'py>(
    py: Python<'py>,
    cx: &mut sym::Context,
    doc: &report::Document,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for format in report::FORMATS {
        out.set_item(format.name(), report::render_document(cx, doc, format))?;
    }
    Ok(out)
}

/// `check(text, file, given, samples)`: `lagrange check` in every format
/// (`json` is what `--format json` writes) — Lagrange against Newton–Euler,
/// M's positive definiteness at `samples` states, dimensions, and with
/// `given = (path, text)` a hand derivation step by step.
#[pyfunction]
#[pyo3(signature = (text, file, given=None, samples=32))]
fn check<'py>(
    py: Python<'py>,
    text: &str,
    file: &str,
    given: Option<(String, String)>,
    samples: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let (mut f, d) = derived(py, text, file)?;
    let hand = match given {
        Some((path, hand_text)) => {
            let hand = f
                .read_hand(&path, &hand_text)
                .map_err(|e| model_error(py, &e))?;
            let results = mech::verify::verify(&mut f.model, &d, &hand.steps);
            Some((hand, results))
        }
        None => None,
    };
    let r = mech::check(&mut f.model, &d, &Default::default());
    let definite = if d.frictions.is_empty() {
        let p = sim::definiteness(&mut f.model, &d, samples)
            .map_err(|e| LagrangeError::new_err(e.to_string()))?;
        Some(report::check::Definite {
            positive: p.positive,
            checked: p.checked,
            undefined: p.undefined,
            radius: p.radius,
        })
    } else {
        None
    };
    let derived_dimensions = mech::dimensions::derivation_dimensions(&f.model, &d);
    let doc = report::check::document(&report::check::Checked {
        file: &f,
        report: &r,
        definite,
        derived_dimensions: &derived_dimensions,
        hand: hand.as_ref(),
    });
    formats(py, &mut f.model.cx, &doc)
}

/// Integration options from the keyword arguments, checked as the CLI checks them.
fn options(
    py: Python<'_>,
    t_end: f64,
    dt_out: f64,
    rtol: f64,
    atol: f64,
    method: &str,
) -> PyResult<sim::Options> {
    pipeline::Integration {
        t_end,
        dt_out,
        rtol,
        atol,
        method: method.to_string(),
    }
    .options()
    .map_err(|e| pipeline_error(py, e))
}

/// Runs `work` on a thread of its own with the GIL released, checking for
/// Ctrl-C every 50 ms; on one, sets the interrupt flag, waits for the run to
/// stop and raises `KeyboardInterrupt`.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    flag: Arc<AtomicBool>,
    work: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    let (tx, rx) = std::sync::mpsc::channel();
    let handle = std::thread::spawn(move || {
        let _ = tx.send(work());
    });
    let mut rx = rx;
    loop {
        // the receiver moves into the GIL-free closure and back out
        let (got, back) = py.detach(move || {
            let got = rx.recv_timeout(std::time::Duration::from_millis(50));
            (got, rx)
        });
        rx = back;
        match got {
            Ok(v) => {
                let _ = handle.join();
                return Ok(v);
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(LagrangeError::new_err(
                    "the run's thread ended without a result",
                ));
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
        }
        if let Err(e) = py.check_signals() {
            flag.store(true, Ordering::Relaxed);
            let _ = py.detach(|| handle.join());
            return Err(if e.is_instance_of::<PyKeyboardInterrupt>(py) {
                e
            } else {
                PyKeyboardInterrupt::new_err("interrupted")
            });
        }
    }
}

/// What a simulation run sends back from its thread.
struct Simulated {
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
    error: Option<(String, f64, Vec<f64>)>,
    summary: (u64, u64, u64, f64, f64),
}

/// `simulate(text, file, t_end, dt_out, rtol, atol, method, set, init, inputs)`:
/// `(columns, rows, summary)`; raises `SimulationError` (with `.t`, `.state` and
/// `.partial = (columns, rows)`) when the run stops early.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (text, file, t_end, dt_out, rtol, atol, method, set, init, inputs))]
fn simulate<'py>(
    py: Python<'py>,
    text: &str,
    file: &str,
    t_end: f64,
    dt_out: f64,
    rtol: f64,
    atol: f64,
    method: &str,
    set: Vec<(String, f64)>,
    init: Vec<(String, f64)>,
    inputs: Vec<(String, String)>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut opts = options(py, t_end, dt_out, rtol, atol, method)?;
    let flag = Arc::new(AtomicBool::new(false));
    opts.interrupt = Some(flag.clone());
    let (text, file) = (text.to_string(), file.to_string());
    let result = interruptible(py, flag, move || -> Result<Simulated, pipeline::Error> {
        // the road `lagrange simulate` takes: the same checks, the same system
        let mut f = pipeline::read(&file, &text)?;
        let request = pipeline::Request {
            values: pipeline::Values { set, init, inputs },
            ..Default::default()
        };
        let mut sys = pipeline::system(&mut f, &request)?.system;
        let mut sink = sim::VecSink::default();
        let n = f.model.coordinates.len();
        let (summary, error) = match sim::simulate(&mut sys, &opts, &mut sink) {
            Ok(s) => (s, None),
            Err(failure) => {
                let t = failure.summary.t_reached;
                let state = sink
                    .rows
                    .last()
                    .map(|r| r[1..1 + 2 * n].to_vec())
                    .unwrap_or_default();
                let s = failure.summary.clone();
                (s, Some((failure.error.to_string(), t, state)))
            }
        };
        Ok(Simulated {
            columns: sink.columns,
            rows: sink.rows,
            error,
            summary: (
                summary.stats.steps,
                summary.stats.rejected,
                summary.stats.evaluations,
                summary.max_energy_balance_error,
                summary.t_reached,
            ),
        })
    })?
    .map_err(|e| pipeline_error(py, e))?;
    let out = PyDict::new(py);
    out.set_item("columns", result.columns.clone())?;
    out.set_item("rows", result.rows.clone())?;
    let (steps, rejected, evaluations, energy, t_reached) = result.summary;
    let summary = PyDict::new(py);
    summary.set_item("steps", steps)?;
    summary.set_item("rejected", rejected)?;
    summary.set_item("evaluations", evaluations)?;
    summary.set_item("max_energy_balance_error", energy)?;
    summary.set_item("t_reached", t_reached)?;
    out.set_item("summary", summary)?;
    if let Some((message, t, state)) = result.error {
        let err = SimulationError::new_err(message);
        let v = err.value(py);
        v.setattr("t", t)?;
        v.setattr("state", state)?;
        v.setattr("partial", out)?;
        return Err(err);
    }
    Ok(out)
}

/// `sweep_runs(text, file, runs, swept, t_end, dt_out, rtol, atol, method)`: one
/// dict per run (in order) with `assignments`, `error`, `t_reached`,
/// `final_state`, `maxima`, `energy_error`, `events`, `steps`; in parallel on
/// every core, the model compiled once with the parameters among `swept` free.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn sweep_runs<'py>(
    py: Python<'py>,
    text: &str,
    file: &str,
    runs: Vec<Vec<(String, f64)>>,
    swept: Vec<String>,
    t_end: f64,
    dt_out: f64,
    rtol: f64,
    atol: f64,
    method: &str,
) -> PyResult<Bound<'py, PyList>> {
    let mut opts = options(py, t_end, dt_out, rtol, atol, method)?;
    // the grid's axes from the runs (each run assigns the same names)
    let mut names = swept;
    for n in sweep::Runs::names(&runs) {
        if !names.contains(&n) {
            names.push(n);
        }
    }
    let mut f = pipeline::read(file, text).map_err(|e| pipeline_error(py, e))?;
    let free: Vec<String> = names
        .iter()
        .filter(|n| {
            f.model
                .parameters
                .iter()
                .any(|p| f.model.cx.symbol(p.symbol).name == **n)
        })
        .cloned()
        .collect();
    let request = pipeline::Request {
        free,
        ..Default::default()
    };
    let compiled = pipeline::system(&mut f, &request)
        .map_err(|e| pipeline_error(py, e))?
        .system
        .compiled()
        .clone();
    if let Some(e) = sweep::unknown_name(&compiled, &runs) {
        return Err(PyValueError::new_err(e));
    }
    let flag = Arc::new(AtomicBool::new(false));
    opts.interrupt = Some(flag.clone());
    let outcomes = interruptible(py, flag, move || {
        sweep::run(&compiled, &runs, &opts, &|_| {})
    })?;
    let out = PyList::empty(py);
    for o in outcomes {
        let x = PyDict::new(py);
        x.set_item("assignments", o.assignments)?;
        x.set_item("error", o.error)?;
        x.set_item("t_reached", o.t_reached)?;
        x.set_item("final_state", o.final_state)?;
        x.set_item("maxima", o.maxima)?;
        x.set_item("energy_error", o.energy_error)?;
        x.set_item("events", o.events)?;
        x.set_item("steps", o.steps)?;
        out.append(x)?;
    }
    Ok(out)
}

/// `codegen(text, file, lang)`: `{file name: text}` of the generated module.
#[pyfunction]
#[pyo3(name = "codegen")]
fn generate_code<'py>(
    py: Python<'py>,
    text: &str,
    file: &str,
    lang: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let language = ::codegen::Language::from_name(lang).ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown language `{lang}`: use c, rust, python, julia or matlab"
        ))
    })?;
    let (mut f, d) = derived(py, text, file)?;
    let files = ::codegen::generate(&mut f.model, &d, language)
        .map_err(|e| LagrangeError::new_err(e.to_string()))?;
    let out = PyDict::new(py);
    for file in files {
        out.set_item(file.name, file.text)?;
    }
    Ok(out)
}

/// The parameter values (the model's, with `set` overriding) and the point at
/// rest at q = 0 with the inputs held at `inputs` (constants), as the CLI's
/// `--set` and `--input` give them.
fn values_and_point(
    py: Python<'_>,
    f: &mut model::ModelFile,
    set: &[(String, f64)],
    inputs: &[(String, String)],
) -> PyResult<(std::collections::HashMap<sym::SymId, f64>, analysis::Point)> {
    let mut overrides = Vec::new();
    for (k, v) in set {
        let p = f
            .model
            .parameters
            .iter()
            .find(|p| f.model.cx.symbol(p.symbol).name == *k)
            .ok_or_else(|| {
                PyValueError::new_err(format!("`{k}` is not a parameter of the model"))
            })?;
        if !v.is_finite() {
            return Err(PyValueError::new_err(format!(
                "set: `{k}` = {v}: a parameter's value must be a finite number"
            )));
        }
        overrides.push((p.symbol, f.model.in_si(p.symbol, *v)));
    }
    let values = f.model.parameter_values(&overrides);
    if let Some(broken) = f.model.broken_rule(&values) {
        return Err(model_error(py, &f.rule_error(&broken, "given in set=")));
    }
    let n = f.model.coordinates.len();
    let zero = f.model.cx.zero();
    let mut point = analysis::Point::at_rest(&mut f.model, vec![zero; n]);
    for (k, v) in inputs {
        let e = f.input_definition(k, v).map_err(PyValueError::new_err)?;
        let i = f
            .model
            .inputs
            .iter()
            .position(|i| f.model.cx.symbol(i.symbol).name == *k)
            .ok_or_else(|| PyValueError::new_err(format!("`{k}` is not an input")))?;
        point.u[i] = e;
    }
    Ok((values, point))
}

/// `linearize(text, file, about, set, inputs, outputs)`: `lagrange
/// linearize` in every format (`json` is what `--format json` writes; about: `[(coordinate or rate, value)]`;
/// empty: the equilibrium nearest the initial configuration).
#[pyfunction]
fn linearize<'py>(
    py: Python<'py>,
    text: &str,
    file: &str,
    about: Vec<(String, String)>,
    set: Vec<(String, f64)>,
    inputs: Vec<(String, String)>,
    outputs: Vec<(String, String)>,
) -> PyResult<Bound<'py, PyDict>> {
    let (mut f, d) = derived(py, text, file)?;
    let fail = |e: analysis::AnalysisError| LagrangeError::new_err(e.to_string());
    analysis::linearizable(&d).map_err(fail)?;
    let (values, mut point) = values_and_point(py, &mut f, &set, &inputs)?;
    if about.is_empty() {
        let options = analysis::Options {
            ranges: Vec::new(),
            starts: 0,
        };
        let eq = analysis::equilibria(&mut f.model, &d, &point, &values, &options).map_err(fail)?;
        let e = eq.first().ok_or_else(|| {
            LagrangeError::new_err("no equilibrium near the initial configuration: give `about`")
        })?;
        point.q = e.exact.clone();
    }
    for (k, v) in &about {
        let (i, rate, e) = f
            .state_value(k, v)
            .map_err(|e| PyValueError::new_err(format!("about: {e}")))?;
        if rate {
            point.qd[i] = e;
        } else {
            point.q[i] = e;
        }
    }
    let mut outs = Vec::new();
    for (name, expr) in &outputs {
        let e = f
            .motion_expression(&format!("output {name}"), expr)
            .map_err(PyValueError::new_err)?;
        outs.push((name.clone(), e));
    }
    let lin = analysis::linearize(&mut f.model, &d, &point, &outs, &values).map_err(fail)?;
    let modes = analysis::modes(&lin);
    let doc = analysis::linearization_document(&mut f.model, &lin, &modes);
    formats(py, &mut f.model.cx, &doc)
}

/// `equilibria(text, file, set, inputs, starts)`: `lagrange equilibria` in
/// every format (`json` is what `--format json` writes).
#[pyfunction]
fn equilibria<'py>(
    py: Python<'py>,
    text: &str,
    file: &str,
    set: Vec<(String, f64)>,
    inputs: Vec<(String, String)>,
    starts: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let (mut f, d) = derived(py, text, file)?;
    let fail = |e: analysis::AnalysisError| LagrangeError::new_err(e.to_string());
    analysis::linearizable(&d).map_err(fail)?;
    let (values, point) = values_and_point(py, &mut f, &set, &inputs)?;
    let options = analysis::Options {
        ranges: Vec::new(),
        starts,
    };
    let found = analysis::equilibria(&mut f.model, &d, &point, &values, &options).map_err(fail)?;
    let doc = analysis::equilibria_document(&mut f.model, &found);
    formats(py, &mut f.model.cx, &doc)
}

/// `fmu(text, file, path, cc)`: builds the FMU `lagrange fmu` builds, at `path`.
#[pyfunction]
fn fmu(py: Python<'_>, text: &str, file: &str, path: &str, cc: &str) -> PyResult<usize> {
    let fail = |e: &dyn std::fmt::Display| LagrangeError::new_err(e.to_string());
    // the CLI's checks (never the model, a hard link to it included; never a
    // directory; never into a missing one), before any work
    let out = std::path::Path::new(path);
    ::codegen::check_fmu_path(std::path::Path::new(file), "path", out).map_err(|e| fail(&e))?;
    let (mut f, d) = derived(py, text, file)?;
    let sys = ::codegen::system(&mut f.model, &d).map_err(|e| fail(&e))?;
    let work = tempfile::tempdir().map_err(|e| fail(&e))?;
    let bytes = ::codegen::build_fmu(&sys, cc, work.path(), None).map_err(|e| fail(&e))?;
    // whole or not at all, through a temporary file renamed over `path`
    ::codegen::replace_file(out, &bytes).map_err(|e| fail(&e))?;
    Ok(bytes.len())
}

/// `example_chain(links)`: the model file `lagrange example chain --links N` writes.
#[pyfunction]
fn example_chain(links: usize) -> PyResult<String> {
    if links == 0 {
        return Err(PyValueError::new_err("links must be at least 1"));
    }
    Ok(model::generate::chain(links))
}

/// The native module.
#[pymodule]
fn _lagrange(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("LagrangeError", m.py().get_type::<LagrangeError>())?;
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add("DerivationError", m.py().get_type::<DerivationError>())?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(derive, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_runs, m)?)?;
    m.add_function(wrap_pyfunction!(generate_code, m)?)?;
    m.add_function(wrap_pyfunction!(linearize, m)?)?;
    m.add_function(wrap_pyfunction!(equilibria, m)?)?;
    m.add_function(wrap_pyfunction!(fmu, m)?)?;
    m.add_function(wrap_pyfunction!(example_chain, m)?)?;
    Ok(())
}
