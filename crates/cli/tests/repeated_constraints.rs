//! A constraint that repeats earlier ones (issue 24) is refused at its statement
//! by every command, as `simulate` already did: `derive` printed equations with a
//! singular [M Aᵀ; A 0], `check` said all passed, `derive --eliminate` said "1
//! were named" when none was.

mod common;
use common::*;

/// Two particles on a line; ẋ = ẏ stated twice (the second is twice the first:
/// by hand, its row of A is (2, −2) = 2 · (1, −1)).
const TWICE: &str = "parameter m = 1\ncoordinate x = 0 rate 1\ncoordinate y = 0 rate 1
particle a mass m at (x, 0)
particle b mass m at (y, 1)
constraint same: rate x_dot - y_dot = 0
constraint again: rate 2*x_dot - 2*y_dot = 0
";

/// Three coordinates; the third constraint is the sum of the first two (rows
/// (1, −1, 0) + (0, 1, −1) = (1, 0, −1), by hand): no multiple of one of them.
const SUM: &str = "parameter m = 1\ncoordinate x = 0\ncoordinate y = 0\ncoordinate z = 0
particle a mass m at (x, 0)
particle b mass m at (y, 1)
particle c mass m at (z, 2)
constraint ab: x - y = 0
constraint bc: y - z = 0
constraint ac: x*cos(x)^2 - z + x*sin(x)^2 = 0
";

fn run(text: &str, args: &[&str]) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.lag"), text).unwrap();
    let mut all = args.to_vec();
    all.insert(1, "m.lag");
    let o = lagrange_in(dir.path(), &[], &all);
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned() + &stderr(&o),
    )
}

fn refused_at(out: &str, at: &str, what: &str) {
    assert!(out.contains(at), "{out}");
    assert!(out.contains(what), "{out}");
}

#[test]
fn derive_refuses_a_repeated_constraint_at_its_statement() {
    let (code, out) = run(TWICE, &["derive"]);
    assert_eq!(code, Some(2), "{out}");
    refused_at(
        &out,
        "m.lag:7:",
        "the constraint `again` repeats `same` (it is a multiple of it)",
    );
}

#[test]
fn check_refuses_it_instead_of_passing() {
    let (code, out) = run(TWICE, &["check"]);
    assert_eq!(code, Some(2), "{out}");
    assert!(!out.contains("passed"), "{out}");
    refused_at(&out, "m.lag:7:", "the constraint `again` repeats `same`");
}

#[test]
fn derive_eliminate_refuses_it_instead_of_miscounting() {
    let (code, out) = run(TWICE, &["derive", "--eliminate"]);
    assert_eq!(code, Some(2), "{out}");
    assert!(!out.contains("were named"), "{out}");
    refused_at(&out, "m.lag:7:", "the constraint `again` repeats `same`");
}

#[test]
fn a_combination_of_several_is_found_at_random_states() {
    for args in [&["derive"][..], &["check"], &["derive", "--eliminate"]] {
        let (code, out) = run(SUM, args);
        assert_eq!(code, Some(2), "{args:?}: {out}");
        refused_at(
            &out,
            "m.lag:10:",
            "the constraint `ac` repeats the constraints before it",
        );
    }
}

#[test]
fn independent_constraints_still_derive() {
    let text = SUM.replace("x*cos(x)^2 - z + x*sin(x)^2 = 0", "x + z = 0");
    let (code, out) = run(&text, &["derive", "--eliminate"]);
    assert_eq!(code, Some(0), "{out}");
}
