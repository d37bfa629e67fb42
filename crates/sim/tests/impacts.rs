//! Impacts and unilateral contact against closed forms, each derived here
//! independently of the code under test: the bouncing ball's flights by
//! constant-acceleration kinematics, the pendulum on a wall by energy
//! conservation and the complete elliptic integral (values from mpmath), the
//! rods' post-impact rates from the impulse–momentum equations solved by hand
//! (and again by SymPy), the block's lift-off from Newton's law along the normal.

use sim::{EventKind, Method, Options, Settings, System, VecSink};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn example(name: &str) -> String {
    std::fs::read_to_string(format!("{ROOT}/examples/{name}.lag")).expect("example exists")
}

fn simulate(text: &str, t_end: f64, dt_out: f64) -> (VecSink, sim::Summary) {
    let mut f = model::read_model("m.lag", text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    let r = mech::check(&mut f.model, &d, &Default::default());
    assert!(r.passed(), "check: {:?} {:?}", r.equations, r.impacts);
    // the impact law too, against Newton–Euler in impulsive form
    assert_eq!(r.impacts.len(), f.model.coordinates.len());
    let mut sys = System::compile(&mut f.model, &d, &Settings::default()).expect("compiles");
    let opts = Options {
        t_end,
        dt_out,
        rtol: 1e-12,
        atol: 1e-13,
        method: Method::DOP853,
        ..Options::default()
    };
    let mut sink = VecSink::default();
    let summary = sim::simulate(&mut sys, &opts, &mut sink).expect("simulates");
    (sink, summary)
}

fn col(s: &VecSink, name: &str) -> Vec<f64> {
    s.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

/// The times of the events of `kind`.
fn times(summary: &sim::Summary, kind: EventKind) -> Vec<f64> {
    summary
        .events
        .iter()
        .filter(|e| e.kind == kind)
        .map(|e| e.t)
        .collect()
}

/// The rows just before and just after the jump at `t`: the run writes one
/// row before an impact and one after, both at its time.
fn jump_rows(s: &VecSink, t: f64) -> (usize, usize) {
    let ts = col(s, "t");
    let i = ts
        .iter()
        .position(|&x| x == t)
        .unwrap_or_else(|| panic!("no row at the impact t = {t}"));
    assert_eq!(ts[i + 1], t, "a second row at the impact t = {t}");
    (i, i + 1)
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: {a} vs {b} (off by {:e})",
        a - b
    );
}

#[test]
fn a_bouncing_ball_rises_to_h_e_to_the_2n_and_rests_at_t_infinity() {
    // examples/bouncing_ball.lag: m = 0.1, g = 9.81, e = 0.8, h = 1, from rest
    let (m, g, e, h): (f64, f64, f64, f64) = (0.1, 9.81, 0.8, 1.0);
    let (s, summary) = simulate(&example("bouncing_ball"), 5.0, 0.01);
    assert!(summary.max_energy_balance_error <= 1e-8, "{summary:?}");
    // free fall: t₁ = √(2h/g), arriving at v₁ = g t₁; the n-th impact sends it up
    // at eⁿ v₁, which takes it to (eⁿ v₁)²/(2g) = h e^(2n) and back in 2 eⁿ v₁/g
    let t1 = (2.0 * h / g).sqrt();
    let v1 = g * t1;
    let impacts = times(&summary, EventKind::Impact);
    assert!(impacts.len() > 40, "{} impacts", impacts.len());
    let (y, yd) = (col(&s, "y"), col(&s, "y_dot"));
    let impulse = col(&s, "impulse_floor");
    let mut expected_t = t1;
    for (n, &t) in impacts.iter().enumerate().take(30) {
        let n = n as i32 + 1;
        close(t, expected_t, 1e-9, &format!("impact {n}'s time"));
        let (before, after) = jump_rows(&s, t);
        close(y[after], 0.0, 1e-12, "the gap at the impact");
        let apex = y[after] + yd[after] * yd[after] / (2.0 * g);
        close(apex, h * e.powi(2 * n), 1e-9, &format!("apex {n}"));
        close(yd[after], -e * yd[before], 1e-12, "Newton's law");
        // the impulse is the momentum's jump, m (1 + e) eⁿ⁻¹ v₁
        close(
            impulse[after],
            m * (1.0 + e) * e.powi(n - 1) * v1,
            1e-10,
            &format!("impulse {n}"),
        );
        expected_t += 2.0 * e.powi(n) * v1 / g;
    }
    // the flights sum to t∞ = t₁ + 2 t₁ (e + e² + …) = t₁ (1 + e)/(1 − e)
    let t_inf = t1 * (1.0 + e) / (1.0 - e);
    let zeno = times(&summary, EventKind::Zeno);
    assert_eq!(zeno.len(), 1, "{:?}", summary.events.last());
    assert!(
        zeno[0] <= t_inf + 1e-12,
        "rests at {} after t∞ = {t_inf}",
        zeno[0]
    );
    close(zeno[0], t_inf, 1e-9, "the Zeno time");
    let touches = times(&summary, EventKind::Touch);
    assert!(touches.is_empty(), "grazes at {touches:?}");
    assert!(
        summary.notes.iter().any(|n| n.contains("Zeno")),
        "{:?}",
        summary.notes
    );
    // after it, it rests: no gap, no rate, the floor holding m g
    let (ts, lambda, mode) = (col(&s, "t"), col(&s, "lambda_floor"), col(&s, "mode_floor"));
    for i in (0..ts.len()).filter(|&i| ts[i] > t_inf + 1e-6) {
        close(y[i], 0.0, 1e-12, "the gap at rest");
        close(yd[i], 0.0, 1e-12, "the rate at rest");
        close(lambda[i], m * g, 1e-12, "the normal force at rest");
        assert_eq!(mode[i], 1.0, "resting at t = {}", ts[i]);
    }
}

#[test]
fn the_zeno_time_is_reached_to_1e_9_with_e_one_half() {
    // with e = 1/2 the unresolved tail after the last bounce is shorter than
    // the resolution: t∞ = 3 t₁
    let text = example("bouncing_ball").replace("e = 0.8", "e = 0.5");
    let (s, summary) = simulate(&text, 3.0, 0.1);
    let t_inf = 3.0 * (2.0 / 9.81f64).sqrt();
    let zeno = times(&summary, EventKind::Zeno);
    assert_eq!(zeno.len(), 1, "{:?}", summary.events);
    close(zeno[0], t_inf, 1e-9, "the Zeno time");
    assert!(summary.max_energy_balance_error <= 1e-8);
    // the energy lost is all of it: E = 0 at rest, W_nc = −m g h
    let (e, w) = (col(&s, "E"), col(&s, "W_nc"));
    close(*e.last().expect("rows"), 0.0, 1e-12, "E at rest");
    close(*w.last().expect("rows"), -0.1 * 9.81, 1e-12, "W_nc at rest");
}

#[test]
fn a_pendulum_on_a_wall_rebounds_with_minus_e_times_its_rate() {
    // examples/pendulum_wall.lag: m = 1, l = 1, g = 9.81, e = 0.7, θ₀ = 0.5
    let (m, l, g, e, th0) = (1.0, 1.0, 9.81, 0.7, 0.5f64);
    let (s, summary) = simulate(&example("pendulum_wall"), 3.0, 0.01);
    assert!(summary.max_energy_balance_error <= 1e-8, "{summary:?}");
    // the impact times: a quarter period from θ₀, √(l/g) K(sin²(θ₀/2)), then a
    // half period 2 √(l/g) K(sin²(θ₁/2)) of the amplitude θ₁ after the rebound,
    // 1 − cos θ₁ = e² (1 − cos θ₀); K the complete elliptic integral of the
    // first kind (mpmath.ellipk with the parameter m = k², 30 digits)
    let impacts = times(&summary, EventKind::Impact);
    assert_eq!(impacts.len(), 3, "{:?}", summary.events);
    close(impacts[0], 0.509_466_978_789_542_2, 1e-9, "first impact");
    close(impacts[1], 1.520_150_717_306_442_4, 1e-9, "second impact");
    let (th, thd, en, w) = (
        col(&s, "th"),
        col(&s, "th_dot"),
        col(&s, "E"),
        col(&s, "W_nc"),
    );
    // energy: ½ m l² θ̇² = m g l (1 − cos θ₀) at θ = 0
    let mut arriving = -(2.0 * g * (1.0 - th0.cos()) / l).sqrt();
    for &t in &impacts {
        let (before, after) = jump_rows(&s, t);
        close(th[before], 0.0, 1e-12, "at the wall");
        close(thd[before], arriving, 1e-8, "the rate arriving");
        close(thd[after], -e * thd[before], 1e-12, "the rebound −e θ̇⁻");
        // T⁻ − T⁺ = ½ m l² θ̇⁻² (1 − e²), taken by W_nc
        let lost = 0.5 * m * l * l * thd[before].powi(2) * (1.0 - e * e);
        close(en[before] - en[after], lost, 1e-12, "the energy lost");
        close(w[before] - w[after], lost, 1e-12, "W_nc's jump");
        // it swings back to the wall with the speed it left at
        arriving *= e;
    }
}

/// A uniform rod (mass m = 2, length L = 1.5) moving in the plane, its centre at
/// (x, y), at angle th; `points` declares its contact points and contacts.
fn rod(x_rate: f64, y0: f64, th0: f64, points: &str) -> String {
    format!(
        "parameter m = 2\nparameter L = 1.5\nparameter g = 9.81\nparameter e = 0.6\n\
         coordinate x = 0 rate {x_rate}\ncoordinate y = {y0} rate 0\ncoordinate th = {th0} rate 0\n\
         body rod mass m inertia m*L^2/12 at (x, y) angle th\n{points}gravity g\n"
    )
}

#[test]
fn a_rod_falling_flat_onto_two_supports_strikes_both_together() {
    // supports under the points a = 0.3 left and b = 0.5 right of the centre
    let (m, e, a, b) = (2.0, 0.6, 0.3, 0.5);
    let points = "point left on rod at (x - 0.3*cos(th), y - 0.3*sin(th))\n\
                  point right on rod at (x + 0.5*cos(th), y + 0.5*sin(th))\n\
                  contact left_support: left on ground line (1, 0) restitution e\n\
                  contact right_support: right on ground line (1, 0) restitution e\n";
    let (s, summary) = simulate(&rod(0.7, 0.4, 0.0, points), 0.5, 0.01);
    assert!(summary.max_energy_balance_error <= 1e-8, "{summary:?}");
    let impacts = times(&summary, EventKind::Impact);
    // one event: both gaps close at the instant √(2·0.4/g), solved together
    assert_eq!(impacts.len(), 1, "{:?}", summary.events);
    close(impacts[0], (0.8f64 / 9.81).sqrt(), 1e-9, "the impact time");
    let (before, after) = jump_rows(&s, impacts[0]);
    // m (v⁺ − v⁻) = Λ₁ + Λ₂, I ω⁺ = −a Λ₁ + b Λ₂, and Newton's law at both
    // points, v⁺ ∓ … ω⁺ = e v: ω⁺ = 0, v_y⁺ = −e v_y⁻, Λ₁ = m (1 + e) v b/(a + b),
    // Λ₂ = m (1 + e) v a/(a + b), both ≥ 0 (by hand; SymPy's solve agrees)
    let (xd, yd, thd) = (col(&s, "x_dot"), col(&s, "y_dot"), col(&s, "th_dot"));
    let v = -yd[before];
    close(xd[after], 0.7, 1e-12, "ẋ⁺");
    close(yd[after], e * v, 1e-12, "ẏ⁺");
    close(thd[after], 0.0, 1e-12, "θ̇⁺");
    let (l1, l2) = (
        col(&s, "impulse_left_support"),
        col(&s, "impulse_right_support"),
    );
    close(l1[after], m * (1.0 + e) * v * b / (a + b), 1e-12, "Λ left");
    close(l2[after], m * (1.0 + e) * v * a / (a + b), 1e-12, "Λ right");
    // one after the other would have set the rod turning: W = 1/m + a²/I alone
    // at the left gives ω = −a Λ/I ≠ 0
}

#[test]
fn a_rod_striking_one_corner_turns_as_the_impulse_momentum_equations_say() {
    let (m, l, e) = (2.0, 1.5, 0.6);
    let points = "point corner on rod at (x - L/2*cos(th), y - L/2*sin(th))\n\
                  contact floor: corner on ground line (1, 0) restitution e\n";
    let (s, summary) = simulate(&rod(0.0, 0.9, 0.5, points), 0.5, 0.01);
    assert!(summary.max_energy_balance_error <= 1e-8, "{summary:?}");
    let impacts = times(&summary, EventKind::Impact);
    assert_eq!(impacts.len(), 1, "{:?}", summary.events);
    let (before, after) = jump_rows(&s, impacts[0]);
    let (th, xd, yd, thd) = (
        col(&s, "th"),
        col(&s, "x_dot"),
        col(&s, "y_dot"),
        col(&s, "th_dot"),
    );
    // the corner at r = (−(L/2) cos θ, −(L/2) sin θ) from the centre; its
    // normal velocity ẏ + θ̇ r_x. With Λ up at it: m Δẋ = 0, m Δẏ = Λ,
    // I Δθ̇ = r_x Λ, I = m L²/12, and ẏ⁺ + θ̇⁺ r_x = −e (ẏ⁻ + θ̇⁻ r_x). Falling
    // without turning (θ̇⁻ = 0, ẏ⁻ = −v): Λ = (1 + e) m v/(1 + 3 cos²θ),
    // ẏ⁺ = v (e − 3 cos²θ)/(1 + 3 cos²θ), θ̇⁺ = −6 (1 + e) v cos θ/(L (1 + 3 cos²θ))
    // (by hand; SymPy's solve agrees)
    close(thd[before], 0.0, 1e-12, "θ̇⁻");
    let (c, v) = (th[before].cos(), -yd[before]);
    let den = 1.0 + 3.0 * c * c;
    close(xd[after], 0.0, 1e-12, "ẋ⁺");
    close(yd[after], v * (e - 3.0 * c * c) / den, 1e-12, "ẏ⁺");
    close(
        thd[after],
        -6.0 * (1.0 + e) * v * c / (l * den),
        1e-12,
        "θ̇⁺",
    );
    let impulse = col(&s, "impulse_floor");
    close(impulse[after], (1.0 + e) * m * v / den, 1e-12, "Λ");
}

#[test]
fn a_block_lifts_off_when_its_normal_force_would_pull() {
    // a block of m = 2 resting on the floor, sliding at 1 m/s, pulled up by
    // F = k t (k = 4): the floor pushes λ = m g − k t until t* = m g/k, when the
    // block lets go; after it, m ÿ = k t − m g: y = k (t − t*)³/(6 m)
    let (m, g, k) = (2.0, 9.81, 4.0);
    let text = "parameter m = 2\nparameter g = 9.81\nparameter k = 4\n\
                coordinate x = 0 rate 1\ncoordinate y = 0 rate 0\n\
                particle block mass m at (x, y)\n\
                point centre on block at (x, y)\n\
                contact floor: centre on ground line (1, 0) restitution 0\n\
                force (0, k*t) at centre\ngravity g\n";
    let (s, summary) = simulate(text, 8.0, 0.05);
    assert!(summary.max_energy_balance_error <= 1e-8, "{summary:?}");
    let t_star = m * g / k;
    let lift = times(&summary, EventKind::LiftOff);
    assert_eq!(lift.len(), 1, "{:?}", summary.events);
    close(lift[0], t_star, 1e-9, "the lift-off time");
    let (ts, x, y) = (col(&s, "t"), col(&s, "x"), col(&s, "y"));
    let (lambda, mode) = (col(&s, "lambda_floor"), col(&s, "mode_floor"));
    for i in 0..ts.len() {
        let t = ts[i];
        close(x[i], t, 1e-10, "x");
        if t < t_star - 1e-9 {
            close(lambda[i], m * g - k * t, 1e-10, "λ");
            close(y[i], 0.0, 1e-12, "y resting");
            assert_eq!(mode[i], 1.0, "resting at t = {t}");
        } else if t > t_star + 1e-9 {
            close(lambda[i], 0.0, 0.0, "λ open");
            let d = t - t_star;
            close(y[i], k * d * d * d / (6.0 * m), 1e-9, "y in flight");
            assert_eq!(mode[i], 0.0, "open at t = {t}");
        }
    }
}

#[test]
fn a_rimless_wheel_settles_on_the_limit_cycle_of_its_return_map() {
    // examples/rimless_wheel.lag: m = 1, I = 0.1, l = 1, g = 9.81, γ = 0.08,
    // 2α = π/4, started at 1.3 rad/s where the cycle has 1.54
    let (m, i, l, g, gamma) = (1.0, 0.1, 1.0, 9.81, 0.08f64);
    let alpha = std::f64::consts::PI / 8.0;
    let (s, summary) = simulate(&example("rimless_wheel"), 25.0, 0.05);
    assert!(summary.max_energy_balance_error <= 1e-8, "{summary:?}");
    // at an impact the new foot takes the whole impulse, so the angular momentum
    // about it is kept: (I + m l² cos 2α) ω⁻ = (I + m l²) ω⁺, the spokes 2α apart
    let j = i + m * l * l;
    let eta = (i + m * l * l * (2.0 * alpha).cos()) / j;
    // pivoting on a foot from γ − α to γ + α off the vertical the hub drops
    // l (cos(γ − α) − cos(γ + α)) = 2 l sin α sin γ: ½ J ω⁻² = ½ J ω⁺² + m g 2 l sin α sin γ
    let gain = 4.0 * m * g * l * alpha.sin() * gamma.sin() / j;
    // the return map ω⁻ₙ₊₁² = η² ω⁻ₙ² + gain has its fixed point at gain/(1 − η²)
    let cycle = (gain / (1.0 - eta * eta)).sqrt();
    let impacts = times(&summary, EventKind::Impact);
    assert!(impacts.len() >= 25, "{:?}", summary.events);
    let thd = col(&s, "th_dot");
    let mut previous: Option<f64> = None;
    for &t in &impacts {
        let (before, after) = jump_rows(&s, t);
        close(thd[after] / thd[before], eta, 1e-9, "ω⁺/ω⁻");
        let w = thd[before].abs();
        if let Some(p) = previous {
            close(w * w, eta * eta * p * p + gain, 1e-8, "the return map");
        }
        previous = Some(w);
    }
    // from 1.3 rad/s the distance to the cycle shrinks by η² per step
    let last = previous.expect("impacts");
    close(last, cycle, 1e-6, "the limit cycle's rate before impact");
}

#[test]
fn derive_s_impact_law_of_the_corner_is_the_hand_one_and_check_catches_a_wrong_one() {
    let points = "point corner on rod at (x - L/2*cos(th), y - L/2*sin(th))\n\
                  contact floor: corner on ground line (1, 0) restitution e\n";
    let mut f = model::read_model("m.lag", &rod(0.0, 0.9, 0.5, points)).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    let law = d.contacts[0].impact.clone().expect("solved symbolically");
    // the state before: turning at 0.3 rad/s, moving at (0.2, −2.5), at θ = 0.5
    let (m, l, e, th, xd, yd, thd) = (2.0, 1.5, 0.6, 0.5f64, 0.2, -2.5, 0.3);
    let at = [
        ("m", m),
        ("L", l),
        ("e", e),
        ("g", 9.81),
        ("th", th),
        ("x_dot", xd),
        ("y_dot", yd),
        ("th_dot", thd),
        ("x", 0.0),
        ("y", 0.9),
    ];
    let value = |x| f.model.cx.eval_named(x, &at);
    // by hand (the test above, with θ̇⁻ ≠ 0): v⁻ = ẏ⁻ + θ̇⁻ r_x, r_x = −(L/2) cos θ,
    // W = 1/m + r_x²/I, Λ = −(1 + e) v⁻/W, Δẏ = Λ/m, Δθ̇ = r_x Λ/I
    let i = m * l * l / 12.0;
    let rx = -0.5 * l * th.cos();
    let v = yd + thd * rx;
    let w = 1.0 / m + rx * rx / i;
    let impulse = -(1.0 + e) * v / w;
    close(value(law.inverse_mass), w, 1e-12, "W");
    close(value(law.impulse), impulse, 1e-12, "Λ");
    let after = [xd, yd + impulse / m, thd + rx * impulse / i];
    for (k, want) in after.iter().enumerate() {
        close(value(law.rates_after[k]), *want, 1e-12, "q̇⁺");
    }
    let kinetic = |r: [f64; 3]| 0.5 * m * (r[0] * r[0] + r[1] * r[1]) + 0.5 * i * r[2] * r[2];
    close(
        value(law.energy_lost),
        kinetic([xd, yd, thd]) - kinetic(after),
        1e-12,
        "T⁻ − T⁺",
    );
    // check compares M Δq̇ = Jᵀ Λ with each body's momentum jump: a wrong row fails
    let r = mech::check(&mut f.model, &d, &Default::default());
    assert!(r.impacts.iter().all(|c| c.agrees), "{:?}", r.impacts);
    let mut wrong = d.clone();
    let two = f.model.cx.int(2);
    wrong.contacts[0].jacobian[2] = f.model.cx.mul2(two, wrong.contacts[0].jacobian[2]);
    let r = mech::check(&mut f.model, &wrong, &Default::default());
    assert!(!r.passed());
    let disagree: Vec<&str> = r
        .impacts
        .iter()
        .filter(|c| !c.agrees)
        .map(|c| c.coordinate.as_str())
        .collect();
    assert_eq!(disagree, ["th"], "{:?}", r.impacts);
}

#[test]
fn a_block_sliding_on_a_rough_floor_stops_where_coulomb_says() {
    // m = 0.5 resting on the floor, sliding at v₀ = 3 with μ = 0.2: the floor
    // pushes λ = m g, friction −μ m g decelerates it, so it sticks at
    // t* = v₀/(μ g) after v₀²/(2 μ g) and stays
    let (m, g, mu, v0) = (0.5, 9.81, 0.2, 3.0);
    let text = "parameter m = 0.5\nparameter g = 9.81\nparameter e = 0.5\nparameter mu = 0.2\n\
                coordinate x = 0 rate 3\ncoordinate y = 0 rate 0\n\
                particle ball mass m at (x, y)\npoint c on ball at (x, y)\n\
                contact floor: c on ground line (1, 0) restitution e friction mu\ngravity g\n";
    let (s, summary) = simulate(text, 3.0, 0.05);
    assert!(summary.max_energy_balance_error <= 1e-8, "{summary:?}");
    let stick = times(&summary, EventKind::Stick);
    assert_eq!(stick.len(), 1, "{:?}", summary.events);
    let t_star = v0 / (mu * g);
    close(stick[0], t_star, 1e-9, "the time it sticks");
    let (ts, x, mode) = (col(&s, "t"), col(&s, "x"), col(&s, "mode_floor"));
    let (lambda, lambda_t) = (col(&s, "lambda_floor"), col(&s, "lambda_t_floor"));
    for i in 0..ts.len() {
        let t = ts[i].min(t_star);
        close(x[i], v0 * t - 0.5 * mu * g * t * t, 1e-9, "x");
        close(lambda[i], m * g, 1e-12, "λ");
        let (want_t, want_mode) = if ts[i] < t_star - 1e-9 {
            (-mu * m * g, 2.0)
        } else {
            (0.0, 1.0)
        };
        if (ts[i] - t_star).abs() > 1e-9 {
            close(lambda_t[i], want_t, 1e-12, "λ_t");
            assert_eq!(mode[i], want_mode, "at t = {}", ts[i]);
        }
    }
}

#[test]
fn a_ball_bouncing_on_a_rough_floor_slides_out_its_bounces_then_sticks() {
    // the ball above, dropped from h = 1 moving at v₀ = 3, e = 1/2: each impact
    // takes μ Λ/m = μ (1 + e) |ẏ⁻| off ẋ while it slides through it (Coulomb's
    // law on the tangential impulse); |ẏ⁻| = eⁿ v₁ sum to v₁/(1 − e), so it
    // arrives at t∞ = t₁ (1 + e)/(1 − e) with ẋ∞ = v₀ − μ (1 + e) v₁/(1 − e) > 0,
    // then slides to a stop μ g later
    let (g, e, mu, v0): (f64, f64, f64, f64) = (9.81, 0.5, 0.2, 3.0);
    let text = "parameter m = 0.5\nparameter g = 9.81\nparameter e = 0.5\nparameter mu = 0.2\n\
                coordinate x = 0 rate 3\ncoordinate y = 1 rate 0\n\
                particle ball mass m at (x, y)\npoint c on ball at (x, y)\n\
                contact floor: c on ground line (1, 0) restitution e friction mu\ngravity g\n";
    let (s, summary) = simulate(text, 3.0, 0.05);
    assert!(summary.max_energy_balance_error <= 1e-8, "{summary:?}");
    let t1 = (2.0 / g).sqrt();
    let v1 = g * t1;
    let impacts = times(&summary, EventKind::Impact);
    let xd = col(&s, "x_dot");
    let mut before = v0;
    for (n, &t) in impacts.iter().enumerate().take(10) {
        let (_, after) = jump_rows(&s, t);
        let lost = mu * (1.0 + e) * e.powi(n as i32) * v1;
        close(
            xd[after],
            before - lost,
            1e-9,
            &format!("ẋ after impact {}", n + 1),
        );
        before -= lost;
    }
    let t_inf = t1 * (1.0 + e) / (1.0 - e);
    let x_inf_rate = v0 - mu * (1.0 + e) * v1 / (1.0 - e);
    // x∞ = v₀ t₁ + Σₙ 2 eⁿ t₁ ẋₙ with ẋₙ = v₀ − μ (1 + e) v₁ (1 − eⁿ)/(1 − e)
    let x_inf = v0 * t1
        + 2.0
            * t1
            * (v0 * e / (1.0 - e)
                - mu * (1.0 + e) * v1 / (1.0 - e) * (e / (1.0 - e) - e * e / (1.0 - e * e)));
    let zeno = times(&summary, EventKind::Zeno);
    assert_eq!(zeno.len(), 1, "{:?}", summary.events.last());
    close(zeno[0], t_inf, 1e-9, "t∞");
    let stick = times(&summary, EventKind::Stick);
    assert_eq!(stick.len(), 1, "{:?}", summary.events.last());
    close(
        stick[0],
        t_inf + x_inf_rate / (mu * g),
        1e-8,
        "the time it sticks",
    );
    let x = col(&s, "x");
    let rest = x_inf + x_inf_rate * x_inf_rate / (2.0 * mu * g);
    close(*x.last().expect("rows"), rest, 1e-8, "where it stops");
}

#[test]
fn a_pendulum_between_two_stops_rebounds_off_each_limit() {
    // θ within ±0.3 (`limit`: the contacts stops_lower and stops_upper), started
    // at 0.2 with θ̇ = 3 (m = l = 1, g = 9.81): by energy it reaches a stop at
    // |θ̇| = √(9 + 2 g (cos 0.3 − cos 0.2)); each stop sends it back at e times
    // that, and the other stop, at the same height, sees the same speed
    let (g, e) = (9.81, 0.6f64);
    let text = "parameter g = 9.81\ncoordinate th = 0.2 rate 3\n\
                particle bob mass 1 at (sin(th), -cos(th))\n\
                limit stops: -0.3 <= th <= 0.3 restitution 0.6\ngravity g\n";
    let (s, summary) = simulate(text, 2.0, 0.01);
    assert!(summary.max_energy_balance_error <= 1e-8, "{summary:?}");
    let (th, thd) = (col(&s, "th"), col(&s, "th_dot"));
    let names: Vec<&str> = summary
        .events
        .iter()
        .filter(|ev| ev.kind == EventKind::Impact)
        .map(|ev| ev.joint.as_str())
        .collect();
    assert!(names.len() >= 4, "{:?}", summary.events);
    let mut speed = (9.0 + 2.0 * g * (0.3f64.cos() - 0.2f64.cos())).sqrt();
    for (k, ev) in summary
        .events
        .iter()
        .filter(|ev| ev.kind == EventKind::Impact)
        .take(4)
        .enumerate()
    {
        // upper first, then lower, upper, …
        let (stop, side) = if k % 2 == 0 {
            ("stops_upper", 1.0)
        } else {
            ("stops_lower", -1.0)
        };
        assert_eq!(ev.joint, stop);
        let (before, after) = jump_rows(&s, ev.t);
        close(th[before], 0.3 * side, 1e-12, "at the stop");
        close(thd[before], speed * side, 1e-8, "arriving");
        close(thd[after], -e * thd[before], 1e-12, "rebound");
        speed *= e;
    }
    for c in ["gap_stops_lower", "gap_stops_upper"] {
        assert!(col(&s, c).iter().all(|&gap| gap >= -1e-12), "{c}");
    }
}

#[test]
fn a_double_pendulum_s_tip_comes_to_rest_on_the_floor_without_chattering() {
    // the tip bounces (e = 1/2) with bounces that end, as a ball's, below what
    // its gap resolves (1 − cos θ₁ − cos θ₂ terms of size 1): it must rest there,
    // not graze the floor at round-off ever after; with and without friction
    for friction in ["", " friction 0.4"] {
        let text = format!(
            "parameter g = 9.81\ncoordinate th1 = 1.2 rate 0\ncoordinate th2 = 1.8 rate 0\n\
             particle a mass 1 at (sin(th1), -cos(th1))\n\
             particle b mass 1 at (sin(th1) + sin(th2), -cos(th1) - cos(th2))\n\
             point tip on b at (sin(th1) + sin(th2), -cos(th1) - cos(th2))\n\
             contact floor: tip on ground line (1, 0) through (0, -1.5) restitution 0.5{friction}\n\
             gravity g\n"
        );
        let (s, summary) = simulate(&text, 5.0, 0.01);
        assert!(summary.max_energy_balance_error <= 1e-8, "{summary:?}");
        assert!(
            times(&summary, EventKind::Touch).is_empty(),
            "grazing: {:?}",
            &summary.events[summary.events.len().saturating_sub(5)..]
        );
        assert!(!times(&summary, EventKind::Zeno).is_empty(), "{friction}");
        for (gap, lambda) in col(&s, "gap_floor").iter().zip(col(&s, "lambda_floor")) {
            assert!(*gap >= -1e-10 && lambda >= -1e-9, "gap {gap}, λ {lambda}");
        }
    }
}
