//! # report — the derivation shown step by step
//!
//! [`render`] gives the derivation of a model in the lecture's order (positions,
//! velocities, T, V, L, the Lagrange terms, Q, the equations, the mass-matrix
//! form, reactions, friction) as Unicode text, LaTeX, Markdown or JSON.
//!
//! ```
//! let mut f = model::read_model("p.lag", "coordinate x\nparticle p mass m at (x, 0)\nparameter m").unwrap();
//! let d = mech::derive(&mut f.model).unwrap();
//! let text = report::render(&mut f.model, &d, report::Format::Text);
//! assert!(text.contains("T = m·x\u{307}²/2")); // ẋ: x with a combining dot
//! ```

mod document;
mod drawing;
pub mod html;
mod json;
mod render;
pub mod tex;
mod units;

pub use document::{build as build_document, Document, Item, Label, Section};
pub use drawing::{Drawing, Marker, MarkerKind, Shape};
pub use units::ColumnUnits;
pub mod check;
pub use json::{to_json, SCHEMA};
pub use render::{
    latex as render_latex, markdown as render_markdown, number, text as render_text, tick_label,
};

/// Output formats of [`render`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Unicode text for a terminal.
    Text,
    /// A LaTeX document.
    Latex,
    /// Markdown with `$$` math.
    Markdown,
    /// JSON (`docs/json-schema.md`).
    Json,
}

/// The derivation's document, reactions shown with q̈ eliminated too (for
/// systems small enough to solve symbolically).
pub fn document(model: &mut mech::Model, d: &mech::Derivation) -> Document {
    let d = with_eliminated_reactions(model, d);
    document::build(model, &d)
}

fn with_eliminated_reactions(model: &mut mech::Model, d: &mech::Derivation) -> mech::Derivation {
    let mut d = d.clone();
    if d.reactions.iter().any(|r| r.eliminated.is_none()) {
        mech::eliminate_accelerations(model, &mut d);
    }
    d
}

/// The derivation in the chosen format (reactions are shown with q̈ eliminated
/// too, for systems small enough to solve symbolically).
pub fn render(model: &mut mech::Model, d: &mech::Derivation, format: Format) -> String {
    let d = &with_eliminated_reactions(model, d);
    match format {
        Format::Json => {
            let v = to_json(model, d);
            let mut s = serde_json::to_string_pretty(&v).unwrap_or_default();
            s.push('\n');
            s
        }
        Format::Text => {
            let doc = document::build(model, d);
            render::text(&model.cx, &doc)
        }
        Format::Latex => {
            let doc = document::build(model, d);
            render::latex(&mut model.cx, &doc)
        }
        Format::Markdown => {
            let doc = document::build(model, d);
            render::markdown(&mut model.cx, &doc)
        }
    }
}
