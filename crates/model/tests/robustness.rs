//! The reproducers of the robustness review: files that crashed the reader, that
//! were accepted with wrong equations, or whose messages misled. Each is an error
//! with its message and line:column now, or is read and derived right.

use model::read_model;

/// Reads `text`; the error (panics if the model is accepted).
fn error(text: &str) -> model::ModelError {
    match read_model("t.lag", text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

/// Asserts message (prefix), line and column of the error of `text`.
fn fails_at(text: &str, message: &str, line: usize, column: usize) -> model::ModelError {
    let e = error(text);
    assert!(
        e.message.starts_with(message),
        "expected `{message}…`, got `{}`",
        e.message
    );
    assert_eq!((e.line, e.column), (line, column), "{}", e.message);
    e
}

const BASE: &str =
    "parameter m = 1\nparameter a = 0.4\ncoordinate x = 1 rate 0\nparticle p mass m at (x, 0)\n";

#[test]
fn references_to_statements_further_down_resolve() {
    // a force at a point declared later, on a body declared later (panicked before)
    let text = "coordinate x = 0.5\nforce (1, 0) at tip\nparticle p mass 1 at (x, 0)\npoint tip on p at (x, 0)\n";
    let mut f = read_model("t.lag", text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    assert_eq!(f.model.cx.to_plain(d.forcing[0]), "1");
    // friction at a joint declared later
    let text = "parameter m = 1\nparameter l = 1\ncoordinate th = 0.3\n\
                friction at pivot coefficient 0.1 radius 0.01 normal resultant\n\
                body rod mass m inertia m*l^2/12 angle th at (l/2*sin(th), -l/2*cos(th))\n\
                joint pivot pin ground rod at (0, 0)\ngravity 9.81\n";
    let mut f = read_model("t.lag", text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    assert_eq!(d.frictions.len(), 1);
}

#[test]
fn deep_nesting_is_an_error_naming_the_limit_and_long_sums_work() {
    let deep = format!("{}x{}", "(".repeat(10_000), ")".repeat(10_000));
    let e = fails_at(
        &format!("{BASE}potential {deep}\n"),
        "expression nested more than 100 levels deep",
        5,
        111,
    );
    assert!(e.hint.unwrap().contains("100 levels"));
    let sins = format!("{}x{}", "sin(".repeat(10_000), ")".repeat(10_000));
    fails_at(
        &format!("{BASE}potential {sins}\n"),
        "expression nested more than 100 levels deep",
        5,
        411,
    );
    // 200 deep took 24 s (time ~ depth⁴): now past the limit at once
    let sins = format!("{}x{}", "sin(".repeat(200), ")".repeat(200));
    fails_at(
        &format!("{BASE}potential {sins}\n"),
        "expression nested more than 100 levels deep",
        5,
        411,
    );
    // 50 000 terms on one line: one flat sum
    let sum = vec!["x"; 50_000].join("+");
    let mut f = read_model("t.lag", &format!("{BASE}potential {sum}\n")).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    assert_eq!(f.model.cx.to_plain(d.forcing[0]), "-50000");
}

#[test]
fn huge_powers_are_differentiated_not_multiplied_out() {
    // (1+x+y+sin x+cos y)^20 took 44 s and ^40 never ended: the power has 10 626
    // and 135 751 monomials, so it stays a power; ∂V/∂x = 40 S^39 (1 + cos x), by hand
    let text = "parameter m = 1\ncoordinate x = 0.5\ncoordinate y = 0.1\nparticle p mass m at (x, y)\npotential (1+x+y+sin(x)+cos(y))^40\n";
    let mut f = read_model("t.lag", text).expect("reads");
    // a modest node budget suffices: the expansion would need millions of nodes
    let n0 = f.model.cx.node_count();
    f.model.cx.set_budget(sym::Budget {
        max_nodes: n0 + 20_000,
        max_time: None,
    });
    let d = mech::derive(&mut f.model).expect("derives within the budget");
    let expected = f
        .model
        .cx
        .parse("-40*(1+x+y+sin(x)+cos(y))^39*(1 + cos(x))")
        .unwrap();
    assert!(f.model.cx.equivalent(d.forcing[0], expected));
}

#[test]
fn numbers_outside_double_precision_are_errors() {
    for (lit, col) in [("1e4096", 7), ("1e400", 7), ("1e-400", 7)] {
        fails_at(
            &format!("parameter m = {lit}\ncoordinate x\nparticle p mass m at (x, 0)\n"),
            &format!("number `{lit}` is outside the range of double precision"),
            1,
            col + 8,
        );
    }
}

#[test]
fn what_an_expression_may_depend_on_is_checked_with_its_span() {
    fails_at(
        &format!("{BASE}potential x_ddot^2\n"),
        "a potential may not depend on accelerations: `x_ddot` is the acceleration of `x`",
        5,
        11,
    );
    fails_at(
        &format!("{BASE}potential x_dot^2\n"),
        "a potential may not depend on rates: `x_dot` is the rate of `x`",
        5,
        11,
    );
    fails_at(
        &format!("{BASE}potential t*x\n"),
        "a potential may not depend on time: `t` is time",
        5,
        11,
    );
    fails_at(
        &format!("{BASE}spring stiffness 1 on x - t\n"),
        "what a spring stretches may not depend on time",
        5,
        27,
    );
    fails_at(
        &format!("{BASE}particle q mass m*x_ddot at (x, 1)\n"),
        "a mass may not depend on accelerations: `x_ddot`",
        5,
        19,
    );
    fails_at(
        &format!("{BASE}body r mass m inertia x at (x, 1) angle x\n"),
        "a moment of inertia may not depend on coordinates: `x` is a coordinate",
        5,
        23,
    );
    fails_at(
        &format!("{BASE}particle q mass m at (x_dot, 1)\n"),
        "a position may not depend on rates",
        5,
        23,
    );
}

#[test]
fn forces_that_depend_on_accelerations_are_rejected_even_through_a_let() {
    // `let F = -a*x_ddot` was left in f with q̈ = 0 (x(π) = −1.0 instead of −0.6057)
    let e = fails_at(
        &format!("{BASE}let F = -a*x_ddot\nforce (F, 0) on p at (x, 0)\n"),
        "a force may not depend on accelerations: `F` does, through its definition on line 5",
        6,
        8,
    );
    assert!(e.hint.unwrap().contains("not on accelerations"));
    fails_at(
        &format!("{BASE}force (-a*x_ddot, 0) on p at (x, 0)\n"),
        "a force may not depend on accelerations: `x_ddot`",
        5,
        11,
    );
}

#[test]
fn lets_that_change_with_time_are_seen_through() {
    // `let r = l*sin(theta)` used in a position was differentiated as a constant
    let text = "parameter m = 1\nparameter l = 1\nparameter g = 9.81\ncoordinate theta = 0.3\n\
                let r = l*sin(theta)\nparticle bob mass m at (r, -l*cos(theta))\ngravity g\n";
    let mut f = read_model("t.lag", text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    // the pendulum: M = m l², f = −m g l sin θ (by hand)
    assert_eq!(f.model.cx.to_plain(d.mass_matrix[0][0]), "l^2*m");
    assert_eq!(f.model.cx.to_plain(d.forcing[0]), "-g*l*m*sin(theta)");
    // a constant let stays a symbol in the derivation
    let text = "parameter m = 1\nparameter g = 9.81\nlet w = m*g\ncoordinate y = 1\nparticle p mass m at (0, y)\nforce (0, -w) on p at (0, y)\n";
    let mut f = read_model("t.lag", text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    assert_eq!(f.model.cx.to_plain(d.forcing[0]), "-w");
}

#[test]
fn circular_definitions_are_errors() {
    fails_at(
        &format!("{BASE}let b = c\nlet c = b\npotential b*x\n"),
        "`b` is defined in terms of itself: b → c → b",
        6,
        9,
    );
    fails_at(
        &format!("{BASE}let q = q + 1\npotential q*x\n"),
        "`q` is defined in terms of itself: q → q",
        5,
        9,
    );
    fails_at(
        &format!("{BASE}parameter u = v\nparameter v = u\npotential u*x\n"),
        "`u` is defined in terms of itself: u → v → u",
        6,
        15,
    );
    // declared later is fine when there is no cycle
    let text = format!("parameter k = 2*j\nparameter j = 3\n{BASE}spring stiffness k on x\n");
    let mut f = read_model("t.lag", &text).expect("reads");
    let values = f.model.parameter_values(&[]);
    let k = f.model.cx.lookup("k").unwrap();
    assert_eq!(values[&k], 6.0);
}

#[test]
fn joints_must_form_a_tree() {
    fails_at(
        &format!("{BASE}joint j pin p p at (x, 0)\n"),
        "joint `j` joins a body to itself",
        5,
        7,
    );
    fails_at(
        &format!("{BASE}particle r mass 1 at (x, 1)\njoint j1 pin ground r at (0, 0)\njoint j2 pin p r at (x, 0)\n"),
        "body `r` already hangs from joint `j1`",
        7,
        7,
    );
    fails_at(
        &format!("{BASE}particle r mass 1 at (x, 1)\njoint j1 pin r p at (0, 0)\njoint j2 pin p r at (x, 0)\n"),
        "joint `j1` closes a loop",
        6,
        7,
    );
}

#[test]
fn degenerate_directions_and_springs_are_errors() {
    fails_at(
        &format!("{BASE}gravity 9.81 along (0, 0)\n"),
        "a direction of zero length",
        5,
        20,
    );
    fails_at(
        &format!("{BASE}point o on p at (x, 0)\nspring stiffness 1 between o o\n"),
        "a spring between a point and itself",
        6,
        28,
    );
    fails_at(
        &format!("{BASE}point o on p at (x, 0)\npoint o2 on p at (x, 0)\ndamper coefficient 1 between o o2\n"),
        "this damper joins two points that are always at the same place",
        7,
        30,
    );
}

#[test]
fn friction_in_a_joint_that_does_not_rotate_is_an_error() {
    fails_at(
        &format!("{BASE}joint j slider ground p at (x, 0) along (1, 0)\nbody r mass 1 inertia 1 angle 0 at (x, 1)\njoint k pin p r at (x, 0)\nfriction at k coefficient 0.2 radius 0.01 normal resultant\n"),
        "joint `k` does not move",
        8,
        1,
    );
}

#[test]
fn negative_masses_inertias_and_coefficients_are_errors() {
    fails_at(
        &format!("{BASE}particle r mass -2 at (2*x, 0)\n"),
        "the mass of `r` is negative (-2 with the parameter values given)",
        5,
        17,
    );
    fails_at(
        &format!("{BASE}parameter I = -1\nbody r mass 1 inertia I at (x, 1) angle x\n"),
        "the inertia of `r` is negative",
        6,
        23,
    );
    fails_at(
        &format!("{BASE}spring stiffness -3 on x\n"),
        "a stiffness is negative",
        5,
        18,
    );
    let pin = "parameter l = 1\ncoordinate th = 0.3\nbody rod mass 1 inertia 1 angle th at (l*sin(th), -l*cos(th))\njoint pivot pin ground rod at (0, 0)\n";
    fails_at(
        &format!("{pin}friction at pivot coefficient -0.1 radius 0.01 normal resultant\n"),
        "a friction coefficient is negative",
        5,
        31,
    );
    fails_at(
        &format!("{pin}friction at pivot coefficient 0.1 radius -0.01 normal resultant\n"),
        "a pin radius is negative",
        5,
        42,
    );
}

#[test]
fn misleading_messages_are_fixed() {
    // a missing `at` was read as an unknown function `m`
    let e = fails_at(
        &format!("{BASE}particle q mass m (x, 0)\n"),
        "`m` is a parameter, not a function",
        5,
        17,
    );
    assert!(e
        .hint
        .unwrap()
        .contains("such as `at` is missing before `(`"));
    // a name used as a function says what the name is
    let e = fails_at(
        &format!("{BASE}potential m(x + 1)\n"),
        "`m` is a parameter, not a function",
        5,
        11,
    );
    assert!(e.hint.unwrap().contains("m*(…)"));
    // an invisible character is named by its code point
    let e = fails_at(
        &format!("{BASE}potential x\u{0}\n"),
        "unexpected invisible character U+0000 (NUL)",
        5,
        12,
    );
    assert!(e.hint.unwrap().contains("invisible"));
    fails_at(
        &format!("{BASE}potential x\u{200b}\n"),
        "unexpected invisible character U+200B (zero-width space)",
        5,
        12,
    );
    // a byte-order mark at the start of the file is skipped
    let mut f = read_model("t.lag", &format!("\u{feff}{BASE}")).expect("a BOM is not content");
    assert!(mech::derive(&mut f.model).is_ok());
}
