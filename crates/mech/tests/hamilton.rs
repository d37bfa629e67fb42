//! Hamilton's side against an independent SymPy derivation and closed forms.
//! `tests/hamilton/sympy_reference.py` builds each model's Lagrangian from first
//! principles (rotation matrices, ω from Rᵀ Ṙ), then the momenta, H by the
//! Legendre transform, Hamilton's equations, the cyclic coordinates, the Jacobi
//! integral and the effective potentials; its output, `reference.json`, is
//! committed beside it (`python3 sympy_reference.py > reference.json`
//! regenerates it). Nothing expected here comes from the code under test.

use mech::{Energy, Model, NotCyclic, Reason};
use serde_json::Value;
use sym::{Id, SymId};

const REFERENCE: &str = include_str!("hamilton/reference.json");

const RIGID_PENDULUM: &str = "\
parameter m = 2
parameter l = 0.5
parameter A = 0.03
parameter B = 0.05
parameter C = 0.02
parameter g = 9.81
coordinate phi = 0 rate 0.3
coordinate theta = 0.7 rate 0.1
coordinate psi = 0.2 rate 2
body bar mass m inertia (A, B, C)
joint pivot ball ground bar rotation zxz (phi, theta, psi) to (0, 0, l)
gravity g along (0, 0, -1)
";

const BEAD_ON_HOOP: &str = "\
parameter m = 1
parameter R = 0.5
parameter g = 9.81
parameter omega = 5
coordinate theta = 0.5 rate 0
particle bead mass m at (R*sin(theta)*cos(omega*t), R*sin(theta)*sin(omega*t), -R*cos(theta))
gravity g along (0, 0, -1)
";

fn model(case: &str) -> Model {
    let (file, text) = match case {
        "cart_pendulum" => (
            "cart_pendulum.lag",
            include_str!("../../../examples/cart_pendulum.lag"),
        ),
        "spherical_pendulum" => (
            "spherical_pendulum.lag",
            include_str!("../../../examples/spherical_pendulum.lag"),
        ),
        "heavy_top" => (
            "heavy_top.lag",
            include_str!("../../../examples/heavy_top.lag"),
        ),
        "rigid_pendulum" => ("rigid_pendulum.lag", RIGID_PENDULUM),
        "bead_on_hoop" => ("bead_on_hoop.lag", BEAD_ON_HOOP),
        _ => panic!("no model {case}"),
    };
    model::read_model(file, text)
        .unwrap_or_else(|e| panic!("{case}: {e:?}"))
        .model
}

fn reference(case: &str) -> Value {
    let all: Value = serde_json::from_str(REFERENCE).expect("reference.json is JSON");
    all[case].clone()
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .expect("a list")
        .iter()
        .map(|s| s.as_str().expect("a string").to_string())
        .collect()
}

/// Asserts that `got` (its definitions expanded) equals SymPy's `want`.
fn same(m: &mut Model, got: Id, want: &str, what: &str) {
    let got = m.expand_definitions(got);
    let w =
        m.cx.parse(want)
            .unwrap_or_else(|e| panic!("{what}: {want}: {e:?}"));
    assert!(
        m.cx.equivalent(got, w),
        "{what}: ours {}, SymPy's {want}",
        m.cx.to_plain(got)
    );
}

fn names(m: &Model, indices: &[usize]) -> Vec<String> {
    indices
        .iter()
        .map(|&i| m.cx.symbol(m.coordinates[i].symbol).name.clone())
        .collect()
}

