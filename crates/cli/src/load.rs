//! The pipeline's errors rendered for people, and what the commands share to
//! reach it: the budget flags, reading and deriving.

use std::process::ExitCode;

/// A failure that ends the command: how to show it and which exit code to give.
pub enum Failure {
    /// An error of the pipeline: a model error is rendered with the offending
    /// text underlined.
    Pipeline(pipeline::Error),
    /// Any other error of the user's input.
    Input(String),
    /// Writing output failed.
    Io(String),
}

impl Failure {
    /// A model error, rendered at its place.
    pub fn model(e: model::ModelError) -> Failure {
        Failure::Pipeline(pipeline::Error::Model(Box::new(e)))
    }
}

impl From<pipeline::Error> for Failure {
    fn from(e: pipeline::Error) -> Failure {
        Failure::Pipeline(e)
    }
}

/// An option's keyword as the command line spells it: `t_end` → `--t-end`,
/// `rtol and atol` → `--rtol and --atol`.
pub fn flag(option: &str) -> String {
    option
        .split(" and ")
        .map(|o| {
            if o.contains(' ') || o.starts_with('-') {
                o.to_string()
            } else {
                format!("--{}", o.replace('_', "-"))
            }
        })
        .collect::<Vec<_>>()
        .join(" and ")
}

impl Failure {
    /// Prints the failure on stderr and returns the exit code (2 for bad input).
    pub fn report(self) -> ExitCode {
        match self {
            Failure::Pipeline(pipeline::Error::Model(e)) => {
                eprintln!("{:?}", miette::Report::new(model::LoadError::Model(e)))
            }
            Failure::Pipeline(pipeline::Error::Invalid { option, message }) => {
                eprintln!("error: {} {message}", flag(&option))
            }
            Failure::Pipeline(e) => eprintln!("error: {e}"),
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
    #[arg(long, default_value_t = pipeline::Budget::default().max_nodes, value_name = "N")]
    pub max_nodes: usize,
    /// Longest the derivation may take, in seconds.
    #[arg(long, default_value_t = pipeline::Budget::default().max_seconds, value_name = "SECONDS")]
    pub max_seconds: f64,
}

impl BudgetArgs {
    /// The pipeline's budget, stopped by Ctrl-C.
    pub fn budget(self) -> pipeline::Budget {
        pipeline::Budget {
            max_nodes: self.max_nodes,
            max_seconds: self.max_seconds,
            interrupt: Some(crate::signals::flag()),
        }
    }
}

/// Reads a model file.
pub fn load(path: &str) -> Result<model::ModelFile, Failure> {
    Ok(pipeline::load(path)?)
}

/// Derives the equations of a loaded model within `budget`; an error that
/// concerns one statement is shown at that statement.
pub fn derive(
    file: &mut model::ModelFile,
    budget: BudgetArgs,
) -> Result<mech::Derivation, Failure> {
    Ok(pipeline::derive(file, &budget.budget())?)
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
