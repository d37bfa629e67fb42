//! `lagrange check` as a document: both derivations compared, positive
//! definiteness, dimensions and a derivation written by hand step by step
//! (shared by the CLI and the Python package).

use crate::data::Data;
use crate::document::{Document, Inline, Item, Mark, Section};
pub use crate::inline::line_column;
use mech::dimensions::DerivedDimensionProblem;
use mech::verify::{FindingKind, Status, Step, StepKind, StepResult, WrittenValue};
use sym::Id;

/// Does everything hold: both derivations agree (M symmetric where it must
/// be), M positive definite at every sampled state, the dimensions consistent,
/// every step of the hand derivation equal? (`lagrange check` exits 0 then.)
pub fn all_hold(
    file: &model::ModelFile,
    r: &mech::CheckReport,
    pd: Option<Definite>,
    derived_dims: &[DerivedDimensionProblem],
    hand: Option<&(model::HandFile, Vec<StepResult>)>,
) -> bool {
    let definite = pd.is_none_or(|p| p.positive == p.checked);
    let dims_hold = file.dimensions.problems.is_empty() && derived_dims.is_empty();
    let hand_holds = hand.is_none_or(|(h, results)| {
        h.dimensions.problems.is_empty()
            && results
                .iter()
                .all(|x| matches!(x.status, Status::Equal { .. }))
    });
    r.passed() && definite && dims_hold && hand_holds
}

/// The sampled positive definiteness of M (see `sim::definiteness`).
#[derive(Clone, Copy, Debug)]
pub struct Definite {
    /// States where M passed a Cholesky factorization.
    pub positive: usize,
    /// States where M was finite.
    pub checked: usize,
    /// States where M was undefined.
    pub undefined: usize,
    /// Each coordinate was sampled within ± this of its initial value.
    pub radius: f64,
}

/// What a step is, in the model's names: "position rod", "dL/dX_dot".
pub fn step_name(model: &mech::Model, k: &StepKind) -> String {
    let q = |i: usize| model.cx.symbol(model.coordinates[i].symbol).name.clone();
    let order = |o: &[usize]| o.iter().map(|&i| q(i)).collect::<Vec<_>>().join(", ");
    match k {
        StepKind::Position(b) => format!("position {}", model.bodies[*b].name),
        StepKind::Velocity(b) => format!("velocity {}", model.bodies[*b].name),
        StepKind::Acceleration(b) => format!("acceleration {}", model.bodies[*b].name),
        StepKind::BodyKineticEnergy(b) => format!("T {}", model.bodies[*b].name),
        StepKind::KineticEnergy => "T".into(),
        StepKind::ElementPotential(e) => format!("V {}", model.elements[*e].kind()),
        StepKind::PotentialEnergy => "V".into(),
        StepKind::Lagrangian => "L".into(),
        StepKind::Momentum(i) => format!("dL/d{}_dot", q(*i)),
        StepKind::MomentumRate(i) => format!("d/dt dL/d{}_dot", q(*i)),
        StepKind::CoordinateDerivative(i) => format!("dL/d{}", q(*i)),
        StepKind::Normal(f) => format!("N {}", model.joints[model.frictions[*f].joint].name),
        StepKind::Reaction(j) => format!("reaction {}", model.joints[*j].name),
        StepKind::GeneralizedForce(i) => format!("Q {}", q(*i)),
        StepKind::Equation(i) => format!("equation {}", q(*i)),
        StepKind::MassMatrix(o) => format!("M ({})", order(o)),
        StepKind::Forcing(o) => format!("f ({})", order(o)),
    }
}

/// A finding's kind in words.
pub fn kind_name(k: FindingKind) -> &'static str {
    match k {
        FindingKind::Sign => "sign",
        FindingKind::NumericFactor => "numeric factor",
        FindingKind::TrigSwap => "sin for cos",
        FindingKind::Factor => "factor",
        FindingKind::Missing => "missing term",
        FindingKind::Extra => "extra term",
        FindingKind::Dimension => "dimension",
        FindingKind::Other => "other",
    }
}

