//! Linearization, modes and equilibria against results derived independently:
//! the seed case's two frequencies from its characteristic equation worked by
//! hand, the pendulum's and the double pendulum's equilibria and their stability
//! by inspection of the potential, and the N-link chain's eigenvalues against
//! those of a finite-difference Jacobian of the simulator's right-hand side.

use nalgebra::DMatrix;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn read(text: &str) -> (model::ModelFile, mech::Derivation) {
    let mut f = model::read_model("m.lag", text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    (f, d)
}

fn example(name: &str) -> String {
    std::fs::read_to_string(format!("{ROOT}/examples/{name}.lag")).unwrap()
}

#[test]
fn the_seed_case_frequencies_are_the_roots_of_its_characteristic_equation() {
    // about X = 0, θ = 0: M₀ = [[M + m, ml/2], [ml/2, ml²/3]], K₀ = diag(k, mgl/2)
    // (T and V expanded to second order by hand), so det(K₀ − ω² M₀) = 0 reads
    // a ω⁴ + b ω² + c = 0 with a = (M + m) ml²/3 − m²l²/4,
    // b = −(k ml²/3 + (M + m) mgl/2), c = k mgl/2.
    let (mut f, d) = read(&example("cart_pendulum"));
    let values = f.model.parameter_values(&[]);
    let zero = f.model.cx.zero();
    let point = analysis::Point::at_rest(&mut f.model, vec![zero, zero]);
    let lin = analysis::linearize(&mut f.model, &d, &point, &[], &values).unwrap();
    assert!(lin.equilibrium);
    let modes = analysis::modes(&lin);
    let (big_m, m, l, k, g) = (2.0f64, 1.0f64, 0.8f64, 50.0f64, 9.81f64);
    let a = (big_m + m) * m * l * l / 3.0 - m * m * l * l / 4.0;
    let b = -(k * m * l * l / 3.0 + (big_m + m) * m * g * l / 2.0);
    let c = k * m * g * l / 2.0;
    let disc = (b * b - 4.0 * a * c).sqrt();
    let w2 = [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)];
    assert_eq!(modes.undamped.len(), 2);
    for (mode, w2) in modes.undamped.iter().zip(w2) {
        let w = w2.sqrt();
        assert!((mode.omega - w).abs() < 1e-9 * w, "{} vs {w}", mode.omega);
    }
    assert_eq!(modes.stability, analysis::Stability::Stable);
    // the symbolic matrices are those above
    let s = lin.symbolic.as_ref().expect("an exact equilibrium");
    let cx = &f.model.cx;
    let text: Vec<String> = s.mass.iter().flatten().map(|&e| cx.to_plain(e)).collect();
    assert_eq!(text, ["m + M", "l*m/2", "l*m/2", "l^2*m/3"]);
    let text: Vec<String> = s
        .stiffness
        .iter()
        .flatten()
        .map(|&e| cx.to_plain(e))
        .collect();
    assert_eq!(text, ["k", "0", "0", "g*l*m/2"]);
}

const PENDULUM: &str = "parameter m = 1 unit kg\nparameter l = 1 unit m\nparameter g = 9.81 unit m/s^2\n\
    coordinate theta = 0.3 unit rad\nparticle bob mass m at (l*sin(theta), -l*cos(theta))\ngravity g\n";

fn rest_point(f: &mut model::ModelFile) -> analysis::Point {
    let zero = f.model.cx.zero();
    let n = f.model.coordinates.len();
    analysis::Point::at_rest(&mut f.model, vec![zero; n])
}

#[test]
fn the_pendulum_rests_hanging_stably_and_inverted_unstably() {
    let (mut f, d) = read(PENDULUM);
    let values = f.model.parameter_values(&[]);
    let point = rest_point(&mut f);
    let eq = analysis::equilibria(&mut f.model, &d, &point, &values, &Default::default()).unwrap();
    let found: Vec<(f64, analysis::Stability)> =
        eq.iter().map(|e| (e.q[0], e.stability())).collect();
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(found[0].0.abs() < 1e-12);
    assert_eq!(found[0].1, analysis::Stability::Stable);
    assert!((found[1].0 - std::f64::consts::PI).abs() < 1e-12);
    assert_eq!(found[1].1, analysis::Stability::Unstable);
    // inverted, the linearization is symbolic too: K₀ = −m g l, and the motion
    // diverges at the rate √(g/l)
    let inverted = &eq[1];
    let k = &inverted.linearization.symbolic.as_ref().unwrap().stiffness[0][0];
    assert_eq!(f.model.cx.to_plain(*k), "-g*l*m");
    let growth = inverted
        .modes
        .eigenvalues
        .iter()
        .map(|e| e.re)
        .fold(f64::MIN, f64::max);
    assert!((growth - 9.81f64.sqrt()).abs() < 1e-9);
}

