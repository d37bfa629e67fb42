//! What a model is made of, as data: its symbols (parameters, definitions,
//! coordinates, inputs), its bodies and the points fixed on them, its joints (with
//! the law of a joint that places its child), joint friction, and the constraints
//! and rolling contacts it declares. No algorithm lives here: the lists are held by
//! [`Model`](crate::Model), the laws computed in [`joints`](crate::joints), the
//! kinematics in [`kinematics`](crate::kinematics).

use crate::geometry::{vector, Mat3, Rotation, Vec3};
use sym::{Context, Id, SymId};

/// Where a part of a model was declared: the index of its statement in the model
/// file, which the model crate maps back to file, line and column. Parts built
/// from Rust have none.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Origin(pub u32);

/// A parameter: a constant of the model, with an optional numeric value.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// Its symbol.
    pub symbol: SymId,
    /// Its value, when given (an exact expression of other parameters' values).
    pub value: Option<Id>,
    /// Its unit as written (`kg`, `N/m`), for reports.
    pub unit: Option<String>,
    /// The unit's dimension (`None` without a unit: unknown).
    pub dimension: Option<sym::Dimension>,
    /// The factor from its unit to SI: the value is stored in SI, and a number
    /// given for it at run time (`--set m=500` with `unit g`) is multiplied by it.
    pub to_si: sym::Scale,
}

/// A derived quantity `let w = m*g`: kept as a symbol in the derivation, replaced by
/// its definition for numbers and comparisons.
#[derive(Clone, Debug)]
pub struct Definition {
    /// The defined symbol.
    pub symbol: SymId,
    /// What it stands for.
    pub value: Id,
}

/// A generalized coordinate with its velocity and acceleration symbols.
#[derive(Clone, Debug)]
pub struct Coordinate {
    /// q
    pub symbol: SymId,
    /// q̇
    pub velocity: SymId,
    /// q̈
    pub acceleration: SymId,
    /// Initial value q(0), if given.
    pub initial: Option<Id>,
    /// Initial rate q̇(0), if given.
    pub initial_rate: Option<Id>,
    /// Where to start solving for q(0) when the constraints determine it.
    pub guess: Option<Id>,
    /// The dimension of q (`None`: unknown).
    pub dimension: Option<sym::Dimension>,
    /// Its unit as written (`deg`, `mm`), for reports.
    pub unit: Option<String>,
    /// The factor from its unit to SI, for q and q̇ alike (values are SI inside;
    /// a number given at run time, `--init th=30` with `unit deg`, is multiplied by it).
    pub to_si: sym::Scale,
}

/// A named input f(t), with an optional default definition in terms of `t`.
#[derive(Clone, Debug)]
pub struct Input {
    /// Its symbol.
    pub symbol: SymId,
    /// Default definition (used by the simulator unless overridden).
    pub definition: Option<Id>,
    /// Its dimension (`None`: unknown).
    pub dimension: Option<sym::Dimension>,
    /// Its unit as written (`kN`), for reports.
    pub unit: Option<String>,
    /// The factor from its unit to SI (a definition given in `kN` is taken times 1000).
    pub to_si: sym::Scale,
}

/// The inertia tensor of a body about its mass centre, in body axes.
#[derive(Clone, Copy, Debug)]
pub struct Inertia {
    /// I_xx, I_yy, I_zz.
    pub moments: Vec3,
    /// I_xy, I_xz, I_yz (the tensor's off-diagonal entries; 0 for principal axes).
    pub products: Vec3,
}

impl Inertia {
    /// The inertia of a planar body turning about z: only I_zz matters.
    pub fn planar(cx: &mut Context, izz: Id) -> Inertia {
        let z = cx.zero();
        Inertia {
            moments: [z, z, izz],
            products: [z, z, z],
        }
    }

    /// Principal moments about the body axes.
    pub fn principal(cx: &mut Context, moments: Vec3) -> Inertia {
        Inertia {
            moments,
            products: vector::zero(cx),
        }
    }

