//! Dimensions of what a model (or a hand derivation) writes, on the syntax tree,
//! so that a problem is shown at the term that causes it: a sum whose terms
//! disagree, a function of something that is not dimensionless, a quantity of
//! the wrong kind where a statement expects one (a mass in metres, an energy
//! that is not an energy). Names without a unit are unknown, not guessed: what
//! depends on them is not checked, and they are listed.

use crate::clauses::{Expr, Vector};
use crate::scope::Scope;
use crate::statements::{Decl, JointSpec, Kind, MomentValue, Moments, Orientation, Place, Target};
use crate::statements::{Motion, PointPlace, RotationKind, RotationSpec};
use mech::Model;
use std::collections::BTreeSet;
use std::ops::Range;
use sym::{AstKind, Dimension, Exponent};

/// One dimension problem, at its text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DimensionProblem {
    /// Byte span in the file.
    pub span: Range<usize>,
    /// What is wrong, in a sentence.
    pub message: String,
    /// A short label for the underlined text.
    pub label: String,
}

/// Everything the dimension check found in one file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct DimensionReport {
    /// The problems, in text order.
    pub problems: Vec<DimensionProblem>,
    /// Names used whose dimension is unknown (no `unit`), sorted.
    pub unknown: Vec<String>,
}

/// Infers dimensions over syntax trees, collecting problems.
pub(crate) struct Dims<'a> {
    scope: &'a Scope,
    model: &'a Model,
    /// Extra names (a hand derivation's `let`s), looked up first.
    pub extra: Vec<(String, Option<Dimension>)>,
    pub problems: Vec<DimensionProblem>,
    unknown: BTreeSet<String>,
}

fn show(d: Dimension) -> String {
    d.to_string()
}

