//! The numbers a run starts from: its initial state (which coordinates and rates
//! were given and which the constraints may solve for), the friction joints'
//! capacities μ e and μ_s e, and — where parameters are free — the value rules
//! each run's values must keep. With every parameter folded they are numbers,
//! computed once; with free parameters they are programs of those parameters.

use crate::bind::{Binder, Settings};
use crate::error::SetupError;
use crate::program::Program;
use mech::{Bound, BrokenRule, Derivation, Model};
use sym::{Id, SymbolKind};

/// Quantities of a run that depend on its parameters only.
pub(crate) struct Prologue {
    /// The initial state (q, q̇) with every parameter at its compile-time value.
    initial: Vec<f64>,
    /// Which entries of the initial state were given (the others the constraints
    /// may solve for).
    pub given: Vec<bool>,
    /// μ e and μ_s e of each friction joint, at the compile-time values.
    capacities: Vec<f64>,
    /// With free parameters: the initial state, the capacities and the rules'
    /// quantities as one program of the free parameters (slots as the system's).
    program: Option<Program>,
    /// The value rules that depend on free parameters: (index in the model's
    /// rules, what, bound).
    rules: Vec<(usize, String, Bound)>,
    /// The names of the state entries, for messages.
    state_names: Vec<String>,
}

/// What a run's prologue gives.
pub(crate) struct Start {
    pub initial: Vec<f64>,
    pub capacities: Vec<f64>,
}

impl Prologue {
    pub fn compile(
        model: &mut Model,
        d: &Derivation,
        binder: &Binder,
        settings: &Settings,
    ) -> Result<Prologue, SetupError> {
        let n = model.coordinates.len();
        let (exprs, mut given) = initial_expressions(model);
        let state_names: Vec<String> = model
            .coordinates
            .iter()
            .map(|c| model.cx.symbol(c.symbol).name.clone())
            .chain(
                model
                    .coordinates
                    .iter()
                    .map(|c| model.cx.symbol(c.velocity).name.clone()),
            )
            .collect();
        let mut initial = Vec::with_capacity(2 * n);
        for (slot, &e) in exprs.iter().enumerate() {
            let v = binder.eval(model, e);
            if given[slot] && !v.is_finite() {
                return Err(SetupError::NotFinite {
                    what: format!("the initial value of `{}`", state_names[slot % n]),
                });
            }
            initial.push(v);
        }
        apply_overrides(
            model,
            &settings.initial,
            &mut initial,
            &mut given,
            &state_names,
        )?;
        let capacity_exprs = capacity_expressions(model, d);
        let mut capacities = Vec::with_capacity(capacity_exprs.len());
        for &e in &capacity_exprs {
            capacities.push(binder.eval(model, e));
        }
        check_capacities(model, d, &capacities)?;
        let (program, rules) = if binder.free.is_empty() {
            (None, Vec::new())
        } else {
            let (rule_exprs, rules) = free_rules(model, binder);
            let mut all = exprs;
            // an initial value given at compile time is a number, not its expression
            for (slot, e) in all.iter_mut().enumerate() {
                if settings
                    .initial
                    .iter()
                    .any(|(name, _)| *name == state_names[slot])
                {
                    *e = model
                        .cx
                        .num(sym::Rational::from_f64(initial[slot]).unwrap_or(sym::Rational::ZERO));
                }
            }
            all.extend(capacity_exprs);
            all.extend(rule_exprs);
            let p = binder.compile(model, "the initial state", all, vec![])?;
            (Some(p), rules)
        };
        Ok(Prologue {
            initial,
            given,
            capacities,
            program,
            rules,
            state_names,
        })
    }

    /// The initial state and capacities of a run whose program inputs hold its
    /// free parameters; an error when they break a value rule or are not finite.
    pub fn start(&self, inputs: &[f64]) -> Result<Start, SetupError> {
        let Some(program) = &self.program else {
            return Ok(Start {
                initial: self.initial.clone(),
                capacities: self.capacities.clone(),
            });
        };
        let mut regs = program.registers();
        let mut out = vec![0.0; program.output_count()];
        program.eval(inputs, &mut regs, &mut out);
        let (two_n, k) = (self.initial.len(), self.capacities.len());
        for (slot, &v) in out[..two_n].iter().enumerate() {
            if self.given[slot] && !v.is_finite() {
                return Err(SetupError::NotFinite {
                    what: format!(
                        "the initial value of `{}`",
                        self.state_names[slot % (two_n / 2).max(1)]
                    ),
                });
            }
        }
        for (r, &(index, ref what, bound)) in self.rules.iter().enumerate() {
            let value = out[two_n + k + r];
            if !bound.holds(value) {
                return Err(SetupError::BrokenRule(BrokenRule {
                    index,
                    what: what.clone(),
                    bound,
                    value,
                }));
            }
        }
        let capacities = out[two_n..two_n + k].to_vec();
        if capacities.iter().any(|c| !c.is_finite()) {
            return Err(SetupError::NotFinite {
                what: "a friction capacity μ·e".into(),
            });
        }
        Ok(Start {
            initial: out[..two_n].to_vec(),
            capacities,
        })
    }

