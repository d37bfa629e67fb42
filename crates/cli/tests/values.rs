//! One validation for every way a value gets in: what the reader refuses in the
//! file (a mass ≤ 0, a negative stiffness, damping, friction coefficient or
//! radius, μ_s < μ_k) is refused from `--set`, a sweep's grid and `linearize`
//! too, at the quantity's place in the file.

mod common;
use common::*;

/// Runs a command that must be refused as bad input, and returns its message.
fn refused(args: &[&str]) -> String {
    let o = lagrange(args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    unwrapped(&e)
}

/// The diagnostic with miette's line wrapping undone: words separated by single spaces.
fn unwrapped(e: &str) -> String {
    e.replace('│', " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

#[test]
fn set_cannot_make_a_model_the_reader_would_refuse() {
    // (model, --set, the quantity's place in the file, what is said)
    for (model, set, place, what) in [
        (
            "examples/cart_pendulum_coulomb",
            "mu=-0.3",
            "cart_pendulum_coulomb.lag:28:",
            "a friction coefficient would be -0.3",
        ),
        (
            "examples/cart_pendulum_damped",
            "c=-1",
            "cart_pendulum_damped.lag:",
            "a damping coefficient would be -1",
        ),
        (
            "examples/rolling_disk",
            "r=-0.2",
            "rolling_disk.lag:",
            "a radius would be -0.2",
        ),
        (
            "examples/cart_pendulum",
            "m=-1",
            "cart_pendulum.lag:",
            "the mass of",
        ),
        (
            "examples/cart_pendulum",
            "k=-50",
            "cart_pendulum.lag:",
            "a stiffness would be -50",
        ),
        (
            "examples/block_on_incline",
            "mu_s=0.1",
            "block_on_incline.lag:",
            "(μ_s − μ_k) would be -0.15",
        ),
    ] {
        let e = refused(&["simulate", model, "--t-end", "1", "--set", set]);
        assert!(e.contains(place), "{model} {set}: {e}");
        assert!(e.contains(what), "{model} {set}: {e}");
        assert!(e.contains("must be"), "{model} {set}: {e}");
    }
}

#[test]
fn linearize_says_the_mass_is_negative_not_that_m_is_asymmetric() {
    let e = refused(&["linearize", "examples/cart_pendulum", "--set", "m=-1"]);
    assert!(e.contains("the mass of `rod` would be -1"), "{e}");
    assert!(!e.contains("symmetric"), "{e}");
    let e = refused(&["equilibria", "examples/cart_pendulum", "--set", "m=-1"]);
    assert!(e.contains("the mass of `rod` would be -1"), "{e}");
}

#[test]
fn a_sweep_run_with_a_value_the_model_refuses_is_a_failed_row() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep.csv");
    let o = lagrange(&[
        "sweep",
        "examples/cart_pendulum_damped",
        "--grid",
        "c=-1,0.5",
        "--t-end",
        "0.1",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 2, "{text}");
    assert!(
        rows[0].contains("a damping coefficient would be -1"),
        "{text}"
    );
    assert!(rows[1].contains(",ok,"), "{text}");
}
