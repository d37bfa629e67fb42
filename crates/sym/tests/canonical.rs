//! Canonical form, simplification, derivatives and printing against results
//! derived by hand (each expected value is worked out in the comment beside it).

use sym::{Context, Style};

/// `simplifies_to!(cx, input => expected)`: both sides simplify to the same node,
/// and the simplified input prints as the expected text when that text is given
/// in canonical form (`print` variant).
macro_rules! simplifies_to {
    ($cx:expr, $input:expr => $expected:expr) => {{
        let a = $cx.parse($input).expect("input parses");
        let b = $cx.parse($expected).expect("expected parses");
        let (sa, sb) = ($cx.simplify(a), $cx.simplify(b));
        assert_eq!(
            sa,
            sb,
            "{} simplified to {}, expected {}",
            $input,
            $cx.to_plain(sa),
            $cx.to_plain(sb)
        );
        sa
    }};
    ($cx:expr, $input:expr => $expected:expr, print) => {{
        let s = simplifies_to!($cx, $input => $expected);
        assert_eq!($cx.to_plain(s), $expected);
    }};
}

#[test]
fn pythagorean_identity_folds_to_one() {
    let mut cx = Context::new();
    simplifies_to!(cx, "sin(theta)^2 + cos(theta)^2" => "1", print);
    simplifies_to!(cx, "(l/2*sin(theta))^2 + (l/2*cos(theta))^2" => "l^2/4", print);
    // sin^4 + 2 sin^2 cos^2 + cos^4 = (sin^2 + cos^2)^2 = 1
    simplifies_to!(cx, "sin(a)^4 + 2*sin(a)^2*cos(a)^2 + cos(a)^4" => "1", print);
}

#[test]
fn basic_canonical_form() {
    let mut cx = Context::new();
    simplifies_to!(cx, "x + x" => "2*x", print);
    simplifies_to!(cx, "x*x*x" => "x^3", print);
    simplifies_to!(cx, "x^0 + 1*y + z + 0" => "y + z + 1", print);
    simplifies_to!(cx, "x - (-y)" => "x + y", print);
    simplifies_to!(cx, "0.5*x + x/2" => "x", print);
    simplifies_to!(cx, "(x*y)^2/(y^2)" => "x^2", print);
    simplifies_to!(cx, "sqrt(4) + 2^(1/2)*2^(1/2)" => "4", print);
    simplifies_to!(cx, "sqrt(x)^2" => "x", print);
    simplifies_to!(cx, "-x + 2*y - y + x" => "y", print);
    // (a + b)^3 - a^3 - b^3 = 3a²b + 3ab²
    simplifies_to!(cx, "(a + b)^3 - a^3 - b^3" => "3*a^2*b + 3*a*b^2", print);
}

#[test]
fn printing_has_no_unit_factors_or_double_signs() {
    let mut cx = Context::new();
    let e = cx.parse("1*x + (-1)*y*z - 3/4*w + 1").unwrap();
    let s = cx.to_plain(e);
    assert_eq!(s, "-3*w/4 + x - y*z + 1");
    assert!(!s.contains("1*") && !s.contains("+ -"));
}

#[test]
fn angle_sums_expand_to_single_angles() {
    let mut cx = Context::new();
    // cos(a - b) = cos a cos b + sin a sin b
    simplifies_to!(cx, "cos(a - b)" => "cos(a)*cos(b) + sin(a)*sin(b)");
    // sin(2x) = 2 sin x cos x;  cos(2x) = 2cos²x − 1 after sin² → 1 − cos²
    simplifies_to!(cx, "sin(2*x)" => "2*sin(x)*cos(x)");
    simplifies_to!(cx, "cos(2*x)" => "2*cos(x)^2 - 1");
    // odd and even symmetry
    simplifies_to!(cx, "sin(-x) + sin(x)" => "0");
    simplifies_to!(cx, "cos(b - a) - cos(a - b)" => "0");
    // sin(a+b)sin(a-b) = sin²a − sin²b = cos²b − cos²a
    simplifies_to!(cx, "sin(a + b)*sin(a - b)" => "cos(b)^2 - cos(a)^2");
}