/// Momenta, H, Hamilton's equations, the cyclic coordinates and the Jacobi
/// integral of `case` equal SymPy's, exactly.
fn equals_sympy(case: &str) {
    let r = reference(case);
    let mut m = model(case);
    let d = mech::derive(&mut m).unwrap();
    let h = mech::hamiltonian(&mut m, &d).unwrap();
    for (i, want) in strings(&r["momenta"]).iter().enumerate() {
        same(&mut m, h.momenta[i], want, &format!("{case}: p_{i}"));
    }
    let inv = h
        .inverted
        .clone()
        .expect("M inverted for 3 coordinates or fewer");
    same(
        &mut m,
        inv.hamiltonian,
        r["H"].as_str().unwrap(),
        &format!("{case}: H"),
    );
    for (i, want) in strings(&r["qdot"]).iter().enumerate() {
        same(&mut m, inv.dh_dp[i], want, &format!("{case}: ∂H/∂p_{i}"));
    }
    for (i, want) in strings(&r["pdot"]).iter().enumerate() {
        same(
            &mut m,
            inv.momentum_rates[i],
            want,
            &format!("{case}: ṗ_{i}"),
        );
    }
    let c = mech::conserved(&mut m, &d);
    assert_eq!(
        names(&m, &c.cyclic()),
        strings(&r["cyclic"]),
        "{case}: cyclic"
    );
    same(
        &mut m,
        c.jacobi.expression,
        r["jacobi"].as_str().unwrap(),
        &format!("{case}: h"),
    );
    let conserved = c.quantities.iter().any(|q| q.name == "h");
    assert_eq!(
        conserved,
        r["jacobi_conserved"].as_bool().unwrap(),
        "{case}: h conserved"
    );
    let is_energy = c.jacobi.energy == Energy::Equal;
    assert_eq!(
        is_energy,
        r["jacobi_is_energy"].as_bool().unwrap(),
        "{case}: h = T + V"
    );
    if let Some(routh) = r.get("routh") {
        let cyclic: Vec<usize> = strings(routh)
            .iter()
            .map(|n| {
                m.coordinates
                    .iter()
                    .position(|c| m.cx.symbol(c.symbol).name == *n)
                    .unwrap()
            })
            .collect();
        let routhian = mech::routhian(&mut m, &d, &cyclic).unwrap();
        let want = r["effective_potential"].as_str().unwrap();
        same(
            &mut m,
            routhian.effective_potential,
            want,
            &format!("{case}: V_eff"),
        );
    }
}

#[test]
fn seed_case_a_equals_sympy() {
    equals_sympy("cart_pendulum");
}

#[test]
fn spherical_pendulum_equals_sympy() {
    equals_sympy("spherical_pendulum");
}

#[test]
fn heavy_top_equals_sympy() {
    equals_sympy("heavy_top");
}

#[test]
fn rigid_body_pendulum_equals_sympy() {
    equals_sympy("rigid_pendulum");
}

#[test]
fn bead_on_hoop_equals_sympy() {
    equals_sympy("bead_on_hoop");
}

/// A small deterministic generator of numbers in [lo, hi).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// x solving a x = b (Gaussian elimination with partial pivoting).
#[allow(clippy::needless_range_loop)] // rows k and i of one matrix
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .unwrap();
        a.swap(k, p);
        b.swap(k, p);
        for i in k + 1..n {
            let f = a[i][k] / a[k][k];
            for j in k..n {
                a[i][j] -= f * a[k][j];
            }
            b[i] -= f * b[k];
        }
    }
    let mut x = vec![0.0; n];
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|j| a[k][j] * x[j]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    x
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0),
        "{what}: {a} against {b} (difference {:e})",
        a - b
    );
}

