//! A derivation written by hand (`docs/hand-format.md`): the user's own steps —
//! positions, energies, Lagrange terms, generalized forces, normal forces,
//! equations, M and f — in the model's expression syntax and names, read into
//! the steps `mech::verify` compares with ours, with the dimension of each
//! checked against what the step is.

use crate::dimensions::{DimensionReport, Dims};
use crate::reader::ModelFile;
use crate::source::{Source, R};
use mech::verify::{Step, StepKind, Written, WrittenValue};
use std::ops::Range;
use std::sync::Arc;
use sym::{AstKind, Dimension, Exponent, Id};

/// A hand derivation, read against its model.
#[derive(Debug)]
pub struct HandFile {
    /// The file's name as given.
    pub file: String,
    /// Its text.
    pub text: Arc<str>,
    /// The steps, in the file's order.
    pub steps: Vec<Step>,
    /// What the dimension check of the steps found.
    pub dimensions: DimensionReport,
}

/// The step keywords, for hints.
const STEP_WORDS: &str = "let, position, velocity, acceleration, T, V, L, dL/d…, d/dt dL/d…, Q, N, reaction, equation, M, f";

/// One logical line: its text and where it starts.
struct Line {
    text: String,
    start: usize,
    /// Byte offset in the file of each byte of `text` (continuations join lines).
    map: Vec<usize>,
}

impl Line {
    fn at(&self, i: usize) -> usize {
        self.map
            .get(i)
            .copied()
            .unwrap_or_else(|| self.map.last().map_or(self.start, |x| x + 1))
    }

    fn span(&self, r: Range<usize>) -> Range<usize> {
        let start = self.at(r.start);
        let end = if r.end > r.start {
            self.at(r.end - 1) + 1
        } else {
            start
        };
        start..end
    }
}

/// Splits into logical lines: comments dropped, `\` at the end continues.
fn lines(text: &str) -> Vec<Line> {
    let mut out = Vec::new();
    let mut current: Option<Line> = None;
    let mut offset = 0;
    for raw in text.split_inclusive('\n') {
        let body = raw.trim_end_matches(['\n', '\r']);
        let code = match body.find('#') {
            Some(k) => &body[..k],
            None => body,
        };
        let trimmed = code.trim_end();
        let (content, continues) = match trimmed.strip_suffix('\\') {
            Some(c) => (c, true),
            None => (trimmed, false),
        };
        let line = current.get_or_insert_with(|| Line {
            text: String::new(),
            start: offset,
            map: Vec::new(),
        });
        if !line.text.is_empty() {
            line.text.push(' ');
            line.map.push(offset);
        }
        line.text.push_str(content);
        line.map.extend((0..content.len()).map(|k| offset + k));
        if !continues {
            let l = current
                .take()
                .unwrap_or_else(|| unreachable!("just inserted"));
            if !l.text.trim().is_empty() {
                out.push(l);
            }
        }
        offset += raw.len();
    }
    if let Some(l) = current {
        if !l.text.trim().is_empty() {
            out.push(l);
        }
    }
    out
}

/// The parts of `[a, b]` or `(a, b)`, split at top-level commas: (text range).
fn split_list(s: &str, open: char, close: char) -> Option<Vec<Range<usize>>> {
    let t = s.trim();
    let lead = s.len() - s.trim_start().len();
    if !(t.starts_with(open) && t.ends_with(close)) || t.len() < 2 {
        return None;
    }
    let inner_start = lead + open.len_utf8();
    let inner_end = lead + t.len() - close.len_utf8();
    let mut parts = Vec::new();
    let mut depth = 0i32;
    let mut start = inner_start;
    for (k, c) in s[inner_start..inner_end].char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(start..inner_start + k);
                start = inner_start + k + 1;
            }
            _ => {}
        }
        if depth < 0 {
            return None;
        }
    }
    parts.push(start..inner_end);
    Some(parts)
}

