//! The statements of the format as typed records, one reader function per
//! statement kind. Names are kept as written (resolved later, so that a statement
//! may refer to one further down); expressions are parsed, not built.

use crate::clauses::{span_of, ClauseReader, Clauses, Expr, NameRef, Vector, STATEMENTS};
use crate::source::R;
use crate::syntax::{matching_close, Statement, Tok, TokKind};
use std::ops::Range;
use sym::suggest;

/// What a spring or damper acts on.
#[derive(Clone, Debug)]
pub(crate) enum Target {
    /// `on EXPR`
    On(Expr),
    /// `between P1 P2`
    Between(NameRef, NameRef),
    /// `at JOINT`
    At(NameRef),
}

/// Where a force acts.
#[derive(Clone, Debug)]
pub(crate) enum Place {
    /// `at POINT`
    Point(NameRef),
    /// `at (x, y) [on BODY]`
    Position { at: Vector, on: Option<NameRef> },
}

/// How joint friction takes its normal force.
#[derive(Clone, Debug)]
pub(crate) enum Normal {
    Along(Vector),
    Resultant,
}

/// The points a loop-closing joint holds together: in the parent's frame and in
/// the child's (each from the mass centre; (0, 0, 0) when left out).
#[derive(Clone, Debug)]
pub(crate) struct Closure {
    pub from: Option<Vector>,
    pub to: Option<Vector>,
}

/// A joint's kind.
#[derive(Clone, Debug)]
pub(crate) enum JointSpec {
    /// A pin, about `axis` (z when not given).
    Pin { axis: Option<Vector> },
    /// A slider along a direction.
    Slider { along: Vector },
    /// A ball joint.
    Ball,
}

/// A rotation as written: a sequence of simple rotations or an axis and angle,
/// optionally relative to another body's frame.
#[derive(Clone, Debug)]
pub(crate) struct RotationSpec {
    pub kind: RotationKind,
    /// `relative BODY`: the rotation is taken in that body's frame.
    pub relative: Option<NameRef>,
}

#[derive(Clone, Debug)]
pub(crate) enum RotationKind {
    /// `[body|space] zxz (a, b, c)`: simple rotations, first first.
    Sequence {
        space: bool,
        axes: Vec<mech::geometry::Axis>,
        angles: Vec<Expr>,
    },
    /// `about (ux, uy, uz) by ANGLE`.
    AxisAngle { axis: Vector, angle: Expr },
}

/// How a body is turned.
#[derive(Clone, Debug)]
pub(crate) enum Orientation {
    /// `angle EXPR`: about z.
    Angle(Expr),
    /// `rotation ROTATION`.
    Rotation(RotationSpec),
}

/// A body's inertia as written: a scalar I_zz, or principal moments, with
/// optional products of inertia.
#[derive(Clone, Debug)]
pub(crate) struct InertiaSpec {
    pub moments: Moments,
    pub products: Option<Vector>,
}

#[derive(Clone, Debug)]
pub(crate) enum Moments {
    Scalar(Expr),
    Principal(Vector),
}

/// How a joint places its child, when it does.
#[derive(Clone, Debug)]
pub(crate) struct Placement {
    pub motion: Motion,
    /// The joint's point in the parent's frame (from its mass centre).
    pub from: Option<Vector>,
    /// The joint's point in the child's frame (from its mass centre).
    pub to: Option<Vector>,
}

#[derive(Clone, Debug)]
pub(crate) enum Motion {
    /// A pin's angle.
    Angle(Expr),
    /// A slider's travel along its direction.
    Distance(Expr),
    /// A ball joint's rotation.
    Rotation(RotationSpec),
}

/// Where a point is on its body.
#[derive(Clone, Debug)]
pub(crate) enum PointPlace {
    /// `at (x, y, z)` in the ground frame.
    At(Vector),
    /// `offset (x, y, z)` in the body's frame, from its mass centre.
    Offset(Vector),
}

/// A moment as written: about z, or a vector.
#[derive(Clone, Debug)]
pub(crate) enum MomentValue {
    Scalar(Expr),
    Vector(Vector),
}

/// A unit as written, its dimension, and its factor to SI.
#[derive(Clone, Debug)]
pub(crate) struct UnitSpec {
    pub text: String,
    pub dimension: sym::Dimension,
    pub to_si: sym::Scale,
}

/// What a contact keeps apart.
#[derive(Clone, Debug)]
pub(crate) enum ContactSpec {
    /// A chain of comparisons `a >= b` or `a <= b <= c`: `parts` and, between
    /// each two, whether it is `>=`.
    Gap {
        parts: Vec<Expr>,
        at_least: Vec<bool>,
        span: Range<usize>,
    },
    /// `POINT on SURFACE plane NORMAL` or `… line DIRECTION`, optionally
    /// `through (x, y, z)` and with a `radius`.
    Point(Box<PointContact>),
}

/// A point against a plane or a line of a surface, as written.
#[derive(Clone, Debug)]
pub(crate) struct PointContact {
    pub point: NameRef,
    pub surface: NameRef,
    /// `line`: the vector is the line's direction (planar models), the
    /// allowed side to its left; `plane`: the vector is the normal.
    pub line: bool,
    pub vector: Vector,
    pub through: Option<Vector>,
    pub radius: Option<Expr>,
}

