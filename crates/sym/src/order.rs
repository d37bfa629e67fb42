//! The canonical order of expressions.
//!
//! It depends only on content — symbol names and kinds, numbers, structure —
//! never on ids or hashes, so the same input prints byte-identically whatever
//! order it was built in. Within a product: parameters (by name), time,
//! coordinates, inputs, functions, then velocities and accelerations; sums are
//! ordered lexicographically by their factor lists, higher powers first.

use crate::context::Context;
use crate::node::{Id, Node};
use crate::rational::Rational;
use std::cmp::Ordering;

impl Context {
    fn rank(&self, e: Id) -> u8 {
        match self.node(e) {
            Node::Num(_) => 0,
            Node::Sym(s) => self.symbol(*s).rank(),
            Node::Fun(..) => 5,
            Node::Pow(..) | Node::Mul(_) => 30,
            Node::Add(_) => 40,
            Node::Undefined => 50,
        }
    }

    /// Base and exponent of a factor (`x^3` → (x, 3), `x` → (x, 1)).
    pub(crate) fn base_exp(&self, f: Id) -> (Id, Rational) {
        match self.node(f) {
            Node::Pow(b, e) => (*b, e.clone()),
            _ => (f, Rational::ONE),
        }
    }

    /// The coefficient-free factors of a term, and its coefficient.
    fn factor_list<'a>(&'a self, e: &'a Id) -> (&'a [Id], Option<&'a Rational>) {
        match self.node(*e) {
            Node::Num(q) => (&[], Some(q)),
            Node::Mul(fs) => match self.node(fs[0]) {
                Node::Num(q) => (&fs[1..], Some(q)),
                _ => (&fs[..], None),
            },
            _ => (std::slice::from_ref(e), None),
        }
    }

    /// Order of the coefficient-free parts of two terms (the coefficients ignored).
    pub(crate) fn cmp_monomial(&self, a: Id, b: Id) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let (fa, _) = self.factor_list(&a);
        let (fb, _) = self.factor_list(&b);
        self.cmp_factors(fa, fb)
    }

    /// Do two terms differ at most in their numeric coefficient?
    pub(crate) fn same_monomial(&self, a: Id, b: Id) -> bool {
        a == b || self.factor_list(&a).0 == self.factor_list(&b).0
    }

    /// The numeric coefficient of a term.
    pub(crate) fn coefficient_of(&self, e: Id) -> Rational {
        self.factor_list(&e).1.cloned().unwrap_or(Rational::ONE)
    }

    fn cmp_factors(&self, fa: &[Id], fb: &[Id]) -> Ordering {
        for (&x, &y) in fa.iter().zip(fb.iter()) {
            if x == y {
                continue;
            }
            let (bx, ex) = self.base_exp(x);
            let (by, ey) = self.base_exp(y);
            let o = self.cmp_base(bx, by).then_with(|| ey.cmp(&ex));
            if o != Ordering::Equal {
                return o;
            }
        }
        fa.len().cmp(&fb.len())
    }

    /// Total order on terms, used to sort sums: by factors, then coefficient.
    pub fn cmp_expr(&self, a: Id, b: Id) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let (fa, ca) = self.factor_list(&a);
        let (fb, cb) = self.factor_list(&b);
        let one = Rational::ONE;
        self.cmp_factors(fa, fb)
            .then_with(|| ca.unwrap_or(&one).cmp(cb.unwrap_or(&one)))
    }

    /// Total order on the bases of factors, used to sort products.
    pub fn cmp_base(&self, a: Id, b: Id) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let o = self.rank(a).cmp(&self.rank(b));
        if o != Ordering::Equal {
            return o;
        }
        match (self.node(a), self.node(b)) {
            (Node::Num(x), Node::Num(y)) => x.cmp(y),
            (Node::Sym(x), Node::Sym(y)) => {
                let (nx, ny) = (&self.symbol(*x).name, &self.symbol(*y).name);
                let lower = |s: &'_ String| {
                    s.bytes()
                        .map(|c| c.to_ascii_lowercase())
                        .collect::<smallvec::SmallVec<[u8; 16]>>()
                };
                // case-insensitive first, lower case before upper: (m + M)
                lower(nx).cmp(&lower(ny)).then_with(|| ny.cmp(nx))
            }
            (Node::Fun(f, x), Node::Fun(g, y)) => f.cmp(g).then_with(|| self.cmp_expr(*x, *y)),
            (Node::Add(xs), Node::Add(ys)) => {
                for (&x, &y) in xs.iter().zip(ys.iter()) {
                    let o = self.cmp_expr(x, y);
                    if o != Ordering::Equal {
                        return o;
                    }
                }
                xs.len().cmp(&ys.len())
            }
            (Node::Pow(..) | Node::Mul(_), Node::Pow(..) | Node::Mul(_)) => self.cmp_expr(a, b),
            _ => Ordering::Equal,
        }
    }
}
