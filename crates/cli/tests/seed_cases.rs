//! The four seed cases through `lagrange derive --format json`: M and f against the
//! hand derivation of lecture 14 as corrected in shared/seed/ERRATA.md (E2–E7),
//! re-derived by hand for this test:
//!
//! T = (m+M)/2 Ẋ² + (m l/2) Ẋ θ̇ cos θ + (m l²/6) θ̇²,  V = k X²/2 − w (l/2) cos θ,
//! X:  (M+m) Ẍ + (m l/2) cos θ θ̈ − (m l/2) sin θ θ̇² + k X = Q_X
//! θ:  (m l/2) cos θ Ẍ + (m l²/3) θ̈ + (w l/2) sin θ = Q_θ
//! with (Q_X, Q_θ) = (0, 0), (f₁ + f₂ cos θ, f₂ l), (−c Ẋ, −C_d θ̇); for (d) the
//! pin's normal reaction along the rod N = w cos θ + (m l/2) θ̇² − m Ẍ sin θ and the
//! friction moment −μ e s N moved to the left-hand side.

mod common;
use common::*;

use serde_json::Value;
use sym::Context;

fn derive_json(case: &str) -> Value {
    let out = lagrange(&["derive", case, "--format", "json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

/// A context with the seed's coordinates and inputs, and `w` and the sliding
/// direction replaced by what they stand for.
struct Seed {
    cx: Context,
}

impl Seed {
    fn new() -> Seed {
        let mut cx = Context::new();
        cx.coordinate("X");
        cx.coordinate("theta");
        cx.input("f1");
        cx.input("f2");
        Seed { cx }
    }

    fn canonical(&mut self, text: &str) -> sym::Id {
        let e = self
            .cx
            .parse(text)
            .unwrap_or_else(|err| panic!("`{text}`: {err}"));
        let w = self.cx.parse("m*g").unwrap();
        let s = self.cx.parse("s").unwrap();
        let (ws, ss) = (self.cx.lookup("w").unwrap(), self.cx.lookup("s_pivot"));
        let mut map = vec![(ws, w)];
        if let Some(sp) = ss {
            map.push((sp, s));
        }
        let e = self.cx.substitute(e, &map);
        self.cx.simplify(e)
    }

    fn assert_same(&mut self, got: &Value, expected: &str, what: &str) {
        let got_text = got.as_str().unwrap_or_else(|| panic!("{what} is a string"));
        let a = self.canonical(got_text);
        let b = self.canonical(expected);
        // exact: the difference, over a common denominator, simplifies to 0
        assert!(
            self.cx.equivalent(a, b),
            "{what}: got {got_text}, expected {expected} (difference {})",
            {
                let d = self.cx.sub(a, b);
                let d = self.cx.simplify(d);
                self.cx.to_plain(d)
            }
        );
    }
}

fn check_case(case: &str, q_x: &str, q_theta: &str) {
    let j = derive_json(case);
    let mut s = Seed::new();
    let _ = s.canonical("w + s_pivot"); // declare both names before comparing
    let m = &j["mass_matrix"];
    s.assert_same(&m[0][0], "M + m", "M[X][X]");
    s.assert_same(&m[0][1], "m*l/2*cos(theta)", "M[X][theta]");
    s.assert_same(&m[1][0], "m*l/2*cos(theta)", "M[theta][X]");
    s.assert_same(&m[1][1], "m*l^2/3", "M[theta][theta]");
    let f = &j["forcing"];
    s.assert_same(
        &f[0],
        &format!("-k*X + m*l/2*theta_dot^2*sin(theta) + {q_x}"),
        "f[X]",
    );
    s.assert_same(&f[1], &format!("-w*l/2*sin(theta) + {q_theta}"), "f[theta]");
    s.assert_same(&j["generalized_forces"]["X"], q_x, "Q_X");
    s.assert_same(&j["generalized_forces"]["theta"], q_theta, "Q_theta");
    assert_eq!(j["coordinates"][0]["velocity"], "X_dot");
    assert_eq!(j["coordinates"][1]["acceleration"], "theta_ddot");
    assert_eq!(j["mass_matrix_symmetric"], true);
}

#[test]
fn case_a_conservative() {
    check_case("examples/cart_pendulum", "0", "0");
}

#[test]
fn case_b_external_forces() {
    check_case(
        "examples/cart_pendulum_forced",
        "f1 + f2*cos(theta)",
        "f2*l",
    );
}

#[test]
fn case_c_viscous_dissipation() {
    check_case(
        "examples/cart_pendulum_damped",
        "-c*X_dot",
        "-C_d*theta_dot",
    );
}

#[test]
fn case_d_coulomb_friction_in_the_pivot() {
    let j = derive_json("examples/cart_pendulum_coulomb");
    let mut s = Seed::new();
    let _ = s.canonical("w + s_pivot");
    let fr = &j["frictions"][0];
    s.assert_same(
        &fr["normal"],
        "w*cos(theta) + m*l/2*theta_dot^2 - m*X_ddot*sin(theta)",
        "N",
    );
    assert_eq!(fr["direction"], "s_pivot");
    let m = &j["mass_matrix"];
    s.assert_same(&m[0][0], "M + m", "M[X][X]");
    s.assert_same(&m[0][1], "m*l/2*cos(theta)", "M[X][theta]");
    s.assert_same(
        &m[1][0],
        "m*l/2*cos(theta) - mu*e*s*m*sin(theta)",
        "M[theta][X]",
    );
    s.assert_same(&m[1][1], "m*l^2/3", "M[theta][theta]");
    let f = &j["forcing"];
    s.assert_same(&f[0], "-k*X + m*l/2*theta_dot^2*sin(theta)", "f[X]");
    s.assert_same(
        &f[1],
        "-w*l/2*sin(theta) - mu*e*s*(w*cos(theta) + m*l/2*theta_dot^2)",
        "f[theta]",
    );
    assert_eq!(j["mass_matrix_symmetric"], false);
    // stuck: θ̈ = 0, so Ẍ = (−kX + (ml/2) sin θ θ̇²)/(M+m) and the holding moment is
    // τ = (ml/2) cos θ Ẍ + (wl/2) sin θ (θ row with the friction replaced by τ)
    s.assert_same(
        &fr["holding_moment"],
        "m*l/2*cos(theta)*(-k*X + m*l/2*sin(theta)*theta_dot^2)/(M + m) + w*l/2*sin(theta)",
        "holding moment",
    );
}

#[test]
fn reactions_are_newtons_law_on_the_rod() {
    // R = m a_G − m g with a_G = (Ẍ + (l/2)(cos θ θ̈ − sin θ θ̇²), (l/2)(sin θ θ̈ + cos θ θ̇²))
    let j = derive_json("examples/cart_pendulum");
    let mut s = Seed::new();
    let _ = s.canonical("w + s_pivot");
    let r = &j["reactions"][0];
    assert_eq!(r["joint"], "pivot");
    assert_eq!(r["parent"], "cart");
    assert_eq!(r["child"], "rod");
    s.assert_same(
        &r["force"][0],
        "m*(X_ddot + l/2*(cos(theta)*theta_ddot - sin(theta)*theta_dot^2))",
        "R_x",
    );
    s.assert_same(
        &r["force"][1],
        "m*l/2*(sin(theta)*theta_ddot + cos(theta)*theta_dot^2) + w",
        "R_y",
    );
    assert!(r["force_eliminated"].is_array());
}
