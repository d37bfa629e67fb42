//! What one thread's evaluations of a [`CompiledSystem`] write: the program
//! inputs and registers, the factorizations' scratch, q̈, λ, the friction modes,
//! the counters (Pinocchio's `Data`). A run owns one; a sweep has one per thread
//! and run over a single shared compiled system.

use crate::canonical::CanonicalScratch;
use crate::compiled::CompiledSystem;
use crate::constraints::ConstraintScratch;
use crate::contacts::ContactState;
use crate::dynamics::augmented::{self, AugmentedScratch, Extra, Locks};
use crate::dynamics::dense::DenseScratch;
use crate::dynamics::recursive::SweepScratch;
use crate::dynamics::Dynamics;
use crate::error::{SetupError, SimError};
use crate::friction::{FrictionState, Mode};
use crate::linalg::Singular;
use crate::outputs::OutputScratch;
use crate::slots::Slots;

/// One thread's numbers for a compiled system.
pub struct Workspace {
    /// The program inputs, laid out by [`Slots`].
    pub(crate) inputs: Vec<f64>,
    dense: Option<DenseScratch>,
    sweeps: Option<SweepScratch>,
    augmented: AugmentedScratch,
    pub(crate) constraints: Option<ConstraintScratch>,
    pub(crate) friction: FrictionState,
    pub(crate) contacts: Option<ContactState>,
    /// The closed contacts' forces as the augmented solve gives them.
    contact_out: Vec<f64>,
    pub(crate) mode_scratch: Option<crate::complementarity::Scratch>,
    outputs: OutputScratch,
    canonical: Option<CanonicalScratch>,
    /// Does a run write the momenta p_<q> (CSV columns on request)?
    pub(crate) momentum_columns: bool,
    /// q̈ of the last evaluation.
    pub(crate) qdd: Vec<f64>,
    /// The run's initial state (q, q̇), consistent with the constraints.
    pub(crate) initial: Vec<f64>,
    /// Right-hand-side evaluations so far.
    pub(crate) evaluations: u64,
}

impl Workspace {
    /// A workspace for a run of `c` with `assignments`: values of the free
    /// parameters and initial values of coordinates or rates (`theta`,
    /// `theta_dot`), each in its declared unit. The initial state is made
    /// consistent with the constraints; the run's values are held to the model's
    /// value rules.
    pub fn new(c: &CompiledSystem, assignments: &[(String, f64)]) -> Result<Workspace, SetupError> {
        let slots = c.slots;
        let mut inputs = vec![0.0; slots.len()];
        let mut given_state = Vec::new();
        let free = &c.names;
        for (p, default) in free.free_defaults.iter().enumerate() {
            inputs[slots.parameter(p)] = *default;
        }
        for (name, v) in assignments {
            if !v.is_finite() {
                return Err(SetupError::NotFinite {
                    what: format!("the value given for `{name}` ({v})"),
                });
            }
            if let Some(p) = free.free.iter().position(|f| f == name) {
                inputs[slots.parameter(p)] = v * free.free_to_si[p];
            } else if let Some(i) = c.prologue.state_names().iter().position(|s| s == name) {
                given_state.push((i, v * free.coordinate_to_si[i % slots.coordinates]));
            } else if free.parameters.contains(name) {
                return Err(SetupError::UnknownName {
                    name: name.clone(),
                    what: "a free parameter",
                    hint: "; it was folded into the compiled system: compile with it free to vary it per run".into(),
                });
            } else {
                let mut known = free.free.clone();
                known.extend(c.prologue.state_names().iter().cloned());
                return Err(crate::bind::unknown(
                    name,
                    "a parameter, coordinate or rate",
                    &known,
                ));
            }
        }
        for (p, name) in free.free.iter().enumerate() {
            if inputs[slots.parameter(p)].is_nan() {
                return Err(SetupError::MissingValue { name: name.clone() });
            }
        }
        let start = c.prologue.start(&inputs)?;
        let mut initial = start.initial;
        let mut given = c.prologue.given.clone();
        for (i, v) in given_state {
            initial[i] = v;
            given[i] = true;
        }
        let n = slots.coordinates;
        let mut w = Workspace {
            dense: c.dynamics.dense().map(|d| {
                let mut s = d.scratch();
                d.prime(&mut s, &inputs);
                s
            }),
            sweeps: match &c.dynamics {
                Dynamics::Recursive { sweeps, .. } => Some(sweeps.scratch()),
                Dynamics::Dense(_) => None,
            },
            augmented: AugmentedScratch::new(n, slots.multipliers, slots.frictions, slots.contacts),
            constraints: c.constraints.as_ref().map(|s| s.scratch()),
            friction: c
                .friction
                .as_ref()
                .map_or_else(FrictionState::none, |f| f.state(&start.capacities)),
            contacts: c.contacts.as_ref().map(|k| k.state(slots.multipliers)),
            contact_out: vec![0.0; 2 * slots.contacts],
            mode_scratch: c
                .contacts
                .as_ref()
                .map(|k| crate::complementarity::Scratch::new(n, slots.multipliers, k.len())),
            outputs: c.outputs.scratch(),
            canonical: c.canonical.as_ref().map(|k| k.scratch()),
            momentum_columns: false,
            qdd: vec![0.0; n],
            initial: Vec::new(),
            evaluations: 0,
            inputs,
        };
        if let (Some(set), Some(cs)) = (&c.constraints, &mut w.constraints) {
            if !c.unconstrained_start {
                crate::constraints::make_consistent(set, cs, &mut w.inputs, &given, &mut initial)?;
            }
        }
        w.initial = initial;
        w.starts_clear(c)?;
        Ok(w)
    }

