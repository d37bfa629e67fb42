//! Reading a model file, in passes: statements and the names they declare; each
//! statement as a typed record; the symbols, with `let` and parameter definitions
//! in dependency order; bodies, points, joints and elements; and the checks that
//! need the whole model. Any statement may refer to any other, wherever it is.

use crate::build::{Builder, Tables};
use crate::clauses::{ClauseReader, NameRef};
use crate::error::ModelError;
use crate::scope::{self, class, dependency_order, Definition, Scope};
use crate::source::{Source, R};
use crate::statements::{self, Decl, Kind, DECLARING};
use crate::syntax::{statements as split_statements, Statement};
use mech::{Input, Model, Origin};
use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;
use sym::{Id, SymId};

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
    /// Byte span of each statement, indexed by [`Origin`].
    statement_spans: Vec<Range<usize>>,
    /// Byte span of the quantity of each of the model's value rules.
    rule_spans: Vec<Range<usize>>,
    pub(crate) scope: Scope,
    /// What the dimension check found (reported by `check`).
    pub dimensions: crate::dimensions::DimensionReport,
}

impl ModelFile {
    /// The span of the statement a part of the model came from.
    pub fn span_of(&self, origin: Origin) -> Option<Range<usize>> {
        self.statement_spans.get(origin.0 as usize).cloned()
    }

    /// A constraint that cannot be met when the simulation starts (`message`),
    /// shown at its statement.
    pub fn constraint_error(&self, origin: Origin, message: String) -> Option<ModelError> {
        let span = self.span_of(origin)?;
        Some(ModelError::new(
            &self.file,
            &self.text,
            span,
            message,
            "this constraint",
            Some("constraints are solved for the coordinates and rates whose initial values are left out".into()),
        ))
    }

    /// A contact that cannot start as the run asks (`message`: it starts
    /// penetrated), shown at its statement.
    pub fn contact_error(&self, origin: Origin, message: String) -> Option<ModelError> {
        let span = self.span_of(origin)?;
        Some(ModelError::new(
            &self.file,
            &self.text,
            span,
            message,
            "this contact",
            Some(
                "start with every gap ≥ 0: on the allowed side of its surface or within its limits"
                    .into(),
            ),
        ))
    }

    /// A value rule that the values given at run time break (`how`: which values,
    /// e.g. `--set m=-1`), shown at the quantity it concerns.
    ///
    /// ```
    /// let mut f = model::read_model("m.lag", "parameter m = 2\ncoordinate x\nparticle p mass m at (x, 0)").unwrap();
    /// let m = f.model.cx.lookup("m").unwrap();
    /// let values = f.model.parameter_values(&[(m, -1.0)]);
    /// let broken = f.model.broken_rule(&values).unwrap();
    /// let e = f.rule_error(&broken, "--set m=-1");
    /// assert_eq!((e.line, e.column), (3, 17));
    /// assert!(e.message.contains("the mass of `p` would be -1"), "{}", e.message);
    /// ```
    pub fn rule_error(&self, broken: &mech::BrokenRule, how: &str) -> ModelError {
        let span = self.rule_spans.get(broken.index).cloned().unwrap_or(0..0);
        ModelError::new(
            &self.file,
            &self.text,
            span,
            format!("{broken} ({how})"),
            "this quantity",
            Some(format!(
                "{} {}: give values that keep it so",
                broken.what,
                broken.bound.requirement()
            )),
        )
    }

    /// A derivation error as a diagnostic at the statement it concerns, when it
    /// names one.
    ///
    /// ```
    /// let text = "coordinate x = 0.1\nparameter m = 1\nparticle p mass m at (x, 0)\npotential (1 + x)^2";
    /// let mut f = model::read_model("m.lag", text).unwrap();
    /// f.model.cx.set_budget(sym::Budget { max_nodes: f.model.cx.node_count(), max_time: None });
    /// let err = mech::derive(&mut f.model).unwrap_err();
    /// let located = f.locate(&err).unwrap();
    /// assert_eq!(located.line, 3);
    /// ```
    pub fn locate(&self, e: &mech::DeriveError) -> Option<ModelError> {
        let span = self.span_of(e.origin_in(&self.model)?)?;
        let hint = match e {
            mech::DeriveError::Budget { .. } => Some(
                "the expressions of this statement grow too large to derive: simplify it, or raise the limits (`--max-nodes`, `--max-seconds`)".to_string(),
            ),
            _ => None,
        };
        Some(ModelError::new(
            &self.file,
            &self.text,
            span,
            e.to_string(),
            "in this statement",
            hint,
        ))
    }