    /// The names of the state entries (`x`, …, `x_dot`, …).
    pub fn state_names(&self) -> &[String] {
        &self.state_names
    }
}

/// The expressions of the initial state (q from its initial value or its guess,
/// else 0; q̇ from its initial rate, else 0) and which were given.
fn initial_expressions(model: &mut Model) -> (Vec<Id>, Vec<bool>) {
    let n = model.coordinates.len();
    let zero = model.cx.zero();
    let mut exprs = vec![zero; 2 * n];
    let mut given = vec![false; 2 * n];
    for (i, c) in model.coordinates.iter().enumerate() {
        if let Some(e) = c.initial.or(c.guess) {
            exprs[i] = e;
        }
        given[i] = c.initial.is_some();
        if let Some(e) = c.initial_rate {
            exprs[n + i] = e;
            given[n + i] = true;
        }
    }
    (exprs, given)
}

/// `--init` values (in the coordinates' declared units) over the initial state.
fn apply_overrides(
    model: &Model,
    overrides: &[(String, f64)],
    initial: &mut [f64],
    given: &mut [bool],
    state_names: &[String],
) -> Result<(), SetupError> {
    let n = model.coordinates.len();
    let params: Vec<String> = model
        .parameters
        .iter()
        .map(|p| model.cx.symbol(p.symbol).name.clone())
        .collect();
    for (name, v) in overrides {
        let i = state_names.iter().position(|s| s == name).ok_or_else(|| {
            if params.contains(name) {
                SetupError::UnknownName {
                    name: name.clone(),
                    what: "a coordinate or rate",
                    hint: format!("; `{name}` is a parameter: set it with `--set {name}={v}`"),
                }
            } else {
                crate::bind::unknown(name, "a coordinate or rate", state_names)
            }
        })?;
        // in the coordinate's declared unit (`--init th=30` with `unit deg`)
        initial[i] = model.in_si(model.coordinates[i % n].symbol, *v);
        given[i] = true;
    }
    Ok(())
}

/// μ e and μ_s e of every friction joint of `d`, in order.
fn capacity_expressions(model: &mut Model, d: &Derivation) -> Vec<Id> {
    let mut out = Vec::new();
    for f in &d.frictions {
        let fr = model.frictions[f.friction].clone();
        let lever = fr.lever(&mut model.cx);
        out.push(model.cx.mul2(fr.coefficient, lever));
        let mu_s = fr.static_coefficient.unwrap_or(fr.coefficient);
        out.push(model.cx.mul2(mu_s, lever));
    }
    out
}

fn check_capacities(model: &Model, d: &Derivation, capacities: &[f64]) -> Result<(), SetupError> {
    for (j, f) in d.frictions.iter().enumerate() {
        if !(capacities[2 * j].is_finite() && capacities[2 * j + 1].is_finite()) {
            return Err(SetupError::NotFinite {
                what: format!(
                    "the friction capacity μ·e at `{}`",
                    model.joints[f.joint].name
                ),
            });
        }
    }
    Ok(())
}

/// The value rules whose quantity depends on a free parameter (and on nothing
/// that changes during a run), with their expressions.
fn free_rules(model: &mut Model, binder: &Binder) -> (Vec<Id>, Vec<(usize, String, Bound)>) {
    let mut exprs = Vec::new();
    let mut rules = Vec::new();
    for (index, rule) in model.value_rules.clone().into_iter().enumerate() {
        let q = model.expand_definitions(rule.quantity);
        let symbols = model.cx.free_symbols(q);
        let on_free = symbols.iter().any(|s| binder.free.contains(s));
        let constant = symbols.iter().all(|&s| {
            binder.free.contains(&s)
                || model.parameters.iter().any(|p| p.symbol == s)
                || matches!(model.cx.symbol(s).kind, SymbolKind::Constant(_))
        });
        if on_free && constant {
            exprs.push(rule.quantity);
            rules.push((index, rule.what, rule.bound));
        }
    }
    (exprs, rules)
}
