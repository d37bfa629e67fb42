//! Values written in the units their quantities are declared in, taken to SI.
//!
//! Everything inside lagrange is SI. A number written for a quantity declared in
//! another unit (`parameter m = 500 unit g`, `coordinate th = 30 unit deg`,
//! `input F = 2*sin(3*t) unit kN`) is in that unit and is multiplied by the
//! unit's factor on reading. A value built from other named quantities
//! (`parameter m2 = 2*m1 unit g`, `coordinate th = th0 unit deg`) is computed
//! from their values, which are SI already, so it is taken as it is. What cannot
//! be told apart is refused rather than guessed: a sum of a named quantity and a
//! bare number (`th0 + 5` in degrees: is the 5 in degrees?), and a value built on
//! a name whose unit was never declared.

use mech::Model;
use sym::{Func, Id, Node, Scale, SymId, SymbolKind};

/// Why a value cannot be taken to SI.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Misread {
    /// A sum of a named quantity and a bare number (the number's unit is unclear).
    Mixed {
        /// The bare-number term, as text.
        number: String,
        /// The term with a name, as text.
        named: String,
    },
    /// A name whose unit is not declared (is it in SI or in the declared unit?).
    Undeclared {
        /// The name.
        name: String,
    },
}

impl Misread {
    /// The message and the hint, for a value of a quantity declared in `unit`.
    pub(crate) fn explain(&self, unit: &str) -> (String, String) {
        match self {
            Misread::Mixed { number, named } => (
                format!(
                    "`{named}` is a quantity in SI but `{number}` is a bare number: I cannot tell whether it is in `{unit}` or in SI"
                ),
                format!(
                    "name the number (`parameter d = {number} unit {unit}`) and use the name, or write the whole value in SI"
                ),
            ),
            Misread::Undeclared { name } => (
                format!(
                    "the value uses `{name}`, whose unit is not declared: I cannot tell whether it is in `{unit}` or in SI"
                ),
                format!("declare the unit of `{name}` (`unit …` on its statement)"),
            ),
        }
    }
}

/// What a value is made of, for taking it to SI.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Form {
    /// Numbers only (time and functions of anything count as numbers): the value
    /// is in the declared unit.
    Number,
    /// Built on named quantities (in SI already).
    Named,
}

/// `value` (a quantity declared with factor `to_si` to SI) in SI.
///
/// ```ignore
/// // parameter m = 500 unit g  ->  1/2 (kg)
/// ```
pub(crate) fn in_si(model: &mut Model, value: Id, to_si: &Scale) -> Result<Id, Misread> {
    if to_si.is_one() {
        return Ok(value);
    }
    match form(model, value)? {
        Form::Named => Ok(value),
        Form::Number => {
            let factor = model.cx.unit_scale(to_si);
            Ok(model.cx.mul2(factor, value))
        }
    }
}

/// A number given at run time for a quantity declared with factor `to_si`, in SI.
#[allow(dead_code)]
pub(crate) fn number_in_si(v: f64, to_si: &Scale) -> f64 {
    if to_si.is_one() {
        v
    } else {
        v * to_si.to_f64()
    }
}

fn form(model: &Model, e: Id) -> Result<Form, Misread> {
    let cx = &model.cx;
    match cx.node(e) {
        Node::Num(_) | Node::Undefined => Ok(Form::Number),
        Node::Sym(s) => {
            let s = *s;
            if s == cx.time() || matches!(cx.symbol(s).kind, SymbolKind::Constant(_)) {
                return Ok(Form::Number);
            }
            if declared(model, s) {
                Ok(Form::Named)
            } else {
                Err(Misread::Undeclared {
                    name: cx.symbol(s).name.clone(),
                })
            }
        }
        Node::Add(terms) => {
            let mut number = None;
            let mut named = None;
            for &t in terms.iter() {
                match form(model, t)? {
                    Form::Number => number = number.or(Some(t)),
                    Form::Named => named = named.or(Some(t)),
                }
            }
            match (number, named) {
                (Some(n), Some(q)) => Err(Misread::Mixed {
                    number: cx.to_plain(n),
                    named: cx.to_plain(q),
                }),
                (_, Some(_)) => Ok(Form::Named),
                _ => Ok(Form::Number),
            }
        }
        Node::Mul(factors) => {
            let mut f = Form::Number;
            for &x in factors.iter() {
                if form(model, x)? == Form::Named {
                    f = Form::Named;
                }
            }
            Ok(f)
        }
        Node::Pow(b, _) => form(model, *b),
        // |x| has x's unit; any other function's value is a pure number
        Node::Fun(Func::Abs, arg) => form(model, *arg),
        Node::Fun(..) => Ok(Form::Number),
    }
}

