//! A value given as a constant expression (`5*pi/36`, `sqrt(2)/2`): parsed with
//! the expression parser, built exactly, then rounded once to a double. Run-time
//! values (`--set`, `--init`, sweep grids, Python's `set=`) are read this way, so
//! that a value may be written as it is in the model file.

use crate::context::Context;
use crate::node::Node;
use crate::parse::{parse_expression, ParseError};
use crate::symbol::SymbolKind;

/// The value of the constant expression `text`: numbers, `pi`, the operators
/// and functions of model expressions. Any other name is refused with its span,
/// as is a value that is not a finite real number.
///
/// ```
/// assert_eq!(sym::constant_value("5*pi/36").unwrap(), 5.0 * std::f64::consts::PI / 36.0);
/// assert_eq!(sym::constant_value("sqrt(2)^2").unwrap(), 2.0); // exact before rounding
/// assert_eq!(sym::constant_value("-1.5e3").unwrap(), -1500.0);
/// let e = sym::constant_value("2*k").unwrap_err();
/// assert_eq!((e.span, e.message.as_str()), (2..3, "`k` is not a constant"));
/// assert!(sym::constant_value("ln(-1)").is_err());
/// ```
pub fn constant_value(text: &str) -> Result<f64, ParseError> {
    let ast = parse_expression(text)?;
    let mut cx = Context::new();
    let e = cx.build(&ast, &mut |cx, name, span| match cx.lookup(name) {
        Some(s) if matches!(cx.symbol(s).kind, SymbolKind::Constant(_)) => Ok(cx.sym(s)),
        _ => Err(ParseError {
            span: span.clone(),
            message: format!("`{name}` is not a constant"),
            hint: Some(
                "a value here is a number or a constant expression: numbers, pi and \
                 functions of them, such as 5*pi/36 or sqrt(2)/2"
                    .into(),
            ),
        }),
    })?;
    let v = match cx.node(e) {
        Node::Num(q) => q.to_f64(),
        _ => cx.eval(e, &|_| None),
    };
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ParseError {
            span: ast.span.clone(),
            message: format!("`{}` has no finite real value", text.trim()),
            hint: Some("a value must be a finite real number".into()),
        })
    }
}
