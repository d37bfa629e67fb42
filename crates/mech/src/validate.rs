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

/// What a point of body `body` at `position` (ground frame) moves with relative
/// to the body: the first coordinate, input or `t` that its place in the body's
/// axes, Rᵀ(r_P − r_G), depends on (R = I for a particle, which does not turn);
/// `None` for a point fixed in the body. Both derivations take such a point as
/// a material point of the body — the virtual work through ∂r_P/∂q, Newton–Euler
/// through v_G + ω × (r_P − r_G) — and the two agree only where it is one.
/// Symbolic first; a dependence that simplification leaves is confirmed
/// numerically (the place changed by one symbol at random points).
///
/// ```
/// let mut m = mech::Model::new("disk");
/// let x = m.coordinate("x");
/// let th = m.coordinate("th");
/// let (one, zero) = (m.cx.one(), m.cx.zero());
/// let r = m.cx.parse("r").unwrap();
/// let disk = m.add_rigid_body("disk", one, one, [x, r], th);
/// // the top of the disk, written as where it is now: it does not turn with the disk
/// let drifts = mech::point_drift(&mut m, disk, [x, zero, zero]);
/// assert_eq!(drifts, m.cx.as_symbol(th));
/// // the same place written through the disk's angle is fixed in it
/// let p = [m.cx.parse("x + r*sin(th)").unwrap(), m.cx.parse("r - r*cos(th)").unwrap(), zero];
/// assert_eq!(mech::point_drift(&mut m, disk, p), None);
/// ```
pub fn point_drift(model: &mut Model, body: usize, position: crate::Vec3) -> Option<SymId> {
    use crate::geometry::vector;
    let b = &model.bodies[body];
    let (centre, rotation) = (b.position, b.rotation.as_ref().map(|r| r.matrix));
    let position = position.map(|e| model.expand_definitions(e));
    let centre = centre.map(|e| model.expand_definitions(e));
    let cx = &mut model.cx;
    let arm = vector::sub(cx, position, centre);
    let local = match rotation {
        Some(r) => {
            let r = r.map(|row| row.map(|e| model.expand_definitions(e)));
            vector::apply(&mut model.cx, &vector::transpose(&r), arm)
        }
        None => arm,
    };
    let local = vector::simplified(&mut model.cx, local);
    let time = model.cx.time();
    let moving: Vec<SymId> = model
        .coordinates
        .iter()
        .map(|c| c.symbol)
        .chain(model.inputs.iter().map(|i| i.symbol))
        .chain([time])
        .collect();
    let candidates: Vec<SymId> = moving
        .iter()
        .copied()
        .filter(|&s| local.iter().any(|&e| model.cx.depends_on(e, s)))
        .collect();
    candidates
        .into_iter()
        .find(|&s| changes_with(&model.cx, &local, s))
}

/// Does `v` change when `s` alone changes, at random points? Every other symbol
/// is drawn once per point (parameters positive, as lengths under roots are).
fn changes_with(cx: &sym::Context, v: &crate::Vec3, s: SymId) -> bool {
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move || {
        // xorshift64*: reproducible points
        seed ^= seed >> 12;
        seed ^= seed << 25;
        seed ^= seed >> 27;
        (seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    };
    let symbols = symbols_of(cx, v.iter().copied());
    (0..3).any(|_| {
        let mut values: rustc_hash::FxHashMap<SymId, f64> = symbols
            .iter()
            .filter(|&&x| !matches!(cx.symbol(x).kind, sym::SymbolKind::Constant(_)))
            .map(|&x| {
                let u = next();
                let value = match cx.symbol(x).kind {
                    sym::SymbolKind::Parameter => 0.5 + u,
                    _ => 2.0 * u - 1.0,
                };
                (x, value)
            })
            .collect();
        let at = |values: &rustc_hash::FxHashMap<SymId, f64>| {
            v.map(|e| cx.eval(e, &|x| values.get(&x).copied()))
        };
        let before = at(&values);
        values.insert(s, 2.0 * next() - 1.0);
        let after = at(&values);
        before.iter().zip(&after).any(|(a, b)| {
            a.is_finite() && b.is_finite() && (a - b).abs() > 1e-9 * (1.0 + a.abs().max(b.abs()))
        })
    })
}
