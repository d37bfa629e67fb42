//! Derives the N-link benchmark model repeatedly (for profilers):
//! `cargo run --release -p lagrange-bench --example derive_profile -- N REPS`
fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(2);
    let reps: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100);
    let text = model::generate::chain(n);
    let t0 = std::time::Instant::now();
    for _ in 0..reps {
        let mut f = model::read_model("c.lag", &text).expect("reads");
        let d = mech::derive(&mut f.model).expect("derives");
        std::hint::black_box(&d);
    }
    println!(
        "N={n}: {:.1} µs per derivation",
        t0.elapsed().as_secs_f64() / reps as f64 * 1e6
    );
}