impl ModelFile {
    /// Reads a hand derivation of this model: its steps in the model's names
    /// (and the hand file's own `let`s). Errors point into the hand file.
    ///
    /// ```
    /// let model = "parameter m = 1 unit kg\nparameter k = 4 unit N/m\n\
    ///              coordinate x = 1 unit m\nparticle p mass m at (x, 0)\nspring stiffness k on x\n";
    /// let mut f = model::read_model("m.lag", model).unwrap();
    /// let hand = f.read_hand("m.hand", "T = m*x_dot^2/2\nequation x: m*x_ddot = -k*x\n").unwrap();
    /// assert_eq!(hand.steps.len(), 2);
    /// assert!(f.read_hand("m.hand", "T = m*y_dot^2/2").is_err());
    /// ```
    pub fn read_hand(&mut self, file: &str, text: &str) -> Result<HandFile, crate::ModelError> {
        let src = Source {
            file: file.to_string(),
            text: Arc::from(text),
        };
        let mut reader = HandReader {
            f: self,
            src: &src,
            lets: Vec::new(),
            expected: Vec::new(),
        };
        let mut steps = Vec::new();
        for line in lines(text) {
            if let Some(step) = reader.line(&line)? {
                steps.push(step);
            }
        }
        let dimensions = reader.dimensions()?;
        Ok(HandFile {
            file: file.to_string(),
            text: src.text.clone(),
            steps,
            dimensions,
        })
    }
}

/// What a step's expressions should be, for the dimension check: per written
/// expression, its text range (in the file) and the expected dimension, if known.
type Expectation = (sym::Ast, usize, Option<Dimension>, bool);

struct HandReader<'a> {
    f: &'a mut ModelFile,
    src: &'a Source,
    /// The file's `let`s: name, definition, its syntax tree and offset.
    lets: Vec<(String, Id, sym::Ast, usize)>,
    /// Every expression read, with its offset, the dimension its step needs and
    /// whether that is a requirement (false for equations, which may be scaled).
    expected: Vec<Expectation>,
}

