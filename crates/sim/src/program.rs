//! A flat register program compiled from expressions: the evaluator of the hot
//! loop. One instruction per DAG node (hash-consing already shared every common
//! subexpression), constants folded at compile time, no allocation, no hashing
//! and no symbolic work per evaluation.
//!
//! Register file: `[inputs | constants | results]`. Inputs are copied in at each
//! evaluation, constants are written once by [`Program::registers`], and each
//! instruction writes the next result register.

use std::collections::HashMap;
use sym::{Context, Func, Id, Node, SymId};

/// An operation; operands are register indices.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    Powi(u32, i32),
    Powf(u32, f64),
    Sqrt(u32),
    Sin(u32),
    Cos(u32),
    Tan(u32),
    Exp(u32),
    Ln(u32),
    Abs(u32),
    Sign(u32),
}

/// An operand of a [`Program::listing`] instruction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Operand {
    /// The program's input slot.
    Input(usize),
    /// A number.
    Constant(f64),
    /// The result of an earlier instruction (by its index).
    Temp(usize),
}

/// The functions a listing calls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Function {
    /// √x.
    Sqrt,
    /// sin x.
    Sin,
    /// cos x.
    Cos,
    /// tan x.
    Tan,
    /// eˣ.
    Exp,
    /// ln x.
    Ln,
    /// |x|.
    Abs,
    /// sgn x (−1, 0, 1).
    Sign,
}

/// One instruction of a [`Program::listing`]; it defines the next temporary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Instruction {
    /// a + b.
    Add(Operand, Operand),
    /// a − b.
    Sub(Operand, Operand),
    /// a · b.
    Mul(Operand, Operand),
    /// a / b.
    Div(Operand, Operand),
    /// −a.
    Neg(Operand),
    /// aᵏ, k an integer.
    Powi(Operand, i32),
    /// aᵏ, k a fraction.
    Powf(Operand, f64),
    /// f(a).
    Call(Function, Operand),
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

/// An operand during compilation, before registers are numbered.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Val {
    Input(u32),
    Const(f64),
    Op(u32),
}

/// A compiled program: `eval(inputs) -> outputs`.
#[derive(Clone, Debug)]
pub struct Program {
    n_inputs: usize,
    constants: Vec<f64>,
    ops: Vec<Op>,
    outputs: Vec<u32>,
    /// Instructions and outputs of the first stage (see [`Program::compile_staged`]).
    stage1_ops: usize,
    stage1_outputs: usize,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum RawOp {
    Bin(u8, Val, Val),
    Un(u8, Val),
    Powi(Val, i32),
    Powf(Val, f64),
}

struct Builder<'a> {
    cx: &'a Context,
    bind: &'a dyn Fn(SymId) -> Option<Binding>,
    ops: Vec<RawOp>,
    memo: HashMap<Id, Val>,
    /// Value numbering of instructions: the same operation on the same operands
    /// is computed once (shares partial products such as sin θ₁·cos θ₂ that the
    /// flattened expression DAG does not hold as nodes).
    numbering: HashMap<(u8, u64, u64, u64), Val>,
    max_input: usize,
}

fn val_key(v: Val) -> u64 {
    match v {
        Val::Input(i) => i as u64,
        Val::Op(i) => (1 << 62) | i as u64,
        Val::Const(c) => c.to_bits() ^ (1 << 63),
    }
}

const ADD: u8 = 0;
const SUB: u8 = 1;
const MUL: u8 = 2;
const DIV: u8 = 3;
const NEG: u8 = 10;
const SQRT: u8 = 11;

fn unary_code(f: Func) -> u8 {
    match f {
        Func::Sin => 20,
        Func::Cos => 21,
        Func::Tan => 22,
        Func::Exp => 23,
        Func::Ln => 24,
        Func::Abs => 25,
        Func::Sign => 26,
    }
}

fn unary_apply(code: u8, x: f64) -> f64 {
    match code {
        NEG => -x,
        SQRT => x.sqrt(),
        20 => x.sin(),
        21 => x.cos(),
        22 => x.tan(),
        23 => x.exp(),
        24 => x.ln(),
        25 => x.abs(),
        _ => sym::sign(x),
    }
}

