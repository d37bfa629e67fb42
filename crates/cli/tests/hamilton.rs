//! `derive --hamiltonian` and `derive --routh`: Hamilton's side after the
//! Lagrange derivation in every format, the conserved quantities with their
//! reasons, and bad requests refused with the reason (exit 2).

mod common;
use common::{lagrange, lagrange_in, stderr};

const BEAD_ON_HOOP: &str = "\
parameter m = 1
parameter R = 0.5
parameter g = 9.81
parameter omega = 5
coordinate theta = 0.5 rate 0
particle bead mass m at (R*sin(theta)*cos(omega*t), R*sin(theta)*sin(omega*t), -R*cos(theta))
gravity g along (0, 0, -1)
";

fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn heavy_top_lists_its_conserved_quantities_with_their_reasons() {
    let o = lagrange(&["derive", "examples/heavy_top.lag", "--hamiltonian"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text
        .starts_with("Equations of motion of `heavy_top` by Lagrange's and Hamilton's equations"));
    // the Lagrange derivation first, then Hamilton's side, in that order
    let order = [
        "Mass-matrix form",
        "Generalized momenta",
        "Hamiltonian",
        "Hamilton's equations",
        "Conserved quantities",
    ];
    let at: Vec<usize> = order
        .iter()
        .map(|s| text.find(&format!("\n{s}\n")).unwrap())
        .collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{at:?}");
    for line in [
        "  θ̇ = p_θ/(A + h²·m)\n",
        "  ṗ_φ = 0\n",
        "  ṗ_ψ = 0\n",
        "φ is cyclic: ∂L/∂φ = 0 and Q_φ = 0, so dp_φ/dt = ∂L/∂φ + Q_φ = 0.\n",
        "ψ is cyclic: ∂L/∂ψ = 0 and Q_ψ = 0, so dp_ψ/dt = ∂L/∂ψ + Q_ψ = 0.\n",
        "h is conserved: L does not depend on t and there are no generalized forces",
        "h = T + V: T is a quadratic form in the rates",
    ] {
        assert!(text.contains(line), "{line:?} missing from\n{text}");
    }
}

#[test]
fn every_format_carries_hamiltons_side() {
    let args = [
        "derive",
        "examples/spherical_pendulum.lag",
        "--hamiltonian",
        "--routh",
        "phi",
    ];
    for format in ["text", "latex", "markdown", "json"] {
        let mut a = args.to_vec();
        a.extend(["--format", format]);
        let o = lagrange(&a);
        assert_eq!(o.status.code(), Some(0), "{format}: {}", stderr(&o));
        let out = stdout(&o);
        if format == "json" {
            let v: serde_json::Value = serde_json::from_str(&out).expect("JSON");
            assert_eq!(v["schema"], "lagrange-derivation/1");
            assert_eq!(v["hamiltonian"]["momenta"][0]["symbol"], "p_phi");
            assert_eq!(v["conserved"]["quantities"][0]["kind"], "cyclic");
            assert_eq!(v["conserved"]["jacobi"]["equals_energy"], true);
            assert_eq!(v["routhian"]["cyclic"][0], "phi");
            assert!(v["routhian"]["effective_potential"].is_string());
        } else {
            for title in [
                "Generalized momenta",
                "Hamilton's equations",
                "Conserved quantities",
                "Routhian",
            ] {
                assert!(out.contains(title), "{format}: {title} missing");
            }
        }
    }
    // the same input gives the same bytes
    let again = lagrange(&args);
    assert_eq!(again.stdout, lagrange(&args).stdout);
}

#[test]
fn a_turning_hoop_conserves_h_which_is_not_the_energy() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bead.lag"), BEAD_ON_HOOP).unwrap();
    let o = lagrange_in(dir.path(), &[], &["derive", "bead.lag", "--hamiltonian"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("h is conserved: L does not depend on t"),
        "{text}"
    );
    assert!(
        text.contains("h = T₂ − T₀ + V, not T + V: T has parts of degree 1 and 0 in the rates because the positions move with t, T₁ = 0, T₀ = "),
        "{text}"
    );
}

#[test]
fn bad_requests_are_refused_with_the_reason() {
    let cases: [(&[&str], &str); 4] = [
        (
            &["derive", "examples/heavy_top.lag", "--routh", "theta"],
            "cannot reduce by Routh's method: `theta` is not cyclic: ∂L/∂theta = ",
        ),
        (
            &["derive", "examples/heavy_top.lag", "--routh", "phy"],
            "--routh: `phy` is not a coordinate (did you mean `phi`?)",
        ),
        (
            &["derive", "examples/heavy_top.lag", "--routh", "phi,phi"],
            "--routh: `phi` is named twice",
        ),
        (
            &["derive", "examples/pendulum_cartesian.lag", "--hamiltonian"],
            "no Hamiltonian form: the model has constraints (",
        ),
    ];
    for (args, want) in cases {
        let o = lagrange(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_chain_keeps_m_inverse_as_a_matrix() {
    let dir = tempfile::tempdir().unwrap();
    let o = lagrange_in(
        dir.path(),
        &[],
        &["example", "chain", "--links", "3", "-o", "chain.lag"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = lagrange_in(dir.path(), &[], &["derive", "chain.lag", "--hamiltonian"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains(
            "M is too large to invert symbolically: H = ½ (p − b)ᵀ M⁻¹ (p − b) − L(q, 0, t)"
        ),
        "{text}"
    );
    assert!(text.contains("\nHamiltonian and Hamilton's equations\n"));
}

#[test]
fn simulate_writes_the_momenta_on_request() {
    let o = lagrange(&[
        "simulate",
        "examples/spherical_pendulum.lag",
        "--t-end",
        "5",
        "--dt-out",
        "0.5",
        "--momenta",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = stdout(&o);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[header.len() - 2..], ["p_phi", "p_theta"]);
    // p_φ = m l² sin²θ φ̇, by hand at the start (m = 1, l = 1.2, θ = 0.6,
    // φ̇ = 1.5), and conserved: φ is cyclic
    let want = 1.44 * 0.6f64.sin().powi(2) * 1.5;
    for line in lines {
        let row: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let p_phi = row[row.len() - 2];
        assert!((p_phi - want).abs() < 1e-7, "p_phi = {p_phi}, want {want}");
    }
    let o = lagrange(&[
        "simulate",
        "examples/pendulum_cartesian.lag",
        "--t-end",
        "1",
        "--momenta",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--momenta: the model has no Hamiltonian form here"));
}