#[test]
fn time_derivative_by_chain_rule() {
    let mut cx = Context::new();
    cx.coordinate("X");
    cx.coordinate("theta");
    let xg = cx.parse("X + l/2*sin(theta)").unwrap();
    let v = cx.time_derivative(xg);
    // d/dt (X + (l/2) sin θ) = Ẋ + (l/2) cos θ θ̇
    let expected = cx.parse("X_dot + l/2*cos(theta)*theta_dot").unwrap();
    assert_eq!(v, expected);
    assert_eq!(cx.to_plain(v), "l*cos(theta)*theta_dot/2 + X_dot");
    // second derivative: Ẍ + (l/2)(cos θ θ̈ − sin θ θ̇²)
    let a = cx.time_derivative(v);
    let expected = cx
        .parse("X_ddot + l/2*cos(theta)*theta_ddot - l/2*sin(theta)*theta_dot^2")
        .unwrap();
    assert_eq!(cx.simplify(a), cx.simplify(expected));
    // explicit time and inputs: d/dt (F0 sin(ω t) + f) = F0 ω cos(ω t) + ḟ
    cx.input("f");
    let e = cx.parse("F0*sin(omega*t) + f").unwrap();
    let d = cx.time_derivative(e);
    let expected = cx.parse("F0*omega*cos(omega*t) + f_dot").unwrap();
    assert_eq!(d, expected);
}

/// The Done-when check of the symbolic core: the seed system's kinetic energy.
/// Hand derivation (checked twice, and against the lecture's line above its slip E2):
/// v_G = (Ẋ + (l/2) cos θ θ̇, (l/2) sin θ θ̇), so
/// ½m|v_G|² = ½m(Ẋ² + l cos θ Ẋ θ̇ + (l²/4) θ̇²), ½ I_g θ̇² = (m l²/24) θ̇²,
/// T = ½MẊ² + ½mẊ² + (m l/2) Ẋ θ̇ cos θ + (m l²/8 + m l²/24) θ̇²
///   = (m+M)/2·Ẋ² + (m l/2)·Ẋ θ̇ cos θ + (m l²/6)·θ̇².
#[test]
fn seed_kinetic_energy_is_exact() {
    let mut cx = Context::new();
    let x = cx.coordinate("X");
    let theta = cx.coordinate("theta");
    let (m, big_m, l) = (cx.parameter("m"), cx.parameter("M"), cx.parameter("l"));
    let half = cx.frac(1, 2);
    let half_l = cx.mul2(half, l);
    let s = cx.sin(theta);
    let c = cx.cos(theta);
    let xg_off = cx.mul2(half_l, s);
    let xg = cx.add2(x, xg_off);
    let minus_one = cx.int(-1);
    let yg = cx.mul(&[minus_one, half_l, c]);
    let vx = cx.time_derivative(xg);
    let vy = cx.time_derivative(yg);
    let vx2 = cx.powi(vx, 2);
    let vy2 = cx.powi(vy, 2);
    let v2 = cx.add2(vx2, vy2);
    let t_trans = cx.mul(&[half, m, v2]);
    let l2 = cx.powi(l, 2);
    let twelfth = cx.frac(1, 12);
    let inertia = cx.mul(&[twelfth, m, l2]);
    let omega = cx.time_derivative(theta);
    let omega2 = cx.powi(omega, 2);
    let t_rot = cx.mul(&[half, inertia, omega2]);
    let xdot = cx.time_derivative(x);
    let xdot2 = cx.powi(xdot, 2);
    let t_cart = cx.mul(&[half, big_m, xdot2]);
    let t = cx.add(&[t_cart, t_trans, t_rot]);
    let t = cx.simplify(t);
    let expected = cx
        .parse("(m + M)/2*X_dot^2 + (m*l/2)*X_dot*theta_dot*cos(theta) + (m*l^2/6)*theta_dot^2")
        .unwrap();
    let expected = cx.simplify(expected);
    assert_eq!(t, expected, "T = {}", cx.to_plain(t));
    assert_eq!(
        cx.to_plain(t),
        "l^2*m*theta_dot^2/6 + l*m*cos(theta)*theta_dot*X_dot/2 + m*X_dot^2/2 + M*X_dot^2/2"
    );
}

