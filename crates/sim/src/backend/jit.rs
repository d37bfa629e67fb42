//! Machine code for a register program without a system compiler: the
//! program's straight-line listing translated to Cranelift IR and compiled in
//! memory, in milliseconds. Same interface and results (up to rounding) as the
//! interpreter and the C backend ([`crate::NativeProgram`]); calls to sin, cos,
//! tan, exp, ln and powers go to Rust's own functions.

use crate::program::{Function, Instruction, Operand, Program};
use cranelift_codegen::ir::{types, AbiParam, InstBuilder, MemFlagsData, Value};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{default_libcall_names, Linkage, Module};
use std::time::{Duration, Instant};

type Entry = unsafe extern "C" fn(*const f64, *mut f64);

/// A register program compiled to machine code in this process.
pub struct JitProgram {
    /// Owns the code `entry` points into.
    _module: JITModule,
    entry: Entry,
    inputs: usize,
    outputs: usize,
    /// How long the translation and compilation took.
    pub compile_time: Duration,
}

// SAFETY: the compiled function is pure (reads `inputs`, writes `out`, calls only
// the pure functions below) and the module is never changed after finalizing:
// nothing reachable from `&JitProgram` mutates, so threads may share and call it.
unsafe impl Send for JitProgram {}
unsafe impl Sync for JitProgram {}

extern "C" fn sin(x: f64) -> f64 {
    x.sin()
}
extern "C" fn cos(x: f64) -> f64 {
    x.cos()
}
extern "C" fn tan(x: f64) -> f64 {
    x.tan()
}
extern "C" fn exp(x: f64) -> f64 {
    x.exp()
}
extern "C" fn ln(x: f64) -> f64 {
    x.ln()
}
extern "C" fn sign(x: f64) -> f64 {
    sym::sign(x)
}
extern "C" fn powi(x: f64, k: i32) -> f64 {
    x.powi(k)
}
extern "C" fn powf(x: f64, k: f64) -> f64 {
    x.powf(k)
}

/// The helpers of one f64 argument the compiled code calls, by name, in the
/// order `Function` maps to them (`Sin` = 0 … `Sign` = 5).
const UNARY_HELPERS: [(&str, extern "C" fn(f64) -> f64); 6] = [
    ("lg_sin", sin),
    ("lg_cos", cos),
    ("lg_tan", tan),
    ("lg_exp", exp),
    ("lg_ln", ln),
    ("lg_sign", sign),
];

/// A JIT module for this machine's ISA, optimizing for speed, with the
/// math helpers the compiled code calls registered.
fn jit_module() -> Result<JITModule, String> {
    let mut flags = settings::builder();
    for (k, v) in [
        ("opt_level", "speed"),
        ("is_pic", "false"),
        ("use_colocated_libcalls", "false"),
    ] {
        flags
            .set(k, v)
            .map_err(|e| format!("cranelift setting {k}: {e}"))?;
    }
    let isa = cranelift_native::builder()
        .map_err(|e| format!("no JIT for this machine: {e}"))?
        .finish(settings::Flags::new(flags))
        .map_err(|e| format!("no JIT for this machine: {e}"))?;
    let mut jb = JITBuilder::with_isa(isa, default_libcall_names());
    for (name, f) in UNARY_HELPERS {
        jb.symbol(name, f as *const u8);
    }
    jb.symbol("lg_powi", powi as *const u8);
    jb.symbol("lg_powf", powf as *const u8);
    Ok(JITModule::new(jb))
}

