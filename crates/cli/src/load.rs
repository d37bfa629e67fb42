//! Loading and deriving a model, with errors rendered for people.

use std::process::ExitCode;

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

/// Reads a model file and derives its equations.
pub fn derived(path: &str) -> Result<(model::ModelFile, mech::Derivation), Failure> {
    let mut file = model::load(path).map_err(Failure::Model)?;
    let d = mech::derive(&mut file.model).map_err(|e| Failure::Input(format!("{path}: {e}")))?;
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