#[test]
fn partial_derivatives() {
    let mut cx = Context::new();
    let e = cx
        .parse("x^3*y + sin(x*y) + 1/x + sqrt(x) + exp(2*x) + ln(x) + abs(x)")
        .unwrap();
    let x = cx.lookup("x").unwrap();
    let d = cx.diff(e, x);
    // by hand: 3x²y + y cos(xy) − 1/x² + 1/(2√x) + 2e^{2x} + 1/x + sign(x)
    let expected = cx
        .parse("3*x^2*y + y*cos(x*y) - 1/x^2 + 1/(2*sqrt(x)) + 2*exp(2*x) + 1/x + sign(x)")
        .unwrap();
    assert_eq!(cx.simplify(d), cx.simplify(expected));
}

#[test]
fn mass_matrix_is_a_linear_coefficient_extraction() {
    let mut cx = Context::new();
    cx.coordinate("X");
    cx.coordinate("theta");
    // θ row of the seed's equations (lecture 6.29, reduced by hand)
    let e = cx
        .parse("m*l^2/3*theta_ddot + m*l/2*cos(theta)*X_ddot + w*l/2*sin(theta)")
        .unwrap();
    let xdd = cx.lookup("X_ddot").unwrap();
    let tdd = cx.lookup("theta_ddot").unwrap();
    let lf = cx.linear_coefficients(e, &[xdd, tdd]).unwrap();
    assert_eq!(cx.to_plain(lf.coefficients[0]), "l*m*cos(theta)/2");
    assert_eq!(cx.to_plain(lf.coefficients[1]), "l^2*m/3");
    assert_eq!(cx.to_plain(lf.rest), "l*w*sin(theta)/2");
    let nonlinear = cx.parse("X_ddot*theta_ddot").unwrap();
    let err = cx.linear_coefficients(nonlinear, &[xdd, tdd]).unwrap_err();
    assert_eq!(err.symbol, "X_ddot");
    assert_eq!(err.contains, "theta_ddot");
}

#[test]
fn substitution_and_evaluation() {
    let mut cx = Context::new();
    let e = cx.parse("a*x^2 + b").unwrap();
    let x = cx.lookup("x").unwrap();
    let y = cx.parse("y + 1").unwrap();
    let r = cx.substitute(e, &[(x, y)]);
    let r = cx.expand(r);
    assert_eq!(cx.to_plain(r), "a + a*y^2 + 2*a*y + b");
    let v = cx.eval_named(r, &[("a", 2.0), ("b", 1.0), ("y", 3.0)]);
    assert_eq!(v, 33.0); // 2·16 + 1
}

#[test]
fn output_is_independent_of_construction_order() {
    // same expression built in two contexts whose symbols were created in opposite orders
    let mut a = Context::new();
    a.coordinate("theta");
    a.coordinate("X");
    a.parameter("m");
    a.parameter("l");
    let mut b = Context::new();
    b.parameter("l");
    b.parameter("m");
    b.coordinate("X");
    b.coordinate("theta");
    let text = "m*l*cos(theta)*X_dot*theta_dot + X_dot^2*m + l^2*theta_dot^2 + sin(theta)*X";
    let ea = a.parse(text).unwrap();
    let eb = b.parse(text).unwrap();
    for style in [Style::Plain, Style::Unicode, Style::Latex] {
        assert_eq!(a.print(ea, style), b.print(eb, style));
    }
}

