//! `lagrange derive MODEL [--format text|latex|markdown|json] [--out FILE]
//! [--eliminate] [--independent Q1,Q2,…]`.

use crate::load::{derive, load, BudgetArgs, Failure};
use crate::outputs::write_output;
use std::process::ExitCode;

/// Whether (and in which coordinates) to add the minimal equations.
pub struct Minimal {
    /// `--eliminate` or `--independent` given.
    pub wanted: bool,
    /// `--independent`, as written.
    pub independent: Option<String>,
}

/// Derives and prints the report.
pub fn run(
    path: &str,
    format: report::Format,
    out: Option<&str>,
    minimal: Minimal,
    budget: BudgetArgs,
) -> Result<ExitCode, Failure> {
    let mut file = load(path)?;
    if let Some(out) = out {
        crate::outputs::check_output(&file.file, out)?;
    }
    let mut d = derive(&mut file, budget)?;
    if minimal.wanted {
        let chosen = match &minimal.independent {
            Some(list) => Some(independent_coordinates(&file.model, list)?),
            None => None,
        };
        mech::constraints::eliminate_dependent(&mut file.model, &mut d, chosen.as_deref())
            .map_err(|e| Failure::Input(format!("{}: {e}", file.file)))?;
    }
    let text = report::render(&mut file.model, &d, format);
    write_output(out, &text)?;
    Ok(ExitCode::SUCCESS)
}

/// The indices of the coordinates named in `--independent`.
fn independent_coordinates(model: &mech::Model, list: &str) -> Result<Vec<usize>, Failure> {
    let names: Vec<String> = model
        .coordinates
        .iter()
        .map(|c| model.cx.symbol(c.symbol).name.clone())
        .collect();
    let mut out = Vec::new();
    for word in list.split(',').map(str::trim).filter(|w| !w.is_empty()) {
        let Some(i) = names.iter().position(|n| n == word) else {
            let hint = sym::suggest(word, names.iter().map(String::as_str))
                .map(|s| format!(" (did you mean `{s}`?)"))
                .unwrap_or_default();
            return Err(Failure::Input(format!(
                "--independent: `{word}` is not a coordinate{hint}; the coordinates are {}",
                names.join(", ")
            )));
        };
        if out.contains(&i) {
            return Err(Failure::Input(format!(
                "--independent: `{word}` is named twice"
            )));
        }
        out.push(i);
    }
    Ok(out)
}
