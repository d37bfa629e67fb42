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
use rustc_hash::FxHashSet;
use sym::SymId;

/// Index of the first coordinate that no body's position or orientation depends
/// on. One walk over the poses' shared expression graph, each node visited once:
/// linear in the model's size (a chain's poses share their terms), however many
/// coordinates there are.
///
/// ```
/// let mut m = mech::Model::new("m");
/// let x = m.coordinate("x");
/// m.coordinate("unused");
/// let (one, zero) = (m.cx.one(), m.cx.zero());
/// m.add_particle("p", one, [x, zero]);
/// assert_eq!(mech::unused_coordinate(&m), Some(1));
/// ```
pub fn unused_coordinate(model: &Model) -> Option<usize> {
    use std::sync::atomic::Ordering;
    let key = pose_key(model);
    if model.poses_checked.load(Ordering::Relaxed) == key {
        return None;
    }
    let roots = model.bodies.iter().flat_map(|b| {
        let rotation = b
            .rotation
            .iter()
            .flat_map(|r| r.matrix.into_iter().flatten());
        b.position.into_iter().chain(rotation)
    });
    let used = symbols_of(&model.cx, roots);
    let unused =
        (0..model.coordinates.len()).find(|&i| !used.contains(&model.coordinates[i].symbol));
    if unused.is_none() {
        model.poses_checked.store(key, Ordering::Relaxed);
    }
    unused
}

/// A fingerprint of what [`unused_coordinate`] looks at: the poses' expressions
/// (equal expressions are one id) and the coordinates; never 0.
fn pose_key(model: &Model) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = rustc_hash::FxHasher::default();
    for b in &model.bodies {
        b.position.hash(&mut h);
        b.rotation.as_ref().map(|r| r.matrix).hash(&mut h);
    }
    for c in &model.coordinates {
        c.symbol.hash(&mut h);
    }
    h.finish() | 1
}

/// Every symbol the expressions `roots` use, each shared node visited once.
fn symbols_of(cx: &sym::Context, roots: impl Iterator<Item = sym::Id>) -> FxHashSet<SymId> {
    let mut seen: FxHashSet<sym::Id> = FxHashSet::default();
    let mut out = FxHashSet::default();
    let mut stack: Vec<sym::Id> = roots.collect();
    while let Some(x) = stack.pop() {
        if !seen.insert(x) {
            continue;
        }
        if let sym::Node::Sym(s) = cx.node(x) {
            out.insert(*s);
        }
        stack.extend(cx.children(x));
    }
    out
}

/// Index of the first body whose mass is identically zero.
pub fn massless_body(model: &mut Model) -> Option<usize> {
    (0..model.bodies.len()).find(|&b| {
        let m = model.bodies[b].mass;
        model.cx.is_zero(m)
    })
}

/// The first way in which the joints fail to form a tree, if any (for a cycle,
/// the first joint on one). Linear in the number of joints: each body's chain of
/// parents is followed once.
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
    // each body has at most one parent: the bodies on a cycle are found by
    // following parents with three colours (unseen, on the current walk, done)
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        Unseen,
        Walking,
        Done,
    }
    let parent_of = |b: usize| match parent_joint[b].map(|pj| model.joints[pj].parent) {
        Some(Attachment::Body(p)) => Some(p),
        _ => None,
    };
    let mut mark = vec![Mark::Unseen; model.bodies.len()];
    let mut on_cycle = vec![false; model.bodies.len()];
    for start in 0..model.bodies.len() {
        let mut walk = Vec::new();
        let mut at = Some(start);
        while let Some(b) = at {
            match mark[b] {
                Mark::Done => break,
                Mark::Walking => {
                    // the walk came back to b: b and the bodies after it close the cycle
                    let from = walk.iter().position(|&w| w == b).unwrap_or(0);
                    for &w in &walk[from..] {
                        on_cycle[w] = true;
                    }
                    break;
                }
                Mark::Unseen => {
                    mark[b] = Mark::Walking;
                    walk.push(b);
                    at = parent_of(b);
                }
            }
        }
        for w in walk {
            mark[w] = Mark::Done;
        }
    }
    (0..model.joints.len())
        .find(|&j| model.joints[j].closure.is_none() && on_cycle[model.joints[j].child])
        .map(|joint| JointProblem::Cycle { joint })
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
