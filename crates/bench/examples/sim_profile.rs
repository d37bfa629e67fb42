//! Runs the N-link benchmark simulation many times (for profilers):
//! `cargo run --release -p lagrange-bench --example sim_profile -- N REPS`
fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let reps: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100);
    let native = args.next().is_some_and(|a| a == "native");
    let text = model::generate::chain(n);
    let mut f = model::read_model("c.lag", &text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    let opts = sim::Options {
        t_end: 10.0,
        dt_out: 10.0,
        rtol: 1e-8,
        atol: 1e-10,
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let mut evals = 0;
    for _ in 0..reps {
        let mut sys =
            sim::System::compile(&mut f.model, &d, &Default::default()).expect("compiles");
        if native {
            sys.use_native(&codegen::native_source, None)
                .expect("a C compiler");
        }
        let mut sink = sim::VecSink::default();
        let s = sim::simulate(&mut sys, &opts, &mut sink).expect("runs");
        evals = s.stats.evaluations;
    }
    let per = t0.elapsed().as_secs_f64() / reps as f64;
    println!(
        "N={n}: {:.1} µs per 10 s run, {evals} evaluations, {:.1} ns per evaluation",
        per * 1e6,
        per / evals as f64 * 1e9
    );
}
