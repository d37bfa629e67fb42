//! Coulomb friction in joints as a hybrid part of the system: each joint slides
//! forward, backward, or sticks; its guard (positive while its mode holds) is
//! s·ω_rel while sliding and μ_s e |N| − |τ| while stuck; at a root of the guard
//! it switches, found by the run's event machinery ([`crate::events`]).
//!
//! What is compiled ([`JointFriction`]) is shared; the modes, the sign
//! assumptions and the last normal forces ([`FrictionState`]) are a run's. The
//! mode logic, which solves the whole system, is in [`crate::hybrid`].

use crate::bind::Binder;
use crate::error::SetupError;
use crate::program::Program;
use crate::slots::Slots;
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

    /// Evaluates J, φ̈_rel(q̈ = 0) and ω_rel of every joint at the state loaded
    /// in `inputs` (whose accelerations it clears).
    pub fn eval_locks(&self, state: &mut FrictionState, inputs: &mut [f64], slots: &Slots) {
        inputs[slots.accelerations()]
            .iter_mut()
            .for_each(|v| *v = 0.0);
        self.locks
            .eval(inputs, &mut state.locks_regs, &mut state.lock_out);
    }

    /// The normal forces N for the accelerations `qdd` just solved.
    pub fn eval_normals(
        &self,
        state: &mut FrictionState,
        inputs: &mut [f64],
        slots: &Slots,
        qdd: &[f64],
    ) {
        inputs[slots.accelerations()].copy_from_slice(qdd);
        self.normals
            .eval(inputs, &mut state.normals_regs, &mut state.normal_out);
    }

    /// Writes the joints' sliding directions and normal magnitudes into `inputs`.
    pub fn load_slots(&self, state: &FrictionState, inputs: &mut [f64], slots: &Slots) {
        for j in 0..state.len() {
            inputs[slots.direction(j)] = match state.modes[j] {
                Mode::Slide(s) => s as f64 * state.sigma[j],
                Mode::Stick => 0.0,
            };
            inputs[slots.normal(j)] = state.normal[j];
        }
    }

    /// Updates N (and σ) of every joint from the last evaluation of the normal
    /// forces; the joint whose value was still changing, if any.
    pub fn settle(&self, state: &mut FrictionState) -> Option<usize> {
        let mut unsettled = None;
        for j in 0..state.len() {
            let nval = state.normal_out[j];
            if self.resultant[j] {
                let new = nval.abs();
                if (new - state.normal[j]).abs() > 1e-12 * (1.0 + new.abs()) {
                    unsettled = Some(j);
                }
                state.normal[j] = new;
            } else {
                state.normal[j] = nval;
                if matches!(state.modes[j], Mode::Slide(_)) && nval * state.sigma[j] < 0.0 {
                    state.sigma[j] = -state.sigma[j];
                    unsettled = Some(j);
                }
            }
        }
        unsettled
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