impl JitProgram {
    /// Compiles every output of `program`.
    ///
    /// ```
    /// use sim::{Binding, JitProgram, Program};
    /// let mut cx = sym::Context::new();
    /// let e = cx.parse("x^2*sin(x) + 1/x").unwrap();
    /// let x = cx.lookup("x").unwrap();
    /// let p = Program::compile(&cx, &[e], &|s| (s == x).then_some(Binding::Input(0))).unwrap();
    /// let jit = JitProgram::build(&p).unwrap();
    /// let mut out = [0.0];
    /// jit.eval_all(&[0.7], &mut out);
    /// assert!((out[0] - (0.49 * 0.7f64.sin() + 1.0 / 0.7)).abs() < 1e-15);
    /// ```
    pub fn build(program: &Program) -> Result<JitProgram, String> {
        let t0 = Instant::now();
        let unary = UNARY_HELPERS;
        let mut module = jit_module()?;
        let ptr = module.target_config().pointer_type();
        let fail = |e: cranelift_module::ModuleError| format!("the JIT failed: {e}");

        // signatures of the helpers: f64 → f64, (f64, i32) → f64, (f64, f64) → f64
        let mut sig1 = module.make_signature();
        sig1.params.push(AbiParam::new(types::F64));
        sig1.returns.push(AbiParam::new(types::F64));
        let mut sig_powi = module.make_signature();
        sig_powi.params.push(AbiParam::new(types::F64));
        sig_powi.params.push(AbiParam::new(types::I32));
        sig_powi.returns.push(AbiParam::new(types::F64));
        let mut sig_powf = sig1.clone();
        sig_powf.params.push(AbiParam::new(types::F64));
        let mut declare = |name: &str, sig| {
            module
                .declare_function(name, Linkage::Import, sig)
                .map_err(fail)
        };
        let helper_ids: Vec<_> = unary
            .iter()
            .map(|(name, _)| declare(name, &sig1))
            .collect::<Result<_, _>>()?;
        let powi_id = declare("lg_powi", &sig_powi)?;
        let powf_id = declare("lg_powf", &sig_powf)?;

        let mut ctx = module.make_context();
        ctx.func.signature.params.push(AbiParam::new(ptr));
        ctx.func.signature.params.push(AbiParam::new(ptr));
        let mut fctx = FunctionBuilderContext::new();
        let mut b = FunctionBuilder::new(&mut ctx.func, &mut fctx);
        let helpers: Vec<_> = helper_ids
            .iter()
            .map(|&id| module.declare_func_in_func(id, b.func))
            .collect();
        let powi_ref = module.declare_func_in_func(powi_id, b.func);
        let powf_ref = module.declare_func_in_func(powf_id, b.func);
        let block = b.create_block();
        b.append_block_params_for_function_params(block);
        b.switch_to_block(block);
        b.seal_block(block);
        let (input_ptr, out_ptr) = (b.block_params(block)[0], b.block_params(block)[1]);
        let flags = MemFlagsData::trusted();
        let (code, outputs) = program.listing();
        let n_inputs = program.input_count();
        let mut inputs: Vec<Option<Value>> = vec![None; n_inputs];
        let mut temps: Vec<Value> = Vec::with_capacity(code.len());
        let mut operand = |b: &mut FunctionBuilder, temps: &[Value], o: Operand| -> Value {
            match o {
                Operand::Temp(i) => temps[i],
                Operand::Constant(c) => b.ins().f64const(c),
                Operand::Input(i) => *inputs[i].get_or_insert_with(|| {
                    b.ins().load(types::F64, flags, input_ptr, (8 * i) as i32)
                }),
            }
        };
        for ins in &code {
            let v = match *ins {
                Instruction::Add(x, y) => {
                    let (x, y) = (operand(&mut b, &temps, x), operand(&mut b, &temps, y));
                    b.ins().fadd(x, y)
                }
                Instruction::Sub(x, y) => {
                    let (x, y) = (operand(&mut b, &temps, x), operand(&mut b, &temps, y));
                    b.ins().fsub(x, y)
                }
                Instruction::Mul(x, y) => {
                    let (x, y) = (operand(&mut b, &temps, x), operand(&mut b, &temps, y));
                    b.ins().fmul(x, y)
                }
                Instruction::Div(x, y) => {
                    let (x, y) = (operand(&mut b, &temps, x), operand(&mut b, &temps, y));
                    b.ins().fdiv(x, y)
                }
                Instruction::Neg(x) => {
                    let x = operand(&mut b, &temps, x);
                    b.ins().fneg(x)
                }
                Instruction::Powi(x, k) => {
                    let x = operand(&mut b, &temps, x);
                    let k = b.ins().iconst(types::I32, k as i64);
                    let call = b.ins().call(powi_ref, &[x, k]);
                    b.inst_results(call)[0]
                }
                Instruction::Powf(x, k) => {
                    let x = operand(&mut b, &temps, x);
                    let k = b.ins().f64const(k);
                    let call = b.ins().call(powf_ref, &[x, k]);
                    b.inst_results(call)[0]
                }
                Instruction::Call(f, x) => {
                    let x = operand(&mut b, &temps, x);
                    let helper = match f {
                        Function::Sqrt => {
                            temps.push(b.ins().sqrt(x));
                            continue;
                        }
                        Function::Abs => {
                            temps.push(b.ins().fabs(x));
                            continue;
                        }
                        Function::Sin => 0,
                        Function::Cos => 1,
                        Function::Tan => 2,
                        Function::Exp => 3,
                        Function::Ln => 4,
                        Function::Sign => 5,
                    };
                    let call = b.ins().call(helpers[helper], &[x]);
                    b.inst_results(call)[0]
                }
            };
            temps.push(v);
        }
        for (j, &o) in outputs.iter().enumerate() {
            let v = operand(&mut b, &temps, o);
            b.ins().store(flags, v, out_ptr, (8 * j) as i32);
        }
        b.ins().return_(&[]);
        b.finalize(module.target_config());
        let id = module
            .declare_function("program", Linkage::Export, &ctx.func.signature)
            .map_err(fail)?;
        module.define_function(id, &mut ctx).map_err(fail)?;
        module.clear_context(&mut ctx);
        module.finalize_definitions().map_err(fail)?;
        let code = module.get_finalized_function(id);
        // SAFETY: `code` is the function just compiled with the signature
        // (pointer, pointer) → (), the C calling convention of this target.
        let entry: Entry = unsafe { std::mem::transmute::<*const u8, Entry>(code) };
        Ok(JitProgram {
            _module: module,
            entry,
            inputs: n_inputs,
            outputs: outputs.len(),
            compile_time: t0.elapsed(),
        })
    }

    /// Every output. Panics if `inputs` or `out` is shorter than the program's
    /// input slots or outputs.
    #[inline]
    pub fn eval_all(&self, inputs: &[f64], out: &mut [f64]) {
        assert!(inputs.len() >= self.inputs && out.len() >= self.outputs);
        // SAFETY: the compiled code reads `self.inputs` slots and writes
        // `self.outputs` values; both slices were checked to be long enough.
        unsafe { (self.entry)(inputs.as_ptr(), out.as_mut_ptr()) }
    }
}
