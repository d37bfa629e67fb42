//! Substitution of symbols and of subexpressions.

use crate::context::Context;
use crate::node::{Id, Node};
use crate::symbol::SymId;
use rustc_hash::FxHashMap;
use smallvec::SmallVec;

impl Context {
    /// Replaces each symbol in `map` by its expression, everywhere in `e`, and
    /// rebuilds canonically.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let e = cx.parse("x^2 + y").unwrap();
    /// let x = cx.lookup("x").unwrap();
    /// let three = cx.int(3);
    /// let r = cx.substitute(e, &[(x, three)]);
    /// assert_eq!(cx.to_plain(r), "y + 9");
    /// ```
    pub fn substitute(&mut self, e: Id, map: &[(SymId, Id)]) -> Id {
        let table: FxHashMap<Id, Id> = map.iter().map(|&(s, v)| (self.sym(s), v)).collect();
        self.replace(e, &table)
    }

    /// Replaces whole subexpressions (keys of `map`, matched by id) by their values.
    pub fn replace(&mut self, e: Id, map: &FxHashMap<Id, Id>) -> Id {
        let mut memo = FxHashMap::default();
        self.replace_rec(e, map, &mut memo)
    }

    fn replace_rec(&mut self, e: Id, map: &FxHashMap<Id, Id>, memo: &mut FxHashMap<Id, Id>) -> Id {
        if let Some(&r) = map.get(&e) {
            return r;
        }
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let r = match self.node(e).clone() {
            Node::Num(_) | Node::Sym(_) | Node::Undefined => e,
            Node::Add(ts) => {
                let xs: SmallVec<[Id; 8]> =
                    ts.iter().map(|&t| self.replace_rec(t, map, memo)).collect();
                self.add(&xs)
            }
            Node::Mul(fs) => {
                let xs: SmallVec<[Id; 8]> =
                    fs.iter().map(|&f| self.replace_rec(f, map, memo)).collect();
                self.mul(&xs)
            }
            Node::Pow(b, q) => {
                let b = self.replace_rec(b, map, memo);
                self.pow(b, q)
            }
            Node::Fun(f, x) => {
                let x = self.replace_rec(x, map, memo);
                self.fun(f, x)
            }
        };
        memo.insert(e, r);
        r
    }

    /// `e` with every |x| and sgn x whose argument has a definite sign at the
    /// given values replaced by ±x and ±1 (arguments that evaluate to nearly 0,
    /// or not at all, are kept): the form of `e` on the branch those values lie on.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let e = cx.parse("sqrt(cos(a)^2) + sign(b)").unwrap();
    /// let (a, b) = (cx.lookup("a").unwrap(), cx.lookup("b").unwrap());
    /// let r = cx.with_signs_at(e, &|s| if s == a { Some(0.3) } else if s == b { Some(-2.0) } else { None });
    /// assert_eq!(cx.to_plain(r), "cos(a) - 1");
    /// ```
    pub fn with_signs_at(&mut self, e: Id, value: &dyn Fn(SymId) -> Option<f64>) -> Id {
        let mut e = e;
        // an outer |…| may hide an inner one: a few rounds settle nested ones
        for _ in 0..4 {
            let mut table: FxHashMap<Id, Id> = FxHashMap::default();
            let mut stack = vec![e];
            let mut seen = rustc_hash::FxHashSet::default();
            while let Some(x) = stack.pop() {
                if !seen.insert(x) {
                    continue;
                }
                if let Node::Fun(f @ (crate::Func::Abs | crate::Func::Sign), arg) = *self.node(x) {
                    let v = self.eval(arg, &|s| value(s));
                    if v.is_finite() && v.abs() > 1e-9 {
                        let plus = v > 0.0;
                        let r = match (f, plus) {
                            (crate::Func::Abs, true) => arg,
                            (crate::Func::Abs, false) => self.neg(arg),
                            (_, true) => self.one(),
                            (_, false) => self.int(-1),
                        };
                        table.insert(x, r);
                        continue;
                    }
                }
                stack.extend(self.children(x));
            }
            if table.is_empty() {
                break;
            }
            e = self.replace(e, &table);
        }
        e
    }

    /// The symbols occurring in `e`, sorted by id.
    pub fn free_symbols(&self, e: Id) -> Vec<SymId> {
        let mut seen = rustc_hash::FxHashSet::default();
        let mut out = Vec::new();
        let mut stack = vec![e];
        while let Some(x) = stack.pop() {
            if !seen.insert(x) {
                continue;
            }
            if let Node::Sym(s) = self.node(x) {
                out.push(*s);
            }
            stack.extend(self.children(x));
        }
        out.sort();
        out.dedup();
        out
    }

    /// Does `s` occur in `e`?
    pub fn depends_on(&self, e: Id, s: SymId) -> bool {
        self.free_symbols(e).binary_search(&s).is_ok()
    }
}