impl<'a> Dims<'a> {
    pub fn new(scope: &'a Scope, model: &'a Model) -> Dims<'a> {
        Dims {
            scope,
            model,
            extra: Vec::new(),
            problems: Vec::new(),
            unknown: BTreeSet::new(),
        }
    }

    pub fn report(mut self) -> DimensionReport {
        self.problems.sort_by_key(|p| (p.span.start, p.span.end));
        self.problems.dedup();
        DimensionReport {
            problems: self.problems,
            unknown: self.unknown.into_iter().collect(),
        }
    }

    fn problem(&mut self, span: Range<usize>, message: String, label: impl Into<String>) {
        self.problems.push(DimensionProblem {
            span,
            message,
            label: label.into(),
        });
    }

    /// The dimension a name stands for.
    pub fn name(&mut self, n: &str) -> Option<Dimension> {
        if let Some((_, d)) = self.extra.iter().find(|(x, _)| x == n) {
            return *d;
        }
        let entry = self.scope.entries.get(n)?;
        let model = self.model;
        let d = model
            .cx
            .dimension_of(entry.id, &|s| model.symbol_dimension(s))
            .ok()
            .flatten();
        if d.is_none() {
            // name what lacks a unit: the declared symbols the name stands on
            for s in model.cx.free_symbols(entry.id) {
                if model.symbol_dimension(s).is_none() {
                    let sym = model.cx.symbol(s);
                    let base = match sym.kind {
                        sym::SymbolKind::Derivative { of, .. } => model.cx.symbol(of).name.clone(),
                        _ => sym.name.clone(),
                    };
                    if !base.starts_with("lambda_") {
                        self.unknown.insert(base);
                    }
                }
            }
        }
        d
    }

    /// The dimension of `e`; when `expected` is known, a sum's terms are judged
    /// against it (the odd one out is the one that is not of that dimension).
    pub fn expr(&mut self, e: &Expr, expected: Option<Dimension>) -> Option<Dimension> {
        self.ast(&e.ast, e.offset, expected)
    }

    fn ast(&mut self, a: &sym::Ast, off: usize, expected: Option<Dimension>) -> Option<Dimension> {
        let span = a.span.start + off..a.span.end + off;
        match &a.kind {
            AstKind::Number(_) => Some(Dimension::NONE),
            AstKind::Name(n) => self.name(n),
            AstKind::Neg(x) => self.ast(x, off, expected),
            AstKind::Sum(terms) => {
                // a number written in a sum is in the unit of the sum (`X + 0.5`
                // in a position is half a metre): it takes the others' dimension
                let mut dims: Vec<(Range<usize>, Option<Dimension>)> = Vec::new();
                for (_, t) in terms {
                    if !self.numeric(t) {
                        let d = self.ast(t, off, expected);
                        dims.push((t.span.start + off..t.span.end + off, d));
                    }
                }
                // the sum's dimension: the expected one if a term has it, else
                // the most common one (the first of those, on a tie)
                let known: Vec<Dimension> = dims.iter().filter_map(|x| x.1).collect();
                if known.is_empty() {
                    return None;
                }
                let majority = known
                    .iter()
                    .copied()
                    .max_by_key(|d| {
                        let count = known.iter().filter(|x| *x == d).count();
                        let first = known.iter().position(|x| x == d).unwrap_or(0);
                        (count, usize::MAX - first)
                    })
                    .unwrap_or(Dimension::NONE);
                let sum_dim = match expected {
                    Some(x) if known.contains(&x) => x,
                    _ => majority,
                };
                for (sp, d) in dims {
                    if let Some(d) = d {
                        if d != sum_dim {
                            self.problem(
                                sp,
                                format!(
                                    "the terms of this sum disagree: this one is {}, the others {}",
                                    show(d),
                                    show(sum_dim)
                                ),
                                format!("{} among {}", show(d), show(sum_dim)),
                            );
                        }
                    }
                }
                Some(sum_dim)
            }
            AstKind::Product(factors) => {
                let mut d = Dimension::NONE;
                let mut known = true;
                let mut number = false;
                for (divides, f) in factors {
                    number |= matches!(f.kind, AstKind::Number(_));
                    match self.ast(f, off, None) {
                        Some(df) if *divides => d = d.over(df),
                        Some(df) => d = d.times(df),
                        None => known = false,
                    }
                }
                // `2*sin(3*t)` as a force: the number carries the unit, so the
                // product is whatever its place needs
                if number && d.is_none() {
                    return None;
                }
                known.then_some(d)
            }
            AstKind::Pow(b, e) => {
                let db = self.ast(b, off, None);
                let de = self.ast(e, off, None);
                if let Some(de) = de {
                    if !de.is_none() {
                        self.problem(
                            e.span.start + off..e.span.end + off,
                            format!(
                                "an exponent must be dimensionless; this one is {}",
                                show(de)
                            ),
                            "not dimensionless",
                        );
                    }
                }
                match db {
                    Some(db) if db.is_none() => Some(Dimension::NONE),
                    Some(db) => match constant_exponent(e) {
                        Some(x) => Some(db.pow(x)),
                        None => {
                            self.problem(
                                span,
                                format!(
                                    "a power of a quantity with a dimension ({}) needs a constant exponent",
                                    show(db)
                                ),
                                "varying exponent",
                            );
                            None
                        }
                    },
                    None => None,
                }
            }
            AstKind::Call { name, args, .. } => {
                let arg = args.first()?;
                let da = self.ast(arg, off, None);
                match name.as_str() {
                    "sqrt" => da.map(|d| d.pow(Exponent::new(1, 2))),
                    "abs" => da,
                    "sign" | "sgn" => Some(Dimension::NONE),
                    _ => {
                        // `sin(3*t)`: a number in the argument may carry the unit
                        // (3 rad/s) that makes it dimensionless
                        let with_number = has_number(arg);
                        if let Some(d) = da.filter(|_| !with_number) {
                            if !d.is_none() {
                                self.problem(
                                    arg.span.start + off..arg.span.end + off,
                                    format!(
                                        "the argument of `{name}` must be dimensionless (an angle, a ratio); this one is {}",
                                        show(d)
                                    ),
                                    "not dimensionless",
                                );
                            }
                        }
                        Some(Dimension::NONE)
                    }
                }
            }
        }
    }

    /// Is `a` made of numbers (and named constants such as π) only?
    pub fn numeric(&self, a: &sym::Ast) -> bool {
        a.names().iter().all(|(n, _)| {
            self.extra.iter().all(|(x, _)| x != n)
                && self.scope.entries.get(*n).is_some_and(|e| {
                    e.class == crate::scope::class::CONST && e.what == "the constant π"
                })
        })
    }

    /// Checks that `e` has dimension `expected`, naming it as `what`. A value
    /// written as a number alone is taken in the expected unit.
    pub fn expect(&mut self, e: &Expr, expected: Dimension, what: &str) -> Option<Dimension> {
        if self.numeric(&e.ast) {
            return Some(expected);
        }
        let d = self.expr(e, Some(expected))?;
        if d != expected {
            self.problem(
                e.span.clone(),
                format!("{what} is {}; this is {}", show(expected), show(d)),
                format!("{} instead of {}", show(d), show(expected)),
            );
        }
        Some(d)
    }

    /// Checks every component of `v` (times its scale) against `expected`.
    pub fn expect_vector(&mut self, v: &Vector, expected: Dimension, what: &str) {
        let scale = match &v.scale {
            Some(s) => match self.expr(s, None) {
                Some(d) => Some(d),
                None => {
                    for p in &v.parts {
                        self.expr(p, None);
                    }
                    return;
                }
            },
            None => None,
        };
        for p in &v.parts {
            match scale {
                None => {
                    self.expect(p, expected, what);
                }
                Some(s) => {
                    let part = expected.over(s);
                    self.expect(p, part, &format!("{what} (divided by its scale)"));
                }
            }
        }
    }

    /// Infers every component, expecting nothing.
    fn any_vector(&mut self, v: &Vector) {
        if let Some(s) = &v.scale {
            self.expr(s, None);
        }
        for p in &v.parts {
            self.expr(p, None);
        }
    }
}

