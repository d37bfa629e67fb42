//! Events owned by the problem: a hybrid part of a system (joint friction,
//! contacts) gives guards — root functions, positive while its current mode
//! holds — and what happens at a root. The run finds the first root inside each
//! accepted step from the dense output and lets the part switch there (and, at
//! an impact, reset the state).

use crate::error::SimError;

/// What happened at an event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// Sliding stopped and the joint locked.
    Stick,
    /// A locked joint broke loose.
    Slip,
    /// Sliding stopped and immediately reversed.
    Reverse,
    /// A contact struck: the rates jumped by its impulse (and those of every
    /// contact touching at the same instant).
    Impact,
    /// A contact closed without striking and rests.
    Rest,
    /// A contact's impacts accumulated (Zeno: their bounces shrinking to
    /// nothing, as a bouncing ball's) and it rests from there.
    Zeno,
    /// A resting contact's force would pull: it lets go.
    LiftOff,
    /// A gap closed to zero and opened again without an impulse (grazing).
    Touch,
}

/// A located event.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// Time.
    pub t: f64,
    /// Where: the joint's (or contact's) name.
    pub joint: String,
    /// What happened.
    pub kind: EventKind,
}

/// The switching part of a problem.
pub trait Hybrid {
    /// Number of guards.
    fn guard_count(&self) -> usize;

    /// Chooses the modes the run starts in at (t, y).
    fn start_modes(&mut self, t: f64, y: &[f64]) -> Result<(), SimError>;

    /// Guard `j` at (t, y) in its current mode: positive while the mode holds.
    fn guard(&mut self, t: f64, y: &[f64], j: usize) -> Result<f64, SimError>;

    /// At a root of guard `j` at (t, y): switches its mode (and may reset the
    /// state, e.g. lock a rate exactly); returns the event.
    fn switch(&mut self, t: f64, y: &mut [f64], j: usize) -> Result<Event, SimError>;

    /// The longest step from (t, y) that cannot step over a root the error
    /// estimate would not see (a stuck joint under a fast load: its state does not
    /// change, so nothing but its guard tells that a slip is near); ∞ for none.
    fn step_bound(&mut self, t: f64, y: &[f64]) -> Result<f64, SimError>;

    /// Messages for the run's record since last asked (an accumulation of
    /// impacts that ended).
    fn take_notes(&mut self) -> Vec<String> {
        Vec::new()
    }
}

/// A guard as a function of (t, y).
pub(crate) type Guard<'a> = dyn FnMut(f64, &[f64]) -> Result<f64, SimError> + 'a;

/// The time in (t0, t1] where guard `j` crosses zero, from `state_at` (the dense
/// output), by the Illinois variant of regula falsi (to 1e-13 relative in t).
pub(crate) fn locate(
    guard: &mut Guard,
    state_at: &mut dyn FnMut(f64, &mut [f64]),
    dim: usize,
    (t0, g0): (f64, f64),
    (t1, g1): (f64, f64),
) -> Result<f64, SimError> {
    let mut y = vec![0.0; dim];
    let (mut a, mut fa, mut b, mut fb) = (t0, g0, t1, g1);
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a).abs() <= 1e-13 * b.abs().max(1.0) {
            break;
        }
        // from a guard clamped to zero at the start (a gap left at −round-off
        // by the impact just made), the secant would land on the start itself
        // and find the root there: bisect instead
        let mut c = if fa != fb && fa != 0.0 {
            (a * fb - b * fa) / (fb - fa)
        } else {
            0.5 * (a + b)
        };
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        state_at(c, &mut y);
        let fc = guard(c, &y)?;
        if fc < 0.0 {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    Ok(b)
}

/// Events this close together are chattering.
pub(crate) const CHATTER_EVENTS: usize = 1000;

/// Friction events within this fraction of the span chatter.
pub(crate) const CHATTER_FRACTION: f64 = 1e-6;

/// Fails when the last [`CHATTER_EVENTS`] mode switches all fell within a
/// millionth of the simulated span. Impacts do not count: a bouncing ball's
/// accumulate geometrically by nature, and end in resting contact (Zeno).
pub(crate) fn chattering(events: &[Event], t: f64, span: f64) -> Result<(), SimError> {
    let mut switches = events.iter().rev().filter(|e| e.kind != EventKind::Impact);
    let Some(first) = switches.nth(CHATTER_EVENTS - 1) else {
        return Ok(());
    };
    let window = t - first.t;
    if window < CHATTER_FRACTION * span {
        return Err(SimError::Chattering {
            joint: events.last().map_or_else(String::new, |e| e.joint.clone()),
            t,
            events: CHATTER_EVENTS,
            window,
        });
    }
    Ok(())
}

/// The step that keeps a guard g ≥ 0 from being stepped over, from its value
/// and its first two time derivatives: twice the time in which the slope alone
/// or the curvature alone would use up the margin (so that the step reaches a
/// little past a root, where it is located, rather than creeping up on it).
pub(crate) fn guard_step(g: f64, slope: f64, curvature: f64) -> f64 {
    let margin = g.max(0.0);
    let linear = if slope < 0.0 {
        2.0 * margin / -slope
    } else {
        f64::INFINITY
    };
    let curved = if curvature < 0.0 {
        2.0 * (2.0 * margin / -curvature).sqrt()
    } else {
        f64::INFINITY
    };
    linear.min(curved)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_guard_step_reaches_just_past_the_root() {
        // g = 1 − t: root at 1, the step reaches 2 (g = −1: a crossing to locate)
        assert_eq!(guard_step(1.0, -1.0, 0.0), 2.0);
        // g = 1 − t²/2 at its top: root at √2, the step 2√2
        assert!((guard_step(1.0, 0.0, -1.0) - 2.0 * 2f64.sqrt()).abs() < 1e-15);
        // rising, curving up: nothing to fear
        assert_eq!(guard_step(1.0, 1.0, 1.0), f64::INFINITY);
    }

    #[test]
    fn regula_falsi_finds_the_crossing() {
        let mut guard = |t: f64, _: &[f64]| -> Result<f64, SimError> { Ok(0.3 - t * t) };
        let mut at = |_: f64, _: &mut [f64]| {};
        let t = locate(&mut guard, &mut at, 1, (0.0, 0.3), (1.0, -0.7)).unwrap();
        assert!((t - 0.3f64.sqrt()).abs() < 1e-12, "{t}");
        assert!(0.3 - t * t <= 0.0);
    }
}
