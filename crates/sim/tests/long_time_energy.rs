//! The energy error of a conservative model over long runs: the double pendulum
//! (`examples/double_pendulum.lag`, slow mode's period 2.11 s) at a fixed step
//! with Gauss–Legendre of order 4 (symplectic in (q, p)) stays bounded — its
//! largest value over the run's second half no larger than over its first —
//! where DOPRI5, given about the same number of right-hand-side evaluations,
//! drifts: its error grows from each tenth of the run to the next.
//!
//! `PERIODS=100000 cargo test -p lagrange-sim --release --test long_time_energy
//! -- --ignored --nocapture` runs the 10⁵ periods (a few minutes) and prints the
//! error per tenth; without PERIODS, 10⁴.

const PERIOD: f64 = 2.11;

/// max |E − E(0)| in each tenth of a run, from the rows as they come.
struct Drift {
    column: usize,
    t_end: f64,
    e0: Option<f64>,
    worst: [f64; 10],
}

impl sim::Sink for Drift {
    fn header(&mut self, columns: &[String]) -> Result<(), String> {
        self.column = columns.iter().position(|c| c == "E").ok_or("no E column")?;
        Ok(())
    }

    fn row(&mut self, values: &[f64]) -> Result<(), String> {
        let e = values[self.column];
        let e0 = *self.e0.get_or_insert(e);
        let tenth = ((values[0] / self.t_end * 10.0) as usize).min(9);
        self.worst[tenth] = self.worst[tenth].max((e - e0).abs());
        Ok(())
    }
}

/// The error per tenth and the evaluations of a run of `periods` periods
/// (`None` when the run fails).
fn run(method: sim::Method, dt_out: f64, rtol: f64, periods: f64) -> Option<([f64; 10], u64)> {
    let text = include_str!("../../../examples/double_pendulum.lag");
    let mut f = model::read_model("double_pendulum.lag", text).unwrap();
    let d = mech::derive(&mut f.model).unwrap();
    let mut sys = sim::System::compile(&mut f.model, &d, &Default::default()).unwrap();
    let t_end = periods * PERIOD;
    let opts = sim::Options {
        t_end,
        dt_out,
        rtol,
        atol: rtol * 1e-2,
        method,
        ..Default::default()
    };
    let mut drift = Drift {
        column: 0,
        t_end,
        e0: None,
        worst: [0.0; 10],
    };
    let summary = sim::simulate(&mut sys, &opts, &mut drift).ok()?;
    Some((drift.worst, summary.stats.evaluations))
}

/// DOPRI5's tolerance whose run takes the most evaluations not above `budget`
/// per period, found on 100 periods (a loose tolerance whose run fails — the
/// energy blowing up until the steps stall — skipped).
fn dopri5_tolerance(budget: f64, dt_out: f64) -> f64 {
    let mut best = None;
    for k in 0..16 {
        let rtol = 10f64.powf(-5.0 - 0.5 * k as f64);
        let Some((_, evaluations)) = run(sim::Method::DOPRI5, dt_out, rtol, 100.0) else {
            continue;
        };
        if evaluations as f64 / 100.0 > budget {
            break;
        }
        best = Some(rtol);
    }
    best.expect("DOPRI5 within the budget at rtol 1e-5")
}

fn compare(periods: f64) {
    let h = 0.02;
    let (gauss, evaluations) = run(sim::Method::GAUSS4, h, 1e-6, periods).expect("gauss4 runs");
    let rtol = dopri5_tolerance(evaluations as f64 / periods, h);
    let (dopri, dopri_evaluations) =
        run(sim::Method::DOPRI5, h, rtol, periods).expect("dopri5 runs");
    println!("{periods} periods; max |E − E(0)| per tenth of the run (J):");
    println!("gauss4, h = {h}: {evaluations} evaluations");
    println!("  {:?}", gauss.map(|x| format!("{x:.2e}")));
    println!("dopri5, rtol = {rtol:.1e}: {dopri_evaluations} evaluations");
    println!("  {:?}", dopri.map(|x| format!("{x:.2e}")));
    // bounded: the largest error of the run's second half no larger than of its
    // first, within the scatter of a chaotic motion's visits
    let half = |w: &[f64; 10], k: usize| w[5 * k..5 * k + 5].iter().fold(0.0f64, |m, &x| m.max(x));
    assert!(
        half(&gauss, 1) <= 1.5 * half(&gauss, 0),
        "gauss4's energy error grew: {gauss:?}"
    );
    // a secular drift: growing from each tenth to the next, and by half or more
    // from the first half of the run to the second
    assert!(
        dopri.windows(2).all(|w| w[1] >= w[0]) && half(&dopri, 1) >= 1.5 * half(&dopri, 0),
        "dopri5's energy error did not drift: {dopri:?}"
    );
}

#[test]
fn gauss_legendre_keeps_the_energy_error_bounded_where_dopri5_drifts() {
    compare(1e3);
}

#[test]
#[ignore = "10⁴ periods or PERIODS: minutes; run with --ignored --nocapture"]
fn over_many_more_periods() {
    let periods = std::env::var("PERIODS").ok().and_then(|p| p.parse().ok());
    compare(periods.unwrap_or(1e4));
}
