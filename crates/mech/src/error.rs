//! Errors of the derivation.

use crate::parts::Origin;
use sym::StopReason;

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
    /// The joints do not form a tree hanging from the ground.
    #[error("the joints do not form a tree at joint `{joint}` ({})", describe_joint_problem(.problem))]
    NotATree {
        /// The joint where it shows.
        joint: String,
        /// How.
        problem: JointProblem,
    },
    /// Friction in a joint whose relative motion is identically zero.
    #[error("joint `{joint}` does not move (its relative rate is identically zero): there is no motion for its friction to resist")]
    FrictionWithoutMotion {
        /// The joint.
        joint: String,
    },
    /// A coordinate carries no inertia: its row of M is identically zero.
    #[error("coordinate `{coordinate}` moves nothing that has inertia: its row of the mass matrix is zero")]
    NoInertia {
        /// The coordinate.
        coordinate: String,
    },
    /// An equation is not linear in the accelerations (cannot form M q̈ = f).
    #[error("the equation of `{coordinate}` is not linear in the accelerations: {detail}")]
    NotLinearInAccelerations {
        /// The coordinate whose equation it is.
        coordinate: String,
        /// Which acceleration appears nonlinearly.
        detail: String,
    },
    /// A constraint on the rates is not linear in them.
    #[error("the constraint `{constraint}` is not linear in the rates: {detail}")]
    NotLinearInRates {
        /// The constraint.
        constraint: String,
        /// Which rate appears nonlinearly.
        detail: String,
    },
    /// A constraint that no rate enters: it constrains nothing that moves.
    #[error("the constraint `{constraint}` involves no coordinate")]
    EmptyConstraint {
        /// The constraint.
        constraint: String,
    },
    /// A constraint whose gradient is a combination of the earlier ones': its
    /// multiplier is not determined.
    #[error("the constraint `{constraint}` repeats {}: its gradient is a combination of theirs, so it constrains nothing more and its multiplier is not determined", earlier.as_ref().map_or("the constraints before it".to_string(), |e| format!("`{e}` (it is a multiple of it)")))]
    RepeatedConstraint {
        /// The constraint.
        constraint: String,
        /// The earlier one it is a multiple of, when it is one.
        earlier: Option<String>,
    },
    /// Two constraints with one name (a declared one and one a rolling contact or
    /// a loop-closing joint generates).
    #[error("two constraints are named `{name}` (a rolling contact `R` makes `R_1`, `R_2`; a joint `J` closing a loop makes `J_x`, `J_y`, `J_z`)")]
    DuplicateConstraint {
        /// The name.
        name: String,
    },
    /// A joint that closes a loop in a way not supported.
    #[error("joint `{joint}` closes a loop: {detail}")]
    LoopJoint {
        /// The joint.
        joint: String,
        /// Why it cannot.
        detail: String,
    },
    /// A rolling body without an orientation.
    #[error("`{name}` rolls a particle: a rolling wheel is a body with an orientation")]
    RollingParticle {
        /// The rolling contact.
        name: String,
    },
    /// A wheel whose height above the plane does not follow from its coordinates.
    #[error("the wheel of `{name}` does not stay on its plane by its coordinates alone: write its height so that its rim touches the plane (for a disk leaning by θ, the centre is r·cos θ above it)")]
    RollingHeight {
        /// The rolling contact.
        name: String,
    },
    /// The minimal equations could not be formed.
    #[error("cannot eliminate the dependent coordinates: {detail}")]
    Elimination {
        /// Why not.
        detail: String,
    },
    /// The model has no Hamiltonian form here.
    #[error("no Hamiltonian form: {reason}")]
    NoHamiltonianForm {
        /// Why not.
        reason: String,
    },
    /// Routh's reduction cannot be made as asked.
    #[error("cannot reduce by Routh's method: {detail}")]
    Routh {
        /// Why not.
        detail: String,
    },
    /// An element's contribution is undefined (a division by zero).
    #[error("{what} is undefined (a division by zero)")]
    Undefined {
        /// What was being derived.
        what: String,
        /// The statement it came from.
        origin: Option<Origin>,
    },
    /// The symbolic work exceeded its budget.
    #[error("stopped while deriving {what}: {reason}")]
    Budget {
        /// What was being derived.
        what: String,
        /// The statement it came from, when one can be named.
        origin: Option<Origin>,
        /// Which limit was reached.
        reason: StopReason,
    },
}