/// What `check` found, to be shown.
pub struct Checked<'a> {
    /// The model, read.
    pub file: &'a model::ModelFile,
    /// Lagrange against Newton–Euler.
    pub report: &'a mech::CheckReport,
    /// M's sampled positive definiteness (none with joint friction).
    pub definite: Option<Definite>,
    /// The dimension check of the derivation.
    pub derived_dimensions: &'a [DerivedDimensionProblem],
    /// A hand derivation and how each of its steps came out.
    pub hand: Option<&'a (model::HandFile, Vec<StepResult>)>,
}

impl Checked<'_> {
    /// Does everything hold? (See [`all_hold`].)
    pub fn passed(&self) -> bool {
        all_hold(
            self.file,
            self.report,
            self.definite,
            self.derived_dimensions,
            self.hand,
        )
    }
}

/// The check as a document: text, LaTeX, Markdown, HTML and JSON
/// (`lagrange check --format json`) come from it.
///
/// ```
/// let mut f = model::read_model("p.lag", "coordinate x\nparticle p mass m at (x, 0)\nparameter m").unwrap();
/// let d = mech::derive(&mut f.model).unwrap();
/// let r = mech::check(&mut f.model, &d, &Default::default());
/// let checked = report::check::Checked {
///     file: &f,
///     report: &r,
///     definite: None,
///     derived_dimensions: &[],
///     hand: None,
/// };
/// assert!(checked.passed());
/// let doc = report::check::document(&checked);
/// let text = report::render_document(&mut f.model.cx, &doc, report::Format::Text);
/// assert!(text.contains("equation of x          agrees"), "{text}");
/// assert!(text.ends_with("all checks passed\n"));
/// ```
pub fn document(c: &Checked) -> Document {
    let passed = c.passed();
    let mut items = comparison(c);
    items.extend(dimensions(c));
    if let Some((h, results)) = c.hand {
        items.extend(hand_items(&c.file.model, h, results));
    }
    items.push(Item::Verdict {
        holds: passed,
        text: if passed {
            "all checks passed"
        } else {
            "check FAILED"
        }
        .into(),
    });
    Document {
        title: c.file.model.name.clone(),
        subject: "Check".into(),
        method: Some(
            ": Lagrange's equations against Newton–Euler (Kane's partial velocities)".into(),
        ),
        sections: vec![Section {
            title: String::new(),
            items,
        }],
        data: data(c, passed),
    }
}

fn fact(level: usize, text: Vec<Inline>) -> Item {
    Item::Fact { level, text }
}

fn words(s: impl Into<String>) -> Inline {
    Inline::Text(s.into())
}

/// The equations compared, M's symmetry and positive definiteness.
fn comparison(c: &Checked) -> Vec<Item> {
    let mut items = Vec::new();
    for eq in &c.report.equations {
        let name = Inline::Name(eq.coordinate.clone()).aligned(10);
        if eq.agrees {
            items.push(fact(0, vec![words("equation of "), name, words(" agrees")]));
        } else {
            items.push(fact(
                0,
                vec![
                    words("equation of "),
                    name,
                    words(" DIFFERS by "),
                    Inline::Math(eq.difference),
                ],
            ));
            items.push(fact(
                1,
                vec![words("as text: "), Inline::Plain(eq.difference)],
            ));
        }
    }
    // with contacts: the impact law against Newton–Euler in impulsive form
    for eq in &c.report.impacts {
        let name = Inline::Name(eq.coordinate.clone()).aligned(8);
        let what = words("impact law of ");
        if eq.agrees {
            items.push(fact(
                0,
                vec![
                    what,
                    name,
                    words(" agrees (M Δq̇ = Jᵀ Λ against each body's momentum jump)"),
                ],
            ));
        } else {
            items.push(fact(
                0,
                vec![
                    what,
                    name,
                    words(" DIFFERS by "),
                    Inline::Math(eq.difference),
                ],
            ));
            items.push(fact(
                1,
                vec![words("as text: "), Inline::Plain(eq.difference)],
            ));
        }
    }
    items.push(fact(
        0,
        vec![words(match c.report.symmetric {
            Some(true) => "mass matrix symmetric",
            Some(false) => "mass matrix NOT symmetric",
            None => "mass matrix symmetry not required (joint friction)",
        })],
    ));
    if let Some(pd) = c.definite {
        let around = format!("each coordinate within ±{} of its initial value", pd.radius);
        items.push(fact(
            0,
            vec![words(if pd.checked == 0 {
                format!(
                    "mass matrix not checked: it is undefined at every sampled state ({around})"
                )
            } else {
                let verdict = if pd.positive == pd.checked {
                    "positive definite"
                } else {
                    "NOT positive definite"
                };
                format!(
                    "mass matrix {verdict} at {} of {} sampled states ({around})",
                    pd.positive, pd.checked
                )
            })],
        ));
        if pd.undefined > 0 {
            items.push(fact(
                0,
                vec![words(format!(
                    "mass matrix not checked at {} sampled states where it is undefined",
                    pd.undefined
                ))],
            ));
        }
    }
    items
}

