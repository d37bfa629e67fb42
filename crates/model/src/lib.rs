//! # model — the lagrange model-file format
//!
//! A model file declares a planar mechanical system in short statements, one per
//! line (see `docs/model-format.md`). [`read_model`] turns the text into a
//! [`mech::Model`]; every problem is a [`ModelError`] naming file, line and column
//! with the offending text and a hint.
//!
//! ```
//! let text = "
//! parameter m = 1
//! parameter l = 2
//! parameter g = 9.81
//! coordinate theta = 0.3
//! particle bob mass m at (l*sin(theta), -l*cos(theta))
//! gravity g
//! ";
//! let mut file = model::read_model("pendulum.lag", text).unwrap();
//! let d = mech::derive(&mut file.model).unwrap();
//! assert_eq!(file.model.cx.to_plain(d.forcing[0]), "-g*l*m*sin(theta)");
//!
//! let err = model::read_model("bad.lag", "coordinate x\nparticle p mass m at (x, 0)").unwrap_err();
//! assert_eq!(err.one_line(), "bad.lag:2:17: unknown symbol `m`");
//! ```

// Diagnostics carry their source snippet and are built once, on the error path.
#![allow(clippy::result_large_err)]

mod build;
mod clauses;
mod contact;
mod dimensions;
mod error;
pub mod generate;
mod hand;
mod placement;
mod reader;
mod scope;
mod source;
mod statements;
mod syntax;
mod units;

pub use clauses::{CLAUSES, STATEMENTS};
pub use dimensions::{DimensionProblem, DimensionReport};
pub use error::ModelError;
pub use hand::HandFile;
pub use reader::{read_model, ModelFile};
pub use sym::{edit_distance, suggest};

/// Reads a model file from disk. When `path` does not exist but `path.lag` does,
/// reads that.
pub fn load(path: &str) -> Result<ModelFile, LoadError> {
    let p = std::path::Path::new(path);
    let actual = if !p.exists() && std::path::Path::new(&format!("{path}.lag")).exists() {
        format!("{path}.lag")
    } else {
        path.to_string()
    };
    let text = std::fs::read_to_string(&actual).map_err(|e| LoadError::Io {
        path: actual.clone(),
        message: e.to_string(),
    })?;
    read_model(&actual, &text).map_err(|e| LoadError::Model(Box::new(e)))
}

/// Why a model file could not be loaded.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum LoadError {
    /// The file could not be read.
    #[error("cannot read `{path}`: {message}")]
    Io {
        /// The path tried.
        path: String,
        /// The system's message.
        message: String,
    },
    /// The file has an error.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Model(Box<ModelError>),
}