    /// Has the system Hamilton's form (no constraints, no friction, dense
    /// equations)?
    pub fn has_canonical(&self) -> bool {
        self.canonical.is_some()
    }

    /// p = ∂L/∂q̇ at (t, y = (q, q̇, …)); false without Hamilton's form.
    pub fn momenta(&mut self, c: &CompiledSystem, t: f64, y: &[f64], p: &mut [f64]) -> bool {
        let (Some(k), Some(s)) = (&c.canonical, &mut self.canonical) else {
            return false;
        };
        self.inputs[Slots::TIME] = t;
        self.inputs[c.slots.state()].copy_from_slice(&y[..2 * c.n()]);
        k.momenta(s, &self.inputs, p);
        true
    }

    /// q̇ = M⁻¹ (p − b), ṗ = ∂L/∂q + Q and the nonconservative power at
    /// (t, q, p).
    pub fn canonical_rates(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        q: &[f64],
        p: &[f64],
        qd: &mut [f64],
        pdot: &mut [f64],
    ) -> Result<f64, SimError> {
        let singular = |qd: &[f64]| {
            let mut y = q.to_vec();
            y.extend_from_slice(qd);
            SimError::SingularMassMatrix {
                t,
                state: describe_state(c, &y),
            }
        };
        let (Some(k), Some(s)) = (&c.canonical, &mut self.canonical) else {
            return Err(singular(qd));
        };
        self.evaluations += 1;
        self.inputs[Slots::TIME] = t;
        for (i, &x) in q.iter().enumerate() {
            self.inputs[c.slots.q(i)] = x;
        }
        let power = k.rates(s, &mut self.inputs, p, qd, pdot);
        match power {
            Some(w) if w.is_finite() && pdot.iter().chain(qd.iter()).all(|x| x.is_finite()) => {
                Ok(w)
            }
            _ => Err(singular(qd)),
        }
    }

