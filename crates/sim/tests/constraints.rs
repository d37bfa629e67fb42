//! Constrained systems against independent results: the Cartesian pendulum
//! against the angle pendulum, the four-bar and slider-crank against their
//! minimal-coordinate equations written here, the rolling disk against its steady
//! motion derived by hand.

use sim::{Method, Options, Settings, System, VecSink};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn example(name: &str) -> String {
    std::fs::read_to_string(format!("{ROOT}/examples/{name}.lag")).expect("example exists")
}

fn simulate(text: &str, t_end: f64, dt_out: f64) -> (VecSink, sim::Summary) {
    let mut f = model::read_model("m.lag", text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    let r = mech::check(&mut f.model, &d, &Default::default());
    assert!(r.passed(), "check: {:?}", r.equations);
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

fn assert_residuals_below(s: &VecSink, names: &[&str], tol: f64) {
    for n in names {
        for v in col(s, &format!("g_{n}")) {
            assert!(v.abs() < tol, "g_{n} = {v:e}");
        }
    }
}

#[test]
fn the_cartesian_pendulum_moves_as_the_angle_pendulum() {
    let (cart, summary) = simulate(&example("pendulum_cartesian"), 10.0, 0.05);
    assert!(summary.max_energy_balance_error < 1e-9);
    assert_residuals_below(&cart, &["rod"], 1e-10);
    // the same pendulum by its angle from the downward vertical: sin θ₀ = 0.6
    let angle = "parameter m = 1\nparameter l = 1\nparameter g = 9.81\n\
                 coordinate th = asin(0.6) rate 0\n";
    let angle = angle.replace("asin(0.6)", &0.6f64.asin().to_string())
        + "particle bob mass m at (l*sin(th), -l*cos(th))\ngravity g\n";
    let (ang, _) = simulate(&angle, 10.0, 0.05);
    let (x, y, lambda) = (col(&cart, "x"), col(&cart, "y"), col(&cart, "lambda_rod"));
    let (th, thd) = (col(&ang, "th"), col(&ang, "th_dot"));
    for i in 0..x.len() {
        assert!((x[i] - th[i].sin()).abs() < 1e-9, "x at row {i}");
        assert!((y[i] + th[i].cos()).abs() < 1e-9, "y at row {i}");
        // the rod's tension by Newton along the rod: m (g cos θ + l θ̇²)
        let tension = 9.81 * th[i].cos() + thd[i] * thd[i];
        assert!(
            (lambda[i] - tension).abs() < 1e-8,
            "λ = {} vs {tension}",
            lambda[i]
        );
    }
}

/// Four-bar geometry (examples/four_bar.lag) by circle intersection, upper branch.
fn four_bar_angles(t2: f64) -> (f64, f64) {
    let [a, b, c, d, ..] = FOUR_BAR;
    let (ax, ay) = (a * t2.cos(), a * t2.sin());
    let (ex, ey) = (d - ax, -ay);
    let e = (ex * ex + ey * ey).sqrt();
    let (ux, uy) = (ex / e, ey / e);
    let p = (b * b - c * c + e * e) / (2.0 * e);
    let h = (b * b - p * p).sqrt();
    let (bx, by) = (ax + p * ux - h * uy, ay + p * uy + h * ux);
    ((by - ay).atan2(bx - ax), by.atan2(bx - d))
}

/// The four-bar's parameters (examples/four_bar.lag): a, b, c, d, m2, m3, m4, g.
const FOUR_BAR: [f64; 8] = [0.1, 0.3, 0.25, 0.3, 0.2, 0.5, 0.4, 9.81];

/// The bars' mass centres at crank angle θ₂.
fn four_bar_centres(t2: f64) -> [(f64, f64); 3] {
    let [a, b, c, d, ..] = FOUR_BAR;
    let (t3, t4) = four_bar_angles(t2);
    [
        (a / 2.0 * t2.cos(), a / 2.0 * t2.sin()),
        (
            a * t2.cos() + b / 2.0 * t3.cos(),
            a * t2.sin() + b / 2.0 * t3.sin(),
        ),
        (d + c / 2.0 * t4.cos(), c / 2.0 * t4.sin()),
    ]
}

/// J(θ₂) in T = ½ J θ̇₂², from the closed-form positions by differences.
fn four_bar_inertia(t2: f64) -> f64 {
    let [a, b, c, _, m2, m3, m4, _] = FOUR_BAR;
    let w3 = derivative(&|x| four_bar_angles(x).0, t2);
    let w4 = derivative(&|x| four_bar_angles(x).1, t2);
    let ms = [m2, m3, m4];
    let mut sum = 0.0;
    for (k, m) in ms.iter().enumerate() {
        let dx = derivative(&|x| four_bar_centres(x)[k].0, t2);
        let dy = derivative(&|x| four_bar_centres(x)[k].1, t2);
        sum += m * (dx * dx + dy * dy);
    }
    sum + m2 * a * a / 12.0 + m3 * b * b / 12.0 * w3 * w3 + m4 * c * c / 12.0 * w4 * w4
}

/// V(θ₂), gravity along −y.
fn four_bar_potential(t2: f64) -> f64 {
    let [.., m2, m3, m4, g] = FOUR_BAR;
    let cs = four_bar_centres(t2);
    g * (m2 * cs[0].1 + m3 * cs[1].1 + m4 * cs[2].1)
}

/// f'(x) by Richardson extrapolation of central differences (error O(h⁴)).
fn derivative(f: &dyn Fn(f64) -> f64, x: f64) -> f64 {
    let d = |h: f64| (f(x + h) - f(x - h)) / (2.0 * h);
    let h = 1e-3;
    (4.0 * d(h / 2.0) - d(h)) / 3.0
}

#[test]
fn the_four_bar_runs_on_its_constraints_and_needs_the_minimal_crank_torque() {
    let text = example("four_bar");
    let (s, summary) = simulate(&text, 10.0, 0.01);
    assert_residuals_below(&s, &["loop_x", "loop_y"], 1e-10);
    assert!(
        summary.max_energy_balance_error < 1e-9,
        "{:e}",
        summary.max_energy_balance_error
    );
    // driven at constant crank speed ω by a constraint: its multiplier is minus the
    // torque the drive applies to the crank
    let omega = 5.0;
    let driven = text.replace("coordinate th2 = 0          rate 5", "coordinate th2 = 0")
        + "parameter omega = 5\nconstraint drive: th2 = omega*t\n";
    let (s, summary) = simulate(&driven, 3.0, 0.05);
    assert!(summary.max_energy_balance_error < 1e-9);
    // the minimal-coordinate equation: with T = ½ J(θ₂) θ̇₂² and θ̈₂ = 0, the
    // torque is ½ J'(θ₂) ω² + V'(θ₂); J and V from the closed-form positions
    let (t, th2, lambda) = (col(&s, "t"), col(&s, "th2"), col(&s, "lambda_drive"));
    for i in 0..t.len() {
        assert!((th2[i] - omega * t[i]).abs() < 1e-9);
        let torque = 0.5 * derivative(&four_bar_inertia, th2[i]) * omega * omega
            + derivative(&four_bar_potential, th2[i]);
        assert!(
            (-lambda[i] - torque).abs() < 1e-7 * (1.0 + torque.abs()),
            "t = {}: drive torque {} vs {torque}",
            t[i],
            -lambda[i]
        );
    }
}

#[test]
fn the_slider_crank_runs_on_its_constraints_and_needs_the_minimal_crank_torque() {
    let text = example("slider_crank");
    let (s, summary) = simulate(&text, 10.0, 0.01);
    assert_residuals_below(&s, &["pin_x", "pin_y"], 1e-10);
    assert!(
        summary.max_energy_balance_error < 1e-9,
        "{:e}",
        summary.max_energy_balance_error
    );
    let omega = 20.0;
    let driven = text.replace("coordinate th = 0     rate 20", "coordinate th = 0")
        + "parameter omega = 20\nconstraint drive: th = omega*t\n";
    let (s, _) = simulate(&driven, 1.0, 0.01);
    // minimal: φ = −asin(a sin θ / b), x = a cos θ + b cos φ; with θ̈ = 0 the torque is
    // ½ J'(θ) ω² − Q_gas(θ), Q_gas = F(x) dx/dθ, F = −F0 (x0/x)²; no gravity
    let (a, b, m1, j1, m2, mp, f0, x0) = (0.05, 0.15, 2.0, 0.01, 0.4, 0.3, 40.0, 0.1);
    let phi = |t: f64| -(a * t.sin() / b).asin();
    let xp = |t: f64| a * t.cos() + b * phi(t).cos();
    let rod = |t: f64| {
        (
            a * t.cos() + b / 2.0 * phi(t).cos(),
            a * t.sin() + b / 2.0 * phi(t).sin(),
        )
    };
    let jm = |t: f64| {
        let dp = derivative(&phi, t);
        let (dx, dy) = (derivative(&|u| rod(u).0, t), derivative(&|u| rod(u).1, t));
        let dxp = derivative(&xp, t);
        j1 + m2 * (dx * dx + dy * dy) + m2 * b * b / 12.0 * dp * dp + mp * dxp * dxp
    };
    let _ = m1; // the crank's mass centre is on its axis: it adds no kinetic energy of translation
    let (th, lambda) = (col(&s, "th"), col(&s, "lambda_drive"));
    for i in 0..th.len() {
        let q_gas = -f0 * (x0 / xp(th[i])).powi(2) * derivative(&xp, th[i]);
        let torque = 0.5 * derivative(&jm, th[i]) * omega * omega - q_gas;
        assert!(
            (-lambda[i] - torque).abs() < 1e-7 * (1.0 + torque.abs()),
            "θ = {}: {} vs {torque}",
            th[i],
            -lambda[i]
        );
    }
}

#[test]
fn a_disk_rolls_steadily_on_the_circle_its_lean_and_speed_require() {
    // Steady rolling of a thin disk (I about its axis m r²/2, about a diameter
    // m r²/4), lean θ from the vertical, heading rate Ω, spin ω_s about its axis:
    // ω = Ω z + ω_s a, v_G = ω × r e₃ (e₃ from the contact point to the centre),
    // a_G = Ω z × v_G, the contact force F = m a_G + m g z, and Euler about G,
    // Ω z × H_G = −r e₃ × F, give 5 Ω² r sin 2θ + 12 Ω ω_s r cos θ + 8 g sin θ = 0
    // (by hand; checked with SymPy), with the centre moving at v = r (Ω sin θ + ω_s)
    // on a circle of radius |v/Ω|.
    let (r, g, theta, big_omega): (f64, f64, f64, f64) = (0.2, 9.81, 0.3, 2.0);
    let spin = -5.0 / 6.0 * big_omega * theta.sin() - 2.0 / 3.0 * g * theta.tan() / (big_omega * r);
    let text = example("rolling_disk").replace(
        "coordinate phi   = 0     rate -12",
        &format!("coordinate phi   = 0     rate {spin}"),
    );
    let (s, summary) = simulate(&text, 5.0, 0.01);
    assert!(summary.max_energy_balance_error < 1e-9);
    for n in ["contact_1", "contact_2"] {
        for v in col(&s, &format!("g_{n}")) {
            assert!(v.abs() < 1e-10, "{n}: {v:e}");
        }
    }
    let e = col(&s, "E");
    assert!(e.iter().all(|x| ((x - e[0]) / e[0]).abs() < 1e-9));
    let (x, y, xd, yd, psi, th, psid) = (
        col(&s, "x"),
        col(&s, "y"),
        col(&s, "x_dot"),
        col(&s, "y_dot"),
        col(&s, "psi"),
        col(&s, "theta"),
        col(&s, "psi_dot"),
    );
    let v = r * (big_omega * theta.sin() + spin);
    let radius = (v / big_omega).abs();
    // the circle through the first point, its centre a radius away across the motion
    let (cx, cy) = {
        let (ux, uy) = (xd[0] / v, yd[0] / v);
        let side = (v / big_omega).signum();
        (x[0] - side * radius * uy, y[0] + side * radius * ux)
    };
    for i in 0..x.len() {
        assert!((th[i] - theta).abs() < 1e-9, "lean {}", th[i]);
        assert!((psid[i] - big_omega).abs() < 1e-9);
        // the speed along the heading and the relation it obeys
        let along = xd[i] * psi[i].cos() + yd[i] * psi[i].sin();
        let relation = 12.0 * psid[i] * along * th[i].cos()
            - 2.0 * psid[i].powi(2) * r * th[i].sin() * th[i].cos()
            + 8.0 * g * th[i].sin();
        assert!(relation.abs() < 1e-9 * 8.0 * g, "relation {relation:e}");
        let dist = ((x[i] - cx).powi(2) + (y[i] - cy).powi(2)).sqrt();
        assert!(
            (dist - radius).abs() < 1e-9,
            "on the circle: {dist} vs {radius}"
        );
    }
}

#[test]
fn a_joint_closing_the_loop_gives_the_four_bar_its_constraints_do() {
    // four_bar_pins.lag without its friction is four_bar.lag with the loop closed
    // by a pin instead of two constraints: the same motion, and the pin's
    // multipliers are minus the loop constraints' (B_x = rocker − coupler end,
    // loop_x = coupler − rocker end)
    let pins: String = example("four_bar_pins")
        .lines()
        .filter(|l| !l.starts_with("friction"))
        .map(|l| format!("{l}\n"))
        .collect();
    let (p, ps) = simulate(&pins, 10.0, 0.01);
    let (c, _) = simulate(&example("four_bar"), 10.0, 0.01);
    assert!(ps.max_energy_balance_error < 1e-9);
    assert_residuals_below(&p, &["B_x", "B_y"], 1e-10);
    for q in ["th2", "th3", "th4", "th2_dot"] {
        for (a, b) in col(&p, q).iter().zip(col(&c, q)) {
            assert!((a - b).abs() < 1e-8, "{q}: {a} vs {b}");
        }
    }
    for (pin, loop_) in [
        ("lambda_B_x", "lambda_loop_x"),
        ("lambda_B_y", "lambda_loop_y"),
    ] {
        for (a, b) in col(&p, pin).iter().zip(col(&c, loop_)) {
            assert!((a + b).abs() < 1e-7 * (1.0 + b.abs()), "{pin}: {a} vs −{b}");
        }
    }
    // the pin's reaction is the force the coupler exerts on the rocker, −λ
    for (r, l) in col(&p, "R_B_x").iter().zip(col(&p, "lambda_B_x")) {
        assert_eq!(*r, -l);
    }
}

#[test]
fn a_bar_held_by_a_loop_joint_with_journal_friction_swings_as_the_hanging_one() {
    // the same bar, pinned at its end with Coulomb friction in a journal bearing
    // (N = |R|): once hanging from the pin (one coordinate, the reaction by
    // Newton on the bar), once free in the plane (x, y, θ) and held by a pin that
    // closes a loop with the ground (the reaction is the multipliers). Through
    // stick, slip and reversals the two agree.
    let common = "parameter m = 1\nparameter l = 1\nparameter g = 9.81\ngravity g\n";
    let hanging = format!(
        "{common}coordinate th = 1.2 rate 0\n\
         body rod mass m inertia m*l^2/12 at (l/2*sin(th), -l/2*cos(th)) angle th\n\
         joint P pin ground rod at (0, 0)\n\
         friction at P coefficient 0.3 static 0.4 radius 0.05 normal resultant\n"
    );
    let held = format!(
        "{common}coordinate x guess 0.4\ncoordinate y guess -0.2\ncoordinate th = 1.2 rate 0\n\
         body rod mass m inertia m*l^2/12 at (x, y) angle th\n\
         joint P pin ground rod from (0, 0) to (0, l/2)\n\
         friction at P coefficient 0.3 static 0.4 radius 0.05 normal resultant\n"
    );
    let (a, sa) = simulate(&hanging, 8.0, 0.05);
    let (b, sb) = simulate(&held, 8.0, 0.05);
    assert!(sa.events.len() >= 3, "{:?}", sa.events);
    assert_eq!(
        sa.events.iter().map(|e| &e.kind).collect::<Vec<_>>(),
        sb.events.iter().map(|e| &e.kind).collect::<Vec<_>>()
    );
    assert!(
        sb.max_energy_balance_error < 1e-9,
        "{:e}",
        sb.max_energy_balance_error
    );
    for (p, q) in col(&a, "th").iter().zip(col(&b, "th")) {
        assert!((p - q).abs() < 1e-8, "{p} vs {q}");
    }
    for (p, q) in col(&a, "N_P").iter().zip(col(&b, "N_P")) {
        assert!((p - q).abs() < 1e-7 * (1.0 + p.abs()), "N: {p} vs {q}");
    }
}

#[test]
fn friction_at_the_pins_of_a_four_bar_dissipates_what_the_energy_balance_says() {
    let text = example("four_bar_pins");
    let (s, summary) = simulate(&text, 10.0, 0.01);
    assert!(
        summary.max_energy_balance_error < 1e-9,
        "{:e}",
        summary.max_energy_balance_error
    );
    assert_residuals_below(&s, &["B_x", "B_y"], 1e-10);
    let w = col(&s, "W_nc");
    assert!(
        *w.last().unwrap() < -0.1,
        "friction dissipates: W_nc = {}",
        w.last().unwrap()
    );
    // N at B is |λ_B|
    let (n, lx, ly) = (col(&s, "N_B"), col(&s, "lambda_B_x"), col(&s, "lambda_B_y"));
    for i in 0..n.len() {
        assert!((n[i] - lx[i].hypot(ly[i])).abs() < 1e-9 * (1.0 + n[i]));
    }
}

#[test]
fn check_sees_a_wrong_constraint_force() {
    // Newton–Euler applies each constraint force where it acts; scaling one of them
    // there (and not in the multiplier form) must be caught
    for (name, constraints) in [
        ("four_bar", 2),
        ("four_bar_pins", 2),
        ("pendulum_cartesian", 1),
        ("rolling_disk", 2),
    ] {
        let mut f = model::read_model("m.lag", &example(name)).expect("reads");
        let d = mech::derive(&mut f.model).expect("derives");
        assert_eq!(d.constraints.len(), constraints, "{name}");
        assert!(
            mech::check(&mut f.model, &d, &Default::default()).passed(),
            "{name}"
        );
        for index in 0..constraints {
            let factor = f.model.cx.parse("1.01").unwrap();
            let options = mech::CheckOptions {
                perturbation: Some(mech::Perturbation::Constraint { index, factor }),
            };
            assert!(
                !mech::check(&mut f.model, &d, &options).passed(),
                "{name}: constraint {index} scaled, check passed"
            );
        }
    }
}

#[test]
fn the_minimal_equations_are_those_in_the_independent_coordinates() {
    // the Cartesian pendulum in x alone (y = −√(l² − x²)), by SymPy from
    // L = m(ẋ² + ẏ²)/2 − m g y: M = m(x² + y²)/y², f = (g m x y³ − m x³ ẋ² − m x y² ẋ²)/y⁴
    let mut f = model::read_model("m.lag", &example("pendulum_cartesian")).expect("reads");
    let mut d = mech::derive(&mut f.model).expect("derives");
    mech::constraints::eliminate_dependent(&mut f.model, &mut d, None).expect("eliminates");
    let m = d.minimal.clone().expect("minimal");
    assert_eq!(m.independent, vec![0], "x is given, y is solved for");
    let params = f.model.parameter_values(&[]);
    let named = |f: &model::ModelFile, n: &str| f.model.cx.lookup(n);
    let (x, y, xd) = (
        named(&f, "x").unwrap(),
        named(&f, "y").unwrap(),
        named(&f, "x_dot").unwrap(),
    );
    let (mm, g) = (1.0, 9.81);
    for &xv in &[0.3f64, -0.55, 0.8] {
        let yv = -(1.0 - xv * xv).sqrt();
        let xdv = 1.7 * xv;
        let all = |s: sym::SymId| -> Option<f64> {
            [(x, xv), (y, yv), (xd, xdv)]
                .iter()
                .find(|p| p.0 == s)
                .map(|p| p.1)
                .or_else(|| params.get(&s).copied())
        };
        let mv = f.model.cx.eval(m.mass_matrix[0][0], &all);
        let fv = f.model.cx.eval(m.forcing[0], &all);
        let m_ref = mm * (xv * xv + yv * yv) / (yv * yv);
        let f_ref = (g * mm * xv * yv.powi(3)
            - mm * xv.powi(3) * xdv * xdv
            - mm * xv * yv * yv * xdv * xdv)
            / yv.powi(4);
        assert!(
            (mv - m_ref).abs() < 1e-12 * m_ref.abs(),
            "M {mv} vs {m_ref}"
        );
        assert!(
            (fv - f_ref).abs() < 1e-12 * (1.0 + f_ref.abs()),
            "f {fv} vs {f_ref}"
        );
    }

    // the four-bar in its crank angle: M_u is J(θ₂) of the closed-form positions
    let mut f = model::read_model("m.lag", &example("four_bar")).expect("reads");
    let mut d = mech::derive(&mut f.model).expect("derives");
    mech::constraints::eliminate_dependent(&mut f.model, &mut d, Some(&[0])).expect("eliminates");
    let m = d.minimal.clone().expect("minimal");
    let params = f.model.parameter_values(&[]);
    let syms: Vec<sym::SymId> = ["th2", "th3", "th4"]
        .iter()
        .map(|n| named(&f, n).unwrap())
        .collect();
    for &t2 in &[0.0f64, 0.7, 2.0, 4.0] {
        let (t3, t4) = four_bar_angles(t2);
        let all = |s: sym::SymId| -> Option<f64> {
            syms.iter()
                .zip([t2, t3, t4])
                .find(|p| *p.0 == s)
                .map(|p| p.1)
                .or_else(|| params.get(&s).copied())
        };
        let mv = f.model.cx.eval(m.mass_matrix[0][0], &all);
        let j = four_bar_inertia(t2);
        assert!((mv - j).abs() < 1e-8 * j, "θ₂ = {t2}: M_u = {mv}, J = {j}");
    }
}

#[test]
fn constraints_that_do_not_change_with_time_do_no_work() {
    // A scleronomic constraint (A q̇ = 0 on the constraint, no ∂g/∂t) exerts
    // −Aᵀλ, whose power −λ·A q̇ vanishes on the motion: W_nc is exactly 0, not the
    // integral of the round-off in A q̇.
    for name in ["pendulum_cartesian", "rolling_disk"] {
        let (s, _) = simulate(&example(name), 5.0, 0.01);
        let w = col(&s, "W_nc");
        assert!(
            w.iter().all(|&v| v == 0.0),
            "{name}: W_nc reaches {:e}",
            w.iter().fold(0.0f64, |m, v| m.max(v.abs()))
        );
    }
    // a constraint that changes with time still works: the bob of a pendulum on a
    // rod whose length is driven, l(t) = 1 + t/10, receives the rod's work
    let text = example("pendulum_cartesian")
        .replace("sqrt(x^2 + y^2) = l", "sqrt(x^2 + y^2) = l + t/10")
        .replace("guess -1       rate 0", "guess -1");
    let (s, summary) = simulate(&text, 2.0, 0.01);
    assert!(summary.max_energy_balance_error < 1e-8);
    let w = col(&s, "W_nc");
    assert!(w.last().unwrap().abs() > 1e-3, "W_nc = {:?}", w.last());
}

#[test]
fn a_rolling_disc_reports_its_normal_force_as_newtons_law_gives_it() {
    // Newton's law on the disc along the vertical: N − m g = m z̈_G with
    // z_G = r cos θ, so N = m (g − r (θ̈ sin θ + θ̇² cos θ)); θ̈ from the rows by
    // central differences of θ̇. The example's motion (lean 0.3, heading rate 2,
    // spin −12) is not steady, so N varies.
    let (m, r, g) = (1.0, 0.2, 9.81);
    let dt = 1e-3;
    let (s, _) = simulate(&example("rolling_disk"), 1.0, dt);
    let n = col(&s, "N_contact");
    let (th, thd) = (col(&s, "theta"), col(&s, "theta_dot"));
    let mut spread = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 1..n.len() - 1 {
        let thdd = (thd[i + 1] - thd[i - 1]) / (2.0 * dt);
        let newton = m * (g - r * (thdd * th[i].sin() + thd[i].powi(2) * th[i].cos()));
        assert!(
            (n[i] - newton).abs() < 1e-5 * m * g,
            "row {i}: N = {} vs {newton}",
            n[i]
        );
        spread = (spread.0.min(n[i]), spread.1.max(n[i]));
    }
    assert!(spread.1 - spread.0 > 0.1, "N hardly varies: {spread:?}");
}
