//! The JIT against the interpreter. For small systems the machine code runs the
//! LDLᵀ solve unrolled into the program (as the C backend does) where the
//! interpreter calls the Rust Cholesky, so q̈ agrees to rounding; where both run
//! the same program (the recursive right-hand side's local laws) it agrees bit
//! for bit.

use sim::{RhsChoice, Settings, System};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn states(initial: &[f64], count: usize) -> Vec<Vec<f64>> {
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    (0..count)
        .map(|_| {
            initial
                .iter()
                .map(|&v| {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    v + ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.4
                })
                .chain([0.0])
                .collect()
        })
        .collect()
}

#[test]
fn jit_and_interpreter_agree_on_every_example() {
    let mut entries: Vec<_> = std::fs::read_dir(format!("{ROOT}/examples"))
        .expect("examples")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "lag"))
        .collect();
    entries.sort();
    assert!(entries.len() >= 17);
    for path in entries {
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        let text = std::fs::read_to_string(&path).expect("reads");
        let mut f = model::read_model(&name, &text).expect("reads");
        let d = mech::derive(&mut f.model).expect("derives");
        for rhs in [RhsChoice::Dense, RhsChoice::Auto] {
            let settings = Settings {
                rhs,
                ..Settings::default()
            };
            let mut interp = System::compile(&mut f.model, &d, &settings).expect("compiles");
            let mut jit = System::compile(&mut f.model, &d, &settings).expect("compiles");
            jit.use_jit().unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(jit.is_native());
            for y in states(interp.initial(), 5) {
                let a = interp.accelerations(0.4, &y).map(|_| interp.qdd().to_vec());
                let b = jit.accelerations(0.4, &y).map(|_| jit.qdd().to_vec());
                match (a, b) {
                    (Ok(a), Ok(b)) => {
                        let scale = a.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                        for (x, y) in a.iter().zip(&b) {
                            assert!(
                                (x - y).abs() <= 1e-12 * scale,
                                "{name} ({}): {a:?} against {b:?}",
                                jit.rhs_kind()
                            );
                        }
                    }
                    (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{name}"),
                    (a, b) => panic!("{name}: {a:?} against {b:?}"),
                }
            }
        }
    }
}

#[test]
fn a_jitted_chain_simulates_as_the_interpreted_one() {
    let text = model::generate::chain(12);
    let mut f = model::read_model("chain12.lag", &text).expect("reads");
    let d = mech::derive_energies(&mut f.model).expect("energies");
    let run = |jit: bool, f: &mut model::ModelFile| {
        let mut sys = System::compile_tree(&mut f.model, &d, &Settings::default()).expect("a tree");
        if jit {
            sys.use_jit().expect("jit");
        }
        let mut sink = sim::VecSink::default();
        let opts = sim::Options {
            t_end: 2.0,
            dt_out: 0.1,
            ..sim::Options::default()
        };
        sim::simulate(&mut sys, &opts, &mut sink).expect("simulates");
        sink
    };
    let (a, b) = (run(false, &mut f), run(true, &mut f));
    assert_eq!(a.columns, b.columns);
    assert_eq!(a.rows.len(), b.rows.len());
    for (ra, rb) in a.rows.iter().zip(&b.rows) {
        let (ra, rb): (Vec<u64>, Vec<u64>) = (
            ra.iter().map(|v| v.to_bits()).collect(),
            rb.iter().map(|v| v.to_bits()).collect(),
        );
        assert_eq!(ra, rb);
    }
}