    /// Builds the definition of input `name` from expression text (as given on a
    /// command line): it may use `t`, the parameters and constant `let`s.
    ///
    /// ```
    /// let mut f = model::read_model("m.lag", "coordinate x\ninput u\nparticle p mass 1 at (x, 0)\nforce (u, 0) on p at (x, 0)").unwrap();
    /// let e = f.input_definition("u", "2*sin(3*t)").unwrap();
    /// assert_eq!(f.model.cx.to_plain(e), "2*sin(3*t)");
    /// assert!(f.input_definition("v", "1").unwrap_err().contains("not an input"));
    /// assert!(f.input_definition("u", "x").unwrap_err().contains("`x` is a coordinate"));
    /// ```
    pub fn input_definition(&mut self, name: &str, text: &str) -> Result<Id, String> {
        let inputs: Vec<String> = self
            .model
            .inputs
            .iter()
            .map(|i| self.model.cx.symbol(i.symbol).name.clone())
            .collect();
        if !inputs.iter().any(|i| i == name) {
            let known = if inputs.is_empty() {
                "the model has no inputs".to_string()
            } else {
                format!("its inputs are: {}", inputs.join(", "))
            };
            return Err(format!("`{name}` is not an input of the model; {known}"));
        }
        let what = format!("--input {name}");
        let e = self.command_line(&what, text, &scope::INPUT_DEFINITION)?;
        self.command_line_in_si(&what, name, e)
    }

    /// A value given on a command line for the quantity `name` (in its declared
    /// unit) in SI, or why it cannot be converted.
    fn command_line_in_si(&mut self, what: &str, name: &str, e: Id) -> Result<Id, String> {
        let Some(s) = self.model.cx.lookup(name) else {
            return Ok(e);
        };
        let scale = self.model.to_si(s).clone();
        let unit = self.declared_unit(s).unwrap_or_default();
        crate::units::in_si(&mut self.model, e, &scale).map_err(|m| {
            let (message, hint) = m.explain(&unit);
            format!("{what}: {message} ({hint})")
        })
    }

    /// The unit `s` was declared in, as written.
    fn declared_unit(&self, s: SymId) -> Option<String> {
        let m = &self.model;
        if let Some(p) = m.parameters.iter().find(|p| p.symbol == s) {
            return p.unit.clone();
        }
        if let Some(c) = m
            .coordinates
            .iter()
            .find(|c| c.symbol == s || c.velocity == s)
        {
            return c.unit.as_ref().map(|u| {
                if c.velocity == s {
                    format!("{u}/s")
                } else {
                    u.clone()
                }
            });
        }
        m.inputs.iter().find(|i| i.symbol == s)?.unit.clone()
    }

    /// The value of a coordinate or rate given on a command line (an operating
    /// point, `--about theta=pi`), in SI: the coordinate's index, whether it is
    /// the rate, and the value. The text is in the coordinate's declared unit.
    ///
    /// ```
    /// let mut f = model::read_model("m.lag", "coordinate th unit deg\nparticle p mass 1 at (sin(th), -cos(th))").unwrap();
    /// let (i, rate, e) = f.state_value("th", "180").unwrap();
    /// assert_eq!((i, rate, f.model.cx.to_plain(e).as_str()), (0, false, "pi"));
    /// assert!(f.state_value("x", "1").unwrap_err().contains("not a coordinate"));
    /// ```
    pub fn state_value(&mut self, name: &str, text: &str) -> Result<(usize, bool, Id), String> {
        let m = &self.model;
        let found = m.coordinates.iter().enumerate().find_map(|(i, c)| {
            if m.cx.symbol(c.symbol).name == name {
                Some((i, false))
            } else if m.cx.symbol(c.velocity).name == name {
                Some((i, true))
            } else {
                None
            }
        });
        let Some((i, rate)) = found else {
            let names: Vec<String> = sweep_names(m);
            let hint = sym::suggest(name, names.iter().map(String::as_str))
                .map(|c| format!("; did you mean `{c}`?"))
                .unwrap_or_default();
            return Err(format!(
                "`{name}` is not a coordinate or a rate of the model{hint}"
            ));
        };
        let what = format!("--about {name}");
        let e = self.command_line(&what, text, &scope::POINT_VALUE)?;
        let e = self.command_line_in_si(&what, name, e)?;
        Ok((i, rate, e))
    }

