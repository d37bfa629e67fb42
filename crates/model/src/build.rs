//! Typed statements into a [`mech::Model`]: bodies first, then points, joints and
//! the elements that refer to them, each expression built against the role it
//! plays, one method per statement kind.

use crate::clauses::{Expr, NameRef, Vector};
use crate::scope::{self, Role, Scope};
use crate::source::{Source, R};
use crate::statements::{
    Closure, Decl, InertiaSpec, JointSpec, Kind, MomentValue, Moments, Normal, Place, PointPlace,
    Target,
};
use mech::elements::{
    AppliedForce, AppliedMoment, Damper, DamperTarget, GeneralizedForce, Gravity, Potential,
    Spring, SpringTarget, TorsionSpring,
};
use mech::geometry::{vector, Rotation};
use mech::{
    Anchor, Attachment, Body, Friction, Inertia, Joint, JointKind, Model, NormalForce, Origin,
    Point, Vec3,
};
use std::collections::HashMap;
use std::ops::Range;
use sym::{suggest, Id, SymId};

/// What a placing joint found: the joint's point on the child and its axis, in
/// the ground frame, and the law it placed the child by.
#[derive(Clone, Debug)]
pub(crate) struct JointFrame {
    pub point: Vec3,
    pub axis: Vec3,
    pub placement: mech::Placement,
}

/// The name tables of the declarations (index = declaration order).
#[derive(Clone, Debug, Default)]
pub(crate) struct Tables {
    pub bodies: HashMap<String, usize>,
    pub points: HashMap<String, usize>,
    pub joints: HashMap<String, usize>,
    /// Coordinates by name, for loads that act on a coordinate.
    pub coordinates: HashMap<String, SymId>,
}

pub(crate) struct Builder<'a> {
    pub src: &'a Source,
    pub scope: &'a Scope,
    pub tables: &'a Tables,
    pub model: &'a mut Model,
    /// Numeric values of the parameters that have one, for sign checks.
    pub values: HashMap<SymId, f64>,
    /// The statement that declared gravity, once one has.
    pub gravity: Option<Range<usize>>,
    /// The statement being built.
    pub origin: Option<Origin>,
    /// Where each of the model's value rules was written.
    pub rule_spans: Vec<Range<usize>>,
}

