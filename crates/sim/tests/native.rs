//! The natively compiled M-and-f program agrees with the interpreter (when a C
//! compiler is installed; otherwise the test says loudly that it compared nothing,
//! and fails under CI).

use sim::{Options, Settings, System, VecSink};

fn system(text: &str) -> System {
    let mut f = model::read_model("t.lag", text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    System::compile(&mut f.model, &d, &Settings::default()).expect("compiles")
}

#[test]
fn native_and_interpreted_evaluations_agree() {
    let chain = model::generate::chain(3);
    let coulomb = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/cart_pendulum_coulomb.lag"
    ))
    .unwrap();
    for text in [chain.as_str(), coulomb.as_str()] {
        let mut a = system(text);
        let mut b = system(text);
        if let Err(e) = b.use_native() {
            assert!(
                std::env::var_os("CI").is_none(),
                "no native backend under CI: {e}"
            );
            eprintln!("SKIPPED: no native backend here ({e}), so nothing was compared");
            return;
        }
        assert!(b.is_native() && !a.is_native());
        let mut y = a.initial().to_vec();
        y.push(0.0);
        let (mut da, mut db) = (vec![0.0; y.len()], vec![0.0; y.len()]);
        for step in 0..5 {
            let t = 0.1 * step as f64;
            y[1] += 0.07;
            a.rhs(t, &y, &mut da).unwrap();
            b.rhs(t, &y, &mut db).unwrap();
            for (x, z) in da.iter().zip(&db) {
                assert!((x - z).abs() <= 1e-12 * (1.0 + x.abs()), "{x} vs {z}");
            }
        }
        // and whole runs agree to the integration tolerance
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