    /// Builds a constant from expression text given on a command line (an
    /// operating point's value, `theta=pi`): numbers, parameters, constant
    /// `let`s and π.
    ///
    /// ```
    /// let mut f = model::read_model("m.lag", "parameter l = 2\ncoordinate x\nparticle p mass 1 at (x, 0)").unwrap();
    /// let e = f.constant("--about x", "l/2 + pi").unwrap();
    /// assert_eq!(f.model.cx.to_plain(e), "l/2 + pi");
    /// assert!(f.constant("--about x", "x").unwrap_err().contains("may not depend"));
    /// ```
    pub fn constant(&mut self, what: &str, text: &str) -> Result<Id, String> {
        self.command_line(what, text, &scope::POINT_VALUE)
    }

    /// Builds an expression of the motion from command-line text (an output
    /// `y = h(q, q̇, u)`): it may use the coordinates, their rates, inputs, `t`
    /// and constants, not accelerations.
    pub fn motion_expression(&mut self, what: &str, text: &str) -> Result<Id, String> {
        self.command_line(what, text, &scope::OUTPUT)
    }

    fn command_line(&mut self, what: &str, text: &str, role: &scope::Role) -> Result<Id, String> {
        let src = Source {
            file: what.to_string(),
            text: Arc::from(text),
        };
        let ast = sym::parse_expression(text)
            .map_err(|e| format!("{what}: {e} (at column {})", e.column(text)))?;
        let expr = crate::clauses::Expr {
            ast,
            offset: 0,
            span: 0..text.len(),
        };
        self.scope
            .build(&src, &mut self.model.cx, &expr, role)
            .map_err(|e| {
                let hint = e
                    .hint
                    .as_deref()
                    .map(|h| format!(" ({h})"))
                    .unwrap_or_default();
                format!("{what}: {} (at column {}){hint}", e.message, e.column)
            })
    }
}

/// The coordinates' and rates' names.
fn sweep_names(m: &Model) -> Vec<String> {
    m.coordinates
        .iter()
        .flat_map(|c| [c.symbol, c.velocity])
        .map(|s| m.cx.symbol(s).name.clone())
        .collect()
}

/// Reads a model from its text; `file` names it in diagnostics.
pub fn read_model(file: &str, text: &str) -> R<ModelFile> {
    let src = Source {
        file: file.to_string(),
        text: Arc::from(text),
    };
    let stmts = split_statements(&src.text)
        .map_err(|(span, msg, hint)| src.err(span, msg, "here", hint))?;
    let declared = declare(&src, &stmts)?;
    let is_name = |w: &str| w == "ground" || declared.names.contains_key(w);
    let reader = ClauseReader {
        src: &src,
        is_name: &is_name,
    };
    let decls: Vec<Decl> = stmts
        .iter()
        .map(|st| statements::read(&reader, st))
        .collect::<R<_>>()?;
    let name = std::path::Path::new(file)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("model")
        .to_string();
    let mut model = Model::new(&name);
    let (scope, coordinate_spans) = symbols(&src, &mut model, &decls)?;
    let values = model.parameter_values(&[]);
    let mut tables = declared.tables.clone();
    for c in &model.coordinates {
        tables
            .coordinates
            .insert(model.cx.symbol(c.symbol).name.clone(), c.symbol);
    }
    let mut builder = Builder {
        src: &src,
        scope: &scope,
        tables: &tables,
        model: &mut model,
        values,
        gravity: None,
        origin: None,
        rule_spans: Vec::new(),
    };
    // bodies, their poses, then what stands on bodies, then joints, then what acts
    // at points and joints
    let phase = |k: &Kind| match k {
        Kind::Particle { .. } | Kind::Body { .. } => 0,
        Kind::Point { .. } => 1,
        Kind::Joint { .. } => 2,
        _ => 3,
    };
    let mut frames = HashMap::new();
    for p in 0..4 {
        if p == 1 {
            frames = builder.place_bodies(&decls)?;
        }
        for (i, d) in decls.iter().enumerate() {
            if phase(&d.kind) == p {
                builder.statement(d, i, &frames)?;
            }
        }
    }
    let rule_spans = std::mem::take(&mut builder.rule_spans);
    let dimensions = crate::dimensions::check_model(&decls, &scope, &model);
    let file = ModelFile {
        model,
        coordinate_spans,
        text: src.text.clone(),
        file: src.file.clone(),
        statement_spans: decls.iter().map(|d| d.span.clone()).collect(),
        rule_spans,
        scope,
        dimensions,
    };
    whole_model_checks(&src, file, &decls)
}