/// The content of a statement.
#[derive(Clone, Debug)]
pub(crate) enum Kind {
    Parameter {
        value: Option<Expr>,
        unit: Option<UnitSpec>,
        latex: Option<String>,
    },
    Let {
        value: Expr,
        latex: Option<String>,
    },
    Coordinate {
        initial: Option<Expr>,
        rate: Option<Expr>,
        /// Where to start solving for the initial value, when constraints set it.
        guess: Option<Expr>,
        unit: Option<UnitSpec>,
        latex: Option<String>,
    },
    Input {
        definition: Option<Expr>,
        unit: Option<UnitSpec>,
    },
    Particle {
        mass: Expr,
        /// `None`: placed by its joint.
        at: Option<Vector>,
    },
    Body {
        mass: Expr,
        inertia: InertiaSpec,
        /// `None` (with no orientation): placed by its joint.
        at: Option<Vector>,
        orientation: Option<Orientation>,
    },
    Point {
        on: NameRef,
        place: PointPlace,
    },
    Joint {
        spec: JointSpec,
        parent: NameRef,
        child: NameRef,
        /// Where the joint is, in the ground frame (a joint that does not place
        /// its child).
        at: Option<Vector>,
        placement: Option<Placement>,
        /// The joint's point on each body, for a joint that closes a loop.
        closure: Option<Box<Closure>>,
    },
    Gravity {
        g: Expr,
        along: Option<Vector>,
    },
    Spring {
        stiffness: Expr,
        length: Option<Expr>,
        target: Target,
    },
    Damper {
        coefficient: Expr,
        target: Target,
    },
    Potential {
        energy: Expr,
    },
    Constraint {
        /// On the rates (`rate EXPR = EXPR`) rather than on the positions.
        rate: bool,
        /// lhs − rhs = 0.
        lhs: Expr,
        rhs: Expr,
    },
    Rolling {
        body: NameRef,
        radius: Expr,
        axis: Option<Vector>,
        normal: Option<Vector>,
    },
    Torsion {
        stiffness: Expr,
        from: NameRef,
        to: NameRef,
        rest: Option<Expr>,
    },
    Force {
        vector: Vector,
        place: Place,
    },
    Moment {
        value: MomentValue,
        on: NameRef,
        reaction: Option<NameRef>,
    },
    Friction {
        joint: NameRef,
        coefficient: Expr,
        static_coefficient: Option<Expr>,
        radius: Option<Expr>,
        normal: Option<Normal>,
    },
    /// `contact NAME: …` and `limit NAME: …` (a limit is a contact of a chain
    /// of comparisons, without friction).
    Contact {
        spec: ContactSpec,
        restitution: Expr,
        friction: Option<Expr>,
    },
}

/// One statement, read.
#[derive(Clone, Debug)]
pub(crate) struct Decl {
    /// The declared name, for declarations.
    pub name: Option<NameRef>,
    pub kind: Kind,
    /// The statement's keyword.
    pub keyword: Range<usize>,
    /// The whole statement.
    pub span: Range<usize>,
}

/// Statements that declare a name, which comes right after the keyword.
pub(crate) const DECLARING: &[&str] = &[
    "parameter",
    "let",
    "coordinate",
    "input",
    "particle",
    "body",
    "point",
    "joint",
    "constraint",
    "rolling",
    "contact",
    "limit",
];

/// The statement's keyword, or an error naming the likely one.
pub(crate) fn keyword<'s>(r: &ClauseReader, st: &'s Statement) -> R<&'s str> {
    let t = &st.toks[0];
    match t.word() {
        Some(w) if STATEMENTS.contains(&w) => Ok(w),
        Some(w) => {
            let hint = match suggest(w, STATEMENTS.iter().copied()) {
                Some(s) => format!("did you mean `{s}`?"),
                None => format!("a statement starts with one of: {}", STATEMENTS.join(", ")),
            };
            Err(r.src.err(
                t.span.clone(),
                format!("unknown statement `{w}`"),
                "not a statement",
                Some(hint),
            ))
        }
        None => Err(r.src.err(
            t.span.clone(),
            "a statement must start with a keyword",
            "expected a keyword",
            Some(format!("one of: {}", STATEMENTS.join(", "))),
        )),
    }
}

/// The declared name of a declaring statement.
pub(crate) fn declared_name(r: &ClauseReader, st: &Statement, kw: &str) -> R<NameRef> {
    let t = st.toks.get(1).ok_or_else(|| {
        r.src.err(
            st.span(),
            format!("`{kw}` needs a name"),
            "name missing",
            None,
        )
    })?;
    let w = t.word().ok_or_else(|| {
        r.src.err(
            t.span.clone(),
            format!("expected a name after `{kw}`"),
            "not a name",
            None,
        )
    })?;
    Ok(NameRef {
        name: w.to_string(),
        span: t.span.clone(),
    })
}

