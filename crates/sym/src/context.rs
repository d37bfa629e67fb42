//! The arena: interning (hash-consing) and the canonicalizing constructors.
//!
//! Every constructor returns the canonical form of what it is asked to build:
//! sums and products are flattened, sorted in the canonical order (`order.rs`),
//! like terms and equal bases merged, numbers folded. Because the canonical form
//! is unique, interning it makes structural equality an id comparison.

use crate::node::{Func, Id, Node};
use crate::rational::Rational;
use crate::symbol::{derivative_suffix, SymId, Symbol, SymbolKind};
use hashbrown::HashTable;
use rustc_hash::{FxHashMap, FxHasher};
use smallvec::SmallVec;
use std::hash::{Hash, Hasher};
use std::time::{Duration, Instant};

type Small<T> = SmallVec<[T; 8]>;

/// Memo tables of the expensive operations. Entries never go stale: nodes are
/// immutable and never freed.
#[derive(Default)]
pub(crate) struct Caches {
    pub(crate) diff: FxHashMap<(Id, SymId), Id>,
    pub(crate) time_derivative: FxHashMap<Id, Id>,
    pub(crate) expand: FxHashMap<Id, Id>,
    pub(crate) trig_expand: FxHashMap<Id, Id>,
    pub(crate) reduce_sin: FxHashMap<Id, Id>,
    pub(crate) reduce_cos: FxHashMap<Id, Id>,
}

/// Limits on the symbolic work done in one [`Context`]: the number of distinct
/// nodes it may hold and the wall-clock time since [`Context::set_budget`]. Work
/// that would exceed them stops early (see [`Context::stop_reason`]) instead of
/// running for hours or exhausting memory.
///
/// ```
/// use sym::{Budget, Context, StopReason};
/// let mut cx = Context::new();
/// cx.set_budget(Budget { max_nodes: 200, max_time: None });
/// let e = cx.parse("(a + b + c + d)^6").unwrap();
/// let _ = cx.expand(e);
/// assert_eq!(cx.stop_reason(), Some(StopReason::NodeLimit(200)));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// Most distinct nodes the arena may hold.
    pub max_nodes: usize,
    /// Longest time the work may take, counted from [`Context::set_budget`].
    pub max_time: Option<Duration>,
}

impl Default for Budget {
    /// 40 million nodes (a few GB), no time limit.
    fn default() -> Self {
        Budget {
            max_nodes: 40_000_000,
            max_time: None,
        }
    }
}

/// Why symbolic work stopped before it was done.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The arena reached this many nodes.
    NodeLimit(usize),
    /// The work took longer than this.
    TimeLimit(Duration),
    /// The user asked it to stop (Ctrl-C, a host's interrupt).
    Interrupted,
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::NodeLimit(n) => write!(f, "the expressions grew past {n} nodes"),
            StopReason::Interrupted => write!(f, "it was interrupted"),
            StopReason::TimeLimit(d) => {
                write!(
                    f,
                    "the symbolic work took longer than {:.1} s",
                    d.as_secs_f64()
                )
            }
        }
    }
}

/// How often (in new nodes) the clock is read.
const CLOCK_STRIDE: usize = 4096;

/// The expression arena: owns every node and symbol.
///
/// ```
/// use sym::Context;
/// let mut cx = Context::new();
/// let x = cx.parameter("x");
/// let two = cx.int(2);
/// let a = cx.mul(&[two, x]);
/// let b = cx.add(&[x, x]);
/// assert_eq!(a, b); // 2*x and x + x are the same node
/// assert_eq!(cx.to_plain(a), "2*x");
/// ```
pub struct Context {
    nodes: Vec<Node>,
    table: HashTable<Id>,
    symbols: Vec<Symbol>,
    symbol_by_name: FxHashMap<String, SymId>,
    time: SymId,
    pub(crate) caches: Caches,
    budget: Budget,
    deadline: Option<Instant>,
    /// Set from another thread (a signal handler, a host) to stop the work.
    interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    stopped: Option<StopReason>,
    undefined: Id,
}

fn hash_node(node: &Node) -> u64 {
    let mut h = FxHasher::default();
    node.hash(&mut h);
    h.finish()
}

impl Default for Context {
    fn default() -> Self {
        Self::new()
    }
}

impl Context {
    /// A fresh context holding `0`, `1`, time `t` and the constant `pi`.
    pub fn new() -> Context {
        let mut cx = Context {
            nodes: Vec::new(),
            table: HashTable::new(),
            symbols: Vec::new(),
            symbol_by_name: FxHashMap::default(),
            time: SymId(0),
            caches: Caches::default(),
            budget: Budget::default(),
            deadline: None,
            interrupt: None,
            stopped: None,
            undefined: Id(0),
        };
        cx.time = cx.new_symbol("t", SymbolKind::Time);
        cx.new_symbol("pi", SymbolKind::Constant(std::f64::consts::PI));
        cx.num(Rational::ZERO);
        cx.num(Rational::ONE);
        cx.undefined = cx.intern(Node::Undefined);
        cx
    }

