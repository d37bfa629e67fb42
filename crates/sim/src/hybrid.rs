//! The system's hybrid parts behind the one [`Hybrid`] interface the run drives:
//! one guard per friction joint, then the contacts' (one each, and one more for a
//! contact with friction, whose logic is in [`crate::contact_modes`]); and the
//! friction modes' logic (which mode a joint at rest enters, whether it can hold,
//! which way it slides), each of which solves the whole system.

use crate::compiled::CompiledSystem;
use crate::error::SimError;
use crate::events::{guard_step, Event, EventKind, Hybrid};
use crate::friction::Mode;
use crate::system::System;
use crate::workspace::Workspace;

/// Which part a guard belongs to.
enum Part {
    Friction(usize),
    Contact(usize, bool),
}

impl System {
    fn part(&self, j: usize) -> Part {
        let kf = self.friction_joints().len();
        if j < kf {
            return Part::Friction(j);
        }
        let (k, tangential) = self
            .compiled()
            .contacts
            .as_ref()
            .map_or((0, false), |c| c.guards[j - kf]);
        Part::Contact(k, tangential)
    }
}

impl Hybrid for System {
    fn guard_count(&self) -> usize {
        self.friction_joints().len()
            + self
                .compiled()
                .contacts
                .as_ref()
                .map_or(0, |c| c.guards.len())
    }

