//! Coulomb friction in joints as a hybrid part of the system: each joint slides
//! forward, backward, or sticks; its guard (positive while its mode holds) is
//! s·ω_rel while sliding and μ_s e |N| − |τ| while stuck; at a root of the guard
//! it switches, found by the run's event machinery ([`crate::events`]).
//!
//! What is compiled ([`JointFriction`]) is shared; the modes, the sign
//! assumptions and the last normal forces ([`FrictionState`]) are a run's.

use crate::bind::Binder;
use crate::compiled::CompiledSystem;
use crate::error::{SetupError, SimError};
use crate::program::Program;
use crate::workspace::Workspace;
use mech::{Derivation, Model, NormalForce};

/// Friction mode of one joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Sliding with sgn ω_rel = +1 or −1.
    Slide(i8),
    /// Locked: ω_rel = 0.
    Stick,
}

impl Mode {
    /// +1, −1, or 0 when stuck (the CSV's `mode_<joint>` column).
    pub fn value(self) -> f64 {
        match self {
            Mode::Slide(s) => s as f64,
            Mode::Stick => 0.0,
        }
    }
}

/// The compiled friction joints.
pub(crate) struct JointFriction {
    /// Joint names.
    pub joints: Vec<String>,
    /// Journal-bearing model (N = |R|, solved by fixed point), per joint.
    pub resultant: Vec<bool>,
    /// The normal forces N (in q, q̇, q̈, the directions, …).
    normals: Program,
    /// Per joint: J = ∂ω_rel/∂q̇ (n), ω̇_rel at q̈ = 0, ω_rel.
    locks: Program,
    n: usize,
    /// Do the equations depend on time itself (inputs, τ(t))? Only then can a
    /// stuck joint's guard change while its state stands still.
    pub time_dependent: bool,
}

/// A run's friction numbers.
pub(crate) struct FrictionState {
    pub modes: Vec<Mode>,
    /// Assumed sign of N in the sliding equations (lecture model).
    pub sigma: Vec<f64>,
    /// Latest normal magnitude (journal bearing) or value.
    pub normal: Vec<f64>,
    /// μ_s e: the most effort per unit normal force the joint holds while stuck.
    pub static_capacity: Vec<f64>,
    /// The holding efforts τ of stuck joints at the last evaluation.
    pub holding: Vec<f64>,
    normals_regs: Vec<f64>,
    locks_regs: Vec<f64>,
    pub normal_out: Vec<f64>,
    pub lock_out: Vec<f64>,
    /// N and σ kept while probing guards, so that a probe leaves no trace.
    saved: Vec<f64>,
}

impl JointFriction {
    /// The friction joints of `d`, or `None` when it has none.
    pub fn compile(
        model: &mut Model,
        d: &Derivation,
        binder: &Binder,
    ) -> Result<Option<JointFriction>, SetupError> {
        if d.frictions.is_empty() {
            return Ok(None);
        }
        let normals = binder.compile(
            model,
            "the friction normal forces",
            d.frictions.iter().map(|f| f.normal).collect(),
            vec![],
        )?;
        // for each friction joint: J (∂φ_rel/∂q), φ̈_rel (affine in q̈), ω_rel
        let mut lock_exprs = Vec::new();
        for f in &d.frictions {
            for c in model.coordinates.clone() {
                let j = model.cx.diff(f.relative_rate, c.velocity);
                lock_exprs.push(model.cx.simplify(j));
            }
            let acc = model.cx.time_derivative(f.relative_rate);
            lock_exprs.push(model.cx.simplify(acc));
            lock_exprs.push(f.relative_rate);
        }
        let locks = binder.compile(model, "the friction joints' kinematics", lock_exprs, vec![])?;
        let time = model.cx.time();
        let mut time_dependent = false;
        for &e in d.mass_matrix.iter().flatten().chain(&d.forcing) {
            let e = binder.prepare(model, e);
            time_dependent |= model.cx.depends_on(e, time);
        }
        Ok(Some(JointFriction {
            time_dependent,
            joints: d
                .frictions
                .iter()
                .map(|f| model.joints[f.joint].name.clone())
                .collect(),
            resultant: d
                .frictions
                .iter()
                .map(|f| matches!(model.frictions[f.friction].normal, NormalForce::Resultant))
                .collect(),
            normals,
            locks,
            n: model.coordinates.len(),
        }))
    }