    /// Refuses a run whose initial state has a contact penetrated.
    fn starts_clear(&mut self, c: &CompiledSystem) -> Result<(), SetupError> {
        let (Some(cc), Some(cs)) = (&c.contacts, &mut self.contacts) else {
            return Ok(());
        };
        let n = c.n();
        self.inputs[Slots::TIME] = 0.0;
        self.inputs[c.slots.state()].copy_from_slice(&self.initial[..2 * n]);
        cc.eval(cs, &self.inputs);
        let scale = self.initial[..n].iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for k in 0..cc.len() {
            let g = cs.gap(k);
            if g.is_nan() || g < -mech::contacts::PENETRATION * scale {
                return Err(SetupError::Contact {
                    name: cc.names[k].clone(),
                    origin: cc.origins[k],
                    problem: format!(
                        "it starts penetrated: its gap is {g} at the initial state ({})",
                        describe_state(c, &self.initial)
                    ),
                });
            }
        }
        Ok(())
    }

    /// M (n², rows first) and f at (t, y), as the dense program gives them (for
    /// the contacts' mode problems; the system has dense equations whenever it
    /// has contacts).
    pub(crate) fn mass_and_forcing(&mut self, c: &CompiledSystem, t: f64, y: &[f64]) -> Vec<f64> {
        let n = c.n();
        self.load_state(c, t, y);
        match (c.dynamics.dense(), &mut self.dense) {
            (Some(dense), Some(ds)) => {
                dense.evaluate(ds, &self.inputs);
                ds.mf[..n * n + n].to_vec()
            }
            _ => vec![f64::NAN; n * n + n],
        }
    }

    /// Evaluates the contacts at the state loaded in the program inputs.
    pub(crate) fn eval_contacts(&mut self, c: &CompiledSystem) {
        if let (Some(cc), Some(cs)) = (&c.contacts, &mut self.contacts) {
            cc.eval(cs, &self.inputs);
        }
    }

    /// The run's initial state (q, q̇).
    pub fn initial(&self) -> &[f64] {
        &self.initial
    }

    /// q̈ of the last evaluation.
    pub fn qdd(&self) -> &[f64] {
        &self.qdd
    }

    /// Right-hand-side evaluations so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// Writes t and the state (q, q̇) into the program inputs.
    pub(crate) fn load_state(&mut self, c: &CompiledSystem, t: f64, y: &[f64]) {
        self.inputs[Slots::TIME] = t;
        self.inputs[c.slots.state()].copy_from_slice(&y[..2 * c.n()]);
    }

    /// J, φ̈_rel(q̈ = 0) and ω_rel of every friction joint at the loaded state.
    pub(crate) fn eval_locks(&mut self, c: &CompiledSystem) {
        if let Some(fr) = &c.friction {
            fr.eval_locks(&mut self.friction, &mut self.inputs, &c.slots);
        }
    }

    /// The normal forces of the friction joints for the q̈ just solved, and
    /// whether they settled (the joint still changing, if not).
    fn settle_normals(&mut self, c: &CompiledSystem) -> Option<usize> {
        let fr = c.friction.as_ref()?;
        fr.eval_normals(&mut self.friction, &mut self.inputs, &c.slots, &self.qdd);
        fr.settle(&mut self.friction)
    }

    /// The error for a singular or indefinite M at (t, y).
    fn singular(&self, c: &CompiledSystem, t: f64, y: &[f64], negative: bool) -> SimError {
        let state = describe_state(c, y);
        if negative {
            SimError::NotPositiveDefinite { t, state }
        } else {
            SimError::SingularMassMatrix { t, state }
        }
    }