    fn start_modes(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        let (c, w) = self.parts();
        w.contact_start(c, t, y)?;
        for j in 0..self.friction_joints().len() {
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
        let part = self.part(j);
        let (c, w) = self.parts();
        match part {
            Part::Friction(j) => w.friction_guard(c, t, y, j),
            Part::Contact(k, tangential) => w.contact_guard(c, t, y, k, tangential),
        }
    }

    fn switch(&mut self, t: f64, y: &mut [f64], j: usize) -> Result<Event, SimError> {
        if let Part::Contact(k, tangential) = self.part(j) {
            let (c, w) = self.parts();
            let kind = w.contact_switch(c, t, y, k, tangential)?;
            return Ok(Event {
                t,
                joint: self.contact_names()[k].clone(),
                kind,
            });
        }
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

    /// The contacts' bound ([`Workspace::contact_step_bound`]) and the friction
    /// joints'.
    fn step_bound(&mut self, t: f64, y: &[f64]) -> Result<f64, SimError> {
        let (c, w) = self.parts();
        let contacts = w.contact_step_bound(c, t, y)?;
        Ok(contacts.min(self.friction_step_bound(t, y)?))
    }

    fn take_notes(&mut self) -> Vec<String> {
        self.work()
            .contacts
            .as_mut()
            .map_or_else(Vec::new, |k| std::mem::take(&mut k.notes))
    }
}

impl System {
    /// While a joint is stuck its guard μ_s e |N| − |τ| changes with the loads'
    /// time dependence alone (the stuck coordinates do not move, so the error
    /// estimate sees nothing): the step is bounded by the guard's own rate and
    /// curvature in time, so that a fast load cannot slip through between steps.
    fn friction_step_bound(&mut self, t: f64, y: &[f64]) -> Result<f64, SimError> {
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
        for j in 0..self.friction_joints().len() {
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

impl Workspace {
    /// ω_rel of friction joint `j` at (t, y).
    pub(crate) fn relative_rate(&mut self, c: &CompiledSystem, t: f64, y: &[f64], j: usize) -> f64 {
        self.load_state(c, t, y);
        self.eval_locks(c);
        self.friction.lock_out[j * (c.n() + 2) + c.n() + 1]
    }

    /// Sets ω_rel of friction joint `j` exactly to zero at a stick event, by
    /// correcting the rate of the coordinate that ω_rel depends on most.
    pub(crate) fn lock_relative_rate(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &mut [f64],
        j: usize,
    ) {
        let n = c.n();
        self.load_state(c, t, y);
        self.eval_locks(c);
        let base = j * (n + 2);
        let w = self.friction.lock_out[base + n + 1];
        let jac = &self.friction.lock_out[base..base + n];
        if let Some((i, &ji)) = jac
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        {
            if ji != 0.0 {
                y[n + i] -= w / ji;
            }
        }
    }

    /// Can friction joint `j` hold at (t, y) if locked? Returns (τ, μ_s e |N|).
    pub(crate) fn holding_check(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
        j: usize,
    ) -> Result<(f64, f64), SimError> {
        let saved = self.friction.modes[j];
        self.friction.set_mode(j, Mode::Stick);
        let r = self.accelerations(c, t, y);
        self.friction.set_mode(j, saved);
        r?;
        let f = &self.friction;
        let cap = f.static_capacity[j] * f.normal_out[j].abs();
        Ok((f.holding[j], cap))
    }

    /// Would locking friction joint `j` at (t, y) repeat the constraints — is its
    /// relative rate's gradient J (nearly) a combination of the rows of A?
    pub(crate) fn lock_repeats_constraints(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
        j: usize,
    ) -> bool {
        let n = c.n();
        let Some(set) = &c.constraints else {
            return false;
        };
        self.load_state(c, t, y);
        self.eval_locks(c);
        let Some(cs) = &mut self.constraints else {
            return false;
        };
        set.eval(cs, &self.inputs);
        let jac: Vec<f64> = self.friction.lock_out[j * (n + 2)..j * (n + 2) + n].to_vec();
        let rest = cs.off_rows(&jac);
        let size = jac.iter().map(|v| v * v).sum::<f64>().sqrt();
        rest <= 1e-7 * size
    }

    /// The direction (±1) in which friction joint `j`, at rest at (t, y) but
    /// unable to lock, slides on: the sign s for which its relative acceleration
    /// with friction opposing s has the sign of s (the first consistent one, or
    /// the sign of the acceleration when neither is).
    pub(crate) fn passing_direction(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
        j: usize,
    ) -> Result<i8, SimError> {
        let saved = self.friction.modes[j];
        let mut first = None;
        for s in [1i8, -1] {
            self.friction.set_mode(j, Mode::Slide(s));
            let r = self.accelerations(c, t, y);
            if let Err(e) = r {
                self.friction.set_mode(j, saved);
                return Err(e);
            }
            let a = self.relative_acceleration(c, j);
            if a * f64::from(s) > 0.0 {
                self.friction.set_mode(j, saved);
                return Ok(s);
            }
            first.get_or_insert(if a < 0.0 { -1 } else { 1 });
        }
        self.friction.set_mode(j, saved);
        Ok(first.unwrap_or(1))
    }

    /// The relative acceleration ω̇_rel = J q̈ + φ̈_rel(q̈ = 0) of friction joint
    /// `j` for the q̈ last solved (at the loaded state).
    fn relative_acceleration(&mut self, c: &CompiledSystem, j: usize) -> f64 {
        let n = c.n();
        self.eval_locks(c);
        let base = j * (n + 2);
        let lock = &self.friction.lock_out;
        let jq: f64 = (0..n).map(|i| lock[base + i] * self.qdd[i]).sum();
        jq + lock[base + n]
    }

    /// Guard of friction joint `j` in its current mode: positive while the mode
    /// holds — s·ω_rel while sliding, μ_s e |N| − |τ| while stuck.
    pub(crate) fn friction_guard(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
        j: usize,
    ) -> Result<f64, SimError> {
        match self.friction.modes[j] {
            Mode::Slide(s) => Ok(s as f64 * self.relative_rate(c, t, y, j)),
            Mode::Stick => {
                let (tau, cap) = self.holding_check(c, t, y, j)?;
                Ok(cap - tau.abs())
            }
        }
    }

    /// The mode a joint enters at (t, y) when its relative rotation is zero: stuck if
    /// friction can hold it, otherwise sliding opposite to the holding moment.
    ///
    /// In a mechanism whose constraints make the joint's relative rate pass through
    /// zero for every admissible motion (a four-bar's coupler and rocker turning
    /// alike for an instant), locking the joint repeats the constraints: it cannot
    /// stick on its own, and slides on in the direction its motion takes.
    pub(crate) fn mode_at_rest(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
        j: usize,
    ) -> Result<Mode, SimError> {
        if self.lock_repeats_constraints(c, t, y, j) {
            return Ok(Mode::Slide(self.passing_direction(c, t, y, j)?));
        }
        match self.holding_check(c, t, y, j) {
            Ok((tau, cap)) => Ok(if tau.abs() <= cap {
                Mode::Stick
            } else {
                Mode::Slide(if tau > 0.0 { -1 } else { 1 })
            }),
            Err(SimError::SingularMassMatrix { .. }) if c.constraints.is_some() => {
                Ok(Mode::Slide(self.passing_direction(c, t, y, j)?))
            }
            Err(e) => Err(e),
        }
    }
}
