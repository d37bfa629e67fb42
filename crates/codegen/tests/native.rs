//! The simulator's native back end runs C printed by codegen's C target
//! (`codegen::native_source`): on the same program it gives the interpreter's
//! results to the bit, and a system switched to it agrees with the interpreted
//! one to 1e-12 (the machine program unrolls the solve of M q̈ = f that the
//! interpreter does by LDLᵀ at run time). Without a C compiler the tests say
//! so loudly, and fail under CI.

mod tools;

use sim::{Binding, NativeProgram, Options, Program, Settings, System, VecSink};
use std::collections::HashMap;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// Every shipped example that generated code takes (no friction, no
/// constraints), and chains of 1, 3 and 8 links.
fn models() -> Vec<(String, String)> {
    let mut v = Vec::new();
    let mut paths: Vec<_> = std::fs::read_dir(format!("{ROOT}/examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "lag"))
        .collect();
    paths.sort();
    for p in paths {
        let text = std::fs::read_to_string(&p).unwrap();
        let mut f = model::read_model(&p.to_string_lossy(), &text).unwrap();
        let d = mech::derive(&mut f.model).unwrap();
        if d.frictions.is_empty() && d.constraints.is_empty() {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            v.push((name, text));
        }
    }
    // the examples of docs/codegen.md's kind are all there
    for name in ["double_pendulum", "heavy_top", "cart_pendulum_forced"] {
        assert!(v.iter().any(|(n, _)| n == name), "{name} is taken");
    }
    for links in [1, 3, 8] {
        v.push((format!("chain{links}"), model::generate::chain(links)));
    }
    v
}

/// A small deterministic generator.
struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Same bits, or both NaN (a NaN's payload is not a result).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Builds `program` natively from codegen's printer and compares both stages
/// with the interpreter at `states` (each a full input vector), bit for bit.
fn bit_identical(what: &str, program: &Program, states: &[Vec<f64>]) {
    let native = NativeProgram::build_source(&codegen::native_source(program), program, None)
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let (mut regs, n_out) = (program.registers(), program.output_count());
    let n_first = program.first_stage_output_count();
    for (k, x) in states.iter().enumerate() {
        let (mut ours, mut theirs) = (vec![0.0; n_out], vec![0.0; n_out]);
        program.eval(x, &mut regs, &mut ours);
        native.eval_all(x, &mut theirs);
        for (i, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            assert!(same(*a, *b), "{what} state {k} output {i}: {a:e} vs {b:e}");
        }
        let (mut ours, mut theirs) = (vec![0.0; n_first], vec![0.0; n_first]);
        program.eval_first(x, &mut regs, &mut ours);
        native.eval_first(x, &mut theirs);
        for (i, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            assert!(
                same(*a, *b),
                "{what} state {k} first-stage output {i}: {a:e} vs {b:e}"
            );
        }
    }
}

/// M and f with the LDLᵀ solve unrolled (`Program::compile_solved`, what the
/// native right-hand side runs), T and V as its second stage; the state
/// `[t | q | q̇ | inputs and their rates]`, the parameters folded in.
fn solved_program(model: &mut mech::Model, d: &mech::Derivation) -> Program {
    let values = model.parameter_values(&[]);
    let n = model.coordinates.len();
    let mut slots: HashMap<sym::SymId, usize> = HashMap::new();
    slots.insert(model.cx.time(), 0);
    for (i, c) in model.coordinates.iter().enumerate() {
        slots.insert(c.symbol, 1 + i);
        slots.insert(c.velocity, 1 + n + i);
    }
    for input in model.inputs.clone() {
        let (mut s, mut depth) = (Some(input.symbol), 0);
        while let (Some(x), true) = (s, depth < 3) {
            let next = slots.len();
            slots.insert(x, next);
            s = model.cx.derivative_symbol_of(x);
            depth += 1;
        }
    }
    let mut expand = |es: Vec<sym::Id>| -> Vec<sym::Id> {
        es.into_iter()
            .map(|e| model.expand_definitions(e))
            .collect()
    };
    let mass = expand(d.mass_matrix.iter().flatten().copied().collect());
    let forcing = expand(d.forcing.clone());
    let rest = expand(vec![d.kinetic_energy, d.potential_energy]);
    let bind = |s: sym::SymId| -> Option<Binding> {
        slots
            .get(&s)
            .map(|&i| Binding::Input(i))
            .or_else(|| values.get(&s).map(|&v| Binding::Value(v)))
    };
    Program::compile_solved(&model.cx, &mass, &forcing, &rest, &bind).unwrap()
}

#[test]
fn native_code_from_codegens_printer_is_the_interpreter_to_the_bit() {
    let test = "native_code_from_codegens_printer_is_the_interpreter_to_the_bit";
    if tools::cc(test).is_none() {
        return;
    }
    for (name, text) in models() {
        let mut f = model::read_model(&format!("{name}.lag"), &text).unwrap();
        let d = mech::derive(&mut f.model).unwrap();
        let sys = codegen::system(&mut f.model, &d).unwrap();
        let mut rng = Lcg(0x1a6_2a9e ^ name.len() as u64);
        // M and f, and the Jacobian program, at random states with the model's parameters
        let states: Vec<Vec<f64>> = (0..5)
            .map(|_| {
                (0..sys.dynamics.input_count().max(sys.jacobian.input_count()))
                    .map(|slot| match sys.slot(slot) {
                        codegen::Slot::P(j) => sys.parameters[j].value,
                        codegen::Slot::Time => rng.uniform(0.0, 2.0),
                        _ => rng.uniform(-1.2, 1.2),
                    })
                    .collect()
            })
            .collect();
        bit_identical(&format!("{name}: M and f"), &sys.dynamics, &states);
        bit_identical(&format!("{name}: the Jacobian"), &sys.jacobian, &states);
        let solved = solved_program(&mut f.model, &d);
        let states: Vec<Vec<f64>> = (0..5)
            .map(|_| {
                (0..solved.input_count())
                    .map(|_| rng.uniform(-1.2, 1.2))
                    .collect()
            })
            .collect();
        bit_identical(&format!("{name}: the solved system"), &solved, &states);
    }
}

#[test]
fn every_operation_is_printed_as_the_interpreter_computes_it() {
    let test = "every_operation_is_printed_as_the_interpreter_computes_it";
    if tools::cc(test).is_none() {
        return;
    }
    // negative and large integer powers (squarings, then the reciprocal),
    // fractional powers, every function, sgn of ±0 and NaN, a two-stage program
    let mut cx = sym::Context::new();
    let first = [
        "x^(-3)",
        "y^(-7)",
        "x^13",
        "(x*y)^(2/3)",
        "sqrt(y)",
        "sin(x) + cos(y) + tan(x*y)",
        "exp(x) - ln(y)",
        "abs(x) * sign(x) + sign(y - y)",
    ];
    let rest = ["x^(-2) + y^(-5)", "sign(y) * x^(-9)"];
    let parse = |cx: &mut sym::Context, v: &[&str]| -> Vec<sym::Id> {
        v.iter().map(|e| cx.parse(e).unwrap()).collect()
    };
    let (first, rest) = (parse(&mut cx, &first), parse(&mut cx, &rest));
    let (x, y) = (cx.lookup("x").unwrap(), cx.lookup("y").unwrap());
    let bind = |s| {
        (s == x)
            .then_some(Binding::Input(0))
            .or((s == y).then_some(Binding::Input(1)))
    };
    let program = Program::compile_staged(&cx, &first, &rest, &bind).unwrap();
    let mut rng = Lcg(7);
    let mut states: Vec<Vec<f64>> = vec![
        vec![0.0, -0.0],
        vec![-0.0, 0.0],
        vec![f64::NAN, 1.5],
        vec![-1.7, -2.3],
        vec![1e-3, 1e3],
    ];
    states.extend((0..40).map(|_| vec![rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)]));
    bit_identical("every operation", &program, &states);
}

#[test]
fn a_system_on_native_code_agrees_with_the_interpreter() {
    let test = "a_system_on_native_code_agrees_with_the_interpreter";
    if tools::cc(test).is_none() {
        return;
    }
    for (name, text) in models() {
        let mut f = model::read_model(&format!("{name}.lag"), &text).unwrap();
        let d = mech::derive(&mut f.model).unwrap();
        let mut a = System::compile(&mut f.model, &d, &Settings::default()).unwrap();
        let mut b = System::compile(&mut f.model, &d, &Settings::default()).unwrap();
        b.use_native(&codegen::native_source, None)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(b.is_native() && !a.is_native(), "{name}");
        let mut rng = Lcg(0x5eed ^ name.len() as u64);
        let len = a.initial().len() + 1;
        for _ in 0..5 {
            let t = rng.uniform(0.0, 2.0);
            let mut y: Vec<f64> = (0..len - 1).map(|_| rng.uniform(-1.0, 1.0)).collect();
            y.push(0.0);
            let (mut da, mut db) = (vec![0.0; len], vec![0.0; len]);
            a.rhs(t, &y, &mut da).unwrap();
            b.rhs(t, &y, &mut db).unwrap();
            for (i, (x, z)) in da.iter().zip(&db).enumerate() {
                assert!(
                    (x - z).abs() <= 1e-12 * (1.0 + x.abs()),
                    "{name} ({}) ydot[{i}]: {x} vs {z}",
                    a.rhs_kind()
                );
            }
        }
    }
}

#[test]
fn native_and_interpreted_runs_agree() {
    let test = "native_and_interpreted_runs_agree";
    if tools::cc(test).is_none() {
        return;
    }
    let chain = model::generate::chain(3);
    let coulomb =
        std::fs::read_to_string(format!("{ROOT}/examples/cart_pendulum_coulomb.lag")).unwrap();
    for text in [chain.as_str(), coulomb.as_str()] {
        let mut f = model::read_model("t.lag", text).unwrap();
        let d = mech::derive(&mut f.model).unwrap();
        let mut a = System::compile(&mut f.model, &d, &Settings::default()).unwrap();
        let mut b = System::compile(&mut f.model, &d, &Settings::default()).unwrap();
        b.use_native(&codegen::native_source, None).unwrap();
        let opts = Options {
            t_end: 2.0,
            dt_out: 0.5,
            rtol: 1e-10,
            atol: 1e-12,
            ..Options::default()
        };
        let (mut sa, mut sb) = (VecSink::default(), VecSink::default());
        sim::simulate(&mut a, &opts, &mut sa).unwrap();
        sim::simulate(&mut b, &opts, &mut sb).unwrap();
        let (ra, rb) = (sa.rows.last().unwrap(), sb.rows.last().unwrap());
        for (x, z) in ra.iter().zip(rb) {
            assert!((x - z).abs() <= 1e-7 * (1.0 + x.abs()), "{x} vs {z}");
        }
    }
}
