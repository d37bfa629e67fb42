//! The seed cases simulated, against an independent integration: the equations
//! written by hand from the corrected lecture (shared/seed/ERRATA.md),
//!
//!   [M+m, (ml/2)cos θ; (ml/2)cos θ − μ e s m sin θ, ml²/3] [Ẍ; θ̈]
//!     = [−kX + (ml/2) θ̇² sin θ + Q_X; −(wl/2) sin θ + Q_θ − μ e s (w cos θ + (ml/2) θ̇²)],
//!
//! integrated by classical RK4 with a fixed step of 1e-4 s and its own event
//! handling (bisection on the step), sharing no code with the library.

use sim::{EventKind, Method, Options, Settings, System, VecSink};

const M: f64 = 2.0;
const MR: f64 = 1.0;
const L: f64 = 0.8;
const K: f64 = 50.0;
const G: f64 = 9.81;

#[derive(Clone, Copy)]
struct Case {
    forced: bool,
    c: f64,
    cd: f64,
    mu_e: f64,
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum RefMode {
    Slide,
    Stick,
}

/// State [X, θ, Ẋ, θ̇]; `dir` is the sliding direction sgn θ̇ of the current mode
/// (fixed for the mode, so a step that overshoots θ̇ = 0 keeps the mode's equations).
fn accel(case: &Case, t: f64, y: &[f64; 4], mode: RefMode, dir: f64) -> [f64; 2] {
    let (x, th, xd, thd) = (y[0], y[1], y[2], y[3]);
    let (s, c) = th.sin_cos();
    let w = MR * G;
    let (mut qx, mut qth) = (0.0, 0.0);
    if case.forced {
        let (f1, f2) = (2.0 * (3.0 * t).sin(), 0.5 * (2.0 * t).cos());
        qx += f1 + f2 * c;
        qth += f2 * L;
    }
    qx -= case.c * xd;
    qth -= case.cd * thd;
    let fx = -K * x + MR * L / 2.0 * thd * thd * s + qx;
    if mode == RefMode::Stick {
        // θ locked: (M+m) Ẍ = f_X, θ̈ = 0
        return [fx / (M + MR), 0.0];
    }
    let solve = |se: f64| {
        let (a, b) = (M + MR, MR * L / 2.0 * c);
        let (cc, d) = (MR * L / 2.0 * c - case.mu_e * se * MR * s, MR * L * L / 3.0);
        let fth = -w * L / 2.0 * s + qth - case.mu_e * se * (w * c + MR * L / 2.0 * thd * thd);
        let det = a * d - b * cc;
        let xdd = (fx * d - b * fth) / det;
        let thdd = (a * fth - cc * fx) / det;
        let n = w * c + MR * L / 2.0 * thd * thd - MR * xdd * s;
        (xdd, thdd, n)
    };
    if case.mu_e == 0.0 {
        let (a, b, _) = solve(0.0);
        return [a, b];
    }
    // friction uses |N|: s_eff = sgn(θ̇)·sgn(N)
    let (xdd, thdd, n) = solve(dir);
    if n >= 0.0 {
        return [xdd, thdd];
    }
    let (xdd, thdd, _) = solve(-dir);
    [xdd, thdd]
}

/// Holding moment and capacity while θ is locked (θ̇ = 0).
fn holding(case: &Case, t: f64, y: &[f64; 4]) -> (f64, f64) {
    let xdd = accel(case, t, y, RefMode::Stick, 0.0)[0];
    let (s, c) = y[1].sin_cos();
    let w = MR * G;
    // θ row with θ̈ = 0, θ̇ = 0: (ml/2) cos θ Ẍ + (wl/2) sin θ = τ
    let tau = MR * L / 2.0 * c * xdd + w * L / 2.0 * s;
    let n = w * c - MR * xdd * s;
    (tau, case.mu_e * n.abs())
}

fn rk4(case: &Case, t: f64, y: &[f64; 4], h: f64, mode: RefMode, slide_dir: f64) -> [f64; 4] {
    let f = |t: f64, y: &[f64; 4]| {
        let a = accel(case, t, y, mode, slide_dir);
        [y[2], y[3], a[0], a[1]]
    };
    let add = |y: &[f64; 4], k: &[f64; 4], s: f64| {
        [
            y[0] + s * k[0],
            y[1] + s * k[1],
            y[2] + s * k[2],
            y[3] + s * k[3],
        ]
    };
    let k1 = f(t, y);
    let k2 = f(t + h / 2.0, &add(y, &k1, h / 2.0));
    let k3 = f(t + h / 2.0, &add(y, &k2, h / 2.0));
    let k4 = f(t + h, &add(y, &k3, h));
    let mut out = *y;
    for i in 0..4 {
        out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// Reference solution to `t_end`, with the event times of the friction joint.
fn reference(case: &Case, y0: [f64; 4], t_end: f64) -> ([f64; 4], Vec<(f64, RefMode)>) {
    let h: f64 = 1e-4;
    let (mut t, mut y) = (0.0, y0);
    let mut events = Vec::new();
    let friction = case.mu_e > 0.0;
    let mut mode = RefMode::Slide;
    let mut dir = -1.0; // the rod starts at rest at θ > 0 and swings back
    if friction {
        let (tau, cap) = holding(case, 0.0, &y);
        if tau.abs() <= cap {
            mode = RefMode::Stick;
        } else {
            dir = -tau.signum();
        }
    }
    let guard = |mode: RefMode, dir: f64, t: f64, y: &[f64; 4]| match mode {
        RefMode::Slide => dir * y[3],
        RefMode::Stick => {
            let (tau, cap) = holding(case, t, y);
            cap - tau.abs()
        }
    };
    while t < t_end - 1e-12 {
        let step = h.min(t_end - t);
        let next = rk4(case, t, &y, step, mode, dir);
        if friction && guard(mode, dir, t + step, &next) < 0.0 {
            // bisect on the step length for the crossing
            let (mut a, mut b) = (0.0, step);
            while b - a > 1e-15 {
                let mid = 0.5 * (a + b);
                let ym = rk4(case, t, &y, mid, mode, dir);
                if guard(mode, dir, t + mid, &ym) < 0.0 {
                    b = mid;
                } else {
                    a = mid;
                }
            }
            y = rk4(case, t, &y, b, mode, dir);
            t += b;
            match mode {
                RefMode::Slide => {
                    y[3] = 0.0;
                    let (tau, cap) = holding(case, t, &y);
                    if tau.abs() <= cap {
                        mode = RefMode::Stick;
                    } else {
                        dir = -tau.signum();
                    }
                }
                RefMode::Stick => {
                    let (tau, _) = holding(case, t, &y);
                    mode = RefMode::Slide;
                    dir = -tau.signum();
                }
            }
            events.push((t, mode));
            continue;
        }
        y = next;
        t += step;
    }
    (y, events)
}

fn simulate(file: &str, set: &[(&str, f64)], t_end: f64, rtol: f64) -> (VecSink, sim::Summary) {
    let path = format!("{}/../../examples/{file}", env!("CARGO_MANIFEST_DIR"));
    let mut f = model::load(&path).expect("example loads");
    let d = mech::derive(&mut f.model).expect("derives");
    let settings = Settings {
        parameters: set.iter().map(|&(k, v)| (k.to_string(), v)).collect(),
        ..Settings::default()
    };
    let mut sys = System::compile(&mut f.model, &d, &settings).expect("compiles");
    let mut sink = VecSink::default();
    let opts = Options {
        t_end,
        dt_out: 0.01,
        rtol,
        atol: rtol * 1e-2,
        method: Method::DOPRI5,
        ..Options::default()
    };
    let summary = sim::simulate(&mut sys, &opts, &mut sink).expect("simulates");
    (sink, summary)
}

fn final_state(sink: &VecSink) -> [f64; 4] {
    let r = sink.rows.last().expect("rows");
    assert_eq!(sink.columns[1..5], ["X", "theta", "X_dot", "theta_dot"]);
    [r[1], r[2], r[3], r[4]]
}

const Y0: [f64; 4] = [0.1, 0.6, 0.0, 0.0];

fn assert_close(got: [f64; 4], want: [f64; 4], tol: f64, what: &str) {
    for i in 0..4 {
        assert!(
            (got[i] - want[i]).abs() < tol,
            "{what}: component {i}: {} vs {} (|Δ| = {:e})",
            got[i],
            want[i],
            (got[i] - want[i]).abs()
        );
    }
}

#[test]
fn case_a_conserves_energy() {
    let (sink, _) = simulate("cart_pendulum.lag", &[], 10.0, 1e-10);
    let e = sink.column("E").unwrap();
    let e0 = e[0];
    let drift = e.iter().map(|v| (v - e0).abs()).fold(0.0, f64::max) / e0.abs();
    assert!(drift < 1e-8, "relative energy drift {drift:e}");
    assert!((sink.rows.last().unwrap()[0] - 10.0).abs() < 1e-12);
}

#[test]
fn case_c_satisfies_the_energy_balance() {
    let (sink, summary) = simulate(
        "cart_pendulum_damped.lag",
        &[("c", 0.5), ("C_d", 0.05)],
        10.0,
        1e-10,
    );
    let (e, w) = (sink.column("E").unwrap(), sink.column("W_nc").unwrap());
    let e0 = e[0];
    let worst = e
        .iter()
        .zip(&w)
        .map(|(ei, wi)| (ei - e0 - wi).abs())
        .fold(0.0, f64::max);
    assert!((worst - summary.max_energy_balance_error).abs() < 1e-15);
    assert!(worst < 1e-8, "E − E(0) − W_nc up to {worst:e}");
    // the dampers did remove energy
    assert!(*w.last().unwrap() < -0.5);
}

#[test]
fn cases_a_b_c_match_an_independent_integration_at_5_s() {
    for (file, set, case) in [
        (
            "cart_pendulum.lag",
            vec![],
            Case {
                forced: false,
                c: 0.0,
                cd: 0.0,
                mu_e: 0.0,
            },
        ),
        (
            "cart_pendulum_forced.lag",
            vec![],
            Case {
                forced: true,
                c: 0.0,
                cd: 0.0,
                mu_e: 0.0,
            },
        ),
        (
            "cart_pendulum_damped.lag",
            vec![("c", 0.5), ("C_d", 0.05)],
            Case {
                forced: false,
                c: 0.5,
                cd: 0.05,
                mu_e: 0.0,
            },
        ),
    ] {
        let (sink, _) = simulate(file, &set, 5.0, 1e-11);
        let (want, _) = reference(&case, Y0, 5.0);
        assert_close(final_state(&sink), want, 1e-7, file);
    }
}

#[test]
fn case_d_matches_an_independent_integration_at_5_s() {
    let case = Case {
        forced: false,
        c: 0.0,
        cd: 0.0,
        mu_e: 0.3 * 0.01,
    };
    let (sink, summary) = simulate(
        "cart_pendulum_coulomb.lag",
        &[("mu", 0.3), ("e", 0.01)],
        5.0,
        1e-11,
    );
    let (want, events) = reference(&case, Y0, 5.0);
    assert_close(final_state(&sink), want, 1e-7, "case d");
    // with e = 0.01 the rod cannot stick: every zero of θ̇ is a reversal
    assert!(summary.events.iter().all(|e| e.kind == EventKind::Reverse));
    assert_eq!(summary.events.len(), events.len());
    for (a, b) in summary.events.iter().zip(&events) {
        assert!((a.t - b.0).abs() < 1e-9, "reversal at {} vs {}", a.t, b.0);
    }
}

#[test]
fn stick_slip_events_are_located_to_1e_9() {
    // e = 0.3: the friction capacity μ e N ≈ 0.9 N·m can hold the rod near its turning points
    let e = 0.3;
    let case = Case {
        forced: false,
        c: 0.0,
        cd: 0.0,
        mu_e: 0.3 * e,
    };
    let (sink, summary) = simulate("cart_pendulum_coulomb.lag", &[("e", e)], 5.0, 1e-11);
    let (want, events) = reference(&case, Y0, 5.0);
    assert!(
        events.iter().any(|e| e.1 == RefMode::Stick),
        "the reference sticks"
    );
    assert_eq!(
        summary.events.len(),
        events.len(),
        "{:?}\nvs {:?}",
        summary.events,
        events
    );
    for (a, b) in summary.events.iter().zip(&events) {
        let kind = match b.1 {
            RefMode::Stick => EventKind::Stick,
            RefMode::Slide => EventKind::Slip,
        };
        assert_eq!(a.kind, kind, "at t = {}", a.t);
        assert!(
            (a.t - b.0).abs() < 1e-9,
            "{:?} at {} vs {}",
            a.kind,
            a.t,
            b.0
        );
    }
    assert_close(final_state(&sink), want, 1e-7, "stick-slip");
    // while stuck the rate is exactly zero and the mode column says so
    let mode = sink.column("mode_pivot").unwrap();
    let thd = sink.column("theta_dot").unwrap();
    assert!(mode.iter().zip(&thd).any(|(&m, &w)| m == 0.0 && w == 0.0));
    assert!(mode
        .iter()
        .zip(&thd)
        .all(|(&m, &w)| m != 0.0 || w.abs() < 1e-12));
}
