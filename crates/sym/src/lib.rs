//! # sym — the symbolic core of lagrange
//!
//! Exact, canonical, hash-consed expressions for deriving equations of motion.
//!
//! * Every expression lives in a [`Context`] arena and is handled by a `Copy`
//!   [`Id`]; construction puts it in canonical form (flattened, sorted, like terms
//!   merged, numbers folded), so **equal expressions are equal ids**.
//! * Numbers are exact [`Rational`]s; decimals in input become fractions.
//! * [`Context::simplify`] is a canonical form for the trigonometric polynomials
//!   of mechanics: single angles, expanded, sin²φ replaced by 1 − cos²φ.
//! * Coordinates know their derivatives: [`Context::time_derivative`] applies the
//!   chain rule with q̇ and q̈ as symbols of their own.
//! * Printers for the input syntax (round-trips through [`Context::parse`]),
//!   Unicode and LaTeX; [`Context::cse`] finds shared subexpressions.
//!
//! ```
//! use sym::Context;
//! let mut cx = Context::new();
//! cx.coordinate("X");
//! cx.coordinate("theta");
//! // mass centre of a rod of length l hanging from a cart at X
//! let xg = cx.parse("X + l/2*sin(theta)").unwrap();
//! let yg = cx.parse("-l/2*cos(theta)").unwrap();
//! let vx = cx.time_derivative(xg);
//! let vy = cx.time_derivative(yg);
//! let v2 = cx.parse("0").unwrap();
//! let vx2 = cx.powi(vx, 2);
//! let vy2 = cx.powi(vy, 2);
//! let v2 = cx.add(&[v2, vx2, vy2]);
//! let v2 = cx.simplify(v2);
//! assert_eq!(
//!     cx.to_plain(v2),
//!     "l^2*theta_dot^2/4 + l*cos(theta)*theta_dot*X_dot + X_dot^2"
//! );
//! ```

mod collect;
mod constant;
mod context;
mod cse;
mod diff;
mod dimension;
mod eval;
mod expand;
mod linear;
mod names;
mod node;
mod order;
mod parse;
mod print;
mod rational;
mod simplify;
mod subs;
mod symbol;
mod together;
mod trig;
mod unit;

pub use constant::constant_value;
pub use context::{Budget, Context, StopReason};
pub use cse::Cse;
pub use dimension::{Dimension, DimensionError, Exponent};
pub use eval::{apply as apply_function, sign};
pub use expand::{MAX_EXPANDED_POWER, MAX_EXPANDED_TERMS};
pub use linear::{LinearForm, NotLinear};
pub use names::{
    edit_distance, latex_derivative, latex_name, latex_of_greek, suggest, unicode_name,
};
pub use node::{Func, Id, Node};
pub use parse::{
    is_function_name, number_end, parse_expression, unexpected_character, Ast, AstKind, ParseError,
    Span, FUNCTION_NAMES, MAX_EXPONENT, MAX_NESTING, MAX_NUMBER_LENGTH,
};
pub use print::Style;
pub use rational::Rational;
pub use symbol::{derivative_suffix, split_derivative_name, SymId, Symbol, SymbolKind};
pub use trig::{Eliminate, MAX_ANGLE_MULTIPLE};
pub use unit::{Scale, Unit, UnitError, UNIT_NAMES};