    // ---- budget --------------------------------------------------------------------

    /// Sets the limits of the work to come and starts its clock. Once a limit is
    /// reached, every constructor that would build a new compound node returns the
    /// undefined value instead, so that running work collapses quickly; callers
    /// check [`Context::stop_reason`] after each step.
    pub fn set_budget(&mut self, budget: Budget) {
        if self.stopped.take().is_some() {
            // memo entries made while stopped hold undefined values
            self.caches = Caches::default();
        }
        self.budget = budget;
        self.deadline = budget.max_time.map(|d| Instant::now() + d);
    }

    /// A flag that, once set (from a signal handler or another thread), stops
    /// the work like an exhausted budget, with [`StopReason::Interrupted`].
    ///
    /// ```
    /// use std::sync::{atomic::AtomicBool, Arc};
    /// let mut cx = sym::Context::new();
    /// let flag = Arc::new(AtomicBool::new(true));
    /// cx.set_interrupt(Some(flag));
    /// let x = cx.parse("x").unwrap();
    /// for k in 0..5000 {
    ///     let c = cx.int(k);
    ///     cx.add(&[x, c]);
    /// }
    /// assert_eq!(cx.stop_reason(), Some(sym::StopReason::Interrupted));
    /// ```
    pub fn set_interrupt(&mut self, flag: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>) {
        self.interrupt = flag;
    }

    /// The limits in force.
    pub fn budget(&self) -> Budget {
        self.budget
    }

    /// Why work stopped, once a limit of the budget was reached.
    pub fn stop_reason(&self) -> Option<StopReason> {
        self.stopped
    }

    fn charge_new_node(&mut self) {
        let n = self.nodes.len();
        if n >= self.budget.max_nodes {
            self.stopped = Some(StopReason::NodeLimit(self.budget.max_nodes));
        } else if n.is_multiple_of(CLOCK_STRIDE) {
            if let (Some(d), Some(limit)) = (self.deadline, self.budget.max_time) {
                if Instant::now() >= d {
                    self.stopped = Some(StopReason::TimeLimit(limit));
                }
            }
            if self
                .interrupt
                .as_ref()
                .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
            {
                self.stopped = Some(StopReason::Interrupted);
            }
        }
    }

    // ---- symbols ---------------------------------------------------------------

    fn new_symbol(&mut self, name: &str, kind: SymbolKind) -> SymId {
        let id = SymId(self.symbols.len() as u32);
        self.symbols.push(Symbol {
            name: name.to_string(),
            kind,
            latex: None,
            time_derivative: None,
        });
        self.symbol_by_name.insert(name.to_string(), id);
        id
    }

    fn symbol_of_kind(&mut self, name: &str, kind: SymbolKind) -> Id {
        let s = match self.symbol_by_name.get(name) {
            Some(&s) => s,
            None => self.new_symbol(name, kind),
        };
        self.sym(s)
    }

    /// The parameter `name` (created on first use; an existing symbol of that name
    /// is returned as it is).
    pub fn parameter(&mut self, name: &str) -> Id {
        self.symbol_of_kind(name, SymbolKind::Parameter)
    }

    /// The generalized coordinate `name`, with its velocity `name_dot` and
    /// acceleration `name_ddot` created alongside.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let x = cx.coordinate("X");
    /// let v = cx.time_derivative(x);
    /// assert_eq!(cx.to_plain(v), "X_dot");
    /// ```
    pub fn coordinate(&mut self, name: &str) -> Id {
        let q = self.symbol_of_kind(name, SymbolKind::Coordinate);
        let s = self.as_symbol(q).expect("a symbol");
        let v = self.derivative_symbol(s);
        self.derivative_symbol(v);
        q
    }

    /// The input `name`, a function of time given at run time; its derivative is `name_dot`.
    pub fn input(&mut self, name: &str) -> Id {
        self.symbol_of_kind(name, SymbolKind::Input)
    }

    /// Time `t`.
    pub fn time(&self) -> SymId {
        self.time
    }

    /// Time `t` as an expression.
    pub fn t(&mut self) -> Id {
        self.sym(self.time)
    }

    /// The symbol named `name`, if any.
    pub fn lookup(&self, name: &str) -> Option<SymId> {
        self.symbol_by_name.get(name).copied()
    }