/// The line(s) of `text` around `span`.
fn lines_around(text: &str, span: &std::ops::Range<usize>) -> std::ops::Range<usize> {
    let start = span.start.min(text.len());
    let end = span.end.clamp(start, text.len());
    let from = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let to = text[end..].find('\n').map_or(text.len(), |i| end + i);
    from..to
}

/// A dimension problem of a statement, marked in its file.
fn dimension_mark(file: &str, text: &std::sync::Arc<str>, p: &model::DimensionProblem) -> Item {
    Item::Mark(Mark {
        file: file.to_string(),
        source: text.clone(),
        context: lines_around(text, &p.span),
        span: p.span.clone(),
        message: vec![words(format!("dimensions: {}", p.message))],
        label: p.label.clone(),
    })
}

/// The dimension checks of the model's statements and of the derivation.
fn dimensions(c: &Checked) -> Vec<Item> {
    let file = c.file;
    let statements = &file.dimensions;
    let mut items = Vec::new();
    if !file.model.declares_units() {
        // nothing to judge: not a failure, and not "consistent" either
        items.push(fact(
            0,
            vec![
                words("dimensions not checked: the model declares no "),
                Inline::Code("unit".into()),
                words(" (a model in units of its own)"),
            ],
        ));
        return items;
    }
    if statements.problems.is_empty() && c.derived_dimensions.is_empty() {
        items.push(fact(0, vec![words("dimensions consistent")]));
    }
    for p in &statements.problems {
        items.push(dimension_mark(&file.file, &file.text, p));
    }
    for p in c.derived_dimensions {
        items.push(fact(
            0,
            vec![words(format!(
                "dimensions: {} is not consistent: {}",
                p.what, p.problem
            ))],
        ));
    }
    if !statements.unknown.is_empty() {
        items.push(fact(
            0,
            vec![
                words(format!(
                    "dimensions not known for: {} (no ",
                    statements.unknown.join(", ")
                )),
                Inline::Code("unit".into()),
                words("; what depends on them is not checked)"),
            ],
        ));
    }
    items
}

fn verdict(status: &Status) -> String {
    match status {
        Status::Equal { rearranged: None } => "equal".into(),
        Status::Equal {
            rearranged: Some(how),
        } => format!("equal ({how})"),
        Status::FollowsFrom { line } => format!("wrong, but it follows from line {line}"),
        Status::Differs { first: true } => "DIFFERS: the first step where it leaves ours".into(),
        Status::Differs { first: false } => "DIFFERS".into(),
    }
}

/// A step's value laid out as written: `(x, y)`, `[f₁, f₂]`, `[[a, b], [c, d]]`.
fn layout(parts: &[Id], step: &Step) -> Vec<Inline> {
    let joined = |parts: &[Id], open: &str, close: &str| {
        let mut out = vec![words(open)];
        for (k, &e) in parts.iter().enumerate() {
            if k > 0 {
                out.push(words(", "));
            }
            out.push(Inline::Math(e));
        }
        out.push(words(close));
        out
    };
    match &step.value {
        WrittenValue::Scalar(_) | WrittenValue::Equation { .. } => parts
            .first()
            .map(|&e| vec![Inline::Math(e)])
            .unwrap_or_default(),
        WrittenValue::Vector(_) => match step.kind {
            StepKind::Forcing(_) => joined(parts, "[", "]"),
            _ => joined(parts, "(", ")"),
        },
        WrittenValue::Matrix(rows) => {
            let n = rows.len().max(1);
            let mut out = vec![words("[")];
            for (k, row) in parts.chunks(n).enumerate() {
                if k > 0 {
                    out.push(words(", "));
                }
                out.extend(joined(row, "[", "]"));
            }
            out.push(words("]"));
            out
        }
    }
}