/// Hamilton's equations give Lagrange's q̈ at random states, to 1e-12: at
/// (q, q̇, t), p = ∂L/∂q̇; then ∂H/∂p = q̇, and q̈ = d/dt ∂H/∂p =
/// ∂²H/∂p∂q q̇ + ∂²H/∂p² ṗ + ∂²H/∂p∂t with ṗ = −∂H/∂q + Q, against q̈ = M⁻¹ f.
fn same_accelerations(case: &str) {
    let mut m = model(case);
    let d = mech::derive(&mut m).unwrap();
    let h = mech::hamiltonian(&mut m, &d).unwrap();
    let inv = h.inverted.clone().unwrap();
    let n = m.coordinates.len();
    let q: Vec<SymId> = m.coordinates.iter().map(|c| c.symbol).collect();
    let v: Vec<SymId> = m.velocities();
    let t = m.cx.time();
    let partial = |m: &mut Model, e: Id, s: SymId| {
        let e = m.expand_definitions(e);
        m.cx.diff(e, s)
    };
    let mut by_q = vec![vec![m.cx.zero(); n]; n];
    let mut by_p = by_q.clone();
    let mut by_t = vec![m.cx.zero(); n];
    for i in 0..n {
        for j in 0..n {
            by_q[i][j] = partial(&mut m, inv.dh_dp[i], q[j]);
            by_p[i][j] = partial(&mut m, inv.dh_dp[i], h.momentum_symbols[j]);
        }
        by_t[i] = partial(&mut m, inv.dh_dp[i], t);
    }
    let mut values = m.parameter_values(&[]);
    let mut rng = Lcg(n as u64 + 17);
    for _ in 0..20 {
        for i in 0..n {
            values.insert(q[i], rng.next(0.2, 2.9)); // away from sin θ = 0
            values.insert(v[i], rng.next(-3.0, 3.0));
        }
        values.insert(t, rng.next(0.0, 5.0));
        let ev = |m: &mut Model, e: Id, values: &std::collections::HashMap<SymId, f64>| {
            let e = m.expand_definitions(e);
            m.cx.eval(e, &|s| values.get(&s).copied())
        };
        let mass: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| ev(&mut m, d.mass_matrix[i][j], &values))
                    .collect()
            })
            .collect();
        let forcing: Vec<f64> = (0..n).map(|i| ev(&mut m, d.forcing[i], &values)).collect();
        let lagrange = solve(mass, forcing);
        for i in 0..n {
            let p = ev(&mut m, h.momenta[i], &values);
            values.insert(h.momentum_symbols[i], p);
        }
        let rates: Vec<f64> = (0..n).map(|i| values[&v[i]]).collect();
        let pdot: Vec<f64> = (0..n)
            .map(|i| ev(&mut m, inv.momentum_rates[i], &values))
            .collect();
        for i in 0..n {
            close(
                ev(&mut m, inv.dh_dp[i], &values),
                rates[i],
                1e-12,
                &format!("{case}: ∂H/∂p_{i} = q̇"),
            );
            let mut a = ev(&mut m, by_t[i], &values);
            for j in 0..n {
                a += ev(&mut m, by_q[i][j], &values) * rates[j]
                    + ev(&mut m, by_p[i][j], &values) * pdot[j];
            }
            close(a, lagrange[i], 1e-12, &format!("{case}: q̈_{i}"));
        }
    }
}

#[test]
fn hamilton_gives_lagranges_accelerations() {
    for case in [
        "cart_pendulum",
        "spherical_pendulum",
        "heavy_top",
        "rigid_pendulum",
        "bead_on_hoop",
    ] {
        same_accelerations(case);
    }
}

/// The heavy top: φ and ψ cyclic with p_φ, p_ψ conserved, θ not (∂L/∂θ ≠ 0),
/// and the Jacobi integral conserved (no t in L, no forces) and equal to T + V.
#[test]
fn heavy_top_conserves_p_phi_p_psi_and_h_with_reasons() {
    let mut m = model("heavy_top");
    let d = mech::derive(&mut m).unwrap();
    let c = mech::conserved(&mut m, &d);
    let found: Vec<(&str, &Reason)> = c
        .quantities
        .iter()
        .map(|q| (q.name.as_str(), &q.reason))
        .collect();
    assert_eq!(
        found,
        [
            ("p_phi", &Reason::Cyclic { coordinate: 0 }),
            ("p_psi", &Reason::Cyclic { coordinate: 2 }),
            ("h", &Reason::Jacobi { no_forces: true }),
        ]
    );
    assert!(matches!(c.not_cyclic[1], Some(NotCyclic::InLagrangian(_))));
    assert_eq!(c.jacobi.energy, Energy::Equal);
    assert!(c.jacobi.obstruction.is_none());
    // p_ψ = C (ψ̇ + φ̇ cos θ), p_φ = A' sin²θ φ̇ + p_ψ cos θ with A' = A + m h²
    // (the inertia about the tip), by hand
    let p_psi = c.quantities[1].expression;
    same(&mut m, p_psi, "C*(psi_dot + phi_dot*cos(theta))", "p_ψ");
    let p_phi = c.quantities[0].expression;
    same(
        &mut m,
        p_phi,
        "(A + m*h^2)*sin(theta)^2*phi_dot + C*(psi_dot + phi_dot*cos(theta))*cos(theta)",
        "p_φ",
    );
}

fn index(m: &Model, name: &str) -> usize {
    m.coordinates
        .iter()
        .position(|c| m.cx.symbol(c.symbol).name == name)
        .unwrap()
}

