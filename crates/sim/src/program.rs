//! A flat register program compiled from expressions: the evaluator of the hot
//! loop. One instruction per DAG node (hash-consing already shared every common
//! subexpression), constants folded at compile time, no allocation, no hashing
//! and no symbolic work per evaluation.

use std::collections::HashMap;
use sym::{Context, Func, Id, Node, SymId};

/// An operation of the program; operands are registers (earlier instructions).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
    Const(f64),
    Input(u32),
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    Powi(u32, i32),
    Powf(u32, f64),
    Sqrt(u32),
    Fun(Func, u32),
}

/// Why an expression could not be compiled.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CompileError {
    /// A symbol has neither a value nor an input slot.
    #[error("`{0}` has no value")]
    Unbound(String),
    /// The expression is undefined (a division by zero in the model).
    #[error("the expression is undefined")]
    Undefined,
}

/// Where each symbol's value comes from when compiling.
pub enum Binding {
    /// Read from `inputs[slot]` at each evaluation.
    Input(usize),
    /// A constant folded into the program.
    Value(f64),
}

/// A compiled program: `eval(inputs) -> outputs`.
#[derive(Clone, Debug)]
pub struct Program {
    ops: Vec<Op>,
    outputs: Vec<u32>,
}

struct Builder<'a> {
    cx: &'a Context,
    bind: &'a dyn Fn(SymId) -> Option<Binding>,
    ops: Vec<Op>,
    memo: HashMap<Id, u32>,
    consts: HashMap<u64, u32>,
}