/// A finding's words with the user's term and its arguments as pieces.
fn note(f: &mech::verify::Finding) -> Vec<Inline> {
    let mut out = Vec::new();
    let mut rest = f.template.as_str();
    while let Some(open) = rest.find('{') {
        let Some(len) = rest[open..].find('}') else {
            break;
        };
        let key = &rest[open + 1..open + len];
        let piece = if key == "given" {
            Some(Inline::Code(f.given_text.clone()))
        } else {
            key.parse::<usize>()
                .ok()
                .and_then(|k| f.args.get(k))
                .map(|a| match a {
                    mech::verify::NoteArg::Expr(e) => Inline::Math(*e),
                    mech::verify::NoteArg::Dimension(d) => Inline::Dimension(*d),
                    mech::verify::NoteArg::Text(t) => words(t.clone()),
                })
        };
        match piece {
            Some(p) => {
                out.push(words(&rest[..open]));
                out.push(p);
            }
            None => out.push(words(&rest[..open + len + 1])),
        }
        rest = &rest[open + len + 1..];
    }
    out.push(words(rest));
    out.retain(|p| !matches!(p, Inline::Text(t) if t.is_empty()));
    out
}

/// What was found in one step that differs: given, correct, the difference,
/// and each finding (marked in the user's line where it is one term).
fn step_details(hand: &model::HandFile, step: &Step, r: &StepResult) -> Vec<Item> {
    let equation = matches!(step.kind, StepKind::Equation(_));
    let row = |label: &str, parts: &[Id]| {
        let mut text = vec![words(label).aligned(9), words(" ")];
        text.extend(layout(parts, step));
        if equation {
            text.push(words(" = 0"));
        }
        fact(2, text)
    };
    let mut items = vec![row("given:", &r.given), row("correct:", &r.correct)];
    let mut difference = vec![words("difference (given − correct): ")];
    for (k, &e) in r.difference.iter().enumerate() {
        if k > 0 {
            difference.push(words(", "));
        }
        difference.push(Inline::Math(e));
    }
    items.push(fact(2, difference));
    for f in &r.findings {
        let mut text: Vec<Inline> = f.part.iter().map(|p| words(format!("{p}: "))).collect();
        text.extend(note(f));
        match &f.given {
            Some((_, Some(span))) => {
                let mut message = vec![words(format!("line {}: ", step.line))];
                message.extend(text);
                items.push(Item::Mark(Mark {
                    file: hand.file.clone(),
                    source: hand.text.clone(),
                    context: step.span.clone(),
                    span: span.clone(),
                    message,
                    label: kind_name(f.kind).into(),
                }));
            }
            _ => items.push(fact(2, text)),
        }
    }
    items
}

/// The hand derivation step by step, then its dimension check.
fn hand_items(model: &mech::Model, hand: &model::HandFile, results: &[StepResult]) -> Vec<Item> {
    let mut items = vec![Item::Paragraph(vec![
        words("Your derivation "),
        Inline::Code(hand.file.clone()),
        words(", step by step:"),
    ])];
    for r in results {
        let step = &hand.steps[r.step];
        items.push(fact(
            0,
            vec![
                words("line "),
                words(step.line.to_string()).aligned(4),
                words(" "),
                Inline::Name(step_name(model, &step.kind)).aligned(24),
                words(" "),
                words(verdict(&r.status)),
            ],
        ));
        if let Status::Differs { .. } = r.status {
            items.extend(step_details(hand, step, r));
        }
    }
    for p in &hand.dimensions.problems {
        items.push(dimension_mark(&hand.file, &hand.text, p));
    }
    if !hand.dimensions.unknown.is_empty() {
        items.push(fact(
            0,
            vec![words(format!(
                "dimensions not known in the hand derivation for: {}",
                hand.dimensions.unknown.join(", ")
            ))],
        ));
    }
    items
}

