//! What every report is made of, whatever its format: a [`Document`] of titled
//! [`Section`]s of [`Item`]s (equations, matrices, statements, marked spans of
//! the user's text, a verdict) and its [`Data`] for machines. The producers
//! (the derivation, `check`, the linearization, the equilibria) build one; the
//! renderers turn any of them into text, LaTeX, Markdown, HTML or JSON.

use crate::data::Data;
use std::ops::Range;
use std::sync::Arc;
use sym::{Id, SymId};

/// The left-hand side of a displayed equation, in each notation.
#[derive(Clone, Debug)]
pub struct Label {
    /// Unicode, for terminals and Markdown prose.
    pub text: String,
    /// LaTeX math.
    pub latex: String,
}

impl Label {
    /// A label with its Unicode and LaTeX forms.
    ///
    /// ```
    /// let l = report::Label::new("M₀", "M_0");
    /// assert_eq!(l.latex, "M_0");
    /// ```
    pub fn new(text: impl Into<String>, latex: impl Into<String>) -> Label {
        Label {
            text: text.into(),
            latex: latex.into(),
        }
    }
}

/// A piece of a sentence: words, a name, an expression.
#[derive(Clone, Debug)]
pub enum Inline {
    /// Words (Unicode; LaTeX sets the mathematics in them as math).
    Text(String),
    /// A name of the model or a step (`X`, `position rod`): plain in text, code
    /// in Markdown and LaTeX.
    Name(String),
    /// The user's text or a file name: in backquotes in text and Markdown,
    /// typewriter in LaTeX.
    Code(String),
    /// An expression, typeset (Unicode in text and Markdown, math in LaTeX).
    Math(Id),
    /// An expression in the model file's syntax (code in every format).
    Plain(Id),
    /// A dimension (`m·s⁻¹`), typeset.
    Dimension(sym::Dimension),
    /// In text, the piece padded to this many characters so that a column of
    /// them lines up; as the piece elsewhere.
    Aligned(Box<Inline>, usize),
}

impl Inline {
    /// Words.
    ///
    /// ```
    /// assert!(matches!(report::Inline::text("agrees"), report::Inline::Text(t) if t == "agrees"));
    /// ```
    pub fn text(s: impl Into<String>) -> Inline {
        Inline::Text(s.into())
    }

    /// `self` padded to `width` characters in text.
    ///
    /// ```
    /// let x = report::Inline::Name("X".into()).aligned(10);
    /// assert!(matches!(x, report::Inline::Aligned(_, 10)));
    /// ```
    pub fn aligned(self, width: usize) -> Inline {
        Inline::Aligned(Box::new(self), width)
    }
}

/// A span of the user's text (a model or a hand derivation) marked: text shows
/// it as a diagnostic (`message` its header, `label` under the span); Markdown
/// and LaTeX show `message` and the statement around it with the span in bold
/// or underlined.
#[derive(Clone, Debug)]
pub struct Mark {
    /// The file's name as given.
    pub file: String,
    /// The file's whole text.
    pub source: Arc<str>,
    /// The statement around the span (byte range in `source`).
    pub context: Range<usize>,
    /// What is marked (byte range in `source`).
    pub span: Range<usize>,
    /// What was found there, in a sentence.
    pub message: Vec<Inline>,
    /// A short label for the marked text.
    pub label: String,
}

/// One displayed item.
#[derive(Clone, Debug)]
pub enum Item {
    /// `label = expression`.
    Scalar(Label, Id),
    /// `label = (x, y)` or `(x, y, z)`.
    Vector(Label, Vec<Id>),
    /// `label = ` a 3×3 matrix (a rotation).
    Matrix(Label, [[Id; 3]; 3]),
    /// `lhs = rhs`, both expressions.
    Relation(Id, Id),
    /// A sentence of explanation.
    Note(String),
    /// `label = ` a matrix of any shape.
    Table(Label, Vec<Vec<Id>>),
    /// `label = ` a matrix of numbers (shown to 6 significant digits).
    Numbers(Label, Vec<Vec<f64>>),
    /// `M q̈ = f`.
    MatrixForm {
        /// Rows of M.
        mass: Vec<Vec<Id>>,
        /// q̈ symbols.
        accelerations: Vec<SymId>,
        /// f.
        forcing: Vec<Id>,
    },
    /// A paragraph of words, names and expressions.
    Paragraph(Vec<Inline>),
    /// One statement of a list (what was checked and how it came out), at a
    /// depth of nesting (0 the outermost).
    Fact {
        /// Depth of nesting.
        level: usize,
        /// The statement.
        text: Vec<Inline>,
    },
    /// A span of the user's text marked.
    Mark(Mark),
    /// The outcome of the whole document.
    Verdict {
        /// Did everything hold?
        holds: bool,
        /// In words, lower case: "all checks passed".
        text: String,
    },
}

/// A titled group of items (an empty title: a group without a heading).
#[derive(Clone, Debug)]
pub struct Section {
    /// Heading.
    pub title: String,
    /// Contents.
    pub items: Vec<Item>,
}

/// A whole report.
#[derive(Clone, Debug)]
pub struct Document {
    /// Title (the model's name).
    pub title: String,
    /// What the document is of the model: "Equations of motion", "Linearization".
    pub subject: String,
    /// What follows the title in the heading (" by Lagrange's equations"), if anything.
    pub method: Option<String>,
    /// Sections in order.
    pub sections: Vec<Section>,
    /// The same for machines: what the JSON renderer writes (its layout is
    /// each producer's schema, `docs/json-schema.md`).
    pub data: Data,
}
