//! A system ready to run: a shared [`CompiledSystem`] and the [`Workspace`] of
//! this run. What the simulator, the analyses and the clients call.

use crate::backend::MachineCode;
use crate::bind::Settings;
use crate::compiled::CompiledSystem;
use crate::dynamics::{Dynamics, RhsKind};
use crate::error::{SetupError, SimError};
use crate::friction::Mode;
use crate::program::Program;
use crate::workspace::{describe_state, Workspace};
use mech::{Derivation, Model};
use std::sync::Arc;

/// A compiled system with one run's workspace.
///
/// ```
/// let text = model::generate::chain(2);
/// let mut f = model::read_model("chain2.lag", &text).unwrap();
/// let d = mech::derive(&mut f.model).unwrap();
/// let mut sys = sim::System::compile(&mut f.model, &d, &Default::default()).unwrap();
/// let mut y = sys.initial().to_vec();
/// y.push(0.0);
/// sys.accelerations(0.0, &y).unwrap();
/// assert!(sys.qdd().iter().all(|a| a.is_finite()));
/// // another run of the same compiled system, from another start
/// let other = sim::System::from_compiled(sys.compiled().clone(), &[("theta1".into(), 0.2)]).unwrap();
/// assert_eq!(other.initial()[1], 0.2);
/// ```
pub struct System {
    compiled: Arc<CompiledSystem>,
    work: Workspace,
}

impl System {
    /// Compiles `d` (derived from `model`) with the given run-time settings.
    pub fn compile(
        model: &mut Model,
        d: &Derivation,
        settings: &Settings,
    ) -> Result<System, SetupError> {
        let compiled = CompiledSystem::compile(model, d, settings, false)?;
        System::from_compiled(Arc::new(compiled), &[])
    }

    /// Compiles a tree-structured model for the recursive right-hand side from
    /// `d` = [`mech::derive_energies`] of it, with no Lagrange equations: what a
    /// long chain is simulated with (its dense equations take minutes to derive).
    /// T, q̈ and the reactions come from the recursive sweeps, V and the work of
    /// the nonconservative forces from `d`. An error where the model is no tree.
    ///
    /// ```
    /// let text = model::generate::chain(30);
    /// let mut f = model::read_model("chain30.lag", &text).unwrap();
    /// let d = mech::derive_energies(&mut f.model).unwrap();
    /// let mut sys = sim::System::compile_tree(&mut f.model, &d, &Default::default()).unwrap();
    /// assert_eq!(sys.rhs_kind(), sim::RhsKind::Recursive);
    /// let mut y = sys.initial().to_vec();
    /// y.push(0.0);
    /// sys.accelerations(0.0, &y).unwrap();
    /// assert!(sys.qdd().iter().all(|a| a.is_finite()));
    /// ```
    pub fn compile_tree(
        model: &mut Model,
        d: &Derivation,
        settings: &Settings,
    ) -> Result<System, SetupError> {
        let settings = Settings {
            rhs: crate::dynamics::RhsChoice::Recursive,
            ..settings.clone()
        };
        let compiled = CompiledSystem::compile(model, d, &settings, true)?;
        System::from_compiled(Arc::new(compiled), &[])
    }

    /// A run of an already compiled system, with `assignments` (free parameters,
    /// initial coordinates or rates, in their declared units).
    pub fn from_compiled(
        compiled: Arc<CompiledSystem>,
        assignments: &[(String, f64)],
    ) -> Result<System, SetupError> {
        let work = Workspace::new(&compiled, assignments)?;
        Ok(System { compiled, work })
    }

    /// The compiled system (shared with other runs).
    pub fn compiled(&self) -> &Arc<CompiledSystem> {
        &self.compiled
    }

