//! The native module `lagrange._lagrange` behind the Python package: every
//! function takes a model as its file text and name, goes the road the command
//! line goes (`pipeline`: the same reading, checks, derivation budget,
//! right-hand side and operating points), and returns plain Python data (the
//! package's Python layer wraps it in classes, NumPy arrays and pandas frames).
//! All the work runs on a thread of its own with the GIL released; Ctrl-C sets
//! the work's interrupt flag — a derivation, a compiler run, a simulation or a
//! sweep stops, nothing half-written is left — and raises `KeyboardInterrupt`.

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyMemoryError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::collections::BTreeMap;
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

/// What stopped the work on its thread, turned into a Python exception once
/// the GIL is held again.
enum Failure {
    /// The pipeline's own error.
    Pipeline(pipeline::Error),
    /// A bad value given by the caller (`ValueError`).
    Value(String),
    /// Memory for the results could not be had (`MemoryError`).
    Memory(String),
    /// Anything else (`LagrangeError`).
    Other(String),
}

impl From<pipeline::Error> for Failure {
    fn from(e: pipeline::Error) -> Failure {
        Failure::Pipeline(e)
    }
}

impl From<model::ModelError> for Failure {
    fn from(e: model::ModelError) -> Failure {
        Failure::Pipeline(pipeline::Error::Model(Box::new(e)))
    }
}

/// Any displayable error as a [`Failure::Other`].
fn other(e: impl std::fmt::Display) -> Failure {
    Failure::Other(e.to_string())
}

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

/// The Python exception for a failure.
fn raise(py: Python<'_>, failure: Failure) -> PyErr {
    match failure {
        Failure::Pipeline(pipeline::Error::Model(m)) => model_error(py, &m),
        Failure::Pipeline(e @ pipeline::Error::Derive { .. }) => {
            DerivationError::new_err(e.to_string())
        }
        Failure::Pipeline(e @ pipeline::Error::Invalid { .. }) => {
            PyValueError::new_err(e.to_string())
        }
        Failure::Pipeline(pipeline::Error::Interrupted) => {
            PyKeyboardInterrupt::new_err("interrupted")
        }
        Failure::Pipeline(e) => LagrangeError::new_err(e.to_string()),
        Failure::Value(m) => PyValueError::new_err(m),
        Failure::Memory(m) => PyMemoryError::new_err(m),
        Failure::Other(m) => LagrangeError::new_err(m),
    }
}

