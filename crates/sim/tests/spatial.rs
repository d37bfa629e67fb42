//! The spatial examples and the friction in sliders, against results derived by
//! hand in each test (and checked a second way where one exists): first
//! integrals of the heavy top and the spherical pendulum, the steady precession
//! of the top, the apsidal advance of a nearly conical pendulum, the stopping time
//! of a block on a rough incline.

use sim::{Method, Options, Settings, System, VecSink};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn derived(example: &str) -> (model::ModelFile, mech::Derivation) {
    let path = format!("{ROOT}/examples/{example}.lag");
    let text = std::fs::read_to_string(&path).expect("example exists");
    let mut f = model::read_model(&path, &text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    (f, d)
}

fn run(example: &str, settings: &Settings, t_end: f64, dt_out: f64) -> VecSink {
    let (mut f, d) = derived(example);
    let mut sys = System::compile(&mut f.model, &d, settings).expect("compiles");
    let opts = Options {
        t_end,
        dt_out,
        rtol: 1e-13,
        atol: 1e-13,
        method: Method::DOP853,
        ..Options::default()
    };
    let mut sink = VecSink::default();
    sim::simulate(&mut sys, &opts, &mut sink).expect("simulates");
    sink
}

fn set(pairs: &[(&str, f64)]) -> Vec<(String, f64)> {
    pairs.iter().map(|&(n, v)| (n.to_string(), v)).collect()
}

fn column(s: &VecSink, name: &str) -> Vec<f64> {
    s.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

// the heavy top's parameters (examples/heavy_top.lag)
const M: f64 = 0.5;
const H: f64 = 0.04;
const A: f64 = 2e-4;
const C: f64 = 3e-4;
const G: f64 = 9.81;

#[test]
fn heavy_top_has_its_first_integrals() {
    let (mut f, d) = derived("heavy_top");
    // φ and ψ are cyclic: ∂L/∂φ = ∂L/∂ψ = 0 exactly
    let cx = &mut f.model.cx;
    assert!(cx.is_zero(d.terms[0].coordinate_derivative));
    assert!(cx.is_zero(d.terms[2].coordinate_derivative));
    assert!(!cx.is_zero(d.terms[1].coordinate_derivative));
    let s = run("heavy_top", &Settings::default(), 20.0, 0.01);
    let (phi_d, theta, theta_d, psi_d) = (
        column(&s, "phi_dot"),
        column(&s, "theta"),
        column(&s, "theta_dot"),
        column(&s, "psi_dot"),
    );
    // by hand, with A' = A + m h² the moment about a transverse axis through the tip:
    // p_ψ = C (ψ̇ + φ̇ cos θ), p_φ = A' φ̇ sin²θ + p_ψ cos θ,
    // E = ½ A' (θ̇² + φ̇² sin²θ) + ½ C (ψ̇ + φ̇ cos θ)² + m g h cos θ
    let a1 = A + M * H * H;
    let integrals = |i: usize| {
        let (pd, th, td, sd) = (phi_d[i], theta[i], theta_d[i], psi_d[i]);
        let w3 = sd + pd * th.cos();
        let p_psi = C * w3;
        let p_phi = a1 * pd * th.sin().powi(2) + p_psi * th.cos();
        let e = 0.5 * a1 * (td * td + pd * pd * th.sin().powi(2))
            + 0.5 * C * w3 * w3
            + M * G * H * th.cos();
        [e, p_phi, p_psi]
    };
    let first = integrals(0);
    // the CSV's E is T + V of the derivation: the same number
    assert!((column(&s, "E")[0] - first[0]).abs() <= 1e-12 * first[0].abs());
    let mut worst: f64 = 0.0;
    for i in 0..s.rows.len() {
        let now = integrals(i);
        for k in 0..3 {
            worst = worst.max(((now[k] - first[k]) / first[k]).abs());
        }
    }
    assert!(worst < 1e-9, "relative drift {worst:e}");
    // and it does nutate: θ moves
    let (lo, hi) = theta
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(hi - lo > 1e-3);
}

#[test]
fn heavy_top_precesses_steadily_at_the_closed_form_rate() {
    // steady precession at nutation θ₀ (θ̇ = θ̈ = 0): the θ equation gives
    // A' cos θ₀ φ̇² − C ω₃ φ̇ + m g h = 0, so the slow rate is
    // φ̇ = (C ω₃ − √(C² ω₃² − 4 A' m g h cos θ₀)) / (2 A' cos θ₀).
    let (theta0, w3): (f64, f64) = (0.7, 150.0);
    let a1 = A + M * H * H;
    let disc = (C * w3).powi(2) - 4.0 * a1 * M * G * H * theta0.cos();
    let rate = (C * w3 - disc.sqrt()) / (2.0 * a1 * theta0.cos());
    // second way: the root by Newton's iteration on the quadratic itself
    let q = |x: f64| a1 * theta0.cos() * x * x - C * w3 * x + M * G * H;
    let mut x = M * G * H / (C * w3);
    for _ in 0..50 {
        x -= q(x) / (2.0 * a1 * theta0.cos() * x - C * w3);
    }
    assert!((x - rate).abs() <= 1e-12 * rate);
    let init = set(&[
        ("theta", theta0),
        ("theta_dot", 0.0),
        ("phi", 0.0),
        ("phi_dot", rate),
        ("psi_dot", w3 - rate * theta0.cos()),
    ]);
    // the derived equations give θ̈ = 0 there
    let (mut f, d) = derived("heavy_top");
    let mut sys = System::compile(
        &mut f.model,
        &d,
        &Settings {
            initial: init.clone(),
            ..Settings::default()
        },
    )
    .unwrap();
    let mut y = sys.initial().to_vec();
    y.push(0.0);
    sys.accelerations(0.0, &y).unwrap();
    assert!(sys.qdd()[1].abs() < 1e-9, "θ̈ = {}", sys.qdd()[1]);
    // and the motion keeps θ = θ₀ and φ̇ = the rate
    let s = run(
        "heavy_top",
        &Settings {
            initial: init,
            ..Settings::default()
        },
        5.0,
        0.05,
    );
    for (th, pd) in column(&s, "theta").iter().zip(column(&s, "phi_dot")) {
        assert!((th - theta0).abs() < 1e-9, "θ = {th}");
        assert!((pd - rate).abs() < 1e-9 * rate, "φ̇ = {pd}");
    }
}

// the spherical pendulum's parameters (examples/spherical_pendulum.lag)
const L: f64 = 1.2;

#[test]
fn spherical_pendulum_conserves_energy_and_angular_momentum() {
    let s = run("spherical_pendulum", &Settings::default(), 20.0, 0.01);
    let (phi_d, theta, theta_d) = (
        column(&s, "phi_dot"),
        column(&s, "theta"),
        column(&s, "theta_dot"),
    );
    // by hand (m = 1): L_z = l² sin²θ φ̇, E = ½ l² (θ̇² + sin²θ φ̇²) − g l cos θ
    let lz = |i: usize| L * L * theta[i].sin().powi(2) * phi_d[i];
    let e = |i: usize| {
        0.5 * L * L * (theta_d[i].powi(2) + theta[i].sin().powi(2) * phi_d[i].powi(2))
            - G * L * theta[i].cos()
    };
    let (lz0, e0) = (lz(0), e(0));
    for i in 0..s.rows.len() {
        assert!(((lz(i) - lz0) / lz0).abs() < 1e-9);
        assert!(((e(i) - e0) / e0).abs() < 1e-9);
    }
}

/// The azimuth advanced between two successive highest points of a spherical
/// pendulum (mass 1), in closed form: with z = cos θ, ż² is the cubic
/// (2/l²)(e + g l z)(1 − z²) − p²/l⁴ = (2g/l)(z − z₁)(z₂ − z)(z − z₃), and
/// dφ = p dz / (l² (1 − z²) ż); the substitution z = z₁ + (z₂ − z₁)(1 − cos v)/2
/// removes the turning points' singularities. `e` and `p` per unit mass.
fn apsidal_advance(e: f64, p: f64) -> f64 {
    let f = |z: f64| 2.0 / (L * L) * (e + G * L * z) * (1.0 - z * z) - p * p / L.powi(4);
    // the two roots in (−1, 1) around the maximum of f
    let zm = {
        let (mut a, mut b) = (-1.0f64, 1.0f64);
        for _ in 0..200 {
            let (m1, m2) = (a + (b - a) / 3.0, b - (b - a) / 3.0);
            if f(m1) < f(m2) {
                a = m1;
            } else {
                b = m2;
            }
        }
        0.5 * (a + b)
    };
    let root = |mut lo: f64, mut hi: f64| {
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if (f(lo) > 0.0) == (f(mid) > 0.0) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let (z1, z2) = (root(-1.0, zm), root(zm, 1.0));
    // Vieta: z₁ + z₂ + z₃ = −e/(g l)
    let z3 = -e / (G * L) - z1 - z2;
    // Gauss–Legendre would do; the integrand is smooth, so composite Simpson converges fast
    let n = 4000;
    let g = |v: f64| {
        let z = z1 + (z2 - z1) * (1.0 - v.cos()) / 2.0;
        p / (L * L * (1.0 - z * z)) / (2.0 * G / L * (z - z3)).sqrt()
    };
    let h = std::f64::consts::PI / n as f64;
    let mut sum = g(0.0) + g(std::f64::consts::PI);
    for k in 1..n {
        sum += g(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    2.0 * sum * h / 3.0
}

/// The cubic through four samples (tᵢ, yᵢ), at t (Lagrange's form).
fn cubic_at(ts: &[f64], ys: &[f64], t: f64) -> f64 {
    (0..4)
        .map(|i| {
            let l: f64 = (0..4)
                .filter(|&j| j != i)
                .map(|j| (t - ts[j]) / (ts[i] - ts[j]))
                .product();
            ys[i] * l
        })
        .sum()
}

/// The root of that cubic between the middle samples, by Newton.
fn cubic_root(ts: &[f64], ys: &[f64]) -> f64 {
    let mut t = 0.5 * (ts[1] + ts[2]);
    for _ in 0..50 {
        let h = 1e-7;
        let d = (cubic_at(ts, ys, t + h) - cubic_at(ts, ys, t - h)) / (2.0 * h);
        t -= cubic_at(ts, ys, t) / d;
    }
    t
}

#[test]
fn nearly_conical_spherical_pendulum_precesses_as_the_closed_form_says() {
    // a conical orbit at θ₀ has φ̇² = g/(l cos θ₀); nudged by θ̇, θ oscillates and
    // the highest points advance in azimuth by the closed-form integral
    let theta0: f64 = 0.6;
    let rate = (G / (L * theta0.cos())).sqrt();
    let nudge = 0.05;
    let init = set(&[
        ("theta", theta0),
        ("theta_dot", nudge),
        ("phi", 0.0),
        ("phi_dot", rate),
    ]);
    let s = run(
        "spherical_pendulum",
        &Settings {
            initial: init,
            ..Settings::default()
        },
        12.0,
        1e-3,
    );
    let (t, phi, theta_d) = (column(&s, "t"), column(&s, "phi"), column(&s, "theta_dot"));
    // highest points: θ̇ crosses zero from above
    let mut tops = Vec::new();
    for i in 1..t.len() - 2 {
        if theta_d[i] > 0.0 && theta_d[i + 1] <= 0.0 {
            let w = &t[i - 1..i + 3];
            let tc = cubic_root(w, &theta_d[i - 1..i + 3]);
            tops.push(cubic_at(w, &phi[i - 1..i + 3], tc));
        }
    }
    assert!(tops.len() >= 3, "{} highest points", tops.len());
    let e =
        0.5 * L * L * (nudge * nudge + theta0.sin().powi(2) * rate * rate) - G * L * theta0.cos();
    let p = L * L * theta0.sin().powi(2) * rate;
    let expected = apsidal_advance(e, p);
    // for a small cone the advance tends to 2π/√(1 + 3 cos²θ₀): a check on the integral
    let small = 2.0 * std::f64::consts::PI / (1.0 + 3.0 * theta0.cos().powi(2)).sqrt();
    assert!((expected - small).abs() < 1e-2, "{expected} vs {small}");
    for w in tops.windows(2) {
        let advance = w[1] - w[0];
        assert!(
            ((advance - expected) / expected).abs() < 1e-9,
            "advance {advance} vs {expected}"
        );
    }
}

// the block's parameters (examples/block_on_incline.lag)
const MB: f64 = 2.0;
const MU_K: f64 = 0.25;
const MU_S: f64 = 0.4;

#[test]
fn a_block_at_rest_on_a_gentle_incline_stays_and_holds_m_g_sin_alpha() {
    let alpha: f64 = 0.3; // tan α = 0.31 < μ_s
    let (mut f, d) = derived("block_on_incline");
    // the derivation's holding force is m g sin α
    let h = d.frictions[0]
        .holding
        .as_ref()
        .expect("solved symbolically");
    let expected = f.model.cx.parse("g*m*sin(alpha)").unwrap();
    assert!(f.model.cx.equivalent(h.moment, expected));
    let s = run(
        "block_on_incline",
        &Settings {
            initial: set(&[("s", 0.2), ("s_dot", 0.0)]),
            ..Settings::default()
        },
        3.0,
        0.1,
    );
    for ((x, mode), tau) in column(&s, "s")
        .iter()
        .zip(column(&s, "mode_slope"))
        .zip(column(&s, "tau_slope"))
    {
        assert_eq!(*x, 0.2);
        assert_eq!(mode, 0.0);
        assert!((tau - MB * G * alpha.sin()).abs() < 1e-12, "τ = {tau}");
    }
}

#[test]
fn a_block_launched_up_the_incline_stops_when_friction_and_gravity_say() {
    // up the slope both gravity and friction decelerate it:
    // a = g (sin α + μ_k cos α), so it stops at t* = v₀ / a, at s* = v₀² / (2a)
    let v0 = 1.5;
    for alpha in [0.3f64, 0.5] {
        let a = G * (alpha.sin() + MU_K * alpha.cos());
        let (t_stop, s_stop) = (v0 / a, v0 * v0 / (2.0 * a));
        let (mut f, d) = derived("block_on_incline");
        let mut sys = System::compile(
            &mut f.model,
            &d,
            &Settings {
                parameters: set(&[("alpha", alpha)]),
                ..Settings::default()
            },
        )
        .unwrap();
        let opts = Options {
            t_end: 2.0,
            dt_out: 0.01,
            rtol: 1e-12,
            atol: 1e-14,
            ..Options::default()
        };
        let mut s = VecSink::default();
        let summary = sim::simulate(&mut sys, &opts, &mut s).unwrap();
        let first = &summary.events[0];
        assert!(
            (first.t - t_stop).abs() < 1e-9,
            "stops at {} vs {t_stop}",
            first.t
        );
        let (t, x) = (column(&s, "t"), column(&s, "s"));
        if alpha.tan() < MU_S {
            // it stays where it stopped
            assert_eq!(first.kind, sim::EventKind::Stick);
            for (ti, xi) in t.iter().zip(&x) {
                if *ti > t_stop {
                    assert!((xi - s_stop).abs() < 1e-9, "s = {xi} at {ti}");
                }
            }
        } else {
            // tan α > μ_s: it slides back down with a = g (sin α − μ_k cos α)
            assert_eq!(first.kind, sim::EventKind::Reverse);
            let down = G * (alpha.sin() - MU_K * alpha.cos());
            for (ti, xi) in t.iter().zip(&x) {
                if *ti > t_stop {
                    let expected = s_stop - 0.5 * down * (ti - t_stop).powi(2);
                    assert!(
                        (xi - expected).abs() < 1e-9,
                        "s = {xi} vs {expected} at {ti}"
                    );
                }
            }
        }
    }
}

#[test]
fn spherical_double_pendulum_conserves_energy() {
    let s = run(
        "spherical_double_pendulum",
        &Settings::default(),
        10.0,
        0.05,
    );
    let e = column(&s, "E");
    for x in &e {
        assert!(((x - e[0]) / e[0]).abs() < 1e-9, "E = {x} vs {}", e[0]);
    }
}

#[test]
fn cart_on_rough_ground_loses_exactly_the_work_of_friction() {
    let s = run("cart_on_rough_ground", &Settings::default(), 5.0, 0.01);
    let (e, w) = (column(&s, "E"), column(&s, "W_nc"));
    for (ei, wi) in e.iter().zip(&w) {
        assert!(
            (ei - e[0] - wi).abs() < 1e-9,
            "E − E0 = {} vs W = {wi}",
            ei - e[0]
        );
    }
    // the cart does stop: friction took its kinetic energy
    let modes = column(&s, "mode_track");
    assert_eq!(*modes.last().unwrap(), 0.0);
}
