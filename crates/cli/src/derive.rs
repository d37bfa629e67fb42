//! `lagrange derive MODEL [--format text|latex|markdown|json] [--out FILE]
//! [--eliminate] [--independent Q1,Q2,…] [--hamiltonian] [--routh Q1,Q2,…]`.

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

/// Whether to add Hamilton's side and Routh's reduction.
pub struct Hamilton {
    /// `--hamiltonian` given.
    pub hamiltonian: bool,
    /// `--routh`, as written.
    pub routh: Option<String>,
}

/// Derives and prints the report.
pub fn run(
    path: &str,
    format: report::Format,
    out: Option<&str>,
    minimal: Minimal,
    hamilton: Hamilton,
    budget: BudgetArgs,
) -> Result<ExitCode, Failure> {
    let mut file = load(path)?;
    if let Some(out) = out {
        crate::outputs::check_output(&file.file, out)?;
    }
    let mut d = derive(&mut file, budget)?;
    if minimal.wanted {
        let chosen = match &minimal.independent {
            Some(list) => Some(coordinates(&file.model, list, "--independent")?),
            None => None,
        };
        mech::constraints::eliminate_dependent(&mut file.model, &mut d, chosen.as_deref())
            .map_err(|e| Failure::Input(format!("{}: {e}", file.file)))?;
    }
    let text = if hamilton.hamiltonian || hamilton.routh.is_some() {
        hamilton_side(&mut file, &d, &hamilton, format)?
    } else {
        report::render(&mut file.model, &d, format)
    };
    write_output(out, &text)?;
    Ok(ExitCode::SUCCESS)
}

/// The derivation with Hamilton's side and Routh's reduction, as asked.
fn hamilton_side(
    file: &mut model::ModelFile,
    d: &mech::Derivation,
    hamilton: &Hamilton,
    format: report::Format,
) -> Result<String, Failure> {
    let failed = |file: &model::ModelFile, e: mech::DeriveError| {
        Failure::Input(format!("{}: {e}", file.file))
    };
    let h = if hamilton.hamiltonian {
        Some(mech::hamiltonian(&mut file.model, d).map_err(|e| failed(file, e))?)
    } else {
        None
    };
    let routh = match &hamilton.routh {
        Some(list) => {
            let cyclic = coordinates(&file.model, list, "--routh")?;
            Some(mech::routhian(&mut file.model, d, &cyclic).map_err(|e| failed(file, e))?)
        }
        None => None,
    };
    let c = mech::conserved(&mut file.model, d);
    let side = report::HamiltonSide {
        hamiltonian: h.as_ref(),
        conserved: Some(&c),
        routhian: routh.as_ref(),
    };
    let doc = report::hamilton_document(&mut file.model, d, side);
    Ok(report::render_document(&mut file.model.cx, &doc, format))
}

/// The indices of the coordinates named in `flag`'s list.
fn coordinates(model: &mech::Model, list: &str, flag: &str) -> Result<Vec<usize>, Failure> {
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
                "{flag}: `{word}` is not a coordinate{hint}; the coordinates are {}",
                names.join(", ")
            )));
        };
        if out.contains(&i) {
            return Err(Failure::Input(format!("{flag}: `{word}` is named twice")));
        }
        out.push(i);
    }
    Ok(out)
}
