//! Properties over random expressions (proptest, 256+ cases each): the symbolic
//! derivative against a central finite difference, simplification and display
//! forms against the original value, print → parse round trips, balanced LaTeX.

use proptest::prelude::*;
use sym::{Context, Id, Style};

/// A random expression over x, y, z that is finite and smooth on [-2, 2]³.
#[derive(Clone, Debug)]
enum Gen {
    Var(u8),
    Int(i8),
    Frac(i8, u8),
    Add(Box<Gen>, Box<Gen>),
    Sub(Box<Gen>, Box<Gen>),
    Mul(Box<Gen>, Box<Gen>),
    /// a / (b² + 1): never divides by zero
    SafeDiv(Box<Gen>, Box<Gen>),
    Pow(Box<Gen>, u8),
    Neg(Box<Gen>),
    Sin(Box<Gen>),
    Cos(Box<Gen>),
    /// sqrt(a² + 1)
    SafeSqrt(Box<Gen>),
    /// exp(sin(a)): bounded
    SafeExp(Box<Gen>),
    Abs(Box<Gen>),
    Sign(Box<Gen>),
}

fn gen() -> impl Strategy<Value = Gen> {
    gen_of(false)
}

/// Expressions with |x| and sgn x as well (not for derivative tests, which would
/// meet their kinks).
fn gen_with_abs() -> impl Strategy<Value = Gen> {
    gen_of(true)
}