    /// The tensor as a matrix.
    pub fn matrix(&self) -> Mat3 {
        let [a, b, c] = self.moments;
        let [xy, xz, yz] = self.products;
        [[a, xy, xz], [xy, b, yz], [xz, yz, c]]
    }

    /// I ω.
    pub fn apply(&self, cx: &mut Context, w: Vec3) -> Vec3 {
        vector::apply(cx, &self.matrix(), w)
    }

    /// I_zz, the moment of inertia of planar motion.
    pub fn izz(&self) -> Id {
        self.moments[2]
    }
}

/// A particle or a rigid body.
#[derive(Clone, Debug)]
pub struct Body {
    /// Name, unique among bodies.
    pub name: String,
    /// Mass.
    pub mass: Id,
    /// Inertia about the mass centre in body axes (zero for a particle).
    pub inertia: Inertia,
    /// Mass-centre position.
    pub position: Vec3,
    /// Orientation; `None` for a particle.
    pub rotation: Option<Rotation>,
    /// For a particle placed by a joint with a rotation, the joint's frame: it
    /// turns no inertia, but the joints placed from the particle are placed in it.
    pub frame: Option<Rotation>,
    /// Its declaration.
    pub origin: Option<Origin>,
}

impl Body {
    /// A particle has no orientation and no rotational inertia.
    pub fn is_particle(&self) -> bool {
        self.rotation.is_none()
    }

    /// The frame the body's points and children are placed in: its orientation,
    /// or a particle's placing frame.
    pub fn placing_frame(&self) -> Option<&Rotation> {
        self.rotation.as_ref().or(self.frame.as_ref())
    }

    /// The angle about z of a body that turns in the plane.
    pub fn planar_angle(&self) -> Option<Id> {
        self.rotation.as_ref().and_then(Rotation::planar_angle)
    }
}

/// Where something is attached: a body or the ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Attachment {
    /// The fixed ground frame.
    Ground,
    /// A body, by index into [`Model::bodies`].
    Body(usize),
}

