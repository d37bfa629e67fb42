//! Errors of the derivation.

/// Why a model could not be derived.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DeriveError {
    /// The model has no generalized coordinates.
    #[error("the model declares no generalized coordinates")]
    NoCoordinates,
    /// No body moves with this coordinate: its equation would be 0 = 0.
    #[error("no body depends on coordinate `{coordinate}`")]
    UnusedCoordinate {
        /// The coordinate's name.
        coordinate: String,
    },
    /// A body's mass is zero.
    #[error("body `{body}` has zero mass")]
    MasslessBody {
        /// The body's name.
        body: String,
    },
    /// An equation is not linear in the accelerations (cannot form M q̈ = f).
    #[error("the equation of `{coordinate}` is not linear in the accelerations: {detail}")]
    NotLinearInAccelerations {
        /// The coordinate whose equation it is.
        coordinate: String,
        /// Which acceleration appears nonlinearly.
        detail: String,
    },
}
