//! `lagrange sweep` from the command line: one row per run, in grid order,
//! each equal to `lagrange simulate` with the same values; failed runs are rows.

mod common;
use common::*;

fn csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

#[test]
fn each_row_is_the_simulation_with_its_values() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.csv");
    let o = lagrange(&[
        "sweep",
        "examples/cart_pendulum_damped.lag",
        "--grid",
        "k=20:60:20",
        "--grid",
        "theta=0.1,0.5",
        "--t-end",
        "2",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("6 runs (0 failed)"), "{}", stderr(&o));
    let (header, rows) = csv(&std::fs::read_to_string(&out).unwrap());
    assert_eq!(&header[..4], ["k", "theta", "status", "t_reached"]);
    assert_eq!(rows.len(), 6);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for row in &rows {
        let o = lagrange(&[
            "simulate",
            "examples/cart_pendulum_damped.lag",
            "--set",
            &format!("k={}", row[0]),
            "--init",
            &format!("theta={}", row[1]),
            "--t-end",
            "2",
        ]);
        let (h, samples) = csv(&String::from_utf8(o.stdout).unwrap());
        let last = samples.last().unwrap();
        for name in ["X", "theta", "X_dot", "theta_dot"] {
            let ours: f64 = row[col(&format!("final_{name}"))].parse().unwrap();
            let theirs: f64 = last[h.iter().position(|x| x == name).unwrap()]
                .parse()
                .unwrap();
            assert_eq!(ours, theirs, "{row:?} {name}");
        }
    }
}

#[test]
fn bad_grids_are_errors_and_failed_runs_are_rows() {
    for (grid, message) in [
        ("k=1:2:0", "the step must be positive"),
        ("k", "write NAME=LOW:HIGH:STEP"),
        ("kk=1,2", "`kk` is neither a parameter"),
        ("k=1,x", "`x` is not a constant"),
    ] {
        let o = lagrange(&[
            "sweep",
            "examples/cart_pendulum_damped.lag",
            "--grid",
            grid,
            "--t-end",
            "1",
        ]);
        assert_eq!(o.status.code(), Some(2), "{grid}");
        assert!(stderr(&o).contains(message), "{grid}: {}", stderr(&o));
    }
    let o = lagrange(&[
        "sweep",
        "examples/cart_pendulum_damped.lag",
        "--grid",
        "m=0,1",
        "--t-end",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (_, rows) = csv(&String::from_utf8(o.stdout).unwrap());
    assert!(rows[0][1].starts_with('"'), "{:?}", rows[0]);
    assert_eq!(rows[1][1], "ok");
}
