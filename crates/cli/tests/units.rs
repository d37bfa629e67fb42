//! Values written in the units they are declared in: converted to SI on reading,
//! at every way a number gets in (the model file, `--set`, `--init`, `--input`,
//! `--about`, `--range`), never read as if they were SI.

mod common;
use common::*;

/// A test's own directory of model files and outputs.
struct Scratch(tempfile::TempDir);

impl Scratch {
    fn new() -> Scratch {
        Scratch(tempfile::tempdir().expect("a temporary directory"))
    }

    fn file(&self, name: &str, text: &str) -> String {
        let p = self.0.path().join(name);
        std::fs::write(&p, text).expect("written");
        p.to_string_lossy().into_owned()
    }

    fn path(&self, name: &str) -> String {
        self.0.path().join(name).to_string_lossy().into_owned()
    }
}

/// Runs `simulate` and returns the CSV's header and rows.
fn simulate(args: &[&str]) -> (Vec<String>, Vec<Vec<f64>>) {
    let o = lagrange(args);
    assert!(o.status.success(), "{:?}: {}", args, stderr(&o));
    let out = args
        .iter()
        .position(|a| *a == "-o")
        .map(|i| args[i + 1])
        .expect("an -o argument");
    let text = std::fs::read_to_string(out).expect("CSV written");
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let i = header.iter().position(|h| h == name).expect(name);
    rows.iter().map(|r| r[i]).collect()
}

/// The mean period of an oscillation from its upward zero crossings (times
/// interpolated linearly between samples).
fn period(t: &[f64], x: &[f64]) -> f64 {
    let mut crossings = Vec::new();
    for k in 1..x.len() {
        if x[k - 1] < 0.0 && x[k] >= 0.0 {
            crossings.push(t[k - 1] + (t[k] - t[k - 1]) * (-x[k - 1]) / (x[k] - x[k - 1]));
        }
    }
    assert!(crossings.len() >= 3, "too few crossings: {crossings:?}");
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

/// The exact period of a simple pendulum of amplitude θ₀ by the
/// arithmetic–geometric mean: T = 2π √(l/g) / AGM(1, cos(θ₀/2)).
fn pendulum_period(l: f64, g: f64, amplitude: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (amplitude / 2.0).cos());
    for _ in 0..40 {
        (a, b) = ((a + b) / 2.0, (a * b).sqrt());
    }
    2.0 * std::f64::consts::PI * (l / g).sqrt() / a
}

const PENDULUM_DEG: &str = "parameter l = 1 unit m\nparameter g = 9.81 unit m/s^2\n\
coordinate th = 30 unit deg\nparticle bob mass 1 at (l*sin(th), -l*cos(th))\ngravity g\n";

#[test]
fn a_thirty_degree_pendulum_swings_like_one_written_in_radians() {
    let s = Scratch::new();
    let deg = s.file("deg.lag", PENDULUM_DEG);
    let rad = s.file(
        "rad.lag",
        &PENDULUM_DEG.replace(
            "coordinate th = 30 unit deg",
            "coordinate th = pi/6 unit rad",
        ),
    );
    let (a, b) = (s.path("deg.csv"), s.path("rad.csv"));
    let common = [
        "--t-end", "6", "--dt-out", "0.001", "--rtol", "1e-11", "--atol", "1e-12",
    ];
    let run = |model: &str, out: &str| {
        let mut args = vec!["simulate", model];
        args.extend(common);
        args.extend(["-o", out]);
        simulate(&args)
    };
    let (h, deg_rows) = run(&deg, &a);
    let (_, rad_rows) = run(&rad, &b);
    // the same exact initial value π/6, so the same numbers
    assert_eq!(deg_rows, rad_rows);
    let th = column(&h, &deg_rows, "th");
    assert!(
        (th[0] - std::f64::consts::PI / 6.0).abs() < 1e-15,
        "{}",
        th[0]
    );
    let t = column(&h, &deg_rows, "t");
    let rate = column(&h, &deg_rows, "th_dot");
    let want = pendulum_period(1.0, 9.81, std::f64::consts::PI / 6.0);
    let got = period(&t, &rate);
    assert!((got - want).abs() < 1e-5 * want, "period {got} vs {want}");
}

