//! Checks a model before deriving: every coordinate moves some body, every body
//! has mass, the joints form a tree, friction sits in joints that move. Each
//! check returns indices, so that the model-file reader can point at the
//! statement and [`derive`](crate::derive) can refuse a model built in Rust.

use crate::error::DeriveError;
pub use crate::error::JointProblem;
use crate::kinematics::body_kinematics;
use crate::model::Model;
use crate::motion::BodyKinematics;
use crate::motion::Scene;
use crate::parts::Attachment;

/// Index of the first coordinate that no body's position or orientation depends on.
pub fn unused_coordinate(model: &Model) -> Option<usize> {
    (0..model.coordinates.len()).find(|&i| {
        let q = model.coordinates[i].symbol;
        !model.bodies.iter().any(|b| {
            let rotation = b
                .rotation
                .iter()
                .flat_map(|r| r.matrix.into_iter().flatten());
            b.position
                .into_iter()
                .chain(rotation)
                .any(|e| model.cx.depends_on(e, q))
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

/// The first way in which the joints fail to form a tree, if any.
pub fn joint_problem(model: &Model) -> Option<JointProblem> {
    let mut parent_joint: Vec<Option<usize>> = vec![None; model.bodies.len()];
    for (j, joint) in model.joints.iter().enumerate() {
        if joint.parent == Attachment::Body(joint.child) {
            return Some(JointProblem::SelfJoint { joint: j });
        }
        if joint.closure.is_some() {
            continue;
        }
        if let Some(first) = parent_joint[joint.child] {
            return Some(JointProblem::TwoParents { joint: j, first });
        }
        parent_joint[joint.child] = Some(j);
    }
    // walking up from any body must reach the ground within |bodies| steps
    for (j, joint) in model.joints.iter().enumerate() {
        if joint.closure.is_some() {
            continue;
        }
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
/// motion is identically zero (or that has no single relative rate, a ball
/// joint): there is nothing for it to resist.
pub fn friction_without_motion(model: &mut Model, kin: Option<&[BodyKinematics]>) -> Option<usize> {
    if model.frictions.is_empty() {
        return None;
    }
    let owned;
    let kin = match kin {
        Some(k) => k,
        None => {
            owned = body_kinematics(model);
            &owned
        }
    };
    (0..model.frictions.len()).find(|&k| {
        let j = model.frictions[k].joint;
        let mut s = Scene {
            cx: &mut model.cx,
            bodies: &model.bodies,
            kinematics: kin,
            joints: &model.joints,
        };
        match crate::joints::relative_rate(&mut s, j) {
            Some(w) => model.cx.is_zero(w),
            None => true,
        }
    })
}

/// Runs the checks that need no kinematics.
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
    Ok(())
}
