//! `lagrange simulate MODEL --t-end T …`: integrates the derived equations,
//! streams CSV rows as they are computed, draws plots, prints a summary. Every
//! option and output path is checked before any work is done.

use crate::load::{load, BudgetArgs, Failure};
use crate::outputs::{check_distinct, plot_format, PlotFormat, Role};
use crate::plot;
use sim::{Options, Sink, VecSink};
use std::io::Write;
use std::process::ExitCode;

/// Command-line options of `simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// The model file.
    pub model: String,
    #[command(flatten)]
    pub integration: Integration,
    #[command(flatten)]
    pub values: Values,
    /// CSV file (default: standard output).
    #[arg(long, short)]
    pub out: Option<String>,
    /// Plot file, .png or .svg (repeatable).
    #[arg(long)]
    pub plot: Vec<String>,
    /// Compile M and f to machine code with the system C compiler (`cc` or $CC)
    /// instead of interpreting them; without one, falls back to the JIT (`--jit`)
    /// with a note.
    #[arg(long)]
    pub native: bool,
    /// Compile the same program to machine code in-process (Cranelift): no C
    /// compiler needed, milliseconds to build.
    #[arg(long, conflicts_with = "native")]
    pub jit: bool,
    /// Also write the generalized momenta p = ∂L/∂q̇ as the last columns,
    /// `p_<q>` (SI), for a model with Hamilton's form (no constraints, no
    /// friction).
    #[arg(long)]
    pub momenta: bool,
    #[command(flatten)]
    pub budget: BudgetArgs,
}

/// The values a run may override: parameters, initial state, inputs; and how
/// q̈ is computed.
#[derive(clap::Args, Clone, Debug)]
pub struct Values {
    /// Override a parameter's value, e.g. `--set k=60` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Initial value of a coordinate or rate, e.g. `--init theta=0.6` (repeatable).
    #[arg(long, value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub init: Vec<String>,
    /// Define an input as a function of t, e.g. `--input 'f1=2*sin(3*t)'` (repeatable).
    #[arg(long, value_name = "NAME=EXPR", allow_hyphen_values = true)]
    pub input: Vec<String>,
    /// How q̈ is computed: `dense` (M and f, then a factorization), `recursive`
    /// (O(N) sweeps over the tree of joints), or `auto` (the cheaper one).
    #[arg(long, default_value = "auto", value_parser = ["auto", "dense", "recursive"])]
    pub rhs: String,
}

/// The integration flags `simulate`, `sweep`, `report` and `animate` share.
#[derive(clap::Args, Clone, Debug)]
pub struct Integration {
    /// End time.
    #[arg(long, allow_hyphen_values = true)]
    pub t_end: f64,
    /// Sample spacing of the output.
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub dt_out: f64,
    /// Relative tolerance (0 for a purely absolute one).
    #[arg(long, default_value_t = 1e-8, allow_hyphen_values = true)]
    pub rtol: f64,
    /// Absolute tolerance (0 for a purely relative one).
    #[arg(long, default_value_t = 1e-10, allow_hyphen_values = true)]
    pub atol: f64,
    /// Integration method: dopri5 (default), dop853 (tight tolerances), ros2 or
    /// radau5 (stiff); gauss2, gauss4, gauss6 (Gauss–Legendre, symplectic) or
    /// verlet (Störmer–Verlet) at the fixed step --dt-out.
    #[arg(long, default_value = "dopri5")]
    pub method: String,
    /// Most steps the run may take (default: 10⁸, checked from the pace of the
    /// steps so that a run that cannot finish stops early and says so).
    #[arg(long, value_name = "N")]
    pub max_steps: Option<u64>,
}

impl Integration {
    /// The pipeline's integration options.
    pub fn to_pipeline(&self) -> pipeline::Integration {
        pipeline::Integration {
            t_end: self.t_end,
            dt_out: self.dt_out,
            rtol: self.rtol,
            atol: self.atol,
            method: self.method.clone(),
            max_steps: self.max_steps,
        }
    }
}

/// Rows kept for the plots: at most this many, evenly thinned.
const PLOT_ROWS: usize = 20_000;

/// The rows kept for plotting: every `stride`-th row, the stride doubling (and
/// every other kept row dropped) whenever the buffer fills, so that memory stays
/// bounded however long the run.
pub struct PlotRows {
    /// The rows kept.
    pub data: VecSink,
    stride: usize,
    seen: usize,
}