/// The steady motions of a Routhian with one kept coordinate θ: at θ₀ with the
/// other cyclic momenta fixed, dV_eff/dθ = 0 is quadratic in p_φ (its three
/// coefficients read from three evaluations); each root's precession rate φ̇
/// comes from the Routhian's cyclic rate, and the reduced equation's force must
/// vanish there. Returns the rates, smaller first.
fn steady_rates(
    m: &mut Model,
    r: &mech::Routhian,
    values: &mut std::collections::HashMap<SymId, f64>,
    scale: f64,
) -> Vec<f64> {
    let theta = m.coordinates[r.reduced[0]].symbol;
    let p_phi = r.momentum_symbols[0];
    let v_eff = m.expand_definitions(r.effective_potential);
    let slope = m.cx.diff(v_eff, theta);
    let mut at = |m: &mut Model, p: f64, e: Id| {
        values.insert(p_phi, p);
        m.cx.eval(e, &|s| values.get(&s).copied())
    };
    let (c, plus, minus) = (at(m, 0.0, slope), at(m, scale, slope), at(m, -scale, slope));
    let a = ((plus + minus) / 2.0 - c) / (scale * scale);
    let b = (plus - minus) / (2.0 * scale);
    let root = (b * b - 4.0 * a * c).sqrt();
    let mut rates: Vec<f64> = [(-b + root) / (2.0 * a), (-b - root) / (2.0 * a)]
        .into_iter()
        .map(|p| {
            let force = m.expand_definitions(r.forcing[0]);
            let f = at(m, p, force);
            assert!(
                f.abs() < 1e-9,
                "the reduced equation's force at a steady motion is {f:e}"
            );
            let rate = m.expand_definitions(r.cyclic_rates[0]);
            at(m, p, rate)
        })
        .collect();
    rates.sort_by(f64::total_cmp);
    rates
}

/// The heavy top's Routhian for φ and ψ: V_eff equal to
/// (p_φ − p_ψ cos θ)²/(2 A' sin²θ) + p_ψ²/(2C) + m g h cos θ with A' = A + m h²
/// (Goldstein §5.7, θ from the upward vertical), and the steady precession rates
/// at θ₀ and spin n = p_ψ/C, the roots of A' Ω² cos θ₀ − C n Ω + m g h = 0 (the
/// θ equation at θ̇ = θ̈ = 0), to 1e-10.
#[test]
fn heavy_top_effective_potential_and_steady_precession_match_closed_forms() {
    let mut m = model("heavy_top");
    let d = mech::derive(&mut m).unwrap();
    let (phi, psi, theta) = (index(&m, "phi"), index(&m, "psi"), index(&m, "theta"));
    let r = mech::routhian(&mut m, &d, &[phi, psi]).unwrap();
    assert_eq!(r.reduced, [theta]);
    let mut values = m.parameter_values(&[]);
    let value = |m: &Model, values: &std::collections::HashMap<SymId, f64>, n: &str| {
        values[&m.cx.lookup(n).unwrap()]
    };
    let (mass, h, a, c, g) = (
        value(&m, &values, "m"),
        value(&m, &values, "h"),
        value(&m, &values, "A"),
        value(&m, &values, "C"),
        value(&m, &values, "g"),
    );
    let a_tip = a + mass * h * h;
    let th = m.coordinates[theta].symbol;
    let v_eff = m.expand_definitions(r.effective_potential);
    let mut rng = Lcg(3);
    for _ in 0..20 {
        let (t0, p_phi, p_psi) = (
            rng.next(0.2, 2.9),
            rng.next(-0.05, 0.05),
            rng.next(-0.05, 0.05),
        );
        values.insert(th, t0);
        values.insert(r.momentum_symbols[0], p_phi);
        values.insert(r.momentum_symbols[1], p_psi);
        let ours = m.cx.eval(v_eff, &|s| values.get(&s).copied());
        let want = (p_phi - p_psi * t0.cos()).powi(2) / (2.0 * a_tip * t0.sin().powi(2))
            + p_psi * p_psi / (2.0 * c)
            + mass * g * h * t0.cos();
        close(ours, want, 1e-10, "V_eff");
    }
    for (t0, spin) in [(0.5, 120.0), (1.0, 80.0), (0.3, -150.0), (2.2, 60.0)] {
        values.insert(th, t0);
        values.insert(r.momentum_symbols[1], c * spin);
        let ours = steady_rates(&mut m, &r, &mut values, c * spin.abs());
        let root = ((c * spin).powi(2) - 4.0 * a_tip * mass * g * h * f64::cos(t0)).sqrt();
        let mut want = [
            (c * spin + root) / (2.0 * a_tip * f64::cos(t0)),
            (c * spin - root) / (2.0 * a_tip * f64::cos(t0)),
        ];
        want.sort_by(f64::total_cmp);
        for k in 0..2 {
            close(
                ours[k],
                want[k],
                1e-10,
                &format!("precession rate at θ₀ = {t0}, n = {spin}"),
            );
        }
    }
}

