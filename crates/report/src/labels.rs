//! The names and display forms every section of a derivation's document
//! shares: labels with a body's or a contact's name, symbols as text and
//! LaTeX, expressions in display form.

use crate::document::Label;
use mech::Model;
use sym::{latex_name, unicode_name, Id, SymId};

/// A label with a name as its subscript: `J_floor`, `J_{\\mathrm{floor}}`.
pub(crate) fn body_label(prefix_text: &str, prefix_latex: &str, body: &str) -> Label {
    Label::new(
        format!("{prefix_text}_{body}"),
        format!(
            "{prefix_latex}_{{\\mathrm{{{}}}}}",
            body.replace('_', "\\_")
        ),
    )
}

/// A symbol as LaTeX.
pub(crate) fn sym_latex(model: &Model, s: SymId) -> String {
    let sym = model.cx.symbol(s);
    sym.latex.clone().unwrap_or_else(|| latex_name(&sym.name))
}

/// A symbol as Unicode text.
pub(crate) fn sym_text(model: &Model, s: SymId) -> String {
    unicode_name(&model.cx.symbol(s).name)
}

/// Puts `e` in display form, like terms collected.
pub(crate) fn show(model: &mut Model, e: Id) -> Id {
    let d = model.cx.display_form(e);
    model.cx.collect_like(d)
}