    /// Solves for q̈ (and the holding efforts of stuck joints, and λ) at (t, y)
    /// with the current modes and sign assumptions.
    fn solve_accelerations(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
    ) -> Result<(), SimError> {
        let n = c.n();
        if let (Dynamics::Recursive { sweeps, .. }, Some(s)) = (&c.dynamics, &mut self.sweeps) {
            self.inputs[Slots::TIME] = t;
            self.inputs[c.slots.state()].copy_from_slice(&y[..2 * n]);
            return sweeps
                .accelerations(s, &self.inputs, &mut self.qdd)
                .map_err(|e| self.singular(c, t, y, e.negative));
        }
        let (Some(dense), Some(ds)) = (c.dynamics.dense(), &mut self.dense) else {
            unreachable!("a system without sweeps has dense equations")
        };
        let k = self.friction.len();
        if k == 0 {
            dense.evaluate_state(ds, &mut self.inputs, t, y);
        } else {
            if let Some(fr) = &c.friction {
                fr.load_slots(&self.friction, &mut self.inputs, &c.slots);
            }
            let ds = self.dense.as_mut().unwrap_or_else(|| unreachable!());
            dense.evaluate(ds, &self.inputs);
        }
        let stuck = self.friction.modes.contains(&Mode::Stick);
        let touching = self.contacts.as_ref().is_some_and(|k| k.any_closed());
        if !stuck && self.constraints.is_none() && !touching {
            if let Some(ks) = &mut self.contacts {
                // every contact open: no contact force, for the reactions to read
                ks.force.iter_mut().for_each(|f| *f = (0.0, 0.0));
                let slots = c.slots.contact_force(0)..c.slots.contact_force(ks.len());
                self.inputs[slots].iter_mut().for_each(|v| *v = 0.0);
            }
            let ds = self.dense.as_mut().unwrap_or_else(|| unreachable!());
            return dense
                .solve(ds, &mut self.qdd, k > 0)
                .map_err(|e| self.singular(c, t, y, e.negative));
        }
        if stuck {
            self.eval_locks(c);
        }
        if let (Some(set), Some(cs)) = (&c.constraints, &mut self.constraints) {
            self.inputs[Slots::TIME] = t;
            self.inputs[c.slots.state()].copy_from_slice(&y[..2 * n]);
            set.eval(cs, &self.inputs);
        }
        let mut rows = 0;
        if let (true, Some(cc), Some(ks)) = (touching, &c.contacts, &mut self.contacts) {
            self.inputs[Slots::TIME] = t;
            self.inputs[c.slots.state()].copy_from_slice(&y[..2 * n]);
            cc.eval(ks, &self.inputs);
            rows = ks.load_rows();
        }
        let empty: &[f64] = &[];
        let (erows, ecols, erest) = match &self.contacts {
            Some(ks) => (&ks.rows[..], &ks.cols[..], &ks.rest[..]),
            None => (empty, empty, empty),
        };
        let extra = Extra {
            rows: erows,
            cols: ecols,
            rest: erest,
            count: rows,
            out: &mut self.contact_out,
        };
        let ds = self.dense.as_ref().unwrap_or_else(|| unreachable!());
        let locks = Locks {
            lock_out: &self.friction.lock_out,
            modes: &self.friction.modes,
        };
        let solved = augmented::solve(
            &mut self.augmented,
            n,
            &ds.mf,
            self.constraints.as_mut(),
            &locks,
            extra,
            &mut self.qdd,
            &mut self.friction.holding,
        );
        solved.map_err(|_: Singular| self.singular(c, t, y, false))?;
        if let Some(cs) = &self.constraints {
            // the normal forces, reactions and power that involve them read λ here
            self.inputs[c.slots.multipliers()].copy_from_slice(&cs.lambda);
        }
        if let Some(ks) = &mut self.contacts {
            ks.take_forces(&self.contact_out, rows);
            for (k, &(ln, lt)) in ks.force.iter().enumerate() {
                self.inputs[c.slots.contact_force(k)] = ln;
                self.inputs[c.slots.contact_friction(k)] = lt;
            }
        }
        Ok(())
    }

    /// Solves the dynamics at (t, y): q̈ consistent with the friction modes (the
    /// sign of N for the lecture's model, |R| for the journal bearing).
    pub fn accelerations(&mut self, c: &CompiledSystem, t: f64, y: &[f64]) -> Result<(), SimError> {
        self.evaluations += 1;
        if self.friction.len() == 0 {
            return self.solve_accelerations(c, t, y);
        }
        self.load_state(c, t, y);
        // the joint whose normal force (or its sign) was still changing
        let mut unsettled = 0;
        for _ in 0..60 {
            self.solve_accelerations(c, t, y)?;
            match self.settle_normals(c) {
                None => return Ok(()),
                Some(j) => unsettled = j,
            }
        }
        let joint = c
            .friction
            .as_ref()
            .map_or_else(String::new, |f| f.joints[unsettled].clone());
        Err(SimError::InconsistentFriction { joint, t })
    }