impl Builder<'_> {
    fn push(&mut self, op: Op) -> u32 {
        // fold operations on constants
        let c = |r: u32, ops: &[Op]| match ops[r as usize] {
            Op::Const(v) => Some(v),
            _ => None,
        };
        let folded = match op {
            Op::Add(a, b) => c(a, &self.ops).zip(c(b, &self.ops)).map(|(x, y)| x + y),
            Op::Sub(a, b) => c(a, &self.ops).zip(c(b, &self.ops)).map(|(x, y)| x - y),
            Op::Mul(a, b) => c(a, &self.ops).zip(c(b, &self.ops)).map(|(x, y)| x * y),
            Op::Div(a, b) => c(a, &self.ops).zip(c(b, &self.ops)).map(|(x, y)| x / y),
            Op::Neg(a) => c(a, &self.ops).map(|x| -x),
            Op::Powi(a, k) => c(a, &self.ops).map(|x| x.powi(k)),
            Op::Powf(a, k) => c(a, &self.ops).map(|x| x.powf(k)),
            Op::Sqrt(a) => c(a, &self.ops).map(f64::sqrt),
            Op::Fun(f, a) => c(a, &self.ops).map(|x| sym::apply_function(f, x)),
            _ => None,
        };
        let op = match folded {
            Some(v) => Op::Const(v),
            None => op,
        };
        if let Op::Const(v) = op {
            if let Some(&r) = self.consts.get(&v.to_bits()) {
                return r;
            }
            self.consts.insert(v.to_bits(), self.ops.len() as u32);
        }
        self.ops.push(op);
        (self.ops.len() - 1) as u32
    }

    fn constant(&mut self, v: f64) -> u32 {
        self.push(Op::Const(v))
    }

    fn is_const(&self, r: u32, v: f64) -> bool {
        matches!(self.ops[r as usize], Op::Const(x) if x == v)
    }

    fn node(&mut self, e: Id) -> Result<u32, CompileError> {
        if let Some(&r) = self.memo.get(&e) {
            return Ok(r);
        }
        // children first, iteratively, so deep expressions cannot overflow the stack
        let mut stack = vec![(e, false)];
        while let Some((x, ready)) = stack.pop() {
            if self.memo.contains_key(&x) {
                continue;
            }
            if !ready {
                stack.push((x, true));
                for c in self.cx.children(x) {
                    if !self.memo.contains_key(&c) {
                        stack.push((c, false));
                    }
                }
                continue;
            }
            let r = self.emit(x)?;
            self.memo.insert(x, r);
        }
        Ok(self.memo[&e])
    }

    fn emit(&mut self, e: Id) -> Result<u32, CompileError> {
        let get = |b: &Self, x: Id| b.memo[&x];
        Ok(match self.cx.node(e).clone() {
            Node::Num(q) => self.constant(q.to_f64()),
            Node::Sym(s) => match (self.bind)(s) {
                Some(Binding::Input(slot)) => self.push(Op::Input(slot as u32)),
                Some(Binding::Value(v)) => self.constant(v),
                None => return Err(CompileError::Unbound(self.cx.symbol(s).name.clone())),
            },
            Node::Undefined => return Err(CompileError::Undefined),
            Node::Add(ts) => {
                let mut acc = get(self, ts[0]);
                for &t in &ts[1..] {
                    // a term with a negative coefficient is subtracted
                    let (neg, r) = self.negated(t)?;
                    acc = if neg {
                        self.push(Op::Sub(acc, r))
                    } else {
                        self.push(Op::Add(acc, r))
                    };
                }
                acc
            }
            Node::Mul(fs) => {
                let mut numer: Option<u32> = None;
                let mut denom: Option<u32> = None;
                let mut negate = false;
                for &f in fs.iter() {
                    match self.cx.node(f) {
                        Node::Num(q) if q.to_f64() == -1.0 => negate = !negate,
                        Node::Pow(b, k) if k.is_negative() => {
                            let b = *b;
                            let k = k.neg();
                            let base = self.node(b)?;
                            let p = self.power(base, &k);
                            denom = Some(match denom {
                                None => p,
                                Some(d) => self.push(Op::Mul(d, p)),
                            });
                        }
                        _ => {
                            let r = get(self, f);
                            numer = Some(match numer {
                                None => r,
                                Some(n) => self.push(Op::Mul(n, r)),
                            });
                        }
                    }
                }
                let mut r = match (numer, denom) {
                    (Some(n), None) => n,
                    (Some(n), Some(d)) => self.push(Op::Div(n, d)),
                    (None, Some(d)) => {
                        let one = self.constant(1.0);
                        self.push(Op::Div(one, d))
                    }
                    (None, None) => self.constant(1.0),
                };
                if negate {
                    r = self.push(Op::Neg(r));
                }
                r
            }
            Node::Pow(b, k) => {
                let base = get(self, b);
                self.power(base, &k)
            }
            Node::Fun(f, x) => {
                let a = get(self, x);
                self.push(Op::Fun(f, a))
            }
        })
    }

    /// (true, |t|) when term t has a negative coefficient (so it can be subtracted).
    fn negated(&mut self, t: Id) -> Result<(bool, u32), CompileError> {
        if self.cx.has_negative_sign(t) && !matches!(self.cx.node(t), Node::Add(_)) {
            let cx_free = |b: &mut Self| -> Result<u32, CompileError> {
                // |t| built from t's factors with the coefficient's sign flipped
                match b.cx.node(t).clone() {
                    Node::Num(q) => Ok(b.constant(-q.to_f64())),
                    Node::Mul(fs) => {
                        let coeff = match b.cx.node(fs[0]) {
                            Node::Num(q) => -q.to_f64(),
                            _ => unreachable!("negative sign means a numeric coefficient"),
                        };
                        let mut acc = if coeff == 1.0 {
                            None
                        } else {
                            Some(b.constant(coeff))
                        };
                        for &f in &fs[1..] {
                            let r = match b.cx.node(f) {
                                Node::Pow(base, k) if k.is_negative() => {
                                    let (base, k) = (*base, k.neg());
                                    let base = b.node(base)?;
                                    let p = b.power(base, &k);
                                    let one = b.constant(1.0);
                                    b.push(Op::Div(one, p))
                                }
                                _ => b.memo[&f],
                            };
                            acc = Some(match acc {
                                None => r,
                                Some(a) => b.push(Op::Mul(a, r)),
                            });
                        }
                        Ok(acc.unwrap_or_else(|| b.constant(1.0)))
                    }
                    _ => unreachable!("only numbers and products carry a sign"),
                }
            };
            let r = cx_free(self)?;
            return Ok((true, r));
        }
        Ok((false, self.memo[&t]))
    }

    fn power(&mut self, base: u32, k: &sym::Rational) -> u32 {
        if let Some(n) = k.to_i64().and_then(|n| i32::try_from(n).ok()) {
            if n == 1 {
                return base;
            }
            if n == 2 {
                return self.push(Op::Mul(base, base));
            }
            return self.push(Op::Powi(base, n));
        }
        if *k == sym::Rational::new(1, 2) {
            return self.push(Op::Sqrt(base));
        }
        if self.is_const(base, 1.0) {
            return base;
        }
        self.push(Op::Powf(base, k.to_f64()))
    }
}

