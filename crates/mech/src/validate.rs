//! Checks a model before deriving: every coordinate moves some body, every body
//! has mass, the joints form a tree, friction sits in joints that move, springs
//! and dampers join points that can separate. Each check returns indices, so that
//! the model-file reader can point at the statement and [`derive`](crate::derive)
//! can refuse a model built in Rust.

use crate::error::DeriveError;
use crate::loads::relative_angle;
use crate::model::{Attachment, DamperKind, Model, SpringKind};

/// Index of the first coordinate that no body's position or angle depends on.
pub fn unused_coordinate(model: &Model) -> Option<usize> {
    (0..model.coordinates.len()).find(|&i| {
        let q = model.coordinates[i].symbol;
        !model.bodies.iter().any(|b| {
            b.position
                .iter()
                .chain(std::iter::once(&b.angle))
                .any(|&e| model.cx.depends_on(e, q))
        })
    })
}

/// Index of the first body whose mass is identically zero.
pub fn massless_body(model: &mut Model) -> Option<usize> {
    (0..model.bodies.len()).find(|&b| {
        let m = model.bodies[b].mass;
        model.cx.is_zero(m)
    })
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

/// The first way in which the joints fail to form a tree, if any.
pub fn joint_problem(model: &Model) -> Option<JointProblem> {
    let mut parent_joint: Vec<Option<usize>> = vec![None; model.bodies.len()];
    for (j, joint) in model.joints.iter().enumerate() {
        if joint.parent == Attachment::Body(joint.child) {
            return Some(JointProblem::SelfJoint { joint: j });
        }
        if let Some(first) = parent_joint[joint.child] {
            return Some(JointProblem::TwoParents { joint: j, first });
        }
        parent_joint[joint.child] = Some(j);
    }
    // walking up from any body must reach the ground within |bodies| steps
    for (j, joint) in model.joints.iter().enumerate() {
        let mut at = joint.parent;
        for _ in 0..=model.bodies.len() {
            match at {
                Attachment::Ground => break,
                Attachment::Body(b) if b == joint.child => {
                    return Some(JointProblem::Cycle { joint: j });
                }
                Attachment::Body(b) => match parent_joint[b] {
                    Some(pj) => at = model.joints[pj].parent,
                    None => break,
                },
            }
        }
    }
    None
}

/// Index (into the frictions) of the first friction in a joint whose relative
/// angle never changes: there is nothing for it to resist.
pub fn friction_without_rotation(model: &mut Model) -> Option<usize> {
    (0..model.frictions.len()).find(|&k| {
        let j = model.frictions[k].joint;
        let phi = relative_angle(model, j);
        let coords: Vec<_> = model.coordinates.iter().map(|c| c.symbol).collect();
        let t = model.cx.time();
        !coords
            .iter()
            .chain(std::iter::once(&t))
            .any(|&q| model.cx.depends_on(phi, q))
    })
}

/// A spring or damper whose two points are always at the same place (so that the
/// direction of its force is undefined).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CoincidentPoints {
    /// Index into the springs.
    Spring(usize),
    /// Index into the dampers.
    Damper(usize),
}

/// The first spring or damper `between` two points that coincide identically.
pub fn coincident_points(model: &mut Model) -> Option<CoincidentPoints> {
    let pairs: Vec<(CoincidentPoints, usize, usize)> = model
        .springs
        .iter()
        .enumerate()
        .filter_map(|(i, s)| match s.kind {
            SpringKind::Between(a, b) => Some((CoincidentPoints::Spring(i), a, b)),
            SpringKind::On(_) => None,
        })
        .chain(
            model
                .dampers
                .iter()
                .enumerate()
                .filter_map(|(i, d)| match d.kind {
                    DamperKind::Between(a, b) => Some((CoincidentPoints::Damper(i), a, b)),
                    _ => None,
                }),
        )
        .collect();
    pairs.into_iter().find_map(|(what, a, b)| {
        let (pa, pb) = (model.points[a].position, model.points[b].position);
        let same = (0..2).all(|k| model.cx.equivalent(pa[k], pb[k]));
        same.then_some(what)
    })
}

/// Runs every check.
pub fn validate(model: &mut Model) -> Result<(), DeriveError> {
    if model.coordinates.is_empty() {
        return Err(DeriveError::NoCoordinates);
    }
    if let Some(i) = unused_coordinate(model) {
        return Err(DeriveError::UnusedCoordinate {
            coordinate: model.cx.symbol(model.coordinates[i].symbol).name.clone(),
        });
    }
    if let Some(b) = massless_body(model) {
        return Err(DeriveError::MasslessBody {
            body: model.bodies[b].name.clone(),
        });
    }
    if let Some(p) = joint_problem(model) {
        let joint = match p {
            JointProblem::SelfJoint { joint }
            | JointProblem::TwoParents { joint, .. }
            | JointProblem::Cycle { joint } => joint,
        };
        return Err(DeriveError::NotATree {
            joint: model.joints[joint].name.clone(),
            problem: p,
        });
    }
    if let Some(k) = friction_without_rotation(model) {
        let j = model.frictions[k].joint;
        return Err(DeriveError::FrictionWithoutRotation {
            joint: model.joints[j].name.clone(),
        });
    }
    if let Some(c) = coincident_points(model) {
        let what = match c {
            CoincidentPoints::Spring(_) => "spring",
            CoincidentPoints::Damper(_) => "damper",
        };
        return Err(DeriveError::CoincidentPoints { what });
    }
    Ok(())
}