#[test]
fn pretty_and_latex_forms() {
    let mut cx = Context::new();
    cx.coordinate("theta");
    cx.coordinate("X");
    let e = cx
        .parse("m*l/2*cos(theta)*X_ddot - w*l/2*sin(theta)^2 + C_d*theta_dot")
        .unwrap();
    assert_eq!(
        cx.to_unicode(e),
        "C_d·θ\u{307} + l·m·cos θ·Ẍ/2 − l·w·sin²θ/2".replace('Ẍ', "X\u{308}")
    );
    assert_eq!(
        cx.to_latex(e),
        "C_{d} \\dot{\\theta} + \\frac{l m \\cos\\theta \\ddot{X}}{2} - \\frac{l w \\sin^{2}\\theta}{2}"
    );
    let f = cx.parse("sqrt(x^2 + 1)/(a + b)").unwrap();
    assert_eq!(cx.to_latex(f), "\\frac{\\sqrt{x^{2} + 1}}{a + b}");
    let g = cx.parse("sin(theta1 - theta2)").unwrap();
    assert_eq!(
        cx.to_latex(g),
        "\\sin\\left(\\theta_{1} - \\theta_{2}\\right)"
    );
}

#[test]
fn display_form_recombines_angle_differences() {
    let mut cx = Context::new();
    // cos θ₁ cos θ₂ + sin θ₁ sin θ₂ = cos(θ₁ − θ₂)
    let e = cx
        .parse("m*l^2*(cos(theta1)*cos(theta2) + sin(theta1)*sin(theta2))")
        .unwrap();
    let d = cx.display_form(e);
    assert_eq!(cx.to_plain(d), "l^2*m*cos(theta1 - theta2)");
    // sin a cos b − cos a sin b = sin(a − b)
    let e = cx.parse("sin(a)*cos(b) - cos(a)*sin(b)").unwrap();
    let d = cx.display_form(e);
    assert!(cx.equivalent(d, e));
    assert_eq!(cx.to_plain(d), "sin(a - b)");
    // sin²θ prints as such, not 1 − cos²θ, because it is shorter
    let e = cx.parse("2*sin(x)^2").unwrap();
    let d = cx.display_form(e);
    assert_eq!(cx.to_plain(d), "2*sin(x)^2");
}

#[test]
fn cse_finds_shared_subexpressions() {
    let mut cx = Context::new();
    let a = cx.parse("sin(x)*cos(y) + sin(x)^2").unwrap();
    let b = cx.parse("cos(y)*sin(x)*z").unwrap();
    let cse = cx.cse(&[a, b]);
    // sin(x) is used three times and cos(y) twice; products are flattened, so
    // cos(y)·sin(x) is not a node of its own in `cos(y)*sin(x)*z`
    let mut printed: Vec<String> = cse.temporaries.iter().map(|&t| cx.to_plain(t)).collect();
    printed.sort();
    assert_eq!(printed, ["cos(y)", "sin(x)"]);
}

#[test]
fn parse_errors_carry_columns() {
    let mut cx = Context::new();
    let err = cx.parse("sin(theta").unwrap_err();
    assert_eq!(err.column("sin(theta"), 10);
    assert!(err.message.contains("expected `)`"), "{}", err.message);
    let err = cx.parse("2x + 1").unwrap_err();
    assert_eq!(err.column("2x + 1"), 2);
    assert!(err.hint.as_deref().unwrap_or("").contains('*'));
    let err = cx.parse("sinh(x)").unwrap_err();
    assert_eq!(err.message, "unknown function `sinh`");
    assert_eq!(err.span, 0..4);
    let err = cx.parse("x^y").unwrap_err();
    assert_eq!(err.column("x^y"), 3);
    let err = cx.parse("1/(x - x)").unwrap_err();
    assert_eq!(err.message, "division by zero");
    let err = cx.parse("m * θ").unwrap_err();
    assert_eq!(err.column("m * θ"), 5);
    assert!(err.hint.unwrap().contains("theta"));
    let err = cx.parse("(a + b))").unwrap_err();
    assert_eq!(err.message, "unmatched `)`");
    let err = cx.parse("a +").unwrap_err();
    assert_eq!(err.column("a +"), 4);
}