    /// The symbol behind a handle.
    pub fn symbol(&self, s: SymId) -> &Symbol {
        &self.symbols[s.index()]
    }

    /// Every symbol, in creation order.
    pub fn symbols(&self) -> impl Iterator<Item = (SymId, &Symbol)> {
        self.symbols
            .iter()
            .enumerate()
            .map(|(i, s)| (SymId(i as u32), s))
    }

    /// Number of symbols (for dense value tables indexed by [`SymId::index`]).
    pub fn symbol_count(&self) -> usize {
        self.symbols.len()
    }

    /// Sets the LaTeX rendering of a symbol (for example `\mu_{s}`).
    pub fn set_latex(&mut self, s: SymId, latex: impl Into<String>) {
        self.symbols[s.index()].latex = Some(latex.into());
    }

    /// The symbol whose time derivative is `s`'s, created on first use;
    /// `None` for parameters, constants and time.
    pub fn derivative_symbol_of(&mut self, s: SymId) -> Option<SymId> {
        match self.symbols[s.index()].kind {
            SymbolKind::Parameter | SymbolKind::Constant(_) | SymbolKind::Time => None,
            _ => Some(self.derivative_symbol(s)),
        }
    }

    fn derivative_symbol(&mut self, s: SymId) -> SymId {
        if let Some(d) = self.symbols[s.index()].time_derivative {
            return d;
        }
        let (root, order) = match self.symbols[s.index()].kind {
            SymbolKind::Derivative { of, order } => (of, order + 1),
            _ => (s, 1),
        };
        let name = format!(
            "{}{}",
            self.symbols[root.index()].name,
            derivative_suffix(order)
        );
        let d = match self.symbol_by_name.get(&name) {
            Some(&d) => d,
            None => self.new_symbol(&name, SymbolKind::Derivative { of: root, order }),
        };
        self.symbols[s.index()].time_derivative = Some(d);
        d
    }

    // ---- interning ---------------------------------------------------------------

    fn intern(&mut self, node: Node) -> Id {
        let hash = hash_node(&node);
        let nodes = &self.nodes;
        if let Some(&id) = self.table.find(hash, |&id| nodes[id.index()] == node) {
            return id;
        }
        if self.stopped.is_some() && !matches!(node, Node::Num(_) | Node::Sym(_)) {
            return self.undefined;
        }
        self.charge_new_node();
        let id = Id(self.nodes.len() as u32);
        self.nodes.push(node);
        let nodes = &self.nodes;
        self.table
            .insert_unique(hash, id, |&id| hash_node(&nodes[id.index()]));
        id
    }

    /// A sum or product with the given (canonical) children, found without
    /// allocating when it already exists.
    pub(crate) fn intern_seq(&mut self, tag: u8, ids: &[Id]) -> Id {
        let mut h = FxHasher::default();
        crate::node::hash_seq(tag, ids, &mut h);
        let hash = h.finish();
        let nodes = &self.nodes;
        let found =
            self.table
                .find(hash, |&id| match (&nodes[id.index()], tag) {
                    (Node::Add(ts), crate::node::TAG_ADD)
                    | (Node::Mul(ts), crate::node::TAG_MUL) => &ts[..] == ids,
                    _ => false,
                });
        if let Some(&id) = found {
            return id;
        }
        let node = if tag == crate::node::TAG_ADD {
            Node::Add(ids.into())
        } else {
            Node::Mul(ids.into())
        };
        self.intern(node)
    }

    /// The node behind a handle.
    pub fn node(&self, e: Id) -> &Node {
        &self.nodes[e.index()]
    }

    /// Number of distinct nodes ever built in this context.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The symbol if `e` is a bare symbol.
    pub fn as_symbol(&self, e: Id) -> Option<SymId> {
        match self.node(e) {
            Node::Sym(s) => Some(*s),
            _ => None,
        }
    }

    /// The number if `e` is a bare number.
    pub fn as_number(&self, e: Id) -> Option<&Rational> {
        match self.node(e) {
            Node::Num(q) => Some(q),
            _ => None,
        }
    }

    // ---- leaves ------------------------------------------------------------------

    /// An exact number.
    pub fn num(&mut self, q: Rational) -> Id {
        self.intern(Node::Num(q))
    }

    /// An integer.
    pub fn int(&mut self, n: i64) -> Id {
        self.num(Rational::int(n))
    }

    /// The fraction `n/d` (`d ≠ 0`).
    pub fn frac(&mut self, n: i64, d: i64) -> Id {
        self.num(Rational::new(n, d))
    }

    /// `0`.
    pub fn zero(&mut self) -> Id {
        self.num(Rational::ZERO)
    }

    /// `1`.
    pub fn one(&mut self) -> Id {
        self.num(Rational::ONE)
    }