impl<'a> Builder<'a> {
    fn new(cx: &'a Context, bind: &'a dyn Fn(SymId) -> Option<Binding>) -> Builder<'a> {
        Builder {
            cx,
            bind,
            ops: Vec::new(),
            memo: HashMap::new(),
            numbering: HashMap::new(),
            max_input: 0,
        }
    }

    fn push(&mut self, op: RawOp) -> Val {
        // fold operations on constants
        let folded = match op {
            RawOp::Bin(code, Val::Const(a), Val::Const(b)) => Some(match code {
                ADD => a + b,
                SUB => a - b,
                MUL => a * b,
                _ => a / b,
            }),
            RawOp::Un(code, Val::Const(a)) => Some(unary_apply(code, a)),
            RawOp::Powi(Val::Const(a), k) => Some(a.powi(k)),
            RawOp::Powf(Val::Const(a), k) => Some(a.powf(k)),
            _ => None,
        };
        if let Some(v) = folded {
            return Val::Const(v);
        }
        let key = match op {
            // commutative: one order of the operands
            RawOp::Bin(code @ (ADD | MUL), a, b) => {
                let (x, y) = (val_key(a), val_key(b));
                (code, x.min(y), x.max(y), 0)
            }
            RawOp::Bin(code, a, b) => (code, val_key(a), val_key(b), 0),
            RawOp::Un(code, a) => (100 + code, val_key(a), 0, 0),
            RawOp::Powi(a, k) => (200, val_key(a), k as u64, 0),
            RawOp::Powf(a, k) => (201, val_key(a), k.to_bits(), 0),
        };
        if let Some(&v) = self.numbering.get(&key) {
            return v;
        }
        self.ops.push(op);
        let v = Val::Op((self.ops.len() - 1) as u32);
        self.numbering.insert(key, v);
        v
    }

    fn bin(&mut self, code: u8, a: Val, b: Val) -> Val {
        // identities that keep instructions out of the loop
        match (code, a, b) {
            (MUL, Val::Const(c), x) | (MUL, x, Val::Const(c)) if c == 1.0 => x,
            (MUL, Val::Const(c), x) | (MUL, x, Val::Const(c)) if c == -1.0 => {
                self.push(RawOp::Un(NEG, x))
            }
            (ADD, Val::Const(c), x) | (ADD, x, Val::Const(c)) if c == 0.0 => x,
            // structural zeros of M (and of its factor) drop out of the solve
            (MUL, Val::Const(c), _) | (MUL, _, Val::Const(c)) if c == 0.0 => Val::Const(0.0),
            (SUB, x, Val::Const(0.0)) => x,
            _ => self.push(RawOp::Bin(code, a, b)),
        }
    }

    fn node(&mut self, e: Id) -> Result<Val, CompileError> {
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

    /// A term as (sign, magnitude): the numeric coefficient's sign is pulled out
    /// so that sums subtract instead of negating.
    fn term(&mut self, t: Id) -> Result<(bool, Val), CompileError> {
        match self.cx.node(t) {
            Node::Num(q) if q.is_negative() => Ok((true, Val::Const(-q.to_f64()))),
            Node::Mul(fs) => {
                let fs = fs.clone();
                let (neg, v) = self.product(&fs)?;
                Ok((neg, v))
            }
            _ => Ok((false, self.memo[&t])),
        }
    }

    /// A product with its constant factors folded into one coefficient; returns
    /// (negative, |product|).
    fn product(&mut self, fs: &[Id]) -> Result<(bool, Val), CompileError> {
        let mut coeff = 1.0;
        let mut numer: Option<Val> = None;
        let mut denom: Option<Val> = None;
        for &f in fs {
            let (base, inverse) = match self.cx.node(f) {
                Node::Pow(b, k) if k.is_negative() => {
                    let (b, k) = (*b, k.neg());
                    let base = self.node(b)?;
                    (self.power(base, &k), true)
                }
                _ => (self.memo[&f], false),
            };
            match (base, inverse) {
                (Val::Const(c), false) => coeff *= c,
                (Val::Const(c), true) => coeff /= c,
                (v, false) => numer = Some(numer.map_or(v, |n| self.bin(MUL, n, v))),
                (v, true) => denom = Some(denom.map_or(v, |d| self.bin(MUL, d, v))),
            }
        }
        let negative = coeff < 0.0;
        let c = Val::Const(coeff.abs());
        let mut r = match numer {
            Some(n) => self.bin(MUL, c, n),
            None => c,
        };
        if let Some(d) = denom {
            r = self.bin(DIV, r, d);
        }
        Ok((negative, r))
    }

    fn emit(&mut self, e: Id) -> Result<Val, CompileError> {
        Ok(match self.cx.node(e).clone() {
            Node::Num(q) => Val::Const(q.to_f64()),
            Node::Sym(s) => match (self.bind)(s) {
                Some(Binding::Input(slot)) => {
                    self.max_input = self.max_input.max(slot + 1);
                    Val::Input(slot as u32)
                }
                Some(Binding::Value(v)) => Val::Const(v),
                None => return Err(CompileError::Unbound(self.cx.symbol(s).name.clone())),
            },
            Node::Undefined => return Err(CompileError::Undefined),
            Node::Add(ts) => {
                let mut positive: Option<Val> = None;
                let mut negative: Vec<Val> = Vec::new();
                for &t in ts.iter() {
                    let (neg, v) = self.term(t)?;
                    if neg {
                        negative.push(v);
                    } else {
                        positive = Some(positive.map_or(v, |p| self.bin(ADD, p, v)));
                    }
                }
                match positive {
                    Some(mut acc) => {
                        for v in negative {
                            acc = self.bin(SUB, acc, v);
                        }
                        acc
                    }
                    None => {
                        let mut acc = negative[0];
                        for &v in &negative[1..] {
                            acc = self.bin(ADD, acc, v);
                        }
                        self.push(RawOp::Un(NEG, acc))
                    }
                }
            }
            Node::Mul(fs) => {
                let (neg, v) = self.product(&fs)?;
                if neg {
                    self.push(RawOp::Un(NEG, v))
                } else {
                    v
                }
            }
            Node::Pow(b, k) => {
                let base = self.memo[&b];
                self.power(base, &k)
            }
            Node::Fun(f, x) => {
                let a = self.memo[&x];
                self.push(RawOp::Un(unary_code(f), a))
            }
        })
    }

    fn power(&mut self, base: Val, k: &sym::Rational) -> Val {
        if let Some(n) = k.to_i64().and_then(|n| i32::try_from(n).ok()) {
            return match n {
                1 => base,
                2 => self.bin(MUL, base, base),
                -1 => self.bin(DIV, Val::Const(1.0), base),
                _ => self.push(RawOp::Powi(base, n)),
            };
        }
        if *k == sym::Rational::new(1, 2) {
            return self.push(RawOp::Un(SQRT, base));
        }
        self.push(RawOp::Powf(base, k.to_f64()))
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
    /// let mut regs = p.registers();
    /// let mut out = [0.0];
    /// p.eval(&[0.5], &mut regs, &mut out);
    /// assert!((out[0] - (0.5 + 0.5f64.sin())).abs() < 1e-15);
    /// ```
    pub fn compile(
        cx: &Context,
        outputs: &[Id],
        bind: &dyn Fn(SymId) -> Option<Binding>,
    ) -> Result<Program, CompileError> {
        Self::compile_staged(cx, outputs, &[], bind)
    }

    /// Compiles two stages into one program: [`Program::eval_first`] computes only
    /// `first` (and what it needs); [`Program::eval_rest`] then computes `rest`,
    /// reusing every subexpression of the first stage. The right-hand side uses it
    /// so that the power of the nonconservative forces costs only what it adds to
    /// M and f.
    pub fn compile_staged(
        cx: &Context,
        first: &[Id],
        rest: &[Id],
        bind: &dyn Fn(SymId) -> Option<Binding>,
    ) -> Result<Program, CompileError> {
        let mut b = Builder::new(cx, bind);
        let mut outs = first
            .iter()
            .map(|&e| b.node(e))
            .collect::<Result<Vec<_>, _>>()?;
        let split = b.ops.len();
        for &e in rest {
            outs.push(b.node(e)?);
        }
        Ok(Self::assemble(b.ops, outs, b.max_input, split, first.len()))
    }

    /// Compiles the symmetric positive definite system M q̈ = f with its LDLᵀ solve
    /// unrolled into the program (M given row-major, n×n, only its lower triangle
    /// read). Outputs of the first stage: q̈ (n), then the pivots D (n), then the
    /// diagonal of M (n) — the caller checks the pivots against the diagonal for
    /// singularity. `rest` is a second stage as in [`Program::compile_staged`].
    /// Constant entries of M fold, so the solve costs only what the configuration
    /// dependence needs.
    pub fn compile_solved(
        cx: &Context,
        mass: &[Id],
        forcing: &[Id],
        rest: &[Id],
        bind: &dyn Fn(SymId) -> Option<Binding>,
    ) -> Result<Program, CompileError> {
        let n = forcing.len();
        let mut b = Builder::new(cx, bind);
        let mut m = vec![Val::Const(0.0); n * n];
        for i in 0..n {
            for j in 0..=i {
                m[i * n + j] = b.node(mass[i * n + j])?;
            }
        }
        let f = forcing
            .iter()
            .map(|&e| b.node(e))
            .collect::<Result<Vec<_>, _>>()?;
        let mut l = vec![Val::Const(0.0); n * n];
        let mut d = vec![Val::Const(0.0); n];
        for j in 0..n {
            let mut dj = m[j * n + j];
            for k in 0..j {
                let ljk = l[j * n + k];
                let t = b.bin(MUL, ljk, ljk);
                let t = b.bin(MUL, t, d[k]);
                dj = b.bin(SUB, dj, t);
            }
            d[j] = dj;
            for i in (j + 1)..n {
                let mut s = m[i * n + j];
                for k in 0..j {
                    let t = b.bin(MUL, l[i * n + k], l[j * n + k]);
                    let t = b.bin(MUL, t, d[k]);
                    s = b.bin(SUB, s, t);
                }
                l[i * n + j] = if s == Val::Const(0.0) {
                    s
                } else {
                    b.bin(DIV, s, dj)
                };
            }
        }
        let mut x = f.clone();
        for i in 0..n {
            for k in 0..i {
                if l[i * n + k] != Val::Const(0.0) {
                    let t = b.bin(MUL, l[i * n + k], x[k]);
                    x[i] = b.bin(SUB, x[i], t);
                }
            }
        }
        for i in 0..n {
            x[i] = b.bin(DIV, x[i], d[i]);
        }
        for i in (0..n).rev() {
            for k in (i + 1)..n {
                if l[k * n + i] != Val::Const(0.0) {
                    let t = b.bin(MUL, l[k * n + i], x[k]);
                    x[i] = b.bin(SUB, x[i], t);
                }
            }
        }
        let mut outs: Vec<Val> = x;
        outs.extend(d.iter().copied());
        outs.extend((0..n).map(|i| m[i * n + i]));
        let split = b.ops.len();
        let first_count = outs.len();
        for &e in rest {
            outs.push(b.node(e)?);
        }
        Ok(Self::assemble(b.ops, outs, b.max_input, split, first_count))
    }

    /// Drops instructions no output depends on and numbers the registers.
    fn assemble(
        raw: Vec<RawOp>,
        outs: Vec<Val>,
        n_inputs: usize,
        split: usize,
        stage1_outputs: usize,
    ) -> Program {
        let operands = |op: &RawOp| -> [Option<Val>; 2] {
            match *op {
                RawOp::Bin(_, a, b) => [Some(a), Some(b)],
                RawOp::Un(_, a) | RawOp::Powi(a, _) | RawOp::Powf(a, _) => [Some(a), None],
            }
        };
        let mut live = vec![false; raw.len()];
        for v in &outs {
            if let Val::Op(i) = v {
                live[*i as usize] = true;
            }
        }
        // instructions of the first stage are all created before `split`, and an
        // instruction only uses earlier ones: liveness keeps that order
        for i in (0..raw.len()).rev() {
            if live[i] {
                for v in operands(&raw[i]).into_iter().flatten() {
                    if let Val::Op(j) = v {
                        live[j as usize] = true;
                    }
                }
            }
        }
        // constants used by live instructions or outputs
        let mut constants: Vec<f64> = Vec::new();
        let mut const_index: HashMap<u64, u32> = HashMap::new();
        let mut note_const = |v: Val, constants: &mut Vec<f64>| {
            if let Val::Const(c) = v {
                const_index.entry(c.to_bits()).or_insert_with(|| {
                    constants.push(c);
                    (constants.len() - 1) as u32
                });
            }
        };
        for (i, op) in raw.iter().enumerate() {
            if live[i] {
                for v in operands(op).into_iter().flatten() {
                    note_const(v, &mut constants);
                }
            }
        }
        for &v in &outs {
            note_const(v, &mut constants);
        }
        let n_const = constants.len();
        let base = (n_inputs + n_const) as u32;
        let mut new_index = vec![u32::MAX; raw.len()];
        let mut count = 0u32;
        for (i, l) in live.iter().enumerate() {
            if *l {
                new_index[i] = base + count;
                count += 1;
            }
        }
        let reg = |v: Val| -> u32 {
            match v {
                Val::Input(s) => s,
                Val::Const(c) => n_inputs as u32 + const_index[&c.to_bits()],
                Val::Op(i) => new_index[i as usize],
            }
        };
        let ops = raw
            .iter()
            .enumerate()
            .filter(|(i, _)| live[*i])
            .map(|(_, op)| match *op {
                RawOp::Bin(ADD, a, b) => Op::Add(reg(a), reg(b)),
                RawOp::Bin(SUB, a, b) => Op::Sub(reg(a), reg(b)),
                RawOp::Bin(MUL, a, b) => Op::Mul(reg(a), reg(b)),
                RawOp::Bin(_, a, b) => Op::Div(reg(a), reg(b)),
                RawOp::Powi(a, k) => Op::Powi(reg(a), k),
                RawOp::Powf(a, k) => Op::Powf(reg(a), k),
                RawOp::Un(code, a) => {
                    let a = reg(a);
                    match code {
                        NEG => Op::Neg(a),
                        SQRT => Op::Sqrt(a),
                        20 => Op::Sin(a),
                        21 => Op::Cos(a),
                        22 => Op::Tan(a),
                        23 => Op::Exp(a),
                        24 => Op::Ln(a),
                        25 => Op::Abs(a),
                        _ => Op::Sign(a),
                    }
                }
            })
            .collect();
        let outputs = outs.iter().map(|&v| reg(v)).collect();
        let stage1_ops = live[..split.min(live.len())].iter().filter(|&&l| l).count();
        Program {
            n_inputs,
            constants,
            ops,
            outputs,
            stage1_ops,
            stage1_outputs,
        }
    }

    /// A register file for this program, with its constants in place.
    pub fn registers(&self) -> Vec<f64> {
        let mut r = vec![0.0; self.n_inputs + self.constants.len() + self.ops.len()];
        r[self.n_inputs..self.n_inputs + self.constants.len()].copy_from_slice(&self.constants);
        r
    }

    /// Number of outputs.
    pub fn output_count(&self) -> usize {
        self.outputs.len()
    }

    /// Number of arithmetic instructions.
    pub fn operation_count(&self) -> usize {
        self.ops.len()
    }

    /// Evaluates the whole program. `inputs` must hold at least the slots the
    /// program reads; `regs` must come from [`Program::registers`]. Allocates nothing.
    #[inline]
    pub fn eval(&self, inputs: &[f64], regs: &mut [f64], out: &mut [f64]) {
        self.run(inputs, regs, 0, 0, self.ops.len());
        for (o, &k) in out.iter_mut().zip(&self.outputs) {
            *o = regs[k as usize];
        }
    }

    /// The outputs that change with the inputs, as (output index, register):
    /// the others are constants, written once by [`Program::eval`].
    pub fn varying_outputs(&self) -> Vec<(u32, u32)> {
        let first_op = (self.n_inputs + self.constants.len()) as u32;
        self.outputs
            .iter()
            .enumerate()
            .filter(|&(_, &r)| r >= first_op || (r as usize) < self.n_inputs)
            .map(|(o, &r)| (o as u32, r))
            .collect()
    }

    /// Like [`Program::eval`], copying only the outputs `varying` lists (from
    /// [`Program::varying_outputs`]) into an `out` whose constant outputs an
    /// earlier [`Program::eval`] wrote. Allocates nothing.
    ///
    /// ```
    /// use sim::{Binding, Program};
    /// let mut cx = sym::Context::new();
    /// let (a, b) = (cx.parse("2*x").unwrap(), cx.parse("7").unwrap());
    /// let x = cx.lookup("x").unwrap();
    /// let p = Program::compile(&cx, &[a, b], &|s| (s == x).then_some(Binding::Input(0))).unwrap();
    /// let (mut regs, mut out) = (p.registers(), vec![0.0; 2]);
    /// p.eval(&[1.0], &mut regs, &mut out);
    /// let varying = p.varying_outputs();
    /// assert_eq!(varying.len(), 1);
    /// p.eval_varying(&[3.0], &mut regs, &mut out, &varying);
    /// assert_eq!(out, [6.0, 7.0]);
    /// ```
    #[inline]
    pub fn eval_varying(
        &self,
        inputs: &[f64],
        regs: &mut [f64],
        out: &mut [f64],
        varying: &[(u32, u32)],
    ) {
        self.run(inputs, regs, 0, 0, self.ops.len());
        for &(o, r) in varying {
            out[o as usize] = regs[r as usize];
        }
    }

    /// Evaluates the first stage of a staged program; `out` gets its outputs.
    #[inline]
    pub fn eval_first(&self, inputs: &[f64], regs: &mut [f64], out: &mut [f64]) {
        self.run(inputs, regs, 0, 0, self.stage1_ops);
        for (o, &k) in out.iter_mut().zip(&self.outputs[..self.stage1_outputs]) {
            *o = regs[k as usize];
        }
    }

    /// The program as a straight-line listing, for printing it in another
    /// language: each instruction defines the next temporary.
    ///
    /// ```
    /// use sim::{Binding, Operand, Program};
    /// let mut cx = sym::Context::new();
    /// let e = cx.parse("x*x + sin(x)").unwrap();
    /// let x = cx.lookup("x").unwrap();
    /// let p = Program::compile(&cx, &[e], &|s| (s == x).then_some(Binding::Input(0))).unwrap();
    /// let (code, outputs) = p.listing();
    /// assert!(!code.is_empty());
    /// assert!(matches!(outputs[0], Operand::Temp(_)));
    /// ```
    pub fn listing(&self) -> (Vec<Instruction>, Vec<Operand>) {
        let n_in = self.n_inputs;
        let first = n_in + self.constants.len();
        let operand = |r: u32| -> Operand {
            let r = r as usize;
            if r < n_in {
                Operand::Input(r)
            } else if r < first {
                Operand::Constant(self.constants[r - n_in])
            } else {
                Operand::Temp(r - first)
            }
        };
        let code = self
            .ops
            .iter()
            .map(|op| match *op {
                Op::Add(a, b) => Instruction::Add(operand(a), operand(b)),
                Op::Sub(a, b) => Instruction::Sub(operand(a), operand(b)),
                Op::Mul(a, b) => Instruction::Mul(operand(a), operand(b)),
                Op::Div(a, b) => Instruction::Div(operand(a), operand(b)),
                Op::Neg(a) => Instruction::Neg(operand(a)),
                Op::Powi(a, k) => Instruction::Powi(operand(a), k),
                Op::Powf(a, k) => Instruction::Powf(operand(a), k),
                Op::Sqrt(a) => Instruction::Call(Function::Sqrt, operand(a)),
                Op::Sin(a) => Instruction::Call(Function::Sin, operand(a)),
                Op::Cos(a) => Instruction::Call(Function::Cos, operand(a)),
                Op::Tan(a) => Instruction::Call(Function::Tan, operand(a)),
                Op::Exp(a) => Instruction::Call(Function::Exp, operand(a)),
                Op::Ln(a) => Instruction::Call(Function::Ln, operand(a)),
                Op::Abs(a) => Instruction::Call(Function::Abs, operand(a)),
                Op::Sign(a) => Instruction::Call(Function::Sign, operand(a)),
            })
            .collect();
        let outputs = self.outputs.iter().map(|&o| operand(o)).collect();
        (code, outputs)
    }

    /// Number of instructions of the first stage: the first stage's
    /// instructions are the first this many of [`Program::listing`].
    pub fn first_stage_operation_count(&self) -> usize {
        self.stage1_ops
    }

    /// Number of outputs of the first stage (see [`Program::compile_staged`]).
    pub fn first_stage_output_count(&self) -> usize {
        self.stage1_outputs
    }

    /// Number of input slots the program reads (the first registers).
    pub fn input_count(&self) -> usize {
        self.n_inputs
    }

    /// Like [`Program::eval_first`], with the inputs already written into the
    /// first [`Program::input_count`] registers (saves a copy in the hot loop).
    #[inline]
    pub fn eval_first_prefilled(&self, regs: &mut [f64], out: &mut [f64]) {
        self.run(&[], regs, 1, 0, self.stage1_ops);
        for (o, &k) in out.iter_mut().zip(&self.outputs[..self.stage1_outputs]) {
            *o = regs[k as usize];
        }
    }

    /// Evaluates the rest of a staged program after [`Program::eval_first`] on the
    /// same inputs and registers; `out` gets the remaining outputs.
    #[inline]
    pub fn eval_rest(&self, regs: &mut [f64], out: &mut [f64]) {
        self.run(&[], regs, 1, self.stage1_ops, self.ops.len());
        for (o, &k) in out.iter_mut().zip(&self.outputs[self.stage1_outputs..]) {
            *o = regs[k as usize];
        }
    }

    /// Runs instructions `from..to`; copies the inputs in unless `prefilled` is 1.
    #[inline(always)]
    fn run(&self, inputs: &[f64], regs: &mut [f64], prefilled: u8, from: usize, to: usize) {
        let n_in = self.n_inputs;
        let first = n_in + self.constants.len();
        // the one check that makes the unchecked accesses below sound: every operand
        // index is below `first + ops.len()` by construction (`assemble`)
        assert!(
            regs.len() >= first + self.ops.len(),
            "register file from another program"
        );
        if prefilled == 0 {
            regs[..n_in].copy_from_slice(&inputs[..n_in]);
        }
        let r = regs.as_mut_ptr();
        // SAFETY: `assemble` numbers every operand below the instruction's own
        // result register, and the assert above bounds the file.
        let get = |i: u32| unsafe { *r.add(i as usize) };
        for (i, op) in self.ops[from..to].iter().enumerate() {
            let v = match *op {
                Op::Add(a, b) => get(a) + get(b),
                Op::Sub(a, b) => get(a) - get(b),
                Op::Mul(a, b) => get(a) * get(b),
                Op::Div(a, b) => get(a) / get(b),
                Op::Neg(a) => -get(a),
                Op::Powi(a, k) => get(a).powi(k),
                Op::Powf(a, k) => get(a).powf(k),
                Op::Sqrt(a) => get(a).sqrt(),
                Op::Sin(a) => get(a).sin(),
                Op::Cos(a) => get(a).cos(),
                Op::Tan(a) => get(a).tan(),
                Op::Exp(a) => get(a).exp(),
                Op::Ln(a) => get(a).ln(),
                Op::Abs(a) => get(a).abs(),
                Op::Sign(a) => sym::sign(get(a)),
            };
            // SAFETY: first + from + i < first + ops.len() ≤ regs.len().
            unsafe { *r.add(first + from + i) = v };
        }
    }
}