impl PlotRows {
    /// An empty buffer.
    pub fn new() -> PlotRows {
        PlotRows {
            data: VecSink::default(),
            stride: 1,
            seen: 0,
        }
    }

    /// Offers a row: kept or thinned out.
    pub fn push(&mut self, values: &[f64]) {
        if self.seen.is_multiple_of(self.stride) {
            if self.data.rows.len() >= PLOT_ROWS {
                let kept: Vec<Vec<f64>> = self.data.rows.drain(..).step_by(2).collect();
                self.data.rows = kept;
                self.stride *= 2;
            }
            if self.seen.is_multiple_of(self.stride) {
                self.data.rows.push(values.to_vec());
            }
        }
        self.seen += 1;
    }
}

/// The thinned rows alone, for runs that write no CSV (`report`, `animate`).
impl Sink for PlotRows {
    fn header(&mut self, columns: &[String]) -> Result<(), String> {
        self.data.header(columns)
    }

    fn row(&mut self, values: &[f64]) -> Result<(), String> {
        self.push(values);
        Ok(())
    }
}

/// Bytes of complete rows gathered before they are written.
const CSV_CHUNK: usize = 64 * 1024;

/// Longest time rows wait before they are written, so a file being followed
/// (`tail -f`) still grows steadily.
const CSV_LATENCY: std::time::Duration = std::time::Duration::from_millis(200);

/// Where the CSV goes: a file (whose whole rows so far are `written` bytes long)
/// or standard output.
pub enum CsvOut {
    /// A file.
    File {
        /// The file.
        file: std::fs::File,
        /// Bytes of complete rows in it.
        written: u64,
    },
    /// Standard output.
    Stdout(std::io::Stdout),
}

impl CsvOut {
    /// The CSV file at `path` (created, or emptied), or standard output.
    pub fn open(path: Option<&str>) -> Result<CsvOut, Failure> {
        Ok(match path {
            Some(path) => CsvOut::File {
                file: std::fs::File::create(path)
                    .map_err(|e| Failure::Io(format!("cannot create `{path}`: {e}")))?,
                written: 0,
            },
            None => CsvOut::Stdout(std::io::stdout()),
        })
    }

    /// Writes whole rows; on a failure (a full disk) a file is cut back to the
    /// rows before, so that it never ends in a partial row.
    pub fn write_rows(&mut self, bytes: &[u8]) -> Result<(), String> {
        match self {
            CsvOut::File { file, written } => {
                let r = file.write_all(bytes).and_then(|()| file.flush());
                if let Err(e) = r {
                    let _ = file.set_len(*written);
                    return Err(e.to_string());
                }
                *written += bytes.len() as u64;
                Ok(())
            }
            CsvOut::Stdout(out) => {
                let mut out = out.lock();
                out.write_all(bytes)
                    .and_then(|()| out.flush())
                    .map_err(|e| e.to_string())
            }
        }
    }
}

/// Streams rows to a CSV file (or standard output), keeps a thinned copy for the
/// plots when plots are asked for, and drives the progress bar.
///
/// Numbers are written in the shortest form that reads back as the same f64
/// (`0.1`, `1e-7`). Rows are gathered into chunks of whole lines, so the output
/// never ends in a partial row, however the run ends, and costs one write per chunk.
struct CsvSink {
    out: CsvOut,
    chunk: Vec<u8>,
    last_write: std::time::Instant,
    digits: zmij::Buffer,
    plot: Option<PlotRows>,
    progress: Option<indicatif::ProgressBar>,
    t_end: f64,
}

impl CsvSink {
    /// Writes the gathered rows.
    fn write_chunk(&mut self) -> Result<(), String> {
        let chunk = std::mem::take(&mut self.chunk);
        let r = self.out.write_rows(&chunk);
        self.chunk = chunk;
        self.chunk.clear();
        self.last_write = std::time::Instant::now();
        r
    }
}

impl Sink for CsvSink {
    fn header(&mut self, columns: &[String]) -> Result<(), String> {
        if let Some(p) = &mut self.plot {
            p.data.header(columns)?;
        }
        self.chunk.extend_from_slice(columns.join(",").as_bytes());
        self.chunk.push(b'\n');
        self.write_chunk()
    }

