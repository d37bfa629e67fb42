//! Errors of compilation and simulation: what, when and where.

/// The model cannot be simulated as given (before any step is taken).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// A parameter (or other symbol) has no numeric value.
    #[error("`{name}` has no value: give one in the model (`parameter {name} = …`) or with `--set {name}=…`")]
    MissingValue {
        /// The symbol.
        name: String,
    },
    /// An input has no definition.
    #[error("input `{name}` has no definition: give one in the model (`input {name} = …`) or with `--input {name}=EXPR`")]
    MissingInput {
        /// The input.
        name: String,
    },
    /// A `--set`, `--init` or `--input` names nothing in the model.
    #[error("`{name}` is not a {what} of the model{hint}")]
    UnknownName {
        /// The name given.
        name: String,
        /// What was expected (parameter, coordinate, input).
        what: &'static str,
        /// A suggestion, with leading punctuation, or empty.
        hint: String,
    },
    /// A value is not a finite number.
    #[error("{what} is not a finite number")]
    NotFinite {
        /// What it is.
        what: String,
    },
    /// An expression could not be compiled.
    #[error("cannot compile {what}: {message}")]
    Compile {
        /// What was being compiled.
        what: String,
        /// Why not.
        message: String,
    },
}

/// The simulation stopped: why, at which time, in which state.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// M q̈ = f could not be solved.
    #[error("singular mass matrix at t = {t} (state {state})")]
    SingularMassMatrix {
        /// Time.
        t: f64,
        /// The state, printed as `name = value` pairs.
        state: String,
    },
    /// A NaN or infinity appeared.
    #[error("{what} is not finite at t = {t} (state {state})")]
    NotFinite {
        /// What became non-finite.
        what: String,
        /// Time.
        t: f64,
        /// The state.
        state: String,
    },
    /// The step size fell below its floor.
    #[error("step size {h:e} fell below its floor at t = {t} (state {state}): the problem may be stiff (try --method ros2) or singular")]
    StepSizeTooSmall {
        /// Time.
        t: f64,
        /// The last step size tried.
        h: f64,
        /// The state.
        state: String,
    },
    /// Too many mode switches in a short time (chattering).
    #[error("more than {limit} friction events: stopped at t = {t} (chattering?)")]
    TooManyEvents {
        /// Time.
        t: f64,
        /// The limit.
        limit: usize,
    },
    /// Neither sign of the normal force gives a consistent sliding motion.
    #[error("no consistent sliding motion at joint `{joint}` at t = {t} (the friction is too large for this configuration)")]
    InconsistentFriction {
        /// The joint.
        joint: String,
        /// Time.
        t: f64,
    },
    /// Writing output failed.
    #[error("cannot write output: {0}")]
    Output(String),
}