#[test]
fn the_double_pendulum_has_four_equilibria_one_stable() {
    let (mut f, d) = read(&example("double_pendulum"));
    let values = f.model.parameter_values(&[]);
    let point = rest_point(&mut f);
    let eq = analysis::equilibria(&mut f.model, &d, &point, &values, &Default::default()).unwrap();
    let pi = std::f64::consts::PI;
    let at = |e: &analysis::Equilibrium| {
        e.q.iter()
            .map(|&x| {
                if x.abs() < 1e-9 {
                    0
                } else if (x - pi).abs() < 1e-9 {
                    1
                } else {
                    9
                }
            })
            .collect::<Vec<_>>()
    };
    let found: Vec<(Vec<i32>, analysis::Stability)> =
        eq.iter().map(|e| (at(e), e.stability())).collect();
    use analysis::Stability::{Stable, Unstable};
    // both down is the minimum of V; any link up is a saddle or a maximum
    assert_eq!(
        found,
        vec![
            (vec![0, 0], Stable),
            (vec![0, 1], Unstable),
            (vec![1, 0], Unstable),
            (vec![1, 1], Unstable),
        ]
    );
}

#[test]
fn the_chain_eigenvalues_are_those_of_the_simulators_jacobian() {
    for links in [1, 3, 5] {
        let text = model::generate::chain(links);
        let (mut f, d) = read(&text);
        let values = f.model.parameter_values(&[]);
        let point = rest_point(&mut f);
        let lin = analysis::linearize(&mut f.model, &d, &point, &[], &values).unwrap();
        assert!(lin.equilibrium);
        let ours = analysis::modes(&lin).eigenvalues;
        // an independent computation: central differences of the compiled
        // right-hand side at the equilibrium (t = 0), then its eigenvalues
        let mut sys = sim::System::compile(&mut f.model, &d, &Default::default()).unwrap();
        let n = f.model.coordinates.len();
        let dim = 2 * n;
        let y0 = vec![0.0; dim + 1];
        let mut jac = DMatrix::zeros(dim, dim);
        let mut plus = vec![0.0; dim + 1];
        let mut minus = vec![0.0; dim + 1];
        for j in 0..dim {
            let h = 1e-6;
            let mut y = y0.clone();
            y[j] = h;
            sys.rhs(0.0, &y, &mut plus).unwrap();
            y[j] = -h;
            sys.rhs(0.0, &y, &mut minus).unwrap();
            for i in 0..dim {
                jac[(i, j)] = (plus[i] - minus[i]) / (2.0 * h);
            }
        }
        let mut theirs: Vec<(f64, f64)> = jac
            .complex_eigenvalues()
            .iter()
            .map(|z| (z.re, z.im))
            .collect();
        theirs.sort_by(|a, b| {
            a.0.hypot(a.1)
                .total_cmp(&b.0.hypot(b.1))
                .then(a.1.total_cmp(&b.1))
        });
        assert_eq!(ours.len(), theirs.len());
        for (o, t) in ours.iter().zip(&theirs) {
            let size = o.natural().max(1.0);
            assert!(
                (o.re - t.0).abs() < 1e-7 * size && (o.im - t.1).abs() < 1e-7 * size,
                "{links} links: {o:?} vs {t:?}"
            );
        }
    }
}

fn equilibria_text(text: &str) -> (Vec<analysis::Equilibrium>, String, String) {
    let (mut f, d) = read(text);
    let values = f.model.parameter_values(&[]);
    let zero = f.model.cx.zero();
    let n = f.model.coordinates.len();
    let point = analysis::Point::at_rest(&mut f.model, vec![zero; n]);
    let found = analysis::equilibria(&mut f.model, &d, &point, &values, &Default::default())
        .expect("equilibria");
    let doc = analysis::equilibria_document(&mut f.model, &found);
    let shown = report::render_document(&mut f.model.cx, &doc, report::Format::Text);
    let json = report::render_document(&mut f.model.cx, &doc, report::Format::Json);
    (found, shown, json)
}

