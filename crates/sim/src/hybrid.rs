//! The system's hybrid parts behind the one [`Hybrid`] interface the run drives:
//! one guard per friction joint.

use crate::error::SimError;
use crate::events::{guard_step, Event, EventKind, Hybrid};
use crate::friction::Mode;
use crate::system::System;

impl Hybrid for System {
    fn guard_count(&self) -> usize {
        self.friction_joints().len()
    }

    fn start_modes(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        for j in 0..self.guard_count() {
            let w = self.relative_rate(t, y, j);
            let mode = if w != 0.0 {
                Mode::Slide(if w > 0.0 { 1 } else { -1 })
            } else {
                let (c, w) = self.parts();
                w.mode_at_rest(c, t, y, j)?
            };
            self.work().friction.set_mode(j, mode);
        }
        Ok(())
    }

    fn guard(&mut self, t: f64, y: &[f64], j: usize) -> Result<f64, SimError> {
        let (c, w) = self.parts();
        w.friction_guard(c, t, y, j)
    }

    fn switch(&mut self, t: f64, y: &mut [f64], j: usize) -> Result<Event, SimError> {
        let (c, w) = self.parts();
        let kind = match w.friction.modes[j] {
            Mode::Slide(s) => {
                let new = w.mode_at_rest(c, t, y, j)?;
                w.friction.set_mode(j, new);
                match new {
                    Mode::Stick => {
                        w.lock_relative_rate(c, t, y, j);
                        EventKind::Stick
                    }
                    Mode::Slide(s2) if s2 != s => EventKind::Reverse,
                    Mode::Slide(_) => EventKind::Reverse,
                }
            }
            Mode::Stick => {
                let (tau, _) = w.holding_check(c, t, y, j)?;
                w.friction
                    .set_mode(j, Mode::Slide(if tau > 0.0 { -1 } else { 1 }));
                EventKind::Slip
            }
        };
        Ok(Event {
            t,
            joint: self.friction_joints()[j].clone(),
            kind,
        })
    }

    /// While a joint is stuck its guard μ_s e |N| − |τ| changes with the loads'
    /// time dependence alone (the stuck coordinates do not move, so the error
    /// estimate sees nothing): the step is bounded by the guard's own rate and
    /// curvature in time, so that a fast load cannot slip through between steps.
    fn step_bound(&mut self, t: f64, y: &[f64]) -> Result<f64, SimError> {
        let time_dependent = self
            .compiled()
            .friction
            .as_ref()
            .is_some_and(|f| f.time_dependent);
        let mut bound = f64::INFINITY;
        if !time_dependent {
            return Ok(bound);
        }
        self.work().friction.save();
        for j in 0..self.guard_count() {
            if self.mode(j) != Mode::Stick {
                continue;
            }
            let d = 1e-6 * (1.0 + t.abs());
            let g0 = self.guard(t, y, j)?;
            let ahead = self.guard(t + d, y, j)?;
            let behind = self.guard(t - d, y, j)?;
            let slope = (ahead - behind) / (2.0 * d);
            let curvature = (ahead - 2.0 * g0 + behind) / (d * d);
            bound = bound.min(guard_step(g0, slope, curvature));
        }
        self.work().friction.restore();
        Ok(bound)
    }
}