/// A named point fixed on a body (or on the ground).
#[derive(Clone, Debug)]
pub struct Point {
    /// Name, unique among points.
    pub name: String,
    /// The body it moves with.
    pub body: Attachment,
    /// Its position in the ground frame.
    pub position: Vec3,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// Kind of a joint.
#[derive(Clone, Debug)]
pub enum JointKind {
    /// A revolute pin turning about an axis fixed in the parent (z for planar models).
    Pin {
        /// The axis in the parent's frame.
        axis: Vec3,
    },
    /// A prismatic slider along a direction fixed in the parent.
    Slider {
        /// Direction of sliding in the parent's frame (need not be unit length).
        axis: Vec3,
    },
    /// A ball joint: the child turns freely about the joint point.
    Ball,
}

/// A joint between a parent (towards the ground) and a child body. The reaction
/// at a joint is the force the parent exerts on the child.
#[derive(Clone, Debug)]
pub struct Joint {
    /// Name, unique among joints.
    pub name: String,
    /// Pin, slider or ball.
    pub kind: JointKind,
    /// The side towards the ground.
    pub parent: Attachment,
    /// The side away from the ground: the reaction is computed on the subtree
    /// hanging from this body.
    pub child: usize,
    /// Location of the joint in the ground frame (for a joint closing a loop,
    /// the parent's point of it).
    pub position: Vec3,
    /// For a joint that closes a loop (its child already hangs from another
    /// joint): the joint's point in each body's frame. The joint then holds the
    /// two points together by constraints, and its reaction is minus their
    /// multipliers.
    pub closure: Option<Closure>,
    /// For a joint that places its child (`angle`, `distance` or `rotation` in a
    /// model file): the law it places it by, which [`joints::place`](crate::joints::place)
    /// applied to give the child's pose and which the recursive right-hand side
    /// reads again ([`tree_form`](crate::tree_form)). `None` for a joint between
    /// bodies whose poses are written out.
    pub placement: Option<Placement>,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// How a joint places its child: from the parent's mass centre to the joint
/// (`from`, parent axes), the joint's own motion, then from the joint to the
/// child's mass centre (`to` is the joint's point in the child's axes, from its
/// mass centre). The child's pose is r = r_p + R_p (from + travel) − R to,
/// R = R_p R_rel, with the travel and R_rel of the motion
/// ([`joints::local_law`](crate::joints::local_law)).
#[derive(Clone, Debug)]
pub struct Placement {
    /// The joint's point on the parent, in its axes from its mass centre (for
    /// the ground: ground coordinates).
    pub from: Vec3,
    /// The joint's point on the child, in its axes from its mass centre.
    pub to: Vec3,
    /// What the joint's coordinates do.
    pub motion: JointMotion,
}

/// The motion a placing joint allows, in its parent's axes.
#[derive(Clone, Debug)]
pub enum JointMotion {
    /// A pin: turned by `angle` about `axis`.
    Angle {
        /// The axis in the parent's axes (need not be unit length).
        axis: Vec3,
        /// The angle (an expression of the coordinates).
        angle: Id,
    },
    /// A slider: moved by `distance` along `along`.
    Distance {
        /// The direction in the parent's axes (need not be unit length).
        along: Vec3,
        /// The distance (an expression of the coordinates).
        distance: Id,
    },
    /// A ball joint: turned by a rotation relative to the parent.
    Turn(Rotation),
}

/// The two body-fixed points that a loop-closing joint holds together.
#[derive(Clone, Copy, Debug)]
pub struct Closure {
    /// The point in the parent's frame, from its mass centre (for the ground,
    /// in ground coordinates).
    pub from: Vec3,
    /// The point in the child's frame, from its mass centre.
    pub to: Vec3,
}

/// How the normal force of joint friction is taken from the joint reaction.
#[derive(Clone, Debug)]
pub enum NormalForce {
    /// N = R · u, the reaction's component along a direction (the lecture's model
    /// for a pin: along the rod, from its mass centre to the pivot; for a slider
    /// in the plane, perpendicular to the sliding direction).
    Along(Vec3),
    /// N = |R⊥|, the reaction's part perpendicular to the joint's axis (a journal
    /// bearing, or a slider in space).
    Resultant,
}

/// Coulomb friction in a joint: for a pin, a moment of magnitude μ e |N| opposing
/// the relative rotation; for a slider, a force of magnitude μ |N| opposing the
/// relative sliding; N from the joint reaction.
#[derive(Clone, Debug)]
pub struct Friction {
    /// Index into [`Model::joints`].
    pub joint: usize,
    /// Kinetic friction coefficient μ (μ_k).
    pub coefficient: Id,
    /// Static coefficient μ_s ≥ μ_k, when it differs from μ.
    pub static_coefficient: Option<Id>,
    /// Pin radius e (pins only).
    pub radius: Option<Id>,
    /// How N is found.
    pub normal: NormalForce,
    /// Symbol standing for the sliding direction in the sliding-mode equations.
    pub direction: SymId,
    /// Its declaration.
    pub origin: Option<Origin>,
}

impl Friction {
    /// The lever of the friction effort: e for a pin, 1 for a slider.
    pub fn lever(&self, cx: &mut Context) -> Id {
        self.radius.unwrap_or_else(|| cx.one())
    }
}

/// What a constraint holds to zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConstraintKind {
    /// g(q, t) = 0.
    Holonomic,
    /// a(q, t)·q̇ + b(q, t) = 0, linear in the rates.
    Rate,
}

/// A constraint of the model.
#[derive(Clone, Debug)]
pub struct Constraint {
    /// Its name (the CSV columns are `lambda_NAME` and `g_NAME`).
    pub name: String,
    /// Holonomic or on the rates.
    pub kind: ConstraintKind,
    /// g(q, t), or the rate expression a·q̇ + b.
    pub expression: Id,
    /// The multiplier's symbol λ.
    pub multiplier: SymId,
    /// Where its force acts, when it acts at points (a rolling contact, a joint
    /// closing a loop); empty for a constraint between coordinates, whose force
    /// acts through them only.
    pub forces: Vec<ConstraintForce>,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// A constraint force at a point: −λ·`direction` on `body` at `point`, so that
/// its generalized force is −λ·direction·∂v/∂q̇, matching −Aᵀλ when
/// direction·v is the constraint's velocity form.
#[derive(Clone, Copy, Debug)]
pub struct ConstraintForce {
    /// The body it acts on.
    pub body: Attachment,
    /// Where, in the ground frame.
    pub point: Vec3,
    /// The unit direction whose component of the point's velocity is constrained.
    pub direction: Vec3,
}

/// A wheel that rolls without slipping on a fixed plane: the velocity of its
/// contact point is zero. The contact point is the point of the rim nearest the
/// plane; a disk whose axis is `axis` (body frame) and whose centre is its mass
/// centre.
#[derive(Clone, Debug)]
pub struct Rolling {
    /// Its name (its constraints are `NAME_1`, `NAME_2`).
    pub name: String,
    /// The rolling body.
    pub body: usize,
    /// The rim's radius.
    pub radius: Id,
    /// The disk's axis in body axes.
    pub axis: Vec3,
    /// The plane's unit normal (pointing away from the ground).
    pub normal: Vec3,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// A unilateral contact: a gap g(q, t) that must stay ≥ 0 (a point above a floor,
/// a pendulum on the near side of a wall, a joint within its limits). While the
/// gap is open nothing acts; in resting contact a force λ ≥ 0 along the gap's
/// gradient holds it at zero (and lets go where it would pull); at an impact an
/// impulse Λ ≥ 0 changes the rates at once, by Newton's restitution law with
/// coefficient e, and with friction by Coulomb's law on the tangential impulse.
#[derive(Clone, Debug)]
pub struct Contact {
    /// Its name (the CSV columns are `gap_NAME`, `impulse_NAME`, `lambda_NAME`,
    /// `mode_NAME`).
    pub name: String,
    /// g(q, t), which must stay ≥ 0.
    pub gap: Id,
    /// Newton's coefficient of restitution e, 0 ≤ e ≤ 1: the normal velocity
    /// after an impact is −e times the one before.
    pub restitution: Id,
    /// Coulomb's friction coefficient μ at the contact, when it has friction
    /// (contacts at a point of a planar model only).
    pub friction: Option<Id>,
    /// Where its force acts, for a point against a surface; `None` for a gap
    /// written as an expression (its force acts through the coordinates only).
    pub point: Option<ContactPoint>,
    /// λ: the normal force while in resting contact.
    pub multiplier: SymId,
    /// Λ: the normal impulse of an impact.
    pub impulse: SymId,
    /// With friction: the tangential force and impulse (λ_t, Λ_t).
    pub tangential: Option<(SymId, SymId)>,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// The point of a contact and the surface it must stay on the outer side of:
/// the contact force on `body` at `point` is λ n (+ λ_t t with friction), and
/// its opposite acts on `surface` at the same place.
#[derive(Clone, Copy, Debug)]
pub struct ContactPoint {
    /// The body of the point.
    pub body: Attachment,
    /// Where the contact is, in the ground frame (for a point with a radius, the
    /// point of its rim nearest the surface).
    pub point: Vec3,
    /// The body the surface is fixed in (or the ground).
    pub surface: Attachment,
    /// The surface's unit normal, pointing to the side the point stays on.
    pub normal: Vec3,
    /// The unit tangent of a planar contact, (n_y, −n_x, 0): the direction of
    /// the tangential force λ_t and of the sliding velocity.
    pub tangent: Vec3,
}
