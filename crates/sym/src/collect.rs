//! Gathering like terms for display: `m·Ẍ + M·Ẍ` → `(M + m)·Ẍ`, as a textbook
//! writes it. The canonical form keeps sums expanded; this is only for readers.

use crate::context::Context;
use crate::node::{Id, Node, TAG_ADD, TAG_MUL};
use crate::rational::Rational;
use crate::symbol::SymbolKind;
use rustc_hash::FxHashMap;

impl Context {
    /// `e` with the terms of every sum that share their non-constant factors (those
    /// with coordinates, rates, accelerations, inputs or t) gathered over one sum of
    /// their constant factors; a sign or a fraction the gathered constants all share
    /// is written outside the sum.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// cx.coordinate("X");
    /// let e = cx.parse("m*X_ddot + M*X_ddot + k*X").unwrap();
    /// let c = cx.collect_like(e);
    /// assert_eq!(cx.to_plain(c), "k*X + (m + M)*X_ddot");
    /// let e = cx.parse("-m*X_ddot - M*X_ddot").unwrap();
    /// let c = cx.collect_like(e);
    /// assert_eq!(cx.to_plain(c), "-(m + M)*X_ddot");
    /// let e = cx.parse("m*X_dot^2/2 + M*X_dot^2/2").unwrap();
    /// let c = cx.collect_like(e);
    /// assert_eq!(cx.to_plain(c), "(m + M)*X_dot^2/2");
    /// ```
    pub fn collect_like(&mut self, e: Id) -> Id {
        let mut memo = FxHashMap::default();
        self.collect_in(e, &mut memo)
    }

    fn collect_in(&mut self, e: Id, memo: &mut FxHashMap<Id, Id>) -> Id {
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let r = match self.node(e).clone() {
            Node::Add(ts) => {
                let ts: Vec<Id> = ts.iter().map(|&t| self.collect_in(t, memo)).collect();
                self.gather(&ts)
            }
            Node::Mul(fs) => {
                let fs: Vec<Id> = fs.iter().map(|&f| self.collect_in(f, memo)).collect();
                self.mul(&fs)
            }
            Node::Pow(b, q) => {
                let b = self.collect_in(b, memo);
                self.pow(b, q)
            }
            Node::Fun(f, x) => {
                let x = self.collect_in(x, memo);
                self.fun(f, x)
            }
            _ => e,
        };
        memo.insert(e, r);
        r
    }

    /// The terms `ts` summed, those with the same non-constant part gathered.
    fn gather(&mut self, ts: &[Id]) -> Id {
        let one = self.one();
        let mut groups: Vec<(Id, Vec<Id>)> = Vec::new();
        let mut index: FxHashMap<Id, usize> = FxHashMap::default();
        for &t in ts {
            let (constant, varying) = self.split_constant(t);
            match index.get(&varying) {
                Some(&k) if varying != one => groups[k].1.push(constant),
                _ => {
                    index.insert(varying, groups.len());
                    groups.push((varying, vec![constant]));
                }
            }
        }
        if groups.iter().all(|(_, constants)| constants.len() == 1) {
            return self.add(ts);
        }
        let terms: Vec<Id> = groups
            .into_iter()
            .map(|(varying, constants)| {
                if constants.len() == 1 {
                    return self.mul(&[constants[0], varying]);
                }
                // a sign or a fraction all the constants share goes outside:
                // m·Ẋ²/2 + M·Ẋ²/2 → (m + M)·Ẋ²/2, −m·Ẍ − M·Ẍ → −(m + M)·Ẍ
                let coefficients: Vec<Rational> =
                    constants.iter().map(|&c| self.coefficient_of(c)).collect();
                let magnitude = coefficients[0].abs();
                let mut common = if coefficients.iter().all(|q| q.abs() == magnitude) {
                    magnitude
                } else {
                    Rational::ONE
                };
                if coefficients.iter().all(Rational::is_negative) {
                    common = common.neg();
                }
                let inverse = common.recip().unwrap_or(Rational::ONE);
                let inverse = self.num(inverse);
                let scaled: Vec<Id> = constants.iter().map(|&c| self.mul(&[inverse, c])).collect();
                let sum = self.add(&scaled);
                let common = (!common.is_one()).then(|| self.num(common));
                self.sum_times(common, sum, varying)
            })
            .collect();
        // built as they are: the canonical sum would spread the gathered products again
        match terms.len() {
            1 => terms[0],
            _ => self.intern_seq(TAG_ADD, &terms),
        }
    }

    /// `sign · sum · varying` with the sum written first, as it is read:
    /// `(M + m)·Ẍ` (the canonical product would put it last and a sum would merge it).
    fn sum_times(&mut self, sign: Option<Id>, sum: Id, varying: Id) -> Id {
        if !matches!(self.node(sum), Node::Add(_)) {
            let mut fs: Vec<Id> = sign.into_iter().collect();
            fs.extend([sum, varying]);
            return self.mul(&fs);
        }
        let mut fs: Vec<Id> = sign.into_iter().collect();
        fs.push(sum);
        match self.node(varying) {
            Node::Mul(v) => fs.extend(v.iter().copied()),
            _ => fs.push(varying),
        }
        self.intern_seq(TAG_MUL, &fs)
    }

    /// A term as (constant factors, other factors).
    fn split_constant(&mut self, t: Id) -> (Id, Id) {
        let factors: Vec<Id> = match self.node(t) {
            Node::Mul(fs) => fs.to_vec(),
            _ => vec![t],
        };
        let (constant, varying): (Vec<Id>, Vec<Id>) =
            factors.into_iter().partition(|&f| self.is_constant(f));
        (self.mul(&constant), self.mul(&varying))
    }

    /// Free of coordinates, their derivatives, inputs and time.
    fn is_constant(&self, e: Id) -> bool {
        self.free_symbols(e).iter().all(|&s| {
            matches!(
                self.symbol(s).kind,
                SymbolKind::Parameter | SymbolKind::Constant(_)
            )
        })
    }
}
