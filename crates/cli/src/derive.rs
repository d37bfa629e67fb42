//! `lagrange derive MODEL [--format text|latex|markdown|json] [--out FILE]`.

use crate::load::{derive, load, write_output, BudgetArgs, Failure};
use crate::outputs::{check_distinct, Role};
use std::process::ExitCode;

/// Derives and prints the report.
pub fn run(
    path: &str,
    format: report::Format,
    out: Option<&str>,
    budget: BudgetArgs,
) -> Result<ExitCode, Failure> {
    let mut file = load(path)?;
    if let Some(out) = out {
        check_distinct(&[
            Role {
                what: "the model",
                path: &file.file,
            },
            Role {
                what: "-o",
                path: out,
            },
        ])?;
    }
    let d = derive(&mut file, budget)?;
    let text = report::render(&mut file.model, &d, format);
    write_output(out, &text)?;
    Ok(ExitCode::SUCCESS)
}
