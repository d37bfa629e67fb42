//! `lagrange derive MODEL [--format text|latex|markdown|json] [--out FILE]`.

use crate::load::{derived, write_output, Failure};
use std::process::ExitCode;

/// Derives and prints the report.
pub fn run(path: &str, format: report::Format, out: Option<&str>) -> Result<ExitCode, Failure> {
    let (mut file, d) = derived(path)?;
    let text = report::render(&mut file.model, &d, format);
    write_output(out, &text)?;
    Ok(ExitCode::SUCCESS)
}
