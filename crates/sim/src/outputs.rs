//! What a run reports along the trajectory besides the state: the energies, the
//! power of the nonconservative forces (W_nc is its integral), the joint
//! reactions, the bodies' positions (for drawings) and the arguments of the
//! sign(…) and abs(…) terms (to name the one that chatters when a run stalls).

use crate::bind::Binder;
use crate::error::SetupError;
use crate::program::Program;
use mech::{Derivation, Model};
use sym::Id;

/// The compiled outputs.
pub(crate) struct Outputs {
    /// T, V (T from the sweeps instead when `tree_only`).
    pub energy: Program,
    /// The power of the nonconservative forces (it may read q̈).
    pub power: Program,
    /// Per joint its reaction's components.
    pub reactions: Program,
    /// The normal force of each rolling contact that has one (`N_<name>`).
    pub normals: Program,
    /// Those contacts' names.
    pub rolling: Vec<String>,
    /// x, y, z of every body's mass centre.
    pub positions: Program,
    /// The arguments of the sign(…) and abs(…) terms of M and f.
    pub switches: Program,
    /// Those terms, as text.
    pub switch_labels: Vec<String>,
    /// Joint names (one reaction each).
    pub joints: Vec<String>,
    /// Components of each reaction: 2 (x, y) in a planar model, 3 otherwise.
    pub reaction_components: usize,
    /// The child body of each joint (for reactions from the sweeps).
    pub joint_children: Vec<usize>,
    /// Compiled from [`mech::derive_energies`]: T and the reactions come from the
    /// recursive sweeps.
    pub tree_only: bool,
}

/// One thread's registers for the outputs.
pub(crate) struct OutputScratch {
    pub energy: Vec<f64>,
    pub power: Vec<f64>,
    pub reactions: Vec<f64>,
    pub normals: Vec<f64>,
    pub positions: Vec<f64>,
    pub switches: Vec<f64>,
    /// The force through each body's joint (reactions from the sweeps).
    pub body_forces: Vec<[f64; 3]>,
}

impl Outputs {
    /// Compiles the outputs of `d`; `mf` are M's and f's expressions (whose
    /// switches are watched) and `power` the nonconservative power.
    pub fn compile(
        model: &mut Model,
        d: &Derivation,
        binder: &Binder,
        power: Id,
        tree_only: bool,
        mf: &[Id],
    ) -> Result<Outputs, SetupError> {
        let power = binder.compile(
            model,
            "the power of nonconservative forces",
            vec![power],
            vec![],
        )?;
        let energy = binder.compile(
            model,
            "the energies",
            vec![d.kinetic_energy, d.potential_energy],
            vec![],
        )?;
        // (x, y) per joint in a planar model, (x, y, z) otherwise
        let reaction_components = if model.is_planar() { 2 } else { 3 };
        let reactions = binder.compile(
            model,
            "the joint reactions",
            d.reactions
                .iter()
                .flat_map(|r| r.force[..reaction_components].to_vec())
                .collect(),
            vec![],
        )?;
        let normals = binder.compile(
            model,
            "the rolling contacts' normal forces",
            d.normals.iter().map(|n| n.force).collect(),
            vec![],
        )?;
        let rolling = d
            .normals
            .iter()
            .map(|n| model.rolling[n.rolling].name.clone())
            .collect();
        let placements: Vec<Id> = model.bodies.iter().flat_map(|b| b.position).collect();
        let positions = binder.compile(model, "the body positions", placements, vec![])?;
        let switch_nodes = discontinuities(&model.cx, mf);
        let switch_labels = switch_nodes
            .iter()
            .map(|&(node, _)| model.cx.to_plain(node))
            .collect();
        let switches = binder.compile(
            model,
            "the discontinuous terms",
            switch_nodes.iter().map(|&(_, arg)| arg).collect(),
            vec![],
        )?;
        Ok(Outputs {
            energy,
            power,
            reactions,
            normals,
            rolling,
            positions,
            switches,
            switch_labels,
            joints: d
                .reactions
                .iter()
                .map(|r| model.joints[r.joint].name.clone())
                .collect(),
            reaction_components,
            joint_children: model.joints.iter().map(|j| j.child).collect(),
            tree_only,
        })
    }

    /// Registers for one thread.
    pub fn scratch(&self) -> OutputScratch {
        OutputScratch {
            energy: self.energy.registers(),
            power: self.power.registers(),
            reactions: self.reactions.registers(),
            normals: self.normals.registers(),
            positions: self.positions.registers(),
            switches: self.switches.registers(),
            body_forces: vec![[0.0; 3]; self.body_count()],
        }
    }

    /// Number of bodies (three position values each).
    pub fn body_count(&self) -> usize {
        self.positions.output_count() / 3
    }
}

/// The sign(…) and abs(…) nodes of `exprs` with their arguments, each once, in a
/// deterministic order.
fn discontinuities(cx: &sym::Context, exprs: &[Id]) -> Vec<(Id, Id)> {
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    let mut stack: Vec<Id> = exprs.iter().rev().copied().collect();
    while let Some(e) = stack.pop() {
        if !seen.insert(e) {
            continue;
        }
        if let sym::Node::Fun(sym::Func::Sign | sym::Func::Abs, arg) = cx.node(e) {
            out.push((e, *arg));
        }
        stack.extend(cx.children(e).iter().rev());
    }
    out
}
