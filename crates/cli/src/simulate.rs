//! `lagrange simulate MODEL --t-end T …`: integrates the derived equations,
//! streams CSV rows as they are computed, draws plots, prints a summary.

use crate::load::{derived, Failure};
use crate::plot;
use sim::{Method, Options, Settings, Sink, VecSink};
use std::io::Write;
use std::process::ExitCode;

/// Command-line options of `simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// The model file.
    pub model: String,
    /// End time.
    #[arg(long)]
    pub t_end: f64,
    /// Sample spacing of the output.
    #[arg(long, default_value_t = 0.01)]
    pub dt_out: f64,
    /// Relative tolerance.
    #[arg(long, default_value_t = 1e-8)]
    pub rtol: f64,
    /// Absolute tolerance.
    #[arg(long, default_value_t = 1e-10)]
    pub atol: f64,
    /// Integration method: dopri5 (default), dop853 (tight tolerances), ros2 (stiff).
    #[arg(long, default_value = "dopri5")]
    pub method: String,
    /// Override a parameter's value, e.g. `--set k=60` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Initial value of a coordinate or rate, e.g. `--init theta=0.6` (repeatable).
    #[arg(long, value_name = "NAME=VALUE")]
    pub init: Vec<String>,
    /// Define an input as a function of t, e.g. `--input 'f1=2*sin(3*t)'` (repeatable).
    #[arg(long, value_name = "NAME=EXPR")]
    pub input: Vec<String>,
    /// CSV file (default: standard output).
    #[arg(long, short)]
    pub out: Option<String>,
    /// Plot file, .png or .svg (repeatable).
    #[arg(long)]
    pub plot: Vec<String>,
    /// Compile M and f to machine code with the system C compiler (`cc` or $CC)
    /// instead of interpreting them; falls back to the interpreter with a note.
    #[arg(long)]
    pub native: bool,
}

/// Streams rows to a CSV file (or standard output), flushing every row, and keeps
/// them for the plots; drives the progress bar.
struct CsvSink {
    out: Box<dyn Write>,
    kept: VecSink,
    progress: Option<indicatif::ProgressBar>,
    t_end: f64,
}

impl Sink for CsvSink {
    fn header(&mut self, columns: &[String]) -> Result<(), String> {
        self.kept.header(columns)?;
        writeln!(self.out, "{}", columns.join(",")).map_err(|e| e.to_string())?;
        self.out.flush().map_err(|e| e.to_string())
    }

    fn row(&mut self, values: &[f64]) -> Result<(), String> {
        self.kept.row(values)?;
        let text: Vec<String> = values.iter().map(|v| format!("{v:.17e}")).collect();
        writeln!(self.out, "{}", text.join(",")).map_err(|e| e.to_string())?;
        self.out.flush().map_err(|e| e.to_string())?;
        if let Some(p) = &self.progress {
            p.set_position((1000.0 * values[0] / self.t_end).clamp(0.0, 1000.0) as u64);
        }
        Ok(())
    }
}

fn pair(spec: &str, flag: &str) -> Result<(String, String), Failure> {
    spec.split_once('=')
        .map(|(a, b)| (a.trim().to_string(), b.trim().to_string()))
        .ok_or_else(|| Failure::Input(format!("{flag} expects NAME=VALUE, got `{spec}`")))
}

fn number(text: &str, flag: &str) -> Result<f64, Failure> {
    text.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| Failure::Input(format!("{flag}: `{text}` is not a number")))
}

/// Runs `simulate`.
pub fn run(args: Args) -> Result<ExitCode, Failure> {
    let method = Method::from_name(&args.method).ok_or_else(|| {
        Failure::Input(format!(
            "unknown method `{}`: use dopri5, dop853 or ros2",
            args.method
        ))
    })?;
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if ![args.t_end, args.dt_out, args.rtol, args.atol]
        .into_iter()
        .all(positive)
    {
        return Err(Failure::Input(
            "--t-end, --dt-out, --rtol and --atol must be positive".into(),
        ));
    }
    let (mut file, d) = derived(&args.model)?;
    let model = &mut file.model;
    let mut settings = Settings::default();
    for s in &args.set {
        let (k, v) = pair(s, "--set")?;
        settings.parameters.push((k, number(&v, "--set")?));
    }
    for s in &args.init {
        let (k, v) = pair(s, "--init")?;
        settings.initial.push((k, number(&v, "--init")?));
    }
    for s in &args.input {
        let (k, v) = pair(s, "--input")?;
        let ast = sym::parse_expression(&v).map_err(|e| {
            Failure::Input(format!("--input {k}: {e} (at column {})", e.column(&v)))
        })?;
        for (name, _) in ast.names() {
            let known = model.cx.lookup(name).is_some_and(|s| {
                name == "t"
                    || name == "pi"
                    || model.parameters.iter().any(|p| p.symbol == s)
                    || model.definitions.iter().any(|p| p.symbol == s)
            });
            if !known {
                return Err(Failure::Input(format!(
                    "--input {k}: unknown symbol `{name}` (an input is a function of t and the parameters)"
                )));
            }
        }
        let e = model
            .cx
            .build(&ast, &mut |cx, name, _| {
                Ok(cx.sym(cx.lookup(name).expect("checked above")))
            })
            .map_err(|e| Failure::Input(format!("--input {k}: {e}")))?;
        settings.inputs.push((k, e));
    }
    let mut system =
        sim::System::compile(model, &d, &settings).map_err(|e| Failure::Input(e.to_string()))?;
    if args.native {
        match system.use_native() {
            Ok(cc) => eprintln!("M and f compiled to machine code with `{cc}`"),
            Err(e) => eprintln!("note: {e}; using the interpreter"),
        }
    }
    let out: Box<dyn Write> = match &args.out {
        Some(path) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(path)
                .map_err(|e| Failure::Io(format!("cannot create `{path}`: {e}")))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout())),
    };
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
        kept: VecSink::default(),
        progress,
        t_end: args.t_end,
    };
    let options = Options {
        t_end: args.t_end,
        dt_out: args.dt_out,
        rtol: args.rtol,
        atol: args.atol,
        method,
        ..Options::default()
    };
    let result = sim::simulate(&mut system, &options, &mut sink);
    if let Some(p) = &sink.progress {
        p.finish_and_clear();
    }
    let _ = sink.out.flush();
    let (summary, failure) = match result {
        Ok(s) => (s, None),
        Err(f) => (f.summary, Some(f.error)),
    };
    for path in &args.plot {
        plot::draw(path, &sink.kept, &system)
            .map_err(|e| Failure::Io(format!("cannot draw `{path}`: {e}")))?;
    }
    let st = summary.stats;
    eprintln!(
        "{} steps ({} rejected), {} right-hand-side evaluations, {} events, {} rows; max |E − E(0) − W_nc| = {:.3e}; {:.3} s",
        st.steps,
        st.rejected,
        st.evaluations,
        summary.events.len(),
        summary.rows,
        summary.max_energy_balance_error,
        summary.wall.as_secs_f64()
    );
    for e in summary.events.iter().take(20) {
        eprintln!("  t = {:.12}  {:?} at {}", e.t, e.kind, e.joint);
    }
    if summary.events.len() > 20 {
        eprintln!("  … {} more events", summary.events.len() - 20);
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