impl Builder<'_> {
    pub(crate) fn expr_of(&mut self, e: &Expr, role: &Role) -> R<Id> {
        self.scope.build(self.src, &mut self.model.cx, e, role)
    }

    /// A vector of two components (z = 0) or three.
    pub(crate) fn vector_of(&mut self, v: &Vector, role: &Role) -> R<Vec3> {
        if !(2..=3).contains(&v.parts.len()) {
            return Err(self.src.err(
                v.span.clone(),
                format!(
                    "expected a vector `(x, y)` or `(x, y, z)`: found {} components",
                    v.parts.len()
                ),
                "not a vector",
                Some("a vector has two components (in the plane) or three".into()),
            ));
        }
        let mut out = vector::zero(&mut self.model.cx);
        for (k, p) in v.parts.iter().enumerate() {
            out[k] = self.expr_of(p, role)?;
        }
        match &v.scale {
            None => Ok(out),
            Some(s) => {
                let s = self.expr_of(s, role)?;
                Ok(vector::scale(&mut self.model.cx, s, out))
            }
        }
    }

    pub(crate) fn body_ref(&self, n: &NameRef) -> R<Attachment> {
        if n.name == "ground" {
            return Ok(Attachment::Ground);
        }
        self.tables
            .bodies
            .get(&n.name)
            .map(|&b| Attachment::Body(b))
            .ok_or_else(|| {
                let hint = suggest(
                    &n.name,
                    self.tables
                        .bodies
                        .keys()
                        .map(String::as_str)
                        .chain(["ground"]),
                )
                .map(|s| format!("did you mean `{s}`?"))
                .unwrap_or_else(|| "declare it with `body` or `particle`, or use `ground`".into());
                self.src.err(
                    n.span.clone(),
                    format!("unknown body `{}`", n.name),
                    "not a body",
                    Some(hint),
                )
            })
    }

    pub(crate) fn point_ref(&self, n: &NameRef) -> R<usize> {
        self.tables.points.get(&n.name).copied().ok_or_else(|| {
            let hint = suggest(&n.name, self.tables.points.keys().map(String::as_str))
                .map(|s| format!("did you mean `{s}`?"))
                .unwrap_or_else(|| {
                    format!("declare it, e.g. `point {} on BODY at (x, y)`", n.name)
                });
            self.src.err(
                n.span.clone(),
                format!("unknown point `{}`", n.name),
                "not a point",
                Some(hint),
            )
        })
    }

    fn joint_ref(&self, n: &NameRef) -> R<usize> {
        self.tables.joints.get(&n.name).copied().ok_or_else(|| {
            let hint = suggest(&n.name, self.tables.joints.keys().map(String::as_str))
                .map(|s| format!("did you mean `{s}`?"))
                .unwrap_or_else(|| {
                    format!(
                        "declare it, e.g. `joint {} pin PARENT CHILD at (x, y)`",
                        n.name
                    )
                });
            self.src.err(
                n.span.clone(),
                format!("unknown joint `{}`", n.name),
                "not a joint",
                Some(hint),
            )
        })
    }

    fn anchor(&self, p: usize) -> Anchor {
        let p = &self.model.points[p];
        Anchor {
            body: p.body,
            position: p.position,
        }
    }

    /// The value of a constant expression with the model's parameter values, when
    /// every parameter in it has one.
    pub(crate) fn numeric(&mut self, e: Id) -> Option<f64> {
        let e = self.model.expand_definitions(e);
        let v = self.model.cx.eval(e, &|s| self.values.get(&s).copied());
        v.is_finite().then_some(v)
    }

    /// Records that quantity `v`, written at `span`, must keep `bound` whatever
    /// values are given later.
    pub(crate) fn rule(&mut self, v: Id, bound: mech::Bound, what: String, span: Range<usize>) {
        self.model.value_rules.push(mech::ValueRule {
            quantity: v,
            bound,
            what,
            origin: self.origin,
        });
        self.rule_spans.push(span);
    }

    /// A quantity that cannot be negative (a stiffness, a coefficient).
    pub(crate) fn not_negative(&mut self, e: &Expr, role: &Role, what: &str) -> R<Id> {
        let v = self.expr_of(e, role)?;
        self.rule(
            v,
            mech::Bound::NonNegative,
            what.to_string(),
            e.span.clone(),
        );
        match self.numeric(v) {
            Some(x) if x < 0.0 => Err(self.src.err(
                e.span.clone(),
                format!("{what} is negative ({x} with the parameter values given)"),
                "negative",
                Some(format!("{what} must be zero or positive")),
            )),
            _ => Ok(v),
        }
    }

    /// Builds the statement `d` (number `index` in the file); `frames` holds what
    /// the placing joints found.
    pub fn statement(
        &mut self,
        d: &Decl,
        index: usize,
        frames: &HashMap<usize, JointFrame>,
    ) -> R<()> {
        let origin = Some(Origin(index as u32));
        self.origin = origin;
        let name = d.name.as_ref().map(|n| n.name.clone()).unwrap_or_default();
        match &d.kind {
            Kind::Particle { mass, .. } => self.particle(name, mass, origin),
            Kind::Body { mass, inertia, .. } => self.body(name, mass, inertia, origin),
            Kind::Point { on, place } => self.point(name, on, place, origin),
            Kind::Joint {
                spec,
                parent,
                child,
                at,
                closure,
                ..
            } => self.joint(
                name,
                spec,
                (parent, child),
                at.as_ref(),
                closure.as_deref(),
                frames.get(&index),
                origin,
            ),
            Kind::Gravity { g, along } => self.gravity(d, g, along.as_ref(), origin),
            Kind::Spring {
                stiffness,
                length,
                target,
            } => self.spring(stiffness, length.as_ref(), target, origin),
            Kind::Damper {
                coefficient,
                target,
            } => self.damper(coefficient, target, origin),
            Kind::Potential { energy } => {
                let energy = self.expr_of(energy, &scope::POTENTIAL)?;
                self.model
                    .elements
                    .push(Box::new(Potential { energy, origin }));
                Ok(())
            }
            Kind::Force { vector, place } => self.force(vector, place, origin),
            Kind::Constraint { rate, lhs, rhs } => self.constraint(name, *rate, lhs, rhs, origin),
            Kind::Rolling {
                body,
                radius,
                axis,
                normal,
            } => self.rolling(name, body, radius, axis.as_ref(), normal.as_ref(), origin),
            Kind::Torsion {
                stiffness,
                from,
                to,
                rest,
            } => self.torsion(stiffness, from, to, rest.as_ref(), origin),
            Kind::Moment {
                value,
                on,
                reaction,
            } => self.moment(value, on, reaction.as_ref(), origin),
            Kind::Contact {
                spec,
                restitution,
                friction,
            } => self.contact(name, spec, restitution, friction.as_ref(), origin),
            Kind::Friction {
                joint,
                coefficient,
                static_coefficient,
                radius,
                normal,
            } => self.friction(
                joint,
                coefficient,
                static_coefficient.as_ref(),
                radius.as_ref(),
                normal.as_ref(),
                origin,
            ),
            // symbols are built by the scope
            Kind::Parameter { .. }
            | Kind::Let { .. }
            | Kind::Coordinate { .. }
            | Kind::Input { .. } => Ok(()),
        }
    }

    /// A particle, at the origin until [`Builder::place_bodies`] places it.
    fn particle(&mut self, name: String, mass: &Expr, origin: Option<Origin>) -> R<()> {
        let mass = self.mass(mass, &name)?;
        let position = vector::zero(&mut self.model.cx);
        let none = vector::zero(&mut self.model.cx);
        let inertia = Inertia::principal(&mut self.model.cx, none);
        self.model.bodies.push(Body {
            name,
            mass,
            inertia,
            position,
            rotation: None,
            frame: None,
            origin,
        });
        Ok(())
    }

    /// A rigid body, at the origin until [`Builder::place_bodies`] places it.
    fn body(
        &mut self,
        name: String,
        mass: &Expr,
        inertia: &InertiaSpec,
        origin: Option<Origin>,
    ) -> R<()> {
        let mass = self.mass(mass, &name)?;
        let what = format!("the inertia of `{name}`");
        let inertia = match &inertia.moments {
            Moments::Scalar(i) => {
                if let Some(p) = &inertia.products {
                    return Err(self.src.err(
                        p.span.clone(),
                        "products of inertia go with principal moments `inertia (Ixx, Iyy, Izz)`",
                        "without a tensor",
                        None,
                    ));
                }
                let izz = self.not_negative(i, &scope::INERTIA, &what)?;
                Inertia::planar(&mut self.model.cx, izz)
            }
            Moments::Principal(v) => {
                if v.parts.len() != 3 {
                    return Err(self.src.err(
                        v.span.clone(),
                        "principal moments of inertia are three: `(Ixx, Iyy, Izz)`",
                        "not three",
                        None,
                    ));
                }
                let mut moments = vector::zero(&mut self.model.cx);
                for (k, e) in v.parts.iter().enumerate() {
                    moments[k] = self.not_negative(e, &scope::INERTIA, &what)?;
                }
                let mut i = Inertia::principal(&mut self.model.cx, moments);
                if let Some(p) = &inertia.products {
                    if p.parts.len() != 3 {
                        return Err(self.src.err(
                            p.span.clone(),
                            "products of inertia are three: `(Ixy, Ixz, Iyz)`",
                            "not three",
                            None,
                        ));
                    }
                    i.products = self.vector_of(p, &scope::INERTIA)?;
                }
                i
            }
        };
        let position = vector::zero(&mut self.model.cx);
        let rotation = Rotation::identity(&mut self.model.cx);
        self.model.bodies.push(Body {
            name,
            mass,
            inertia,
            position,
            rotation: Some(rotation),
            frame: None,
            origin,
        });
        Ok(())
    }

    /// The point of `body` at `offset` (in its frame, from its mass centre; for
    /// the ground, ground coordinates), in the ground frame.
    pub(crate) fn attached_point(&mut self, body: Attachment, offset: Vec3) -> Vec3 {
        match body {
            Attachment::Ground => offset,
            Attachment::Body(b) => {
                let body = self.model.bodies[b].clone();
                let arm = match &body.rotation {
                    Some(r) => r.to_ground(&mut self.model.cx, offset),
                    None => offset,
                };
                let p = vector::add(&mut self.model.cx, body.position, arm);
                vector::simplified(&mut self.model.cx, p)
            }
        }
    }

    /// Refuses a place `position` (written at `span`) "on" `body` that does not
    /// move with it: its place in the body's axes must not change with the
    /// coordinates or time. (The ground's points are not judged here.)
    fn fixed_in(
        &mut self,
        body: Attachment,
        position: Vec3,
        span: Range<usize>,
        what: &str,
    ) -> R<()> {
        let Attachment::Body(b) = body else {
            return Ok(());
        };
        let Some(s) = mech::point_drift(self.model, b, position) else {
            return Ok(());
        };
        let body = &self.model.bodies[b].name;
        let with = &self.model.cx.symbol(s).name;
        Err(self.src.err(
            span,
            format!(
                "{what} does not move with `{body}`: its place in the body's axes, Rᵀ(r_P − r_G), changes with `{with}`"
            ),
            "not fixed in the body",
            Some(format!(
                "write the place of a point of `{body}` as it moves with the body (through its angle), or give it in the body's axes with `offset (…)` from its mass centre"
            )),
        ))
    }

    fn point(
        &mut self,
        name: String,
        on: &NameRef,
        place: &PointPlace,
        origin: Option<Origin>,
    ) -> R<()> {
        let body = self.body_ref(on)?;
        let position = match place {
            PointPlace::At(v) => {
                let p = self.vector_of(v, &scope::POSITION)?;
                self.fixed_in(body, p, v.span.clone(), &format!("point `{name}`"))?;
                p
            }
            PointPlace::Offset(v) => {
                let offset = self.vector_of(v, &scope::POSITION)?;
                self.attached_point(body, offset)
            }
        };
        self.model.points.push(Point {
            name,
            body,
            position,
            origin,
        });
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn joint(
        &mut self,
        name: String,
        spec: &JointSpec,
        (parent, child): (&NameRef, &NameRef),
        at: Option<&Vector>,
        closure: Option<&Closure>,
        frame: Option<&JointFrame>,
        origin: Option<Origin>,
    ) -> R<()> {
        let parent = self.body_ref(parent)?;
        let child = match self.body_ref(child)? {
            Attachment::Body(b) => b,
            Attachment::Ground => {
                return Err(self.src.err(
                    child.span.clone(),
                    "the child of a joint must be a body",
                    "is the ground",
                    Some("list the parent (towards the ground) first".into()),
                ))
            }
        };
        let closure = match closure {
            Some(c) => {
                let mut offset = |v: &Option<Vector>| -> R<Vec3> {
                    match v {
                        Some(v) => self.vector_of(v, &scope::POSITION),
                        None => Ok(vector::zero(&mut self.model.cx)),
                    }
                };
                Some(mech::Closure {
                    from: offset(&c.from)?,
                    to: offset(&c.to)?,
                })
            }
            None => None,
        };
        let (position, placed_axis) = match (frame, at, &closure) {
            (Some(f), _, _) => (f.point, Some(f.axis)),
            (None, Some(at), _) => (self.vector_of(at, &scope::POSITION)?, None),
            (None, None, Some(c)) => (self.attached_point(parent, c.from), None),
            (None, None, None) => {
                unreachable!("a joint has `at`, places its child or closes a loop")
            }
        };
        let kind = match spec {
            JointSpec::Pin { axis } => {
                let axis = match (placed_axis, axis) {
                    (Some(a), _) => a,
                    (None, Some(v)) => {
                        let a = self.vector_of(v, &scope::DIRECTION)?;
                        self.nonzero_direction(a, v.span.clone())?;
                        a
                    }
                    (None, None) => {
                        let (z, o) = (self.model.cx.zero(), self.model.cx.one());
                        [z, z, o]
                    }
                };
                JointKind::Pin { axis }
            }
            JointSpec::Slider { along } => {
                let axis = match placed_axis {
                    Some(a) => a,
                    None => {
                        let a = self.vector_of(along, &scope::DIRECTION)?;
                        self.nonzero_direction(a, along.span.clone())?;
                        a
                    }
                };
                JointKind::Slider { axis }
            }
            JointSpec::Ball => JointKind::Ball,
        };
        self.model.joints.push(Joint {
            name,
            kind,
            parent,
            child,
            position,
            closure,
            placement: frame.map(|f| f.placement.clone()),
            origin,
        });
        Ok(())
    }

    fn spring(
        &mut self,
        stiffness: &Expr,
        length: Option<&Expr>,
        target: &Target,
        origin: Option<Origin>,
    ) -> R<()> {
        let k = self.not_negative(stiffness, &scope::STIFFNESS, "a stiffness")?;
        let free_length = match length {
            Some(l) => self.not_negative(l, &scope::FREE_LENGTH, "a free length")?,
            None => self.model.cx.zero(),
        };
        let target = match target {
            Target::On(e) => SpringTarget::Measure(self.expr_of(e, &scope::SPRING_MEASURE)?),
            Target::Between(a, b) => {
                let (a, b) = self.point_pair(a, b, "spring")?;
                SpringTarget::Between(a, b)
            }
            Target::At(j) => {
                return Err(self.src.err(
                    j.span.clone(),
                    "a spring takes `on EXPR` or `between P1 P2`",
                    "not for a spring",
                    None,
                ))
            }
        };
        self.model.elements.push(Box::new(Spring {
            stiffness: k,
            free_length,
            target,
            origin,
        }));
        Ok(())
    }

    fn damper(&mut self, coefficient: &Expr, target: &Target, origin: Option<Origin>) -> R<()> {
        let c = self.not_negative(coefficient, &scope::DAMPING, "a damping coefficient")?;
        let target = match target {
            Target::On(e) => DamperTarget::Measure(self.expr_of(e, &scope::DAMPER_MEASURE)?),
            Target::Between(a, b) => {
                let (a, b) = self.point_pair(a, b, "damper")?;
                DamperTarget::Between(a, b)
            }
            Target::At(name) => {
                let j = self.joint_ref(name)?;
                if matches!(self.model.joints[j].kind, JointKind::Ball) {
                    return Err(self.src.err(
                        name.span.clone(),
                        "a damper at a joint acts in a pin or a slider, not in a ball joint",
                        "a ball joint",
                        Some(
                            "damp the rates of its coordinates with `damper coefficient c on q`"
                                .into(),
                        ),
                    ));
                }
                DamperTarget::Joint(j)
            }
        };
        self.model.elements.push(Box::new(Damper {
            coefficient: c,
            target,
            origin,
        }));
        Ok(())
    }

    fn constraint(
        &mut self,
        name: String,
        rate: bool,
        lhs: &Expr,
        rhs: &Expr,
        origin: Option<Origin>,
    ) -> R<()> {
        let role = if rate {
            &scope::RATE_CONSTRAINT
        } else {
            &scope::CONSTRAINT
        };
        let class = self.scope.class_of(lhs) | self.scope.class_of(rhs);
        let needs = if rate {
            scope::class::RATE
        } else {
            scope::class::COORD
        };
        if class & needs == 0 {
            let (what, hint) = if rate {
                (
                    "rate",
                    "a constraint on rates has rates in it: `rate x_dot + r*phi_dot = 0`",
                )
            } else {
                (
                    "coordinate",
                    "a constraint relates coordinates: `x^2 + y^2 = l^2`",
                )
            };
            return Err(self.src.err(
                lhs.span.start..rhs.span.end,
                format!("constraint `{name}` involves no {what}"),
                "constrains nothing",
                Some(hint.into()),
            ));
        }
        let l = self.expr_of(lhs, role)?;
        let r = self.expr_of(rhs, role)?;
        let expression = self.model.cx.sub(l, r);
        let lambda = self.model.cx.parameter(&format!("lambda_{name}"));
        let multiplier = self
            .model
            .cx
            .as_symbol(lambda)
            .unwrap_or_else(|| unreachable!("a parameter is a symbol"));
        self.model.constraints.push(mech::Constraint {
            name,
            kind: if rate {
                mech::ConstraintKind::Rate
            } else {
                mech::ConstraintKind::Holonomic
            },
            expression,
            multiplier,
            forces: Vec::new(),
            origin,
        });
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn rolling(
        &mut self,
        name: String,
        body: &NameRef,
        radius: &Expr,
        axis: Option<&Vector>,
        normal: Option<&Vector>,
        origin: Option<Origin>,
    ) -> R<()> {
        let b = match self.body_ref(body)? {
            Attachment::Body(b) if !self.model.bodies[b].is_particle() => b,
            _ => {
                return Err(self.src.err(
                    body.span.clone(),
                    "a rolling wheel is a rigid body (with an orientation)",
                    "not a body",
                    Some("declare it with `body NAME mass … inertia …`".into()),
                ))
            }
        };
        let radius = self.not_negative(radius, &scope::RADIUS, "a radius")?;
        let (z, o) = (self.model.cx.zero(), self.model.cx.one());
        let axis = match axis {
            Some(v) => {
                let a = self.vector_of(v, &scope::DIRECTION)?;
                self.nonzero_direction(a, v.span.clone())?;
                a
            }
            None => [z, z, o],
        };
        let normal = match normal {
            Some(v) => {
                let n = self.vector_of(v, &scope::GRAVITY)?;
                self.nonzero_direction(n, v.span.clone())?;
                let cx = &mut self.model.cx;
                let n2 = vector::dot(cx, n, n);
                let n2 = cx.simplify(n2);
                let inv = cx.pow(n2, sym::Rational::new(-1, 2));
                let n = vector::scale(cx, inv, n);
                vector::simplified(cx, n)
            }
            None if self.model.is_planar() => [z, o, z],
            None => [z, z, o],
        };
        self.model.rolling.push(mech::Rolling {
            name,
            body: b,
            radius,
            axis,
            normal,
            origin,
        });
        Ok(())
    }

    fn torsion(
        &mut self,
        stiffness: &Expr,
        from: &NameRef,
        to: &NameRef,
        rest: Option<&Expr>,
        origin: Option<Origin>,
    ) -> R<()> {
        let k = self.not_negative(stiffness, &scope::STIFFNESS, "a stiffness")?;
        let planar = |b: &Builder, n: &NameRef| -> R<Attachment> {
            let a = b.body_ref(n)?;
            match a {
                Attachment::Body(i)
                    if !b.model.bodies[i].is_particle()
                        && b.model.bodies[i].planar_angle().is_none() =>
                {
                    Err(b.src.err(
                        n.span.clone(),
                        format!("`{}` does not turn in the plane: a torsion spring joins bodies turning about z", n.name),
                        "no angle",
                        None,
                    ))
                }
                _ => Ok(a),
            }
        };
        let from = planar(self, from)?;
        let Attachment::Body(to) = planar(self, to)? else {
            return Err(self.src.err(
                to.span.clone(),
                "the second body of a torsion spring is the one it turns, not the ground",
                "is the ground",
                None,
            ));
        };
        let rest_angle = match rest {
            Some(e) => self.expr_of(e, &scope::FREE_LENGTH)?,
            None => self.model.cx.zero(),
        };
        self.model.elements.push(Box::new(TorsionSpring {
            stiffness: k,
            from,
            to,
            rest_angle,
            origin,
        }));
        Ok(())
    }

    fn force(&mut self, vector: &Vector, place: &Place, origin: Option<Origin>) -> R<()> {
        let v = self.vector_of(vector, &scope::FORCE)?;
        let (body, position) = match place {
            Place::Point(p) => {
                let p = self.point_ref(p)?;
                let a = self.anchor(p);
                (Some(a.body), a.position)
            }
            Place::Position { at, on } => {
                let position = self.vector_of(at, &scope::POSITION)?;
                let body = on.as_ref().map(|b| self.body_ref(b)).transpose()?;
                if let Some(b) = body {
                    self.fixed_in(b, position, at.span.clone(), "the force's point")?;
                }
                (body, position)
            }
        };
        self.model.elements.push(Box::new(AppliedForce {
            body,
            position,
            vector: v,
            origin,
        }));
        Ok(())
    }

    fn moment(
        &mut self,
        value: &MomentValue,
        on: &NameRef,
        reaction: Option<&NameRef>,
        origin: Option<Origin>,
    ) -> R<()> {
        // a moment on a coordinate is its generalized force
        if let Some(&q) = self.tables.coordinates.get(&on.name) {
            let MomentValue::Scalar(value) = value else {
                return Err(self.src.err(
                    on.span.clone(),
                    "a moment on a coordinate is a scalar (the generalized force on it)",
                    "a coordinate",
                    None,
                ));
            };
            if let Some(r) = reaction {
                return Err(self.src.err(
                    r.span.clone(),
                    "a moment on a coordinate takes no `reaction`",
                    "not for a coordinate",
                    None,
                ));
            }
            let value = self.expr_of(value, &scope::MOMENT)?;
            self.model.elements.push(Box::new(GeneralizedForce {
                coordinate: q,
                value,
                origin,
            }));
            return Ok(());
        }
        let value = match value {
            MomentValue::Scalar(e) => {
                let m = self.expr_of(e, &scope::MOMENT)?;
                let z = self.model.cx.zero();
                [z, z, m]
            }
            MomentValue::Vector(v) => self.vector_of(v, &scope::MOMENT)?,
        };
        let body = match self.body_ref(on)? {
            Attachment::Body(b) => b,
            Attachment::Ground => {
                return Err(self.src.err(
                    on.span.clone(),
                    "a moment acts on a body, not on the ground",
                    "is the ground",
                    None,
                ))
            }
        };
        let reaction = reaction.map(|b| self.body_ref(b)).transpose()?;
        self.model.elements.push(Box::new(AppliedMoment {
            body,
            reaction,
            value,
            origin,
        }));
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn friction(
        &mut self,
        joint: &NameRef,
        coefficient: &Expr,
        static_coefficient: Option<&Expr>,
        radius: Option<&Expr>,
        normal: Option<&Normal>,
        origin: Option<Origin>,
    ) -> R<()> {
        let j = self.joint_ref(joint)?;
        let mu = self.not_negative(
            coefficient,
            &scope::FRICTION_COEFFICIENT,
            "a friction coefficient",
        )?;
        let static_coefficient = match static_coefficient {
            None => None,
            Some(e) => {
                let mu_s =
                    self.not_negative(e, &scope::FRICTION_COEFFICIENT, "a friction coefficient")?;
                let excess = self.model.cx.sub(mu_s, mu);
                self.rule(
                    excess,
                    mech::Bound::NonNegative,
                    "the static friction coefficient minus the kinetic one (μ_s − μ_k)".into(),
                    e.span.clone(),
                );
                if let (Some(a), Some(b)) = (self.numeric(mu_s), self.numeric(mu)) {
                    if a < b {
                        return Err(self.src.err(
                            e.span.clone(),
                            format!("the static coefficient ({a}) is smaller than the kinetic one ({b})"),
                            "μ_s < μ_k",
                            Some("static friction is at least kinetic friction: μ_s ≥ μ_k".into()),
                        ));
                    }
                }
                Some(mu_s)
            }
        };
        let kind = self.model.joints[j].kind.clone();
        let radius = match (&kind, radius) {
            (JointKind::Pin { .. }, Some(r)) => {
                Some(self.not_negative(r, &scope::RADIUS, "a pin radius")?)
            }
            (JointKind::Pin { .. }, None) => {
                return Err(self.src.err(
                    joint.span.clone(),
                    "friction in a pin needs the pin's `radius`",
                    "no radius",
                    Some("the friction moment is μ e |N|: add e.g. `radius e`".into()),
                ))
            }
            (JointKind::Slider { .. }, Some(r)) => {
                return Err(self.src.err(
                    r.span.clone(),
                    "friction in a slider takes no `radius`: its force is μ |N|",
                    "not for a slider",
                    None,
                ))
            }
            (JointKind::Slider { .. }, None) => None,
            (JointKind::Ball, _) => {
                return Err(self.src.err(
                    joint.span.clone(),
                    "friction is modelled in pins and sliders, not in ball joints",
                    "a ball joint",
                    None,
                ))
            }
        };
        let planar = self.model.is_planar();
        let normal = match (normal, &kind) {
            (Some(Normal::Resultant), _) => NormalForce::Resultant,
            (Some(Normal::Along(u)), _) => {
                let u3 = self.vector_of(u, &scope::DIRECTION)?;
                self.nonzero_direction(u3, u.span.clone())?;
                NormalForce::Along(u3)
            }
            // a slider in the plane: N is the reaction across the sliding direction
            (None, JointKind::Slider { axis }) if planar => {
                let cx = &mut self.model.cx;
                let n2 = vector::dot(cx, *axis, *axis);
                let n2 = cx.simplify(n2);
                let inv = cx.pow(n2, sym::Rational::new(-1, 2));
                let nx = cx.neg(axis[1]);
                let across = [cx.mul2(nx, inv), cx.mul2(axis[0], inv), cx.zero()];
                NormalForce::Along(vector::simplified(cx, across))
            }
            (None, JointKind::Slider { .. }) => NormalForce::Resultant,
            (None, _) => {
                return Err(self.src.err(
                    joint.span.clone(),
                    "friction in a pin needs `normal along (ux, uy)` or `normal resultant`",
                    "no normal force",
                    Some("the lecture's model takes N along the rod: `normal along (-sin(theta), cos(theta))`; a journal bearing uses `normal resultant`".into()),
                ))
            }
        };
        let s = format!("s_{}", self.model.joints[j].name);
        let s = self.model.cx.parameter(&s);
        let direction = self
            .model
            .cx
            .as_symbol(s)
            .unwrap_or_else(|| unreachable!("a parameter is a symbol"));
        self.model.frictions.push(Friction {
            joint: j,
            coefficient: mu,
            static_coefficient,
            radius,
            normal,
            direction,
            origin,
        });
        Ok(())
    }

    fn mass(&mut self, mass: &Expr, body: &str) -> R<Id> {
        let m = self.expr_of(mass, &scope::MASS)?;
        self.rule(
            m,
            mech::Bound::Positive,
            format!("the mass of `{body}`"),
            mass.span.clone(),
        );
        if self.model.cx.is_zero(m) {
            return Err(self.src.err(
                mass.span.clone(),
                format!("body `{body}` has zero mass"),
                "mass is 0",
                Some("every body needs a nonzero mass; a massless link is not a body".into()),
            ));
        }
        match self.numeric(m) {
            Some(v) if v <= 0.0 => Err(self.src.err(
                mass.span.clone(),
                format!(
                    "the mass of `{body}` is {} ({v} with the parameter values given)",
                    if v < 0.0 { "negative" } else { "zero" }
                ),
                "not positive",
                Some("a mass must be positive".into()),
            )),
            _ => Ok(m),
        }
    }

    pub(crate) fn nonzero_direction(&mut self, u: Vec3, span: Range<usize>) -> R<()> {
        if vector::is_zero(&mut self.model.cx, u) {
            return Err(self.src.err(
                span,
                "a direction of zero length",
                "zero vector",
                Some("give a nonzero direction, e.g. `(0, -1)`".into()),
            ));
        }
        Ok(())
    }

    /// Two different points that can separate, as anchors.
    fn point_pair(&mut self, a: &NameRef, b: &NameRef, what: &str) -> R<(Anchor, Anchor)> {
        let (pa, pb) = (self.point_ref(a)?, self.point_ref(b)?);
        if pa == pb {
            return Err(self.src.err(
                a.span.start..b.span.end,
                format!("a {what} between a point and itself"),
                "the same point twice",
                Some(format!("a {what} joins two different points")),
            ));
        }
        let (aa, ab) = (self.anchor(pa), self.anchor(pb));
        let apart = vector::sub(&mut self.model.cx, ab.position, aa.position);
        if vector::is_zero(&mut self.model.cx, apart) {
            return Err(self.src.err(
                a.span.start..b.span.end,
                format!("this {what} joins two points that are always at the same place"),
                "zero length",
                Some(format!(
                    "the direction of a {what}'s force needs points that can separate"
                )),
            ));
        }
        Ok((aa, ab))
    }

    fn gravity(
        &mut self,
        d: &Decl,
        g: &Expr,
        along: Option<&Vector>,
        origin: Option<Origin>,
    ) -> R<()> {
        if self.gravity.is_some() {
            return Err(self.src.err(
                d.keyword.clone(),
                "gravity is given twice",
                "again here",
                None,
            ));
        }
        self.gravity = Some(d.span.clone());
        let g = self.expr_of(g, &scope::GRAVITY)?;
        let direction = match along {
            Some(v) => {
                let u = self.vector_of(v, &scope::GRAVITY)?;
                self.nonzero_direction(u, v.span.clone())?;
                let cx = &mut self.model.cx;
                let n2 = vector::dot(cx, u, u);
                let n2 = cx.simplify(n2);
                let inv = cx.pow(n2, sym::Rational::new(-1, 2));
                vector::scale(cx, inv, u)
            }
            None => {
                let (z, down) = (self.model.cx.zero(), self.model.cx.int(-1));
                [z, down, z]
            }
        };
        self.model.elements.push(Box::new(Gravity {
            g,
            direction,
            origin,
        }));
        Ok(())
    }
}