/// Reads one statement.
pub(crate) fn read(r: &ClauseReader, st: &Statement) -> R<Decl> {
    let kw = keyword(r, st)?;
    let name = if DECLARING.contains(&kw) {
        Some(declared_name(r, st, kw)?)
    } else {
        None
    };
    let rest = if name.is_some() {
        &st.toks[2..]
    } else {
        &st.toks[1..]
    };
    let s = Stmt { r, st, kw, rest };
    let kind = match kw {
        "parameter" => s.parameter()?,
        "let" => s.let_()?,
        "coordinate" => s.coordinate()?,
        "input" => s.input()?,
        "particle" => s.particle()?,
        "body" => s.body()?,
        "point" => s.point()?,
        "joint" => s.joint()?,
        "gravity" => s.gravity()?,
        "spring" => s.spring()?,
        "damper" => s.damper()?,
        "potential" => s.potential()?,
        "force" => s.force()?,
        "moment" => s.moment()?,
        "torsion" => s.torsion()?,
        "constraint" => s.constraint()?,
        "rolling" => s.rolling()?,
        "contact" | "limit" => s.contact()?,
        _ => s.friction()?,
    };
    Ok(Decl {
        name,
        kind,
        keyword: st.toks[0].span.clone(),
        span: st.span(),
    })
}

/// One statement being read: its tokens after the keyword (and name).
struct Stmt<'a, 's> {
    r: &'a ClauseReader<'a>,
    st: &'s Statement,
    kw: &'s str,
    rest: &'s [Tok],
}