/// Does `a` contain a number literal (outside exponents)?
fn has_number(a: &sym::Ast) -> bool {
    match &a.kind {
        AstKind::Number(_) => true,
        AstKind::Name(_) => false,
        AstKind::Neg(x) => has_number(x),
        AstKind::Sum(ts) | AstKind::Product(ts) => ts.iter().any(|(_, t)| has_number(t)),
        AstKind::Pow(b, _) => has_number(b),
        AstKind::Call { args, .. } => args.iter().any(has_number),
    }
}

/// The value of an exponent written with numbers only (`2`, `-1`, `1/2`, `(3)`).
fn constant_exponent(e: &sym::Ast) -> Option<Exponent> {
    fn value(a: &sym::Ast) -> Option<(i64, i64)> {
        match &a.kind {
            AstKind::Number(r) => {
                let (n, d) = r.numer_denom();
                Some((i64::try_from(n).ok()?, i64::try_from(d).ok()?))
            }
            AstKind::Neg(x) => value(x).map(|(n, d)| (-n, d)),
            AstKind::Product(fs) => {
                let mut acc = (1i64, 1i64);
                for (div, f) in fs {
                    let (n, d) = value(f)?;
                    acc = if *div {
                        (acc.0.checked_mul(d)?, acc.1.checked_mul(n)?)
                    } else {
                        (acc.0.checked_mul(n)?, acc.1.checked_mul(d)?)
                    };
                }
                Some(acc)
            }
            _ => None,
        }
    }
    let (n, d) = value(e)?;
    if d == 0 {
        return None;
    }
    Some(Exponent::new(
        i32::try_from(n).ok()?,
        i32::try_from(d).ok()?,
    ))
}

