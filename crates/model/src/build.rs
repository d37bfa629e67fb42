//! Typed statements into a [`mech::Model`]: bodies first, then points, joints and
//! the elements that refer to them, each expression built against the role it
//! plays; then the checks that need the whole model (the joint tree, friction in
//! joints that move, springs between points that separate), reported at the
//! statement they concern.

use crate::clauses::{Expr, NameRef, Vector};
use crate::scope::{self, Role, Scope};
use crate::source::{Source, R};
use crate::statements::{Decl, JointSpec, Kind, Normal, Place, Target};
use mech::{
    Attachment, Body, Damper, DamperKind, Force, Friction, Gravity, Joint, JointKind, Model,
    Moment, NormalForce, Origin, Point, Potential, Spring, SpringKind, Vec2,
};
use std::collections::HashMap;
use std::ops::Range;
use sym::{suggest, Id, SymId};

/// The name tables of the declarations (index = declaration order).
#[derive(Clone, Debug, Default)]
pub(crate) struct Tables {
    pub bodies: HashMap<String, usize>,
    pub points: HashMap<String, usize>,
    pub joints: HashMap<String, usize>,
}

pub(crate) struct Builder<'a> {
    pub src: &'a Source,
    pub scope: &'a Scope,
    pub tables: &'a Tables,
    pub model: &'a mut Model,
    /// Numeric values of the parameters that have one, for sign checks.
    pub values: HashMap<SymId, f64>,
}