    /// A run's state with the capacities (μ e, μ_s e per joint) of its values
    /// (the sliding equations carry μ e themselves; a stuck joint holds up to μ_s e |N|).
    pub fn state(&self, capacities: &[f64]) -> FrictionState {
        let k = self.joints.len();
        FrictionState {
            modes: vec![Mode::Stick; k],
            sigma: vec![1.0; k],
            normal: vec![0.0; k],
            static_capacity: (0..k).map(|j| capacities[2 * j + 1]).collect(),
            holding: vec![0.0; k],
            normals_regs: self.normals.registers(),
            locks_regs: self.locks.registers(),
            normal_out: vec![0.0; k],
            lock_out: vec![0.0; k * (self.n + 2)],
            saved: vec![0.0; 2 * k],
        }
    }
}

impl FrictionState {
    /// No friction joints.
    pub fn none() -> FrictionState {
        FrictionState {
            modes: Vec::new(),
            sigma: Vec::new(),
            normal: Vec::new(),
            static_capacity: Vec::new(),
            holding: Vec::new(),
            normals_regs: Vec::new(),
            locks_regs: Vec::new(),
            normal_out: Vec::new(),
            lock_out: Vec::new(),
            saved: Vec::new(),
        }
    }

    /// Number of friction joints.
    pub fn len(&self) -> usize {
        self.modes.len()
    }

    /// Keeps N and σ of every joint, for [`FrictionState::restore`].
    pub fn save(&mut self) {
        let k = self.len();
        self.saved[..k].copy_from_slice(&self.normal);
        self.saved[k..].copy_from_slice(&self.sigma);
    }

    /// N and σ as [`FrictionState::save`] kept them.
    pub fn restore(&mut self) {
        let k = self.len();
        self.normal.copy_from_slice(&self.saved[..k]);
        self.sigma.copy_from_slice(&self.saved[k..]);
    }

    /// Sets joint `j`'s mode.
    pub fn set_mode(&mut self, j: usize, mode: Mode) {
        self.modes[j] = mode;
    }
}

impl Workspace {
    /// Evaluates J, φ̈_rel(q̈ = 0) and ω_rel of every friction joint at the loaded state.
    pub(crate) fn eval_locks(&mut self, c: &CompiledSystem) {
        let Some(fr) = &c.friction else { return };
        let q = c.slots.accelerations();
        self.inputs[q].iter_mut().for_each(|v| *v = 0.0);
        fr.locks.eval(
            &self.inputs,
            &mut self.friction.locks_regs,
            &mut self.friction.lock_out,
        );
    }

    /// The normal forces N of the friction joints for the q̈ just solved.
    pub(crate) fn eval_normals(&mut self, c: &CompiledSystem) {
        let Some(fr) = &c.friction else { return };
        let q = c.slots.accelerations();
        self.inputs[q].copy_from_slice(&self.qdd);
        fr.normals.eval(
            &self.inputs,
            &mut self.friction.normals_regs,
            &mut self.friction.normal_out,
        );
    }

    /// Writes the friction joints' sliding directions and normal magnitudes into
    /// the program inputs.
    pub(crate) fn load_friction_slots(&mut self, c: &CompiledSystem) {
        let f = &self.friction;
        for j in 0..f.len() {
            self.inputs[c.slots.direction(j)] = match f.modes[j] {
                Mode::Slide(s) => s as f64 * f.sigma[j],
                Mode::Stick => 0.0,
            };
            self.inputs[c.slots.normal(j)] = f.normal[j];
        }
    }

    /// Updates N (and σ) of every joint from the last evaluation of the normal
    /// forces; the joint whose value was still changing, if any.
    pub(crate) fn settle_normals(&mut self, c: &CompiledSystem) -> Option<usize> {
        let Some(fr) = &c.friction else { return None };
        let f = &mut self.friction;
        let mut unsettled = None;
        for j in 0..f.len() {
            let nval = f.normal_out[j];
            if fr.resultant[j] {
                let new = nval.abs();
                if (new - f.normal[j]).abs() > 1e-12 * (1.0 + new.abs()) {
                    unsettled = Some(j);
                }
                f.normal[j] = new;
            } else {
                f.normal[j] = nval;
                if matches!(f.modes[j], Mode::Slide(_)) && nval * f.sigma[j] < 0.0 {
                    f.sigma[j] = -f.sigma[j];
                    unsettled = Some(j);
                }
            }
        }
        unsettled
    }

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