impl HandReader<'_> {
    fn err(
        &self,
        span: Range<usize>,
        message: impl Into<String>,
        label: &str,
        hint: Option<String>,
    ) -> crate::ModelError {
        self.src.err(span, message, label, hint)
    }

    fn line(&mut self, line: &Line) -> R<Option<Step>> {
        let text = line.text.as_str();
        let lead = text.len() - text.trim_start().len();
        let t = text.trim();
        let number = self.src.line_of(line.at(lead));
        let whole = line.span(lead..text.len());
        // `equation NAME: lhs = rhs`
        if let Some(rest) = t.strip_prefix("equation ") {
            let colon = rest.find(':').ok_or_else(|| {
                self.err(
                    whole.clone(),
                    "an equation is `equation COORDINATE: lhs = rhs`",
                    "no `:`",
                    None,
                )
            })?;
            let name = rest[..colon].trim();
            let i = self.coordinate(name, line.span(lead..lead + 9 + colon))?;
            let body_start = lead + "equation ".len() + colon + 1;
            let eq = top_level_equals(&text[body_start..]).ok_or_else(|| {
                self.err(
                    line.span(body_start..text.len()),
                    "an equation needs `=`",
                    "no `=`",
                    Some("write `lhs = rhs`".into()),
                )
            })?;
            let lhs = self.expr(line, body_start..body_start + eq, None, false)?;
            let rhs = self.expr(line, body_start + eq + 1..text.len(), None, false)?;
            let per = self.per_coordinate(i);
            if let (Some(last_l), Some(last_r)) = (
                self.expected.len().checked_sub(2),
                self.expected.len().checked_sub(1),
            ) {
                self.expected[last_l].2 = per;
                self.expected[last_r].2 = per;
            }
            return Ok(Some(Step {
                kind: StepKind::Equation(i),
                value: WrittenValue::Equation { lhs, rhs },
                line: number,
                span: whole,
            }));
        }
        let eq = top_level_equals(text).ok_or_else(|| {
            self.err(
                whole.clone(),
                format!("a step is `WHAT = expression`: {t}"),
                "no `=`",
                Some(format!("steps: {STEP_WORDS}")),
            )
        })?;
        let head = text[..eq].trim();
        let head_span = line.span(lead..eq);
        let value = eq + 1..text.len();
        let words: Vec<&str> = head.split_whitespace().collect();
        let energy = Dimension::energy();
        let (length, time) = (Dimension::length(), Dimension::time());
        let kind = match words.as_slice() {
            ["let", name] => {
                let e = self.expr(line, value.clone(), None, false)?;
                let ast = self.expected.pop().map(|x| (x.0, x.1));
                if let Some((ast, off)) = ast {
                    self.lets.push((name.to_string(), e.id, ast, off));
                }
                return Ok(None);
            }
            [w @ ("position" | "velocity" | "acceleration"), body] => {
                let b = self.body(body, head_span.clone())?;
                let (k, d) = match *w {
                    "position" => (StepKind::Position(b), length),
                    "velocity" => (StepKind::Velocity(b), length.over(time)),
                    _ => (StepKind::Acceleration(b), length.over(time).over(time)),
                };
                let v = self.vector(line, value, Some(d))?;
                return Ok(Some(self.step(k, v, number, whole)));
            }
            ["reaction", joint] => {
                let j = self.joint(joint, head_span.clone())?;
                let v = self.vector(line, value, Some(Dimension::force()))?;
                return Ok(Some(self.step(StepKind::Reaction(j), v, number, whole)));
            }
            ["T"] => (StepKind::KineticEnergy, Some(energy)),
            ["T", body] => (
                StepKind::BodyKineticEnergy(self.body(body, head_span.clone())?),
                Some(energy),
            ),
            ["V"] => (StepKind::PotentialEnergy, Some(energy)),
            ["V", rest @ ..] => (
                StepKind::ElementPotential(self.element(rest, head_span.clone())?),
                Some(energy),
            ),
            ["L"] => (StepKind::Lagrangian, Some(energy)),
            ["Q", name] => {
                let i = self.coordinate(name, head_span.clone())?;
                (StepKind::GeneralizedForce(i), self.per_coordinate(i))
            }
            ["N", joint] => (
                StepKind::Normal(self.friction(joint, head_span.clone())?),
                Some(Dimension::force()),
            ),
            [w @ ("M" | "f"), rest @ ..] => {
                let order = self.order(&rest.join(" "), head_span.clone())?;
                let is_mass = *w == "M";
                let v = self.matrix(line, value, &order, is_mass)?;
                let k = if is_mass {
                    StepKind::MassMatrix(order)
                } else {
                    StepKind::Forcing(order)
                };
                return Ok(Some(self.step(k, v, number, whole)));
            }
            [one] if one.starts_with("dL/d") => {
                let name = &one[4..];
                match self.rate_or_coordinate(name, head_span.clone())? {
                    (i, true) => (
                        StepKind::Momentum(i),
                        self.per_coordinate(i).map(|d| d.times(time)),
                    ),
                    (i, false) => (StepKind::CoordinateDerivative(i), self.per_coordinate(i)),
                }
            }
            ["d/dt", one] if one.starts_with("dL/d") => {
                let name = &one[4..];
                match self.rate_or_coordinate(name, head_span.clone())? {
                    (i, true) => (StepKind::MomentumRate(i), self.per_coordinate(i)),
                    (_, false) => {
                        return Err(self.err(
                            head_span,
                            format!(
                            "`d/dt dL/d{name}`: the time derivative is of ∂L/∂q̇, so name a rate"
                        ),
                            "not a rate",
                            Some(format!("write `d/dt dL/d{name}_dot`")),
                        ))
                    }
                }
            }
            _ => {
                return Err(self.err(
                    head_span,
                    format!("`{head}` is not a step"),
                    "unknown step",
                    Some(format!("steps: {STEP_WORDS}")),
                ))
            }
        };
        let (kind, dim) = kind;
        let w = self.expr(line, value, dim, true)?;
        Ok(Some(self.step(
            kind,
            WrittenValue::Scalar(w),
            number,
            whole,
        )))
    }

    fn step(&self, kind: StepKind, value: WrittenValue, line: usize, span: Range<usize>) -> Step {
        Step {
            kind,
            value,
            line,
            span,
        }
    }

    /// Energy per unit of coordinate i, when its unit is known.
    fn per_coordinate(&self, i: usize) -> Option<Dimension> {
        self.f.model.coordinates[i]
            .dimension
            .map(|q| Dimension::energy().over(q))
    }

    fn names_of<T>(
        &self,
        items: impl Iterator<Item = T>,
        name: impl Fn(&T) -> String,
    ) -> Vec<String> {
        items.map(|x| name(&x)).collect()
    }

    fn unknown(
        &self,
        what: &str,
        name: &str,
        known: &[String],
        span: Range<usize>,
    ) -> crate::ModelError {
        let hint = match sym::suggest(name, known.iter().map(String::as_str)) {
            Some(s) => format!("did you mean `{s}`?"),
            None if known.is_empty() => format!("the model has no {what}s"),
            None => format!("the model's {what}s: {}", known.join(", ")),
        };
        self.err(
            span,
            format!("no {what} named `{name}`"),
            "unknown",
            Some(hint),
        )
    }

    fn body(&self, name: &str, span: Range<usize>) -> R<usize> {
        let m = &self.f.model;
        m.bodies.iter().position(|b| b.name == name).ok_or_else(|| {
            let known = self.names_of(m.bodies.iter(), |b| b.name.clone());
            self.unknown("body", name, &known, span)
        })
    }

    fn joint(&self, name: &str, span: Range<usize>) -> R<usize> {
        let m = &self.f.model;
        m.joints.iter().position(|j| j.name == name).ok_or_else(|| {
            let known = self.names_of(m.joints.iter(), |j| j.name.clone());
            self.unknown("joint", name, &known, span)
        })
    }

    fn friction(&self, joint: &str, span: Range<usize>) -> R<usize> {
        let j = self.joint(joint, span.clone())?;
        self.f
            .model
            .frictions
            .iter()
            .position(|f| f.joint == j)
            .ok_or_else(|| {
                self.err(
                    span,
                    format!("joint `{joint}` has no friction: it has no normal force of its own"),
                    "no friction",
                    None,
                )
            })
    }

    fn coordinate(&self, name: &str, span: Range<usize>) -> R<usize> {
        let m = &self.f.model;
        m.coordinates
            .iter()
            .position(|c| m.cx.symbol(c.symbol).name == name)
            .ok_or_else(|| {
                let known =
                    self.names_of(m.coordinates.iter(), |c| m.cx.symbol(c.symbol).name.clone());
                self.unknown("coordinate", name, &known, span)
            })
    }

    /// `X_dot` → (index of X, true); `X` → (index, false).
    fn rate_or_coordinate(&self, name: &str, span: Range<usize>) -> R<(usize, bool)> {
        let m = &self.f.model;
        if let Some(i) = m
            .coordinates
            .iter()
            .position(|c| m.cx.symbol(c.velocity).name == name)
        {
            return Ok((i, true));
        }
        self.coordinate(name, span).map(|i| (i, false))
    }

    /// `V gravity`, `V spring`, or `V line N` (the element declared on line N).
    fn element(&self, words: &[&str], span: Range<usize>) -> R<usize> {
        let m = &self.f.model;
        let with_energy: Vec<usize> = (0..m.elements.len())
            .filter(|&e| {
                matches!(
                    m.elements[e].kind(),
                    "gravity" | "spring" | "potential" | "torsion spring"
                )
            })
            .collect();
        if let ["line", n] = words {
            let line: usize = n.parse().map_err(|_| {
                self.err(
                    span.clone(),
                    "`V line N` needs a line number",
                    "not a number",
                    None,
                )
            })?;
            return with_energy
                .iter()
                .copied()
                .find(|&e| {
                    m.elements[e]
                        .origin()
                        .and_then(|o| self.f.span_of(o))
                        .is_some_and(|sp| self.f.text[..sp.start].matches('\n').count() + 1 == line)
                })
                .ok_or_else(|| self.err(span, format!("no spring, gravity or potential is declared on line {line} of the model"), "no element there", None));
        }
        let kind = words.join(" ");
        let matching: Vec<usize> = with_energy
            .iter()
            .copied()
            .filter(|&e| m.elements[e].kind() == kind)
            .collect();
        match matching.as_slice() {
            [e] => Ok(*e),
            [] => {
                let known: Vec<String> = with_energy
                    .iter()
                    .map(|&e| m.elements[e].kind().to_string())
                    .collect();
                Err(self.unknown("element with an energy", &kind, &known, span))
            }
            _ => Err(self.err(
                span,
                format!("the model has {} of `{kind}`", matching.len()),
                "which one?",
                Some("name it by the line of its statement: `V line 12`".into()),
            )),
        }
    }

    /// `(theta, X)` → coordinate indices; empty → the model's order.
    fn order(&self, text: &str, span: Range<usize>) -> R<Vec<usize>> {
        let t = text.trim();
        if t.is_empty() {
            return Ok((0..self.f.model.coordinates.len()).collect());
        }
        let parts = split_list(t, '(', ')').ok_or_else(|| {
            self.err(
                span.clone(),
                "the order of the rows is written `(q1, q2, …)`",
                "not a list",
                None,
            )
        })?;
        let mut out = Vec::new();
        for p in parts {
            let i = self.coordinate(t[p].trim(), span.clone())?;
            if out.contains(&i) {
                return Err(self.err(
                    span,
                    "a coordinate is named twice in the order",
                    "twice",
                    None,
                ));
            }
            out.push(i);
        }
        if out.len() != self.f.model.coordinates.len() {
            return Err(self.err(
                span,
                "the order must name every coordinate once",
                "incomplete",
                None,
            ));
        }
        Ok(out)
    }

    /// Parses and builds the expression at `range` of the line.
    fn expr(
        &mut self,
        line: &Line,
        range: Range<usize>,
        dim: Option<Dimension>,
        required: bool,
    ) -> R<Written> {
        let raw = &line.text[range.clone()];
        let lead = raw.len() - raw.trim_start().len();
        let t = raw.trim();
        let start = range.start + lead;
        let span = line.span(start..start + t.len());
        if t.is_empty() {
            return Err(self.err(span, "an expression is missing here", "empty", None));
        }
        // parse the joined text, then move spans to file offsets (continuation
        // lines may break the text; the span of a term is its first to last byte)
        let ast = sym::parse_expression(t).map_err(|e| {
            let s = line
                .span(start + e.span.start..start + e.span.end.max(e.span.start + 1).min(t.len()));
            self.err(s, e.message.clone(), "here", e.hint.clone())
        })?;
        let ast = relocate(&ast, &|r: Range<usize>| {
            line.span(start + r.start..start + r.end)
        });
        let id = self.build(&ast)?;
        let terms = match &ast.kind {
            AstKind::Sum(ts) => {
                let mut out = Vec::new();
                for (minus, term) in ts {
                    let t = self.build(term)?;
                    let t = if *minus { self.f.model.cx.neg(t) } else { t };
                    let text = self.src.text[term.span.clone()].to_string();
                    let text = if *minus { format!("-{text}") } else { text };
                    out.push((term.span.clone(), t, text));
                }
                out
            }
            _ => vec![(
                ast.span.clone(),
                id,
                self.src.text[ast.span.clone()].to_string(),
            )],
        };
        self.expected.push((ast, 0, dim, required));
        Ok(Written { id, span, terms })
    }

    /// Builds an expression whose spans are file offsets.
    fn build(&mut self, ast: &sym::Ast) -> R<Id> {
        for (name, sp) in ast.calls() {
            if !sym::is_function_name(name) {
                return Err(self.err(
                    sp,
                    format!("unknown function `{name}`"),
                    "not a function",
                    Some(format!("known functions: {}", sym::FUNCTION_NAMES)),
                ));
            }
        }
        for (name, sp) in ast.names() {
            if self.lets.iter().any(|l| l.0 == name) || self.f.scope.entries.contains_key(name) {
                continue;
            }
            let known: Vec<&str> = self
                .f
                .scope
                .entries
                .keys()
                .map(String::as_str)
                .chain(self.lets.iter().map(|l| l.0.as_str()))
                .collect();
            let hint = match sym::suggest(name, known.iter().copied()) {
                Some(s) => format!("did you mean `{s}`?"),
                None => format!("the hand derivation uses the model's names; define others with `let {name} = …`"),
            };
            return Err(self.err(
                sp,
                format!("unknown symbol `{name}`"),
                "not in the model",
                Some(hint),
            ));
        }
        let lets = &self.lets;
        let scope = &self.f.scope;
        self.f
            .model
            .cx
            .build(ast, &mut |cx, name, _| {
                Ok(lets
                    .iter()
                    .rev()
                    .find(|l| l.0 == name)
                    .map(|l| l.1)
                    .or_else(|| scope.entries.get(name).map(|e| e.id))
                    .unwrap_or_else(|| cx.undefined()))
            })
            .map_err(|e| self.err(e.span.clone(), e.message.clone(), "here", e.hint.clone()))
    }

    fn vector(
        &mut self,
        line: &Line,
        range: Range<usize>,
        dim: Option<Dimension>,
    ) -> R<WrittenValue> {
        let raw = &line.text[range.clone()];
        let parts = split_list(raw, '(', ')').ok_or_else(|| {
            self.err(
                line.span(range.clone()),
                "a vector is written `(x, y)` or `(x, y, z)`",
                "not a vector",
                None,
            )
        })?;
        let mut out = Vec::new();
        for p in parts {
            out.push(self.expr(line, range.start + p.start..range.start + p.end, dim, true)?);
        }
        Ok(WrittenValue::Vector(out))
    }

    fn matrix(
        &mut self,
        line: &Line,
        range: Range<usize>,
        order: &[usize],
        is_mass: bool,
    ) -> R<WrittenValue> {
        let raw = line.text[range.clone()].to_string();
        let rows = split_list(&raw, '[', ']').ok_or_else(|| {
            self.err(
                line.span(range.clone()),
                "write M as `[[a, b], [c, d]]` and f as `[a, b]`",
                "not a list",
                None,
            )
        })?;
        let n = order.len();
        if rows.len() != n {
            return Err(self.err(
                line.span(range.clone()),
                format!("{} rows given, the model has {n} coordinates", rows.len()),
                "rows",
                None,
            ));
        }
        if !is_mass {
            let mut out = Vec::new();
            for (r, p) in rows.iter().enumerate() {
                let dim = self.per_coordinate(order[r]);
                out.push(self.expr(
                    line,
                    range.start + p.start..range.start + p.end,
                    dim,
                    false,
                )?);
            }
            return Ok(WrittenValue::Vector(out));
        }
        let mut out = Vec::new();
        for (r, p) in rows.iter().enumerate() {
            let row_text = &raw[p.clone()];
            let cols = split_list(row_text, '[', ']').ok_or_else(|| {
                self.err(
                    line.span(range.start + p.start..range.start + p.end),
                    "a row of M is `[a, b, …]`",
                    "not a row",
                    None,
                )
            })?;
            if cols.len() != n {
                return Err(self.err(
                    line.span(range.start + p.start..range.start + p.end),
                    format!("{} entries in this row, {n} expected", cols.len()),
                    "entries",
                    None,
                ));
            }
            let mut row = Vec::new();
            for (c, q) in cols.iter().enumerate() {
                // M_rc q̈_c has the dimension of row r's equation
                let dim = self
                    .per_coordinate(order[r])
                    .zip(self.f.model.coordinates[order[c]].dimension)
                    .map(|(e, qc)| e.over(qc.over(Dimension::time().pow(Exponent::new(2, 1)))));
                let at = range.start + p.start + q.start..range.start + p.start + q.end;
                row.push(self.expr(line, at, dim, false)?);
            }
            out.push(row);
        }
        Ok(WrittenValue::Matrix(out))
    }

    /// The dimension check of every expression read.
    fn dimensions(&mut self) -> R<DimensionReport> {
        let model = &self.f.model;
        let mut dims = Dims::new(&self.f.scope, model);
        for (name, _, ast, off) in &self.lets {
            let d = {
                let e = crate::clauses::Expr {
                    ast: ast.clone(),
                    offset: *off,
                    span: ast.span.clone(),
                };
                dims.expr(&e, None)
            };
            dims.extra.push((name.clone(), d));
        }
        for (ast, off, dim, required) in &self.expected {
            let e = crate::clauses::Expr {
                ast: ast.clone(),
                offset: *off,
                span: ast.span.clone(),
            };
            match (dim, required) {
                (Some(d), true) => {
                    dims.expect(&e, *d, "this step");
                }
                (d, _) => {
                    dims.expr(&e, *d);
                }
            }
        }
        Ok(dims.report())
    }
}

