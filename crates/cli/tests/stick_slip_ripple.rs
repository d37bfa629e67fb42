//! A block held by static friction and pushed by a rippling force: while it is
//! stuck q̈ = 0 and the error estimate is 0, so only a step bound from the
//! loads' time scale keeps the integrator from stepping over the moments the
//! force exceeds μN. Checked against an independent, semi-analytic reference at
//! ripple frequencies from 20 to 2000 rad/s, with the default options.

mod common;
use common::*;
use std::f64::consts::PI;

/// μ m g with m = 1, g = 9.81, μ = 0.3.
const HOLD: f64 = 0.3 * 9.81;
/// The force's mean: F(t) = 2.9 + 0.2 sin(w t).
const MEAN: f64 = 2.9;
/// The force's ripple amplitude.
const RIPPLE: f64 = 0.2;

/// The reference by hand. Stuck, the block breaks free when F rises through
/// μN: sin(w t) = (μN − 2.9)/0.2. Sliding forward from rest at t_s,
/// m v(t) = ∫ (F − μN) dτ = −d (t − t_s) + (0.2/w)(cos w t_s − cos w t) with
/// d = μN − 2.9, and it sticks again at the first root of v (F < μN there, so
/// it cannot slide backwards); X advances by ∫ v. Returns the events (each
/// break-away and each sticking) and X(1).
fn reference(w: f64) -> (usize, f64) {
    let d = HOLD - MEAN;
    let phase = (d / RIPPLE).asin(); // F = μN rising at w t = phase + 2πk
    let v = |ts: f64, t: f64| -d * (t - ts) + RIPPLE / w * ((w * ts).cos() - (w * t).cos());
    let advance = |ts: f64, t: f64| {
        let tau = t - ts;
        -d / 2.0 * tau * tau
            + RIPPLE / w * ((w * ts).cos() * tau - ((w * t).sin() - (w * ts).sin()) / w)
    };
    let (t_end, mut t, mut x, mut events) = (1.0, 0.0, 0.0, 0);
    loop {
        let k = ((w * t - phase) / (2.0 * PI)).ceil();
        let ts = (phase + 2.0 * PI * k) / w;
        if ts >= t_end {
            return (events, x);
        }
        events += 1;
        // scan for the sign change of v, then bisect it to round-off
        let h = 2.0 * PI / w / 4000.0;
        let (mut a, mut b) = (ts + h, ts + 2.0 * h);
        while v(ts, b) > 0.0 {
            if b >= t_end {
                return (events, x + advance(ts, t_end));
            }
            a = b;
            b += h;
        }
        for _ in 0..200 {
            let mid = 0.5 * (a + b);
            if v(ts, mid) > 0.0 {
                a = mid;
            } else {
                b = mid;
            }
        }
        let te = 0.5 * (a + b);
        if te >= t_end {
            return (events, x + advance(ts, t_end));
        }
        assert!(MEAN + RIPPLE * (w * te).sin() < HOLD, "it would slide on");
        x += advance(ts, te);
        events += 1;
        t = te;
    }
}

#[test]
fn the_reference_itself_agrees_with_a_fine_fixed_step_integration() {
    // a second, cruder method for the reference: explicit stepping of the
    // stick–slip law with a step of 1/20000 of the ripple's period
    for w in [20.0, 500.0] {
        let h = 2.0 * PI / w / 20000.0;
        let (mut t, mut x, mut v, mut stuck, mut events) = (0.0, 0.0, 0.0, true, 0);
        while t < 1.0 - 1e-12 {
            let f = MEAN + RIPPLE * (w * t).sin();
            if stuck {
                if f > HOLD {
                    stuck = false;
                    events += 1;
                }
            } else {
                v += (f - HOLD) * h;
                if v <= 0.0 {
                    v = 0.0;
                    stuck = true;
                    events += 1;
                }
            }
            x += v * h;
            t += h;
        }
        let (e, xr) = reference(w);
        assert_eq!(events, e, "w = {w}");
        assert!(
            (x - xr).abs() < 1e-3 * xr.abs().max(1e-6),
            "w = {w}: {x} against {xr}"
        );
    }
}

#[test]
fn a_rippling_push_breaks_a_stuck_block_free_at_every_peak() {
    let dir = tempfile::tempdir().unwrap();
    for w in [20, 200, 500, 2000] {
        let model = dir.path().join(format!("ripple{w}.lag"));
        std::fs::write(
            &model,
            format!(
                "parameter m = 1\nparameter g = 9.81\nparameter mu = 0.3\nparameter w = {w}\n\
                 coordinate X = 0 rate 0\nparticle block mass m\n\
                 joint track slider ground block along (1, 0) distance X\n\
                 friction at track coefficient mu\n\
                 force (2.9 + 0.2*sin(w*t), 0) on block at (X, 0)\ngravity g\n"
            ),
        )
        .unwrap();
        let csv = dir.path().join(format!("ripple{w}.csv"));
        let out = lagrange(&[
            "simulate",
            model.to_str().unwrap(),
            "--t-end",
            "1",
            "-o",
            csv.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        let err = stderr(&out);
        let events: usize = err
            .split(", ")
            .find_map(|part| part.strip_suffix(" events"))
            .and_then(|n| n.trim().parse().ok())
            .unwrap_or_else(|| panic!("no event count in {err}"));
        let text = std::fs::read_to_string(&csv).unwrap();
        let last = text.lines().last().unwrap();
        let cells: Vec<f64> = last.split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(cells[0], 1.0);
        let (reference_events, reference_x) = reference(w as f64);
        assert_eq!(events, reference_events, "w = {w}: events");
        assert!(
            (cells[1] - reference_x).abs() <= 1e-6,
            "w = {w}: X(1) = {} against {reference_x}",
            cells[1]
        );
    }
}
