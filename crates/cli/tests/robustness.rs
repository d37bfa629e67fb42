//! The command-line reproducers of the robustness review: no lost files, every
//! output checked before work starts, option errors that say which option, runs
//! that stall stop with a reason, and `--native` that cannot be hijacked.

mod common;
use common::*;

use std::path::Path;

const SPRING: &str = "parameter m = 1\nparameter k = 10\ncoordinate x = 0.5 rate 0\nparticle block mass m at (x, 0)\nspring stiffness k on x\n";

/// A fresh directory with `model.lag` holding `text`.
fn with_model(text: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("a temporary directory");
    std::fs::write(dir.path().join("model.lag"), text).expect("writes");
    dir
}

fn run(dir: &Path, args: &[&str]) -> std::process::Output {
    lagrange_in(dir, &[], args)
}

#[test]
fn outputs_never_overwrite_the_model_or_each_other() {
    let dir = with_model(SPRING);
    let d = dir.path();
    for args in [
        &["simulate", "model.lag", "--t-end", "1", "-o", "model.lag"][..],
        &["simulate", "model.lag", "--t-end", "1", "-o", "./model.lag"][..],
        &["derive", "model.lag", "-o", "model.lag"][..],
        &["simulate", "model", "--t-end", "1", "-o", "model.lag"][..],
    ] {
        let o = run(d, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("refusing to overwrite it"),
            "{}",
            stderr(&o)
        );
        assert_eq!(
            std::fs::read_to_string(d.join("model.lag")).unwrap(),
            SPRING
        );
    }
    let o = run(
        d,
        &[
            "simulate",
            "model.lag",
            "--t-end",
            "1",
            "-o",
            "x.png",
            "--plot",
            "x.png",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--plot `x.png` is the same file as -o `x.png`"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("x.png").exists());
}

#[test]
fn plot_paths_are_checked_before_integrating() {
    let dir = with_model(SPRING);
    let d = dir.path();
    let o = run(
        d,
        &[
            "simulate",
            "model.lag",
            "--t-end",
            "1",
            "-o",
            "a.csv",
            "--plot",
            "a.jpg",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--plot `a.jpg`: a plot file ends in .png or .svg"));
    assert!(
        !d.join("a.csv").exists(),
        "nothing runs before the outputs are checked"
    );
    let o = run(
        d,
        &[
            "simulate",
            "model.lag",
            "--t-end",
            "1",
            "-o",
            "a.csv",
            "--plot",
            "nodir/a.png",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--plot `nodir/a.png`: the directory `nodir` does not exist"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("a.csv").exists());
    let o = run(
        d,
        &["simulate", "model.lag", "--t-end", "1", "-o", "nodir/a.csv"],
    );
    assert!(stderr(&o).contains("-o `nodir/a.csv`: the directory `nodir` does not exist"));
    // extensions in any case
    let o = run(
        d,
        &[
            "simulate",
            "model.lag",
            "--t-end",
            "1",
            "-o",
            "a.csv",
            "--plot",
            "A.PNG",
            "--plot",
            "b.Svg",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(d.join("A.PNG").exists() && d.join("b.Svg").exists());
}

#[test]
fn option_errors_name_the_option() {
    let dir = with_model(SPRING);
    let d = dir.path();
    let cases: &[(&[&str], &str)] = &[
        (&["--t-end", "-1"], "--t-end must be positive, got -1"),
        (
            &["--t-end", "1", "--dt-out", "0"],
            "--dt-out must be positive, got 0",
        ),
        (
            &["--t-end", "1", "--atol", "-1e-9"],
            "--atol must be zero or positive, got -0.000000001",
        ),
        (
            &["--t-end", "1", "--rtol", "0", "--atol", "0"],
            "--rtol and --atol cannot both be zero",
        ),
        (
            &["--t-end", "1", "--init", "k=1"],
            "`k` is a parameter: set it with `--set k=1`",
        ),
        (
            &["--t-end", "1", "--input", "k=1"],
            "`k` is not an input of the model; the model has no inputs",
        ),
        (
            &["--t-end", "1", "--set", "kk=1"],
            "`kk` is not a parameter of the model; did you mean `k`?",
        ),
    ];
    for (extra, message) in cases {
        let mut args = vec!["simulate", "model.lag"];
        args.extend_from_slice(extra);
        let o = run(d, &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
    }
    // a purely absolute tolerance is legitimate
    let o = run(
        d,
        &[
            "simulate",
            "model.lag",
            "--t-end",
            "1",
            "--rtol",
            "0",
            "--atol",
            "1e-10",
            "-o",
            "r.csv",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

const CHATTER: &str = "parameter m = 1\nparameter k = 10\nparameter mu = 0.3\nparameter g = 9.81\n\
coordinate x = 0.5 rate 0\nparticle block mass m at (x, 0)\nspring stiffness k on x\n\
force (-mu*m*g*sign(x_dot), 0) on block at (x, 0)\n";

#[test]
fn a_chattering_sign_force_stops_and_names_the_switch() {
    // Coulomb friction written by hand chatters once the block stops (at t ≈ 0.99:
    // the spring force k·x = 10·0.0... cannot beat μ m g = 2.94 there)
    let dir = with_model(CHATTER);
    let d = dir.path();
    let o = run(
        d,
        &["simulate", "model.lag", "--t-end", "10", "-o", "c.csv"],
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("the integration stalls at t = 0.99"), "{err}");
    assert!(
        err.contains("`sign(x_dot)` switches back and forth"),
        "{err}"
    );
    assert!(err.contains("use a `friction` statement"), "{err}");
    // it stopped after a few thousand steps, keeping the rows before
    let steps: u64 = err.split(" steps").next().unwrap().trim().parse().unwrap();
    assert!(steps < 50_000, "{err}");
    let rows = std::fs::read_to_string(d.join("c.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1 + 100, "header and the rows up to t = 0.99");
    // the stiff solver is not advised to someone already using it
    let o = run(
        d,
        &[
            "simulate",
            "model.lag",
            "--t-end",
            "10",
            "--method",
            "ros2",
            "-o",
            "c.csv",
        ],
    );
    assert_eq!(o.status.code(), Some(3));
    assert!(!stderr(&o).contains("try --method ros2"), "{}", stderr(&o));
}

#[test]
fn numeric_failures_say_what_they_are() {
    // NaN in the energy balance is printed as NaN, not 0
    let dir = with_model("coordinate x = 1\nparticle p mass 1 at (x, 0)\npotential sqrt(x - 2)\n");
    let o = run(
        dir.path(),
        &["simulate", "model.lag", "--t-end", "1", "-o", "n.csv"],
    );
    assert_eq!(o.status.code(), Some(3));
    assert!(
        stderr(&o).contains("max |E − E(0) − W_nc| = NaN"),
        "{}",
        stderr(&o)
    );
    // a negative mass given at run time: refused up front, as the reader refuses
    // it in the file (it used to run into "not positive definite" at t = 0)
    let dir = with_model(SPRING);
    let o = run(
        dir.path(),
        &[
            "simulate",
            "model.lag",
            "--t-end",
            "1",
            "--set",
            "m=-1",
            "-o",
            "n.csv",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("would be -1 with the values given"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn model_errors_from_the_reader_render_with_their_place() {
    let dir = with_model("parameter m = 1e400\ncoordinate x\nparticle p mass m at (x, 0)\n");
    let o = run(dir.path(), &["derive", "model.lag"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("number `1e400` is outside the range of double precision"));
    assert!(stderr(&o).contains("model.lag:1:15"), "{}", stderr(&o));
    let dir = with_model("parameter m = 1\ncoordinate x\nparticle p mass m*x_ddot at (x, 0)\n");
    let o = run(dir.path(), &["derive", "model.lag"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("a mass may not depend on accelerations"));
    assert!(stderr(&o).contains("model.lag:3:19"), "{}", stderr(&o));
}

#[test]
fn a_derivation_past_its_budget_names_the_statement() {
    let dir = with_model("parameter m = 1\ncoordinate x = 0.1\ncoordinate y = 0.2\nparticle p mass m at (x, y)\npotential (x + y + 1)^2*(x - y + 2)^2*(2*x + y - 1)^2*(x + 3*y)^2\n");
    let o = run(dir.path(), &["derive", "model.lag", "--max-nodes", "300"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("stopped while deriving the energy of a potential: the expressions grew"),
        "{err}"
    );
    assert!(err.contains("model.lag:5:1"), "{err}");
    assert!(err.contains("--max-nodes"), "{err}");
    let o = run(dir.path(), &["derive", "model.lag"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn check_counts_a_damper_between_points_once() {
    // Newton–Euler counted it twice (as point forces and as a scalar load): DIFFERS
    let dir = with_model(
        "parameter m = 1\nparameter c = 0.3\nparameter h = 1\ncoordinate x = 0.5 rate 0.2\n\
         particle p mass m at (x, 0)\npoint a on ground at (0, h)\npoint b on p at (x, 0)\n\
         damper coefficient c between a b\n",
    );
    let o = run(dir.path(), &["check", "model.lag"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(out.contains("equation of x          agrees"), "{out}");
}

/// Every file under `dir` with its size and modification time.
fn tree(dir: &Path) -> Vec<(String, u64, std::time::SystemTime)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let meta = std::fs::symlink_metadata(e.path()).unwrap();
            out.push((
                e.path().display().to_string(),
                meta.len(),
                meta.modified().unwrap(),
            ));
            if meta.is_dir() {
                stack.push(e.path());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn native_builds_in_a_private_directory_and_leaves_nothing() {
    if std::process::Command::new("cc")
        .arg("--version")
        .output()
        .is_err()
    {
        assert!(
            std::env::var_os("CI").is_none(),
            "no C compiler `cc` under CI"
        );
        eprintln!("SKIPPED: no C compiler `cc` on this machine, so --native was not tested");
        return;
    }
    let dir = with_model(SPRING);
    let d = dir.path();
    let tmp = tempfile::tempdir().unwrap();
    let victim = tempfile::tempdir().unwrap();
    let victim_file = victim.path().join("precious.txt");
    std::fs::write(&victim_file, "do not touch").unwrap();
    // traps where the old backend wrote: its fixed directory, owned by someone
    // else and open to all, holding symbolic links to the victim under the names
    // it would have used
    let trap = tmp.path().join("lagrange-native");
    std::fs::create_dir(&trap).unwrap();
    for i in 0..4 {
        std::os::unix::fs::symlink(&victim_file, trap.join(format!("m{i:016x}-1.c"))).unwrap();
    }
    std::os::unix::fs::symlink(&victim_file, tmp.path().join("lagrange-native-link")).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&trap, std::fs::Permissions::from_mode(0o777)).unwrap();
    let _ = std::process::Command::new("chown")
        .args(["-R", "65534:65534"])
        .arg(&trap)
        .status();
    // a compiler wrapper records the mode of the directory it is asked to build in
    let log = victim.path().join("modes.log");
    let spy = victim.path().join("cc-spy.sh");
    std::fs::write(
        &spy,
        format!(
            "#!/bin/sh\nfor a in \"$@\"; do case \"$a\" in *.c) stat -c '%a %U' \"$(dirname \"$a\")\" >> {};; esac; done\nexec cc \"$@\"\n",
            log.display()
        ),
    )
    .unwrap();
    std::fs::set_permissions(&spy, std::fs::Permissions::from_mode(0o755)).unwrap();
    let before = tree(tmp.path());
    let tmpdir = tmp.path().to_str().unwrap();
    let cc = format!("sh {}", spy.display());
    let o = lagrange_in(
        d,
        &[("TMPDIR", tmpdir), ("CC", &cc)],
        &[
            "simulate",
            "model.lag",
            "--t-end",
            "1",
            "--native",
            "-o",
            "n.csv",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("compiling M and f to machine code"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("compiled with `sh"), "{}", stderr(&o));
    let modes = std::fs::read_to_string(&log).expect("the wrapper ran");
    let me = String::from_utf8(
        std::process::Command::new("id")
            .arg("-un")
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    assert_eq!(
        modes.trim(),
        format!("700 {}", me.trim()),
        "a private directory of ours"
    );
    assert_eq!(
        tree(tmp.path()),
        before,
        "nothing written or left outside it"
    );
    assert_eq!(
        std::fs::read_to_string(&victim_file).unwrap(),
        "do not touch"
    );
    // the compiler fails: the JIT builds the machine code instead, nothing is left behind
    let o = lagrange_in(
        d,
        &[("TMPDIR", tmpdir), ("CC", "false")],
        &[
            "simulate",
            "model.lag",
            "--t-end",
            "1",
            "--native",
            "-o",
            "n.csv",
        ],
    );
    assert_eq!(o.status.code(), Some(0));
    assert!(
        stderr(&o).contains("compiled with the JIT instead"),
        "{}",
        stderr(&o)
    );
    assert_eq!(tree(tmp.path()), before);
    assert_eq!(
        std::fs::read_to_string(&victim_file).unwrap(),
        "do not touch"
    );
}

#[test]
fn runs_that_ask_for_very_many_rows_are_warned_about() {
    let dir = with_model("coordinate x = 1\nparticle p mass 1 at (x, 0)\npotential sqrt(x - 2)\n");
    let o = run(
        dir.path(),
        &[
            "simulate",
            "model.lag",
            "--t-end",
            "2e7",
            "--dt-out",
            "1",
            "-o",
            "n.csv",
        ],
    );
    assert!(
        stderr(&o).contains("warning: --t-end 20000000 with --dt-out 1 asks for 2.00e7 rows"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_long_smooth_run_is_told_its_step_budget_not_a_stall() {
    // the seed case to t = 2e6 at its natural ~56 steps per second needs about
    // 1.1e8 steps: more than the default budget of 1e8, found out early; the
    // message says so, with the numbers and the way to lift it, instead of
    // calling a steady run stalled (and advising ros2, which is slower)
    let o = lagrange(&[
        "simulate",
        "examples/cart_pendulum.lag",
        "--t-end",
        "2e6",
        "--dt-out",
        "1000",
        "-o",
        "/dev/null",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(!err.contains("stalls"), "{err}");
    assert!(err.contains("the steps average 1.7"), "{err}");
    assert!(
        err.contains("reaching t_end = 2000000 would take about 1.1")
            && err.contains("over the limit of 1e8"),
        "{err}"
    );
    assert!(err.contains("--max-steps raises the limit"), "{err}");
    // --max-steps is the limit itself
    let o = lagrange(&[
        "simulate",
        "examples/cart_pendulum.lag",
        "--t-end",
        "2e6",
        "--max-steps",
        "500",
        "-o",
        "/dev/null",
    ]);
    assert_eq!(o.status.code(), Some(3));
    assert!(
        stderr(&o).contains("stopped after 500 steps"),
        "{}",
        stderr(&o)
    );
    let o = lagrange(&[
        "simulate",
        "examples/cart_pendulum.lag",
        "--t-end",
        "1",
        "--max-steps",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--max-steps must be at least 1"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_model_without_units_is_not_failed_on_dimensions() {
    // no `unit` anywhere: the model is in units of its own, `exp(-t)` and
    // `sin(w*t)` included; `check` passes and says the dimensions were not
    // checked (it failed on "a function's argument `-t` is s")
    let model = "parameter m = 1\nparameter w = 3\ncoordinate x = 0 rate 0\n\
                 particle p mass m at (x, 0)\nspring stiffness 4 on x\n\
                 force (2*sin(w*t), 0) on p at (x, 0)\nforce (exp(-t), 0) on p at (x, 0)\n";
    let dir = with_model(model);
    let o = run(dir.path(), &["check", "model.lag"]);
    let out = String::from_utf8_lossy(&o.stdout).to_string() + &stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(
        out.contains("dimensions not checked: the model declares no `unit`"),
        "{out}"
    );
    assert!(
        !out.contains("not dimensionless") && !out.contains("instead of"),
        "{out}"
    );
    // one declared unit and the same force is judged: t is in seconds
    let dir = with_model(&model.replace("parameter m = 1", "parameter m = 1 unit kg"));
    let o = run(dir.path(), &["check", "model.lag"]);
    let out = String::from_utf8_lossy(&o.stdout).to_string() + &stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(out.contains("1 instead of N"), "{out}");
}

#[test]
fn ros2_at_tight_tolerances_says_it_is_slow_and_what_to_use() {
    let o = lagrange(&[
        "simulate",
        "examples/pendulum_cartesian.lag",
        "--t-end",
        "0.2",
        "--method",
        "ros2",
        "-o",
        "/dev/null",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("note: ros2 is of order 2: at --rtol 1e-8"),
        "{err}"
    );
    assert!(
        err.contains("radau5 is the stiff method for tight tolerances"),
        "{err}"
    );
    let o = lagrange(&[
        "simulate",
        "examples/pendulum_cartesian.lag",
        "--t-end",
        "0.2",
        "--method",
        "ros2",
        "--rtol",
        "1e-3",
        "-o",
        "/dev/null",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("order 2"), "{}", stderr(&o));
}