/// The spherical pendulum's Routhian for φ: V_eff = p_φ²/(2 m l² sin²θ) − m g l
/// cos θ, and the conical pendulum's rates Ω = ±√(g/(l cos θ₀)) as its steady
/// motions (θ from the downward vertical), to 1e-10.
#[test]
fn spherical_pendulum_steady_motions_are_conical_pendulums() {
    let mut m = model("spherical_pendulum");
    let d = mech::derive(&mut m).unwrap();
    let phi = index(&m, "phi");
    let r = mech::routhian(&mut m, &d, &[phi]).unwrap();
    same(
        &mut m,
        r.effective_potential,
        "p_phi^2/(2*m*l^2*sin(theta)^2) - m*g*l*cos(theta)",
        "V_eff",
    );
    let mut values = m.parameter_values(&[]);
    let (l, g) = (
        values[&m.cx.lookup("l").unwrap()],
        values[&m.cx.lookup("g").unwrap()],
    );
    let th = m.coordinates[index(&m, "theta")].symbol;
    for t0 in [0.3, 0.8, 1.4] {
        values.insert(th, t0);
        let ours = steady_rates(&mut m, &r, &mut values, 1.0);
        let w = (g / (l * f64::cos(t0))).sqrt();
        close(ours[0], -w, 1e-10, "Ω₋");
        close(ours[1], w, 1e-10, "Ω₊");
    }
}

/// A bead on a hoop turning at ω about the vertical: T = ½ m R² (θ̇² + ω² sin²θ)
/// has a part without rates, T₀ = ½ m R² ω² sin²θ, because the bead's position
/// moves with t; L has no t, so h = T₂ − T₀ + V = ½ m R² θ̇² − ½ m R² ω² sin²θ
/// − m g R cos θ is conserved, and it is not T + V (by hand).
#[test]
fn bead_on_rotating_hoop_conserves_h_which_is_not_the_energy() {
    let mut m = model("bead_on_hoop");
    let d = mech::derive(&mut m).unwrap();
    let c = mech::conserved(&mut m, &d);
    assert!(c.cyclic().is_empty());
    let h = c
        .quantities
        .iter()
        .find(|q| q.name == "h")
        .expect("h conserved");
    assert_eq!(h.reason, Reason::Jacobi { no_forces: true });
    let want = "m*R^2*theta_dot^2/2 - m*R^2*omega^2*sin(theta)^2/2 - m*g*R*cos(theta)";
    same(&mut m, h.expression, want, "h");
    let Energy::Differs { linear, rest } = c.jacobi.energy.clone() else {
        panic!("h = T + V was said for the bead on a turning hoop")
    };
    same(&mut m, linear, "0", "T₁");
    same(&mut m, rest, "m*R^2*omega^2*sin(theta)^2/2", "T₀");
}

/// What cannot be reduced is refused with the reason.
#[test]
fn routh_refuses_a_coordinate_that_is_not_cyclic() {
    let mut m = model("heavy_top");
    let d = mech::derive(&mut m).unwrap();
    let theta = index(&m, "theta");
    let err = mech::routhian(&mut m, &d, &[theta]).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("`theta` is not cyclic: ∂L/∂theta ="),
        "{text}"
    );
    let mut m = model("cart_pendulum");
    let d = mech::derive(&mut m).unwrap();
    let err = mech::routhian(&mut m, &d, &[0]).unwrap_err().to_string();
    assert!(err.contains("`X` is not cyclic"), "{err}");
}

