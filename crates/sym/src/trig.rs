//! Trigonometric canonical form.
//!
//! Mechanics expressions are polynomials in sin φ and cos φ of the angles. Two steps
//! make them canonical: sines and cosines of sums and integer multiples are expanded
//! to single angles ([`Context::expand_trig`]), then every power sinⁿφ with n ≥ 2 is
//! rewritten with sin²φ = 1 − cos²φ ([`Context::reduce_trig`]). Modulo
//! sin²φ + cos²φ − 1, every polynomial has exactly one representative of degree ≤ 1
//! in sin φ, so after expansion this is a canonical form, not a heuristic.

use crate::context::Context;
use crate::node::{Func, Id, Node};
use crate::rational::Rational;
use smallvec::SmallVec;

/// Largest integer multiple `n` for which `sin(n·φ)` is expanded into functions of φ.
pub const MAX_ANGLE_MULTIPLE: u64 = 6;

/// Which of sin² and cos² [`Context::reduce_trig`] eliminates.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Eliminate {
    /// sin²φ → 1 − cos²φ (the canonical choice).
    Sin,
    /// cos²φ → 1 − sin²φ (used for display when it is shorter).
    Cos,
}

impl Context {
    /// Expands sin and cos of sums and of integer multiples into functions of
    /// single angles: `sin(a + b)` → `sin(a)*cos(b) + cos(a)*sin(b)`,
    /// `cos(2*x)` → `cos(x)^2 - sin(x)^2`, for integer multiples of symbols up to
    /// [`MAX_ANGLE_MULTIPLE`]. Other terms (`x/2`, `x^2`, `ω*t`, `27*x`) stay together
    /// as one angle. The result is not expanded further.
    pub fn expand_trig(&mut self, e: Id) -> Id {
        if let Some(&r) = self.caches.trig_expand.get(&e) {
            return r;
        }
        let r = match self.node(e).clone() {
            Node::Num(_) | Node::Sym(_) | Node::Undefined => e,
            Node::Add(ts) => {
                let xs: SmallVec<[Id; 8]> = ts.iter().map(|&t| self.expand_trig(t)).collect();
                self.add(&xs)
            }
            Node::Mul(fs) => {
                let xs: SmallVec<[Id; 8]> = fs.iter().map(|&f| self.expand_trig(f)).collect();
                self.mul(&xs)
            }
            Node::Pow(b, q) => {
                let b = self.expand_trig(b);
                self.pow(b, q)
            }
            Node::Fun(f @ (Func::Sin | Func::Cos), x) => {
                // the argument in canonical form before it is split, so that the
                // split does not change when the result is simplified again
                let x = self.expand_trig(x);
                let x = self.expand(x);
                let x = self.reduce_trig(x, Eliminate::Sin);
                let (s, c) = self.sin_cos_of_sum(x);
                if f == Func::Sin {
                    s
                } else {
                    c
                }
            }
            Node::Fun(f, x) => {
                let x = self.expand_trig(x);
                self.fun(f, x)
            }
        };
        self.caches.trig_expand.insert(e, r);
        r
    }

    /// (sin x, cos x) with x split into its terms and integer multiples.
    fn sin_cos_of_sum(&mut self, x: Id) -> (Id, Id) {
        let terms: SmallVec<[Id; 8]> = match self.node(x) {
            Node::Add(ts) => ts.iter().copied().collect(),
            _ => smallvec::smallvec![x],
        };
        // group: integer multiples n*a are split off; the remainder stays one angle
        let mut rest: SmallVec<[Id; 8]> = SmallVec::new();
        let mut multiples: SmallVec<[(i64, Id); 8]> = SmallVec::new();
        for t in terms {
            let (c, mono) = self.split_coefficient(t);
            // only small multiples of plain angles (symbols) are split off: splitting
            // sin(27·x) or sin(x³) would blow up without making mechanics canonical
            match c.to_i64() {
                Some(n)
                    if matches!(self.node(mono), Node::Sym(_))
                        && n.unsigned_abs() <= MAX_ANGLE_MULTIPLE =>
                {
                    multiples.push((n, mono))
                }
                _ => rest.push(t),
            }
        }
        if multiples.len() == 1 && rest.is_empty() && multiples[0].0.abs() == 1 {
            let s = self.sin(x);
            let c = self.cos(x);
            return (s, c);
        }
        let mut s = self.zero();
        let mut c = self.one();
        if !rest.is_empty() {
            let r = self.add(&rest);
            s = self.sin(r);
            c = self.cos(r);
        }
        for (n, a) in multiples {
            let (sa, ca) = self.sin_cos_multiple(n, a);
            // sin(u + v) = sin u cos v + cos u sin v; cos(u + v) = cos u cos v − sin u sin v
            let t1 = self.mul2(s, ca);
            let t2 = self.mul2(c, sa);
            let ns = self.add2(t1, t2);
            let t3 = self.mul2(c, ca);
            let t4 = self.mul2(s, sa);
            let nc = self.sub(t3, t4);
            s = ns;
            c = nc;
        }
        (s, c)
    }

