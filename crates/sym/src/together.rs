//! Sums of fractions over a common denominator, with the monomial content of
//! numerator and denominator cancelled. Not a full rational-function
//! normalization (no polynomial GCD), but it turns the output of Cramer's rule
//! into one readable fraction.

use crate::context::Context;
use crate::node::{Id, Node};
use crate::rational::Rational;
use num_integer::Integer;
use rustc_hash::FxHashMap;

impl Context {
    /// Numerator and denominator factors (with positive exponents) of a term.
    fn split_fraction(&mut self, t: Id) -> (Id, Vec<(Id, Rational)>) {
        let factors: Vec<Id> = match self.node(t) {
            Node::Mul(fs) => fs.to_vec(),
            _ => vec![t],
        };
        let mut num = Vec::new();
        let mut den = Vec::new();
        for f in factors {
            match self.node(f).clone() {
                // s^(-1/2) = s^(1/2) / s: a fractional denominator becomes an integer
                // power of its base, the remainder goes to the numerator
                Node::Pow(b, e) if e.is_negative() && !e.is_integer() => {
                    let a = e.neg();
                    let (p, q) = a.numer_denom();
                    let k = Rational::from_bigs(num_integer::Integer::div_ceil(&p, &q), 1.into());
                    num.push(self.pow(b, k.sub(&a)));
                    let g = self.pow(b, k.neg());
                    let (n2, mut d2) = self.split_fraction(g);
                    num.push(n2);
                    den.append(&mut d2);
                }
                Node::Pow(b, e) if e.is_negative() && e.is_integer() => {
                    // a fraction inside a denominator: 1/(n/d)^k = d^k/n^k
                    let (b, inner_den) = if matches!(self.node(b), Node::Add(_)) {
                        self.together(b)
                    } else {
                        (b, self.one())
                    };
                    num.push(self.pow(inner_den, e.neg()));
                    // 1/(4x + 4y)^k = 4^-k / (x + y)^k: primitive denominators match up
                    let (c, p) = if matches!(self.node(b), Node::Add(_)) {
                        self.content(b)
                    } else {
                        (self.one(), b)
                    };
                    num.push(self.pow(c, e.clone()));
                    den.push((p, e.neg()));
                }
                _ => num.push(f),
            }
        }
        (self.mul(&num), den)
    }

    /// `e` as a single fraction `N/D` over the least common multiple of its terms'
    /// denominators, with common numeric and monomial factors of N and D
    /// cancelled. Returns (N, D), both simplified; D = 1 when `e` has no fractions.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let e = cx.parse("a/(2*(x + y)) + b/(4*x + 4*y)").unwrap();
    /// let (n, d) = cx.together(e);
    /// assert_eq!(cx.to_plain(n), "2*a + b");
    /// assert_eq!(cx.to_plain(d), "4*x + 4*y"); // content 4 kept with the denominator
    /// ```
    pub fn together(&mut self, e: Id) -> (Id, Id) {
        let s = self.simplify(e);
        let terms: Vec<Id> = match self.node(s) {
            Node::Add(ts) => ts.to_vec(),
            _ => vec![s],
        };
        let parts: Vec<(Id, Vec<(Id, Rational)>)> =
            terms.iter().map(|&t| self.split_fraction(t)).collect();
        if parts.iter().all(|(_, d)| d.is_empty()) {
            let one = self.one();
            return (s, one);
        }
        // least common multiple of the denominators, by base
        let mut lcm: Vec<(Id, Rational)> = Vec::new();
        for (_, den) in &parts {
            for (b, k) in den {
                match lcm.iter_mut().find(|(x, _)| x == b) {
                    Some((_, m)) if *m < *k => *m = k.clone(),
                    Some(_) => {}
                    None => lcm.push((*b, k.clone())),
                }
            }
        }
        let mut numerators = Vec::with_capacity(parts.len());
        for (n, den) in &parts {
            let mut fs = vec![*n];
            for (b, k) in &lcm {
                let have = den
                    .iter()
                    .find(|(x, _)| x == b)
                    .map_or(Rational::ZERO, |(_, e)| e.clone());
                let missing = k.sub(&have);
                fs.push(self.pow(*b, missing));
            }
            numerators.push(self.mul(&fs));
        }
        let n = self.add(&numerators);
        let n = self.simplify(n);
        if matches!(self.node(n), Node::Num(q) if q.is_zero()) {
            let one = self.one();
            return (n, one);
        }
        let dfs: Vec<Id> = lcm.iter().map(|(b, k)| self.pow(*b, k.clone())).collect();
        let d = self.mul(&dfs);
        let d = self.simplify(d);
        let (cn, pn) = self.content(n);
        let (cd, pd) = self.content(d);
        // cancel the common part of the two contents
        let common = self.common_factor(cn, cd);
        let cn = self.div(cn, common);
        let cd = self.div(cd, common);
        if pn == pd {
            return (cn, cd);
        }
        let n = self.mul2(cn, pn);
        let d = self.mul2(cd, pd);
        let n = self.expand(n);
        let d = self.expand(d);
        // a positive leading sign in the denominator
        if self.has_negative_sign(d) {
            let (nn, nd) = (self.neg(n), self.neg(d));
            return (self.expand(nn), self.expand(nd));
        }
        (n, d)
    }