/// Does `s` stand for a quantity whose unit the model declares (a parameter,
/// coordinate, rate or input with a unit, or a `let` built on such)?
fn declared(model: &Model, s: SymId) -> bool {
    model.symbol_dimension(s).is_some()
}

#[cfg(test)]
mod tests {
    use crate::read_model;

    fn value(text: &str, name: &str) -> f64 {
        let mut f = read_model("units.lag", text).unwrap_or_else(|e| panic!("{e:?}"));
        let values = f.model.initial_values();
        let s = f.model.cx.lookup(name).unwrap();
        values[&s]
    }

    fn refused(text: &str) -> crate::ModelError {
        match read_model("units.lag", text) {
            Err(e) => e,
            Ok(_) => panic!("accepted: {text}"),
        }
    }

    const BODY: &str = "particle p mass 1 at (x, 0)\n";
    const PENDULUM: &str = "particle p mass 1 at (sin(th), -cos(th))\n";

    #[test]
    fn numbers_are_in_their_declared_units() {
        // each expected value is the number times the unit's definition in SI
        let pi = std::f64::consts::PI;
        let m = value(
            &format!("parameter m = 500 unit g\ncoordinate x\n{BODY}"),
            "m",
        );
        assert_eq!(m, 0.5);
        let th = value(&format!("coordinate th = 30 unit deg\n{PENDULUM}"), "th");
        assert!((th - pi / 6.0).abs() < 1e-15);
        let w = value(
            &format!("coordinate th = 0 rate 60 unit deg\n{PENDULUM}"),
            "th_dot",
        );
        assert!((w - pi / 3.0).abs() < 1e-15, "{w}");
        let x = value(&format!("coordinate x = 25 unit mm\n{BODY}"), "x");
        assert_eq!(x, 0.025);
    }

    #[test]
    fn values_built_on_named_quantities_are_si_already() {
        let text =
            format!("parameter m1 = 200 unit g\nparameter m2 = 2*m1 unit g\ncoordinate x\n{BODY}");
        assert!((value(&text, "m2") - 0.4).abs() < 1e-15);
        let text =
            format!("parameter th0 = 90 unit deg\ncoordinate th = th0/3 unit deg\n{PENDULUM}");
        assert!((value(&text, "th") - std::f64::consts::PI / 6.0).abs() < 1e-15);
    }

    #[test]
    fn what_cannot_be_told_apart_is_refused_at_the_value() {
        let e = refused(&format!(
            "parameter th0 = 90 unit deg\ncoordinate th = th0 + 5 unit deg\n{PENDULUM}"
        ));
        assert_eq!((e.line, e.column), (2, 17));
        assert!(e.message.contains("bare number"), "{}", e.message);
        assert!(
            e.hint.as_deref().unwrap_or("").contains("unit deg"),
            "{:?}",
            e.hint
        );
        let e = refused(&format!(
            "parameter a = 2\nparameter b = 3*a unit g\ncoordinate x\n{BODY}"
        ));
        assert_eq!(e.line, 2);
        assert!(
            e.message.contains("`a`, whose unit is not declared"),
            "{}",
            e.message
        );
    }
}
