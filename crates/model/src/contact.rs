//! `contact` and `limit` statements into the model's unilateral contacts: the
//! gap of a comparison (`y >= 0`, `-2 <= th <= 2`) or of a point against a plane
//! or a line of a surface, its coefficient of restitution (a value rule:
//! between 0 and 1) and its friction coefficient.

use crate::build::Builder;
use crate::clauses::{Expr, NameRef};
use crate::scope::{self, class};
use crate::source::R;
use crate::statements::{ContactSpec, PointContact};
use mech::geometry::vector;
use mech::{Attachment, Contact, ContactPoint, Origin, Vec3};
use std::ops::Range;
use sym::{Id, SymId};

/// The symbol of a contact's multiplier or impulse (`lambda_NAME`, `Lambda_NAME`).
fn symbol(model: &mut mech::Model, name: String) -> SymId {
    let p = model.cx.parameter(&name);
    model
        .cx
        .as_symbol(p)
        .unwrap_or_else(|| unreachable!("a parameter is a symbol"))
}

impl Builder<'_> {
    /// A `contact` or `limit` statement: one contact per gap it keeps ≥ 0.
    pub(crate) fn contact(
        &mut self,
        name: String,
        spec: &ContactSpec,
        restitution: &Expr,
        friction: Option<&Expr>,
        origin: Option<Origin>,
    ) -> R<()> {
        let e = self.restitution(restitution)?;
        let mu = match friction {
            Some(f) => Some(self.not_negative(
                f,
                &scope::FRICTION_COEFFICIENT,
                "a friction coefficient",
            )?),
            None => None,
        };
        match spec {
            ContactSpec::Gap {
                parts, at_least, ..
            } => {
                if let Some(f) = friction {
                    return Err(self.src.err(
                        f.span.clone(),
                        format!("friction at contact `{name}` needs the point where it acts"),
                        "no contact point",
                        Some(format!("write the contact as a point against a surface: `contact {name}: POINT on ground line (1, 0) restitution e friction mu`")),
                    ));
                }
                // a ≥ b ≥ c keeps a − b and b − c; a ≤ b ≤ c keeps b − a and c − b
                let gaps: Vec<(usize, usize, &str)> = match (parts.len(), at_least[0]) {
                    (2, true) => vec![(0, 1, "")],
                    (2, false) => vec![(1, 0, "")],
                    (_, true) => vec![(0, 1, "_upper"), (1, 2, "_lower")],
                    (_, false) => vec![(1, 0, "_lower"), (2, 1, "_upper")],
                };
                for (big, small, suffix) in gaps {
                    let (a, b) = (&parts[big], &parts[small]);
                    let span = a.span.start.min(b.span.start)..a.span.end.max(b.span.end);
                    let cl = self.scope.class_of(a) | self.scope.class_of(b);
                    if cl & class::COORD == 0 {
                        return Err(self.src.err(
                            span,
                            format!("the gap of `{name}` does not depend on the coordinates: nothing can close it"),
                            "constant gap",
                            Some("a contact keeps a distance of the configuration ≥ 0, e.g. `y >= 0` for a point above the floor".into()),
                        ));
                    }
                    let big = self.expr_of(a, &scope::CONTACT_GAP)?;
                    let small = self.expr_of(b, &scope::CONTACT_GAP)?;
                    let gap = self.model.cx.sub(big, small);
                    let gap = self.model.cx.simplify(gap);
                    self.push_contact(format!("{name}{suffix}"), gap, e, None, None, origin);
                }
                Ok(())
            }
            ContactSpec::Point(p) => {
                let (gap, at) = self.point_contact(&name, p)?;
                if let Some(f) = friction {
                    if !self.model.is_planar() {
                        return Err(self.src.err(
                            f.span.clone(),
                            "friction at a contact is modelled in planar models",
                            "a model in space",
                            Some("in space the friction cone is not a pair of inequalities: leave out `friction`".into()),
                        ));
                    }
                }
                self.push_contact(name, gap, e, mu, Some(at), origin);
                Ok(())
            }
        }
    }

    fn push_contact(
        &mut self,
        name: String,
        gap: Id,
        restitution: Id,
        friction: Option<Id>,
        point: Option<ContactPoint>,
        origin: Option<Origin>,
    ) {
        let multiplier = symbol(self.model, format!("lambda_{name}"));
        let impulse = symbol(self.model, format!("Lambda_{name}"));
        let tangential = friction.map(|_| {
            (
                symbol(self.model, format!("lambda_{name}_t")),
                symbol(self.model, format!("Lambda_{name}_t")),
            )
        });
        self.model.contacts.push(Contact {
            name,
            gap,
            restitution,
            friction,
            point,
            multiplier,
            impulse,
            tangential,
            origin,
        });
    }

    /// A coefficient of restitution: a constant between 0 and 1, recorded as a
    /// value rule so that a value given at run time is held to it too.
    fn restitution(&mut self, e: &Expr) -> R<Id> {
        let v = self.expr_of(e, &scope::RESTITUTION)?;
        self.rule(
            v,
            mech::Bound::UnitInterval,
            "a coefficient of restitution".into(),
            e.span.clone(),
        );
        match self.numeric(v) {
            Some(x) if !(0.0..=1.0).contains(&x) => Err(self.src.err(
                e.span.clone(),
                format!("the coefficient of restitution is {x}: it must be between 0 and 1"),
                "outside [0, 1]",
                Some("e = 1 is a perfectly elastic impact (the normal velocity reversed), e = 0 a plastic one (the contact stays closed)".into()),
            )),
            _ => Ok(v),
        }
    }

    /// Where a point or a body's mass centre is, and what it moves with.
    fn contact_place(&self, n: &NameRef) -> R<(Attachment, Vec3)> {
        if let Ok(p) = self.point_ref(n) {
            let p = &self.model.points[p];
            return Ok((p.body, p.position));
        }
        match self.tables.bodies.get(&n.name) {
            Some(&b) => Ok((Attachment::Body(b), self.model.bodies[b].position)),
            None => {
                let known = self
                    .tables
                    .points
                    .keys()
                    .chain(self.tables.bodies.keys())
                    .map(String::as_str);
                let hint = sym::suggest(&n.name, known)
                    .map(|s| format!("did you mean `{s}`?"))
                    .unwrap_or_else(|| {
                        "the point in contact is a declared point or a body (its mass centre)"
                            .into()
                    });
                Err(self.src.err(
                    n.span.clone(),
                    format!("unknown point or body `{}`", n.name),
                    "not a point",
                    Some(hint),
                ))
            }
        }
    }

    /// The gap of a point against a plane or a line of `surface`: n·(r_P − r_O) − R
    /// (the surface's unit normal n, a point O of it, the radius R), and where
    /// the contact is.
    fn point_contact(&mut self, name: &str, p: &PointContact) -> R<(Id, ContactPoint)> {
        let (point, surface, line, v) = (&p.point, &p.surface, p.line, &p.vector);
        let (through, radius) = (p.through.as_ref(), p.radius.as_ref());
        let (body, at) = self.contact_place(point)?;
        let surface_at = self.body_ref(surface)?;
        if surface_at == body {
            return Err(self.src.err(
                surface.span.clone(),
                format!("contact `{name}` is between a body and itself"),
                "the same body",
                Some("a point touches the surface of another body, or of the ground".into()),
            ));
        }
        let u = self.vector_of(v, &scope::DIRECTION)?;
        self.nonzero_direction(u, v.span.clone())?;
        let planar_vector = self.model.cx.is_zero(u[2]);
        let local = if line {
            if !planar_vector {
                return Err(self.src.err(
                    v.span.clone(),
                    "a line's direction lies in the plane: `line (ux, uy)`",
                    "not in the plane",
                    Some("in space a point stays on one side of a `plane (nx, ny, nz)`".into()),
                ));
            }
            // the side to the left of the direction: n = (−u_y, u_x)
            let cx = &mut self.model.cx;
            [cx.neg(u[1]), u[0], cx.zero()]
        } else {
            u
        };
        let zero = vector::zero(&mut self.model.cx);
        let origin_local = match through {
            Some(t) => self.vector_of(t, &scope::POSITION)?,
            None => zero,
        };
        // the normal and the point O in the ground frame (turning with a body)
        let turned = match surface_at {
            Attachment::Body(b) => match self.model.bodies[b].rotation.clone() {
                Some(r) => r.to_ground(&mut self.model.cx, local),
                None => local,
            },
            Attachment::Ground => local,
        };
        let o = self.attached_point(surface_at, origin_local);
        let cx = &mut self.model.cx;
        let n2 = vector::dot(cx, turned, turned);
        let n2 = cx.simplify(n2);
        let inv = cx.pow(n2, sym::Rational::new(-1, 2));
        let normal = vector::scale(cx, inv, turned);
        let normal = vector::simplified(cx, normal);
        let r = match radius {
            Some(r) => self.not_negative(r, &scope::RADIUS, "a radius")?,
            None => self.model.cx.zero(),
        };
        let cx = &mut self.model.cx;
        let d = vector::sub(cx, at, o);
        let reach = vector::dot(cx, normal, d);
        let gap = cx.sub(reach, r);
        let gap = cx.simplify(gap);
        let inward = vector::scale(cx, r, normal);
        let contact = vector::sub(cx, at, inward);
        let contact = vector::simplified(cx, contact);
        let tangent = [normal[1], cx.neg(normal[0]), cx.zero()];
        let tangent = vector::simplified(cx, tangent);
        if self
            .model
            .cx
            .free_symbols(gap)
            .iter()
            .all(|&s| !self.model.coordinates.iter().any(|c| c.symbol == s))
        {
            let span = point.span.start..v.span.end;
            return Err(self.src.err(
                span,
                format!(
                    "the gap of `{name}` does not depend on the coordinates: nothing can close it"
                ),
                "constant gap",
                Some("the point and the surface must move relative to each other".into()),
            ));
        }
        Ok((
            gap,
            ContactPoint {
                body,
                point: contact,
                surface: surface_at,
                normal,
                tangent,
            },
        ))
    }
}

/// The span a contact's gap was written at, for messages.
pub(crate) fn gap_span(spec: &ContactSpec) -> Range<usize> {
    match spec {
        ContactSpec::Gap { span, .. } => span.clone(),
        ContactSpec::Point(p) => p.point.span.start..p.vector.span.end,
    }
}
