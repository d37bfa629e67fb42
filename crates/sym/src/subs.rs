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