impl DeriveError {
    /// The statement the error points at, when it has one.
    pub fn origin(&self) -> Option<Origin> {
        match self {
            DeriveError::Undefined { origin, .. } | DeriveError::Budget { origin, .. } => *origin,
            _ => None,
        }
    }
}

impl DeriveError {
    /// The statement the error points at: its own, or that of the joint, body,
    /// constraint or rolling contact it names in `model`.
    pub fn origin_in(&self, model: &crate::model::Model) -> Option<Origin> {
        if let Some(o) = self.origin() {
            return Some(o);
        }
        let joint = |name: &str| model.joints.iter().find(|j| j.name == name)?.origin;
        let constraint = |name: &str| {
            model
                .constraints
                .iter()
                .find(|c| c.name == name)
                .and_then(|c| c.origin)
                .or_else(|| {
                    // a generated one: NAME_1 of a rolling contact, NAME_x of a joint
                    let (base, _) = name.rsplit_once('_')?;
                    model
                        .rolling
                        .iter()
                        .find(|r| r.name == base)
                        .and_then(|r| r.origin)
                        .or_else(|| joint(base))
                })
        };
        let rolling = |name: &str| model.rolling.iter().find(|r| r.name == name)?.origin;
        match self {
            DeriveError::NotATree { joint: j, .. } | DeriveError::LoopJoint { joint: j, .. } => {
                joint(j)
            }
            DeriveError::FrictionWithoutMotion { joint: j } => model
                .frictions
                .iter()
                .find(|f| model.joints.get(f.joint).is_some_and(|x| &x.name == j))
                .and_then(|f| f.origin)
                .or_else(|| joint(j)),
            DeriveError::MasslessBody { body } => {
                model.bodies.iter().find(|b| &b.name == body)?.origin
            }
            DeriveError::NotLinearInRates { constraint: c, .. }
            | DeriveError::EmptyConstraint { constraint: c }
            | DeriveError::RepeatedConstraint { constraint: c, .. }
            | DeriveError::DuplicateConstraint { name: c } => constraint(c),
            DeriveError::RollingParticle { name } | DeriveError::RollingHeight { name } => {
                rolling(name)
            }
            _ => None,
        }
    }
}

/// Why the joints do not form a tree (a forest of trees hanging from the ground).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointProblem {
    /// The joint's parent and child are one body.
    SelfJoint {
        /// The joint.
        joint: usize,
    },
    /// A body is the child of two joints.
    TwoParents {
        /// The second joint naming it as child.
        joint: usize,
        /// The first one.
        first: usize,
    },
    /// Following parents from this joint's child comes back to it.
    Cycle {
        /// A joint on the cycle.
        joint: usize,
    },
}

fn describe_joint_problem(p: &JointProblem) -> &'static str {
    match p {
        JointProblem::SelfJoint { .. } => "it joins a body to itself",
        JointProblem::TwoParents { .. } => "its child already hangs from another joint",
        JointProblem::Cycle { .. } => "following parents from it leads back to its child",
    }
}

/// Fails with [`DeriveError::Budget`] when the symbolic work has stopped on its
/// budget, or [`DeriveError::Undefined`] when one of `values` is undefined,
/// naming `what`.
pub(crate) fn settled(
    cx: &sym::Context,
    values: &[sym::Id],
    what: impl FnOnce() -> String,
    origin: Option<Origin>,
) -> Result<(), DeriveError> {
    if let Some(reason) = cx.stop_reason() {
        return Err(DeriveError::Budget {
            what: what(),
            origin,
            reason,
        });
    }
    if values.iter().any(|&v| cx.is_undefined(v)) {
        return Err(DeriveError::Undefined {
            what: what(),
            origin,
        });
    }
    Ok(())
}
