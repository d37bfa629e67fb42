//! Where each body is and how it is turned: written out (`at … angle …`,
//! `rotation …`), or following from its parent through a joint that places it (a
//! pin's angle about an axis, a slider's travel, a ball joint's rotation). Poses
//! are resolved in dependency order, wherever the statements are in the file.

use crate::build::Builder;
use crate::build::JointFrame;
use crate::clauses::{NameRef, Vector};
use crate::scope;
use crate::source::R;
use crate::statements::{Decl, JointSpec, Kind, Motion, Orientation, RotationKind, RotationSpec};
use mech::geometry::{vector, Axis, Frame, Rotation};
use mech::{Attachment, JointMotion, Placement, Vec3};
use std::collections::HashMap;

/// A body's pose, once resolved.
#[derive(Clone, Debug)]
struct Pose {
    position: Vec3,
    rotation: Option<Rotation>,
}

impl Builder<'_> {
    /// Resolves the pose of every body (indices as declared), and the frame of
    /// every placing joint (by the index of its statement).
    pub(crate) fn place_bodies(&mut self, decls: &[Decl]) -> R<HashMap<usize, JointFrame>> {
        let bodies: Vec<usize> = decls
            .iter()
            .enumerate()
            .filter(|(_, d)| matches!(d.kind, Kind::Particle { .. } | Kind::Body { .. }))
            .map(|(i, _)| i)
            .collect();
        // the placing joint of each body, if any
        let mut placer: HashMap<usize, usize> = HashMap::new();
        for (i, d) in decls.iter().enumerate() {
            if let Kind::Joint {
                child,
                placement: Some(_),
                ..
            } = &d.kind
            {
                if let Ok(Attachment::Body(b)) = self.body_ref(child) {
                    if let Some(&other) = placer.get(&b) {
                        return Err(self.src.err(
                            child.span.clone(),
                            format!(
                                "body `{}` is already placed by the joint on line {}",
                                child.name,
                                self.src.line_of(decls[other].span.start)
                            ),
                            "placed twice",
                            Some("a body hangs from one joint".into()),
                        ));
                    }
                    placer.insert(b, i);
                }
            }
        }
        let mut poses: Vec<Option<Pose>> = vec![None; bodies.len()];
        let mut frames: HashMap<usize, JointFrame> = HashMap::new();
        loop {
            let mut progress = false;
            for (b, &di) in bodies.iter().enumerate() {
                if poses[b].is_some() {
                    continue;
                }
                let d = &decls[di];
                let explicit = match &d.kind {
                    Kind::Particle { at, .. } => at.is_some(),
                    Kind::Body { at, .. } => at.is_some(),
                    _ => false,
                };
                if explicit {
                    if let Some(&j) = placer.get(&b) {
                        let n = d.name.as_ref().map(|n| n.name.clone()).unwrap_or_default();
                        return Err(self.src.err(
                            d.name.as_ref().map_or(d.span.clone(), |n| n.span.clone()),
                            format!(
                                "body `{n}` has a position, and the joint on line {} places it too",
                                self.src.line_of(decls[j].span.start)
                            ),
                            "placed twice",
                            Some(
                                "leave out `at` and the orientation of a body that a joint places"
                                    .into(),
                            ),
                        ));
                    }
                    if let Some(p) = self.explicit_pose(d, &poses)? {
                        poses[b] = Some(p);
                        progress = true;
                    }
                    continue;
                }
                let Some(&j) = placer.get(&b) else {
                    let n = d.name.as_ref().map(|n| n.name.clone()).unwrap_or_default();
                    return Err(self.src.err(
                        d.name.as_ref().map_or(d.span.clone(), |n| n.span.clone()),
                        format!("body `{n}` has no position"),
                        "where is it?",
                        Some("give `at (x, y)` (and `angle` for a body), or place it with a joint: `joint NAME pin PARENT CHILD angle q`".into()),
                    ));
                };
                if let Some((pose, frame)) = self.joint_pose(&decls[j], &poses)? {
                    poses[b] = Some(pose);
                    frames.insert(j, frame);
                    progress = true;
                }
            }
            if poses.iter().all(Option::is_some) {
                break;
            }
            if !progress {
                let b = poses.iter().position(Option::is_none).unwrap_or(0);
                let d = &decls[bodies[b]];
                let n = d.name.as_ref().map(|n| n.name.clone()).unwrap_or_default();
                return Err(self.src.err(
                    d.name.as_ref().map_or(d.span.clone(), |n| n.span.clone()),
                    format!("the placement of body `{n}` depends on itself"),
                    "circular placement",
                    Some("each body is placed from its parent, towards the ground: the joints must form a tree".into()),
                ));
            }
        }
        for (b, pose) in poses.into_iter().enumerate() {
            let pose = pose.unwrap_or_else(|| unreachable!("every pose resolved above"));
            self.model.bodies[b].position = pose.position;
            if !self.model.bodies[b].is_particle() || pose.rotation.is_none() {
                self.model.bodies[b].rotation = pose.rotation;
            } else {
                self.model.bodies[b].frame = pose.rotation;
            }
        }
        Ok(frames)
    }

    /// The pose a body statement writes out; `None` while a body its rotation is
    /// relative to has no pose yet.
    fn explicit_pose(&mut self, d: &Decl, poses: &[Option<Pose>]) -> R<Option<Pose>> {
        let (at, orientation) = match &d.kind {
            Kind::Particle { at: Some(at), .. } => (at, None),
            Kind::Body {
                at: Some(at),
                orientation,
                ..
            } => (at, orientation.as_ref()),
            _ => return Ok(None),
        };
        let rotation = match orientation {
            None if matches!(d.kind, Kind::Particle { .. }) => None,
            None => Some(Rotation::identity(&mut self.model.cx)),
            Some(Orientation::Angle(a)) => {
                let a = self.expr_of(a, &scope::ANGLE)?;
                Some(Rotation::about(&mut self.model.cx, Axis::Z, a))
            }
            Some(Orientation::Rotation(spec)) => {
                let base = match &spec.relative {
                    None => None,
                    Some(r) => match self.frame_of(r, poses)? {
                        Some(f) => Some(f),
                        None => return Ok(None),
                    },
                };
                let rel = self.rotation(spec)?;
                Some(match base {
                    Some(b) => b.then(&mut self.model.cx, &rel),
                    None => rel,
                })
            }
        };
        let position = self.vector_of(at, &scope::POSITION)?;
        Ok(Some(Pose { position, rotation }))
    }

    /// The rotation of body `r` (identity for the ground and particles), once it
    /// has a pose.
    fn frame_of(&mut self, r: &NameRef, poses: &[Option<Pose>]) -> R<Option<Rotation>> {
        match self.body_ref(r)? {
            Attachment::Ground => Ok(Some(Rotation::identity(&mut self.model.cx))),
            Attachment::Body(b) => Ok(poses[b].as_ref().map(|p| {
                p.rotation
                    .clone()
                    .unwrap_or_else(|| Rotation::identity(&mut self.model.cx))
            })),
        }
    }

    /// A rotation as written.
    pub(crate) fn rotation(&mut self, spec: &RotationSpec) -> R<Rotation> {
        match &spec.kind {
            RotationKind::Sequence {
                space,
                axes,
                angles,
            } => {
                let mut steps = Vec::with_capacity(axes.len());
                for (&axis, a) in axes.iter().zip(angles) {
                    steps.push((axis, self.expr_of(a, &scope::ANGLE)?));
                }
                let frame = if *space { Frame::Space } else { Frame::Body };
                Ok(Rotation::sequence(&mut self.model.cx, frame, &steps))
            }
            RotationKind::AxisAngle { axis, angle } => {
                let u = self.vector_of(axis, &scope::DIRECTION)?;
                self.nonzero(u, axis)?;
                let a = self.expr_of(angle, &scope::ANGLE)?;
                Ok(Rotation::axis_angle(&mut self.model.cx, u, a))
            }
        }
    }

    fn nonzero(&mut self, u: Vec3, v: &Vector) -> R<()> {
        if vector::is_zero(&mut self.model.cx, u) {
            return Err(self.src.err(
                v.span.clone(),
                "a direction of zero length",
                "zero vector",
                Some("give a nonzero direction, e.g. `(0, 0, 1)`".into()),
            ));
        }
        Ok(())
    }

    /// The child's pose from a placing joint, with what placed it; `None` while
    /// the parent has no pose yet. The law is `mech::joints::place`: the reader
    /// only reads the joint's points, axis and motion.
    fn joint_pose(&mut self, d: &Decl, poses: &[Option<Pose>]) -> R<Option<(Pose, JointFrame)>> {
        let Kind::Joint {
            spec,
            parent,
            placement: Some(place),
            ..
        } = &d.kind
        else {
            return Ok(None);
        };
        let (r_p, rot_p) = match self.body_ref(parent)? {
            Attachment::Ground => (
                vector::zero(&mut self.model.cx),
                Rotation::identity(&mut self.model.cx),
            ),
            Attachment::Body(b) => match &poses[b] {
                None => return Ok(None),
                Some(p) => (
                    p.position,
                    p.rotation
                        .clone()
                        .unwrap_or_else(|| Rotation::identity(&mut self.model.cx)),
                ),
            },
        };
        let from = match &place.from {
            Some(v) => self.vector_of(v, &scope::POSITION)?,
            None => vector::zero(&mut self.model.cx),
        };
        let to = match &place.to {
            Some(v) => self.vector_of(v, &scope::POSITION)?,
            None => vector::zero(&mut self.model.cx),
        };
        let motion = self.joint_motion(d, spec, &place.motion)?;
        let placement = Placement { from, to, motion };
        let placed = mech::joints::place(&mut self.model.cx, r_p, &rot_p, &placement);
        Ok(Some((
            Pose {
                position: placed.position,
                rotation: Some(placed.rotation),
            },
            JointFrame {
                point: placed.point,
                axis: placed.axis,
                placement,
            },
        )))
    }

    /// What a placing joint's coordinates do, as written.
    fn joint_motion(&mut self, d: &Decl, spec: &JointSpec, motion: &Motion) -> R<JointMotion> {
        match (spec, motion) {
            (JointSpec::Pin { axis }, Motion::Angle(q)) => {
                let axis = match axis {
                    Some(v) => {
                        let a = self.vector_of(v, &scope::DIRECTION)?;
                        self.nonzero(a, v)?;
                        a
                    }
                    None => {
                        let (z, o) = (self.model.cx.zero(), self.model.cx.one());
                        [z, z, o]
                    }
                };
                let angle = self.expr_of(q, &scope::ANGLE)?;
                Ok(JointMotion::Angle { axis, angle })
            }
            (JointSpec::Slider { along }, Motion::Distance(q)) => {
                let u = self.vector_of(along, &scope::DIRECTION)?;
                self.nonzero(u, along)?;
                let distance = self.expr_of(q, &scope::POSITION)?;
                Ok(JointMotion::Distance { along: u, distance })
            }
            (JointSpec::Ball, Motion::Rotation(r)) => Ok(JointMotion::Turn(self.rotation(r)?)),
            _ => {
                let (what, needs) = match spec {
                    JointSpec::Pin { .. } => ("a pin", "`angle`"),
                    JointSpec::Slider { .. } => ("a slider", "`distance`"),
                    JointSpec::Ball => ("a ball joint", "`rotation`"),
                };
                Err(self.src.err(
                    d.span.clone(),
                    format!("{what} places its child with {needs}"),
                    "wrong motion for this joint",
                    None,
                ))
            }
        }
    }
}