#[test]
fn a_free_cart_carrying_a_pendulum_rests_in_two_families_with_their_stability() {
    // Without the spring X is cyclic: every X is at rest with θ = 0 or θ = π.
    // Across the family (δX free), det(K₀ − ω² M₀) = 0 with M₀ = [[M + m, ml/2],
    // [ml/2, ml²/3]] and K₀ = diag(0, ±mgl/2) gives ω² = ±6g(M + m)/(l(4M + m))
    // (SymPy): 24.525 s⁻² for M = 2, m = 1, l = 0.8, g = 9.81.
    let free = example("cart_pendulum").replace("spring stiffness k on X", "");
    let (found, shown, json) = equilibria_text(&free);
    assert_eq!(found.len(), 2, "{shown}");
    let w2 = 6.0 * 9.81 * 3.0 / (0.8 * 9.0);
    for (e, theta, sign) in [
        (&found[0], 0.0, 1.0),
        (&found[1], std::f64::consts::PI, -1.0),
    ] {
        assert_eq!(e.free, vec![0], "{shown}");
        assert!((e.q[1] - theta).abs() < 1e-12, "{:?}", e.q);
        assert_eq!(e.modes.undamped.len(), 1, "{shown}");
        let got = e.modes.undamped[0].omega_squared;
        assert!(
            (got - sign * w2).abs() < 1e-9 * w2,
            "{got} vs {}",
            sign * w2
        );
    }
    assert_eq!(found[0].stability(), analysis::Stability::Stable);
    assert_eq!(found[1].stability(), analysis::Stability::Unstable);
    assert!(
        shown.contains("Cyclic (the equations do not depend on them): X"),
        "{shown}"
    );
    assert!(
        shown.contains("1. X any, θ = 0: stable (undamped oscillations) across the family (modes: 4.95227 rad/s)"),
        "{shown}"
    );
    assert!(
        shown.contains("2. X any, θ = π: unstable across the family"),
        "{shown}"
    );
    assert!(json.contains("\"cyclic\": [\n    \"X\"\n  ]"), "{json}");
    assert!(
        json.contains("\"free\": [\n        \"X\"\n      ]"),
        "{json}"
    );
}

#[test]
fn an_angle_without_a_unit_is_periodic_when_it_occurs_only_in_sin_and_cos() {
    // θ with no `unit rad` still enters only through sin θ, cos θ: its roots
    // are merged modulo 2π, so the seed case has its two equilibria (θ = 0, π),
    // not nine copies of them over a length's range.
    let text = example("cart_pendulum").replace(" unit rad", "");
    let (found, shown, _) = equilibria_text(&text);
    assert_eq!(found.len(), 2, "{shown}");
    assert!(shown.contains("1. X = 0, θ = 0: stable"), "{shown}");
    assert!(shown.contains("2. X = 0, θ = π: unstable"), "{shown}");
    // an angle under a spring k θ² is no longer periodic: searched as before
    let spring = format!("{text}\nspring stiffness k on theta\n");
    let (found, shown, _) = equilibria_text(&spring);
    assert!(found.iter().all(|e| e.free.is_empty()), "{shown}");
    assert!(found.iter().any(|e| e.q[1] == 0.0), "{shown}");
}

#[test]
fn the_cartesian_pendulum_linearized_about_the_bottom_swings_at_the_root_of_g_over_l() {
    // x independent (y follows from x² + y² = l²): M₀ = m, K₀ = m g / l, so
    // ω² = g/l = 9.81 s⁻² (the small-angle pendulum, by hand)
    let (mut f, d) = read(&example("pendulum_cartesian"));
    let values = f.model.parameter_values(&[]);
    let zero = f.model.cx.zero();
    let minus_l = f.model.cx.parse("-l").unwrap();
    let point = analysis::Point::at_rest(&mut f.model, vec![zero, minus_l]);
    let lin = analysis::linearize(&mut f.model, &d, &point, &[], &values).unwrap();
    assert!(lin.equilibrium);
    assert_eq!(lin.states, ["x", "x_dot"]);
    let modes = analysis::modes(&lin);
    assert_eq!(modes.undamped.len(), 1);
    assert!(
        (modes.undamped[0].omega_squared - 9.81).abs() < 1e-12,
        "{modes:?}"
    );
    assert_eq!(modes.stability, analysis::Stability::Stable);
    // off the constraint it says which one
    let point = analysis::Point::at_rest(&mut f.model, vec![zero, zero]);
    let e = analysis::linearize(&mut f.model, &d, &point, &[], &values).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("the operating point is not on the constraint `rod`"),
        "{e}"
    );
}

