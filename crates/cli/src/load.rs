//! Loading and deriving a model, with errors rendered for people.

use std::process::ExitCode;
use std::time::Duration;

/// A failure that ends the command: how to show it and which exit code to give.
pub enum Failure {
    /// A model-file error: rendered with the offending text underlined.
    Model(model::LoadError),
    /// Any other error of the user's input.
    Input(String),
    /// Writing output failed.
    Io(String),
}

impl Failure {
    /// Prints the failure on stderr and returns the exit code (2 for bad input).
    pub fn report(self) -> ExitCode {
        match self {
            Failure::Model(e) => eprintln!("{:?}", miette::Report::new(e)),
            Failure::Input(m) => eprintln!("error: {m}"),
            Failure::Io(m) => eprintln!("error: {m}"),
        }
        ExitCode::from(2)
    }
}

/// Limits of the symbolic work, shared by every command that derives.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct BudgetArgs {
    /// Most expression nodes the derivation may build (about 100 bytes each).
    #[arg(long, default_value_t = sym::Budget::default().max_nodes, value_name = "N")]
    pub max_nodes: usize,
    /// Longest the derivation may take, in seconds.
    #[arg(long, default_value_t = 300.0, value_name = "SECONDS")]
    pub max_seconds: f64,
}

impl BudgetArgs {
    fn budget(self) -> Result<sym::Budget, Failure> {
        if !(self.max_seconds.is_finite() && self.max_seconds > 0.0) {
            return Err(Failure::Input(format!(
                "--max-seconds must be a positive number of seconds, got {}",
                self.max_seconds
            )));
        }
        Ok(sym::Budget {
            max_nodes: self.max_nodes,
            max_time: Some(Duration::from_secs_f64(self.max_seconds)),
        })
    }
}

/// Reads a model file.
pub fn load(path: &str) -> Result<model::ModelFile, Failure> {
    model::load(path).map_err(Failure::Model)
}

/// Derives the equations of a loaded model within `budget`; an error that
/// concerns one statement is shown at that statement.
pub fn derive(
    file: &mut model::ModelFile,
    budget: BudgetArgs,
) -> Result<mech::Derivation, Failure> {
    derive_by(file, budget, mech::derive)
}

/// Like [`derive`], with `how` in place of the Lagrange derivation (such as
/// [`mech::derive_energies`] for the recursive right-hand side).
pub fn derive_by(
    file: &mut model::ModelFile,
    budget: BudgetArgs,
    how: fn(&mut mech::Model) -> Result<mech::Derivation, mech::DeriveError>,
) -> Result<mech::Derivation, Failure> {
    file.model.cx.set_budget(budget.budget()?);
    let d = how(&mut file.model).map_err(|e| match file.locate(&e) {
        Some(diagnostic) => Failure::Model(model::LoadError::Model(Box::new(diagnostic))),
        None => Failure::Input(format!("{}: {e}", file.file)),
    });
    // what follows (reports, compilation) is bounded by the derivation's size
    file.model.cx.set_budget(sym::Budget {
        max_nodes: usize::MAX,
        max_time: None,
    });
    d
}

/// A simulator setup error as a failure: one that concerns a statement (a
/// constraint that cannot be met) is shown at that statement.
pub fn setup_failure(file: &model::ModelFile, e: sim::SetupError) -> Failure {
    if let sim::SetupError::BrokenRule(broken) = &e {
        let diagnostic = file.rule_error(broken, "given at run time");
        return Failure::Model(model::LoadError::Model(Box::new(diagnostic)));
    }
    if let sim::SetupError::Constraint {
        origin: Some(origin),
        ..
    } = &e
    {
        if let Some(diagnostic) = file.constraint_error(*origin, e.to_string()) {
            return Failure::Model(model::LoadError::Model(Box::new(diagnostic)));
        }
    }
    Failure::Input(e.to_string())
}

/// Reads a model file and derives its equations.
pub fn derived(
    path: &str,
    budget: BudgetArgs,
) -> Result<(model::ModelFile, mech::Derivation), Failure> {
    let mut file = load(path)?;
    let d = derive(&mut file, budget)?;
    Ok((file, d))
}

/// Writes `text` to `out` or to standard output.
pub fn write_output(out: Option<&str>, text: &str) -> Result<(), Failure> {
    match out {
        Some(path) => std::fs::write(path, text)
            .map_err(|e| Failure::Io(format!("cannot write `{path}`: {e}"))),
        None => {
            use std::io::Write;
            let mut stdout = std::io::stdout().lock();
            stdout
                .write_all(text.as_bytes())
                .map_err(|e| Failure::Io(format!("cannot write to standard output: {e}")))
        }
    }
}