/// What a name was declared as.
struct Declared {
    names: HashMap<String, Range<usize>>,
    tables: Tables,
}

/// Pass 1: the names every statement declares, so that any statement may refer to
/// any other; duplicates and reserved names are errors here.
fn declare(src: &Source, stmts: &[Statement]) -> R<Declared> {
    let mut names: HashMap<String, Range<usize>> = HashMap::new();
    let mut tables = Tables::default();
    // rates of coordinates and inputs are names too: `x_dot` may not be declared again
    let mut derived: Vec<(String, String, Range<usize>)> = Vec::new();
    let never = |_: &str| false;
    let reader = ClauseReader {
        src,
        is_name: &never,
    };
    for st in stmts {
        let kw = statements::keyword(&reader, st)?;
        if !DECLARING.contains(&kw) {
            continue;
        }
        let NameRef { name, span } = statements::declared_name(&reader, st, kw)?;
        if name == "t" || name == "pi" || name == "ground" {
            let what = match name.as_str() {
                "t" => "time",
                "pi" => "the constant π",
                _ => "the fixed frame",
            };
            return Err(src.err(
                span,
                format!("`{name}` is predefined ({what}) and cannot be declared"),
                "reserved",
                Some(format!("choose another name, e.g. `{name}_1`")),
            ));
        }
        if let Some(prev) = names.get(&name) {
            return Err(src.err(
                span,
                format!(
                    "`{name}` is already declared on line {}",
                    src.line_of(prev.start)
                ),
                "declared again",
                None,
            ));
        }
        match kw {
            "coordinate" => {
                for (suffix, what) in [("_dot", "rate"), ("_ddot", "acceleration")] {
                    derived.push((
                        format!("{name}{suffix}"),
                        format!("the {what} of coordinate `{name}`"),
                        span.clone(),
                    ));
                }
            }
            "input" => derived.push((
                format!("{name}_dot"),
                format!("the rate of input `{name}`"),
                span.clone(),
            )),
            "constraint" => derived.push((
                format!("lambda_{name}"),
                format!("the multiplier of constraint `{name}`"),
                span.clone(),
            )),
            "contact" | "limit" => {
                let sides: &[&str] = if kw == "limit" {
                    &["", "_lower", "_upper"]
                } else {
                    &[""]
                };
                for side in sides {
                    for (prefix, suffix, what) in [
                        ("lambda_", "", "a contact force"),
                        ("Lambda_", "", "a contact impulse"),
                        ("lambda_", "_t", "a contact's friction force"),
                        ("Lambda_", "_t", "a contact's friction impulse"),
                    ] {
                        derived.push((
                            format!("{prefix}{name}{side}{suffix}"),
                            format!("{what} of `{name}`"),
                            span.clone(),
                        ));
                    }
                    if !side.is_empty() {
                        derived.push((
                            format!("{name}{side}"),
                            format!("a side of the limit `{name}`"),
                            span.clone(),
                        ));
                    }
                }
            }
            "rolling" => {
                for i in 1..=2 {
                    derived.push((
                        format!("lambda_{name}_{i}"),
                        format!("a multiplier of the rolling `{name}`"),
                        span.clone(),
                    ));
                }
            }
            "particle" | "body" => {
                let n = tables.bodies.len();
                tables.bodies.insert(name.clone(), n);
            }
            "point" => {
                let n = tables.points.len();
                tables.points.insert(name.clone(), n);
            }
            "joint" => {
                let n = tables.joints.len();
                tables.joints.insert(name.clone(), n);
            }
            _ => {}
        }
        names.insert(name, span);
    }
    for (name, what, _) in &derived {
        if let Some(span) = names.get(name) {
            return Err(src.err(
                span.clone(),
                format!("`{name}` is {what} and cannot be declared again"),
                "reserved",
                Some("choose another name".into()),
            ));
        }
    }
    Ok(Declared { names, tables })
}

