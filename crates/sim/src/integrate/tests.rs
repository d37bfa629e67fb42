//! Every method on problems with known solutions: accuracy of the steps and of
//! the dense output, and the work stiff problems take.

use super::*;

/// ẏ = A y for a rotation-plus-decay (known solution).
struct Linear;
impl OdeRhs for Linear {
    fn eval(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError> {
        dy[0] = -0.1 * y[0] + y[1];
        dy[1] = -y[0] - 0.1 * y[1];
        Ok(())
    }
}

fn exact(t: f64) -> [f64; 2] {
    let e = (-0.1 * t).exp();
    [e * t.cos(), -e * t.sin()]
}

/// Integrates `f` from `y` over [0, t_end]; the end state, the worst dense-output
/// error at 37 % of each step against `exact`, and the counters.
fn run(
    method: Method,
    rtol: f64,
    f: &mut dyn OdeRhs,
    y0: &[f64],
    t_end: f64,
    exact: &dyn Fn(f64) -> Vec<f64>,
) -> (Vec<f64>, f64, Stats) {
    let mut s = Stepper::new(method, y0.len(), rtol, rtol * 1e-2, 1e-14);
    let mut y = y0.to_vec();
    let mut t = 0.0;
    s.start(f, t, &y, t_end).unwrap();
    let mut worst_dense: f64 = 0.0;
    let mut mid = vec![0.0; y.len()];
    while t < t_end {
        let h = s.step(f, t, &y, t_end - t).unwrap();
        s.prepare_dense(f).unwrap();
        s.interpolate(t + 0.37 * h, &mut mid);
        let ex = exact(t + 0.37 * h);
        for (m, e) in mid.iter().zip(&ex) {
            worst_dense = worst_dense.max((m - e).abs());
        }
        t += h;
        y.copy_from_slice(s.y_new());
    }
    (y, worst_dense, s.stats)
}

#[test]
fn methods_reach_their_tolerance_with_accurate_dense_output() {
    // expected accuracy from the analytic solution; the dense output between
    // steps must be as accurate as the steps themselves
    let ex = |t: f64| exact(t).to_vec();
    for (m, rtol, tol) in [
        (Method::DOPRI5, 1e-8, 1e-7),
        (Method::DOPRI5, 1e-11, 1e-10),
        (Method::DOP853, 1e-11, 1e-10),
        (Method::ROS2, 1e-6, 1e-4),
        (Method::RADAU5, 1e-8, 1e-7),
        (Method::RADAU5, 1e-11, 1e-9),
    ] {
        let (y, dense, stats) = run(m, rtol, &mut Linear, &[1.0, 0.0], 10.0, &ex);
        let e = exact(10.0);
        let err = (y[0] - e[0]).abs().max((y[1] - e[1]).abs());
        assert!(err < tol, "{m:?} rtol {rtol}: end error {err}");
        assert!(dense < tol, "{m:?} rtol {rtol}: dense error {dense}");
        assert!(stats.steps > 0);
    }
    // the 8th-order method needs fewer steps than the 5th at tight tolerance
    let steps = |m| run(m, 1e-11, &mut Linear, &[1.0, 0.0], 10.0, &ex).2.steps;
    assert!(steps(Method::DOP853) < steps(Method::DOPRI5));
}

/// A stiff linear system: y₁' = −y₁, y₂' = −10⁶ (y₂ − cos t) − sin t, whose
/// solution y₁ = e^{−t}, y₂ = cos t + (y₂(0) − 1) e^{−10⁶ t} follows the slow
/// forcing once the fast transient has died.
struct Stiff;
impl OdeRhs for Stiff {
    fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError> {
        dy[0] = -y[0];
        dy[1] = -1e6 * (y[1] - t.cos()) - t.sin();
        Ok(())
    }
}

#[test]
fn radau5_takes_stiff_problems_in_few_evaluations_and_accurately() {
    let ex = |t: f64| vec![(-t).exp(), t.cos() + (-1e6 * t).exp()];
    let (y, _, radau) = run(Method::RADAU5, 1e-8, &mut Stiff, &[1.0, 2.0], 10.0, &ex);
    let e = ex(10.0);
    assert!(
        (y[0] - e[0]).abs() < 1e-8 && (y[1] - e[1]).abs() < 1e-8,
        "{y:?} vs {e:?}"
    );
    let (_, _, dopri) = run(Method::DOPRI5, 1e-8, &mut Stiff, &[1.0, 2.0], 10.0, &ex);
    // an explicit method is held to h ≲ 3.3e-6 by stability: millions of evaluations
    assert!(
        radau.evaluations * 100 < dopri.evaluations,
        "radau5 {radau:?} against dopri5 {dopri:?}"
    );
}

#[test]
fn the_registry_names_every_method_once() {
    let names = Method::names();
    assert_eq!(
        names,
        ["dopri5", "dop853", "ros2", "radau5", "gauss2", "gauss4", "gauss6", "verlet"]
    );
    for n in &names {
        assert_eq!(Method::from_name(n).unwrap().name(), *n);
    }
    assert_eq!(Method::stiff_names(), ["ros2", "radau5"]);
}

/// ÿ = −y as ẏ₀ = y₁, ẏ₁ = −y₀: y = (cos t, −sin t).
struct Oscillator;
impl OdeRhs for Oscillator {
    fn eval(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError> {
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    }
}

/// The end state after `t_end` at the fixed step h, and the largest drift of
/// y₀² + y₁² from 1 on the way.
fn fixed_run(method: Method, h: f64, t_end: f64) -> ([f64; 2], f64) {
    let mut s = Stepper::new(method, 2, 1e-6, 1e-6, 1e-14);
    let mut y = vec![1.0, 0.0];
    let mut t = 0.0;
    s.fix_step(h);
    s.start(&mut Oscillator, t, &y, t_end).unwrap();
    let mut drift: f64 = 0.0;
    while t < t_end - 1e-12 {
        let step = s.step(&mut Oscillator, t, &y, t_end - t).unwrap();
        t += step;
        y.copy_from_slice(s.y_new());
        drift = drift.max((y[0] * y[0] + y[1] * y[1] - 1.0).abs());
    }
    ([y[0], y[1]], drift)
}

#[test]
fn fixed_step_methods_have_their_order() {
    // the error at t = 2 against cos, sin; halving h divides it by 2^order
    for (m, order) in [
        (Method::GAUSS2, 2.0),
        (Method::GAUSS4, 4.0),
        (Method::GAUSS6, 6.0),
        (Method::VERLET, 2.0),
    ] {
        let err = |h: f64| {
            let (y, _) = fixed_run(m, h, 2.0);
            ((y[0] - 2f64.cos()).powi(2) + (y[1] + 2f64.sin()).powi(2)).sqrt()
        };
        let (coarse, fine) = (err(0.2), err(0.1));
        let observed = (coarse / fine).log2();
        assert!(
            (observed - order).abs() < 0.25,
            "{m:?}: observed order {observed} ({coarse:e} then {fine:e})"
        );
        assert!(m.is_fixed_step());
    }
}

#[test]
fn gauss_legendre_keeps_a_quadratic_invariant_to_rounding() {
    // Gauss methods conserve every quadratic invariant exactly (Cooper 1987):
    // y₀² + y₁² over 10⁴ steps, to rounding; the explicit DOPRI5 would lose it
    for m in [Method::GAUSS2, Method::GAUSS4, Method::GAUSS6] {
        let (_, drift) = fixed_run(m, 0.1, 1000.0);
        assert!(drift < 1e-12, "{m:?}: y₀² + y₁² drifted by {drift:e}");
    }
    // Störmer–Verlet keeps a nearby invariant: its error bounded by O(h²)
    let (_, drift) = fixed_run(Method::VERLET, 0.1, 1000.0);
    assert!(drift < 0.01, "verlet: {drift:e}");
}

#[test]
fn the_fixed_step_methods_answer_to_their_aliases() {
    assert_eq!(Method::from_name("midpoint"), Some(Method::GAUSS2));
    assert_eq!(Method::from_name("leapfrog"), Some(Method::VERLET));
}