    fn sin_cos_multiple(&mut self, n: i64, a: Id) -> (Id, Id) {
        let sa = self.sin(a);
        let ca = self.cos(a);
        let (mut s, mut c) = (sa, ca);
        for _ in 1..n.abs() {
            let t1 = self.mul2(s, ca);
            let t2 = self.mul2(c, sa);
            let ns = self.add2(t1, t2);
            let t3 = self.mul2(c, ca);
            let t4 = self.mul2(s, sa);
            let nc = self.sub(t3, t4);
            let ns = self.expand(ns);
            let nc = self.expand(nc);
            s = ns;
            c = nc;
        }
        if n < 0 {
            s = self.neg(s);
        }
        (s, c)
    }

    /// Rewrites sinⁿφ (n ≥ 2) with 1 − cos²φ (or cosⁿφ with 1 − sin²φ) in an
    /// expanded expression, and expands the result. Inside function arguments and
    /// non-polynomial powers the same reduction is applied recursively.
    pub fn reduce_trig(&mut self, e: Id, which: Eliminate) -> Id {
        let cached = match which {
            Eliminate::Sin => self.caches.reduce_sin.get(&e),
            Eliminate::Cos => self.caches.reduce_cos.get(&e),
        };
        if let Some(&r) = cached {
            return r;
        }
        let r = match self.node(e).clone() {
            Node::Num(_) | Node::Sym(_) | Node::Undefined => e,
            Node::Add(ts) => {
                let xs: SmallVec<[Id; 8]> =
                    ts.iter().map(|&t| self.reduce_trig(t, which)).collect();
                self.add(&xs)
            }
            Node::Mul(fs) => {
                let mut changed = false;
                let mut xs: SmallVec<[Id; 8]> = SmallVec::new();
                for &f in fs.iter() {
                    let g = self.reduce_factor(f, which);
                    changed |= g != f;
                    xs.push(g);
                }
                if changed {
                    let m = self.mul(&xs);
                    let m = self.expand(m);
                    self.reduce_trig(m, which)
                } else {
                    e
                }
            }
            _ => {
                let g = self.reduce_factor(e, which);
                if g != e {
                    let g = self.expand(g);
                    self.reduce_trig(g, which)
                } else {
                    e
                }
            }
        };
        match which {
            Eliminate::Sin => self.caches.reduce_sin.insert(e, r),
            Eliminate::Cos => self.caches.reduce_cos.insert(e, r),
        };
        r
    }

    fn reduce_factor(&mut self, f: Id, which: Eliminate) -> Id {
        match self.node(f).clone() {
            Node::Pow(b, q) => {
                if let (Node::Fun(g, x), Some(n)) = (self.node(b).clone(), q.to_i64()) {
                    let target = match which {
                        Eliminate::Sin => Func::Sin,
                        Eliminate::Cos => Func::Cos,
                    };
                    if g == target && n >= 2 {
                        let other = match which {
                            Eliminate::Sin => self.cos(x),
                            Eliminate::Cos => self.sin(x),
                        };
                        let other2 = self.powi(other, 2);
                        let one = self.one();
                        let rep = self.sub(one, other2);
                        let rep = self.powi(rep, n / 2);
                        let odd = self.powi(b, n % 2);
                        return self.mul2(rep, odd);
                    }
                }
                let b2 = self.reduce_trig(b, which);
                if b2 == b {
                    f
                } else {
                    self.pow(b2, q)
                }
            }
            Node::Fun(g, x) => {
                let x2 = self.reduce_trig(x, which);
                if x2 == x {
                    f
                } else {
                    self.fun(g, x2)
                }
            }
            Node::Add(_) => self.reduce_trig(f, which),
            _ => f,
        }
    }