    /// The ODE right-hand side: y = [q, q̇, W_nc], ẏ = [q̇, q̈, P_nc].
    pub fn rhs(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
        dy: &mut [f64],
    ) -> Result<(), SimError> {
        let n = c.n();
        self.accelerations(c, t, y)?;
        dy[..n].copy_from_slice(&y[n..2 * n]);
        dy[n..2 * n].copy_from_slice(&self.qdd);
        dy[2 * n] = self.power(c);
        if let Some(cs) = &self.constraints {
            dy[2 * n] += cs.power(&y[n..2 * n]);
        }
        if let Some(ks) = &self.contacts {
            dy[2 * n] += ks.power(&y[n..2 * n]);
        }
        if let Some(bad) = dy.iter().position(|v| !v.is_finite()) {
            let what = if bad < n {
                format!("the rate of `{}`", c.names.coordinates[bad])
            } else if bad < 2 * n {
                format!("the acceleration of `{}`", c.names.coordinates[bad - n])
            } else {
                "the power of the nonconservative forces".to_string()
            };
            return Err(SimError::NotFinite {
                what,
                t,
                state: describe_state(c, y),
            });
        }
        Ok(())
    }

    /// The power of the nonconservative forces at the state and q̈ just solved:
    /// the dense program's second stage where it has one, else its own program.
    fn power(&mut self, c: &CompiledSystem) -> f64 {
        if let (Dynamics::Dense(dense), Some(ds)) = (&c.dynamics, &mut self.dense) {
            if dense.power_in_main {
                return dense.power(ds);
            }
        }
        let mut p = [0.0];
        if self.friction.len() > 0 {
            self.inputs[c.slots.accelerations()].copy_from_slice(&self.qdd);
        }
        c.outputs
            .power
            .eval(&self.inputs, &mut self.outputs.power, &mut p);
        p[0]
    }

    /// T and V at (t, y).
    pub fn energies(&mut self, c: &CompiledSystem, t: f64, y: &[f64]) -> (f64, f64) {
        self.load_state(c, t, y);
        let mut out = [0.0; 2];
        c.outputs
            .energy
            .eval(&self.inputs, &mut self.outputs.energy, &mut out);
        if c.outputs.tree_only {
            if let (Dynamics::Recursive { sweeps, .. }, Some(s)) = (&c.dynamics, &mut self.sweeps) {
                out[0] = sweeps
                    .kinetic_energy(s, &self.inputs, &mut self.qdd)
                    .unwrap_or(f64::NAN);
            }
        }
        (out[0], out[1])
    }

    /// Joint reactions (`reaction_components` per joint) for the last solved q̈
    /// at (t, y).
    pub fn reaction_forces(&mut self, c: &CompiledSystem, t: f64, y: &[f64], out: &mut [f64]) {
        self.load_state(c, t, y);
        if c.outputs.tree_only {
            let comps = c.outputs.reaction_components;
            if let (Dynamics::Recursive { sweeps, .. }, Some(s)) = (&c.dynamics, &mut self.sweeps) {
                let forces = &mut self.outputs.body_forces;
                let ok = sweeps
                    .joint_forces(s, &self.inputs, &mut self.qdd, forces)
                    .is_ok();
                for (j, &body) in c.outputs.joint_children.iter().enumerate() {
                    let f = if ok { forces[body] } else { [f64::NAN; 3] };
                    out[j * comps..(j + 1) * comps].copy_from_slice(&f[..comps]);
                }
            }
            return;
        }
        self.inputs[c.slots.accelerations()].copy_from_slice(&self.qdd);
        c.outputs
            .reactions
            .eval(&self.inputs, &mut self.outputs.reactions, out);
    }