/// Checks the dimensions of every statement of a model against what the
/// statement says it is. A model that declares no unit at all is written in
/// units of its own (`exp(-t)` with t in its time unit): nothing is judged,
/// every name is reported as of unknown dimension.
pub(crate) fn check_model(decls: &[Decl], scope: &Scope, model: &Model) -> DimensionReport {
    let mut dims = Dims::new(scope, model);
    let (mass, length) = (Dimension::mass(), Dimension::length());
    let (time, energy, force) = (Dimension::time(), Dimension::energy(), Dimension::force());
    let inertia = mass.times(length).times(length);
    let angle = Dimension::NONE;
    let joint_kind = |name: &str| {
        decls.iter().find_map(|d| match &d.kind {
            Kind::Joint { spec, .. } if d.name.as_ref().is_some_and(|n| n.name == name) => {
                Some(spec.clone())
            }
            _ => None,
        })
    };
    let declared = |d: &Decl| d.name.as_ref().map(|n| n.name.clone()).unwrap_or_default();
    for d in decls {
        match &d.kind {
            Kind::Parameter { value, .. } => {
                let own = dims.name(&declared(d));
                if let Some(v) = value {
                    match own {
                        Some(u) => {
                            dims.expect(v, u, "the value of a parameter in this unit");
                        }
                        None => {
                            dims.expr(v, None);
                        }
                    }
                }
            }
            Kind::Let { value, .. } => {
                dims.expr(value, None);
            }
            Kind::Coordinate {
                initial,
                rate,
                guess,
                ..
            } => {
                let q = dims.name(&declared(d));
                for (e, per_time) in [(initial, false), (guess, false), (rate, true)] {
                    let Some(e) = e else { continue };
                    match q {
                        Some(q) if per_time => {
                            dims.expect(e, q.over(time), "an initial rate of this coordinate");
                        }
                        Some(q) => {
                            dims.expect(e, q, "an initial value of this coordinate");
                        }
                        None => {
                            dims.expr(e, None);
                        }
                    }
                }
            }
            Kind::Input { definition, .. } => {
                if let Some(e) = definition {
                    match dims.name(&declared(d)) {
                        Some(u) => {
                            dims.expect(e, u, "this input");
                        }
                        None => {
                            dims.expr(e, None);
                        }
                    }
                }
            }
            Kind::Particle { mass: m, at } => {
                dims.expect(m, mass, "a mass");
                if let Some(at) = at {
                    dims.expect_vector(at, length, "a position");
                }
            }
            Kind::Body {
                mass: m,
                inertia: spec,
                at,
                orientation,
            } => {
                dims.expect(m, mass, "a mass");
                match &spec.moments {
                    Moments::Scalar(e) => {
                        dims.expect(e, inertia, "a moment of inertia");
                    }
                    Moments::Principal(v) => dims.expect_vector(v, inertia, "a moment of inertia"),
                }
                if let Some(p) = &spec.products {
                    dims.expect_vector(p, inertia, "a product of inertia");
                }
                if let Some(at) = at {
                    dims.expect_vector(at, length, "a position");
                }
                match orientation {
                    Some(Orientation::Angle(a)) => {
                        dims.expect(a, angle, "an angle");
                    }
                    Some(Orientation::Rotation(r)) => rotation(&mut dims, r),
                    None => {}
                }
            }
            Kind::Point { place, .. } => match place {
                PointPlace::At(v) | PointPlace::Offset(v) => {
                    dims.expect_vector(v, length, "a position")
                }
            },
            Kind::Joint {
                spec,
                at,
                placement,
                closure,
                ..
            } => {
                if let JointSpec::Pin { axis: Some(v) } = spec {
                    dims.any_vector(v);
                }
                if let JointSpec::Slider { along } = spec {
                    dims.any_vector(along);
                }
                if let Some(at) = at {
                    dims.expect_vector(at, length, "a position");
                }
                if let Some(p) = placement {
                    for v in [&p.from, &p.to].into_iter().flatten() {
                        dims.expect_vector(v, length, "a position");
                    }
                    match &p.motion {
                        Motion::Angle(a) => {
                            dims.expect(a, angle, "an angle");
                        }
                        Motion::Distance(x) => {
                            dims.expect(x, length, "a distance");
                        }
                        Motion::Rotation(r) => rotation(&mut dims, r),
                    }
                }
                if let Some(c) = closure {
                    for v in [&c.from, &c.to].into_iter().flatten() {
                        dims.expect_vector(v, length, "a position");
                    }
                }
            }
            Kind::Gravity { g, along } => {
                dims.expect(g, length.over(time).over(time), "gravity");
                if let Some(v) = along {
                    dims.any_vector(v);
                }
            }
            Kind::Spring {
                stiffness,
                length: free,
                target,
            } => match target {
                Target::On(s) => {
                    if let Some(ds) = dims.expr(s, None) {
                        dims.expect(
                            stiffness,
                            energy.over(ds).over(ds),
                            "the stiffness of a spring on this measure",
                        );
                        if let Some(l0) = free {
                            dims.expect(l0, ds, "a free length of this measure");
                        }
                    } else {
                        dims.expr(stiffness, None);
                    }
                }
                _ => {
                    dims.expect(stiffness, force.over(length), "a spring's stiffness");
                    if let Some(l0) = free {
                        dims.expect(l0, length, "a free length");
                    }
                }
            },
            Kind::Damper {
                coefficient,
                target,
            } => {
                let expected = match target {
                    Target::On(s) => dims
                        .expr(s, None)
                        .map(|ds| energy.times(time).over(ds).over(ds)),
                    Target::Between(..) => Some(force.times(time).over(length)),
                    Target::At(j) => match joint_kind(&j.name) {
                        Some(JointSpec::Slider { .. }) => Some(force.times(time).over(length)),
                        Some(_) => Some(energy.times(time)),
                        None => None,
                    },
                };
                match expected {
                    Some(x) => {
                        dims.expect(coefficient, x, "a damping coefficient here");
                    }
                    None => {
                        dims.expr(coefficient, None);
                    }
                }
            }
            Kind::Potential { energy: v } => {
                dims.expect(v, energy, "a potential energy");
            }
            Kind::Constraint { lhs, rhs, .. } => {
                let l = dims.expr(lhs, None);
                // a side that is a number (`= 0`) is in the other side's unit
                if dims.numeric(&rhs.ast) {
                    continue;
                }
                let r = dims.expr(rhs, l);
                if let (Some(l), Some(r)) = (l, r) {
                    if l != r {
                        dims.problem(
                            rhs.span.clone(),
                            format!(
                                "the two sides of this constraint disagree: {} on the left, {} on the right",
                                show(l),
                                show(r)
                            ),
                            format!("{} against {}", show(r), show(l)),
                        );
                    }
                }
            }
            Kind::Rolling {
                radius,
                axis,
                normal,
                ..
            } => {
                dims.expect(radius, length, "a radius");
                for v in [axis, normal].into_iter().flatten() {
                    dims.any_vector(v);
                }
            }
            Kind::Torsion {
                stiffness, rest, ..
            } => {
                dims.expect(
                    stiffness,
                    energy,
                    "a torsion stiffness (per radian squared)",
                );
                if let Some(a) = rest {
                    dims.expect(a, angle, "an angle");
                }
            }
            Kind::Force { vector, place } => {
                dims.expect_vector(vector, force, "a force");
                if let Place::Position { at, .. } = place {
                    dims.expect_vector(at, length, "a position");
                }
            }
            Kind::Moment { value, on, .. } => match value {
                MomentValue::Scalar(e) => {
                    // on a coordinate: a generalized force, energy per unit of it
                    let on_coordinate = model
                        .coordinates
                        .iter()
                        .find(|c| model.cx.symbol(c.symbol).name == on.name)
                        .map(|c| c.dimension);
                    match on_coordinate {
                        Some(Some(q)) => {
                            dims.expect(
                                e,
                                energy.over(q),
                                "a generalized force on this coordinate",
                            );
                        }
                        Some(None) => {
                            dims.expr(e, None);
                        }
                        None => {
                            dims.expect(e, energy, "a moment");
                        }
                    }
                }
                MomentValue::Vector(v) => dims.expect_vector(v, energy, "a moment"),
            },
            Kind::Contact { .. } => contact(&mut dims, &d.kind, length),
            Kind::Friction {
                coefficient,
                static_coefficient,
                radius,
                normal,
                ..
            } => {
                dims.expect(coefficient, Dimension::NONE, "a friction coefficient");
                if let Some(s) = static_coefficient {
                    dims.expect(s, Dimension::NONE, "a friction coefficient");
                }
                if let Some(r) = radius {
                    dims.expect(r, length, "a pin radius");
                }
                if let Some(crate::statements::Normal::Along(v)) = normal {
                    dims.any_vector(v);
                }
            }
        }
    }
    let mut report = dims.report();
    if !model.declares_units() {
        report.problems.clear();
    }
    report
}