/// Pass 3: the symbols of the model (parameters, coordinates, inputs, `let`s),
/// with definitions resolved in dependency order. Returns the scope and the spans
/// of the coordinates' declarations.
fn symbols(src: &Source, model: &mut Model, decls: &[Decl]) -> R<(Scope, Vec<Range<usize>>)> {
    let mut scope = Scope::default();
    let t = model.cx.t();
    scope.insert("t", t, class::TIME, "time");
    let pi = model.cx.lookup("pi").map(|s| model.cx.sym(s));
    if let Some(pi) = pi {
        scope.insert("pi", pi, class::CONST, "the constant π");
    }
    let mut coordinate_spans = Vec::new();
    let mut parameters: Vec<(usize, SymId)> = Vec::new();
    let mut lets: HashMap<String, (usize, SymId)> = HashMap::new();
    for (i, d) in decls.iter().enumerate() {
        let Some(n) = &d.name else { continue };
        let name = n.name.as_str();
        match &d.kind {
            Kind::Parameter { latex, .. } => {
                let p = model.cx.parameter(name);
                let s = symbol_of(model, p);
                if let Some(l) = latex {
                    model.cx.set_latex(s, l);
                }
                scope.insert(name, p, class::CONST, "a parameter");
                parameters.push((i, s));
            }
            Kind::Let { latex, .. } => {
                let p = model.cx.parameter(name);
                let s = symbol_of(model, p);
                if let Some(l) = latex {
                    model.cx.set_latex(s, l);
                }
                lets.insert(name.to_string(), (i, s));
            }
            Kind::Coordinate { latex, unit, .. } => {
                let q = model.coordinate(name);
                if let (Some(c), Some(u)) = (model.coordinates.last_mut(), unit) {
                    c.dimension = Some(u.dimension);
                    c.unit = Some(u.text.clone());
                    c.to_si = u.to_si.clone();
                }
                let c = model
                    .coordinates
                    .last()
                    .cloned()
                    .unwrap_or_else(|| unreachable!("a coordinate was just added"));
                if let Some(l) = latex {
                    model.cx.set_latex(c.symbol, l);
                }
                scope.insert(name, q, class::COORD, "a coordinate");
                for (s, cl, what) in [
                    (c.velocity, class::RATE, "rate"),
                    (c.acceleration, class::ACCEL, "acceleration"),
                ] {
                    let sname = model.cx.symbol(s).name.clone();
                    let id = model.cx.sym(s);
                    scope.insert(&sname, id, cl, format!("the {what} of `{name}`"));
                }
                coordinate_spans.push(d.span.clone());
            }
            Kind::Input { unit, .. } => {
                let f = model.cx.input(name);
                let s = symbol_of(model, f);
                scope.insert(name, f, class::INPUT, "an input");
                if let Some(ds) = model.cx.derivative_symbol_of(s) {
                    let dname = model.cx.symbol(ds).name.clone();
                    let id = model.cx.sym(ds);
                    scope.insert(
                        &dname,
                        id,
                        class::INPUT,
                        format!("the rate of input `{name}`"),
                    );
                }
                model.inputs.push(Input {
                    symbol: s,
                    definition: None,
                    dimension: unit.as_ref().map(|u| u.dimension),
                    unit: unit.as_ref().map(|u| u.text.clone()),
                    to_si: unit.as_ref().map_or(sym::Scale::ONE, |u| u.to_si.clone()),
                });
            }
            _ => {}
        }
    }
    // parameters and lets, each after what it uses
    let defs: Vec<Definition> = decls
        .iter()
        .filter_map(|d| {
            let name = d.name.as_ref()?.name.as_str();
            match &d.kind {
                Kind::Parameter { value, .. } => Some(Definition {
                    name,
                    value: value.as_ref(),
                    is_let: false,
                }),
                Kind::Let { value, .. } => Some(Definition {
                    name,
                    value: Some(value),
                    is_let: true,
                }),
                _ => None,
            }
        })
        .collect();
    for k in dependency_order(src, &defs)? {
        let def = &defs[k];
        if def.is_let {
            let (i, s) = lets[def.name];
            let value = def
                .value
                .unwrap_or_else(|| unreachable!("a let has a value"));
            let cl = scope.class_of(value);
            let built = scope.build(src, &mut model.cx, value, &LET)?;
            let line = src.line_of(decls[i].span.start);
            let id = if cl & class::VARYING != 0 {
                // a `let` that changes with time stands for its definition, so
                // that derivatives and the checks of each use see through it
                built
            } else {
                model.definitions.push(mech::Definition {
                    symbol: s,
                    value: built,
                });
                model.cx.sym(s)
            };
            scope.entries.insert(
                def.name.to_string(),
                scope::Entry {
                    id,
                    class: cl | class::CONST,
                    what: "a `let`".into(),
                    let_line: Some(line),
                },
            );
        } else {
            let (i, s) = parameters
                .iter()
                .copied()
                .find(|&(i, _)| decls[i].name.as_ref().is_some_and(|n| n.name == def.name))
                .unwrap_or_else(|| unreachable!("every parameter definition is a parameter"));
            let unit = match &decls[i].kind {
                Kind::Parameter { unit, .. } => unit.clone(),
                _ => None,
            };
            let value = match def.value {
                Some(v) => {
                    let built = scope.build(src, &mut model.cx, v, &scope::PARAMETER_VALUE)?;
                    Some(value_in_si(src, model, v, built, unit.as_ref())?)
                }
                None => None,
            };
            model.parameters.push(mech::Parameter {
                symbol: s,
                value,
                unit: unit.as_ref().map(|u| u.text.clone()),
                dimension: unit.as_ref().map(|u| u.dimension),
                to_si: unit.map_or(sym::Scale::ONE, |u| u.to_si),
            });
        }
    }
    // initial values and input definitions may use any parameter or constant `let`
    let mut c = 0;
    for d in decls {
        match &d.kind {
            Kind::Coordinate {
                initial,
                rate,
                guess,
                unit,
                ..
            } => {
                let mut value = |e: &Option<crate::clauses::Expr>| -> R<Option<Id>> {
                    let Some(e) = e else { return Ok(None) };
                    let built = scope.build(src, &mut model.cx, e, &scope::INITIAL_VALUE)?;
                    value_in_si(src, model, e, built, unit.as_ref()).map(Some)
                };
                let (initial, guess, rate) = (value(initial)?, value(guess)?, value(rate)?);
                model.coordinates[c].guess = guess;
                model.coordinates[c].initial = initial;
                model.coordinates[c].initial_rate = rate;
                c += 1;
            }
            Kind::Input {
                definition, unit, ..
            } => {
                if let (Some(e), Some(n)) = (definition, &d.name) {
                    let def = scope.build(src, &mut model.cx, e, &scope::INPUT_DEFINITION)?;
                    let def = value_in_si(src, model, e, def, unit.as_ref())?;
                    let sym = model.cx.lookup(&n.name);
                    if let Some(i) = model.inputs.iter_mut().find(|i| Some(i.symbol) == sym) {
                        i.definition = Some(def);
                    }
                }
            }
            _ => {}
        }
    }
    Ok((scope, coordinate_spans))
}