fn gen_of(with_abs: bool) -> impl Strategy<Value = Gen> {
    let leaf = prop_oneof![
        (0u8..3).prop_map(Gen::Var),
        (-3i8..=3).prop_map(Gen::Int),
        ((-5i8..=5), (1u8..=4)).prop_map(|(n, d)| Gen::Frac(n, d)),
    ];
    leaf.prop_recursive(4, 24, 2, move |inner| {
        let b = |g: Gen| Box::new(g);
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Gen::Add(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Gen::Sub(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Gen::Mul(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Gen::SafeDiv(b(x), b(y))),
            (inner.clone(), 0u8..4).prop_map(move |(x, k)| Gen::Pow(b(x), k)),
            inner.clone().prop_map(move |x| Gen::Neg(b(x))),
            inner.clone().prop_map(move |x| Gen::Sin(b(x))),
            inner.clone().prop_map(move |x| Gen::Cos(b(x))),
            inner.clone().prop_map(move |x| Gen::SafeSqrt(b(x))),
            inner.clone().prop_map(move |x| Gen::SafeExp(b(x))),
            inner
                .clone()
                .prop_map(move |x| if with_abs { Gen::Abs(b(x)) } else { x }),
            inner.prop_map(move |x| if with_abs { Gen::Sign(b(x)) } else { x }),
        ]
    })
}

const VARS: [&str; 3] = ["x", "y", "z"];

fn build(cx: &mut Context, g: &Gen) -> Id {
    match g {
        Gen::Var(i) => cx.parameter(VARS[*i as usize]),
        Gen::Int(n) => cx.int(*n as i64),
        Gen::Frac(n, d) => cx.frac(*n as i64, *d as i64),
        Gen::Add(a, b) => {
            let (a, b) = (build(cx, a), build(cx, b));
            cx.add2(a, b)
        }
        Gen::Sub(a, b) => {
            let (a, b) = (build(cx, a), build(cx, b));
            cx.sub(a, b)
        }
        Gen::Mul(a, b) => {
            let (a, b) = (build(cx, a), build(cx, b));
            cx.mul2(a, b)
        }
        Gen::SafeDiv(a, b) => {
            let (a, b) = (build(cx, a), build(cx, b));
            let b2 = cx.powi(b, 2);
            let one = cx.one();
            let d = cx.add2(b2, one);
            cx.div(a, d)
        }
        Gen::Pow(a, k) => {
            let a = build(cx, a);
            cx.powi(a, *k as i64)
        }
        Gen::Neg(a) => {
            let a = build(cx, a);
            cx.neg(a)
        }
        Gen::Sin(a) => {
            let a = build(cx, a);
            cx.sin(a)
        }
        Gen::Cos(a) => {
            let a = build(cx, a);
            cx.cos(a)
        }
        Gen::SafeSqrt(a) => {
            let a = build(cx, a);
            let a2 = cx.powi(a, 2);
            let one = cx.one();
            let s = cx.add2(a2, one);
            cx.sqrt(s)
        }
        Gen::SafeExp(a) => {
            let a = build(cx, a);
            let s = cx.sin(a);
            cx.fun(sym::Func::Exp, s)
        }
        Gen::Abs(a) => {
            let a = build(cx, a);
            cx.fun(sym::Func::Abs, a)
        }
        Gen::Sign(a) => {
            let a = build(cx, a);
            cx.fun(sym::Func::Sign, a)
        }
    }
}

fn eval_at(cx: &Context, e: Id, p: [f64; 3]) -> f64 {
    let vals: Vec<(&str, f64)> = VARS.iter().copied().zip(p).collect();
    cx.eval_named(e, &vals)
}

/// Are the arguments of every |·| and sgn in `e` clearly nonzero at `p`? Where
/// one is (nearly) zero, sgn² = 1 and |x|·sgn x = x need not hold in floating point.
fn away_from_kinks(cx: &Context, e: Id, p: [f64; 3]) -> bool {
    let mut stack = vec![e];
    while let Some(x) = stack.pop() {
        if let sym::Node::Fun(sym::Func::Abs | sym::Func::Sign, a) = cx.node(x) {
            if eval_at(cx, *a, p).abs() < 1e-6 {
                return false;
            }
        }
        stack.extend(cx.children(x));
    }
    true
}

fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= abs + rel * a.abs().max(b.abs())
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    [-2.0f64..2.0, -2.0f64..2.0, -2.0f64..2.0]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn derivative_matches_central_difference(g in gen(), p in point(), var in 0usize..3) {
        let mut cx = Context::new();
        let e = build(&mut cx, &g);
        let s = cx.parameter(VARS[var]);
        let s = cx.as_symbol(s).unwrap();
        let d = cx.diff(e, s);
        let exact = eval_at(&cx, d, p);
        // Richardson-extrapolated central difference: error O(h⁴)
        let fd = |h: f64| {
            let (mut a, mut b) = (p, p);
            a[var] += h;
            b[var] -= h;
            (eval_at(&cx, e, a) - eval_at(&cx, e, b)) / (2.0 * h)
        };
        let richardson = |h: f64| (4.0 * fd(h / 2.0) - fd(h)) / 3.0;
        let (approx, coarse) = (richardson(1e-4), richardson(2e-4));
        // the difference of two step sizes bounds the truncation error of the finer one
        let scale = eval_at(&cx, e, p).abs().max(1.0);
        let tol = 1e-6 * scale + 10.0 * (approx - coarse).abs();
        prop_assert!(close(exact, approx, 1e-6, tol),
            "d/d{} of {} = {} gave {}, finite difference {}",
            VARS[var], cx.to_plain(e), cx.to_plain(d), exact, approx);
    }

    #[test]
    fn linear_coefficients_recover_the_parts_of_a_linear_combination(
        c0 in gen(), c1 in gen(), r in gen(), p in point(),
    ) {
        // e = c0·u + c1·v + r, expanded and simplified the way equations of motion
        // are: the coefficients on u and v and the rest must be c0, c1 and r again
        let mut cx = Context::new();
        let (u, v) = (cx.parameter("u"), cx.parameter("v"));
        let (a, b, rest) = (build(&mut cx, &c0), build(&mut cx, &c1), build(&mut cx, &r));
        let (au, bv) = (cx.mul2(a, u), cx.mul2(b, v));
        let e = cx.add(&[au, bv, rest]);
        let e = cx.simplify(e);
        let vars = [cx.as_symbol(u).unwrap(), cx.as_symbol(v).unwrap()];
        let lf = cx.linear_coefficients(e, &vars).unwrap();
        for (got, want) in [(lf.coefficients[0], a), (lf.coefficients[1], b), (lf.rest, rest)] {
            let (x, y) = (eval_at(&cx, got, p), eval_at(&cx, want, p));
            prop_assert!(close(x, y, 1e-9, 1e-9), "{} gave {} = {}, expected {} = {}",
                cx.to_plain(e), cx.to_plain(got), x, cx.to_plain(want), y);
        }
    }

    #[test]
    fn simplify_preserves_value(g in gen_with_abs(), p in point()) {
        let mut cx = Context::new();
        let e = build(&mut cx, &g);
        prop_assume!(away_from_kinks(&cx, e, p));
        let s = cx.simplify(e);
        let (a, b) = (eval_at(&cx, e, p), eval_at(&cx, s, p));
        prop_assert!(close(a, b, 1e-9, 1e-9), "{} = {} but simplified {} = {}",
            cx.to_plain(e), a, cx.to_plain(s), b);
        // idempotent: the canonical form of a canonical form is itself
        prop_assert_eq!(cx.simplify(s), s);
    }

    #[test]
    fn gathering_like_terms_preserves_value(g in gen_with_abs(), p in point()) {
        // x varies (a coordinate), y and z are constants: terms sharing their
        // x-dependent factors are gathered
        let mut cx = Context::new();
        cx.coordinate("x");
        let e = build(&mut cx, &g);
        prop_assume!(away_from_kinks(&cx, e, p));
        let d = cx.display_form(e);
        let c = cx.collect_like(d);
        let (a, b) = (eval_at(&cx, d, p), eval_at(&cx, c, p));
        prop_assert!(close(a, b, 1e-9, 1e-9), "{} = {} but gathered {} = {}",
            cx.to_plain(d), a, cx.to_plain(c), b);
        // what is printed reads back as the same value
        let back = cx.parse(&cx.to_plain(c)).unwrap();
        let r = eval_at(&cx, back, p);
        prop_assert!(close(a, r, 1e-9, 1e-9), "{} read back as {}", cx.to_plain(c), r);
    }

    #[test]
    fn display_form_preserves_value(g in gen_with_abs(), p in point()) {
        let mut cx = Context::new();
        let e = build(&mut cx, &g);
        prop_assume!(away_from_kinks(&cx, e, p));
        let d = cx.display_form(e);
        let (a, b) = (eval_at(&cx, e, p), eval_at(&cx, d, p));
        prop_assert!(close(a, b, 1e-9, 1e-9), "{} = {} but display form {} = {}",
            cx.to_plain(e), a, cx.to_plain(d), b);
    }

    #[test]
    fn together_preserves_value_and_display_is_equivalent(g in gen_with_abs(), p in point()) {
        let mut cx = Context::new();
        let e = build(&mut cx, &g);
        prop_assume!(away_from_kinks(&cx, e, p));
        let (n, d) = cx.together(e);
        let q = cx.div(n, d);
        let (a, b) = (eval_at(&cx, e, p), eval_at(&cx, q, p));
        prop_assert!(close(a, b, 1e-8, 1e-8), "{} = {} but {} / {} = {}",
            cx.to_plain(e), a, cx.to_plain(n), cx.to_plain(d), b);
        let shown = cx.display_form(e);
        prop_assert!(cx.equivalent(e, shown), "{} not recognised equal to its display form {}",
            cx.to_plain(e), cx.to_plain(shown));
    }

    #[test]
    fn print_then_parse_gives_the_same_node(g in gen_with_abs()) {
        let mut cx = Context::new();
        let e = build(&mut cx, &g);
        for x in [e, cx.simplify(e)] {
            let text = cx.to_plain(x);
            let back = cx.parse(&text).expect("printed text parses");
            prop_assert_eq!(back, x, "{} parsed back as {}", text, cx.to_plain(back));
        }
    }

    #[test]
    fn latex_braces_balance(g in gen()) {
        let mut cx = Context::new();
        let e = build(&mut cx, &g);
        let s = cx.simplify(e);
        for x in [e, s] {
            let tex = cx.print(x, Style::Latex);
            let mut depth = 0i64;
            for c in tex.chars() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ => {}
                }
                prop_assert!(depth >= 0, "closing brace before opening in {}", tex);
            }
            prop_assert_eq!(depth, 0, "unbalanced braces in {}", tex);
            prop_assert_eq!(tex.matches("\\left").count(), tex.matches("\\right").count());
        }
    }

    #[test]
    fn time_derivative_is_the_chain_rule(g in gen(), p in point(), v in point()) {
        // substitute coordinates for x, y and time for z, then compare d/dt with
        // Σ ∂e/∂qᵢ q̇ᵢ + ∂e/∂t evaluated numerically
        let mut cx = Context::new();
        let e0 = build(&mut cx, &g);
        let q1 = cx.coordinate("q1");
        let q2 = cx.coordinate("q2");
        let t = cx.t();
        let (x, y, z) = (cx.parameter("x"), cx.parameter("y"), cx.parameter("z"));
        let (x, y, z) = (cx.as_symbol(x).unwrap(), cx.as_symbol(y).unwrap(), cx.as_symbol(z).unwrap());
        let e = cx.substitute(e0, &[(x, q1), (y, q2), (z, t)]);
        let d = cx.time_derivative(e);
        let vals = [("q1", p[0]), ("q2", p[1]), ("t", p[2]), ("q1_dot", v[0]), ("q2_dot", v[1])];
        let exact = cx.eval_named(d, &vals);
        // along q(s) = q + s q̇, t(s) = t + s
        let at = |s: f64| cx.eval_named(e, &[("q1", p[0] + s * v[0]), ("q2", p[1] + s * v[1]), ("t", p[2] + s)]);
        let fd = |h: f64| (at(h) - at(-h)) / (2.0 * h);
        let richardson = |h: f64| (4.0 * fd(h / 2.0) - fd(h)) / 3.0;
        let (approx, coarse) = (richardson(1e-4), richardson(2e-4));
        let scale = at(0.0).abs().max(1.0) * (1.0 + v[0].abs() + v[1].abs());
        let tol = 1e-6 * scale + 10.0 * (approx - coarse).abs();
        prop_assert!(close(exact, approx, 1e-6, tol), "d/dt {} = {}: {} vs {}",
            cx.to_plain(e), cx.to_plain(d), exact, approx);
    }
}