/// A model with constraints has no Hamiltonian form here, said with the names.
#[test]
fn constraints_have_no_hamiltonian_form() {
    let text = include_str!("../../../examples/pendulum_cartesian.lag");
    let mut m = model::read_model("pendulum_cartesian.lag", text)
        .unwrap()
        .model;
    let d = mech::derive(&mut m).unwrap();
    let err = mech::hamiltonian(&mut m, &d).unwrap_err().to_string();
    assert!(
        err.starts_with("no Hamiltonian form: the model has constraints ("),
        "{err}"
    );
}

/// Coulomb friction in the pivot of case (d) spoils the Jacobi integral (and
/// the Hamiltonian form), said with the joint's name.
#[test]
fn friction_spoils_the_jacobi_integral() {
    let text = include_str!("../../../examples/cart_pendulum_coulomb.lag");
    let mut m = model::read_model("cart_pendulum_coulomb.lag", text)
        .unwrap()
        .model;
    let d = mech::derive(&mut m).unwrap();
    let c = mech::conserved(&mut m, &d);
    assert!(c.quantities.is_empty());
    assert_eq!(
        c.jacobi.obstruction,
        Some(mech::NotConserved::Friction {
            joint: "pivot".into()
        })
    );
    let err = mech::hamiltonian(&mut m, &d).unwrap_err().to_string();
    assert!(err.contains("joint `pivot` has Coulomb friction"), "{err}");
}

/// A cart carrying a triple pendulum of point masses, pushed by a force: four
/// coordinates that M couples all together, too many to invert symbolically.
const CART_TRIPLE_PENDULUM: &str = "\
parameter M = 2
parameter m = 0.5
parameter l = 0.4
parameter g = 9.81
parameter F = 1.5
coordinate x = 0 rate 0.1
coordinate a = 0.3 rate 0
coordinate b = 0.2 rate 0.5
coordinate c = 0.1 rate -0.2
particle cart mass M at (x, 0)
particle p1 mass m at (x + l*sin(a), -l*cos(a))
particle p2 mass m at (x + l*sin(a) + l*sin(b), -l*cos(a) - l*cos(b))
particle p3 mass m at (x + l*sin(a) + l*sin(b) + l*sin(c), -l*cos(a) - l*cos(b) - l*cos(c))
gravity g
force (F*cos(t), 0) on cart at (x, 0)
";

/// Beyond three coupled coordinates H keeps M⁻¹ as a matrix; Hamilton's second
/// equation in the rates, ṗ = ∂L/∂q + Q, must still be d/dt ∂L/∂q̇ along
/// Lagrange's motion: at random states, with q̈ from M q̈ = f, to 1e-12.
#[test]
fn a_large_system_keeps_m_inverse_as_a_matrix() {
    let mut m = model::read_model("cart_triple_pendulum.lag", CART_TRIPLE_PENDULUM)
        .unwrap()
        .model;
    let d = mech::derive(&mut m).unwrap();
    let h = mech::hamiltonian(&mut m, &d).unwrap();
    assert!(h.inverted.is_none());
    // the force F cos t is a generalized force, not part of L: H has no t
    assert!(!h.explicit_time);
    let n = m.coordinates.len();
    let mut values = m.parameter_values(&[]);
    let mut rng = Lcg(11);
    let qdd: Vec<SymId> = m.coordinates.iter().map(|c| c.acceleration).collect();
    for _ in 0..10 {
        for c in m.coordinates.clone() {
            values.insert(c.symbol, rng.next(-1.5, 1.5));
            values.insert(c.velocity, rng.next(-2.0, 2.0));
        }
        values.insert(m.cx.time(), rng.next(0.0, 3.0));
        let ev = |m: &Model, e: Id, values: &std::collections::HashMap<SymId, f64>| {
            m.cx.eval(e, &|s| values.get(&s).copied())
        };
        let mass: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| ev(&m, d.mass_matrix[i][j], &values))
                    .collect()
            })
            .collect();
        let forcing: Vec<f64> = (0..n).map(|i| ev(&m, d.forcing[i], &values)).collect();
        for (s, a) in qdd.iter().zip(solve(mass, forcing)) {
            values.insert(*s, a);
        }
        for i in 0..n {
            let along = ev(&m, d.terms[i].momentum_rate, &values);
            let hamilton = ev(&m, h.momentum_rates_in_rates[i], &values);
            close(hamilton, along, 1e-12, &format!("ṗ_{i}"));
        }
    }
}