/// A value written for a quantity declared in `unit`, in SI (see [`crate::units`]);
/// what cannot be converted is an error at the value.
fn value_in_si(
    src: &Source,
    model: &mut Model,
    written: &crate::clauses::Expr,
    value: Id,
    unit: Option<&crate::statements::UnitSpec>,
) -> R<Id> {
    let Some(unit) = unit else { return Ok(value) };
    crate::units::in_si(model, value, &unit.to_si).map_err(|m| {
        let (message, hint) = m.explain(&unit.text);
        src.err(written.span.clone(), message, "here", Some(hint))
    })
}

/// A `let` may hold anything; its uses are checked against their roles.
const LET: scope::Role = scope::Role {
    what: "a `let`",
    allowed: class::ANY,
    hint: "",
};

fn symbol_of(model: &Model, e: Id) -> SymId {
    model
        .cx
        .as_symbol(e)
        .unwrap_or_else(|| unreachable!("a declared name is a symbol"))
}

/// Pass 5: checks that need the whole model.
fn whole_model_checks(src: &Source, mut f: ModelFile, decls: &[Decl]) -> R<ModelFile> {
    let model = &mut f.model;
    if model.coordinates.is_empty() {
        return Err(src.err(
            0..0,
            "the model declares no coordinates",
            "",
            Some("add e.g. `coordinate theta = 0.5`".into()),
        ));
    }
    if model.bodies.is_empty() {
        return Err(src.err(
            0..0,
            "the model declares no bodies",
            "",
            Some("add e.g. `particle bob mass m at (l*sin(theta), -l*cos(theta))`".into()),
        ));
    }
    let at = |origin: Option<Origin>| -> Range<usize> {
        origin
            .and_then(|o| decls.get(o.0 as usize))
            .map_or(0..0, |d| {
                d.name.as_ref().map_or(d.span.clone(), |n| n.span.clone())
            })
    };
    if let Some(i) = mech::unused_coordinate(model) {
        let name = model.cx.symbol(model.coordinates[i].symbol).name.clone();
        let sp = decls
            .iter()
            .filter_map(|d| d.name.as_ref())
            .find(|n| n.name == name)
            .map_or(0..0, |n| n.span.clone());
        return Err(src.err(
            sp,
            format!("no body depends on coordinate `{name}`"),
            "unused coordinate",
            Some("use it in a body's position or angle, or remove it".into()),
        ));
    }
    if let Some(p) = mech::joint_problem(model) {
        use mech::JointProblem as P;
        let (j, message, hint) = match p {
            P::SelfJoint { joint } => (
                joint,
                format!("joint `{}` joins a body to itself", model.joints[joint].name),
                "a joint connects a parent to a different child".to_string(),
            ),
            P::TwoParents { joint, first } => {
                let child = &model.bodies[model.joints[joint].child].name;
                (
                    joint,
                    format!(
                        "body `{child}` already hangs from joint `{}`: a body has one parent joint",
                        model.joints[first].name
                    ),
                    "the joints form a tree from the ground: a closed loop needs a constraint, not a second joint".to_string(),
                )
            }
            P::Cycle { joint } => (
                joint,
                format!(
                    "joint `{}` closes a loop: following parents from it comes back to its child",
                    model.joints[joint].name
                ),
                "the joints form a tree from the ground; list each joint's parent towards the ground".to_string(),
            ),
        };
        return Err(src.err(at(model.joints[j].origin), message, "here", Some(hint)));
    }
    contact_checks(src, model, decls)?;
    if let Some(k) = mech::friction_without_motion(model, None) {
        let j = model.frictions[k].joint;
        return Err(src.err(
            at(model.frictions[k].origin),
            format!(
                "joint `{}` does not move: the relative motion of its bodies is identically zero, so there is nothing for friction to resist",
                model.joints[j].name
            ),
            "no relative motion",
            Some("joint friction acts in a pin whose child turns relative to its parent, or a slider whose child slides".into()),
        ));
    }
    Ok(f)
}

