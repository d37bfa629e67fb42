//! The statements of the format as typed records, one reader function per
//! statement kind. Names are kept as written (resolved later, so that a statement
//! may refer to one further down); expressions are parsed, not built.

use crate::clauses::{span_of, ClauseReader, Clauses, Expr, NameRef, Vector, STATEMENTS};
use crate::source::R;
use crate::syntax::{Statement, Tok, TokKind};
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

/// A joint's kind.
#[derive(Clone, Debug)]
pub(crate) enum JointSpec {
    Pin,
    Slider { along: Vector },
}

/// The content of a statement.
#[derive(Clone, Debug)]
pub(crate) enum Kind {
    Parameter {
        value: Option<Expr>,
        unit: Option<String>,
        latex: Option<String>,
    },
    Let {
        value: Expr,
        latex: Option<String>,
    },
    Coordinate {
        initial: Option<Expr>,
        rate: Option<Expr>,
        latex: Option<String>,
    },
    Input {
        definition: Option<Expr>,
    },
    Particle {
        mass: Expr,
        at: Vector,
    },
    Body {
        mass: Expr,
        inertia: Expr,
        at: Vector,
        angle: Expr,
    },
    Point {
        on: NameRef,
        at: Vector,
    },
    Joint {
        spec: JointSpec,
        parent: NameRef,
        child: NameRef,
        at: Vector,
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
    Force {
        vector: Vector,
        place: Place,
    },
    Moment {
        value: Expr,
        on: NameRef,
        reaction: Option<NameRef>,
    },
    Friction {
        joint: NameRef,
        coefficient: Expr,
        radius: Expr,
        normal: Normal,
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
            unit: c
                .get("unit")
                .map(|t| self.r.src.text[span_of(t)].to_string()),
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
        let c = self.clauses(&["rate", "latex"])?;
        Ok(Kind::Coordinate {
            initial: self.value(c.head)?,
            rate: self.optional_expr(&c, "rate")?,
            latex: self.latex(&c)?,
        })
    }

    fn input(&self) -> R<Kind> {
        let c = self.clauses(&[])?;
        Ok(Kind::Input {
            definition: self.value(c.head)?,
        })
    }

    fn particle(&self) -> R<Kind> {
        let c = self.clauses(&["mass", "at"])?;
        self.no_head(&c)?;
        let mass = self.expr_of(&c, "mass", "mass m")?;
        Ok(Kind::Particle {
            at: self.vector_of(&c, "at", "at (x, y)")?,
            mass,
        })
    }

    fn body(&self) -> R<Kind> {
        let c = self.clauses(&["mass", "inertia", "at", "angle"])?;
        self.no_head(&c)?;
        let mass = self.expr_of(&c, "mass", "mass m")?;
        let at = self.vector_of(&c, "at", "at (x, y)")?;
        let inertia = self.expr_of(&c, "inertia", "inertia m*l^2/12")?;
        let angle = self.expr_of(&c, "angle", "angle theta")?;
        Ok(Kind::Body {
            mass,
            inertia,
            at,
            angle,
        })
    }

    fn point(&self) -> R<Kind> {
        let c = self.clauses(&["on", "at"])?;
        self.no_head(&c)?;
        let on = self
            .r
            .name(self.required(&c, "on", "on rod")?, "body", self.st.span())?;
        Ok(Kind::Point {
            on,
            at: self.vector_of(&c, "at", "at (x, y)")?,
        })
    }

    fn joint(&self) -> R<Kind> {
        let c = self.clauses(&["pin", "slider", "at", "along"])?;
        self.no_head(&c)?;
        let (kind_kw, pair) = match (c.get("pin"), c.get("slider")) {
            (Some(p), None) => ("pin", p),
            (None, Some(p)) => ("slider", p),
            _ => {
                return Err(self.r.src.err(
                    self.st.span(),
                    "a joint is either `pin` or `slider`",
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
        let spec = if kind_kw == "pin" {
            if let Some(sp) = c.keyword_span("along") {
                return Err(self.r.src.err(
                    sp,
                    "a pin takes no `along`",
                    "not for a pin",
                    Some("`along (ux, uy)` is the direction of a `slider`".into()),
                ));
            }
            JointSpec::Pin
        } else {
            JointSpec::Slider {
                along: self.vector_of(&c, "along", "along (1, 0)")?,
            }
        };
        Ok(Kind::Joint {
            spec,
            parent,
            child,
            at: self.vector_of(&c, "at", "at (X, 0)")?,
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
        Ok(Kind::Moment {
            value: self.r.expr(c.head, self.kw_span())?,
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
        let c = self.clauses(&["at", "coefficient", "radius", "normal", "along"])?;
        self.no_head(&c)?;
        let joint = self.r.name(
            self.required(&c, "at", "at pivot")?,
            "joint",
            self.st.span(),
        )?;
        let coefficient = self.expr_of(&c, "coefficient", "coefficient mu")?;
        let radius = self.expr_of(&c, "radius", "radius e")?;
        let normal_toks = self.required(&c, "normal", "normal along (-sin(theta), cos(theta))")?;
        let normal_kw = c.keyword_span("normal").unwrap_or_else(|| self.st.span());
        let normal = match (normal_toks, c.get("along")) {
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
        };
        Ok(Kind::Friction {
            joint,
            coefficient,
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
