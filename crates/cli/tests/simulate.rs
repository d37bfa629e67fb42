//! `lagrange simulate`: CSV streaming and failure, plots, errors, overrides.

mod common;
use common::*;

use std::path::PathBuf;
use std::process::Command;

/// A test's own temporary directory, removed when the test ends.
struct Scratch(tempfile::TempDir);

impl Scratch {
    fn new() -> Scratch {
        Scratch(tempfile::tempdir().expect("a temporary directory"))
    }

    fn at(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }
}

fn read_csv(path: &PathBuf) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("CSV written");
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse::<f64>().expect("numeric cell"))
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn csv_has_the_documented_columns_and_samples() {
    let scratch = Scratch::new();
    let out = scratch.at("a.csv");
    let o = lagrange(&[
        "simulate",
        "examples/cart_pendulum_coulomb",
        "--t-end",
        "2",
        "--dt-out",
        "0.1",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_csv(&out);
    assert_eq!(
        header,
        [
            "t",
            "X",
            "theta",
            "X_dot",
            "theta_dot",
            "T",
            "V",
            "E",
            "W_nc",
            "R_pivot_x",
            "R_pivot_y",
            "mode_pivot",
            "N_pivot",
            "tau_pivot"
        ]
    );
    // every 0.1 s from 0 to 2, plus one row per friction event
    let grid = rows
        .iter()
        .filter(|r| ((r[0] * 10.0).round() - r[0] * 10.0).abs() < 1e-9)
        .count();
    assert_eq!(grid, 21);
    assert_eq!(rows[0][1..5], [0.1, 0.6, 0.0, 0.0]);
    assert!(
        rows.windows(2).all(|w| w[1][0] >= w[0][0]),
        "time increases"
    );
    let summary = String::from_utf8_lossy(&o.stderr);
    assert!(summary.contains("right-hand-side evaluations"), "{summary}");
    assert!(summary.contains("max |E − E(0) − W_nc|"), "{summary}");
}

#[test]
fn a_failing_run_keeps_every_row_written_before_it() {
    let scratch = Scratch::new();
    // the force √(1 − t) becomes NaN after t = 1: the run must stop there, say
    // when, and leave the rows up to that time in the file
    let model = scratch.at("fails.lag");
    std::fs::write(&model, "parameter k = 4\ncoordinate x = 1\nparticle p mass 1 at (x, 0)\nspring stiffness k on x\nforce (sqrt(1 - t), 0) on p at (x, 0)\n").unwrap();
    let out = scratch.at("fails.csv");
    let o = lagrange(&[
        "simulate",
        model.to_str().unwrap(),
        "--t-end",
        "3",
        "--dt-out",
        "0.01",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("is not finite at t = 0.99") || err.contains("is not finite at t = 1"),
        "{err}"
    );
    assert!(
        err.contains("rows computed before the failure are in"),
        "{err}"
    );
    let (header, rows) = read_csv(&out);
    assert_eq!(header[..3], ["t", "x", "x_dot"]);
    assert!(rows.len() >= 100, "{} rows", rows.len());
    let last = rows.last().unwrap()[0];
    assert!(last <= 1.0 && last > 0.98, "last row at t = {last}");
    for (i, r) in rows.iter().enumerate() {
        assert!(
            (r[0] - i as f64 * 0.01).abs() < 1e-9,
            "row {i} at t = {}",
            r[0]
        );
        assert!(r.iter().all(|v| v.is_finite()));
    }
}

fn decode_png(path: &PathBuf) -> (u32, u32, usize) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("decodes");
    let distinct: std::collections::HashSet<&[u8]> = buf[..info.buffer_size()].chunks(3).collect();
    (info.width, info.height, distinct.len())
}

#[test]
fn plots_of_every_seed_case_are_drawn() {
    let scratch = Scratch::new();
    for case in [
        "cart_pendulum",
        "cart_pendulum_forced",
        "cart_pendulum_damped",
        "cart_pendulum_coulomb",
    ] {
        let png_path = scratch.at(&format!("{case}.png"));
        let svg_path = scratch.at(&format!("{case}.svg"));
        let o = lagrange(&[
            "simulate",
            &format!("examples/{case}"),
            "--t-end",
            "3",
            "-o",
            scratch.at(&format!("{case}.csv")).to_str().unwrap(),
            "--plot",
            png_path.to_str().unwrap(),
            "--plot",
            svg_path.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{case}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let (w, h, colours) = decode_png(&png_path);
        assert!(w >= 800 && h >= 600, "{case}: {w}×{h}");
        assert!(colours > 20, "{case}: only {colours} colours: blank plot?");
        let svg = std::fs::read_to_string(&svg_path).unwrap();
        let doc = roxmltree::Document::parse(&svg).expect("well-formed SVG");
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        let lines = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline") || n.has_tag_name("path"))
            .count();
        let text_items: Vec<&str> = doc
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text())
            .map(str::trim)
            .collect();
        let texts = text_items.join("\n");
        assert!(lines > 10, "{case}: {lines} line elements");
        assert!(
            texts.contains("energy balance residual") && texts.contains("phase portrait of theta"),
            "{case}"
        );
        if case == "cart_pendulum_coulomb" {
            assert!(text_items.contains(&"event"), "{case}: events not marked");
        }
        // axes and legends say their units; the residual has an axis of its own
        for label in [
            "t (s)",
            "residual (J)",
            "X (m)",
            "theta (rad)",
            "theta_dot (rad/s)",
            "energy (J)",
        ] {
            assert!(
                text_items.contains(&label),
                "{case}: no `{label}` in {text_items:?}"
            );
        }
        let minus_zero = |t: &&str| t.starts_with('-') && t.parse::<f64>() == Ok(0.0);
        assert!(!text_items.iter().any(minus_zero), "{case}: a -0 tick");
    }
}

#[test]
fn missing_values_and_bad_options_are_input_errors() {
    let scratch = Scratch::new();
    let model = scratch.at("novalue.lag");
    std::fs::write(&model, "parameter m\nparameter k = 1\ncoordinate x = 1\nparticle p mass m at (x, 0)\nspring stiffness k on x\ninput f\nforce (f, 0) on p at (x, 0)\n").unwrap();
    let o = lagrange(&["simulate", model.to_str().unwrap(), "--t-end", "1"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("`m` has no value"), "{err}");
    assert!(err.contains("--set m="), "{err}");
    let o = lagrange(&[
        "simulate",
        model.to_str().unwrap(),
        "--t-end",
        "1",
        "--set",
        "m=2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("input `f` has no definition"), "{err}");
    let o = lagrange(&[
        "simulate",
        model.to_str().unwrap(),
        "--t-end",
        "1",
        "--set",
        "m=2",
        "--input",
        "f=sin(t)",
        "-o",
        scratch.at("ok.csv").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = lagrange(&[
        "simulate",
        "examples/cart_pendulum",
        "--t-end",
        "1",
        "--set",
        "kk=3",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("did you mean `k`?"));
    let o = lagrange(&[
        "simulate",
        "examples/cart_pendulum",
        "--t-end",
        "1",
        "--method",
        "euler",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn set_and_init_override_the_model() {
    let scratch = Scratch::new();
    let out = scratch.at("override.csv");
    let o = lagrange(&[
        "simulate",
        "examples/cart_pendulum",
        "--t-end",
        "0.5",
        "--set",
        "k=60",
        "--init",
        "theta=0.3",
        "--init",
        "X_dot=1",
        "-o",
        out.to_str().unwrap(),
        "--method",
        "dop853",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, rows) = read_csv(&out);
    assert_eq!(rows[0][1..5], [0.1, 0.3, 1.0, 0.0]);
    // V(0) = k X²/2 − m g (l/2) cos θ with k = 60
    let v0 = 60.0 * 0.01 / 2.0 - 9.81 * 0.4 * 0.3f64.cos();
    assert!((rows[0][6] - v0).abs() < 1e-12, "{} vs {v0}", rows[0][6]);
}

#[test]
fn a_singular_mass_matrix_is_reported_with_time_and_state() {
    let scratch = Scratch::new();
    // x_p = x², so M = 4x²: singular at x = 0, where the run starts
    let model = scratch.at("singular.lag");
    std::fs::write(&model, "coordinate x = 0\nparticle p mass 1 at (x^2, 0)\n").unwrap();
    let out = scratch.at("singular.csv");
    let o = lagrange(&[
        "simulate",
        model.to_str().unwrap(),
        "--t-end",
        "1",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("singular mass matrix at t = 0 (state x = 0, x_dot = 0)"),
        "{err}"
    );
}

#[test]
fn native_falls_back_to_the_interpreter_without_a_compiler() {
    let scratch = Scratch::new();
    let out = scratch.at("fallback.csv");
    let o = Command::new(env!("CARGO_BIN_EXE_lagrange"))
        .args([
            "simulate",
            "examples/cart_pendulum",
            "--t-end",
            "0.5",
            "--native",
            "-o",
            out.to_str().unwrap(),
        ])
        .env("CC", "no-such-compiler-here")
        .current_dir(ROOT)
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("compiled with the JIT instead"));
    let (_, rows) = read_csv(&out);
    assert_eq!(rows.len(), 51);
}

/// The library's own run of `model` with the CLI's default integration options.
fn library_rows(model: &str, t_end: f64) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(format!("{ROOT}/examples/{model}")).expect("example");
    let mut f = model::read_model(model, &text).expect("example reads");
    let d = mech::derive(&mut f.model).expect("example derives");
    let mut system = sim::System::compile(&mut f.model, &d, &sim::Settings::default())
        .expect("example compiles");
    let options = sim::Options {
        t_end,
        ..sim::Options::default()
    };
    let mut rows = sim::VecSink::default();
    sim::simulate(&mut system, &options, &mut rows).expect("example runs");
    rows.rows
}

#[test]
fn csv_numbers_read_back_as_the_very_values_computed() {
    // the library's values are the independent side: the CSV must carry each
    // f64 exactly, in its shortest round-trip form (Rust's `{:?}` is another
    // implementation of shortest round-trip printing)
    let s = Scratch::new();
    for model in ["cart_pendulum.lag", "double_pendulum.lag", "heavy_top.lag"] {
        let csv = s.at(&format!("{model}.csv"));
        let out = lagrange(&[
            "simulate",
            &format!("examples/{model}"),
            "--t-end",
            "1",
            "-o",
            csv.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{model}: {}", stderr(&out));
        let expected = library_rows(model, 1.0);
        let text = std::fs::read_to_string(&csv).expect("CSV written");
        let rows: Vec<&str> = text.lines().skip(1).collect();
        assert_eq!(rows.len(), expected.len(), "{model}: row count");
        for (line, want) in rows.iter().zip(&expected) {
            let cells: Vec<&str> = line.split(',').collect();
            assert_eq!(cells.len(), want.len(), "{model}: columns of `{line}`");
            for (cell, &w) in cells.iter().zip(want) {
                let got: f64 = cell.parse().expect("numeric cell");
                assert_eq!(got.to_bits(), w.to_bits(), "{model}: `{cell}` is not {w:?}");
                let shortest = format!("{w:?}");
                assert!(
                    cell.len() <= shortest.len(),
                    "{model}: `{cell}` is longer than `{shortest}`"
                );
            }
        }
    }
}

#[test]
fn a_bouncing_ball_s_csv_has_its_contact_columns_and_the_run_says_it_came_to_rest() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("ball.csv");
    let out = lagrange(&[
        "simulate",
        "examples/bouncing_ball.lag",
        "--t-end",
        "5",
        "-o",
        csv.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("Impact at floor"), "{err}");
    // t∞ = t₁ (1 + e)/(1 − e) = 9 √(2/9.81) = 4.0637127688…
    assert!(
        err.contains("note: contact `floor`:")
            && err.contains("at t = 4.0637127")
            && err.contains("(Zeno), ended in resting contact"),
        "{err}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(
        header[header.len() - 4..],
        ["gap_floor", "impulse_floor", "lambda_floor", "mode_floor"]
    );
    // the first impact, at t₁ = √(2/g): a row before the jump and one after it,
    // the impulse m (1 + e) g t₁ = 0.1·1.8·√(2·9.81) on the second
    let t1 = (2.0f64 / 9.81).sqrt();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .filter(|r: &Vec<f64>| (r[0] - t1).abs() < 1e-9)
        .collect();
    assert_eq!(rows.len(), 2, "{rows:?}");
    let impulse = header.iter().position(|&c| c == "impulse_floor").unwrap();
    assert_eq!(rows[0][impulse], 0.0);
    let want = 0.1 * 1.8 * (2.0f64 * 9.81).sqrt();
    assert!(
        (rows[1][impulse] - want).abs() < 1e-9,
        "{}",
        rows[1][impulse]
    );
}