    /// The compiled system and this run's workspace, to evaluate directly.
    pub fn parts(&mut self) -> (&CompiledSystem, &mut Workspace) {
        (&self.compiled, &mut self.work)
    }

    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.compiled.n()
    }

    /// Coordinate names.
    pub fn coordinates(&self) -> &[String] {
        self.compiled.coordinates()
    }

    /// Joint names (one reaction each).
    pub fn joints(&self) -> &[String] {
        &self.compiled.outputs.joints
    }

    /// The rolling contacts with a normal force (one `N_<name>` each).
    pub fn rolling_contacts(&self) -> &[String] {
        &self.compiled.outputs.rolling
    }

    /// Components of each reaction: 2 (x, y) in a planar model, 3 otherwise.
    pub fn reaction_components(&self) -> usize {
        self.compiled.outputs.reaction_components
    }

    /// The friction joints' names.
    pub fn friction_joints(&self) -> &[String] {
        self.compiled
            .friction
            .as_ref()
            .map_or(&[], |f| f.joints.as_slice())
    }

    /// The contacts' names, in the order of their CSV columns.
    pub fn contact_names(&self) -> &[String] {
        self.compiled
            .contacts
            .as_ref()
            .map_or(&[], |c| c.names.as_slice())
    }

    /// Does contact `k` have friction (its tangential force and impulse have
    /// columns too)?
    pub fn contact_has_friction(&self, k: usize) -> bool {
        self.compiled
            .contacts
            .as_ref()
            .is_some_and(|c| c.frictional(k))
    }

    /// The mode of contact `k` now.
    pub fn contact_mode(&self, k: usize) -> crate::contacts::ContactMode {
        self.work
            .contacts
            .as_ref()
            .map_or(crate::contacts::ContactMode::Open, |c| c.modes[k])
    }

    /// Contact `k`'s values for a row at (t, y) after an evaluation there: its
    /// gap, the impulses of the impact just applied (zero elsewhere), its forces.
    pub fn contact_values(&mut self, t: f64, y: &[f64], k: usize) -> [f64; 5] {
        let (c, w) = (&self.compiled, &mut self.work);
        w.load_state(c, t, y);
        w.eval_contacts(c);
        let Some(ks) = &w.contacts else {
            return [0.0; 5];
        };
        let (i, it) = ks.impulse[k];
        let (l, lt) = ks.force[k];
        [ks.gap(k), i, l, it, lt]
    }

    /// Forgets the impulses of the last impact (its row is written).
    pub fn clear_impulses(&mut self) {
        if let Some(ks) = &mut self.work.contacts {
            ks.impulse.iter_mut().for_each(|v| *v = (0.0, 0.0));
        }
    }

    /// The current mode of friction joint `j`.
    pub fn mode(&self, j: usize) -> Mode {
        self.work.friction.modes[j]
    }

    /// The run's initial state (q, q̇).
    pub fn initial(&self) -> &[f64] {
        self.work.initial()
    }

    /// q̈ of the last evaluation.
    pub fn qdd(&self) -> &[f64] {
        self.work.qdd()
    }

    /// Right-hand-side evaluations so far.
    pub fn evaluations(&self) -> u64 {
        self.work.evaluations()
    }

    /// Which right-hand side computes q̈.
    pub fn rhs_kind(&self) -> RhsKind {
        self.compiled.choice.kind
    }

    /// Why that right-hand side was chosen.
    pub fn rhs_reason(&self) -> &str {
        &self.compiled.choice.reason
    }

    /// Number of arithmetic operations of the M-and-f program (0 for a tree
    /// simulated without its dense equations).
    pub fn operation_count(&self) -> usize {
        self.compiled
            .dynamics
            .dense()
            .map_or(0, |d| d.main.operation_count())
    }

    /// Formats the state as `name = value` pairs, for error messages.
    pub fn describe_state(&self, y: &[f64]) -> String {
        describe_state(&self.compiled, y)
    }

    /// Number of bodies (for [`System::body_positions`]: three values each).
    pub fn body_count(&self) -> usize {
        self.compiled.outputs.body_count()
    }

    /// Does the system have constraints?
    pub fn is_constrained(&self) -> bool {
        self.compiled.constraints.is_some()
    }

    /// The constraints' names, in the order of their CSV columns.
    pub fn constraint_names(&self) -> Vec<String> {
        self.compiled
            .constraints
            .as_ref()
            .map_or_else(Vec::new, |c| c.names.clone())
    }

    /// The sign(…) and abs(…) terms of M and f, as text.
    pub fn switch_labels(&self) -> &[String] {
        &self.compiled.outputs.switch_labels
    }

    /// Solves the dynamics at (t, y).
    pub fn accelerations(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        self.work.accelerations(&self.compiled, t, y)
    }

    /// The ODE right-hand side: y = [q, q̇, W_nc], ẏ = [q̇, q̈, P_nc].
    pub fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError> {
        self.work.rhs(&self.compiled, t, y, dy)
    }

    /// Has the system Hamilton's form, for the methods symplectic in (q, p)
    /// (no constraints, no friction, dense equations)?
    pub fn has_canonical(&self) -> bool {
        self.work.has_canonical()
    }

    /// Makes the runs write the generalized momenta p = ∂L/∂q̇ as the last
    /// columns, `p_<q>` (SI); false, and nothing changed, without Hamilton's
    /// form (constraints or friction).
    ///
    /// ```
    /// let mut f = model::read_model("p.lag", "coordinate x = 1 rate 2\nparticle p mass 3 at (x, 0)").unwrap();
    /// let d = mech::derive(&mut f.model).unwrap();
    /// let mut sys = sim::System::compile(&mut f.model, &d, &Default::default()).unwrap();
    /// assert!(sys.write_momenta());
    /// let mut p = [0.0];
    /// assert!(sys.momenta(0.0, &[1.0, 2.0], &mut p));
    /// assert_eq!(p, [6.0]); // m ẋ
    /// ```
    pub fn write_momenta(&mut self) -> bool {
        self.work.momentum_columns = self.has_canonical();
        self.work.momentum_columns
    }

    /// Does a run write the momenta?
    pub fn writes_momenta(&self) -> bool {
        self.work.momentum_columns
    }

    /// p = ∂L/∂q̇ at (t, y = (q, q̇, …)); false without Hamilton's form.
    pub fn momenta(&mut self, t: f64, y: &[f64], p: &mut [f64]) -> bool {
        self.work.momenta(&self.compiled, t, y, p)
    }

    /// Hamilton's equations at (t, q, p): q̇ = M⁻¹ (p − b) and ṗ = ∂L/∂q + Q
    /// written into `qd` and `pdot`; the nonconservative power returned.
    pub fn canonical_rates(
        &mut self,
        t: f64,
        q: &[f64],
        p: &[f64],
        qd: &mut [f64],
        pdot: &mut [f64],
    ) -> Result<f64, SimError> {
        self.work.canonical_rates(&self.compiled, t, q, p, qd, pdot)
    }

    /// T and V at (t, y).
    pub fn energies(&mut self, t: f64, y: &[f64]) -> (f64, f64) {
        self.work.energies(&self.compiled, t, y)
    }

    /// Joint reactions for the last solved q̈ at (t, y).
    pub fn reaction_forces(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        self.work.reaction_forces(&self.compiled, t, y, out)
    }

    /// The rolling contacts' normal forces (in [`System::rolling_contacts`]'
    /// order) for the last solved q̈ at (t, y).
    pub fn normal_forces(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        self.work.normal_forces(&self.compiled, t, y, out)
    }

    /// x, y and z of every body's mass centre at configuration `q`, time `t`.
    pub fn body_positions(&mut self, t: f64, q: &[f64], out: &mut [f64]) {
        self.work.body_positions(&self.compiled, t, q, out)
    }

    /// M at configuration `q` and time `t` (row-major into `out`, n² values),
    /// with every friction joint sliding forward; `false` without dense equations.
    pub fn mass_matrix(&mut self, t: f64, q: &[f64], out: &mut [f64]) -> bool {
        self.work.mass_matrix(&self.compiled, t, q, out)
    }

    /// λ and the residual per constraint at (t, y), appended to `out`.
    pub fn constraint_values(&mut self, t: f64, y: &[f64], out: &mut Vec<f64>) {
        self.work.constraint_values(&self.compiled, t, y, out)
    }

    /// Projects (t, y) back onto the constraints; whether it moved the state.
    pub fn project(&mut self, t: f64, y: &mut [f64]) -> bool {
        self.work.project(&self.compiled, t, y)
    }

    /// The signs (−1, 0, 1) of the arguments of [`System::switch_labels`] at (t, y).
    pub fn switch_signs(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        self.work.switch_signs(&self.compiled, t, y, out)
    }

    /// ω_rel of friction joint `j` at (t, y).
    pub fn relative_rate(&mut self, t: f64, y: &[f64], j: usize) -> f64 {
        self.work.relative_rate(&self.compiled, t, y, j)
    }

    /// The effort a stuck friction joint `j` holds (moment in a pin, force in a
    /// slider) at the last evaluation; 0 while it slides.
    pub fn holding_effort(&self, j: usize) -> f64 {
        match self.work.friction.modes.get(j) {
            Some(Mode::Stick) => self.work.friction.holding[j],
            _ => 0.0,
        }
    }

    /// The normal force of friction joint `j` at the last evaluation.
    pub fn normal_force(&self, j: usize) -> f64 {
        self.work.friction.normal_out.get(j).copied().unwrap_or(0.0)
    }

    /// The compiled system, to change before it is shared: `None` once another
    /// run holds it too.
    fn compiled_mut(&mut self) -> Result<&mut CompiledSystem, String> {
        Arc::get_mut(&mut self.compiled)
            .ok_or_else(|| "the compiled system is shared with other runs; compile to machine code before sharing it".to_string())
    }

    /// Replaces the interpreter of the M-and-f program (or the recursive one's
    /// local laws) by machine code built with the system C compiler from the C
    /// text `print` gives for it (`codegen::native_source`). Returns the
    /// compiler command and how long it took; on failure the interpreter stays in
    /// use and the error says why.
    ///
    /// `interrupt`, once set (Ctrl-C), kills the compiler: the build ends with an
    /// error and leaves nothing behind.
    pub fn use_native(
        &mut self,
        print: &dyn Fn(&Program) -> String,
        interrupt: Option<&std::sync::atomic::AtomicBool>,
    ) -> Result<(String, std::time::Duration), String> {
        let c = self.compiled_mut()?;
        match &mut c.dynamics {
            Dynamics::Recursive { sweeps, .. } => sweeps.use_native(print, interrupt),
            Dynamics::Dense(dense) => {
                let (code, cc, took) =
                    MachineCode::native(dense.machine_program(), print, interrupt)?;
                dense.machine = Some(code);
                Ok((cc, took))
            }
        }
    }

    /// Like [`System::use_native`] with the JIT in place of the C compiler:
    /// machine code in milliseconds, with no compiler installed. Returns how long
    /// it took; on failure the interpreter stays in use.
    ///
    /// ```
    /// let text = model::generate::chain(2);
    /// let mut f = model::read_model("chain2.lag", &text).unwrap();
    /// let d = mech::derive(&mut f.model).unwrap();
    /// let mut a = sim::System::compile(&mut f.model, &d, &Default::default()).unwrap();
    /// let mut b = sim::System::compile(&mut f.model, &d, &Default::default()).unwrap();
    /// b.use_jit().unwrap();
    /// let mut y = a.initial().to_vec();
    /// y.push(0.0);
    /// a.accelerations(0.3, &y).unwrap();
    /// b.accelerations(0.3, &y).unwrap();
    /// // the machine code runs the solve unrolled: equal to rounding
    /// assert!(a.qdd().iter().zip(b.qdd()).all(|(x, y)| (x - y).abs() < 1e-12));
    /// ```
    pub fn use_jit(&mut self) -> Result<std::time::Duration, String> {
        let c = self.compiled_mut()?;
        match &mut c.dynamics {
            Dynamics::Recursive { sweeps, .. } => sweeps.use_jit(),
            Dynamics::Dense(dense) => {
                let (code, took) = MachineCode::jit(dense.machine_program())?;
                dense.machine = Some(code);
                Ok(took)
            }
        }
    }

    /// Is the M-and-f program (or the recursive one) running as machine code?
    pub fn is_native(&self) -> bool {
        match &self.compiled.dynamics {
            Dynamics::Recursive { sweeps, .. } => sweeps.is_native(),
            Dynamics::Dense(dense) => dense.machine.is_some(),
        }
    }

    pub(crate) fn work(&mut self) -> &mut Workspace {
        &mut self.work
    }
}