impl Program {
    /// Compiles `outputs`; `bind` says where each symbol's value comes from.
    ///
    /// ```
    /// use sim::{Binding, Program};
    /// let mut cx = sym::Context::new();
    /// let e = cx.parse("k*x^2/2 + sin(x)").unwrap();
    /// let (x, k) = (cx.lookup("x").unwrap(), cx.lookup("k").unwrap());
    /// let p = Program::compile(&cx, &[e], &|s| {
    ///     if s == x { Some(Binding::Input(0)) } else if s == k { Some(Binding::Value(4.0)) } else { None }
    /// }).unwrap();
    /// let mut regs = vec![0.0; p.register_count()];
    /// let mut out = [0.0];
    /// p.eval(&[0.5], &mut regs, &mut out);
    /// assert!((out[0] - (0.5 + 0.5f64.sin())).abs() < 1e-15);
    /// ```
    pub fn compile(
        cx: &Context,
        outputs: &[Id],
        bind: &dyn Fn(SymId) -> Option<Binding>,
    ) -> Result<Program, CompileError> {
        let mut b = Builder {
            cx,
            bind,
            ops: Vec::new(),
            memo: HashMap::new(),
            consts: HashMap::new(),
        };
        let outs = outputs
            .iter()
            .map(|&e| b.node(e))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Program {
            ops: b.ops,
            outputs: outs,
        }
        .without_dead_code())
    }

    /// Drops instructions no output depends on (left over from folding) and renumbers.
    fn without_dead_code(self) -> Program {
        let mut live = vec![false; self.ops.len()];
        for &o in &self.outputs {
            live[o as usize] = true;
        }
        for i in (0..self.ops.len()).rev() {
            if !live[i] {
                continue;
            }
            let mut mark = |r: u32| live[r as usize] = true;
            match self.ops[i] {
                Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) => {
                    mark(a);
                    mark(b);
                }
                Op::Neg(a) | Op::Powi(a, _) | Op::Powf(a, _) | Op::Sqrt(a) | Op::Fun(_, a) => {
                    mark(a)
                }
                Op::Const(_) | Op::Input(_) => {}
            }
        }
        let mut new_index = vec![u32::MAX; self.ops.len()];
        let mut ops = Vec::new();
        for (i, op) in self.ops.iter().enumerate() {
            if !live[i] {
                continue;
            }
            let m = |r: u32| new_index[r as usize];
            let op = match *op {
                Op::Add(a, b) => Op::Add(m(a), m(b)),
                Op::Sub(a, b) => Op::Sub(m(a), m(b)),
                Op::Mul(a, b) => Op::Mul(m(a), m(b)),
                Op::Div(a, b) => Op::Div(m(a), m(b)),
                Op::Neg(a) => Op::Neg(m(a)),
                Op::Powi(a, k) => Op::Powi(m(a), k),
                Op::Powf(a, k) => Op::Powf(m(a), k),
                Op::Sqrt(a) => Op::Sqrt(m(a)),
                Op::Fun(f, a) => Op::Fun(f, m(a)),
                other => other,
            };
            new_index[i] = ops.len() as u32;
            ops.push(op);
        }
        let outputs = self
            .outputs
            .iter()
            .map(|&o| new_index[o as usize])
            .collect();
        Program { ops, outputs }
    }

    /// Scratch registers `eval` needs.
    pub fn register_count(&self) -> usize {
        self.ops.len()
    }

    /// Number of outputs.
    pub fn output_count(&self) -> usize {
        self.outputs.len()
    }

    /// Number of arithmetic operations (loads and constants excluded).
    pub fn operation_count(&self) -> usize {
        self.ops
            .iter()
            .filter(|o| !matches!(o, Op::Const(_) | Op::Input(_)))
            .count()
    }

    /// Evaluates the program: `regs` is scratch of [`Program::register_count`]
    /// entries, `out` receives the outputs. Allocates nothing.
    #[inline]
    pub fn eval(&self, inputs: &[f64], regs: &mut [f64], out: &mut [f64]) {
        for (i, op) in self.ops.iter().enumerate() {
            let v = match *op {
                Op::Const(c) => c,
                Op::Input(s) => inputs[s as usize],
                Op::Add(a, b) => regs[a as usize] + regs[b as usize],
                Op::Sub(a, b) => regs[a as usize] - regs[b as usize],
                Op::Mul(a, b) => regs[a as usize] * regs[b as usize],
                Op::Div(a, b) => regs[a as usize] / regs[b as usize],
                Op::Neg(a) => -regs[a as usize],
                Op::Powi(a, k) => regs[a as usize].powi(k),
                Op::Powf(a, k) => regs[a as usize].powf(k),
                Op::Sqrt(a) => regs[a as usize].sqrt(),
                Op::Fun(f, a) => sym::apply_function(f, regs[a as usize]),
            };
            regs[i] = v;
        }
        for (o, &r) in out.iter_mut().zip(&self.outputs) {
            *o = regs[r as usize];
        }
    }
}
