//! Reads statements into a [`mech::Model`], resolving names and reporting every
//! problem at its place in the file.

use crate::error::ModelError;
use crate::syntax::{matching_close, statements, Statement, Tok, TokKind};
use mech::{
    Attachment, Body, Damper, DamperKind, Definition, Force, Friction, Gravity, Input, Joint,
    JointKind, Model, Moment, NormalForce, Point, Spring, SpringKind, Vec2,
};
use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;
use sym::suggest;
use sym::Id;

/// Words that start statements.
pub const STATEMENTS: &[&str] = &[
    "parameter",
    "let",
    "coordinate",
    "input",
    "particle",
    "body",
    "point",
    "joint",
    "gravity",
    "spring",
    "damper",
    "potential",
    "force",
    "moment",
    "friction",
];

/// Words that start clauses inside statements (reserved: not usable as names).
pub const CLAUSES: &[&str] = &[
    "unit",
    "latex",
    "rate",
    "mass",
    "inertia",
    "at",
    "angle",
    "on",
    "pin",
    "slider",
    "along",
    "coefficient",
    "radius",
    "normal",
    "stiffness",
    "between",
    "length",
    "reaction",
];

/// A model read from a file, with where its parts were declared.
#[derive(Debug)]
pub struct ModelFile {
    /// The model.
    pub model: Model,
    /// Byte span of each coordinate's declaration, in coordinate order.
    pub coordinate_spans: Vec<Range<usize>>,
    /// The file's text.
    pub text: Arc<str>,
    /// The file's name as given.
    pub file: String,
}

struct Clauses<'s> {
    head: &'s [Tok],
    items: Vec<(&'s str, Range<usize>, &'s [Tok])>,
}

impl<'s> Clauses<'s> {
    fn get(&self, kw: &str) -> Option<&'s [Tok]> {
        self.items
            .iter()
            .find(|(k, _, _)| *k == kw)
            .map(|(_, _, t)| *t)
    }
}

struct Reader<'a> {
    file: &'a str,
    text: Arc<str>,
    model: Model,
    names: HashMap<String, Id>,
    declared_at: HashMap<String, Range<usize>>,
    bodies: HashMap<String, usize>,
    points: HashMap<String, usize>,
    joints: HashMap<String, usize>,
    coordinate_spans: Vec<Range<usize>>,
}

type R<T> = Result<T, ModelError>;

fn span_of(toks: &[Tok]) -> Range<usize> {
    toks[0].span.start..toks[toks.len() - 1].span.end
}

/// Reads a model from its text; `file` names it in diagnostics.
pub fn read_model(file: &str, text: &str) -> R<ModelFile> {
    let text: Arc<str> = Arc::from(text);
    let name = std::path::Path::new(file)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("model")
        .to_string();
    let mut r = Reader {
        file,
        text: text.clone(),
        model: Model::new(&name),
        names: HashMap::new(),
        declared_at: HashMap::new(),
        bodies: HashMap::new(),
        points: HashMap::new(),
        joints: HashMap::new(),
        coordinate_spans: Vec::new(),
    };
    let stmts = statements(&text).map_err(|(span, msg, hint)| r.err(span, msg, "here", hint))?;
    for w in ["t", "pi"] {
        let s = r
            .model
            .cx
            .lookup(w)
            .expect("t and pi exist in every context");
        let id = r.model.cx.sym(s);
        r.names.insert(w.into(), id);
    }
    for st in &stmts {
        r.declare(st)?;
    }
    for st in &stmts {
        r.statement(st)?;
    }
    r.finish()
}