    /// Content and primitive part of a sum: the largest monomial (rational
    /// coefficient times powers of atoms) dividing every term, and the quotient.
    pub fn content(&mut self, e: Id) -> (Id, Id) {
        if matches!(self.node(e), Node::Num(q) if q.is_zero()) {
            return (self.one(), e);
        }
        let terms: Vec<Id> = match self.node(e) {
            Node::Add(ts) => ts.to_vec(),
            _ => vec![e],
        };
        let mut g: Option<(num_bigint::BigInt, num_bigint::BigInt)> = None;
        let mut bases: Option<FxHashMap<Id, Rational>> = None;
        for &t in &terms {
            let (c, mono) = self.split_coefficient(t);
            let (p, q) = c.numer_denom();
            g = Some(match g {
                None => (num_traits::Signed::abs(&p), q),
                Some((gp, gq)) => (gp.gcd(&p), gq.lcm(&q)),
            });
            let fs: Vec<Id> = match self.node(mono) {
                Node::Mul(fs) => fs.to_vec(),
                Node::Num(_) => vec![],
                _ => vec![mono],
            };
            let here: FxHashMap<Id, Rational> = fs
                .iter()
                .map(|&f| self.base_exp(f))
                .filter(|(_, k)| !k.is_negative())
                .collect();
            bases = Some(match bases {
                None => here,
                Some(prev) => prev
                    .into_iter()
                    .filter_map(|(b, k)| {
                        here.get(&b)
                            .map(|k2| (b, if *k2 < k { k2.clone() } else { k }))
                    })
                    .collect(),
            });
        }
        let (gp, gq) = g.unwrap_or((1.into(), 1.into()));
        let mut sign_negative = false;
        if terms.len() == 1 {
            sign_negative = self.has_negative_sign(terms[0]);
        }
        let coeff = crate::rational::Rational::from_bigs(if sign_negative { -gp } else { gp }, gq);
        let mut fs = vec![self.num(coeff)];
        let mut bases: Vec<(Id, Rational)> = bases.unwrap_or_default().into_iter().collect();
        bases.sort_by(|a, b| self.cmp_base(a.0, b.0));
        for (b, k) in bases {
            fs.push(self.pow(b, k));
        }
        let c = self.mul(&fs);
        let p = self.div(e, c);
        let p = self.expand(p);
        (c, p)
    }

    /// The common monomial factor of two monomials.
    fn common_factor(&mut self, a: Id, b: Id) -> Id {
        let s = self.add2(a, b);
        if matches!(self.node(s), Node::Add(_)) {
            self.content(s).0
        } else {
            // a and b are like monomials that merged: a = c1·m, b = c2·m
            let (_, m) = self.split_coefficient(a);
            let (ca, _) = self.split_coefficient(a);
            let (cb, _) = self.split_coefficient(b);
            let (pa, qa) = ca.numer_denom();
            let (pb, qb) = cb.numer_denom();
            let c = Rational::from_bigs(pa.gcd(&pb), qa.lcm(&qb));
            let c = self.num(c);
            self.mul2(c, m)
        }
    }
}