    /// Display form of trigonometric sums: recombines
    /// `c*R*cos(a)*cos(b) + c*R*sin(a)*sin(b)` into `c*R*cos(a - b)` and
    /// `c*R*sin(a)*cos(b) - c*R*cos(a)*sin(b)` into `c*R*sin(a - b)` (and the `+`
    /// variants) wherever both partner terms are present. The result has the same
    /// value; it is not canonical and is meant for printing.
    pub fn combine_trig(&mut self, e: Id) -> Id {
        match self.node(e).clone() {
            Node::Add(ts) => {
                let ts: Vec<Id> = ts.iter().map(|&t| self.combine_trig(t)).collect();
                self.combine_sum(ts)
            }
            Node::Mul(fs) => {
                let xs: SmallVec<[Id; 8]> = fs.iter().map(|&f| self.combine_trig(f)).collect();
                self.mul(&xs)
            }
            Node::Pow(b, q) => {
                let b = self.combine_trig(b);
                self.pow(b, q)
            }
            Node::Fun(f, x) => {
                let x = self.combine_trig(x);
                self.fun(f, x)
            }
            _ => e,
        }
    }

    /// Decomposes a term as coeff * R * f(a) * g(b) with f, g ∈ {sin, cos} to the
    /// first power and a ≠ b; returns every such decomposition.
    fn trig_pairs(&mut self, t: Id) -> Vec<(Rational, Id, Func, Id, Func, Id)> {
        let (c, mono) = self.split_coefficient(t);
        let fs: Vec<Id> = match self.node(mono) {
            Node::Mul(fs) => fs.to_vec(),
            _ => vec![mono],
        };
        let trig: Vec<(usize, Func, Id)> = fs
            .iter()
            .enumerate()
            .filter_map(|(i, &f)| match self.node(f) {
                Node::Fun(g @ (Func::Sin | Func::Cos), x) => Some((i, *g, *x)),
                _ => None,
            })
            .collect();
        let mut out = Vec::new();
        for (ii, &(i, f, a)) in trig.iter().enumerate() {
            for &(j, g, b) in &trig[ii + 1..] {
                let rest: SmallVec<[Id; 8]> = fs
                    .iter()
                    .enumerate()
                    .filter(|&(k, _)| k != i && k != j)
                    .map(|(_, &x)| x)
                    .collect();
                let r = self.mul(&rest);
                out.push((c.clone(), r, f, a, g, b));
            }
        }
        out
    }

    fn combine_sum(&mut self, mut ts: Vec<Id>) -> Id {
        let mut result: Vec<Id> = Vec::new();
        let mut used = vec![false; ts.len()];
        for i in 0..ts.len() {
            if used[i] {
                continue;
            }
            let mut done = false;
            for (c, r, f, a, g, b) in self.trig_pairs(ts[i]) {
                // the partner swaps sin <-> cos on both angles
                let swap = |h: Func| if h == Func::Sin { Func::Cos } else { Func::Sin };
                let fa = self.fun(swap(f), a);
                let gb = self.fun(swap(g), b);
                let partner_mono = self.mul(&[r, fa, gb]);
                for j in (i + 1)..ts.len() {
                    if used[j] {
                        continue;
                    }
                    let (cj, mj) = self.split_coefficient(ts[j]);
                    if mj != partner_mono || cj.abs() != c.abs() {
                        continue;
                    }
                    let equal = cj == c;
                    // cos a cos b ± sin a sin b = cos(a ∓ b); sin a cos b ± cos a sin b = sin(a ± b)
                    let (negate, comb, angle) = match (f, g, equal) {
                        (Func::Cos, Func::Cos, true) | (Func::Sin, Func::Sin, true) => {
                            (false, Func::Cos, self.sub(a, b))
                        }
                        (Func::Cos, Func::Cos, false) => (false, Func::Cos, self.add2(a, b)),
                        (Func::Sin, Func::Sin, false) => (true, Func::Cos, self.add2(a, b)),
                        (_, _, true) => (false, Func::Sin, self.add2(a, b)),
                        (Func::Sin, _, false) => (false, Func::Sin, self.sub(a, b)),
                        (_, _, false) => (false, Func::Sin, self.sub(b, a)),
                    };
                    let sign_flip = negate;
                    let combined = self.fun(comb, angle);
                    let coeff = if sign_flip { c.neg() } else { c.clone() };
                    let cn = self.num(coeff);
                    let term = self.mul(&[cn, r, combined]);
                    result.push(term);
                    used[i] = true;
                    used[j] = true;
                    done = true;
                    break;
                }
                if done {
                    break;
                }
            }
            if !done {
                result.push(ts[i]);
                used[i] = true;
            }
        }
        ts.clear();
        self.add(&result)
    }
}
