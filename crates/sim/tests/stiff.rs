//! A stiff model as users write them — a chain of three bobs hanging from
//! stiff, heavily damped springs (k = 10⁶ N/m) — integrated by the implicit
//! Radau IIA method against the explicit Dormand–Prince methods: the same motion
//! (to 1e-8 of a tight DOP853 reference), in a fraction of the evaluations.

const CHAIN: &str = "parameter m = 0.1 unit kg
parameter k = 1e6 unit N/m
parameter c = 1000 unit N*s/m
parameter l = 0.3 unit m
parameter g = 9.81 unit m/s^2
coordinate x1 = 0.3 unit m
coordinate y1 = 0 unit m
coordinate x2 = 0.6 unit m
coordinate y2 = 0 unit m
coordinate x3 = 0.9 unit m
coordinate y3 = 0 unit m
point o on ground at (0, 0)
particle b1 mass m at (x1, y1)
particle b2 mass m at (x2, y2)
particle b3 mass m at (x3, y3)
point p1 on b1 at (x1, y1)
point p2 on b2 at (x2, y2)
point p3 on b3 at (x3, y3)
spring stiffness k between o p1 length l
spring stiffness k between p1 p2 length l
spring stiffness k between p2 p3 length l
damper coefficient c between o p1
damper coefficient c between p1 p2
damper coefficient c between p2 p3
gravity g
";

/// The final state and the right-hand-side evaluations of a 1 s run.
fn run(method: sim::Method, rtol: f64, atol: f64) -> (Vec<f64>, u64) {
    let mut f = model::read_model("stiff_chain.lag", CHAIN).unwrap();
    let d = mech::derive(&mut f.model).unwrap();
    let mut sys = sim::System::compile(&mut f.model, &d, &Default::default()).unwrap();
    let opts = sim::Options {
        t_end: 1.0,
        dt_out: 0.5,
        rtol,
        atol,
        method,
        ..Default::default()
    };
    let mut rows = sim::VecSink::default();
    let s = sim::simulate(&mut sys, &opts, &mut rows).unwrap();
    let last = rows.rows.last().unwrap();
    (last[1..13].to_vec(), s.stats.evaluations)
}

#[test]
fn radau5_follows_a_stiff_chain_in_a_tenth_of_the_evaluations() {
    // the reference: DOP853 at a tolerance far below the comparison's
    let (reference, _) = run(sim::Method::DOP853, 1e-13, 1e-15);
    let (radau, radau_evals) = run(sim::Method::RADAU5, 1e-10, 1e-12);
    let (dopri, dopri_evals) = run(sim::Method::DOPRI5, 1e-10, 1e-12);
    let worst = |a: &[f64]| {
        a.iter()
            .zip(&reference)
            .map(|(x, r)| (x - r).abs())
            .fold(0.0, f64::max)
    };
    assert!(worst(&radau) < 1e-8, "radau5 off by {}", worst(&radau));
    assert!(worst(&dopri) < 1e-8, "dopri5 off by {}", worst(&dopri));
    eprintln!("stiff chain, 1 s: radau5 {radau_evals} evaluations, dopri5 {dopri_evals}");
    assert!(
        radau_evals * 10 <= dopri_evals,
        "radau5 {radau_evals} evaluations against dopri5 {dopri_evals}"
    );
    // the chain fell and swung through to the other side: not a trivial rest state
    assert!(reference[0] < -0.2, "{reference:?}");
}
