//! What can stop the pipeline, as values: a model error with its place in the
//! file, a derivation that cannot be done, a system that cannot be built, an
//! option out of range. Each client shows them its own way (the CLI with the
//! offending text underlined, Python as typed exceptions).

/// Why the pipeline stopped.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The model file could not be read.
    #[error("cannot read `{path}`: {message}")]
    Io {
        /// The path tried.
        path: String,
        /// The system's message.
        message: String,
    },
    /// Something in the model file, shown at its place: a statement that cannot
    /// be read, one whose derivation fails, a constraint the initial state cannot
    /// meet, a value rule broken by the values given.
    #[error("{}", .0.one_line())]
    Model(Box<model::ModelError>),
    /// The derivation failed for a reason no statement holds.
    #[error("{file}: {error}")]
    Derive {
        /// The model file.
        file: String,
        /// Why.
        error: mech::DeriveError,
    },
    /// The system could not be built from the derivation with the settings given.
    #[error("{0}")]
    Setup(sim::SetupError),
    /// An analysis (linearization, equilibria) that cannot be done on this
    /// model or at this point.
    #[error("{file}: {error}")]
    Analysis {
        /// The model file.
        file: String,
        /// Why.
        error: analysis::AnalysisError,
    },
    /// The user asked the work to stop (Ctrl-C, a host's interrupt).
    #[error("interrupted")]
    Interrupted,
    /// A value given for an option or a name is not acceptable.
    #[error("{option}: {message}")]
    Invalid {
        /// The option (`--t-end`, `--input f`, `set`).
        option: String,
        /// What is wrong, and what would be right.
        message: String,
    },
}

impl Error {
    /// An [`Error::Invalid`].
    pub fn invalid(option: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Invalid {
            option: option.into(),
            message: message.into(),
        }
    }

    /// A setup error, shown at the statement it concerns where it names one (a
    /// constraint that cannot be met, a quantity whose rule the values break).
    pub fn setup(file: &model::ModelFile, e: sim::SetupError) -> Error {
        match &e {
            sim::SetupError::BrokenRule(broken) => {
                Error::Model(Box::new(file.rule_error(broken, "given at run time")))
            }
            sim::SetupError::Constraint {
                origin: Some(origin),
                ..
            } => match file.constraint_error(*origin, e.to_string()) {
                Some(d) => Error::Model(Box::new(d)),
                None => Error::Setup(e),
            },
            sim::SetupError::Contact {
                origin: Some(origin),
                ..
            } => match file.contact_error(*origin, e.to_string()) {
                Some(d) => Error::Model(Box::new(d)),
                None => Error::Setup(e),
            },
            _ => Error::Setup(e),
        }
    }
}

impl From<model::LoadError> for Error {
    fn from(e: model::LoadError) -> Error {
        match e {
            model::LoadError::Io { path, message } => Error::Io { path, message },
            model::LoadError::Model(m) => Error::Model(m),
        }
    }
}

impl From<model::ModelError> for Error {
    fn from(e: model::ModelError) -> Error {
        Error::Model(Box::new(e))
    }
}
