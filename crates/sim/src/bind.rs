//! Settings → values: every name given at run time checked once, parameter values
//! in SI, the value rules of the model held, inputs defined, and each symbol bound
//! to a program slot or a folded constant.
//!
//! The model's own parameter values are substituted exactly before compiling (so
//! that terms that differ only in parameters merge, which shrinks the programs of
//! chains a lot). Values given at run time (`--set`, Python's `set=`) and the
//! parameters a sweep varies stay program inputs — free — that each run sets:
//! a sweep compiles once, and its run at k = 60 computes the very same numbers
//! as `simulate --set k=60`.

use crate::error::SetupError;
use crate::program::{Binding, CompileError, Program};
use crate::slots::Slots;
use mech::{Derivation, Model};
use std::collections::HashMap;
use sym::{Id, SymId, SymbolKind};

/// Values chosen at run time.
#[derive(Clone, Debug, Default)]
pub struct Settings {
    /// Parameter values replacing the model's (`--set k=60`), in the parameters'
    /// declared units; each becomes a free parameter with this value.
    pub parameters: Vec<(String, f64)>,
    /// Input definitions replacing the model's, as expressions in the model's context.
    pub inputs: Vec<(String, Id)>,
    /// Initial values of coordinates (`theta`) or rates (`theta_dot`) (`--init`),
    /// in their declared units.
    pub initial: Vec<(String, f64)>,
    /// Leave the initial state as given even where it violates the constraints
    /// (for evaluating M and f at sampled states, not for simulating).
    pub unconstrained_start: bool,
    /// Which right-hand side computes q̈.
    pub rhs: crate::dynamics::RhsChoice,
    /// Parameters kept as program inputs, given per run (what a sweep varies),
    /// instead of folded into the programs.
    pub free: Vec<String>,
}

/// Every name given at run time must be one of `candidates`.
pub(crate) fn known_names<'a>(
    given: impl Iterator<Item = &'a String>,
    candidates: &[String],
    what: &'static str,
) -> Result<(), SetupError> {
    for name in given {
        if !candidates.contains(name) {
            return Err(unknown(name, what, candidates));
        }
    }
    Ok(())
}

pub(crate) fn unknown(name: &str, what: &'static str, candidates: &[String]) -> SetupError {
    let hint = sym::suggest(name, candidates.iter().map(String::as_str))
        .map(|c| format!("; did you mean `{c}`?"))
        .unwrap_or_default();
    SetupError::UnknownName {
        name: name.to_string(),
        what,
        hint,
    }
}

/// What the settings make of a model: where each symbol's value comes from.
pub(crate) struct Binder {
    /// The program inputs' layout.
    pub layout: Slots,
    /// Program slot of each symbol read at run time.
    slots: HashMap<SymId, usize>,
    /// Numeric values of the folded parameters.
    pub values: HashMap<SymId, f64>,
    /// The same values as exact numbers, substituted before compiling.
    exact: Vec<(SymId, Id)>,
    /// What each defined input stands for.
    input_map: Vec<(SymId, Id)>,
    inputs: Vec<SymId>,
    /// The free parameters, in slot order.
    pub free: Vec<SymId>,
    /// Their default values (SI).
    pub free_defaults: Vec<f64>,
}

impl Binder {
    /// Checks the settings against `model` and binds its symbols to `slots`.
    pub fn new(
        model: &mut Model,
        d: &Derivation,
        settings: &Settings,
    ) -> Result<Binder, SetupError> {
        let param_names: Vec<String> = model
            .parameters
            .iter()
            .map(|p| model.cx.symbol(p.symbol).name.clone())
            .collect();
        known_names(
            settings.parameters.iter().map(|(n, _)| n),
            &param_names,
            "a parameter",
        )?;
        known_names(settings.free.iter(), &param_names, "a parameter")?;
        for (name, v) in settings.parameters.iter().chain(&settings.initial) {
            if !v.is_finite() {
                return Err(SetupError::NotFinite {
                    what: format!("the value given for `{name}` ({v})"),
                });
            }
        }
        let overrides = model.parameter_overrides(&settings.parameters);
        let values = model.parameter_values(&overrides);
        if let Some(broken) = model.broken_rule(&values) {
            return Err(SetupError::BrokenRule(broken));
        }
        // a value given at run time is a program input like a swept one, so that
        // `--set k=60` and a sweep's run at k = 60 compute the same numbers
        let free: Vec<SymId> = model
            .parameters
            .iter()
            .map(|p| p.symbol)
            .filter(|&s| {
                let name = &model.cx.symbol(s).name;
                settings.free.contains(name) || settings.parameters.iter().any(|(n, _)| n == name)
            })
            .collect();
        let free_defaults = free
            .iter()
            .map(|s| values.get(s).copied().unwrap_or(f64::NAN))
            .collect();
        let exact = exact_values(model, &overrides, &values, &free)?;
        let input_names: Vec<String> = model
            .inputs
            .iter()
            .map(|i| model.cx.symbol(i.symbol).name.clone())
            .collect();
        known_names(
            settings.inputs.iter().map(|(n, _)| n),
            &input_names,
            "an input",
        )?;
        let input_map = model.input_substitutions(&settings.inputs);
        let layout = Slots {
            coordinates: model.coordinates.len(),
            frictions: d.frictions.len(),
            multipliers: d.constraints.len(),
            contacts: d.contacts.len(),
            parameters: free.len(),
        };
        let mut slots: HashMap<SymId, usize> = HashMap::new();
        slots.insert(model.cx.time(), Slots::TIME);
        for (i, c) in model.coordinates.iter().enumerate() {
            slots.insert(c.symbol, layout.q(i));
            slots.insert(c.velocity, layout.qd(i));
            slots.insert(c.acceleration, layout.qdd(i));
        }
        for (j, f) in d.frictions.iter().enumerate() {
            slots.insert(f.direction, layout.direction(j));
            if let Some(s) = f.normal_symbol {
                slots.insert(s, layout.normal(j));
            }
        }
        for (k, c) in d.constraints.iter().enumerate() {
            slots.insert(c.multiplier, layout.multiplier(k));
        }
        for (k, c) in d.contacts.iter().enumerate() {
            slots.insert(c.multiplier, layout.contact_force(k));
            if let Some(t) = &c.tangent {
                slots.insert(t.multiplier, layout.contact_friction(k));
            }
        }
        for (p, &s) in free.iter().enumerate() {
            slots.insert(s, layout.parameter(p));
        }
        let mut values = values;
        for s in &free {
            values.remove(s);
        }
        Ok(Binder {
            layout,
            slots,
            values,
            exact,
            input_map,
            inputs: model.inputs.iter().map(|i| i.symbol).collect(),
            free,
            free_defaults,
        })
    }

