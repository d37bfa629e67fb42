//! Distribution of products over sums and of positive integer powers of sums.

use crate::context::Context;
use crate::node::{Id, Node};
use smallvec::SmallVec;

/// Largest positive integer power of a sum that [`Context::expand`] multiplies out;
/// larger powers stay as they are (a guard against accidental blow-up).
pub const MAX_EXPANDED_POWER: i64 = 64;

/// Most terms a power of a sum `(a + b + …)^n` with `n ≥ 3` may expand into; larger
/// powers stay as powers. Squares always expand (kinetic energies are squares of
/// long sums), so the canonical form of mechanics is unchanged; a potential such
/// as `(1 + x + y + sin(x) + cos(y))^20` (10 626 terms) is differentiated as a
/// power instead of being multiplied out.
pub const MAX_EXPANDED_TERMS: u64 = 2000;

/// The number of monomials of `(t₁ + … + t_k)^n` before like terms merge,
/// C(n + k − 1, k − 1), saturating.
fn multinomial_terms(n: u64, k: u64) -> u64 {
    let mut c: u64 = 1;
    for i in 1..k {
        // c = C(n + i, i), built up exactly: C(n+i, i) = C(n+i-1, i-1)·(n+i)/i
        c = match c.checked_mul(n + i) {
            Some(v) => v / i,
            None => return u64::MAX,
        };
    }
    c
}

impl Context {
    /// Fully expanded form: products distributed over sums, `(a + b)^n` multiplied
    /// out for positive integer `n`. Arguments of functions and bases of other
    /// powers are expanded inside. Memoized.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let e = cx.parse("(a + b)^2 - a*(a + 2*b)").unwrap();
    /// let x = cx.expand(e);
    /// assert_eq!(cx.to_plain(x), "b^2");
    /// ```
    pub fn expand(&mut self, e: Id) -> Id {
        if let Some(&r) = self.caches.expand.get(&e) {
            return r;
        }
        let r = match self.node(e).clone() {
            Node::Num(_) | Node::Sym(_) | Node::Undefined => e,
            Node::Add(ts) => {
                let xs: SmallVec<[Id; 8]> = ts.iter().map(|&t| self.expand(t)).collect();
                self.add(&xs)
            }
            Node::Mul(fs) => {
                let xs: SmallVec<[Id; 8]> = fs.iter().map(|&f| self.expand(f)).collect();
                self.distribute(&xs)
            }
            Node::Pow(b, q) => {
                let b = self.expand(b);
                let terms = match self.node(b) {
                    Node::Add(ts) => ts.len() as u64,
                    _ => 0,
                };
                let small =
                    |n: i64| n == 2 || multinomial_terms(n as u64, terms) <= MAX_EXPANDED_TERMS;
                match (self.node(b), q.to_i64()) {
                    (Node::Add(_), Some(n))
                        if (2..=MAX_EXPANDED_POWER).contains(&n) && small(n) =>
                    {
                        let xs: SmallVec<[Id; 8]> = std::iter::repeat_n(b, n as usize).collect();
                        self.distribute(&xs)
                    }
                    // s^(7/2) = s^3 · s^(1/2): the integer part is multiplied out, so
                    // that s·√s and s^(3/2) expand alike
                    (Node::Add(_), None) if q.abs() > crate::Rational::ONE && !q.is_negative() => {
                        let (p, r) = q.numer_denom();
                        let whole = num_integer::Integer::div_floor(&p, &r);
                        let whole = crate::Rational::from_bigs(whole, 1.into());
                        let frac = q.sub(&whole);
                        let w = self.pow(b, whole);
                        let w = self.expand(w);
                        let f = self.pow(b, frac);
                        self.distribute(&[w, f])
                    }
                    _ => {
                        let p = self.pow(b, q);
                        // the power may have split into a product of sums
                        if matches!(self.node(p), Node::Mul(_)) && p != e {
                            self.expand(p)
                        } else {
                            p
                        }
                    }
                }
            }
            Node::Fun(f, x) => {
                let x = self.expand(x);
                self.fun(f, x)
            }
        };
        self.caches.expand.insert(e, r);
        self.caches.expand.insert(r, r);
        r
    }

    /// A product of expanded factors can still hold a sum when powers merged
    /// (`sqrt(s)*sqrt(s) = s`): expand such a product once more.
    fn reexpand(&mut self, t: Id) -> Id {
        let has_sum = match self.node(t) {
            Node::Add(_) => true,
            Node::Mul(fs) => fs.iter().any(|&f| matches!(self.node(f), Node::Add(_))),
            _ => false,
        };
        if has_sum {
            self.expand(t)
        } else {
            t
        }
    }

    /// Product of already expanded factors, distributed over the sums among them.
    fn distribute(&mut self, factors: &[Id]) -> Id {
        let mut plain: SmallVec<[Id; 8]> = SmallVec::new();
        let mut sums: SmallVec<[Id; 4]> = SmallVec::new();
        for &f in factors {
            if matches!(self.node(f), Node::Add(_)) {
                sums.push(f);
            } else {
                plain.push(f);
            }
        }
        let head = self.mul(&plain);
        let head = self.reexpand(head);
        let mut terms: Vec<Id> = vec![head];
        for s in sums {
            let Node::Add(ts) = self.node(s).clone() else {
                unreachable!("filtered to sums above")
            };
            let mut next = Vec::with_capacity(terms.len() * ts.len());
            for &a in &terms {
                for &b in ts.iter() {
                    let p = self.mul2(a, b);
                    next.push(self.reexpand(p));
                }
            }
            // merge like terms as we go so intermediate lists stay small
            let merged = self.add(&next);
            terms = match self.node(merged) {
                Node::Add(ts) => ts.to_vec(),
                _ => vec![merged],
            };
        }
        self.add(&terms)
    }
}