/// Runs `work` on a thread of its own with the GIL released, checking for
/// Ctrl-C every 50 ms; on one, sets the flag `work` was given, waits for it to
/// stop and raises `KeyboardInterrupt`.
fn off_gil<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce(Arc<AtomicBool>) -> Result<T, Failure> + Send + 'static,
) -> PyResult<T> {
    let flag = Arc::new(AtomicBool::new(false));
    let (tx, rx) = std::sync::mpsc::channel();
    let handle = {
        let flag = flag.clone();
        std::thread::spawn(move || {
            let _ = tx.send(work(flag));
        })
    };
    let mut rx = rx;
    loop {
        // the receiver moves into the GIL-free closure and back out
        let (got, back) = py.detach(move || {
            let got = rx.recv_timeout(std::time::Duration::from_millis(50));
            (got, rx)
        });
        rx = back;
        match got {
            Ok(result) => {
                let _ = handle.join();
                return result.map_err(|f| raise(py, f));
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(LagrangeError::new_err(
                    "the work's thread ended without a result",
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

/// The budget of symbolic work, stopped by `flag`.
fn budget(flag: &Arc<AtomicBool>) -> pipeline::Budget {
    pipeline::Budget {
        interrupt: Some(flag.clone()),
        ..Default::default()
    }
}

/// Reads and derives a model, stopped by `flag`.
fn derived(
    text: &str,
    file: &str,
    flag: &Arc<AtomicBool>,
) -> Result<(model::ModelFile, mech::Derivation), Failure> {
    let mut f = pipeline::read(file, text)?;
    let d = pipeline::derive(&mut f, &budget(flag))?;
    Ok((f, d))
}

/// A document in every format, by the format's name (`text`, `latex`,
/// `markdown`, `json`, `html`).
fn formats(cx: &mut sym::Context, doc: &report::Document) -> BTreeMap<String, String> {
    report::FORMATS
        .into_iter()
        .map(|format| {
            (
                format.name().to_string(),
                report::render_document(cx, doc, format),
            )
        })
        .collect()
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

/// The index of each coordinate named, or a `ValueError`.
fn coordinate_indices(model: &mech::Model, names: &[String]) -> Result<Vec<usize>, Failure> {
    names
        .iter()
        .map(|name| {
            model
                .coordinates
                .iter()
                .position(|c| model.cx.symbol(c.symbol).name == *name)
                .ok_or_else(|| Failure::Value(format!("`{name}` is not a coordinate")))
        })
        .collect()
}

/// What `derive` adds to the derivation beside the conserved quantities:
/// Hamilton's side, Routh's reduction.
struct HamiltonRequest {
    hamiltonian: bool,
    routh: Option<Vec<String>>,
}

/// The derivation's document with Hamilton's side as `request` asks
/// (`derive --hamiltonian`, `--routh`).
fn hamilton_document(
    f: &mut model::ModelFile,
    d: &mech::Derivation,
    request: HamiltonRequest,
) -> Result<report::Document, Failure> {
    let failed = |f: &model::ModelFile, error| {
        Failure::Pipeline(pipeline::Error::Derive {
            file: f.file.clone(),
            error,
        })
    };
    let h = if request.hamiltonian {
        Some(mech::hamiltonian(&mut f.model, d).map_err(|e| failed(f, e))?)
    } else {
        None
    };
    let r = match &request.routh {
        Some(names) => {
            let cyclic = coordinate_indices(&f.model, names)?;
            Some(mech::routhian(&mut f.model, d, &cyclic).map_err(|e| failed(f, e))?)
        }
        None => None,
    };
    let c = mech::conserved(&mut f.model, d);
    let side = report::HamiltonSide {
        hamiltonian: h.as_ref(),
        conserved: Some(&c),
        routhian: r.as_ref(),
    };
    Ok(report::hamilton_document(&mut f.model, d, side))
}

/// `derive(text, file, independent, hamiltonian, routh, conserved)`: the
/// derivation in every format (the CLI's JSON as a string, text, LaTeX,
/// Markdown, HTML); with `independent` (a list of coordinate names, empty for
/// lagrange's choice) the minimal equations of a constrained model too, as
/// `derive --eliminate` / `--independent` give them; with `hamiltonian` or
/// `routh` (cyclic coordinates' names) Hamilton's side as `derive
/// --hamiltonian` / `--routh` give it, and with `conserved` the conserved
/// quantities alone.
#[pyfunction]
#[pyo3(signature = (text, file, independent=None, hamiltonian=false, routh=None, conserved=false))]
fn derive(
    py: Python<'_>,
    text: &str,
    file: &str,
    independent: Option<Vec<String>>,
    hamiltonian: bool,
    routh: Option<Vec<String>>,
    conserved: bool,
) -> PyResult<BTreeMap<String, String>> {
    let (text, file) = (text.to_string(), file.to_string());
    off_gil(py, move |flag| {
        let (mut f, mut d) = derived(&text, &file, &flag)?;
        if let Some(names) = independent {
            let chosen = coordinate_indices(&f.model, &names)?;
            let chosen = (!chosen.is_empty()).then_some(chosen);
            mech::constraints::eliminate_dependent(&mut f.model, &mut d, chosen.as_deref())
                .map_err(other)?;
        }
        let doc = if hamiltonian || conserved || routh.is_some() {
            let request = HamiltonRequest { hamiltonian, routh };
            hamilton_document(&mut f, &d, request)?
        } else {
            report::document(&mut f.model, &d)
        };
        Ok(formats(&mut f.model.cx, &doc))
    })
}

/// `check(text, file, given, samples)`: `lagrange check` in every format
/// (`json` is what `--format json` writes) — Lagrange against Newton–Euler,
/// M's positive definiteness at `samples` states, dimensions, and with
/// `given = (path, text)` a hand derivation step by step.
#[pyfunction]
#[pyo3(signature = (text, file, given=None, samples=32))]
fn check(
    py: Python<'_>,
    text: &str,
    file: &str,
    given: Option<(String, String)>,
    samples: usize,
) -> PyResult<BTreeMap<String, String>> {
    let (text, file) = (text.to_string(), file.to_string());
    off_gil(py, move |flag| {
        let (mut f, d) = derived(&text, &file, &flag)?;
        let hand = match given {
            Some((path, hand_text)) => {
                let hand = f.read_hand(&path, &hand_text)?;
                let results = mech::verify::verify(&mut f.model, &d, &hand.steps);
                Some((hand, results))
            }
            None => None,
        };
        let r = mech::check(&mut f.model, &d, &Default::default());
        let definite = if d.frictions.is_empty() {
            let p = sim::definiteness(&mut f.model, &d, samples).map_err(other)?;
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
        Ok(formats(&mut f.model.cx, &doc))
    })
}

/// Integration options from the keyword arguments, checked as the CLI checks them.
fn integration(
    t_end: f64,
    dt_out: f64,
    rtol: f64,
    atol: f64,
    method: &str,
    max_steps: Option<u64>,
) -> pipeline::Integration {
    pipeline::Integration {
        t_end,
        dt_out,
        rtol,
        atol,
        method: method.to_string(),
        max_steps,
    }
}

/// The machine code a run asks for, by name.
fn backend(name: &str) -> Result<pipeline::Backend, Failure> {
    match name {
        "interpreter" => Ok(pipeline::Backend::Interpreter),
        "jit" => Ok(pipeline::Backend::Jit),
        "native" => Ok(pipeline::Backend::Native),
        other => Err(Failure::Value(format!(
            "backend `{other}`: use interpreter, jit or native"
        ))),
    }
}

/// The samples of a run as one flat array, row after row, grown with
/// `try_reserve`: a run too long for memory stops with the rows it has.
#[derive(Default)]
struct FlatRows {
    columns: Vec<String>,
    data: Vec<f64>,
    out_of_memory: bool,
}

impl sim::Sink for FlatRows {
    fn header(&mut self, columns: &[String]) -> Result<(), String> {
        self.columns = columns.to_vec();
        Ok(())
    }

    fn row(&mut self, values: &[f64]) -> Result<(), String> {
        if self.data.try_reserve(values.len()).is_err() {
            self.out_of_memory = true;
            return Err("no memory left for the samples".into());
        }
        self.data.extend_from_slice(values);
        Ok(())
    }
}

/// What a simulation run sends back from its thread.
struct Simulated {
    rows: FlatRows,
    error: Option<(String, f64, Vec<f64>)>,
    stats: sim::Stats,
    energy: f64,
    t_reached: f64,
    backend: String,
    rhs: String,
}

/// `simulate(text, file, t_end, dt_out, rtol, atol, method, set, init, inputs,
/// backend)`: `{columns, data, summary}` with `data` the samples as native f64
/// bytes, row after row; raises `SimulationError` (with `.t`, `.state` and
/// `.partial`, the same dict) when the run stops early, `MemoryError` when its
/// samples do not fit in memory.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (text, file, t_end, dt_out, rtol, atol, method, set, init, inputs, backend="interpreter", max_steps=None))]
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
    backend: &str,
    max_steps: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let integration = integration(t_end, dt_out, rtol, atol, method, max_steps);
    let mut opts = integration
        .options()
        .map_err(|e| raise(py, Failure::Pipeline(e)))?;
    if let Some(warning) = integration.rows_warning() {
        let category = py.get_type::<pyo3::exceptions::PyResourceWarning>();
        PyErr::warn(
            py,
            &category,
            &std::ffi::CString::new(warning).unwrap_or_default(),
            1,
        )?;
    }
    if let Some(note) = integration.method_note() {
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        PyErr::warn(
            py,
            &category,
            &std::ffi::CString::new(note).unwrap_or_default(),
            1,
        )?;
    }
    let machine = self::backend(backend).map_err(|f| raise(py, f))?;
    let (text, file) = (text.to_string(), file.to_string());
    let result = off_gil(py, move |flag| {
        opts.interrupt = Some(flag.clone());
        // the road `lagrange simulate` takes: the same checks, the same system
        let mut f = pipeline::read(&file, &text)?;
        let request = pipeline::Request {
            values: pipeline::Values { set, init, inputs },
            budget: budget(&flag),
            ..Default::default()
        };
        let mut sys = pipeline::system(&mut f, &request)?.system;
        let rhs = sys.rhs_kind().to_string();
        let backend = pipeline::use_backend(&mut sys, machine, Some(&flag));
        if flag.load(Ordering::Relaxed) {
            return Err(Failure::Pipeline(pipeline::Error::Interrupted));
        }
        let mut rows = FlatRows::default();
        let n = f.model.coordinates.len();
        let (summary, error) = match sim::simulate(&mut sys, &opts, &mut rows) {
            Ok(s) => (s, None),
            Err(failure) => {
                let t = failure.summary.t_reached;
                let width = rows.columns.len().max(1);
                let last = rows.data.len().saturating_sub(width);
                let state = rows.data[last..]
                    .get(1..1 + 2 * n)
                    .map(<[f64]>::to_vec)
                    .unwrap_or_default();
                if rows.out_of_memory {
                    return Err(Failure::Memory(format!(
                        "the samples of the run no longer fit in memory at t = {t}: raise dt_out or shorten t_end"
                    )));
                }
                (
                    failure.summary.clone(),
                    Some((failure.error.to_string(), t, state)),
                )
            }
        };
        Ok(Simulated {
            rows,
            error,
            stats: summary.stats,
            energy: summary.max_energy_balance_error,
            t_reached: summary.t_reached,
            backend,
            rhs,
        })
    })?;
    let data = &result.rows.data;
    let bytes = PyBytes::new_with(py, data.len() * 8, |buf| {
        for (chunk, x) in buf.chunks_exact_mut(8).zip(data) {
            chunk.copy_from_slice(&x.to_ne_bytes());
        }
        Ok(())
    })?;
    let out = PyDict::new(py);
    out.set_item("columns", result.rows.columns.clone())?;
    out.set_item("data", bytes)?;
    let summary = PyDict::new(py);
    summary.set_item("steps", result.stats.steps)?;
    summary.set_item("rejected", result.stats.rejected)?;
    summary.set_item("evaluations", result.stats.evaluations)?;
    summary.set_item("max_energy_balance_error", result.energy)?;
    summary.set_item("t_reached", result.t_reached)?;
    summary.set_item("backend", result.backend)?;
    summary.set_item("rhs", result.rhs)?;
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
    let mut opts = integration(t_end, dt_out, rtol, atol, method, None)
        .options()
        .map_err(|e| raise(py, Failure::Pipeline(e)))?;
    let (text, file) = (text.to_string(), file.to_string());
    let outcomes = off_gil(py, move |flag| {
        // the grid's axes from the runs (each run assigns the same names)
        let mut names = swept;
        for n in sweep::Runs::names(&runs) {
            if !names.contains(&n) {
                names.push(n);
            }
        }
        let mut f = pipeline::read(&file, &text)?;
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
            budget: budget(&flag),
            ..Default::default()
        };
        let compiled = pipeline::system(&mut f, &request)?
            .system
            .compiled()
            .clone();
        if let Some(e) = sweep::unknown_name(&compiled, &runs) {
            return Err(Failure::Value(e));
        }
        opts.interrupt = Some(flag);
        Ok(sweep::run(&compiled, &runs, &opts, &|_| {}))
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
fn generate_code(
    py: Python<'_>,
    text: &str,
    file: &str,
    lang: &str,
) -> PyResult<BTreeMap<String, String>> {
    let language = ::codegen::Language::from_name(lang).ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown language `{lang}`: use c, rust, python, julia or matlab"
        ))
    })?;
    let (text, file) = (text.to_string(), file.to_string());
    off_gil(py, move |flag| {
        let (mut f, d) = derived(&text, &file, &flag)?;
        let files = ::codegen::generate(&mut f.model, &d, language).map_err(other)?;
        Ok(files.into_iter().map(|f| (f.name, f.text)).collect())
    })
}

/// `linearize(text, file, about, set, inputs, outputs, time)`: `lagrange
/// linearize` in every format (`json` is what `--format json` writes; about:
/// `[(coordinate or rate, value)]`; empty: the equilibrium nearest the initial
/// configuration).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (text, file, about, set, inputs, outputs, time=0.0))]
fn linearize(
    py: Python<'_>,
    text: &str,
    file: &str,
    about: Vec<(String, String)>,
    set: Vec<(String, f64)>,
    inputs: Vec<(String, String)>,
    outputs: Vec<(String, String)>,
    time: f64,
) -> PyResult<BTreeMap<String, String>> {
    let (text, file) = (text.to_string(), file.to_string());
    off_gil(py, move |flag| {
        let (mut f, d) = derived(&text, &file, &flag)?;
        let at = pipeline::PointRequest { set, inputs, time };
        let about = (!about.is_empty()).then_some(about.as_slice());
        let lin = pipeline::linearization(&mut f, &d, &at, about, &outputs)?;
        let doc = analysis::linearization_document(&mut f.model, &lin.linearization, &lin.modes);
        Ok(formats(&mut f.model.cx, &doc))
    })
}

/// `equilibria(text, file, set, inputs, starts, ranges, time)`: `lagrange
/// equilibria` in every format (`json` is what `--format json` writes);
/// `ranges`: `[(coordinate, low, high)]` in the coordinates' declared units.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (text, file, set, inputs, starts, ranges=Vec::new(), time=0.0))]
fn equilibria(
    py: Python<'_>,
    text: &str,
    file: &str,
    set: Vec<(String, f64)>,
    inputs: Vec<(String, String)>,
    starts: usize,
    ranges: Vec<(String, f64, f64)>,
    time: f64,
) -> PyResult<BTreeMap<String, String>> {
    let (text, file) = (text.to_string(), file.to_string());
    off_gil(py, move |flag| {
        let (mut f, d) = derived(&text, &file, &flag)?;
        let at = pipeline::PointRequest { set, inputs, time };
        let found = pipeline::equilibria(&mut f, &d, &at, &ranges, starts)?;
        let doc = analysis::equilibria_document(&mut f.model, &found);
        Ok(formats(&mut f.model.cx, &doc))
    })
}

/// `fmu(text, file, path, cc)`: builds the FMU `lagrange fmu` builds, at `path`.
#[pyfunction]
fn fmu(py: Python<'_>, text: &str, file: &str, path: &str, cc: &str) -> PyResult<usize> {
    // the CLI's checks (never the model, a hard link to it included; never a
    // directory; never into a missing one), before any work
    let out = std::path::PathBuf::from(path);
    ::codegen::check_fmu_path(std::path::Path::new(file), "path", &out)
        .map_err(|e| LagrangeError::new_err(e.to_string()))?;
    let (text, file, cc) = (text.to_string(), file.to_string(), cc.to_string());
    off_gil(py, move |flag| {
        let (mut f, d) = derived(&text, &file, &flag)?;
        let sys = ::codegen::system(&mut f.model, &d).map_err(other)?;
        let work = tempfile::tempdir().map_err(other)?;
        let bytes =
            ::codegen::build_fmu(&sys, &cc, work.path(), Some(&flag)).map_err(|e| match e {
                ::codegen::CodegenError::Interrupted => {
                    Failure::Pipeline(pipeline::Error::Interrupted)
                }
                e => other(e),
            })?;
        // whole or not at all, through a temporary file renamed over `path`
        ::codegen::replace_file(&out, &bytes).map_err(other)?;
        Ok(bytes.len())
    })
}

/// `example_chain(links)`: the model file `lagrange example chain --links N` writes.
#[pyfunction]
fn example_chain(links: usize) -> PyResult<String> {
    if links == 0 {
        return Err(PyValueError::new_err("links must be at least 1"));
    }
    Ok(model::generate::chain(links))
}

/// `constant(option, text)`: a value written as a constant expression
/// (`5*pi/36`), as `--set` reads it; a ValueError names what is not constant.
#[pyfunction]
fn constant(option: &str, text: &str) -> PyResult<f64> {
    pipeline::constant(option, text).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The native module.
#[pymodule]
fn _lagrange(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("LagrangeError", m.py().get_type::<LagrangeError>())?;
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add("DerivationError", m.py().get_type::<DerivationError>())?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(constant, m)?)?;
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
