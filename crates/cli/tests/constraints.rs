//! Constraints from the command line: initial states that cannot be made
//! consistent, constraints that repeat others or that nothing satisfies, each
//! shown at its statement with exit code 2; the minimal equations on request.

mod common;
use common::*;

const PENDULUM: &str = "parameter m = 1\nparameter l = 1\nparameter g = 9.81\n\
coordinate x = 0.6 rate 0\ncoordinate y guess -1 rate 0\n\
particle bob mass m at (x, y)\nconstraint rod: sqrt(x^2 + y^2) = l\ngravity g\n";

/// Runs `args` on `text` saved as `model.lag`.
fn run_on(text: &str, args: &[&str]) -> std::process::Output {
    let dir = tempfile::tempdir().expect("a temporary directory");
    std::fs::write(dir.path().join("model.lag"), text).expect("writes");
    lagrange_in(dir.path(), &[], args)
}

fn simulate(text: &str) -> std::process::Output {
    run_on(
        text,
        &["simulate", "model.lag", "--t-end", "1", "-o", "out.csv"],
    )
}

/// Asserts exit code 2 and a diagnostic that points at line `line` of the model
/// and says `says`.
fn assert_spanned(o: &std::process::Output, line: usize, says: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains(says), "expected `{says}` in:\n{e}");
    assert!(
        e.contains(&format!("model.lag:{line}:")),
        "expected line {line} in:\n{e}"
    );
}

#[test]
fn the_pendulum_as_written_is_consistent() {
    let o = simulate(PENDULUM);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn initial_values_that_break_a_constraint_are_shown_at_it() {
    // both coordinates given, 0.6² + 0.3² ≠ 1
    let text = PENDULUM.replace("coordinate y guess -1", "coordinate y = 0.3");
    assert_spanned(&simulate(&text), 7, "the initial state does not satisfy it");
    // rates given that the constraint forbids: ẋ x + ẏ y ≠ 0
    let text = PENDULUM
        .replace("coordinate x = 0.6 rate 0", "coordinate x = 0.6 rate 1")
        .replace(
            "coordinate y guess -1 rate 0",
            "coordinate y guess -1 rate 1",
        );
    assert_spanned(&simulate(&text), 7, "the initial rates do not satisfy it");
}

#[test]
fn a_constraint_that_repeats_another_is_named() {
    let text = format!("{PENDULUM}constraint rod2: 2*x^2 + 2*y^2 = 2*l^2\n");
    assert_spanned(&simulate(&text), 9, "the constraint `rod2` repeats `rod`");
}

#[test]
fn a_constraint_nothing_satisfies_is_named() {
    let text = PENDULUM.replace("sqrt(x^2 + y^2) = l", "x^2 + y^2 = -1");
    assert_spanned(
        &simulate(&text),
        7,
        "no coordinates near the initial state satisfy it",
    );
    // one that involves only coordinates whose values are given (y is left free,
    // but it does not enter)
    let text = format!("{PENDULUM}constraint fixed: x = 0.5\n");
    assert_spanned(&simulate(&text), 9, "involves none of the coordinates");
}

#[test]
fn a_constraint_without_coordinates_is_refused_when_read() {
    let text = format!("{PENDULUM}constraint silly: l = 2\n");
    for cmd in ["derive", "check", "simulate"] {
        let o = if cmd == "simulate" {
            simulate(&text)
        } else {
            run_on(&text, &[cmd, "model.lag"])
        };
        assert_spanned(&o, 9, "involves no coordinate");
    }
}

#[test]
fn derive_eliminates_on_request_in_the_coordinates_named() {
    let o = run_on(PENDULUM, &["derive", "model.lag", "--eliminate"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(text.contains("Minimal equations"), "{text}");
    // (rates print as the letter and a combining dot above)
    assert!(text.contains("y\u{307} = −x·x\u{307}/y"), "{text}");
    let o = run_on(
        PENDULUM,
        &[
            "derive",
            "model.lag",
            "--independent",
            "y",
            "--format",
            "json",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(v["minimal"]["independent"], serde_json::json!(["y"]));
    assert_eq!(v["minimal"]["dependent_rates"][0]["rate"], "x_dot");
    assert_eq!(
        v["minimal"]["dependent_rates"][0]["expression"],
        "-y*y_dot/x"
    );
    // unknown names and models without constraints say so
    let o = run_on(PENDULUM, &["derive", "model.lag", "--independent", "z"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`z` is not a coordinate"),
        "{}",
        stderr(&o)
    );
    let o = run_on(PENDULUM, &["derive", "model.lag", "--independent", "x,y"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("1 constraints leave 1 independent coordinates; 2 were named"),
        "{}",
        stderr(&o)
    );
    let free = "parameter m = 1\ncoordinate x = 0 rate 1\nparticle p mass m at (x, 0)\n";
    let o = run_on(free, &["derive", "model.lag", "--eliminate"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no constraints"), "{}", stderr(&o));
}

#[test]
fn a_pin_cannot_close_a_loop_in_space() {
    let text = "parameter m = 1\ncoordinate a = 0.1\ncoordinate b = 0.2\ncoordinate x guess 0\n\
        body p mass m inertia (1, 1, 1) at (x, 0, 0) rotation zx (a, b)\n\
        joint j pin ground p from (0, 0, 0) to (1, 0, 0)\n";
    let o = run_on(text, &["derive", "model.lag"]);
    assert_spanned(&o, 6, "a pin closes a loop only in a planar model");
}

#[test]
fn a_rolling_contact_reports_its_normal_force_in_derive_and_in_the_csv() {
    // Newton's law on the disc along the vertical, z_G = r cos θ (by hand):
    // N = m g + m z̈_G = m g − m r (sin θ θ̈ + cos θ θ̇²)
    let o = lagrange(&["derive", "examples/rolling_disk.lag"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("N_contact = g·m − m·r·sin θ·θ̈ − m·r·cos θ·θ̇²"),
        "{out}"
    );
    let o = lagrange(&["simulate", "examples/rolling_disk.lag", "--t-end", "0.1"]);
    let csv = String::from_utf8_lossy(&o.stdout);
    let header = csv.lines().next().unwrap_or_default();
    assert!(header.split(',').any(|c| c == "N_contact"), "{header}");
}