/// The contacts' checks that need the whole model: none starts penetrated (its
/// gap negative at the initial state as written), and none in a model with
/// joint friction (the two are not simulated together).
fn contact_checks(src: &Source, model: &mut Model, decls: &[Decl]) -> R<()> {
    let at = |origin: Option<Origin>| -> Range<usize> {
        origin
            .and_then(|o| decls.get(o.0 as usize))
            .map_or(0..0, |d| match &d.kind {
                Kind::Contact { spec, .. } => crate::contact::gap_span(spec),
                _ => d.span.clone(),
            })
    };
    if let (Some(c), false) = (model.contacts.first(), model.frictions.is_empty()) {
        return Err(src.err(
            at(c.origin),
            format!("contact `{}` in a model with joint friction: the two are not simulated together yet", c.name),
            "with joint friction",
            Some("leave out the joints' `friction`, or the contacts".into()),
        ));
    }
    if model.contacts.is_empty() {
        return Ok(());
    }
    let values = model.initial_values();
    // with constraints, coordinates without an initial value are solved for
    // when the run starts: only those given are judged here
    let solved: Vec<SymId> = if model.constraints.is_empty() && model.rolling.is_empty() {
        Vec::new()
    } else {
        model
            .coordinates
            .iter()
            .filter(|c| c.initial.is_none())
            .map(|c| c.symbol)
            .collect()
    };
    let scale = model
        .coordinates
        .iter()
        .map(|c| values.get(&c.symbol).copied().unwrap_or(0.0).abs())
        .fold(1.0, f64::max);
    for c in model.contacts.clone() {
        let g = model.expand_definitions(c.gap);
        if model.cx.free_symbols(g).iter().any(|s| solved.contains(s)) {
            continue;
        }
        let v = model.cx.eval(g, &|s| values.get(&s).copied());
        if v < -mech::contacts::PENETRATION * scale {
            return Err(src.err(
                at(c.origin),
                format!("contact `{}` starts penetrated: its gap is {v} at the initial state", c.name),
                "negative gap",
                Some("start the model with every gap ≥ 0: on the allowed side of its surface or within its limits".into()),
            ));
        }
    }
    Ok(())
}