impl Builder<'_> {
    fn expr(&mut self, e: &Expr, role: &Role) -> R<Id> {
        self.scope.build(self.src, &mut self.model.cx, e, role)
    }

    fn vector2(&mut self, v: &Vector, role: &Role) -> R<Vec2> {
        if v.parts.len() != 2 {
            return Err(self.src.err(
                v.span.clone(),
                format!(
                    "expected a 2-vector `(x, y)`: found {} components",
                    v.parts.len()
                ),
                "not a 2-vector",
                Some("models are planar: vectors have two components, x and y".into()),
            ));
        }
        let x = self.expr(&v.parts[0], role)?;
        let y = self.expr(&v.parts[1], role)?;
        match &v.scale {
            None => Ok([x, y]),
            Some(s) => {
                let s = self.expr(s, role)?;
                Ok([self.model.cx.mul2(s, x), self.model.cx.mul2(s, y)])
            }
        }
    }

    fn body_ref(&self, n: &NameRef) -> R<Attachment> {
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

    fn moving_body(&self, n: &NameRef, what: &str) -> R<usize> {
        match self.body_ref(n)? {
            Attachment::Body(b) => Ok(b),
            Attachment::Ground => Err(self.src.err(
                n.span.clone(),
                format!("{what} must be a body, not the ground"),
                "is the ground",
                None,
            )),
        }
    }

    fn point_ref(&self, n: &NameRef) -> R<usize> {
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

    /// The value of a constant expression with the model's parameter values, when
    /// every parameter in it has one.
    fn numeric(&mut self, e: Id) -> Option<f64> {
        let e = self.model.expand_definitions(e);
        let v = self.model.cx.eval(e, &|s| self.values.get(&s).copied());
        v.is_finite().then_some(v)
    }

    /// A quantity that cannot be negative (a mass, a stiffness, a coefficient).
    fn not_negative(&mut self, e: Id, span: Range<usize>, what: &str) -> R<()> {
        match self.numeric(e) {
            Some(v) if v < 0.0 => Err(self.src.err(
                span,
                format!("{what} is negative ({v} with the parameter values given)"),
                "negative",
                Some(format!("{what} must be zero or positive")),
            )),
            _ => Ok(()),
        }
    }

    /// Builds the statement `d` (number `index` in the file).
    pub fn statement(&mut self, d: &Decl, index: usize) -> R<()> {
        let origin = Some(Origin(index as u32));
        let name = d.name.as_ref().map(|n| n.name.clone()).unwrap_or_default();
        match &d.kind {
            Kind::Particle { mass, at } => {
                let mass = self.mass(mass, &name)?;
                let position = self.vector2(at, &scope::POSITION)?;
                let zero = self.model.cx.zero();
                self.model.bodies.push(Body {
                    name,
                    mass,
                    inertia: zero,
                    position,
                    angle: zero,
                    is_particle: true,
                    origin,
                });
            }
            Kind::Body {
                mass,
                inertia,
                at,
                angle,
            } => {
                let mass = self.mass(mass, &name)?;
                let i = self.expr(inertia, &scope::INERTIA)?;
                self.not_negative(i, inertia.span.clone(), &format!("the inertia of `{name}`"))?;
                let position = self.vector2(at, &scope::POSITION)?;
                let angle = self.expr(angle, &scope::ANGLE)?;
                self.model.bodies.push(Body {
                    name,
                    mass,
                    inertia: i,
                    position,
                    angle,
                    is_particle: false,
                    origin,
                });
            }
            Kind::Point { on, at } => {
                let body = self.body_ref(on)?;
                let position = self.vector2(at, &scope::POSITION)?;
                self.model.points.push(Point {
                    name,
                    body,
                    position,
                    origin,
                });
            }
            Kind::Joint {
                spec,
                parent,
                child,
                at,
            } => {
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
                let position = self.vector2(at, &scope::POSITION)?;
                let kind = match spec {
                    JointSpec::Pin => JointKind::Pin,
                    JointSpec::Slider { along } => {
                        let axis = self.vector2(along, &scope::DIRECTION)?;
                        self.nonzero_direction(axis, along.span.clone())?;
                        JointKind::Slider { axis }
                    }
                };
                self.model.joints.push(Joint {
                    name,
                    kind,
                    parent,
                    child,
                    position,
                    origin,
                });
            }
            Kind::Gravity { g, along } => self.gravity(d, g, along.as_ref(), origin)?,
            Kind::Spring {
                stiffness,
                length,
                target,
            } => {
                let k = self.expr(stiffness, &scope::STIFFNESS)?;
                self.not_negative(k, stiffness.span.clone(), "a stiffness")?;
                let free_length = match length {
                    Some(l) => {
                        let v = self.expr(l, &scope::FREE_LENGTH)?;
                        self.not_negative(v, l.span.clone(), "a free length")?;
                        v
                    }
                    None => self.model.cx.zero(),
                };
                let kind = match target {
                    Target::On(e) => SpringKind::On(self.expr(e, &scope::SPRING_MEASURE)?),
                    Target::Between(a, b) => {
                        let (a, b) = self.point_pair(a, b, "spring")?;
                        SpringKind::Between(a, b)
                    }
                    Target::At(_) => unreachable!("springs are read without `at`"),
                };
                self.model.springs.push(Spring {
                    stiffness: k,
                    free_length,
                    kind,
                    origin,
                });
            }
            Kind::Damper {
                coefficient,
                target,
            } => {
                let c = self.expr(coefficient, &scope::DAMPING)?;
                self.not_negative(c, coefficient.span.clone(), "a damping coefficient")?;
                let kind = match target {
                    Target::On(e) => DamperKind::On(self.expr(e, &scope::DAMPER_MEASURE)?),
                    Target::Between(a, b) => {
                        let (a, b) = self.point_pair(a, b, "damper")?;
                        DamperKind::Between(a, b)
                    }
                    Target::At(j) => DamperKind::Joint(self.joint_ref(j)?),
                };
                self.model.dampers.push(Damper {
                    coefficient: c,
                    kind,
                    origin,
                });
            }
            Kind::Potential { energy } => {
                let energy = self.expr(energy, &scope::POTENTIAL)?;
                self.model.potentials.push(Potential { energy, origin });
            }
            Kind::Force { vector, place } => {
                let vector = self.vector2(vector, &scope::FORCE)?;
                let (body, position) = match place {
                    Place::Point(p) => {
                        let p = self.point_ref(p)?;
                        (
                            Some(self.model.points[p].body),
                            self.model.points[p].position,
                        )
                    }
                    Place::Position { at, on } => {
                        let position = self.vector2(at, &scope::POSITION)?;
                        let body = on.as_ref().map(|b| self.body_ref(b)).transpose()?;
                        (body, position)
                    }
                };
                self.model.forces.push(Force {
                    body,
                    position,
                    vector,
                    origin,
                });
            }
            Kind::Moment {
                value,
                on,
                reaction,
            } => {
                let value = self.expr(value, &scope::MOMENT)?;
                let body = self.moving_body(on, "what a moment turns")?;
                let reaction = reaction.as_ref().map(|b| self.body_ref(b)).transpose()?;
                self.model.moments.push(Moment {
                    body,
                    reaction,
                    value,
                    origin,
                });
            }
            Kind::Friction {
                joint,
                coefficient,
                radius,
                normal,
            } => {
                let j = self.joint_ref(joint)?;
                if !matches!(self.model.joints[j].kind, JointKind::Pin) {
                    return Err(self.src.err(
                        joint.span.clone(),
                        "joint friction is modelled for pin joints",
                        "not a pin",
                        None,
                    ));
                }
                let mu = self.expr(coefficient, &scope::FRICTION_COEFFICIENT)?;
                self.not_negative(mu, coefficient.span.clone(), "a friction coefficient")?;
                let e = self.expr(radius, &scope::RADIUS)?;
                self.not_negative(e, radius.span.clone(), "a pin radius")?;
                let normal = match normal {
                    Normal::Resultant => NormalForce::Resultant,
                    Normal::Along(u) => {
                        let u2 = self.vector2(u, &scope::DIRECTION)?;
                        self.nonzero_direction(u2, u.span.clone())?;
                        NormalForce::Along(u2)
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
                    radius: e,
                    normal,
                    direction,
                    origin,
                });
            }
            // symbols are built by the scope
            Kind::Parameter { .. }
            | Kind::Let { .. }
            | Kind::Coordinate { .. }
            | Kind::Input { .. } => {}
        }
        Ok(())
    }

    fn mass(&mut self, mass: &Expr, body: &str) -> R<Id> {
        let m = self.expr(mass, &scope::MASS)?;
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

    fn nonzero_direction(&mut self, u: Vec2, span: Range<usize>) -> R<()> {
        let (a, b) = (self.model.cx.powi(u[0], 2), self.model.cx.powi(u[1], 2));
        let n2 = self.model.cx.add2(a, b);
        if self.model.cx.is_zero(n2) {
            return Err(self.src.err(
                span,
                "a direction of zero length",
                "zero vector",
                Some("give a nonzero direction, e.g. `(0, -1)`".into()),
            ));
        }
        Ok(())
    }

    fn point_pair(&self, a: &NameRef, b: &NameRef, what: &str) -> R<(usize, usize)> {
        let (pa, pb) = (self.point_ref(a)?, self.point_ref(b)?);
        if pa == pb {
            return Err(self.src.err(
                a.span.start..b.span.end,
                format!("a {what} between a point and itself"),
                "the same point twice",
                Some(format!("a {what} joins two different points")),
            ));
        }
        Ok((pa, pb))
    }

    fn gravity(
        &mut self,
        d: &Decl,
        g: &Expr,
        along: Option<&Vector>,
        origin: Option<Origin>,
    ) -> R<()> {
        if self.model.gravity.is_some() {
            return Err(self.src.err(
                d.keyword.clone(),
                "gravity is given twice",
                "again here",
                None,
            ));
        }
        let g = self.expr(g, &scope::GRAVITY)?;
        let direction = match along {
            Some(v) => {
                let u = self.vector2(v, &scope::GRAVITY)?;
                self.nonzero_direction(u, v.span.clone())?;
                let cx = &mut self.model.cx;
                let (a, b) = (cx.powi(u[0], 2), cx.powi(u[1], 2));
                let n2 = cx.add2(a, b);
                let n2 = cx.simplify(n2);
                let inv = cx.pow(n2, sym::Rational::new(-1, 2));
                [cx.mul2(u[0], inv), cx.mul2(u[1], inv)]
            }
            None => [self.model.cx.zero(), self.model.cx.int(-1)],
        };
        self.model.gravity = Some(Gravity {
            g,
            direction,
            origin,
        });
        Ok(())
    }
}