#[test]
fn the_rolling_disc_linearized_about_upright_rolling_has_the_simulators_jacobian() {
    // upright (θ = 0), heading ψ = 0, spinning at φ̇ = W: the centre rolls along
    // x at ẋ = r W. The minimal equations in (ψ, θ, φ) linearized there must
    // have the Jacobian of the simulator's right-hand side, by central
    // differences, with the contact rates ẋ, ẏ solved from the constraints.
    let (r, w) = (0.2, 12.0);
    let text = example("rolling_disk");
    let (mut f, d) = read(&text);
    let values = f.model.parameter_values(&[]);
    let cx = &mut f.model.cx;
    let zero = cx.zero();
    let spin = cx.parse("12").unwrap();
    let along = cx.parse("12/5").unwrap();
    let mut point = analysis::Point::at_rest(&mut f.model, vec![zero; 5]);
    point.qd = vec![along, zero, zero, zero, spin];
    let lin = analysis::linearize(&mut f.model, &d, &point, &[], &values).unwrap();
    assert_eq!(
        lin.states,
        ["psi", "theta", "phi", "psi_dot", "theta_dot", "phi_dot"]
    );
    // the simulator: ẏ for the reduced state z = (ψ, θ, φ, ψ̇, θ̇, φ̇)
    let names = lin.states.clone();
    let rhs = |z: &[f64]| -> Vec<f64> {
        let mut f = model::read_model("m.lag", &text).unwrap();
        let d = mech::derive(&mut f.model).unwrap();
        let settings = sim::Settings {
            initial: names.iter().cloned().zip(z.iter().copied()).collect(),
            ..Default::default()
        };
        let mut sys = sim::System::compile(&mut f.model, &d, &settings).unwrap();
        // (x, y, ψ, θ, φ, their rates) and W_nc
        let mut y = sys.initial().to_vec();
        y.push(0.0);
        let mut dy = vec![0.0; y.len()];
        sys.rhs(0.0, &y, &mut dy).unwrap();
        [2, 3, 4, 7, 8, 9].iter().map(|&i| dy[i]).collect()
    };
    let z0 = [0.0, 0.0, 0.0, 0.0, 0.0, w];
    let h = 1e-6;
    let mut jac = DMatrix::zeros(6, 6);
    for k in 0..6 {
        let (mut up, mut down) = (z0, z0);
        up[k] += h;
        down[k] -= h;
        let (a, b) = (rhs(&up), rhs(&down));
        for i in 0..6 {
            jac[(i, k)] = (a[i] - b[i]) / (2.0 * h);
        }
    }
    let diff = (&lin.a - &jac).amax();
    assert!(diff < 1e-6 * (1.0 + jac.amax()), "A = {}\nJ = {jac}", lin.a);
    // the lean oscillates (upright rolling at 12 rad/s is above the critical
    // speed) and the eigenvalues agree
    let ours = analysis::modes(&lin).eigenvalues;
    let theirs = jac.complex_eigenvalues();
    let largest = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| b.total_cmp(a));
        v[0]
    };
    let a = largest(&mut ours.iter().map(|e| e.im).collect());
    let b = largest(&mut theirs.iter().map(|e| e.im).collect());
    assert!(a > 1.0 && (a - b).abs() < 1e-6 * a, "{a} vs {b}");
    assert!(ours.iter().all(|e| e.re.abs() < 1e-6 * a), "{ours:?}");
    // and by hand: the lean of a thin disc (I = m r²/4 about a diameter, m r²/2
    // about its axis) rolling upright at spin W obeys
    // (5/4) m r² θ̈ + (3 m r² W² − m g r) θ = 0 once ψ̇ = 2 W θ is integrated
    // from (m r²/4) ψ̈ = (m r²/2) W θ̇: ω² = (12 W² r − 4 g)/(5 r)
    let hand = ((12.0 * w * w * r - 4.0 * 9.81) / (5.0 * r)).sqrt();
    assert!((a - hand).abs() < 1e-9 * hand, "{a} vs {hand}");
}