/// A dimension problem as data: where, what, the text.
fn problem(text: &str, p: &model::DimensionProblem) -> Data {
    let (line, column) = line_column(text, p.span.start);
    Data::map([
        ("line", line.into()),
        ("column", column.into()),
        ("message", p.message.clone().into()),
        ("text", text[p.span.clone()].into()),
    ])
}

fn step_data(model: &mech::Model, h: &model::HandFile, res: &StepResult) -> Data {
    let step = &h.steps[res.step];
    let (status, follows, first, rearranged) = match &res.status {
        Status::Equal { rearranged } => ("equal", None, false, rearranged.clone()),
        Status::FollowsFrom { line } => ("follows", Some(*line), false, None),
        Status::Differs { first } => ("differs", None, *first, None),
    };
    let findings = res
        .findings
        .iter()
        .map(|f| {
            let at = f.given.as_ref().and_then(|g| g.1.clone());
            Data::map([
                ("part", f.part.clone().into()),
                ("kind", kind_name(f.kind).into()),
                ("note", f.note.clone().into()),
                ("given", f.given.as_ref().map(|g| Data::Expr(g.0)).into()),
                ("expected", f.expected.map(Data::Expr).into()),
                (
                    "text",
                    at.as_ref().map(|sp| Data::from(&h.text[sp.clone()])).into(),
                ),
                (
                    "column",
                    at.map(|sp| line_column(&h.text, sp.start).1).into(),
                ),
            ])
        })
        .collect();
    Data::map([
        ("line", step.line.into()),
        ("step", step_name(model, &step.kind).into()),
        ("status", status.into()),
        ("first_departure", first.into()),
        ("follows_from", follows.into()),
        ("rearranged", rearranged.into()),
        ("given", Data::exprs(&res.given)),
        ("correct", Data::exprs(&res.correct)),
        ("difference", Data::exprs(&res.difference)),
        ("findings", Data::List(findings)),
    ])
}

/// The check's data, as `lagrange check --format json` writes it.
fn data(c: &Checked, passed: bool) -> Data {
    let file = c.file;
    let equations = c
        .report
        .equations
        .iter()
        .map(|e| {
            Data::map([
                ("coordinate", e.coordinate.clone().into()),
                ("agrees", e.agrees.into()),
                ("difference", Data::Expr(e.difference)),
            ])
        })
        .collect();
    let given = c.hand.map(|(h, results)| {
        let steps = results
            .iter()
            .map(|res| step_data(&file.model, h, res))
            .collect();
        let dims = h
            .dimensions
            .problems
            .iter()
            .map(|p| problem(&h.text, p))
            .collect();
        Data::map([
            ("file", h.file.clone().into()),
            ("steps", Data::List(steps)),
            ("dimensions", Data::List(dims)),
            ("unknown_dimensions", h.dimensions.unknown.clone().into()),
        ])
    });
    let impacts: Vec<Data> = c
        .report
        .impacts
        .iter()
        .map(|e| {
            Data::map([
                ("coordinate", e.coordinate.clone().into()),
                ("agrees", e.agrees.into()),
                ("difference", Data::Expr(e.difference)),
            ])
        })
        .collect();
    let mut out = Data::map([
        ("model", file.model.name.clone().into()),
        ("passed", passed.into()),
        ("equations", Data::List(equations)),
        ("mass_matrix_symmetric", c.report.symmetric.into()),
        (
            "positive_definite",
            c.definite
                .map(|p| {
                    Data::map([
                        ("positive", p.positive.into()),
                        ("checked", p.checked.into()),
                        ("undefined", p.undefined.into()),
                    ])
                })
                .into(),
        ),
        (
            "dimensions",
            Data::List(
                file.dimensions
                    .problems
                    .iter()
                    .map(|p| problem(&file.text, p))
                    .collect(),
            ),
        ),
        (
            "derivation_dimensions",
            Data::List(
                c.derived_dimensions
                    .iter()
                    .map(|p| {
                        Data::map([
                            ("what", p.what.clone().into()),
                            ("problem", p.problem.clone().into()),
                        ])
                    })
                    .collect(),
            ),
        ),
        ("unknown_dimensions", file.dimensions.unknown.clone().into()),
        ("given", given.into()),
    ]);
    // only with contacts: the documents of models without them stay as they were
    if !impacts.is_empty() {
        out.push("impacts", Data::List(impacts));
    }
    out
}
