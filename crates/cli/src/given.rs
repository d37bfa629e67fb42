//! `check --given HAND`: reads the user's derivation and checks it step by
//! step against ours (its document is `report::check::document`).

use crate::load::Failure;
use mech::verify::StepResult;

/// The hand derivation at `path`, read against `file`'s model, with how each
/// of its steps compares to the derivation `d`.
pub fn verify(
    file: &mut model::ModelFile,
    d: &mech::Derivation,
    path: &str,
) -> Result<(model::HandFile, Vec<StepResult>), Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::Io(format!("cannot read `{path}`: {e}")))?;
    let hand = file.read_hand(path, &text).map_err(Failure::model)?;
    let results = mech::verify::verify(&mut file.model, d, &hand.steps);
    Ok((hand, results))
}
