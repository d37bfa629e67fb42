//! `lagrange linearize` and `lagrange equilibria` from the command line: the
//! numbers (checked against hand results in crates/analysis/tests), the formats,
//! and bad input.

mod common;
use common::*;
use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let o = lagrange(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("json")
}

#[test]
fn linearize_gives_the_matrices_the_state_space_and_the_modes() {
    let v = json(&[
        "linearize",
        "examples/cart_pendulum.lag",
        "--about",
        "X=0,theta=0",
        "--format",
        "json",
    ]);
    assert_eq!(v["equilibrium"], true);
    assert_eq!(
        v["symbolic"]["M0"],
        serde_json::json!([["m + M", "l*m/2"], ["l*m/2", "l^2*m/3"]])
    );
    assert_eq!(
        v["symbolic"]["K0"],
        serde_json::json!([["k", "0"], ["0", "g*l*m/2"]])
    );
    // A's lower left block is −M₀⁻¹K₀: with M₀ = [[3, 0.4], [0.4, 0.64/3]] and
    // K₀ = diag(50, 3.924), det M₀ = 0.48, so −M₀⁻¹K₀ = [[−22.2222, 3.27], [41.6667, −24.525]]
    let a = &v["A"];
    let expect = [
        [-50.0 * (0.64 / 3.0) / 0.48, 0.4 * 3.924 / 0.48],
        [0.4 * 50.0 / 0.48, -3.0 * 3.924 / 0.48],
    ];
    for i in 0..2 {
        for j in 0..2 {
            let x = a[2 + i][j].as_f64().unwrap();
            assert!(
                (x - expect[i][j]).abs() < 1e-12 * expect[i][j].abs(),
                "A[{}][{j}] = {x}",
                2 + i
            );
        }
    }
    assert_eq!(v["modes"]["stability"], "stable");
    assert_eq!(v["modes"]["undamped"].as_array().unwrap().len(), 2);
    // an output of our own: the rod's tip, C = ∂h/∂x at the point
    let v = json(&[
        "linearize",
        "examples/cart_pendulum.lag",
        "--output",
        "tip=X + l*sin(theta)",
        "--format",
        "json",
    ]);
    assert_eq!(v["outputs"], serde_json::json!(["tip"]));
    assert_eq!(v["C"], serde_json::json!([[1.0, 0.8, 0.0, 0.0]]));
    // the default point is the equilibrium nearest the initial state
    assert_eq!(v["about"]["X"], "0");
    assert_eq!(v["about"]["theta"], "0");
}

#[test]
fn linearize_about_a_point_that_is_not_an_equilibrium_says_so() {
    let v = json(&[
        "linearize",
        "examples/cart_pendulum.lag",
        "--about",
        "X=0.1,theta=0.3",
        "--format",
        "json",
    ]);
    assert_eq!(v["equilibrium"], false);
    assert!(v["symbolic"].is_null());
    let o = lagrange(&[
        "linearize",
        "examples/cart_pendulum.lag",
        "--about",
        "X=0.1,theta=0.3",
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("not an equilibrium"), "{text}");
}

#[test]
fn the_report_formats_typeset_the_linearization() {
    let o = lagrange(&[
        "linearize",
        "examples/cart_pendulum_damped.lag",
        "--format",
        "markdown",
    ]);
    let md = String::from_utf8(o.stdout).unwrap();
    assert!(
        md.starts_with("# Linearization of `cart_pendulum_damped`"),
        "{md}"
    );
    assert!(md.contains("asymptotically stable"), "{md}");
    let o = lagrange(&[
        "linearize",
        "examples/cart_pendulum_damped.lag",
        "--format",
        "latex",
    ]);
    let tex = String::from_utf8(o.stdout).unwrap();
    assert!(tex.contains("\\begin{bmatrix}"), "{tex}");
    assert!(!tex.contains('θ'), "Unicode math leaked into LaTeX");
}

#[test]
fn equilibria_are_listed_with_their_stability() {
    let v = json(&[
        "equilibria",
        "examples/double_pendulum.lag",
        "--format",
        "json",
    ]);
    let list = v["equilibria"].as_array().unwrap();
    let got: Vec<(Value, Value)> = list
        .iter()
        .map(|e| (e["exact"].clone(), e["stability"].clone()))
        .collect();
    assert_eq!(
        got,
        vec![
            (serde_json::json!(["0", "0"]), Value::from("stable")),
            (serde_json::json!(["0", "pi"]), Value::from("unstable")),
            (serde_json::json!(["pi", "0"]), Value::from("unstable")),
            (serde_json::json!(["pi", "pi"]), Value::from("unstable")),
        ]
    );
    let o = lagrange(&["equilibria", "examples/double_pendulum.lag"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("4 found"), "{text}");
    assert!(text.contains("θ₁ = π, θ₂ = π: unstable"), "{text}");
}

#[test]
fn what_cannot_be_linearized_is_said_so() {
    for (model, says) in [
        ("examples/cart_pendulum_coulomb.lag", "Coulomb friction"),
        ("examples/four_bar.lag", "constraints"),
    ] {
        for cmd in ["linearize", "equilibria"] {
            let o = lagrange(&[cmd, model]);
            assert_eq!(o.status.code(), Some(2), "{cmd} {model}");
            assert!(stderr(&o).contains(says), "{}", stderr(&o));
        }
    }
    let o = lagrange(&["linearize", "examples/cart_pendulum.lag", "--about", "Y=0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`Y` is not a coordinate"),
        "{}",
        stderr(&o)
    );
    let o = lagrange(&[
        "linearize",
        "examples/cart_pendulum.lag",
        "--about",
        "X=theta",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("may not depend on"), "{}", stderr(&o));
    let o = lagrange(&[
        "equilibria",
        "examples/cart_pendulum.lag",
        "--range",
        "X=2:1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("LOW must be below HIGH"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_constrained_model_is_linearized_in_its_independent_coordinates() {
    // the Cartesian pendulum about the bottom: ω = √(g/l) = √9.81 = 3.13209 rad/s
    let o = lagrange(&[
        "linearize",
        "examples/pendulum_cartesian.lag",
        "--about",
        "x=0,y=-l",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        out.contains("in the independent coordinates (x; the others follow from the constraints)"),
        "{out}"
    );
    assert!(out.contains("Mode 1: ω = 3.13209 rad/s"), "{out}");
    assert!(
        out.contains("The operating point is stable (undamped oscillations)."),
        "{out}"
    );
    // a point off the rod, and no point at all
    let o = lagrange(&[
        "linearize",
        "examples/pendulum_cartesian.lag",
        "--about",
        "x=0,y=0",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("the operating point is not on the constraint `rod`"),
        "{}",
        stderr(&o)
    );
    let o = lagrange(&["linearize", "examples/pendulum_cartesian.lag"]);
    assert!(
        stderr(&o).contains("linearize it about a point on its constraints with --about"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_huge_search_range_finds_only_the_true_equilibria() {
    // X = ±1e12 starts put k·X = 5e13 in the cart's equation; the pendulum's
    // must still be judged on its own scale (there were 14 "equilibria" with
    // sin θ ≈ 0.05); by hand: X = 0 with θ = 0 or π
    let o = lagrange(&[
        "equilibria",
        "examples/cart_pendulum.lag",
        "--range",
        "X=-1e12:1e12",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let found = v["equilibria"].as_array().unwrap();
    assert_eq!(found.len(), 2, "{found:?}");
}