#[test]
fn exact_numbers_never_overflow() {
    let mut cx = Context::new();
    // 2^100 / 2^99 = 2 exactly, through big integers
    let e = cx
        .parse("2^100/2^99 + 10000000000000000000000*x/10000000000000000000000")
        .unwrap();
    assert_eq!(cx.to_plain(e), "x + 2");
    let big = cx.parse("123456789012345678901234567890").unwrap();
    assert_eq!(cx.to_plain(big), "123456789012345678901234567890");
}

#[test]
fn absolute_values_and_signs_have_one_form() {
    // |x|·sgn x = x and x·sgn x = |x| (|x| = x·sgn x); sgn²x = 1 and 1/sgn x = sgn x
    // for x ≠ 0; |x|² = x²; |x|³ = x²·|x|; x/|x| = sgn x; √(x²) = |x|.
    let mut cx = Context::new();
    simplifies_to!(cx, "abs(q)*sign(q)" => "q", print);
    simplifies_to!(cx, "k*q - k*abs(q)*sign(q)" => "0", print);
    simplifies_to!(cx, "q*sign(q)" => "abs(q)", print);
    simplifies_to!(cx, "-c*sign(q)^2*q_dot" => "-c*q_dot", print);
    simplifies_to!(cx, "1/sign(q)" => "sign(q)", print);
    simplifies_to!(cx, "abs(q)^2" => "q^2", print);
    simplifies_to!(cx, "abs(q)^3" => "q^2*abs(q)", print);
    simplifies_to!(cx, "q/abs(q)" => "sign(q)", print);
    simplifies_to!(cx, "sqrt(q^2)*sign(q)" => "q", print);
    simplifies_to!(cx, "q^2*sign(q)" => "q*abs(q)", print);
    simplifies_to!(cx, "abs(q)^(-3)*q" => "1/(q*abs(q))", print);
    // with a sum inside: (a − b)·sgn(a − b) is |a − b|, and k|d|·sgn d − k·d = 0
    simplifies_to!(cx, "(a - b)*sign(a - b) - abs(a - b)" => "0", print);
    simplifies_to!(cx, "k*abs(a - b)*sign(a - b) - k*(a - b)" => "0", print);
}

#[test]
fn long_flat_sums_and_deep_nesting() {
    let mut cx = Context::new();
    // 50 000 terms in one sum: flat, no recursion per term
    let text = vec!["x"; 50_000].join("+");
    let e = cx.parse(&text).unwrap();
    assert_eq!(cx.to_plain(e), "50000*x");
    let prod = vec!["y"; 20_000].join("*");
    let e = cx.parse(&prod).unwrap();
    assert_eq!(cx.to_plain(e), "y^20000");
    // nesting up to the limit works; one level more is an error naming the limit
    let ok = format!(
        "{}x{}",
        "(".repeat(sym::MAX_NESTING),
        ")".repeat(sym::MAX_NESTING)
    );
    assert!(cx.parse(&ok).is_ok());
    for deep in [
        format!("{}x{}", "(".repeat(10_000), ")".repeat(10_000)),
        format!("{}x{}", "sin(".repeat(10_000), ")".repeat(10_000)),
        format!("{}x", "-".repeat(10_000)),
        vec!["x"; 10_000].join("^"),
    ] {
        let err = cx.parse(&deep).unwrap_err();
        assert!(
            err.message.contains("nested more than 100 levels"),
            "{}",
            err.message
        );
    }
}

