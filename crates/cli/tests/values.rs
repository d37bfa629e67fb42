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

/// The numbers of a CSV on standard output, rows first.
fn csv_numbers(o: &std::process::Output) -> Vec<Vec<f64>> {
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

fn close(a: &[Vec<f64>], b: &[Vec<f64>], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: rows");
    for (r, s) in a.iter().zip(b) {
        for (x, y) in r.iter().zip(s) {
            assert!(
                (x - y).abs() <= 1e-12 * (1.0 + x.abs()),
                "{what}: {x} vs {y}"
            );
        }
    }
}

#[test]
fn run_time_values_may_be_constant_expressions_at_every_door() {
    // 5π/36 = 0.4363323129985824 and π/36 = 0.08726646259971647 (Python's math.pi)
    let run = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "examples/block_on_incline.lag",
            "--t-end",
            "0.5",
        ];
        args.extend_from_slice(extra);
        csv_numbers(&lagrange(&args))
    };
    close(
        &run(&["--set", "alpha=5*pi/36", "--init", "s_dot=3/2 + 1/4"]),
        &run(&["--set", "alpha=0.4363323129985824", "--init", "s_dot=1.75"]),
        "simulate --set/--init",
    );
    // a sweep's grid: a list and a range by count, the HIGH in parentheses
    let sweep = |grid: &str| {
        let o = lagrange(&[
            "sweep",
            "examples/block_on_incline.lag",
            "--grid",
            grid,
            "--t-end",
            "0.5",
        ]);
        assert_eq!(o.status.code(), Some(0), "{grid}: {}", stderr(&o));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let listed = sweep("alpha=pi/36,5*pi/36");
    assert_eq!(listed, sweep("alpha=pi/36:(5*pi/36)/2"));
    assert!(
        listed.contains("0.08726646259971647") && listed.contains("0.436332312998582"),
        "{listed}"
    );
    // linearize and equilibria take --set the same way
    for command in ["linearize", "equilibria"] {
        let out = |v: &str| {
            let o = lagrange(&[
                command,
                "examples/cart_pendulum.lag",
                "--set",
                v,
                "--format",
                "json",
            ]);
            assert_eq!(o.status.code(), Some(0), "{command} {v}: {}", stderr(&o));
            String::from_utf8_lossy(&o.stdout).into_owned()
        };
        assert_eq!(out("k=2*5^2"), out("k=50"), "{command}");
        assert_ne!(out("k=2*5^2"), out("k=60"), "{command}");
    }
}

#[test]
fn a_run_time_value_that_is_not_constant_is_refused_with_its_column() {
    for (args, said) in [
        (
            vec![
                "simulate",
                "examples/block_on_incline.lag",
                "--t-end",
                "1",
                "--set",
                "alpha=5*g/36",
            ],
            "--set alpha `5*g/36`: `g` is not a constant (at column 3;",
        ),
        (
            vec![
                "simulate",
                "examples/block_on_incline.lag",
                "--t-end",
                "1",
                "--init",
                "s=s_dot*2",
            ],
            "--init s `s_dot*2`: `s_dot` is not a constant (at column 1;",
        ),
        (
            vec![
                "linearize",
                "examples/cart_pendulum.lag",
                "--set",
                "k=sqrt(m)",
            ],
            "--set k `sqrt(m)`: `m` is not a constant (at column 6;",
        ),
        (
            vec![
                "equilibria",
                "examples/cart_pendulum.lag",
                "--range",
                "theta=-pi:x",
            ],
            "--range theta `x`: `x` is not a constant (at column 1;",
        ),
        (
            vec![
                "sweep",
                "examples/block_on_incline.lag",
                "--t-end",
                "1",
                "--grid",
                "alpha=0,pi/t",
            ],
            "`pi/t`: `t` is not a constant (at column 4;",
        ),
        (
            vec![
                "sweep",
                "examples/block_on_incline.lag",
                "--t-end",
                "1",
                "--grid",
                "alpha=0:pi/2/5",
            ],
            "a HIGH with a division is written in parentheses",
        ),
    ] {
        let e = refused(&args);
        assert!(e.contains(said), "{args:?}: {e}");
        assert!(
            e.contains("such as 5*pi/36") || said.contains("HIGH"),
            "{e}"
        );
    }
}