    /// `e` ready to compile: definitions expanded, inputs and the folded
    /// parameters' exact values substituted.
    pub fn prepare(&self, model: &mut Model, e: Id) -> Id {
        let e = model.expand_definitions(e);
        let e = model.cx.substitute(e, &self.input_map);
        model.cx.substitute(e, &self.exact)
    }

    /// Where the compiled programs read `s`.
    pub fn bind(&self, cx: &sym::Context, s: SymId) -> Option<Binding> {
        if let Some(&slot) = self.slots.get(&s) {
            return Some(Binding::Input(slot));
        }
        if let Some(&v) = self.values.get(&s) {
            return Some(Binding::Value(v));
        }
        match cx.symbol(s).kind {
            SymbolKind::Constant(c) => Some(Binding::Value(c)),
            _ => None,
        }
    }

    /// Compiles `exprs` (and a second stage `rest`) prepared and bound; `what`
    /// names them in errors.
    pub fn compile(
        &self,
        model: &mut Model,
        what: &str,
        exprs: Vec<Id>,
        rest: Vec<Id>,
    ) -> Result<Program, SetupError> {
        let exprs: Vec<Id> = exprs.into_iter().map(|e| self.prepare(model, e)).collect();
        let rest: Vec<Id> = rest.into_iter().map(|e| self.prepare(model, e)).collect();
        let cx = &model.cx;
        Program::compile_staged(cx, &exprs, &rest, &|s| self.bind(cx, s))
            .map_err(|e| self.error(cx, what, e))
    }

    /// A compile error in the words of the settings.
    pub fn error(&self, cx: &sym::Context, what: &str, e: CompileError) -> SetupError {
        match e {
            CompileError::Unbound(name) => {
                if self.inputs.iter().any(|&s| cx.symbol(s).name == name) {
                    SetupError::MissingInput { name }
                } else {
                    SetupError::MissingValue { name }
                }
            }
            other => SetupError::Compile {
                what: what.to_string(),
                message: other.to_string(),
            },
        }
    }

    /// The numeric value of `e` with the folded values and the free parameters
    /// at their defaults (for quantities fixed at compile time).
    pub fn eval(&self, model: &mut Model, e: Id) -> f64 {
        let e = self.prepare(model, e);
        let free: HashMap<SymId, f64> = self
            .free
            .iter()
            .copied()
            .zip(self.free_defaults.iter().copied())
            .collect();
        model.cx.eval(e, &|s| {
            self.values
                .get(&s)
                .copied()
                .or_else(|| free.get(&s).copied())
        })
    }
}

/// The exact values of the folded parameters, each in terms of the ones before it.
fn exact_values(
    model: &mut Model,
    overrides: &[(SymId, f64)],
    values: &HashMap<SymId, f64>,
    free: &[SymId],
) -> Result<Vec<(SymId, Id)>, SetupError> {
    let mut exact: Vec<(SymId, Id)> = Vec::new();
    for p in model.parameters.clone() {
        if free.contains(&p.symbol) {
            continue;
        }
        if let Some(&(_, v)) = overrides.iter().find(|(s, _)| *s == p.symbol) {
            exact.push((p.symbol, exact_number(model, v)));
        } else if let Some(v) = p.value {
            let v = model.expand_definitions(v);
            if !values.contains_key(&p.symbol) {
                let name = model.cx.symbol(p.symbol).name.clone();
                return Err(SetupError::MissingValue {
                    name: first_unvalued(model, v, values).unwrap_or(name),
                });
            }
            let e = model.cx.substitute(v, &exact);
            exact.push((p.symbol, e));
        }
    }
    Ok(exact)
}

fn first_unvalued(model: &Model, e: Id, values: &HashMap<SymId, f64>) -> Option<String> {
    model
        .cx
        .free_symbols(e)
        .into_iter()
        .find(|s| {
            !values.contains_key(s) && !matches!(model.cx.symbol(*s).kind, SymbolKind::Constant(_))
        })
        .map(|s| model.cx.symbol(s).name.clone())
}

/// `v` as an exact number (its shortest decimal representation, read exactly).
fn exact_number(model: &mut Model, v: f64) -> Id {
    let text = format!("{:?}", v.abs());
    match sym::Rational::parse_decimal(&text) {
        Some(q) => {
            let q = if v < 0.0 { q.neg() } else { q };
            model.cx.num(q)
        }
        // finite values always have a decimal form (non-finite ones were refused)
        None => model
            .cx
            .num(sym::Rational::from_f64(v).unwrap_or(sym::Rational::ZERO)),
    }
}