#[test]
fn powers_of_long_decimals_stay_powers() {
    // found by fuzzing: a 2000-digit decimal to the 333rd power is a number of
    // 660 000 digits, which took a minute to compute exactly; past
    // Rational::MAX_POWER_BITS the power is kept as a power, whose value is the
    // same in double precision
    let mut cx = Context::new();
    let digits = format!("0.3{}", "4".repeat(2000));
    let e = cx.parse(&format!("{digits}^333")).unwrap();
    assert!(
        matches!(cx.node(e), sym::Node::Pow(..)),
        "{}",
        cx.to_plain(e)
    );
    let expected = (0.3 + 4.0 / 90.0_f64).powi(333);
    let got = cx.eval(e, &|_| None);
    assert!((got / expected - 1.0).abs() < 1e-12, "{got} vs {expected}");
    // a short decimal's power is still exact
    let e = cx.parse("0.5^20").unwrap();
    assert_eq!(cx.to_plain(e), "1/1048576");
    // and a fractional power of such a number neither loops nor overflows the
    // stack splitting off its whole part (found by fuzzing the reader)
    let e = cx.parse(&format!("{digits}^(7/3)*{digits}^(1/3)")).unwrap();
    let expected = (0.3 + 4.0 / 90.0_f64).powf(8.0 / 3.0);
    assert!((cx.eval(e, &|_| None) / expected - 1.0).abs() < 1e-12);
}

#[test]
fn number_literals_outside_double_precision_are_errors() {
    let mut cx = Context::new();
    for lit in ["1e400", "1e4096", "1e-400", "1e99999999999999999999"] {
        let err = cx.parse(lit).unwrap_err();
        assert!(
            err.message
                .contains("outside the range of double precision"),
            "{lit}: {}",
            err.message
        );
    }
    assert!(cx.parse("1.7e308").is_ok());
    assert!(cx.parse("2.3e-308").is_ok());
    let long = "1".repeat(20_000);
    assert!(cx.parse(&long).unwrap_err().message.contains("too long"));
    let err = cx.parse("x^100000").unwrap_err();
    assert!(err.message.contains("too large"), "{}", err.message);
    // folded constants leave the range too: refused before the exact power is computed
    let err = cx.parse("l - 9999^999*x").unwrap_err();
    assert_eq!(
        err.message,
        "9999^999 is outside the range of double precision"
    );
    let err = cx.parse("1e300*1e300*x").unwrap_err();
    assert!(
        err.message
            .contains("outside the range of double precision"),
        "{}",
        err.message
    );
    assert!(cx.parse("1e300*1e-300*x").is_ok());
}

#[test]
fn budgets_stop_work_that_explodes() {
    use sym::{Budget, StopReason};
    let mut cx = Context::new();
    // (a + b + c + d + e)^40 would have C(44, 4) = 135 751 terms: it is kept as a power
    let e = cx.parse("(a + b + c + d + e)^40").unwrap();
    let x = cx.expand(e);
    assert_eq!(x, e);
    // a product of sums has no such shortcut: the node budget stops it
    cx.set_budget(Budget {
        max_nodes: cx.node_count() + 10_000,
        max_time: None,
    });
    let p = cx
        .parse("(a + b + c + d + e + f + g + h)^2*(a - b + c - d + e - f + g - h + 1)^2*(a + 2*b + 3*c + 4*d + 5*e + 6*f + 7*g + 8*h)^2")
        .unwrap();
    let x = cx.expand(p);
    assert!(matches!(cx.stop_reason(), Some(StopReason::NodeLimit(_))));
    assert!(cx.is_undefined(x));
    // a new budget clears the stop and the memo entries made while stopped
    cx.set_budget(Budget::default());
    let y = cx.parse("(a + b)^2").unwrap();
    let z = cx.expand(y);
    assert_eq!(cx.to_plain(z), "a^2 + 2*a*b + b^2");
}