impl<'s> Stmt<'_, 's> {
    fn clauses(&self, allowed: &[&str]) -> R<Clauses<'s>> {
        self.r.split(self.rest, self.kw, allowed)
    }

    fn kw_span(&self) -> Range<usize> {
        self.st.toks[0].span.clone()
    }

    fn required(&self, c: &Clauses<'s>, clause: &str, example: &str) -> R<&'s [Tok]> {
        self.r.required(c, clause, self.st, example)
    }

    fn expr_of(&self, c: &Clauses<'s>, clause: &str, example: &str) -> R<Expr> {
        let t = self.required(c, clause, example)?;
        self.r.expr(t, self.st.span())
    }

    fn optional_expr(&self, c: &Clauses<'s>, clause: &str) -> R<Option<Expr>> {
        c.get(clause)
            .map(|t| self.r.expr(t, self.st.span()))
            .transpose()
    }

    fn vector_of(&self, c: &Clauses<'s>, clause: &str, example: &str) -> R<Vector> {
        let t = self.required(c, clause, example)?;
        self.r.vector(t, self.st.span())
    }

    fn latex(&self, c: &Clauses<'s>) -> R<Option<String>> {
        c.get("latex").map(|t| self.r.string(t)).transpose()
    }

    /// Nothing may stand before the first clause.
    fn no_head(&self, c: &Clauses) -> R<()> {
        if c.head.is_empty() {
            return Ok(());
        }
        Err(self.r.src.err(
            span_of(c.head),
            format!("unexpected text in a `{}` statement", self.kw),
            "not expected",
            hint_for_stray(c.head),
        ))
    }

    /// `= EXPR` after a declared name, if present.
    fn value(&self, head: &[Tok]) -> R<Option<Expr>> {
        match head.first() {
            None => Ok(None),
            Some(t) if matches!(t.kind, TokKind::Equals) => {
                Ok(Some(self.r.expr(&head[1..], t.span.clone())?))
            }
            Some(_) => Err(self.r.src.err(
                span_of(head),
                "expected `=` after the name",
                "unexpected",
                Some(format!(
                    "write `{} {} = value`",
                    self.kw,
                    self.st.toks[1].word().unwrap_or("NAME")
                )),
            )),
        }
    }

    fn parameter(&self) -> R<Kind> {
        let c = self.clauses(&["unit", "latex"])?;
        Ok(Kind::Parameter {
            value: self.value(c.head)?,
            unit: self.unit(&c)?,
            latex: self.latex(&c)?,
        })
    }

    fn let_(&self) -> R<Kind> {
        let c = self.clauses(&["latex"])?;
        let name = self.st.toks[1].word().unwrap_or("NAME");
        let value = self.value(c.head)?.ok_or_else(|| {
            self.r.src.err(
                span_of(&self.st.toks[..2]),
                format!("`let {name}` needs a definition"),
                "no `=`",
                Some(format!("write `let {name} = expression`")),
            )
        })?;
        Ok(Kind::Let {
            value,
            latex: self.latex(&c)?,
        })
    }

    fn coordinate(&self) -> R<Kind> {
        let c = self.clauses(&["rate", "latex", "guess", "unit"])?;
        let initial = self.value(c.head)?;
        let guess = self.optional_expr(&c, "guess")?;
        if let (Some(_), Some(sp)) = (&initial, c.keyword_span("guess")) {
            return Err(self.r.src.err(
                sp,
                "a coordinate with an initial value needs no `guess`",
                "given already",
                Some("`guess` is where the solve starts for a coordinate the constraints determine: leave out `= value`".into()),
            ));
        }
        Ok(Kind::Coordinate {
            initial,
            rate: self.optional_expr(&c, "rate")?,
            guess,
            unit: self.unit(&c)?,
            latex: self.latex(&c)?,
        })
    }

    fn input(&self) -> R<Kind> {
        let c = self.clauses(&["unit"])?;
        Ok(Kind::Input {
            definition: self.value(c.head)?,
            unit: self.unit(&c)?,
        })
    }

    /// `unit U`: read as a unit, an error at the part that is not one.
    fn unit(&self, c: &Clauses<'s>) -> R<Option<UnitSpec>> {
        let Some(toks) = c.get("unit") else {
            return Ok(None);
        };
        if toks.is_empty() {
            return Err(self.r.src.err(
                c.keyword_span("unit").unwrap_or_else(|| self.st.span()),
                "`unit` needs a unit",
                "no unit",
                Some("e.g. `unit kg`, `unit N/m`, `unit rad/s`, `unit 1` (dimensionless)".into()),
            ));
        }
        let span = span_of(toks);
        let text = self.r.src.text[span.clone()].to_string();
        match sym::Unit::parse(&text) {
            Ok(u) => Ok(Some(UnitSpec {
                text,
                dimension: u.dimension,
                to_si: u.scale,
            })),
            Err(e) => {
                let start = span.start + e.at;
                Err(self.r.src.err(
                    start..(start + e.len).min(span.end),
                    format!("`{text}` is not a unit I can read: {}", e.message),
                    "here",
                    Some(
                        "units are products and quotients of units with powers, e.g. `kg*m^2`, `N/m`, `deg/s`, `kN*mm`; a pure number is `1`".into(),
                    ),
                ))
            }
        }
    }

    fn particle(&self) -> R<Kind> {
        let c = self.clauses(&["mass", "at"])?;
        self.no_head(&c)?;
        let mass = self.expr_of(&c, "mass", "mass m")?;
        Ok(Kind::Particle {
            at: self.optional_vector(&c, "at")?,
            mass,
        })
    }

    fn body(&self) -> R<Kind> {
        let c = self.clauses(&["mass", "inertia", "products", "at", "angle", "rotation"])?;
        self.no_head(&c)?;
        let mass = self.expr_of(&c, "mass", "mass m")?;
        let at = self.optional_vector(&c, "at")?;
        let moments = self.required(&c, "inertia", "inertia m*l^2/12")?;
        let moments = if matches!(moments.last().map(|t| &t.kind), Some(TokKind::Close))
            && self.r.vector(moments, self.st.span()).is_ok()
        {
            Moments::Principal(self.r.vector(moments, self.st.span())?)
        } else {
            Moments::Scalar(self.r.expr(moments, self.st.span())?)
        };
        let inertia = InertiaSpec {
            moments,
            products: self.optional_vector(&c, "products")?,
        };
        let orientation = match (c.get("angle"), c.get("rotation")) {
            (Some(_), Some(_)) => {
                return Err(self.r.src.err(
                    c.keyword_span("rotation").unwrap_or_else(|| self.st.span()),
                    "a body takes `angle` or `rotation`, not both",
                    "both given",
                    Some("`angle A` turns it about z; `rotation zxz (a, b, c)` in space".into()),
                ))
            }
            (Some(a), None) => Some(Orientation::Angle(self.r.expr(a, self.st.span())?)),
            (None, Some(r)) => Some(Orientation::Rotation(self.rotation(r)?)),
            (None, None) => None,
        };
        if at.is_some() != orientation.is_some() {
            let (has, lacks) = if at.is_some() {
                ("`at`", "`angle` (or `rotation`)")
            } else {
                ("an orientation", "`at`")
            };
            return Err(self.r.src.err(
                span_of(&self.st.toks[..2]),
                format!("body `{}` has {has} but no {lacks}", self.st.toks[1].word().unwrap_or("")),
                "incomplete placement",
                Some("give both `at (x, y)` and `angle A`, or neither and place the body with a joint".into()),
            ));
        }
        Ok(Kind::Body {
            mass,
            inertia,
            at,
            orientation,
        })
    }

    fn optional_vector(&self, c: &Clauses<'s>, clause: &str) -> R<Option<Vector>> {
        c.get(clause)
            .map(|t| self.r.vector(t, self.st.span()))
            .transpose()
    }

    /// A rotation: `[body|space] AXES (a, …)` or `about (u) by ANGLE`, optionally
    /// followed by `relative BODY`.
    fn rotation(&self, toks: &'s [Tok]) -> R<RotationSpec> {
        let span = span_of(toks);
        let mut toks = toks;
        let mut relative = None;
        if toks.len() >= 2 && toks[toks.len() - 2].word() == Some("relative") {
            relative = Some(self.r.name(&toks[toks.len() - 1..], "body", span.clone())?);
            toks = &toks[..toks.len() - 2];
        }
        let bad = |r: &ClauseReader| {
            r.src.err(
                span.clone(),
                "expected a rotation: `zxz (phi, theta, psi)`, `space xyz (a, b, c)` or `about (ux, uy, uz) by angle`",
                "not a rotation",
                Some("axes are letters x, y, z, one per angle; `body` (the default) turns about the new axes, `space` about the fixed ones".into()),
            )
        };
        if toks.first().and_then(Tok::word) == Some("about") {
            let by = toks
                .iter()
                .position(|t| t.word() == Some("by"))
                .ok_or_else(|| bad(self.r))?;
            let axis = self.r.vector(&toks[1..by], span.clone())?;
            let angle = self.r.expr(&toks[by + 1..], toks[by].span.clone())?;
            return Ok(RotationSpec {
                kind: RotationKind::AxisAngle { axis, angle },
                relative,
            });
        }
        let (space, toks) = match toks.first().and_then(Tok::word) {
            Some("space") => (true, &toks[1..]),
            Some("body") => (false, &toks[1..]),
            _ => (false, toks),
        };
        let axes: Vec<mech::geometry::Axis> = match toks.first().and_then(Tok::word) {
            Some(w) => w
                .chars()
                .map(mech::geometry::Axis::from_letter)
                .collect::<Option<_>>()
                .ok_or_else(|| bad(self.r))?,
            None => return Err(bad(self.r)),
        };
        let angles = if toks.len() >= 3
            && matches!(toks[1].kind, TokKind::Open)
            && matching_close(toks, 1) == Some(toks.len() - 1)
        {
            let v = self.r.vector_parts(&toks[1..], span.clone())?;
            if v.len() != axes.len() {
                return Err(self.r.src.err(
                    span_of(&toks[1..]),
                    format!(
                        "{} axes take {} angles, {} given",
                        axes.len(),
                        axes.len(),
                        v.len()
                    ),
                    "one angle per axis",
                    None,
                ));
            }
            v
        } else {
            return Err(bad(self.r));
        };
        Ok(RotationSpec {
            kind: RotationKind::Sequence {
                space,
                axes,
                angles,
            },
            relative,
        })
    }

    fn point(&self) -> R<Kind> {
        let c = self.clauses(&["on", "at", "offset"])?;
        self.no_head(&c)?;
        let on = self
            .r
            .name(self.required(&c, "on", "on rod")?, "body", self.st.span())?;
        let place =
            match (c.get("at"), c.get("offset")) {
                (Some(t), None) => PointPlace::At(self.r.vector(t, self.st.span())?),
                (None, Some(t)) => PointPlace::Offset(self.r.vector(t, self.st.span())?),
                _ => return Err(self.r.src.err(
                    self.st.span(),
                    "a point takes `at (x, y)` (ground frame) or `offset (x, y, z)` (body frame)",
                    "where is it?",
                    None,
                )),
            };
        Ok(Kind::Point { on, place })
    }

    fn joint(&self) -> R<Kind> {
        let c = self.clauses(&[
            "pin", "slider", "ball", "at", "along", "axis", "angle", "distance", "rotation",
            "from", "to",
        ])?;
        self.no_head(&c)?;
        let kinds = [
            ("pin", c.get("pin")),
            ("slider", c.get("slider")),
            ("ball", c.get("ball")),
        ];
        let given: Vec<_> = kinds.iter().filter(|(_, v)| v.is_some()).collect();
        let (kind_kw, pair) = match given.as_slice() {
            [(k, Some(p))] => (*k, *p),
            _ => {
                return Err(self.r.src.err(
                    self.st.span(),
                    "a joint is one of `pin`, `slider` or `ball`",
                    "kind missing",
                    Some("write e.g. `joint pivot pin cart rod at (X, 0)`".into()),
                ))
            }
        };
        if pair.len() != 2 || pair.iter().any(|t| t.word().is_none()) {
            return Err(self.r.src.err(
                span_of(pair),
                format!("`{kind_kw}` takes two bodies: parent and child"),
                "expected two names",
                Some(format!(
                    "write `joint NAME {kind_kw} PARENT CHILD at (x, y)`, the parent towards the ground"
                )),
            ));
        }
        let parent = self.r.name(&pair[..1], "body", self.st.span())?;
        let child = self.r.name(&pair[1..], "body", self.st.span())?;
        let not_for = |clause: &str, why: &str| -> R<()> {
            match c.keyword_span(clause) {
                Some(sp) => Err(self.r.src.err(
                    sp,
                    format!("a {kind_kw} takes no `{clause}`"),
                    format!("not for a {kind_kw}"),
                    Some(why.to_string()),
                )),
                None => Ok(()),
            }
        };
        let spec = match kind_kw {
            "pin" => {
                not_for("along", "`along (ux, uy)` is the direction of a `slider`")?;
                not_for("distance", "`distance` is the travel of a `slider`")?;
                not_for("rotation", "`rotation` belongs to a `ball` joint")?;
                JointSpec::Pin {
                    axis: self.optional_vector(&c, "axis")?,
                }
            }
            "slider" => {
                not_for("axis", "a slider's direction is given with `along`")?;
                not_for("angle", "`angle` is the rotation of a `pin`")?;
                not_for("rotation", "`rotation` belongs to a `ball` joint")?;
                JointSpec::Slider {
                    along: self.vector_of(&c, "along", "along (1, 0)")?,
                }
            }
            _ => {
                for (k, why) in [
                    ("axis", "a ball joint turns about every axis"),
                    ("along", "`along` is the direction of a `slider`"),
                    ("angle", "a ball joint's rotation is given with `rotation`"),
                    ("distance", "`distance` is the travel of a `slider`"),
                ] {
                    not_for(k, why)?;
                }
                JointSpec::Ball
            }
        };
        let motion = match (c.get("angle"), c.get("distance"), c.get("rotation")) {
            (Some(a), None, None) => Some(Motion::Angle(self.r.expr(a, self.st.span())?)),
            (None, Some(d), None) => Some(Motion::Distance(self.r.expr(d, self.st.span())?)),
            (None, None, Some(r)) => Some(Motion::Rotation(self.rotation(r)?)),
            _ => None,
        };
        let at = self.optional_vector(&c, "at")?;
        let placement = match motion {
            Some(motion) => {
                if let Some(sp) = c.keyword_span("at") {
                    return Err(self.r.src.err(
                        sp,
                        "a joint that places its child is located with `from` and `to`, not `at`",
                        "not with a placing joint",
                        Some("`from (x, y, z)`: the joint in the parent's frame; `to (x, y, z)`: in the child's".into()),
                    ));
                }
                Some(Placement {
                    motion,
                    from: self.optional_vector(&c, "from")?,
                    to: self.optional_vector(&c, "to")?,
                })
            }
            None if c.get("from").is_some() || c.get("to").is_some() => {
                // no motion of its own, but a point on each body: it closes a loop
                if let Some(sp) = c.keyword_span("at") {
                    return Err(self.r.src.err(
                        sp,
                        "a joint that closes a loop is located with `from` and `to`, not `at`",
                        "not with `from`/`to`",
                        Some("`from (x, y, z)`: the joint in the parent's frame; `to (x, y, z)`: in the child's".into()),
                    ));
                }
                None
            }
            None => {
                if matches!(spec, JointSpec::Ball) {
                    return Err(self.r.src.err(
                        self.st.span(),
                        "a ball joint needs `rotation` (it places its child) or `from`/`to` (it closes a loop)",
                        "no rotation",
                        Some(
                            "e.g. `joint j ball ground bob rotation zy (phi, theta) to (0, 0, l)`"
                                .into(),
                        ),
                    ));
                }
                if at.is_none() {
                    return Err(self.r.required(&c, "at", self.st, "at (X, 0)").unwrap_err());
                }
                None
            }
        };
        let closure = match (&placement, &at) {
            (None, None) => Some(Box::new(Closure {
                from: self.optional_vector(&c, "from")?,
                to: self.optional_vector(&c, "to")?,
            })),
            _ => None,
        };
        Ok(Kind::Joint {
            spec,
            parent,
            child,
            at,
            placement,
            closure,
        })
    }

    fn gravity(&self) -> R<Kind> {
        let c = self.clauses(&["along"])?;
        Ok(Kind::Gravity {
            g: self.r.expr(c.head, self.kw_span())?,
            along: c
                .get("along")
                .map(|t| self.r.vector(t, self.st.span()))
                .transpose()?,
        })
    }

    /// `on EXPR`, `between P1 P2` or (for dampers) `at JOINT`.
    fn target(&self, c: &Clauses<'s>, joint_allowed: bool) -> R<Target> {
        let at = if joint_allowed { c.get("at") } else { None };
        match (c.get("on"), c.get("between"), at) {
            (Some(t), None, None) => Ok(Target::On(self.r.expr(t, self.st.span())?)),
            (None, Some(t), None) => {
                if t.len() != 2 || t.iter().any(|x| x.word().is_none()) {
                    return Err(self.r.src.err(
                        span_of(t),
                        "`between` takes two point names",
                        "expected two points",
                        Some("declare points with `point NAME on BODY at (x, y)`".into()),
                    ));
                }
                Ok(Target::Between(
                    self.r.name(&t[..1], "point", self.st.span())?,
                    self.r.name(&t[1..], "point", self.st.span())?,
                ))
            }
            (None, None, Some(t)) => Ok(Target::At(self.r.name(t, "joint", self.st.span())?)),
            _ => Err(self.r.src.err(
                self.st.span(),
                "say what it acts on: exactly one of `on EXPR`, `between P1 P2`".to_string()
                    + if joint_allowed { " or `at JOINT`" } else { "" },
                "ambiguous or missing",
                None,
            )),
        }
    }

    fn spring(&self) -> R<Kind> {
        let c = self.clauses(&["stiffness", "on", "between", "length"])?;
        self.no_head(&c)?;
        Ok(Kind::Spring {
            stiffness: self.expr_of(&c, "stiffness", "stiffness k")?,
            length: self.optional_expr(&c, "length")?,
            target: self.target(&c, false)?,
        })
    }

    fn damper(&self) -> R<Kind> {
        let c = self.clauses(&["coefficient", "on", "between", "at"])?;
        self.no_head(&c)?;
        Ok(Kind::Damper {
            coefficient: self.expr_of(&c, "coefficient", "coefficient c")?,
            target: self.target(&c, true)?,
        })
    }

    /// `constraint NAME: [rate] LHS = RHS`.
    fn constraint(&self) -> R<Kind> {
        let name = self.st.toks[1].word().unwrap_or("NAME");
        let example = format!("write `constraint {name}: x^2 + y^2 = l^2`, or `constraint {name}: rate x_dot + r*phi_dot = 0`");
        let toks = match self.rest.first() {
            Some(t) if matches!(t.kind, TokKind::Colon) => &self.rest[1..],
            _ => {
                return Err(self.r.src.err(
                    span_of(&self.st.toks[..2]),
                    "expected `:` after the constraint's name",
                    "no `:`",
                    Some(example),
                ))
            }
        };
        let (rate, toks) = match toks.first().and_then(Tok::word) {
            Some("rate") => (true, &toks[1..]),
            _ => (false, toks),
        };
        let eq: Vec<usize> = toks
            .iter()
            .enumerate()
            .filter(|(_, t)| matches!(t.kind, TokKind::Equals))
            .map(|(i, _)| i)
            .collect();
        let [e] = eq.as_slice() else {
            return Err(self.r.src.err(
                if toks.is_empty() {
                    self.st.span()
                } else {
                    span_of(toks)
                },
                "expected one equation `LHS = RHS`",
                "not an equation",
                Some(example),
            ));
        };
        let lhs = self.r.expr(&toks[..*e], toks[*e].span.clone())?;
        let rhs = self.r.expr(&toks[e + 1..], toks[*e].span.clone())?;
        Ok(Kind::Constraint { rate, lhs, rhs })
    }

    /// `contact NAME: GAP restitution E [friction MU]` with GAP a chain of
    /// comparisons (`y >= 0`) or `POINT on SURFACE plane|line VECTOR [through
    /// (x, y)] [radius R]`; `limit NAME: LOW <= EXPR <= HIGH restitution E`.
    fn contact(&self) -> R<Kind> {
        let limit = self.kw == "limit";
        let name = self.st.toks[1].word().unwrap_or("NAME");
        let example = if limit {
            format!("write `limit {name}: -2 <= th <= 2 restitution 0.5`")
        } else {
            format!("write `contact {name}: y >= 0 restitution e`, or `contact {name}: tip on ground line (1, 0) restitution e`")
        };
        let toks = match self.rest.first() {
            Some(t) if matches!(t.kind, TokKind::Colon) => &self.rest[1..],
            _ => {
                return Err(self.r.src.err(
                    span_of(&self.st.toks[..2]),
                    format!("expected `:` after the {}'s name", self.kw),
                    "no `:`",
                    Some(example),
                ))
            }
        };
        let allowed: &[&str] = if limit {
            &["restitution"]
        } else {
            &[
                "restitution",
                "friction",
                "on",
                "plane",
                "line",
                "through",
                "radius",
            ]
        };
        let c = self.r.split(toks, self.kw, allowed)?;
        let restitution = self.expr_of(&c, "restitution", "restitution 0.5")?;
        let friction = self.optional_expr(&c, "friction")?;
        let spec = if c.get("on").is_some() {
            self.contact_point(&c, &example)?
        } else {
            for k in ["plane", "line", "through", "radius"] {
                if let Some(sp) = c.keyword_span(k) {
                    return Err(self.r.src.err(
                        sp,
                        format!("`{k}` belongs to a contact of a point: `POINT on SURFACE plane (nx, ny, nz)`"),
                        "no point given",
                        Some(example),
                    ));
                }
            }
            self.gap_chain(c.head, limit, &example)?
        };
        Ok(Kind::Contact {
            spec,
            restitution,
            friction,
        })
    }

    /// The comparisons of a contact's or a limit's gap.
    fn gap_chain(&self, head: &'s [Tok], limit: bool, example: &str) -> R<ContactSpec> {
        let cuts: Vec<usize> = head
            .iter()
            .enumerate()
            .filter(|(_, t)| matches!(t.kind, TokKind::AtLeast | TokKind::AtMost))
            .map(|(i, _)| i)
            .collect();
        let most = if limit { 2 } else { 1 };
        if cuts.is_empty() || cuts.len() > most {
            let sp = if head.is_empty() {
                self.st.span()
            } else {
                span_of(head)
            };
            let what = if cuts.is_empty() {
                "expected a comparison `LHS >= RHS` (the gap LHS − RHS stays ≥ 0)"
            } else if limit {
                "a limit is one comparison or two, `LOW <= EXPR <= HIGH`"
            } else {
                "a contact keeps one gap ≥ 0: write one comparison (two bounds are a `limit`)"
            };
            return Err(self
                .r
                .src
                .err(sp, what, "not a gap", Some(example.to_string())));
        }
        let at_least: Vec<bool> = cuts
            .iter()
            .map(|&i| matches!(head[i].kind, TokKind::AtLeast))
            .collect();
        if at_least.len() == 2 && at_least[0] != at_least[1] {
            return Err(self.r.src.err(
                span_of(head),
                "the two comparisons of a limit point the same way: `LOW <= EXPR <= HIGH` or `HIGH >= EXPR >= LOW`",
                "mixed comparisons",
                Some(example.to_string()),
            ));
        }
        let mut parts = Vec::with_capacity(cuts.len() + 1);
        let mut from = 0;
        for &cut in cuts.iter().chain(std::iter::once(&head.len())) {
            let at = head
                .get(cut.min(head.len() - 1))
                .map_or(self.st.span(), |t| t.span.clone());
            parts.push(self.r.expr(&head[from..cut], at)?);
            from = cut + 1;
        }
        Ok(ContactSpec::Gap {
            parts,
            at_least,
            span: span_of(head),
        })
    }

    /// `POINT on SURFACE plane|line VECTOR [through (x, y)] [radius R]`.
    fn contact_point(&self, c: &Clauses<'s>, example: &str) -> R<ContactSpec> {
        let point = self.r.name(c.head, "point or body", self.st.span())?;
        let surface = self
            .r
            .name(self.required(c, "on", "on ground")?, "body", self.st.span())?;
        let (line, toks) = match (c.get("plane"), c.get("line")) {
            (Some(t), None) => (false, t),
            (None, Some(t)) => (true, t),
            _ => return Err(self.r.src.err(
                self.st.span(),
                "a point's contact is with a `plane NORMAL` or a `line DIRECTION` of its surface",
                "which surface?",
                Some(example.to_string()),
            )),
        };
        Ok(ContactSpec::Point(Box::new(PointContact {
            point,
            surface,
            line,
            vector: self.r.vector(toks, self.st.span())?,
            through: self.optional_vector(c, "through")?,
            radius: self.optional_expr(c, "radius")?,
        })))
    }

    /// `rolling NAME BODY radius R [axis (ax, ay, az)] [normal (nx, ny, nz)]`.
    fn rolling(&self) -> R<Kind> {
        let c = self.clauses(&["radius", "axis", "normal"])?;
        let body = self.r.name(c.head, "body", self.st.span())?;
        let normal = match c.get("normal") {
            None => None,
            Some(t) => Some(self.r.vector(t, self.st.span())?),
        };
        Ok(Kind::Rolling {
            body,
            radius: self.expr_of(&c, "radius", "radius r")?,
            axis: self.optional_vector(&c, "axis")?,
            normal,
        })
    }

    /// `torsion stiffness K between BODY1 BODY2 [angle A0]`.
    fn torsion(&self) -> R<Kind> {
        let c = self.clauses(&["stiffness", "between", "angle"])?;
        self.no_head(&c)?;
        let stiffness = self.expr_of(&c, "stiffness", "stiffness k")?;
        let pair = self.required(&c, "between", "between base arm")?;
        if pair.len() != 2 || pair.iter().any(|t| t.word().is_none()) {
            return Err(self.r.src.err(
                span_of(pair),
                "`between` takes two bodies",
                "expected two names",
                None,
            ));
        }
        Ok(Kind::Torsion {
            stiffness,
            from: self.r.name(&pair[..1], "body", self.st.span())?,
            to: self.r.name(&pair[1..], "body", self.st.span())?,
            rest: self.optional_expr(&c, "angle")?,
        })
    }

    fn potential(&self) -> R<Kind> {
        let c = self.clauses(&[])?;
        Ok(Kind::Potential {
            energy: self.r.expr(c.head, self.kw_span())?,
        })
    }

    fn force(&self) -> R<Kind> {
        let c = self.clauses(&["at", "on"])?;
        let vector = self.r.vector(c.head, self.kw_span())?;
        let at = self.required(&c, "at", "at tip")?;
        let place = if at.len() == 1 && at[0].word().is_some() {
            if let Some(sp) = c.keyword_span("on") {
                return Err(self.r.src.err(
                    sp,
                    "a force at a named point takes no `on`",
                    "not needed",
                    Some("the point already belongs to a body".into()),
                ));
            }
            Place::Point(self.r.name(at, "point", self.st.span())?)
        } else {
            Place::Position {
                at: self.r.vector(at, self.st.span())?,
                on: c
                    .get("on")
                    .map(|t| self.r.name(t, "body", self.st.span()))
                    .transpose()?,
            }
        };
        Ok(Kind::Force { vector, place })
    }

    fn moment(&self) -> R<Kind> {
        let c = self.clauses(&["on", "reaction"])?;
        let head = c.head;
        let is_vector = matches!(head.first().map(|t| &t.kind), Some(TokKind::Open))
            && self.r.vector(head, self.kw_span()).is_ok();
        let value = if is_vector {
            MomentValue::Vector(self.r.vector(head, self.kw_span())?)
        } else {
            MomentValue::Scalar(self.r.expr(head, self.kw_span())?)
        };
        Ok(Kind::Moment {
            value,
            on: self
                .r
                .name(self.required(&c, "on", "on rod")?, "body", self.st.span())?,
            reaction: c
                .get("reaction")
                .map(|t| self.r.name(t, "body", self.st.span()))
                .transpose()?,
        })
    }

    fn friction(&self) -> R<Kind> {
        let c = self.clauses(&["at", "coefficient", "static", "radius", "normal", "along"])?;
        self.no_head(&c)?;
        let joint = self.r.name(
            self.required(&c, "at", "at pivot")?,
            "joint",
            self.st.span(),
        )?;
        let coefficient = self.expr_of(&c, "coefficient", "coefficient mu")?;
        let static_coefficient = self.optional_expr(&c, "static")?;
        let radius = self.optional_expr(&c, "radius")?;
        let normal = match c.get("normal") {
            None => {
                if let Some(sp) = c.keyword_span("along") {
                    return Err(self.r.src.err(
                        sp,
                        "`along` follows `normal`: `normal along (ux, uy)`",
                        "misplaced",
                        None,
                    ));
                }
                None
            }
            Some(normal_toks) => {
                let normal_kw = c.keyword_span("normal").unwrap_or_else(|| self.st.span());
                Some(match (normal_toks, c.get("along")) {
                    ([t], None) if t.word() == Some("resultant") => Normal::Resultant,
                    ([], Some(along)) => Normal::Along(self.r.vector(along, normal_kw)?),
                    _ => {
                        let sp = if normal_toks.is_empty() {
                            normal_kw
                        } else {
                            span_of(normal_toks)
                        };
                        return Err(self.r.src.err(
                            sp,
                            "expected `normal along (ux, uy)` or `normal resultant`",
                            "not understood",
                            Some("the lecture's model takes N along the rod: `normal along (-sin(theta), cos(theta))`; a journal bearing uses `normal resultant`".into()),
                        ));
                    }
                })
            }
        };
        Ok(Kind::Friction {
            joint,
            coefficient,
            static_coefficient,
            radius,
            normal,
        })
    }
}

/// A hint for text where none was expected: a vector after a name usually means a
/// missing `at`.
fn hint_for_stray(head: &[Tok]) -> Option<String> {
    matches!(head.first().map(|t| &t.kind), Some(TokKind::Open))
        .then(|| "a position is written after `at`: `at (x, y)`".to_string())
}