#[test]
fn init_and_set_take_the_declared_units_too() {
    let s = Scratch::new();
    let model = s.file("deg.lag", PENDULUM_DEG);
    let out = s.path("a.csv");
    let (h, rows) = simulate(&[
        "simulate",
        &model,
        "--t-end",
        "0.5",
        "--init",
        "th=90",
        "--init",
        "th_dot=-45",
        "-o",
        &out,
    ]);
    let pi = std::f64::consts::PI;
    assert!((column(&h, &rows, "th")[0] - pi / 2.0).abs() < 1e-15);
    assert!((column(&h, &rows, "th_dot")[0] + pi / 4.0).abs() < 1e-15);

    // a spring–mass with its mass in grams: x'' = −(k/m) x, period 2π √(m/k)
    let spring = s.file(
        "spring.lag",
        "parameter m = 500 unit g\nparameter k = 20 unit N/m\ncoordinate x = 10 unit mm\n\
         particle p mass m at (x, 0)\nspring stiffness k on x\n",
    );
    let (h, rows) = simulate(&[
        "simulate", &spring, "--t-end", "5", "--dt-out", "0.001", "-o", &out,
    ]);
    assert_eq!(column(&h, &rows, "x")[0], 0.01);
    let t = column(&h, &rows, "t");
    let want = 2.0 * pi * (0.5f64 / 20.0).sqrt();
    let got = period(&t, &column(&h, &rows, "x_dot"));
    assert!((got - want).abs() < 1e-5 * want, "{got} vs {want}");
    let (h, rows) = simulate(&[
        "simulate", &spring, "--t-end", "5", "--dt-out", "0.001", "--set", "m=200", "-o", &out,
    ]);
    let want = 2.0 * pi * (0.2f64 / 20.0).sqrt();
    let got = period(&column(&h, &rows, "t"), &column(&h, &rows, "x_dot"));
    assert!((got - want).abs() < 1e-5 * want, "{got} vs {want}");
}

#[test]
fn an_input_in_kilonewtons_pushes_a_thousand_times_harder() {
    let s = Scratch::new();
    let model = s.file(
        "push.lag",
        "input F = 2 unit kN\ncoordinate x unit m\nparticle p mass 1 at (x, 0)\nforce (F, 0) on p at (x, 0)\n",
    );
    let out = s.path("a.csv");
    // x = F t² / 2m with F = 2000 N, m = 1 kg
    let (h, rows) = simulate(&["simulate", &model, "--t-end", "1", "-o", &out]);
    let x = *column(&h, &rows, "x").last().unwrap();
    assert!((x - 1000.0).abs() < 1e-6, "{x}");
    let (h, rows) = simulate(&[
        "simulate", &model, "--t-end", "1", "--input", "F=0.5", "-o", &out,
    ]);
    let x = *column(&h, &rows, "x").last().unwrap();
    assert!((x - 250.0).abs() < 1e-6, "{x}");
}

#[test]
fn an_operating_point_in_degrees_is_the_inverted_pendulum() {
    let s = Scratch::new();
    let model = s.file("deg.lag", PENDULUM_DEG);
    let o = lagrange(&["linearize", &model, "--about", "th=180", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let text = v.to_string();
    // upright, the pendulum is unstable: an eigenvalue +√(g/l)
    assert!(text.contains("unstable"), "{text}");
}

#[test]
fn a_value_that_mixes_si_and_the_declared_unit_is_refused_where_it_is() {
    let s = Scratch::new();
    let model = s.file(
        "mixed.lag",
        &PENDULUM_DEG.replace(
            "coordinate th = 30 unit deg",
            "parameter th0 = 10 unit deg\ncoordinate th = th0 + 20 unit deg",
        ),
    );
    let o = lagrange(&["simulate", &model, "--t-end", "1"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("mixed.lag:4:17"), "{e}");
    assert!(e.contains("bare number"), "{e}");
}
