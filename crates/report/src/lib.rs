//! # report — every result as one document, in every format
//!
//! A producer builds a [`Document`]: the derivation ([`document`], in the
//! lecture's order: positions, velocities, T, V, L, the Lagrange terms, Q, the
//! equations, the mass-matrix form, reactions, friction), `check` and a hand
//! derivation checked step by step ([`check::document`]), and outside this
//! crate the linearization and the equilibria (`analysis`). Any document
//! renders ([`render_document`]) as Unicode text, LaTeX, Markdown, an HTML
//! fragment or JSON (its [`Data`], in the schema of `docs/json-schema.md`).
//!
//! ```
//! let mut f = model::read_model("p.lag", "coordinate x\nparticle p mass m at (x, 0)\nparameter m").unwrap();
//! let d = mech::derive(&mut f.model).unwrap();
//! let text = report::render(&mut f.model, &d, report::Format::Text);
//! assert!(text.contains("T = m·x\u{307}²/2")); // ẋ: x with a combining dot
//! let doc = report::document(&mut f.model, &d);
//! let json = report::render_document(&mut f.model.cx, &doc, report::Format::Json);
//! assert!(json.starts_with("{\n  \"schema\": \"lagrange-derivation/1\""));
//! ```
//!
//! Layers, each file importing only those above it: `data` and `document` (what
//! a document is), `inline` (its sentences in each format), the renderers
//! (`render`: text, LaTeX, Markdown; `html`; `json`), the producers
//! (`derivation` with `derivation_data`, `check`).

mod data;
mod document;
mod inline;
mod labels;
mod render;

mod contacts;
mod derivation;
mod derivation_data;
mod drawing;
mod hamiltonian;
pub mod html;
mod json;
pub mod tex;
mod units;

pub mod check;

pub use data::Data;
pub use derivation_data::SCHEMA;
pub use document::{Document, Inline, Item, Label, Mark, Section};
pub use drawing::{Drawing, Marker, MarkerKind, Shape};
pub use hamiltonian::HamiltonSide;
pub use inline::line_column;
pub use json::to_value as json_value;
pub use render::{
    latex as render_latex, markdown as render_markdown, number, text as render_text, tick_label,
};
pub use units::ColumnUnits;

/// Output formats of a [`Document`].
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
    /// An HTML fragment with MathML equations ([`html::fragment`]).
    Html,
}

/// Every format, in the order of [`Format`].
pub const FORMATS: [Format; 5] = [
    Format::Text,
    Format::Latex,
    Format::Markdown,
    Format::Json,
    Format::Html,
];

impl Format {
    /// The format's name: `text`, `latex`, `markdown`, `json`, `html`.
    ///
    /// ```
    /// assert_eq!(report::Format::Markdown.name(), "markdown");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Format::Text => "text",
            Format::Latex => "latex",
            Format::Markdown => "markdown",
            Format::Json => "json",
            Format::Html => "html",
        }
    }
}

/// Any document in the chosen format.
///
/// ```
/// let mut f = model::read_model("p.lag", "coordinate x\nparticle p mass m at (x, 0)\nparameter m").unwrap();
/// let d = mech::derive(&mut f.model).unwrap();
/// let doc = report::document(&mut f.model, &d);
/// for format in report::FORMATS {
///     let out = report::render_document(&mut f.model.cx, &doc, format);
///     assert!(out.contains("Equations of motion") || format == report::Format::Json);
/// }
/// ```
pub fn render_document(cx: &mut sym::Context, doc: &Document, format: Format) -> String {
    match format {
        Format::Text => render::text(cx, doc),
        Format::Latex => render::latex(cx, doc),
        Format::Markdown => render::markdown(cx, doc),
        Format::Json => json::json(cx, doc),
        Format::Html => html::fragment(cx, doc),
    }
}

/// The derivation's document, reactions shown with q̈ eliminated too (for
/// systems small enough to solve symbolically).
pub fn document(model: &mut mech::Model, d: &mech::Derivation) -> Document {
    let d = with_eliminated_reactions(model, d);
    derivation::build(model, &d)
}

/// The derivation's document with Hamilton's side after it (`derive
/// --hamiltonian`, `--routh`): the momenta, the Legendre transform, H,
/// Hamilton's equations, the conserved quantities with their reasons and
/// Routh's reduction, each as far as `side` has it; the JSON gains the keys
/// `hamiltonian`, `conserved` and `routhian`.
///
/// ```
/// let mut f = model::read_model("p.lag", "parameter m\nparameter l\nparameter g\ncoordinate th\n\
///     particle bob mass m at (l*sin(th), -l*cos(th))\ngravity g").unwrap();
/// let d = mech::derive(&mut f.model).unwrap();
/// let h = mech::hamiltonian(&mut f.model, &d).unwrap();
/// let c = mech::conserved(&mut f.model, &d);
/// let side = report::HamiltonSide { hamiltonian: Some(&h), conserved: Some(&c), routhian: None };
/// let doc = report::hamilton_document(&mut f.model, &d, side);
/// let text = report::render_document(&mut f.model.cx, &doc, report::Format::Text);
/// assert!(text.contains("Hamilton's equations"));
/// assert!(text.contains("h is conserved"));
/// ```
pub fn hamilton_document(
    model: &mut mech::Model,
    d: &mech::Derivation,
    side: HamiltonSide,
) -> Document {
    let doc = document(model, d);
    hamiltonian::extend(model, doc, side)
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
    let doc = document(model, d);
    render_document(&mut model.cx, &doc, format)
}
