//! Why an analysis could not be made.

/// Errors of equilibria, linearization and modes.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AnalysisError {
    /// Joint friction is not smooth where the joint is at rest.
    #[error("the model has Coulomb friction in a joint, which is not smooth at rest: equilibria and linearization need a model without joint friction")]
    Friction,
    /// Constraints would need the minimal form.
    #[error("the model has constraints: equilibria and linearization are for models in independent coordinates (write the model in them, or use `derive --eliminate` to see the minimal equations)")]
    Constraints,
    /// M is singular at the point.
    #[error("the mass matrix is singular at the operating point")]
    SingularMass,
    /// Something is undefined (a division by zero) at the point.
    #[error("the equations are undefined at the operating point (a division by zero)")]
    Undefined,
    /// A value the analysis needs is missing.
    #[error("{0}")]
    Missing(String),
}