    /// The rolling contacts' normal forces for the last solved q̈ at (t, y).
    pub fn normal_forces(&mut self, c: &CompiledSystem, t: f64, y: &[f64], out: &mut [f64]) {
        self.load_state(c, t, y);
        self.inputs[c.slots.accelerations()].copy_from_slice(&self.qdd);
        c.outputs
            .normals
            .eval(&self.inputs, &mut self.outputs.normals, out);
    }

    /// x, y and z of every body's mass centre at configuration `q`, time `t`.
    pub fn body_positions(&mut self, c: &CompiledSystem, t: f64, q: &[f64], out: &mut [f64]) {
        let n = c.n();
        self.inputs[Slots::TIME] = t;
        self.inputs[1..1 + n].copy_from_slice(&q[..n]);
        c.outputs
            .positions
            .eval(&self.inputs, &mut self.outputs.positions, out);
    }

    /// M at configuration `q` and time `t` (row-major into `out`, n² values),
    /// with every friction joint sliding forward; `false` when the system has no
    /// dense equations (a tree simulated without the Lagrange derivation).
    pub fn mass_matrix(&mut self, c: &CompiledSystem, t: f64, q: &[f64], out: &mut [f64]) -> bool {
        let n = c.n();
        let (Some(dense), Some(ds)) = (c.dynamics.dense(), &mut self.dense) else {
            return false;
        };
        let keep = c.slots.parameters().start;
        self.inputs[..keep].iter_mut().for_each(|v| *v = 0.0);
        self.inputs[Slots::TIME] = t;
        self.inputs[1..1 + n].copy_from_slice(&q[..n]);
        for j in 0..c.slots.frictions {
            self.inputs[c.slots.direction(j)] = 1.0;
        }
        dense.mass_matrix(ds, &self.inputs, out);
        true
    }

    /// λ of the last evaluation and the residuals at (t, y), per constraint:
    /// `out` gets λ₁, g₁, λ₂, g₂, …
    pub fn constraint_values(&mut self, c: &CompiledSystem, t: f64, y: &[f64], out: &mut Vec<f64>) {
        if let (Some(set), Some(cs)) = (&c.constraints, &mut self.constraints) {
            self.inputs[Slots::TIME] = t;
            self.inputs[c.slots.state()].copy_from_slice(&y[..2 * c.n()]);
            set.eval(cs, &self.inputs);
            for k in 0..cs.len() {
                out.push(cs.lambda[k]);
                out.push(cs.residual(k));
            }
        }
    }

    /// Projects (t, y) back onto the constraints when it has drifted; returns
    /// whether it moved the state.
    pub fn project(&mut self, c: &CompiledSystem, t: f64, y: &mut [f64]) -> bool {
        if self.contacts.as_ref().is_some_and(|k| k.any_closed()) {
            return self.project_contacts(c, t, y);
        }
        match (&c.constraints, &mut self.constraints) {
            (Some(set), Some(cs)) => crate::constraints::project(set, cs, &mut self.inputs, t, y),
            _ => false,
        }
    }

    /// The signs (−1, 0, 1) of the arguments of the sign(…) and abs(…) terms at (t, y).
    pub fn switch_signs(&mut self, c: &CompiledSystem, t: f64, y: &[f64], out: &mut [f64]) {
        self.load_state(c, t, y);
        c.outputs
            .switches
            .eval(&self.inputs, &mut self.outputs.switches, out);
        for v in out.iter_mut() {
            *v = sym::sign(*v);
        }
    }
}

/// The state as `name = value` pairs, for error messages.
pub(crate) fn describe_state(c: &CompiledSystem, y: &[f64]) -> String {
    let n = c.n();
    let names = &c.names.coordinates;
    let mut parts = Vec::with_capacity(2 * n);
    for (q, v) in names.iter().zip(&y[..n]) {
        parts.push(format!("{q} = {v}"));
    }
    for (q, v) in names.iter().zip(&y[n..2 * n]) {
        parts.push(format!("{q}_dot = {v}"));
    }
    parts.join(", ")
}