    fn row(&mut self, values: &[f64]) -> Result<(), String> {
        if let Some(p) = &mut self.plot {
            p.push(values);
        }
        for (i, &v) in values.iter().enumerate() {
            if i > 0 {
                self.chunk.push(b',');
            }
            self.chunk
                .extend_from_slice(self.digits.format(v).as_bytes());
        }
        self.chunk.push(b'\n');
        if self.chunk.len() >= CSV_CHUNK || self.last_write.elapsed() >= CSV_LATENCY {
            self.write_chunk()?;
            if let Some(p) = &self.progress {
                p.set_position((1000.0 * values[0] / self.t_end).clamp(0.0, 1000.0) as u64);
            }
        }
        Ok(())
    }
}

fn pair(spec: &str, flag: &str) -> Result<(String, String), Failure> {
    spec.split_once('=')
        .map(|(a, b)| (a.trim().to_string(), b.trim().to_string()))
        .ok_or_else(|| Failure::Input(format!("{flag} expects NAME=VALUE, got `{spec}`")))
}

/// A number or a constant expression (`5*pi/36`).
fn number(text: &str, flag: &str) -> Result<f64, Failure> {
    Ok(pipeline::constant(flag, text)?)
}

/// The integration options, each value checked on its own (a warning when they
/// ask for very many rows).
pub fn options(args: &Integration) -> Result<Options, Failure> {
    let integration = args.to_pipeline();
    let mut options = integration.options()?;
    // Ctrl-C stops the run after its current step
    options.interrupt = Some(crate::signals::flag());
    if let Some(w) = integration.rows_warning() {
        eprintln!(
            "warning: {}",
            w.replace("t_end", "--t-end").replace("dt_out", "--dt-out")
        );
    }
    if let Some(n) = integration.method_note() {
        eprintln!("note: {}", n.replace("rtol", "--rtol"));
    }
    Ok(options)
}

impl Values {
    /// The pipeline's values: every `NAME=VALUE` read.
    pub fn to_pipeline(&self) -> Result<pipeline::Values, Failure> {
        let mut v = pipeline::Values::default();
        for s in &self.set {
            let (k, x) = pair(s, "--set")?;
            let x = number(&x, &format!("--set {k}"))?;
            v.set.push((k, x));
        }
        for s in &self.init {
            let (k, x) = pair(s, "--init")?;
            let x = number(&x, &format!("--init {k}"))?;
            v.init.push((k, x));
        }
        for s in &self.input {
            v.inputs.push(pair(s, "--input")?);
        }
        Ok(v)
    }

    /// The pipeline's request for these values.
    pub fn request(&self, budget: BudgetArgs) -> Result<pipeline::Request, Failure> {
        Ok(pipeline::Request {
            values: self.to_pipeline()?,
            rhs: sim::RhsChoice::from_name(&self.rhs).unwrap_or_default(),
            free: Vec::new(),
            budget: budget.budget(),
        })
    }
}

/// Every output path, before any work: distinct from the model and each other,
/// in existing directories, plots with a known extension.
fn check_outputs(args: &Args, model_path: &str) -> Result<Vec<PlotFormat>, Failure> {
    let formats = args
        .plot
        .iter()
        .map(|p| plot_format(p))
        .collect::<Result<Vec<_>, _>>()?;
    let mut roles = vec![Role {
        what: "the model",
        path: model_path,
    }];
    if let Some(o) = &args.out {
        roles.push(Role {
            what: "-o",
            path: o,
        });
    }
    roles.extend(args.plot.iter().map(|p| Role {
        what: "--plot",
        path: p,
    }));
    check_distinct(&roles)?;
    Ok(formats)
}

