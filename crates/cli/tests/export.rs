//! `lagrange codegen` and `lagrange fmu` from the command line. The generated
//! code's numbers are checked against the simulator in crates/codegen/tests;
//! here: the files written (and never over a user's), the errors, and the FMU
//! validated by FMPy and simulated by it against `lagrange simulate`.

mod common;
use common::*;
use std::process::Command;

#[path = "../../codegen/tests/python/mod.rs"]
mod python;
#[path = "../../codegen/tests/tools/mod.rs"]
mod tools;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

#[test]
fn codegen_writes_a_module_whose_example_builds_and_runs() {
    let Some(cc) = tools::cc("codegen_writes_a_module_whose_example_builds_and_runs") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gen");
    let codegen = || {
        lagrange(&[
            "codegen",
            "examples/double_pendulum.lag",
            "--lang",
            "c",
            "-o",
            out.to_str().unwrap(),
        ])
    };
    let o = codegen();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for f in ["double_pendulum.h", "double_pendulum.c", "example.c"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let exe = dir.path().join("example");
    let status = Command::new(&cc)
        .arg(out.join("example.c"))
        .arg(out.join("double_pendulum.c"))
        .args(["-lm", "-o"])
        .arg(&exe)
        .status()
        .unwrap();
    assert!(status.success());
    let run = Command::new(&exe).output().unwrap();
    let text = String::from_utf8(run.stdout).unwrap();
    // explicit Euler over 1 s drifts, but the energy at t = 0 is the model's: V = −6.98289…
    assert!(
        text.starts_with("t = 0.000  T = 0.000000  V = -6.982895"),
        "{text}"
    );
    // again: its own files are rewritten
    let o = codegen();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn codegen_never_overwrites_a_file_it_did_not_write() {
    let dir = tempfile::tempdir().unwrap();
    let mine = dir.path().join("example.py");
    std::fs::write(&mine, "print('my own script')\n").unwrap();
    let o = lagrange(&[
        "codegen",
        "examples/cart_pendulum.lag",
        "--lang",
        "python",
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("example.py` exists and was not written by lagrange"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(&mine).unwrap(),
        "print('my own script')\n"
    );
    // and nothing else was written either
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn codegen_and_fmu_refuse_models_they_cannot_carry() {
    for args in [
        vec![
            "codegen",
            "examples/four_bar.lag",
            "--lang",
            "rust",
            "-o",
            "/tmp",
        ],
        vec![
            "fmu",
            "examples/cart_pendulum_coulomb.lag",
            "-o",
            "/tmp/x.fmu",
        ],
        vec!["fmu", "examples/cart_pendulum.lag", "-o", "/tmp/x.zip"],
    ] {
        let o = lagrange(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = stderr(&o);
        assert!(
            e.contains("constraints") || e.contains("friction") || e.contains("ends in .fmu"),
            "{args:?}: {e}"
        );
    }
    assert!(!std::path::Path::new("/tmp/x.zip").exists());
}

/// `lagrange simulate`'s samples: the header and rows.
fn simulate(model: &str, t_end: f64, dt: f64) -> (Vec<String>, Vec<Vec<f64>>) {
    let o = lagrange(&[
        "simulate",
        model,
        "--t-end",
        &t_end.to_string(),
        "--dt-out",
        &dt.to_string(),
        "--method",
        "dop853",
        "--rtol",
        "1e-12",
        "--atol",
        "1e-12",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn the_fmu_passes_fmpys_validation_and_matches_lagrange_simulate() {
    let test = "the_fmu_passes_fmpys_validation_and_matches_lagrange_simulate";
    if tools::cc(test).is_none() {
        return;
    }
    let Some(py) = python::with(test, &["fmpy"]) else {
        return;
    };
    for (model, columns) in [
        (
            "double_pendulum",
            vec!["theta1", "theta2", "theta1_dot", "theta2_dot"],
        ),
        (
            "cart_pendulum_damped",
            vec!["X", "theta", "X_dot", "theta_dot"],
        ),
        ("heavy_top", vec![]),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let fmu = dir.path().join(format!("{model}.fmu"));
        let path = format!("examples/{model}.lag");
        let o = lagrange(&["fmu", &path, "-o", fmu.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let (header, rows) = simulate(&format!("{ROOT}/{path}"), 1.0, 0.05);
        // the states (every coordinate and rate) and the energies
        let mut names: Vec<String> = columns.iter().map(|s| s.to_string()).collect();
        if names.is_empty() {
            let e = header.iter().position(|h| h == "T").unwrap();
            names = header[1..e].to_vec();
        }
        let wanted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
        let script = format!(
            "import sys\n\
             from fmpy import simulate_fmu\n\
             from fmpy.validation import validate_fmu\n\
             problems = validate_fmu(sys.argv[1])\n\
             assert problems == [], problems\n\
             for kind in ['ModelExchange', 'CoSimulation']:\n\
             \x20   r = simulate_fmu(sys.argv[1], fmi_type=kind, stop_time=1.0, output_interval=0.05,\n\
             \x20                    relative_tolerance=1e-11, output=[{w}, 'kinetic_energy', 'potential_energy'])\n\
             \x20   for row in r:\n\
             \x20       print(kind, ' '.join(repr(float(x)) for x in row))\n",
            w = wanted.join(", ")
        );
        let out = Command::new(&py)
            .arg("-c")
            .arg(&script)
            .arg(&fmu)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{model}: FMPy: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        let mut columns: Vec<usize> = names
            .iter()
            .map(|n| header.iter().position(|h| h == n).expect(n))
            .collect();
        columns.push(header.iter().position(|h| h == "T").unwrap());
        columns.push(header.iter().position(|h| h == "V").unwrap());
        for kind in ["ModelExchange", "CoSimulation"] {
            let theirs: Vec<Vec<f64>> = text
                .lines()
                .filter_map(|l| l.strip_prefix(kind))
                .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
                .collect();
            assert_eq!(
                theirs.len(),
                rows.len(),
                "{model} {kind}: one row per sample"
            );
            for (a, b) in theirs.iter().zip(&rows) {
                assert!((a[0] - b[0]).abs() < 1e-12, "{model} {kind}: times");
                for (k, &c) in columns.iter().enumerate() {
                    assert!(
                        (a[k + 1] - b[c]).abs() < 1e-6,
                        "{model} {kind} t = {}: {} {} vs {}",
                        a[0],
                        header[c],
                        a[k + 1],
                        b[c]
                    );
                }
            }
        }
    }
}
