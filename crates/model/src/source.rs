//! The text being read and how its errors are made.

use crate::error::ModelError;
use std::ops::Range;
use std::sync::Arc;

/// A model file's name and text: every diagnostic is made from it.
#[derive(Clone, Debug)]
pub(crate) struct Source {
    pub file: String,
    pub text: Arc<str>,
}

/// Results of the reader.
pub(crate) type R<T> = Result<T, ModelError>;

impl Source {
    /// An error at `span`.
    pub fn err(
        &self,
        span: Range<usize>,
        message: impl Into<String>,
        label: impl Into<String>,
        hint: Option<String>,
    ) -> ModelError {
        ModelError::new(&self.file, &self.text, span, message, label, hint)
    }

    /// 1-based line of a byte offset.
    pub fn line_of(&self, offset: usize) -> usize {
        self.text[..offset.min(self.text.len())]
            .matches('\n')
            .count()
            + 1
    }
}
