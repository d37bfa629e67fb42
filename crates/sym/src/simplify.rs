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

    /// Does `e` simplify to 0? Sums of fractions are brought over a common
    /// denominator first, so `a/(m + M) - a/(2*m + 2*M)*2` is recognised as 0.
    pub fn is_zero(&mut self, e: Id) -> bool {
        let s = self.simplify(e);
        if matches!(self.node(s), Node::Num(q) if q.is_zero()) {
            return true;
        }
        let (n, _) = self.together(s);
        matches!(self.node(n), Node::Num(q) if q.is_zero())
    }

    /// Are `a` and `b` equal after simplification?
    pub fn equivalent(&mut self, a: Id, b: Id) -> bool {
        let d = self.sub(a, b);
        self.is_zero(d)
    }

    /// The form to show a reader: simplified, with whichever of sin² or cos² elimination
    /// gives the smaller expression, and products of sines and cosines of two angles
    /// recombined into sin/cos of their sum or difference where both terms are present;
    /// sums of fractions over one common denominator. Deterministic; equal in value to `e`.
    pub fn display_form(&mut self, e: Id) -> Id {
        let (n, d) = self.together(e);
        // one choice of sin² or cos² elimination for numerator and denominator alike
        let forms: Vec<(Id, Id)> = [Eliminate::Sin, Eliminate::Cos]
            .into_iter()
            // the denominator stays a product of its (already simplified) factors:
            // expanding it would hide them from the common-denominator zero test
            .map(|w| (self.reduced(n, w), d))
            .collect();
        let size = |cx: &Self, (a, b): (Id, Id)| cx.tree_size(a) + cx.tree_size(b);
        let (n, d) = if size(self, forms[1]) < size(self, forms[0]) {
            forms[1]
        } else {
            forms[0]
        };
        let n = self.combine_trig(n);
        let d = self.combine_trig(d);
        self.div(n, d)
    }

    fn reduced(&mut self, e: Id, which: Eliminate) -> Id {
        let t = self.expand_trig(e);
        let x = self.expand(t);
        self.reduce_trig(x, which)
    }

    /// Number of nodes of `e` counted as a tree (shared subexpressions counted each
    /// time), saturating; linear in the size of the DAG.
    pub fn tree_size(&self, e: Id) -> usize {
        let mut sizes: rustc_hash::FxHashMap<Id, usize> = rustc_hash::FxHashMap::default();
        let mut stack = vec![(e, false)];
        while let Some((x, children_done)) = stack.pop() {
            if sizes.contains_key(&x) {
                continue;
            }
            let children = self.children(x);
            if children_done {
                let s = children
                    .iter()
                    .fold(1usize, |acc, c| acc.saturating_add(sizes[c]));
                sizes.insert(x, s);
            } else {
                stack.push((x, true));
                stack.extend(children.iter().map(|&c| (c, false)));
            }
        }
        sizes[&e]
    }
}
