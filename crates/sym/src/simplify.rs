//! The canonical simplifier and the display form built on it.

use crate::context::Context;
use crate::node::{Id, Node};
use crate::trig::Eliminate;

impl Context {
    /// Canonical simplified form: trigonometric functions of sums expanded to single
    /// angles, products expanded, like terms collected and sin²φ reduced with
    /// sin²φ + cos²φ = 1. Two expressions that are equal as trigonometric
    /// polynomials (with rational coefficients in the other atoms) simplify to the
    /// same id.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let e = cx.parse("(l/2*sin(theta))^2 + (l/2*cos(theta))^2").unwrap();
    /// let s = cx.simplify(e);
    /// assert_eq!(cx.to_plain(s), "l^2/4");
    /// ```
    pub fn simplify(&mut self, e: Id) -> Id {
        let t = self.expand_trig(e);
        let x = self.expand(t);
        self.reduce_trig(x, Eliminate::Sin)
    }

    /// Does `e` simplify to 0?
    pub fn is_zero(&mut self, e: Id) -> bool {
        let s = self.simplify(e);
        matches!(self.node(s), Node::Num(q) if q.is_zero())
    }

    /// Are `a` and `b` equal after simplification?
    pub fn equivalent(&mut self, a: Id, b: Id) -> bool {
        let d = self.sub(a, b);
        self.is_zero(d)
    }

    /// The form to show a reader: simplified, with whichever of sin² or cos² elimination
    /// gives the smaller expression, and products of sines and cosines of two angles
    /// recombined into sin/cos of their sum or difference where both terms are present.
    /// Deterministic; equal in value to `e`.
    pub fn display_form(&mut self, e: Id) -> Id {
        let t = self.expand_trig(e);
        let x = self.expand(t);
        let by_sin = self.reduce_trig(x, Eliminate::Sin);
        let by_cos = self.reduce_trig(x, Eliminate::Cos);
        let pick = if self.tree_size(by_cos) < self.tree_size(by_sin) {
            by_cos
        } else {
            by_sin
        };
        self.combine_trig(pick)
    }

    /// Number of nodes of `e` counted as a tree (shared subexpressions counted each time).
    pub fn tree_size(&self, e: Id) -> usize {
        1 + self
            .children(e)
            .iter()
            .map(|&c| self.tree_size(c))
            .sum::<usize>()
    }
}
