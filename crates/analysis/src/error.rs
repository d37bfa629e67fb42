//! Why an analysis could not be made.

/// Errors of equilibria, linearization and modes.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// Joint friction is not smooth where the joint is at rest.
    #[error("the model has Coulomb friction in a joint, which is not smooth at rest: equilibria and linearization need a model without joint friction")]
    Friction,
    /// Equilibria are searched in independent coordinates only.
    #[error("the model has constraints: equilibria are searched for models in independent coordinates (linearize it about a point on its constraints with --about, or write the model in independent coordinates)")]
    Constraints,
    /// The operating point is off a constraint.
    #[error("the operating point is not on the constraint `{name}` (its residual there is {residual:e}): give every coordinate and rate it involves with --about")]
    OffConstraint {
        /// The constraint's name.
        name: String,
        /// Its residual (position, or rates) at the point.
        residual: f64,
    },
    /// The constraints' rows of A are dependent at the point.
    #[error("the constraints are not independent at the operating point: no coordinates can be eliminated there")]
    DependentConstraints,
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
