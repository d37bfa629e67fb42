//! Numeric evaluation (for tests and cross-checks; the simulator compiles instead).

use crate::context::Context;
use crate::node::{Func, Id, Node};
use crate::symbol::{SymId, SymbolKind};
use rustc_hash::FxHashMap;

/// Sign function with sgn(0) = 0 (f64::signum gives ±1 at ±0).
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else if x.is_nan() {
        x
    } else {
        0.0
    }
}

/// The f64 value of a function of one argument.
pub fn apply(f: Func, x: f64) -> f64 {
    match f {
        Func::Sin => x.sin(),
        Func::Cos => x.cos(),
        Func::Tan => x.tan(),
        Func::Exp => x.exp(),
        Func::Ln => x.ln(),
        Func::Abs => x.abs(),
        Func::Sign => sign(x),
    }
}

impl Context {
    /// Evaluates `e` in f64; `value` gives each symbol's value (`None` → NaN).
    /// Constants such as `pi` need no value.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let e = cx.parse("x^2/2 + cos(pi)").unwrap();
    /// let v = cx.eval(e, &|_| Some(3.0));
    /// assert_eq!(v, 3.5);
    /// ```
    pub fn eval(&self, e: Id, value: &dyn Fn(SymId) -> Option<f64>) -> f64 {
        let mut memo = FxHashMap::default();
        self.eval_rec(e, value, &mut memo)
    }

    fn eval_rec(
        &self,
        e: Id,
        value: &dyn Fn(SymId) -> Option<f64>,
        memo: &mut FxHashMap<Id, f64>,
    ) -> f64 {
        if let Some(&v) = memo.get(&e) {
            return v;
        }
        let v = match self.node(e) {
            Node::Num(q) => q.to_f64(),
            Node::Sym(s) => match self.symbol(*s).kind {
                SymbolKind::Constant(c) => c,
                _ => value(*s).unwrap_or(f64::NAN),
            },
            Node::Add(ts) => ts.iter().map(|&t| self.eval_rec(t, value, memo)).sum(),
            Node::Mul(fs) => fs.iter().map(|&f| self.eval_rec(f, value, memo)).product(),
            Node::Pow(b, q) => {
                let b = self.eval_rec(*b, value, memo);
                match q.to_i64().and_then(|k| i32::try_from(k).ok()) {
                    Some(k) => b.powi(k),
                    None if *q == crate::Rational::new(1, 2) => b.sqrt(),
                    None => b.powf(q.to_f64()),
                }
            }
            Node::Fun(f, x) => apply(*f, self.eval_rec(*x, value, memo)),
            Node::Undefined => f64::NAN,
        };
        memo.insert(e, v);
        v
    }

    /// Evaluates with values given by symbol name.
    pub fn eval_named(&self, e: Id, values: &[(&str, f64)]) -> f64 {
        let map: FxHashMap<SymId, f64> = values
            .iter()
            .filter_map(|&(n, v)| Some((self.lookup(n)?, v)))
            .collect();
        self.eval(e, &|s| map.get(&s).copied())
    }
}
