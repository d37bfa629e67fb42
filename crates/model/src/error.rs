//! Diagnostics that point into the model file.

use miette::{NamedSource, SourceSpan};
use std::ops::Range;
use std::sync::Arc;

/// An error in a model file: where (file, line, column, span), what, and a hint.
/// Renders with the offending text underlined through [`miette`].
#[derive(Debug, Clone, thiserror::Error, miette::Diagnostic)]
#[error("{message}")]
#[diagnostic(code(lagrange::model))]
pub struct ModelError {
    /// What is wrong.
    pub message: String,
    /// The file's name as given.
    pub file: String,
    /// 1-based line of the span's start.
    pub line: usize,
    /// 1-based column (in characters) of the span's start.
    pub column: usize,
    /// The offending text.
    pub snippet: String,
    /// Byte range in the file.
    #[label("{label}")]
    pub span: SourceSpan,
    /// Short text shown under the underline.
    pub label: String,
    /// How to fix it.
    #[help]
    pub hint: Option<String>,
    #[source_code]
    source_code: NamedSource<Arc<str>>,
}

impl ModelError {
    /// An error at `span` of `text`.
    pub fn new(
        file: &str,
        text: &Arc<str>,
        span: Range<usize>,
        message: impl Into<String>,
        label: impl Into<String>,
        hint: Option<String>,
    ) -> ModelError {
        let start = span.start.min(text.len());
        let end = span.end.clamp(start, text.len());
        let before = &text[..start];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = text[line_start..start].chars().count() + 1;
        ModelError {
            message: message.into(),
            file: file.to_string(),
            line,
            column,
            snippet: text[start..end].to_string(),
            span: (start, end - start).into(),
            label: label.into(),
            hint,
            source_code: NamedSource::new(file, text.clone()),
        }
    }

    /// `file:line:column: message` on one line (for logs and tests).
    pub fn one_line(&self) -> String {
        format!(
            "{}:{}:{}: {}",
            self.file, self.line, self.column, self.message
        )
    }
}
