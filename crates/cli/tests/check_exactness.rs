//! `check` on the models SymPy's own test suite brought: equations that are right
//! must pass. The zero test knows |x|·sgn x = x, sgn²x = 1 (x ≠ 0), |x|² = x²; the
//! mass matrix is sampled where the model is defined; point masses may carry a
//! moment; keywords may be names where the grammar is not ambiguous.

mod common;
use common::*;

fn with_model(text: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.lag"), text).unwrap();
    dir
}

fn check(dir: &std::path::Path, extra: &[&str]) -> (Option<i32>, String) {
    let mut args = vec!["check", "m.lag"];
    args.extend_from_slice(extra);
    let o = lagrange_in(dir, &[], &args);
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned() + &stderr(&o),
    )
}

#[test]
fn a_spring_through_its_anchor_passes() {
    // the reproducer: the spring's length is |q|, its direction sgn q; the
    // difference Newton–Euler found was k·q − k·|q|·sgn q, which is 0
    let dir = with_model(
        "parameter m = 1\nparameter k = 2\ncoordinate q = 0.3 rate 0\n\
         particle b mass m at (q, 0)\npoint o on ground at (0, 0)\npoint a on b at (q, 0)\n\
         spring stiffness k between o a\n",
    );
    let (code, out) = check(dir.path(), &[]);
    assert_eq!(code, Some(0), "{out}");
    assert!(out.contains("equation of q          agrees"), "{out}");
}

/// Forms with |x|, sgn x and √(x²) in springs, dampers and forces.
const FORMS: &[&str] = &[
    "spring stiffness k between o a",
    "spring stiffness k between o a length 0.1",
    "spring stiffness k on abs(q)",
    "spring stiffness k on sqrt(q^2) length 0.05",
    "damper coefficient c between o a",
    "damper coefficient c on abs(q)",
    "damper coefficient c on sqrt(q^2)",
    "force (-c*sign(q_dot), 0) at a",
    "force (-k*abs(q)*sign(q), 0) at a",
    "force (-c*q_dot*sign(q)^2, 0) at a",
    "force (-k*sqrt(q^2)*sign(q), 0) at a",
    "force (-k*q/abs(q), 0) at a",
    "potential k*abs(q)^3",
    "spring stiffness k between o2 a",
];

#[test]
fn forms_with_abs_and_sign_pass_and_a_perturbed_one_fails() {
    for form in FORMS {
        let text = format!(
            "parameter m = 1\nparameter k = 2\nparameter c = 0.3\ncoordinate q = 0.3 rate 0.2\n\
             coordinate y = 0.1 rate 0\nparticle b mass m at (q, y)\npoint o on ground at (0, y)\n\
             point o2 on ground at (-1, 0)\npoint a on b at (q, y)\nspring stiffness 1 on y\n{form}\n"
        );
        let dir = with_model(&text);
        let (code, out) = check(dir.path(), &[]);
        assert_eq!(code, Some(0), "{form}:\n{out}");
        // element 0 is the spring on y; element 1 the form: doubled on one side
        let (code, out) = check(dir.path(), &["--perturb-element", "1=2"]);
        assert_eq!(code, Some(1), "{form} perturbed:\n{out}");
        assert!(out.contains("DIFFERS"), "{out}");
    }
}

#[test]
fn derive_prints_no_squared_signs() {
    let dir = with_model(
        "parameter m = 1\nparameter c = 0.3\ncoordinate q = 0.3 rate 0\nparticle b mass m at (q, 0)\n\
         force (-c*sign(q)^2*q_dot, 0) on b at (q, 0)\n",
    );
    let o = lagrange_in(dir.path(), &[], &["derive", "m.lag", "--format", "json"]);
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["forcing"][0], "-c*q_dot");
}

#[test]
fn the_mass_matrix_is_sampled_where_the_model_is_defined() {
    // defined only for |q| < L: M = m L²/(L² − q²) > 0 there; beyond, the bob's
    // height √(L² − q²) is undefined and M is not checked
    let dir = with_model(
        "parameter m = 1\nparameter L = 0.5\nparameter g = 9.81\ncoordinate q = 0.2 rate 0\n\
         particle bob mass m at (q, -sqrt(L^2 - q^2))\ngravity g\n",
    );
    let (code, out) = check(dir.path(), &[]);
    assert_eq!(code, Some(0), "{out}");
    assert!(out.contains("mass matrix positive definite at"), "{out}");
    assert!(out.contains("not checked at"), "{out}");
    assert!(!out.contains("NOT positive definite"), "{out}");
}

#[test]
fn a_point_mass_may_carry_a_moment() {
    // a bead of mass m and no inertia at radius l, turned by a torque T on its own
    // frame: M = m l², f = T (by hand)
    let dir = with_model(
        "parameter m = 1\nparameter l = 1\nparameter T = 0.5\ncoordinate phi = 0.2 rate 0\n\
         body bead mass m inertia 0 angle phi at (l*cos(phi), l*sin(phi))\nmoment T on bead\n",
    );
    let (code, out) = check(dir.path(), &[]);
    assert_eq!(code, Some(0), "{out}");
    let o = lagrange_in(dir.path(), &[], &["derive", "m.lag", "--format", "json"]);
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["mass_matrix"][0][0], "l^2*m");
    assert_eq!(json["forcing"][0], "T");
    // or the same torque as a generalized force on the coordinate, on a particle
    let dir = with_model(
        "parameter m = 1\nparameter l = 1\nparameter T = 0.5\ncoordinate phi = 0.2 rate 0\n\
         particle bead mass m at (l*cos(phi), l*sin(phi))\nmoment T on phi\n",
    );
    let (code, out) = check(dir.path(), &[]);
    assert_eq!(code, Some(0), "{out}");
    let o = lagrange_in(dir.path(), &[], &["derive", "m.lag", "--format", "json"]);
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["forcing"][0], "T");
}

#[test]
fn keywords_are_names_where_the_grammar_allows() {
    // joints named `pin` and `slider`, a parameter named `mass` (in parentheses
    // where the statement also takes the keyword `mass`)
    let dir = with_model(
        "parameter mass = 2\nparameter l = 1\nparameter g = 9.81\ncoordinate x = 0 rate 1\n\
         coordinate th = 0.3\nparticle cart mass (mass) at (x, 0)\n\
         body rod mass 1 inertia l^2/12 angle th at (x + l/2*sin(th), -l/2*cos(th))\n\
         joint slider slider ground cart at (x, 0) along (1, 0)\n\
         joint pin pin cart rod at (x, 0)\n\
         friction at pin coefficient 0.1 radius 0.01 normal resultant\n\
         damper coefficient 0.2 at slider\ngravity g\n",
    );
    let (code, out) = check(dir.path(), &[]);
    assert_eq!(code, Some(0), "{out}");
    // where it is ambiguous, the error says why
    let dir = with_model(
        "parameter at = 1\ncoordinate x\nparticle p mass 1 at (at, x)\nparticle q mass at at (x, 0)\n",
    );
    let (code, out) = check(dir.path(), &[]);
    assert_eq!(code, Some(2), "{out}");
    assert!(
        out.contains("`at` is given twice (`at` is also a declared name"),
        "{out}"
    );
}