/// Runs `simulate`.
pub fn run(args: Args) -> Result<ExitCode, Failure> {
    let options = options(&args.integration)?;
    let mut file = load(&args.model)?;
    let formats = check_outputs(&args, &file.file.clone())?;
    // a long chain goes straight to the recursive right-hand side: its dense
    // equations would take minutes to derive and are not needed to simulate it
    let request = args.values.request(args.budget)?;
    let mut system = pipeline::system(&mut file, &request)?.system;
    if args.momenta && !system.write_momenta() {
        return Err(Failure::Input(format!(
            "{}: --momenta: the model has no Hamiltonian form here (constraints or Coulomb friction, or a tree simulated without its dense equations)",
            file.file
        )));
    }
    if args.native || args.jit {
        if args.native {
            if system.rhs_kind() == sim::RhsKind::Recursive {
                eprintln!("compiling the recursive right-hand side's local laws to machine code…");
            } else {
                eprintln!("compiling M and f to machine code…");
            }
        }
        let backend = if args.native {
            pipeline::Backend::Native
        } else {
            pipeline::Backend::Jit
        };
        eprintln!(
            "{}",
            pipeline::use_backend(&mut system, backend, Some(&crate::signals::flag()))
        );
    }
    let out = CsvOut::open(args.out.as_deref())?;
    let progress = std::io::IsTerminal::is_terminal(&std::io::stderr()).then(|| {
        let p = indicatif::ProgressBar::new(1000);
        p.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} simulating [{bar:40}] {percent}% {elapsed}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        p
    });
    let mut sink = CsvSink {
        out,
        chunk: Vec::with_capacity(CSV_CHUNK + 4096),
        last_write: std::time::Instant::now(),
        digits: zmij::Buffer::new(),
        plot: (!args.plot.is_empty()).then(PlotRows::new),
        progress,
        t_end: args.integration.t_end,
    };
    let result = sim::simulate(&mut system, &options, &mut sink);
    if let Some(p) = &sink.progress {
        p.finish_and_clear();
    }
    sink.write_chunk()
        .map_err(|e| Failure::Io(format!("cannot write the CSV: {e}")))?;
    let (summary, failure) = match result {
        Ok(s) => (s, None),
        Err(f) => (f.summary, Some(f.error)),
    };
    if let Some(rows) = &sink.plot {
        let notes = plot::Annotations {
            units: crate::columns::units(&file.model, &rows.data.columns),
            events: summary.events.iter().map(|e| e.t).collect(),
            balance_applies: !crate::columns::moved_by_time(&file.model),
        };
        for (path, format) in args.plot.iter().zip(formats) {
            plot::draw(path, format, &rows.data, &system, &notes)
                .map_err(|e| Failure::Io(format!("cannot draw `{path}`: {e}")))?;
        }
    }
    if let Some(note) = crate::columns::si_note(&file.model) {
        eprintln!("{note}");
    }
    let st = summary.stats;
    let balance = if summary.max_energy_balance_error.is_nan() {
        "NaN".to_string()
    } else {
        format!("{:.3e}", summary.max_energy_balance_error)
    };
    eprintln!(
        "{} steps ({} rejected), {} right-hand-side evaluations, {} events, {} rows; max |E − E(0) − W_nc| = {balance}; {:.3} s",
        st.steps,
        st.rejected,
        st.evaluations,
        summary.events.len(),
        summary.rows,
        summary.wall.as_secs_f64()
    );
    for e in summary.events.iter().take(20) {
        eprintln!("  t = {:.12}  {:?} at {}", e.t, e.kind, e.joint);
    }
    if summary.events.len() > 20 {
        eprintln!("  … {} more events", summary.events.len() - 20);
    }
    // what the run says beyond its events: an accumulation of impacts ended
    for n in &summary.notes {
        eprintln!("note: {n}");
    }
    match failure {
        None => Ok(ExitCode::SUCCESS),
        Some(e) => {
            eprintln!("error: {e}");
            if let Some(path) = &args.out {
                eprintln!(
                    "the {} rows computed before the failure are in `{path}`",
                    summary.rows
                );
            }
            Ok(ExitCode::from(3))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plot_rows_stay_bounded_and_evenly_thinned() {
        let mut p = PlotRows::new();
        let n = 10 * PLOT_ROWS + 7;
        for i in 0..n {
            p.push(&[i as f64]);
        }
        let rows = &p.data.rows;
        assert!(rows.len() <= PLOT_ROWS && rows.len() > PLOT_ROWS / 4);
        // every kept row is a multiple of the final stride, none missing in between
        let stride = p.stride as f64;
        for (k, r) in rows.iter().enumerate() {
            assert_eq!(r[0], k as f64 * stride);
        }
        assert!(rows.last().unwrap()[0] + stride > (n - 1) as f64 - stride);
    }
}