    /// The undefined value (result of dividing by zero).
    pub fn undefined(&mut self) -> Id {
        self.undefined
    }

    /// A symbol as an expression.
    pub fn sym(&mut self, s: SymId) -> Id {
        self.intern(Node::Sym(s))
    }

    /// Does `e` contain an undefined subexpression?
    pub fn is_undefined(&self, e: Id) -> bool {
        self.any_node(e, &mut |n| matches!(n, Node::Undefined))
    }

    fn any_node(&self, e: Id, pred: &mut dyn FnMut(&Node) -> bool) -> bool {
        let mut stack = vec![e];
        let mut seen = rustc_hash::FxHashSet::default();
        while let Some(x) = stack.pop() {
            if !seen.insert(x) {
                continue;
            }
            let n = self.node(x);
            if pred(n) {
                return true;
            }
            stack.extend(self.children(x));
        }
        false
    }

    /// The direct subexpressions of `e`.
    pub fn children(&self, e: Id) -> Small<Id> {
        match self.node(e) {
            Node::Num(_) | Node::Sym(_) | Node::Undefined => Small::new(),
            Node::Add(ts) | Node::Mul(ts) => ts.iter().copied().collect(),
            Node::Pow(b, _) => smallvec::smallvec![*b],
            Node::Fun(_, a) => smallvec::smallvec![*a],
        }
    }

    // ---- sums ----------------------------------------------------------------------

    /// Splits a term into its numeric coefficient and the rest (`3*x*y` → (3, `x*y`)).
    pub fn split_coefficient(&mut self, e: Id) -> (Rational, Id) {
        match self.node(e) {
            Node::Num(q) => (q.clone(), self.one()),
            Node::Mul(fs) => match self.node(fs[0]) {
                Node::Num(q) => {
                    let q = q.clone();
                    let rest: Small<Id> = fs[1..].iter().copied().collect();
                    let rest = if rest.len() == 1 {
                        rest[0]
                    } else {
                        self.intern_seq(crate::node::TAG_MUL, &rest)
                    };
                    (q, rest)
                }
                _ => (Rational::ONE, e),
            },
            _ => (Rational::ONE, e),
        }
    }

    /// `c * mono` where `mono` is a coefficient-free term (no re-sorting needed).
    fn scale_monomial(&mut self, c: Rational, mono: Id) -> Id {
        if c.is_one() {
            return mono;
        }
        if c.is_zero() {
            return self.zero();
        }
        let cn = self.num(c);
        if let Node::Num(q) = self.node(mono) {
            let q = q.mul(self.as_number(cn).expect("number"));
            return self.num(q);
        }
        let mut fs: Small<Id> = Small::new();
        fs.push(cn);
        match self.node(mono) {
            Node::Mul(m) => fs.extend(m.iter().copied()),
            Node::Add(_) => return self.mul(&[cn, mono]),
            _ => fs.push(mono),
        }
        self.intern_seq(crate::node::TAG_MUL, &fs)
    }

    /// The canonical sum of `terms`.
    pub fn add(&mut self, terms: &[Id]) -> Id {
        let mut constant = Rational::ZERO;
        let mut parts: Small<Id> = Small::new();
        let mut stack: Small<Id> = terms.iter().rev().copied().collect();
        while let Some(t) = stack.pop() {
            match self.node(t) {
                Node::Num(q) => constant = constant.add(q),
                Node::Undefined => return self.undefined(),
                Node::Add(ts) => stack.extend(ts.iter().rev().copied()),
                Node::Mul(fs) if fs.len() == 2 && matches!(self.node(fs[1]), Node::Add(_)) => {
                    // c*(a + b) inside a sum merges into it: x - (y + z) = x - y - z
                    let (c, inner) = (fs[0], fs[1]);
                    let ts: Small<Id> = match self.node(inner) {
                        Node::Add(ts) => ts.iter().copied().collect(),
                        _ => unreachable!("matched a sum"),
                    };
                    for &t in ts.iter().rev() {
                        let scaled = self.mul2(c, t);
                        stack.push(scaled);
                    }
                }
                _ => parts.push(t),
            }
        }
        if parts.is_empty() {
            return self.num(constant);
        }
        // terms are compared and merged by their coefficient-free factors, read in
        // place: no node is built for a term that does not merge with another
        if parts.len() > 1 {
            parts.sort_by(|&a, &b| self.cmp_monomial(a, b));
        }
        let mut out: Small<Id> = Small::new();
        let mut i = 0;
        while i < parts.len() {
            let mut j = i + 1;
            while j < parts.len() && self.same_monomial(parts[i], parts[j]) {
                j += 1;
            }
            if j == i + 1 {
                out.push(parts[i]);
            } else {
                let mut c = Rational::ZERO;
                for &p in &parts[i..j] {
                    c = c.add(&self.coefficient_of(p));
                }
                if !c.is_zero() {
                    let (_, mono) = self.split_coefficient(parts[i]);
                    out.push(self.scale_monomial(c, mono));
                }
            }
            i = j;
        }
        if !constant.is_zero() {
            out.push(self.num(constant));
        }
        match out.len() {
            0 => self.zero(),
            1 => out[0],
            _ => self.intern_seq(crate::node::TAG_ADD, &out),
        }
    }