/// A contact's coefficients are numbers; the sides of its comparisons share a
/// dimension (a number side is in the other's); a point's plane is placed by
/// lengths.
fn contact(dims: &mut Dims, kind: &Kind, length: Dimension) {
    let Kind::Contact {
        spec,
        restitution,
        friction,
    } = kind
    else {
        return;
    };
    dims.expect(restitution, Dimension::NONE, "a coefficient of restitution");
    if let Some(f) = friction {
        dims.expect(f, Dimension::NONE, "a friction coefficient");
    }
    match spec {
        crate::statements::ContactSpec::Gap { parts, .. } => {
            let mut first = None;
            for p in parts {
                if dims.numeric(&p.ast) {
                    continue;
                }
                let d = dims.expr(p, first);
                match (first, d) {
                    (None, _) => first = d,
                    (Some(f), Some(d)) if f != d => dims.problem(
                        p.span.clone(),
                        format!(
                            "the sides of this comparison disagree: {} against {}",
                            show(f),
                            show(d)
                        ),
                        format!("{} against {}", show(d), show(f)),
                    ),
                    _ => {}
                }
            }
        }
        crate::statements::ContactSpec::Point(p) => {
            dims.any_vector(&p.vector);
            if let Some(t) = &p.through {
                dims.expect_vector(t, length, "a position");
            }
            if let Some(r) = &p.radius {
                dims.expect(r, length, "a radius");
            }
        }
    }
}

fn rotation(dims: &mut Dims, r: &RotationSpec) {
    match &r.kind {
        RotationKind::Sequence { angles, .. } => {
            for a in angles {
                dims.expect(a, Dimension::NONE, "an angle");
            }
        }
        RotationKind::AxisAngle { axis, angle } => {
            dims.any_vector(axis);
            dims.expect(angle, Dimension::NONE, "an angle");
        }
    }
}