impl Reader<'_> {
    fn err(
        &self,
        span: Range<usize>,
        message: impl Into<String>,
        label: impl Into<String>,
        hint: Option<String>,
    ) -> ModelError {
        ModelError::new(self.file, &self.text, span, message, label, hint)
    }

    fn keyword<'s>(&self, st: &'s Statement) -> R<&'s str> {
        let t = &st.toks[0];
        match t.word() {
            Some(w) if STATEMENTS.contains(&w) => Ok(w),
            Some(w) => {
                let hint = match suggest(w, STATEMENTS.iter().copied()) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => format!("a statement starts with one of: {}", STATEMENTS.join(", ")),
                };
                Err(self.err(
                    t.span.clone(),
                    format!("unknown statement `{w}`"),
                    "not a statement",
                    Some(hint),
                ))
            }
            None => Err(self.err(
                t.span.clone(),
                "a statement must start with a keyword",
                "expected a keyword",
                Some(format!("one of: {}", STATEMENTS.join(", "))),
            )),
        }
    }

    /// Splits a statement into its head (tokens before the first clause) and clauses.
    fn clauses<'s>(&self, st: &'s Statement, kind: &str, allowed: &[&str]) -> R<Clauses<'s>> {
        let toks = &st.toks[1..];
        let mut depth = 0i32;
        let mut starts: Vec<(usize, &'s str)> = Vec::new();
        for (k, t) in toks.iter().enumerate() {
            match &t.kind {
                TokKind::Open => depth += 1,
                TokKind::Close => depth -= 1,
                TokKind::Word(w) if depth == 0 && CLAUSES.contains(&w.as_str()) => {
                    if !allowed.contains(&w.as_str()) {
                        return Err(self.err(
                            t.span.clone(),
                            format!("`{w}` does not belong in a `{kind}` statement"),
                            "not expected here",
                            Some(if allowed.is_empty() {
                                format!("`{kind}` takes no clauses")
                            } else {
                                format!("`{kind}` takes: {}", allowed.join(", "))
                            }),
                        ));
                    }
                    if starts.iter().any(|(_, k2)| *k2 == w.as_str()) {
                        return Err(self.err(
                            t.span.clone(),
                            format!("`{w}` is given twice"),
                            "again here",
                            None,
                        ));
                    }
                    starts.push((k, w.as_str()));
                }
                _ => {}
            }
        }
        let head_end = starts.first().map_or(toks.len(), |&(k, _)| k);
        let mut items = Vec::new();
        for (n, &(k, w)) in starts.iter().enumerate() {
            let end = starts.get(n + 1).map_or(toks.len(), |&(k2, _)| k2);
            let value = &toks[k + 1..end];
            if value.is_empty() && w != "normal" {
                return Err(self.err(
                    toks[k].span.clone(),
                    format!("`{w}` needs a value"),
                    "nothing follows",
                    None,
                ));
            }
            items.push((w, toks[k].span.clone(), value));
        }
        Ok(Clauses {
            head: &toks[..head_end],
            items,
        })
    }

    fn required<'s>(
        &self,
        c: &Clauses<'s>,
        kw: &str,
        st: &Statement,
        example: &str,
    ) -> R<&'s [Tok]> {
        c.get(kw).ok_or_else(|| {
            let first = span_of(&st.toks[..st.toks.len().min(2)]);
            self.err(
                first,
                format!(
                    "`{}` needs `{kw}`",
                    st.toks[0].word().unwrap_or("statement")
                ),
                format!("no `{kw}` given"),
                Some(format!("add e.g. `{example}`")),
            )
        })
    }

    fn name<'s>(
        &self,
        toks: &'s [Tok],
        what: &str,
        at: Range<usize>,
    ) -> R<(&'s str, Range<usize>)> {
        match toks {
            [t] => match t.word() {
                Some(w) => Ok((w, t.span.clone())),
                None => Err(self.err(
                    t.span.clone(),
                    format!("expected a {what} name"),
                    "not a name",
                    None,
                )),
            },
            [] => Err(self.err(at, format!("expected a {what} name"), "missing", None)),
            _ => Err(self.err(
                span_of(toks),
                format!("expected a single {what} name"),
                "more than a name",
                None,
            )),
        }
    }

    fn check_new_name(&self, name: &str, span: &Range<usize>) -> R<()> {
        if STATEMENTS.contains(&name) || CLAUSES.contains(&name) {
            return Err(self.err(
                span.clone(),
                format!("`{name}` is a keyword and cannot be a name"),
                "reserved",
                Some(format!("choose another name, e.g. `{name}_1`")),
            ));
        }
        if name == "t" || name == "pi" {
            return Err(self.err(
                span.clone(),
                format!("`{name}` is predefined"),
                "reserved",
                None,
            ));
        }
        if let Some(prev) = self.declared_at.get(name) {
            let line = self.text[..prev.start].matches('\n').count() + 1;
            return Err(self.err(
                span.clone(),
                format!("`{name}` is already declared on line {line}"),
                "declared again",
                None,
            ));
        }
        Ok(())
    }

    /// Pass 1: names of symbols, bodies, points and joints, so that any statement
    /// may refer to any other.
    fn declare(&mut self, st: &Statement) -> R<()> {
        let kw = self.keyword(st)?;
        let head_name = |r: &Self| -> R<(String, Range<usize>)> {
            let t = st.toks.get(1).ok_or_else(|| {
                r.err(
                    st.span(),
                    format!("`{kw}` needs a name"),
                    "name missing",
                    None,
                )
            })?;
            let w = t.word().ok_or_else(|| {
                r.err(
                    t.span.clone(),
                    format!("expected a name after `{kw}`"),
                    "not a name",
                    None,
                )
            })?;
            Ok((w.to_string(), t.span.clone()))
        };
        match kw {
            "parameter" | "let" => {
                let (n, sp) = head_name(self)?;
                self.check_new_name(&n, &sp)?;
                let id = self.model.cx.parameter(&n);
                if kw == "parameter" {
                    let s = self.model.cx.as_symbol(id).expect("symbol");
                    self.model.parameters.push(mech::Parameter {
                        symbol: s,
                        value: None,
                        unit: None,
                    });
                }
                self.names.insert(n.clone(), id);
                self.declared_at.insert(n, sp);
            }
            "coordinate" => {
                let (n, sp) = head_name(self)?;
                self.check_new_name(&n, &sp)?;
                let q = self.model.coordinate(&n);
                let c = self.model.coordinates.last().expect("just added").clone();
                self.names.insert(n.clone(), q);
                for s in [c.velocity, c.acceleration] {
                    let name = self.model.cx.symbol(s).name.clone();
                    let id = self.model.cx.sym(s);
                    self.names.insert(name, id);
                }
                self.coordinate_spans.push(st.span());
                self.declared_at.insert(n, sp);
            }
            "input" => {
                let (n, sp) = head_name(self)?;
                self.check_new_name(&n, &sp)?;
                let f = self.model.cx.input(&n);
                let s = self.model.cx.as_symbol(f).expect("symbol");
                if let Some(d) = self.model.cx.derivative_symbol_of(s) {
                    let name = self.model.cx.symbol(d).name.clone();
                    let id = self.model.cx.sym(d);
                    self.names.insert(name, id);
                }
                self.model.inputs.push(Input {
                    symbol: s,
                    definition: None,
                });
                self.names.insert(n.clone(), f);
                self.declared_at.insert(n, sp);
            }
            "particle" | "body" | "point" | "joint" => {
                let (n, sp) = head_name(self)?;
                self.check_new_name(&n, &sp)?;
                if n == "ground" {
                    return Err(self.err(
                        sp,
                        "`ground` is the fixed frame and cannot be redeclared",
                        "reserved",
                        None,
                    ));
                }
                let table = match kw {
                    "point" => &mut self.points,
                    "joint" => &mut self.joints,
                    _ => &mut self.bodies,
                };
                let index = table.len();
                table.insert(n.clone(), index);
                self.declared_at.insert(n, sp);
            }
            _ => {}
        }
        Ok(())
    }

    fn expr(&mut self, toks: &[Tok], missing_at: Range<usize>) -> R<Id> {
        if toks.is_empty() {
            return Err(self.err(missing_at, "expected an expression", "nothing here", None));
        }
        let span = span_of(toks);
        let start = span.start;
        let text = self.text[span.clone()].to_string();
        let ast = sym::parse_expression(&text).map_err(|e| {
            let sp = e.span.start + start..e.span.end + start;
            self.err(sp, e.message.clone(), "here", e.hint.clone())
        })?;
        for (name, sp) in ast.names() {
            if !self.names.contains_key(name) {
                let sp = sp.start + start..sp.end + start;
                return Err(self.unknown_symbol(name, sp));
            }
        }
        let names = &self.names;
        self.model
            .cx
            .build(&ast, &mut |_, name, _| Ok(names[name]))
            .map_err(|e| {
                let sp = e.span.start + start..e.span.end + start;
                ModelError::new(
                    self.file,
                    &self.text,
                    sp,
                    e.message.clone(),
                    "here",
                    e.hint.clone(),
                )
            })
    }

    fn unknown_symbol(&self, name: &str, span: Range<usize>) -> ModelError {
        let hint = if STATEMENTS.contains(&name) || CLAUSES.contains(&name) {
            format!("`{name}` is a keyword; a clause cannot be inside parentheses")
        } else {
            match suggest(name, self.names.keys().map(String::as_str)) {
                Some(s) => format!("did you mean `{s}`?"),
                None => format!("declare it, e.g. `parameter {name} = 1`"),
            }
        };
        self.err(
            span,
            format!("unknown symbol `{name}`"),
            "not declared",
            Some(hint),
        )
    }

    /// `(x, y)` or `scalar*(x, y)`.
    fn vector(&mut self, toks: &[Tok], missing_at: Range<usize>) -> R<Vec2> {
        if toks.is_empty() {
            return Err(self.err(
                missing_at,
                "expected a 2-vector `(x, y)`",
                "nothing here",
                None,
            ));
        }
        let not_vector = |r: &Self, extra: &str| {
            r.err(
                span_of(toks),
                format!("expected a 2-vector `(x, y)`{extra}"),
                "not a 2-vector",
                Some("write positions and forces as `(x, y)`, optionally scaled: `f*(cos(a), sin(a))`".into()),
            )
        };
        let last = toks.len() - 1;
        if !matches!(toks[last].kind, TokKind::Close) {
            return Err(not_vector(self, ""));
        }
        // find the `(` matching the final `)`
        let open = (0..=last)
            .rev()
            .find(|&k| {
                matches!(toks[k].kind, TokKind::Open) && matching_close(toks, k) == Some(last)
            })
            .ok_or_else(|| not_vector(self, ""))?;
        let inner = &toks[open + 1..last];
        let mut depth = 0i32;
        let commas: Vec<usize> = inner
            .iter()
            .enumerate()
            .filter_map(|(k, t)| {
                match t.kind {
                    TokKind::Open => depth += 1,
                    TokKind::Close => depth -= 1,
                    TokKind::Comma if depth == 0 => return Some(k),
                    _ => {}
                }
                None
            })
            .collect();
        let is_call = open > 0 && toks[open - 1].word().is_some();
        if is_call {
            return Err(not_vector(self, ""));
        }
        if commas.len() != 1 {
            let extra = if commas.is_empty() {
                ": found one component".to_string()
            } else {
                format!(": found {} components", commas.len() + 1)
            };
            return Err(not_vector(self, &extra));
        }
        let c = commas[0];
        let open_span = toks[open].span.clone();
        let x = self.expr(&inner[..c], open_span.clone())?;
        let y = self.expr(&inner[c + 1..], inner[c].span.clone())?;
        if open == 0 {
            return Ok([x, y]);
        }
        if open < 2 || !matches!(toks[open - 1].kind, TokKind::Op('*')) {
            return Err(not_vector(self, ""));
        }
        let s = self.expr(&toks[..open - 1], toks[0].span.clone())?;
        Ok([self.model.cx.mul2(s, x), self.model.cx.mul2(s, y)])
    }

    fn body_ref(&self, toks: &[Tok], at: Range<usize>) -> R<Attachment> {
        let (n, sp) = self.name(toks, "body", at)?;
        if n == "ground" {
            return Ok(Attachment::Ground);
        }
        self.bodies
            .get(n)
            .map(|&b| Attachment::Body(b))
            .ok_or_else(|| {
                let hint = suggest(n, self.bodies.keys().map(String::as_str).chain(["ground"]))
                    .map(|s| format!("did you mean `{s}`?"))
                    .unwrap_or_else(|| {
                        "declare it with `body` or `particle`, or use `ground`".into()
                    });
                self.err(sp, format!("unknown body `{n}`"), "not a body", Some(hint))
            })
    }

    fn point_ref(&self, toks: &[Tok], at: Range<usize>) -> R<usize> {
        let (n, sp) = self.name(toks, "point", at)?;
        self.points.get(n).copied().ok_or_else(|| {
            let hint = suggest(n, self.points.keys().map(String::as_str))
                .map(|s| format!("did you mean `{s}`?"))
                .unwrap_or_else(|| format!("declare it, e.g. `point {n} on BODY at (x, y)`"));
            self.err(
                sp,
                format!("unknown point `{n}`"),
                "not a point",
                Some(hint),
            )
        })
    }

    fn joint_ref(&self, toks: &[Tok], at: Range<usize>) -> R<usize> {
        let (n, sp) = self.name(toks, "joint", at)?;
        self.joints.get(n).copied().ok_or_else(|| {
            let hint = suggest(n, self.joints.keys().map(String::as_str))
                .map(|s| format!("did you mean `{s}`?"))
                .unwrap_or_else(|| {
                    format!("declare it, e.g. `joint {n} pin PARENT CHILD at (x, y)`")
                });
            self.err(
                sp,
                format!("unknown joint `{n}`"),
                "not a joint",
                Some(hint),
            )
        })
    }

    /// `NAME [= EXPR]` heads.
    fn name_and_value<'s>(
        &mut self,
        head: &'s [Tok],
        kw_span: Range<usize>,
    ) -> R<(&'s str, Option<Id>)> {
        let (n, _) = self.name(&head[..head.len().min(1)], "declared", kw_span.clone())?;
        match head.get(1) {
            None => Ok((n, None)),
            Some(t) if matches!(t.kind, TokKind::Equals) => {
                let v = self.expr(&head[2..], t.span.clone())?;
                Ok((n, Some(v)))
            }
            Some(t) => Err(self.err(
                span_of(&head[1..]),
                "expected `=` after the name",
                "unexpected",
                Some(format!("write `{} = value`", n))
                    .filter(|_| !matches!(t.kind, TokKind::Equals)),
            )),
        }
    }

    fn no_head(&self, c: &Clauses, kind: &str) -> R<()> {
        if c.head.is_empty() {
            return Ok(());
        }
        Err(self.err(
            span_of(c.head),
            format!("unexpected text in a `{kind}` statement"),
            "not expected",
            None,
        ))
    }

    fn statement(&mut self, st: &Statement) -> R<()> {
        let kw = self.keyword(st)?;
        let kw_span = st.toks[0].span.clone();
        match kw {
            "parameter" => {
                let c = self.clauses(st, kw, &["unit", "latex"])?;
                let (n, value) = self.name_and_value(c.head, kw_span)?;
                let unit = c.get("unit").map(|t| self.text[span_of(t)].to_string());
                let s = self.model.cx.lookup(n).expect("declared in pass 1");
                self.latex_clause(&c, s)?;
                let p = self
                    .model
                    .parameters
                    .iter_mut()
                    .find(|p| p.symbol == s)
                    .expect("declared");
                p.value = value;
                p.unit = unit;
            }
            "let" => {
                let c = self.clauses(st, kw, &["latex"])?;
                let (n, value) = self.name_and_value(c.head, kw_span.clone())?;
                let value = value.ok_or_else(|| {
                    self.err(
                        span_of(c.head),
                        format!("`let {n}` needs a definition"),
                        "no `=`",
                        Some(format!("write `let {n} = expression`")),
                    )
                })?;
                let s = self.model.cx.lookup(n).expect("declared in pass 1");
                self.latex_clause(&c, s)?;
                self.model.definitions.push(Definition { symbol: s, value });
            }
            "coordinate" => {
                let c = self.clauses(st, kw, &["rate", "latex"])?;
                let (n, value) = self.name_and_value(c.head, kw_span)?;
                let rate = match c.get("rate") {
                    Some(t) => Some(self.expr(t, st.span())?),
                    None => None,
                };
                let s = self.model.cx.lookup(n).expect("declared in pass 1");
                self.latex_clause(&c, s)?;
                let co = self
                    .model
                    .coordinates
                    .iter_mut()
                    .find(|c| c.symbol == s)
                    .expect("declared");
                co.initial = value;
                co.initial_rate = rate;
            }
            "input" => {
                let c = self.clauses(st, kw, &[])?;
                let (n, value) = self.name_and_value(c.head, kw_span)?;
                let s = self.model.cx.lookup(n).expect("declared in pass 1");
                let i = self
                    .model
                    .inputs
                    .iter_mut()
                    .find(|i| i.symbol == s)
                    .expect("declared");
                i.definition = value;
            }
            "particle" | "body" => {
                let allowed: &[&str] = if kw == "body" {
                    &["mass", "inertia", "at", "angle"]
                } else {
                    &["mass", "at"]
                };
                let c = self.clauses(st, kw, allowed)?;
                let (n, _) = self.name(c.head, kw, kw_span)?;
                let n = n.to_string();
                let mass_toks = self.required(&c, "mass", st, "mass m")?;
                let mass = self.expr(mass_toks, st.span())?;
                if self.model.cx.is_zero(mass) {
                    return Err(self.err(
                        span_of(mass_toks),
                        format!("body `{n}` has zero mass"),
                        "mass is 0",
                        Some(
                            "every body needs a nonzero mass; a massless link is not a body".into(),
                        ),
                    ));
                }
                let at = self.required(&c, "at", st, "at (x, y)")?;
                let position = self.vector(at, st.span())?;
                let (inertia, angle) = if kw == "body" {
                    let i = self.required(&c, "inertia", st, "inertia m*l^2/12")?;
                    let i = self.expr(i, st.span())?;
                    let a = self.required(&c, "angle", st, "angle theta")?;
                    (i, self.expr(a, st.span())?)
                } else {
                    (self.model.cx.zero(), self.model.cx.zero())
                };
                self.model.bodies.push(Body {
                    name: n,
                    mass,
                    inertia,
                    position,
                    angle,
                    is_particle: kw == "particle",
                });
            }
            "point" => {
                let c = self.clauses(st, kw, &["on", "at"])?;
                let (n, _) = self.name(c.head, kw, kw_span)?;
                let n = n.to_string();
                let body = self.body_ref(self.required(&c, "on", st, "on rod")?, st.span())?;
                let at = self.required(&c, "at", st, "at (x, y)")?;
                let position = self.vector(at, st.span())?;
                self.model.points.push(Point {
                    name: n,
                    body,
                    position,
                });
            }
            "joint" => {
                let c = self.clauses(st, kw, &["pin", "slider", "at", "along"])?;
                let (n, _) = self.name(c.head, kw, kw_span)?;
                let n = n.to_string();
                let (kind_kw, pair) = match (c.get("pin"), c.get("slider")) {
                    (Some(p), None) => ("pin", p),
                    (None, Some(p)) => ("slider", p),
                    _ => {
                        return Err(self.err(
                            st.span(),
                            "a joint is either `pin` or `slider`",
                            "kind missing",
                            Some("write e.g. `joint pivot pin cart rod at (X, 0)`".into()),
                        ))
                    }
                };
                if pair.len() != 2 {
                    return Err(self.err(
                        span_of(pair),
                        format!("`{kind_kw}` takes two bodies: parent and child"),
                        "expected two names",
                        None,
                    ));
                }
                let parent = self.body_ref(&pair[..1], st.span())?;
                let child = match self.body_ref(&pair[1..], st.span())? {
                    Attachment::Body(b) => b,
                    Attachment::Ground => {
                        return Err(self.err(
                            pair[1].span.clone(),
                            "the child of a joint must be a body",
                            "is the ground",
                            Some("list the parent (towards the ground) first".into()),
                        ))
                    }
                };
                let at = self.required(&c, "at", st, "at (X, 0)")?;
                let position = self.vector(at, st.span())?;
                let kind = if kind_kw == "pin" {
                    JointKind::Pin
                } else {
                    let a = self.required(&c, "along", st, "along (1, 0)")?;
                    JointKind::Slider {
                        axis: self.vector(a, st.span())?,
                    }
                };
                self.model.joints.push(Joint {
                    name: n,
                    kind,
                    parent,
                    child,
                    position,
                });
            }
            "gravity" => {
                let c = self.clauses(st, kw, &["along"])?;
                let g = self.expr(c.head, kw_span.clone())?;
                let direction = match c.get("along") {
                    Some(t) => {
                        let u = self.vector(t, st.span())?;
                        let cx = &mut self.model.cx;
                        let (a, b) = (cx.powi(u[0], 2), cx.powi(u[1], 2));
                        let n2 = cx.add2(a, b);
                        let n2 = cx.simplify(n2);
                        let inv = cx.pow(n2, sym::Rational::new(-1, 2));
                        [cx.mul2(u[0], inv), cx.mul2(u[1], inv)]
                    }
                    None => [self.model.cx.zero(), self.model.cx.int(-1)],
                };
                if self.model.gravity.is_some() {
                    return Err(self.err(kw_span, "gravity is given twice", "again here", None));
                }
                self.model.gravity = Some(Gravity { g, direction });
            }
            "spring" => {
                let c = self.clauses(st, kw, &["stiffness", "on", "between", "length"])?;
                self.no_head(&c, kw)?;
                let stiffness = self.expr(
                    self.required(&c, "stiffness", st, "stiffness k")?,
                    st.span(),
                )?;
                let free_length = match c.get("length") {
                    Some(t) => self.expr(t, st.span())?,
                    None => self.model.cx.zero(),
                };
                let kind = self.on_or_between(&c, st, false)?;
                let kind = match kind {
                    DamperKind::On(e) => SpringKind::On(e),
                    DamperKind::Between(a, b) => SpringKind::Between(a, b),
                    DamperKind::Joint(_) => unreachable!("springs take no joint"),
                };
                self.model.springs.push(Spring {
                    stiffness,
                    free_length,
                    kind,
                });
            }
            "damper" => {
                let c = self.clauses(st, kw, &["coefficient", "on", "between", "at"])?;
                self.no_head(&c, kw)?;
                let coefficient = self.expr(
                    self.required(&c, "coefficient", st, "coefficient c")?,
                    st.span(),
                )?;
                let kind = self.on_or_between(&c, st, true)?;
                self.model.dampers.push(Damper { coefficient, kind });
            }
            "potential" => {
                let c = self.clauses(st, kw, &[])?;
                let v = self.expr(c.head, kw_span)?;
                self.model.potentials.push(v);
            }
            "force" => {
                let c = self.clauses(st, kw, &["at", "on"])?;
                let vector = self.vector(c.head, kw_span)?;
                let at = self.required(&c, "at", st, "at tip")?;
                let (body, position) = if at.len() == 1 && at[0].word().is_some() {
                    let p = self.point_ref(at, st.span())?;
                    (
                        Some(self.model.points[p].body),
                        self.model.points[p].position,
                    )
                } else {
                    let position = self.vector(at, st.span())?;
                    let body = match c.get("on") {
                        Some(t) => Some(self.body_ref(t, st.span())?),
                        None => None,
                    };
                    (body, position)
                };
                self.model.forces.push(Force {
                    body,
                    position,
                    vector,
                });
            }
            "moment" => {
                let c = self.clauses(st, kw, &["on", "reaction"])?;
                let value = self.expr(c.head, kw_span)?;
                let on = self.required(&c, "on", st, "on rod")?;
                let body = match self.body_ref(on, st.span())? {
                    Attachment::Body(b) => b,
                    Attachment::Ground => {
                        return Err(self.err(
                            span_of(on),
                            "a moment acts on a body, not on the ground",
                            "ground",
                            None,
                        ))
                    }
                };
                let reaction = match c.get("reaction") {
                    Some(t) => Some(self.body_ref(t, st.span())?),
                    None => None,
                };
                self.model.moments.push(Moment {
                    body,
                    reaction,
                    value,
                });
            }
            "friction" => {
                let c =
                    self.clauses(st, kw, &["at", "coefficient", "radius", "normal", "along"])?;
                self.no_head(&c, kw)?;
                let joint = self.joint_ref(self.required(&c, "at", st, "at pivot")?, st.span())?;
                if !matches!(self.model.joints[joint].kind, JointKind::Pin) {
                    let sp = span_of(c.get("at").expect("required above"));
                    return Err(self.err(
                        sp,
                        "joint friction is modelled for pin joints",
                        "not a pin",
                        None,
                    ));
                }
                let coefficient = self.expr(
                    self.required(&c, "coefficient", st, "coefficient mu")?,
                    st.span(),
                )?;
                let radius = self.expr(self.required(&c, "radius", st, "radius e")?, st.span())?;
                let normal_toks =
                    self.required(&c, "normal", st, "normal along (-sin(theta), cos(theta))")?;
                let normal_kw = c
                    .items
                    .iter()
                    .find(|(k, _, _)| *k == "normal")
                    .map(|(_, sp, _)| sp.clone())
                    .expect("required above");
                let normal = match (normal_toks, c.get("along")) {
                    ([t], None) if t.word() == Some("resultant") => NormalForce::Resultant,
                    ([], Some(along)) => NormalForce::Along(self.vector(along, normal_kw)?),
                    _ => {
                        let sp = if normal_toks.is_empty() {
                            normal_kw
                        } else {
                            span_of(normal_toks)
                        };
                        return Err(self.err(sp, "expected `normal along (ux, uy)` or `normal resultant`", "not understood", Some("the lecture's model takes N along the rod: `normal along (-sin(theta), cos(theta))`; a journal bearing uses `normal resultant`".into())));
                    }
                };
                let name = format!("s_{}", self.model.joints[joint].name);
                let s = self.model.cx.parameter(&name);
                let direction = self.model.cx.as_symbol(s).expect("symbol");
                self.model.frictions.push(Friction {
                    joint,
                    coefficient,
                    radius,
                    normal,
                    direction,
                });
            }
            _ => unreachable!("keyword() accepts only statements"),
        }
        Ok(())
    }

    fn on_or_between(&mut self, c: &Clauses, st: &Statement, joint_allowed: bool) -> R<DamperKind> {
        match (
            c.get("on"),
            c.get("between"),
            if joint_allowed { c.get("at") } else { None },
        ) {
            (Some(t), None, None) => Ok(DamperKind::On(self.expr(t, st.span())?)),
            (None, Some(t), None) => {
                if t.len() != 2 {
                    return Err(self.err(
                        span_of(t),
                        "`between` takes two point names",
                        "expected two points",
                        None,
                    ));
                }
                let a = self.point_ref(&t[..1], st.span())?;
                let b = self.point_ref(&t[1..], st.span())?;
                Ok(DamperKind::Between(a, b))
            }
            (None, None, Some(t)) => Ok(DamperKind::Joint(self.joint_ref(t, st.span())?)),
            _ => Err(self.err(
                st.span(),
                "say what it acts on: exactly one of `on EXPR`, `between P1 P2`".to_string()
                    + if joint_allowed { " or `at JOINT`" } else { "" },
                "ambiguous or missing",
                None,
            )),
        }
    }

    /// Applies an optional `latex "…"` clause to symbol `s`.
    fn latex_clause(&mut self, c: &Clauses, s: sym::SymId) -> R<()> {
        if let Some(t) = c.get("latex") {
            let l = self.string(t)?;
            self.model.cx.set_latex(s, l);
        }
        Ok(())
    }

    fn string(&self, toks: &[Tok]) -> R<String> {
        match toks {
            [Tok {
                kind: TokKind::Str(s),
                ..
            }] => Ok(s.clone()),
            _ => Err(self.err(
                span_of(toks),
                "expected a quoted string",
                "not a string",
                Some("e.g. latex \"\\mu_{s}\"".into()),
            )),
        }
    }

    fn finish(self) -> R<ModelFile> {
        if self.model.coordinates.is_empty() {
            return Err(self.err(
                0..0,
                "the model declares no coordinates",
                "",
                Some("add e.g. `coordinate theta = 0.5`".into()),
            ));
        }
        if self.model.bodies.is_empty() {
            return Err(self.err(
                0..0,
                "the model declares no bodies",
                "",
                Some("add e.g. `particle bob mass m at (l*sin(theta), -l*cos(theta))`".into()),
            ));
        }
        if let Some(i) = mech::unused_coordinate(&self.model) {
            let name = self
                .model
                .cx
                .symbol(self.model.coordinates[i].symbol)
                .name
                .clone();
            let sp = self.declared_at[&name].clone();
            return Err(self.err(
                sp,
                format!("no body depends on coordinate `{name}`"),
                "unused coordinate",
                Some("use it in a body's position or angle, or remove it".into()),
            ));
        }
        Ok(ModelFile {
            model: self.model,
            coordinate_spans: self.coordinate_spans,
            text: self.text,
            file: self.file.to_string(),
        })
    }
}