    /// `a + b`.
    pub fn add2(&mut self, a: Id, b: Id) -> Id {
        self.add(&[a, b])
    }

    /// `a - b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        let nb = self.neg(b);
        self.add(&[a, nb])
    }

    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        let m1 = self.num(Rational::MINUS_ONE);
        self.mul(&[m1, a])
    }

    /// `-a` with the sign distributed over a sum (`-(x - y)` → `y - x`), so that a
    /// leading minus sign can be pulled out of odd functions.
    fn negated(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Add(ts) => {
                let ts: Small<Id> = ts.iter().copied().collect();
                let ns: Small<Id> = ts.iter().map(|&t| self.neg(t)).collect();
                self.add(&ns)
            }
            Node::Mul(fs) if fs.len() == 2 && matches!(self.node(fs[1]), Node::Add(_)) => {
                // c*(sum): -c*(sum) with c < 0 flips to |c|*(sum)
                let (c, sum) = (fs[0], fs[1]);
                let nc = self.neg(c);
                self.mul(&[nc, sum])
            }
            _ => self.neg(a),
        }
    }

    // ---- products ------------------------------------------------------------------

    /// The canonical product of `factors`.
    pub fn mul(&mut self, factors: &[Id]) -> Id {
        let mut coeff = Rational::ONE;
        let mut parts: Small<(Id, Rational)> = Small::new();
        let mut stack: Small<Id> = factors.iter().rev().copied().collect();
        while let Some(f) = stack.pop() {
            match self.node(f) {
                Node::Num(q) => coeff = coeff.mul(q),
                Node::Undefined => return self.undefined(),
                Node::Mul(fs) => stack.extend(fs.iter().rev().copied()),
                Node::Pow(b, e) => parts.push((*b, e.clone())),
                _ => parts.push((f, Rational::ONE)),
            }
        }
        if coeff.is_zero() {
            return self.zero();
        }
        if parts.len() > 1 {
            parts.sort_by(|a, b| self.cmp_base(a.0, b.0));
        }
        let mut out: Small<Id> = Small::new();
        let mut refold = false;
        let mut i = 0;
        while i < parts.len() {
            let base = parts[i].0;
            let mut e = parts[i].1.clone();
            let mut j = i + 1;
            while j < parts.len() && parts[j].0 == base {
                e = e.add(&parts[j].1);
                j += 1;
            }
            i = j;
            if e.is_zero() {
                continue;
            }
            let p = self.pow(base, e.clone());
            match self.node(p) {
                Node::Num(q) => coeff = coeff.mul(q),
                Node::Pow(b, pe) if *b == base && *pe == e => out.push(p),
                _ if e.is_one() && p == base => out.push(p),
                Node::Undefined => return p,
                _ => {
                    // the power simplified into something else (a product, another base):
                    // its factors must be merged again
                    refold = true;
                    out.push(p);
                }
            }
        }
        if coeff.is_zero() {
            return self.zero();
        }
        if !refold {
            refold = self.normalize_abs_sign(&mut out);
        }
        if refold {
            let c = self.num(coeff);
            out.push(c);
            return self.mul(&out);
        }
        if out.is_empty() {
            return self.num(coeff);
        }
        // c*(a + b) stays a product: distributing it here but not in c*(a + b)*d would
        // give two forms of one product; `expand` distributes when asked
        if out.len() == 1 && coeff.is_one() {
            return out[0];
        }
        if !coeff.is_one() {
            let c = self.num(coeff);
            out.insert(0, c);
        }
        self.intern_seq(crate::node::TAG_MUL, &out)
    }

    /// Puts the integer powers of x, |x| and sgn x in one product into one canonical
    /// form. With |x| = x·sgn x and sgn²x = 1 (for x ≠ 0), x^a·|x|^b·sgn(x)^c is
    /// x^A·sgn(x)^C with A = a + b, C = (b + c) mod 2, written as x^A when C = 0, and
    /// as sgn x, x^(A−1)·|x| or x^(A+1)/|x| when C = 1 (A = 0, A > 0, A < 0). So
    /// `x/abs(x)` is `sign(x)`, `abs(x)*sign(x)` is `x`, `x*sign(x)` is `abs(x)` and
    /// `sign(x)^2` is 1. Returns whether `factors` changed.
    fn normalize_abs_sign(&mut self, factors: &mut Small<Id>) -> bool {
        let mut cores: Small<Id> = Small::new();
        for &f in factors.iter() {
            let (b, e) = self.base_exp(f);
            if let Node::Fun(Func::Abs | Func::Sign, x) = *self.node(b) {
                if e.is_integer() && !cores.contains(&x) {
                    cores.push(x);
                }
            }
        }
        let mut changed = false;
        for x in cores {
            let abs = self.intern(Node::Fun(Func::Abs, x));
            let sgn = self.intern(Node::Fun(Func::Sign, x));
            let (mut a, mut b, mut c) = (0i64, 0i64, 0i64);
            let mut members: Small<Id> = Small::new();
            for &f in factors.iter() {
                let (base, e) = self.base_exp(f);
                let Some(k) = e.to_i64().filter(|_| e.is_integer()) else {
                    continue;
                };
                let slot = if base == x {
                    &mut a
                } else if base == abs {
                    &mut b
                } else if base == sgn {
                    &mut c
                } else {
                    continue;
                };
                *slot += k;
                members.push(f);
            }
            let big = a + b;
            let odd = (b + c).rem_euclid(2) == 1;
            let mut canonical: Small<Id> = Small::new();
            match (odd, big.signum()) {
                (false, _) => canonical.push(self.powi(x, big)),
                (true, 0) => canonical.push(sgn),
                (true, 1) => {
                    canonical.push(self.powi(x, big - 1));
                    canonical.push(abs);
                }
                (true, _) => {
                    canonical.push(self.powi(x, big + 1));
                    canonical.push(self.intern(Node::Pow(abs, Rational::MINUS_ONE)));
                }
            }
            canonical.retain(|&mut f| !matches!(self.node(f), Node::Num(q) if q.is_one()));
            let mut have = members.clone();
            have.sort();
            let mut want = canonical.clone();
            want.sort();
            if have != want {
                factors.retain(|f| !members.contains(f));
                factors.extend(canonical);
                changed = true;
            }
        }
        changed
    }

    /// `a * b`.
    pub fn mul2(&mut self, a: Id, b: Id) -> Id {
        self.mul(&[a, b])
    }

    /// `a / b` (undefined when `b` is 0).
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        let rb = self.pow(b, Rational::MINUS_ONE);
        self.mul(&[a, rb])
    }

    /// `q * e` for a rational `q`.
    pub fn scale(&mut self, q: Rational, e: Id) -> Id {
        let c = self.num(q);
        self.mul(&[c, e])
    }

    // ---- powers --------------------------------------------------------------------

    /// `base ^ e` in canonical form.
    pub fn pow(&mut self, base: Id, e: Rational) -> Id {
        if e.is_zero() {
            return self.one();
        }
        if e.is_one() {
            return base;
        }
        match self.node(base).clone() {
            Node::Undefined => self.undefined(),
            Node::Num(q) => self.pow_number(q, e),
            Node::Pow(b, e2) => {
                if e.is_integer() {
                    self.pow(b, e2.mul(&e))
                } else if e2.is_integer() && e2.to_i64().is_some_and(|k| k % 2 == 0) {
                    // (x^2)^(1/2) = |x| for real x
                    let a = self.fun(Func::Abs, b);
                    self.pow(a, e2.mul(&e))
                } else {
                    self.intern(Node::Pow(base, e))
                }
            }
            Node::Mul(fs) if e.is_integer() => {
                let ps: Small<Id> = fs.iter().map(|&f| self.pow(f, e.clone())).collect();
                self.mul(&ps)
            }
            Node::Fun(Func::Abs, x) if e.to_i64().is_some_and(|k| k % 2 == 0) => self.pow(x, e),
            // sgn²x = 1 for x ≠ 0, so integer powers of sgn x are 1 or sgn x
            Node::Fun(Func::Sign, _) if e.is_integer() => {
                if e.to_i64().is_some_and(|k| k % 2 == 0) {
                    self.one()
                } else {
                    base
                }
            }
            // |x|³ = x²·|x|: odd powers of |x| keep one |x| (see `normalize_abs_sign`)
            Node::Fun(Func::Abs, x) if e.is_integer() => match e.to_i64() {
                Some(k) if k > 1 => {
                    let p = self.powi(x, k - 1);
                    self.mul(&[p, base])
                }
                Some(k) if k < -1 => {
                    let p = self.powi(x, k + 1);
                    let inv = self.intern(Node::Pow(base, Rational::MINUS_ONE));
                    self.mul(&[p, inv])
                }
                _ => self.intern(Node::Pow(base, e)),
            },
            Node::Add(ts) if e.is_negative() || !e.is_integer() => {
                // (4x + 4y)^-1 = (1/4)(x + y)^-1 and (-x + y)^-1 = -(x - y)^-1: denominators
                // and roots of sums are kept primitive with a positive leading term
                let mut c = self.numeric_content(&ts);
                if e.is_integer() && self.has_negative_sign(ts[0]) {
                    c = c.neg();
                }
                if c.is_one() {
                    return self.intern(Node::Pow(base, e));
                }
                let inv = c.recip().expect("content of a sum is nonzero");
                let scaled: Small<Id> = ts.iter().map(|&t| self.scale(inv.clone(), t)).collect();
                let primitive = self.add(&scaled);
                let cpow = self.pow_number(c, e.clone());
                let ppow = self.pow(primitive, e);
                self.mul(&[cpow, ppow])
            }
            _ => self.intern(Node::Pow(base, e)),
        }
    }

    /// The positive rational gcd of the numeric coefficients of `terms`.
    fn numeric_content(&self, terms: &[Id]) -> Rational {
        use num_integer::Integer;
        let mut g: Option<(num_bigint::BigInt, num_bigint::BigInt)> = None;
        for &t in terms {
            let c = match self.node(t) {
                Node::Num(q) => q.clone(),
                Node::Mul(fs) => match self.node(fs[0]) {
                    Node::Num(q) => q.clone(),
                    _ => Rational::ONE,
                },
                _ => Rational::ONE,
            };
            let (p, q) = c.numer_denom();
            g = Some(match g {
                None => (num_traits::Signed::abs(&p), q),
                Some((gp, gq)) => (gp.gcd(&p), gq.lcm(&q)),
            });
        }
        match g {
            Some((p, q)) => Rational::from_bigs(p, q),
            None => Rational::ONE,
        }
    }

    fn pow_number(&mut self, q: Rational, e: Rational) -> Id {
        if let Some(k) = e.to_i64() {
            return match q.pow(k) {
                Some(v) => self.num(v),
                None if q.is_zero() => self.undefined(),
                None => {
                    let b = self.num(q);
                    self.intern(Node::Pow(b, e))
                }
            };
        }
        if q.is_zero() {
            return if e.is_negative() {
                self.undefined()
            } else {
                self.zero()
            };
        }
        if q.is_one() {
            return self.one();
        }
        let (p, r) = e.numer_denom();
        if let (Some(p), Some(r)) = (
            num_traits::ToPrimitive::to_i64(&p),
            num_traits::ToPrimitive::to_u32(&r),
        ) {
            if let Some(root) = q.exact_root(r) {
                let root = self.num(root);
                return self.pow(root, Rational::int(p));
            }
            let whole = p.div_euclid(r as i64);
            if !q.is_negative() && p.unsigned_abs() > r as u64 {
                // 2^(3/2) -> 2 * 2^(1/2): integer part of the exponent folded out,
                // when it is a number (else the product would merge back into
                // this power, and so on without end)
                if let Some(a) = q.pow(whole) {
                    let frac = Rational::new(p.rem_euclid(r as i64), r as i64);
                    let a = self.num(a);
                    let b = self.num(q);
                    let b = self.intern(Node::Pow(b, frac));
                    return self.mul(&[a, b]);
                }
            }
        }
        let b = self.num(q);
        self.intern(Node::Pow(b, e))
    }

    /// `sqrt(x) = x^(1/2)`.
    pub fn sqrt(&mut self, x: Id) -> Id {
        self.pow(x, Rational::new(1, 2))
    }

    /// `x^n` for an integer `n`.
    pub fn powi(&mut self, x: Id, n: i64) -> Id {
        self.pow(x, Rational::int(n))
    }

    // ---- functions -----------------------------------------------------------------

    /// Is `e` written with a leading minus sign (`-x`, `-2*x*y`, `-a + b`)?
    /// Used to pull signs out of odd functions so that `sin(-x)` and `-sin(x)` coincide.
    pub fn has_negative_sign(&self, e: Id) -> bool {
        match self.node(e) {
            Node::Num(q) => q.is_negative(),
            Node::Mul(fs) => matches!(self.node(fs[0]), Node::Num(q) if q.is_negative()),
            Node::Add(ts) => self.has_negative_sign(ts[0]),
            _ => false,
        }
    }

    /// x as y + m·π/2 with m in 0..4 (mod 4), when x has a term that is a
    /// multiple of π/2: (m, y).
    fn quarter_turns(&mut self, x: Id) -> Option<(i64, Id)> {
        let pi = self.lookup("pi")?;
        let of_pi = |cx: &Context, t: Id| -> Option<Rational> {
            match cx.node(t) {
                Node::Sym(s) if *s == pi => Some(Rational::ONE),
                Node::Mul(fs) if fs.len() == 2 => match (cx.node(fs[0]), cx.node(fs[1])) {
                    (Node::Num(q), Node::Sym(s)) if *s == pi => Some(q.clone()),
                    _ => None,
                },
                _ => None,
            }
        };
        let (q, rest) = if let Some(q) = of_pi(self, x) {
            (q, self.zero())
        } else if let Node::Add(ts) = self.node(x).clone() {
            let k = ts.iter().position(|&t| of_pi(self, t).is_some())?;
            let q = of_pi(self, ts[k])?;
            let others: Vec<Id> = ts
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, &t)| t)
                .collect();
            (q, self.add(&others))
        } else {
            return None;
        };
        let twice = q.mul(&Rational::int(2));
        if !twice.is_integer() {
            return None;
        }
        let m = twice.to_i64()?.rem_euclid(4);
        Some((m, rest))
    }

    /// `f(x)` in canonical form (`sin(0) = 0`, `cos(-x) = cos(x)`, `abs(-2) = 2`,
    /// `sin(x + pi) = -sin(x)`, …).
    pub fn fun(&mut self, f: Func, x: Id) -> Id {
        if matches!(self.node(x), Node::Undefined) {
            return x;
        }
        // sin, cos, tan of y + mπ/2: quarter turns taken out exactly
        if matches!(f, Func::Sin | Func::Cos | Func::Tan) {
            if let Some((m, rest)) = self.quarter_turns(x) {
                let tan_odd = f == Func::Tan && m % 2 == 1;
                if !tan_odd {
                    let (g, minus) = match (f, m) {
                        (Func::Sin, 0) | (Func::Cos, 0) | (Func::Tan, _) => (f, false),
                        (Func::Sin, 1) => (Func::Cos, false),
                        (Func::Sin, 2) | (Func::Cos, 2) => (f, true),
                        (Func::Sin, _) => (Func::Cos, true),
                        (Func::Cos, 1) => (Func::Sin, true),
                        (_, _) => (Func::Sin, false),
                    };
                    let v = self.fun(g, rest);
                    return if minus { self.neg(v) } else { v };
                }
            }
        }
        let neg = self.has_negative_sign(x);
        let num = self.as_number(x).cloned();
        match f {
            Func::Sin | Func::Tan => {
                if num.as_ref().is_some_and(Rational::is_zero) {
                    return self.zero();
                }
                if neg {
                    let nx = self.negated(x);
                    let v = self.fun(f, nx);
                    return self.neg(v);
                }
            }
            Func::Cos => {
                if num.as_ref().is_some_and(Rational::is_zero) {
                    return self.one();
                }
                if neg {
                    let nx = self.negated(x);
                    return self.fun(f, nx);
                }
            }
            Func::Exp => {
                if num.as_ref().is_some_and(Rational::is_zero) {
                    return self.one();
                }
                if let Node::Fun(Func::Ln, y) = self.node(x) {
                    return *y;
                }
            }
            Func::Ln => {
                if let Some(q) = &num {
                    if q.is_one() {
                        return self.zero();
                    }
                    if q.is_zero() {
                        return self.undefined();
                    }
                }
                if let Node::Fun(Func::Exp, y) = self.node(x) {
                    return *y;
                }
            }
            Func::Abs => {
                if let Some(q) = num {
                    return self.num(q.abs());
                }
                if neg {
                    let nx = self.negated(x);
                    return self.fun(f, nx);
                }
                if let Node::Fun(Func::Abs | Func::Exp, _) = self.node(x) {
                    return x;
                }
            }
            Func::Sign => {
                if let Some(q) = num {
                    let s = if q.is_zero() {
                        0
                    } else if q.is_negative() {
                        -1
                    } else {
                        1
                    };
                    return self.int(s);
                }
                if neg {
                    let nx = self.negated(x);
                    let v = self.fun(f, nx);
                    return self.neg(v);
                }
                if let Node::Fun(Func::Exp, _) = self.node(x) {
                    return self.one();
                }
            }
        }
        self.intern(Node::Fun(f, x))
    }

    /// `sin(x)`.
    pub fn sin(&mut self, x: Id) -> Id {
        self.fun(Func::Sin, x)
    }

    /// `cos(x)`.
    pub fn cos(&mut self, x: Id) -> Id {
        self.fun(Func::Cos, x)
    }
}

impl std::fmt::Debug for Context {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Context")
            .field("nodes", &self.nodes.len())
            .field("symbols", &self.symbols.len())
            .finish()
    }
}