/// The position of the first `=` outside brackets.
fn top_level_equals(s: &str) -> Option<usize> {
    let mut depth = 0i32;
    for (k, c) in s.char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            '=' if depth == 0 => return Some(k),
            _ => {}
        }
    }
    None
}

/// The tree with every span mapped by `to`.
fn relocate(a: &sym::Ast, to: &dyn Fn(Range<usize>) -> Range<usize>) -> sym::Ast {
    let kind = match &a.kind {
        AstKind::Number(r) => AstKind::Number(r.clone()),
        AstKind::Name(n) => AstKind::Name(n.clone()),
        AstKind::Call {
            name,
            name_span,
            args,
        } => AstKind::Call {
            name: name.clone(),
            name_span: to(name_span.clone()),
            args: args.iter().map(|x| relocate(x, to)).collect(),
        },
        AstKind::Neg(x) => AstKind::Neg(Box::new(relocate(x, to))),
        AstKind::Sum(ts) => AstKind::Sum(ts.iter().map(|(m, x)| (*m, relocate(x, to))).collect()),
        AstKind::Product(fs) => {
            AstKind::Product(fs.iter().map(|(d, x)| (*d, relocate(x, to))).collect())
        }
        AstKind::Pow(b, e) => AstKind::Pow(Box::new(relocate(b, to)), Box::new(relocate(e, to))),
    };
    sym::Ast {
        kind,
        span: to(a.span.clone()),
    }
}
