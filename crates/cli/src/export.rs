//! `lagrange codegen` and `lagrange fmu`: the equations of motion as code for
//! other tools, and as a Functional Mock-up Unit.

use crate::load::{derived, BudgetArgs, Failure};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The language names `--lang` takes.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum LangArg {
    /// C99: NAME.h, NAME.c, example.c.
    C,
    /// Rust: NAME.rs, main.rs.
    Rust,
    /// Python with NumPy: NAME.py, example.py.
    Python,
    /// Julia: NAME.jl, example.jl.
    Julia,
    /// MATLAB or Octave: NAME_*.m, example.m.
    Matlab,
}

impl From<LangArg> for codegen::Language {
    fn from(l: LangArg) -> Self {
        match l {
            LangArg::C => codegen::Language::C,
            LangArg::Rust => codegen::Language::Rust,
            LangArg::Python => codegen::Language::Python,
            LangArg::Julia => codegen::Language::Julia,
            LangArg::Matlab => codegen::Language::Matlab,
        }
    }
}

/// `lagrange codegen` options.
#[derive(clap::Args, Clone, Debug)]
pub struct CodegenArgs {
    /// The model file.
    pub model: String,
    /// The language of the module.
    #[arg(long, value_enum)]
    pub lang: LangArg,
    /// The directory to write into (created if missing).
    #[arg(long, short)]
    pub out: String,
    #[command(flatten)]
    pub budget: BudgetArgs,
}

/// Writes `bytes` whole over `path` (see [`codegen::replace_file`]): a signal
/// that arrives meanwhile is acted on once the file is in place.
fn replace_whole(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    codegen::replace_file(path, bytes).map_err(write_failure)
}

/// A refused write is the input's fault (exit 2), a failed one the system's.
fn write_failure(e: codegen::WriteError) -> Failure {
    if e.is_refusal() {
        Failure::Input(e.to_string())
    } else {
        Failure::Io(e.to_string())
    }
}

/// Says on stderr why the module is not named after the model, when it is not.
fn say_module_name(model: &str) {
    if let Some(reason) = codegen::module_name(model).reason {
        eprintln!("note: {reason}");
    }
}

/// Runs `lagrange codegen`.
pub fn codegen(args: CodegenArgs) -> Result<ExitCode, Failure> {
    let (mut file, d) = derived(&args.model, args.budget)?;
    let files = codegen::generate(&mut file.model, &d, args.lang.into())
        .map_err(|e| Failure::Input(format!("{}: {e}", file.file)))?;
    say_module_name(&file.model.name);
    let dir = Path::new(&args.out);
    if dir.exists() && !dir.is_dir() {
        return Err(Failure::Input(format!(
            "-o `{}` is a file, not a directory",
            args.out
        )));
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::Io(format!("cannot create `{}`: {e}", args.out)))?;
    let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
    let paths: Vec<PathBuf> = names.iter().map(|n| dir.join(n)).collect();
    let mut roles = vec![("the model", Path::new(&file.file))];
    roles.extend(paths.iter().map(|p| ("the generated file", p.as_path())));
    codegen::check_distinct(&roles).map_err(|e| Failure::Input(e.to_string()))?;
    codegen::check_files(dir, &files).map_err(write_failure)?;
    for (f, path) in files.iter().zip(&paths) {
        replace_whole(path, f.text.as_bytes())?;
    }
    eprintln!("wrote {} into {}", names.join(", "), args.out);
    Ok(ExitCode::SUCCESS)
}

/// `lagrange fmu` options.
#[derive(clap::Args, Clone, Debug)]
pub struct FmuArgs {
    /// The model file.
    pub model: String,
    /// The FMU to write (`.fmu`).
    #[arg(long, short)]
    pub out: String,
    /// The C compiler that builds the binary.
    #[arg(long, default_value = "cc")]
    pub cc: String,
    #[command(flatten)]
    pub budget: BudgetArgs,
}

/// Runs `lagrange fmu`: the sources and binary are built in a private
/// temporary directory, removed afterwards (on Ctrl-C and SIGTERM too); the
/// archive is written whole to a temporary file beside `-o` and renamed over
/// it, so that a failure or an interrupt leaves the old file or nothing.
pub fn fmu(args: FmuArgs) -> Result<ExitCode, Failure> {
    let out = Path::new(&args.out);
    codegen::check_fmu_path(Path::new(&args.model), "-o", out)
        .map_err(|e| Failure::Input(e.to_string()))?;
    let mut file = crate::load::load(&args.model)?;
    let d = crate::load::derive(&mut file, args.budget)?;
    let sys = codegen::system(&mut file.model, &d)
        .map_err(|e| Failure::Input(format!("{}: {e}", file.file)))?;
    say_module_name(&file.model.name);
    // removed when dropped: on success, on failure, and when Ctrl-C kills the compiler
    let work = tempfile::Builder::new()
        .prefix("lagrange-fmu-")
        .tempdir()
        .map_err(|e| Failure::Io(format!("cannot create a build directory: {e}")))?;
    let bytes = codegen::build_fmu(&sys, &args.cc, work.path(), Some(&crate::signals::flag()))
        .map_err(|e| match e {
            codegen::CodegenError::Interrupted => Failure::Pipeline(pipeline::Error::Interrupted),
            other => Failure::Io(other.to_string()),
        })?;
    replace_whole(out, &bytes)?;
    eprintln!(
        "wrote {} ({} bytes): FMI 2.0 Model Exchange and Co-Simulation, {} states",
        args.out,
        bytes.len(),
        2 * sys.n()
    );
    Ok(ExitCode::SUCCESS)
}
