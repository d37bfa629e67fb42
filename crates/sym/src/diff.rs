//! Partial derivatives and the total time derivative.

use crate::context::Context;
use crate::node::{Func, Id, Node};
use crate::rational::Rational;
use crate::symbol::{SymId, SymbolKind};
use smallvec::SmallVec;

impl Context {
    /// ∂e/∂s, treating every other symbol (velocities included) as independent. Memoized.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let e = cx.parse("a*x^3 + sin(x)").unwrap();
    /// let x = cx.lookup("x").unwrap();
    /// let d = cx.diff(e, x);
    /// assert_eq!(cx.to_plain(d), "3*a*x^2 + cos(x)");
    /// ```
    pub fn diff(&mut self, e: Id, s: SymId) -> Id {
        if let Some(&r) = self.caches.diff.get(&(e, s)) {
            return r;
        }
        let r = self.derivative_by(
            e,
            &mut |cx, leaf| match cx.node(leaf) {
                Node::Sym(x) if *x == s => cx.one(),
                _ => cx.zero(),
            },
            &mut |cx, x| cx.diff(x, s),
        );
        self.caches.diff.insert((e, s), r);
        r
    }

    /// d/dt e by the chain rule: coordinates and inputs are functions of time whose
    /// derivatives are their `_dot` symbols (and so on up), `dt/dt = 1`, parameters
    /// are constant. Memoized.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// cx.coordinate("X");
    /// cx.coordinate("theta");
    /// let e = cx.parse("X + l/2*sin(theta)").unwrap();
    /// let v = cx.time_derivative(e);
    /// assert_eq!(cx.to_plain(v), "l*cos(theta)*theta_dot/2 + X_dot");
    /// ```
    pub fn time_derivative(&mut self, e: Id) -> Id {
        if let Some(&r) = self.caches.time_derivative.get(&e) {
            return r;
        }
        let r = self.derivative_by(
            e,
            &mut |cx, leaf| {
                let Node::Sym(x) = *cx.node(leaf) else {
                    return cx.zero();
                };
                if matches!(cx.symbol(x).kind, SymbolKind::Time) {
                    return cx.one();
                }
                match cx.derivative_symbol_of(x) {
                    Some(d) => cx.sym(d),
                    None => cx.zero(),
                }
            },
            &mut |cx, x| cx.time_derivative(x),
        );
        self.caches.time_derivative.insert(e, r);
        r
    }

    /// The differentiation rules, shared by ∂/∂s and d/dt: `leaf` gives the derivative
    /// of a number or symbol, `rec` differentiates a subexpression (through its memo).
    fn derivative_by(
        &mut self,
        e: Id,
        leaf: &mut dyn FnMut(&mut Context, Id) -> Id,
        rec: &mut dyn FnMut(&mut Context, Id) -> Id,
    ) -> Id {
        match self.node(e).clone() {
            Node::Num(_) | Node::Sym(_) => leaf(self, e),
            Node::Undefined => e,
            Node::Add(ts) => {
                let ds: SmallVec<[Id; 8]> = ts.iter().map(|&t| rec(self, t)).collect();
                self.add(&ds)
            }
            Node::Mul(fs) => {
                let mut terms: SmallVec<[Id; 8]> = SmallVec::new();
                for i in 0..fs.len() {
                    let d = rec(self, fs[i]);
                    if matches!(self.node(d), Node::Num(q) if q.is_zero()) {
                        continue;
                    }
                    let mut prod: SmallVec<[Id; 8]> = SmallVec::new();
                    prod.extend(
                        fs.iter()
                            .enumerate()
                            .filter(|&(j, _)| j != i)
                            .map(|(_, &f)| f),
                    );
                    prod.push(d);
                    terms.push(self.mul(&prod));
                }
                self.add(&terms)
            }
            Node::Pow(b, q) => {
                let db = rec(self, b);
                if matches!(self.node(db), Node::Num(z) if z.is_zero()) {
                    return db;
                }
                let p = self.pow(b, q.sub(&Rational::ONE));
                let c = self.num(q);
                self.mul(&[c, p, db])
            }
            Node::Fun(f, x) => {
                let dx = rec(self, x);
                if matches!(self.node(dx), Node::Num(z) if z.is_zero()) {
                    return dx;
                }
                let outer = match f {
                    Func::Sin => self.cos(x),
                    Func::Cos => {
                        let s = self.sin(x);
                        self.neg(s)
                    }
                    Func::Tan => {
                        let t = self.fun(Func::Tan, x);
                        let t2 = self.powi(t, 2);
                        let one = self.one();
                        self.add2(one, t2)
                    }
                    Func::Exp => e,
                    Func::Ln => self.powi(x, -1),
                    Func::Abs => self.fun(Func::Sign, x),
                    // sign is piecewise constant: its derivative vanishes wherever it exists
                    Func::Sign => self.zero(),
                };
                self.mul2(outer, dx)
            }
        }
    }
}
