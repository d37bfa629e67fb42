//! The O(N) right-hand side of a tree-structured model: the articulated-body
//! algorithm on the local laws of [`mech::TreeForm`].
//!
//! Each body's velocity V = (v_G, ω) (ground frame, at the mass centre) follows from
//! its parent's by V = X V_p + S q̇_own, and its acceleration by
//! A = X A_p + S q̈_own + c. One compiled program gives every node's local law
//! (values, rates, Jacobians and bias accelerations, functions of the node's own
//! coordinates) and the loads; three numeric sweeps then give q̈: outward for
//! positions, velocities, X, S and c; inward for the articulated inertias; outward
//! again for the accelerations. X need not be a rigid-body transform (an absolute
//! angle makes its angular block zero): the sweeps only use that the relation is
//! linear, which is what virtual power needs. Planar models run with three
//! velocity components per body, spatial ones with six.

// the sweeps index small matrices and their columns together, as the algebra does
#![allow(clippy::needless_range_loop)]

use crate::backend::MachineCode;
use crate::error::SetupError;
use crate::program::{Binding, CompileError, Program};
use mech::{Model, TreeForm};

/// Where one node's local law sits in the program's outputs.
#[derive(Clone, Debug)]
struct NodeLayout {
    parent: Option<usize>,
    /// Own coordinates (indices into q).
    own: Vec<usize>,
    relative: bool,
    /// First output of the node's block.
    base: usize,
}

/// Output offsets inside a node's block (k own coordinates).
struct Block {
    k: usize,
}

impl Block {
    const MASS: usize = 0;
    const INERTIA: usize = 1;
    fn vector(&self, which: usize) -> usize {
        // three local vectors (a, b, ω), each value/rate, bias, Jacobian (3k);
        // the turn's matrix comes after them
        10 + which * (9 + 3 * self.k)
    }
    fn matrix(&self) -> usize {
        10 + 3 * (9 + 3 * self.k)
    }
    fn len(&self) -> usize {
        self.matrix() + 9
    }
}

/// A load on a body, as program outputs.
#[derive(Clone, Copy, Debug)]
struct ForceSlots {
    node: usize,
    arm: Option<usize>,
    force: usize,
}

/// Numbers of one node at the current state.
#[derive(Clone, Copy, Debug, Default)]
struct Kinematics {
    r: [f64; 3],
    rot: [[f64; 3]; 3],
    v: [f64; 3],
    w: [f64; 3],
}

/// The compiled recursive right-hand side: what every thread shares.
pub struct Recursive {
    program: Program,
    /// The outputs that change with the state (most of a chain's are constants).
    varying: Vec<(u32, u32)>,
    native: Option<MachineCode>,
    /// The program's outputs with its constants in place (a scratch starts from it).
    constant_out: Vec<f64>,
    nodes: Vec<NodeLayout>,
    /// The body of each node (an index into the model's bodies).
    bodies: Vec<usize>,
    forces: Vec<ForceSlots>,
    moments: Vec<(usize, usize)>,
    generalized: Vec<(usize, usize)>,
    planar: bool,
    n: usize,
}

/// One thread's numbers of the sweeps.
pub struct SweepScratch {
    regs: Vec<f64>,
    out: Vec<f64>,
    kin: Vec<Kinematics>,
    tau: Vec<f64>,
    /// Per-node scratch of the sweeps, for whichever dimension runs.
    sweep3: Sweep<3>,
    sweep6: Sweep<6>,
}

/// The singular articulated inertia of a node: the mass matrix is not positive
/// definite there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NotPositiveDefinite {
    /// A pivot was negative (not merely zero).
    pub negative: bool,
}

/// The expressions of the program behind [`Recursive`], in output order.
pub fn outputs(cx: &mut sym::Context, tree: &TreeForm) -> Vec<sym::Id> {
    let mut out = Vec::new();
    for node in &tree.nodes {
        out.push(node.mass);
        out.extend(node.inertia.iter().flatten());
        for (value, rate, bias, jac) in [
            (
                node.to_joint.value,
                node.to_joint.rate,
                node.to_joint.bias,
                &node.to_joint.jacobian,
            ),
            (
                node.to_centre.value,
                node.to_centre.rate,
                node.to_centre.bias,
                &node.to_centre.jacobian,
            ),
        ] {
            out.extend(value);
            out.extend(rate);
            out.extend(bias);
            out.extend(jac.iter().flatten());
        }
        // the turn: (rate, bias, zero padding so that it has the vectors' shape)
        let z = cx.zero();
        out.extend(node.turn.rate);
        out.extend(node.turn.bias);
        out.extend([z, z, z]);
        out.extend(node.turn.jacobian.iter().flatten());
        out.extend(node.turn.matrix.iter().flatten());
    }
    for f in &tree.forces {
        if let Some(arm) = f.arm {
            out.extend(arm);
        }
        out.extend(f.force);
    }
    for m in &tree.moments {
        out.extend(m.moment);
    }
    out.extend(tree.generalized.iter().map(|&(_, g)| g));
    out
}

impl Recursive {
    /// The recursive right-hand side of `model` straight from the model, with no
    /// Lagrange derivation (the dense equations of a 100-link chain take minutes
    /// to derive; this takes milliseconds): the tree form, compiled with the
    /// model's parameter values and those of `parameters` in their place.
    ///
    /// ```
    /// let text = model::generate::chain(3);
    /// let mut f = model::read_model("chain3.lag", &text).unwrap();
    /// let rhs = sim::Recursive::from_model(&mut f.model, &[]).unwrap();
    /// let mut scratch = rhs.scratch();
    /// // at rest, hanging straight down, nothing moves
    /// let (mut inputs, mut qdd) = (vec![0.0; 9], vec![1.0; 4]);
    /// rhs.accelerations(&mut scratch, &inputs, &mut qdd).unwrap();
    /// assert!(qdd.iter().all(|a| a.abs() < 1e-12));
    /// // the cart pushed sideways by the spring: it accelerates back
    /// inputs[1] = 0.1;
    /// rhs.accelerations(&mut scratch, &inputs, &mut qdd).unwrap();
    /// assert!(qdd[0] < 0.0);
    /// ```
    pub fn from_model(
        model: &mut Model,
        parameters: &[(String, f64)],
    ) -> Result<Recursive, SetupError> {
        let tree = mech::tree_form(model).map_err(|e| SetupError::NotATree { reason: e.0 })?;
        let exprs = outputs(&mut model.cx, &tree);
        let overrides = model.parameter_overrides(parameters);
        let values = model.parameter_values(&overrides);
        let inputs = model.input_substitutions(&[]);
        let exprs: Vec<sym::Id> = exprs
            .into_iter()
            .map(|e| {
                let e = model.expand_definitions(e);
                model.cx.substitute(e, &inputs)
            })
            .collect();
        let n = model.coordinates.len();
        let mut slots = std::collections::HashMap::new();
        slots.insert(model.cx.time(), 0);
        for (i, c) in model.coordinates.iter().enumerate() {
            slots.insert(c.symbol, 1 + i);
            slots.insert(c.velocity, 1 + n + i);
        }
        let cx = &model.cx;
        let bind = |s| {
            if let Some(&slot) = slots.get(&s) {
                return Some(Binding::Input(slot));
            }
            if let Some(&v) = values.get(&s) {
                return Some(Binding::Value(v));
            }
            match cx.symbol(s).kind {
                sym::SymbolKind::Constant(c) => Some(Binding::Value(c)),
                _ => None,
            }
        };
        let program = Program::compile(cx, &exprs, &bind).map_err(|e| match e {
            CompileError::Unbound(name) => SetupError::MissingValue { name },
            other => SetupError::Compile {
                what: "the recursive right-hand side".into(),
                message: other.to_string(),
            },
        })?;
        Ok(Recursive::new(&tree, program, n))
    }

    /// The evaluator of `tree`, whose [`outputs`] `program` computes from the
    /// inputs `[t, q…, q̇…]` of `n` coordinates.
    pub fn new(tree: &TreeForm, program: Program, n: usize) -> Recursive {
        let mut base = 0;
        let nodes: Vec<NodeLayout> = tree
            .nodes
            .iter()
            .map(|node| {
                let layout = NodeLayout {
                    parent: node.parent,
                    own: node.own.clone(),
                    relative: node.turn.relative,
                    base,
                };
                base += Block { k: node.own.len() }.len();
                layout
            })
            .collect();
        let forces = tree
            .forces
            .iter()
            .map(|f| {
                let arm = f.arm.map(|_| {
                    base += 3;
                    base - 3
                });
                base += 3;
                ForceSlots {
                    node: f.node,
                    arm,
                    force: base - 3,
                }
            })
            .collect();
        let moments = tree
            .moments
            .iter()
            .map(|m| {
                base += 3;
                (m.node, base - 3)
            })
            .collect();
        let generalized = tree
            .generalized
            .iter()
            .map(|&(k, _)| {
                base += 1;
                (k, base - 1)
            })
            .collect();
        debug_assert_eq!(base, program.output_count());
        // the constant outputs, once (the inputs do not matter to them)
        let mut regs = program.registers();
        let mut constant_out = vec![0.0; program.output_count()];
        program.eval(
            &vec![0.0; program.input_count()],
            &mut regs,
            &mut constant_out,
        );
        Recursive {
            native: None,
            varying: program.varying_outputs(),
            constant_out,
            program,
            nodes,
            bodies: tree.nodes.iter().map(|node| node.body).collect(),
            forces,
            moments,
            generalized,
            planar: tree.planar,
            n,
        }
    }

    /// Scratch for one thread's evaluations.
    pub fn scratch(&self) -> SweepScratch {
        let own: Vec<usize> = self.nodes.iter().map(|l| l.own.len()).collect();
        SweepScratch {
            regs: self.program.registers(),
            out: self.constant_out.clone(),
            kin: vec![Kinematics::default(); self.nodes.len()],
            tau: vec![0.0; self.n],
            sweep3: Sweep::new(if self.planar { &own } else { &[] }),
            sweep6: Sweep::new(if self.planar { &[] } else { &own }),
        }
    }

    /// The compiled program of the local laws and loads.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// Number of bodies in the sweeps.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Runs the local laws as machine code from the system C compiler, built
    /// from the C text `print` gives for their program.
    pub fn use_native(
        &mut self,
        print: &dyn Fn(&Program) -> String,
        interrupt: Option<&std::sync::atomic::AtomicBool>,
    ) -> Result<(String, std::time::Duration), String> {
        // the constants sit in `constant_out`; machine code writes every output
        let (code, cc, took) = MachineCode::native(&self.program, print, interrupt)?;
        self.native = Some(code);
        Ok((cc, took))
    }

    /// Runs the local laws as machine code from the JIT (no C compiler needed).
    pub fn use_jit(&mut self) -> Result<std::time::Duration, String> {
        let (code, took) = MachineCode::jit(&self.program)?;
        self.native = Some(code);
        Ok(took)
    }

    /// Are the local laws running as machine code?
    pub fn is_native(&self) -> bool {
        self.native.is_some()
    }

    /// q̈ at `inputs` = `[t, q…, q̇…]`. Allocates nothing.
    pub fn accelerations(
        &self,
        s: &mut SweepScratch,
        inputs: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), NotPositiveDefinite> {
        self.evaluate(s, inputs, qdd, false)
    }

    /// The kinetic energy Σ ½ (m v·v + ω·I ω) at `inputs` (and q̈ into `qdd`).
    pub fn kinetic_energy(
        &self,
        s: &mut SweepScratch,
        inputs: &[f64],
        qdd: &mut [f64],
    ) -> Result<f64, NotPositiveDefinite> {
        self.evaluate(s, inputs, qdd, false)?;
        let mut t = 0.0;
        for (layout, k) in self.nodes.iter().zip(&s.kin) {
            let o = &s.out[layout.base..];
            let mass = o[Block::MASS];
            let inertia = mat3(o, Block::INERTIA);
            let w_body = mat_vec(&transpose(&k.rot), k.w);
            let iw = mat_vec(&inertia, w_body);
            let spin: f64 = (0..3).map(|i| w_body[i] * iw[i]).sum();
            let v2: f64 = k.v.iter().map(|v| v * v).sum();
            t += 0.5 * (mass * v2 + spin);
        }
        Ok(t)
    }

    /// The force the parent (or the ground) exerts on each body through its
    /// joint — Σ over the body's subtree of m a minus the applied forces — at
    /// `inputs`, into `out[body]` (after which `qdd` holds q̈).
    pub fn joint_forces(
        &self,
        s: &mut SweepScratch,
        inputs: &[f64],
        qdd: &mut [f64],
        out: &mut [[f64; 3]],
    ) -> Result<(), NotPositiveDefinite> {
        self.evaluate(s, inputs, qdd, true)?;
        let forces = if self.planar {
            &s.sweep3.force
        } else {
            &s.sweep6.force
        };
        for (&b, f) in self.bodies.iter().zip(forces) {
            out[b] = *f;
        }
        Ok(())
    }

    fn evaluate(
        &self,
        s: &mut SweepScratch,
        inputs: &[f64],
        qdd: &mut [f64],
        with_forces: bool,
    ) -> Result<(), NotPositiveDefinite> {
        match &self.native {
            Some(native) => native.eval_all(inputs, &mut s.out),
            None => self
                .program
                .eval_varying(inputs, &mut s.regs, &mut s.out, &self.varying),
        }
        for v in s.tau.iter_mut() {
            *v = 0.0;
        }
        for &(k, slot) in &self.generalized {
            s.tau[k] += s.out[slot];
        }
        let shared = Shared {
            out: &s.out,
            nodes: &self.nodes,
            forces: &self.forces,
            moments: &self.moments,
            tau: &s.tau,
        };
        if self.planar {
            shared.sweep(&mut s.kin, &mut s.sweep3, qdd, with_forces)
        } else {
            shared.sweep(&mut s.kin, &mut s.sweep6, qdd, with_forces)
        }
    }
}

/// What the sweeps read.
struct Shared<'a> {
    out: &'a [f64],
    nodes: &'a [NodeLayout],
    forces: &'a [ForceSlots],
    moments: &'a [(usize, usize)],
    tau: &'a [f64],
}

/// Scratch of the sweeps with D velocity components per body (3: planar, 6: spatial).
struct Sweep<const D: usize> {
    x: Vec<Transfer>,
    c: Vec<[f64; D]>,
    ia: Vec<[[f64; D]; D]>,
    pa: Vec<[f64; D]>,
    acc: Vec<[f64; D]>,
    /// S (D×k, column by column), U = I^A S, per node from `cols[i]`.
    s: Vec<[f64; D]>,
    u: Vec<[f64; D]>,
    cols: Vec<usize>,
    /// D⁻¹ = (Sᵀ U)⁻¹ (k×k) per node from `squares[i]`; u = τ − Sᵀ p^A from `cols[i]`.
    dinv: Vec<f64>,
    squares: Vec<usize>,
    rhs: Vec<f64>,
    work: Vec<f64>,
    /// Minus the applied force on each body, then the force through its joint.
    applied: Vec<[f64; 3]>,
    force: Vec<[f64; 3]>,
}

impl<const D: usize> Sweep<D> {
    fn new(own: &[usize]) -> Sweep<D> {
        let mut cols = Vec::with_capacity(own.len());
        let mut squares = Vec::with_capacity(own.len());
        let (mut nc, mut nsq, mut kmax) = (0, 0, 0);
        for &k in own {
            cols.push(nc);
            squares.push(nsq);
            nc += k;
            nsq += k * k;
            kmax = kmax.max(k);
        }
        let count = own.len();
        Sweep {
            x: vec![Transfer::default(); count],
            c: vec![[0.0; D]; count],
            ia: vec![[[0.0; D]; D]; count],
            pa: vec![[0.0; D]; count],
            acc: vec![[0.0; D]; count],
            s: vec![[0.0; D]; nc],
            u: vec![[0.0; D]; nc],
            cols,
            dinv: vec![0.0; nsq],
            squares,
            rhs: vec![0.0; nc],
            work: vec![0.0; 2 * kmax * kmax + kmax],
            applied: vec![[0.0; 3]; count],
            force: vec![[0.0; 3]; count],
        }
    }
}

/// (linear, angular) parts of a 3-D pair as D components.
fn project<const D: usize>(lin: [f64; 3], ang: [f64; 3]) -> [f64; D] {
    let mut x = [0.0; D];
    if D == 3 {
        x[0] = lin[0];
        x[1] = lin[1];
        x[2] = ang[2];
    } else {
        x[..3].copy_from_slice(&lin);
        x[3..6].copy_from_slice(&ang);
    }
    x
}

fn dot<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for j in 0..D {
        s += a[j] * b[j];
    }
    s
}

fn mat_vec_d<const D: usize>(m: &[[f64; D]; D], v: &[f64; D]) -> [f64; D] {
    let mut r = [0.0; D];
    for i in 0..D {
        r[i] = dot(&m[i], v);
    }
    r
}

/// X of a node: a = a_p + α_p × E, α = κ α_p (κ = 1 for a relative
/// orientation, 0 for an absolute one), applied without forming the matrix.
#[derive(Clone, Copy, Debug, Default)]
struct Transfer {
    e: [f64; 3],
    kappa: f64,
}

impl Transfer {
    /// X a.
    fn apply<const D: usize>(&self, a: &[f64; D]) -> [f64; D] {
        let mut r = [0.0; D];
        let e = self.e;
        if D == 3 {
            r[0] = a[0] - e[1] * a[2];
            r[1] = a[1] + e[0] * a[2];
            r[2] = self.kappa * a[2];
        } else {
            let alpha = [a[3], a[4], a[5]];
            let lin = add([a[0], a[1], a[2]], cross(alpha, e));
            r[..3].copy_from_slice(&lin);
            r[3..6].copy_from_slice(&scale(self.kappa, alpha));
        }
        r
    }

    /// Xᵀ f: the linear part unchanged, the angular one κ f_ang + E × f_lin.
    fn transpose_apply<const D: usize>(&self, f: &[f64; D]) -> [f64; D] {
        let mut r = *f;
        let e = self.e;
        if D == 3 {
            r[2] = self.kappa * f[2] + e[0] * f[1] - e[1] * f[0];
        } else {
            let m = add(
                scale(self.kappa, [f[3], f[4], f[5]]),
                cross(e, [f[0], f[1], f[2]]),
            );
            r[3..6].copy_from_slice(&m);
        }
        r
    }

    /// target += Xᵀ I X for a symmetric I, column by column: (Xᵀ I X) e_j =
    /// Xᵀ (I (X e_j)).
    fn add_congruence<const D: usize>(&self, i: &[[f64; D]; D], target: &mut [[f64; D]; D]) {
        if D == 3 {
            // X = [1 0 −E_y; 0 1 E_x; 0 0 κ]: its third column is x = (−E_y, E_x, κ)
            let x = [-self.e[1], self.e[0], self.kappa];
            let ix = [
                i[0][0] * x[0] + i[0][1] * x[1] + i[0][2] * x[2],
                i[1][0] * x[0] + i[1][1] * x[1] + i[1][2] * x[2],
                i[2][0] * x[0] + i[2][1] * x[1] + i[2][2] * x[2],
            ];
            let corner = x[0] * ix[0] + x[1] * ix[1] + x[2] * ix[2];
            target[0][0] += i[0][0];
            target[0][1] += i[0][1];
            target[1][0] += i[1][0];
            target[1][1] += i[1][1];
            target[0][2] += ix[0];
            target[1][2] += ix[1];
            target[2][0] += ix[0];
            target[2][1] += ix[1];
            target[2][2] += corner;
            return;
        }
        for col in 0..D {
            let mut unit = [0.0; D];
            unit[col] = 1.0;
            let xc = self.apply(&unit);
            let ixc = mat_vec_d(i, &xc);
            let c = self.transpose_apply(&ixc);
            for row in 0..D {
                target[row][col] += c[row];
            }
        }
    }
}

impl Shared<'_> {
    fn sweep<const D: usize>(
        &self,
        kin: &mut [Kinematics],
        sw: &mut Sweep<D>,
        qdd: &mut [f64],
        with_forces: bool,
    ) -> Result<(), NotPositiveDefinite> {
        for a in sw.applied.iter_mut() {
            *a = [0.0; 3];
        }
        self.outward(kin, sw);
        self.loads(kin, sw);
        self.inward(sw)?;
        self.accelerations(sw, qdd);
        if with_forces {
            self.joint_forces(sw);
        }
        Ok(())
    }

    /// Outward: kinematics, X, S, c, and each body's own inertia and bias force.
    fn outward<const D: usize>(&self, kin: &mut [Kinematics], sw: &mut Sweep<D>) {
        let o = self.out;
        for (i, layout) in self.nodes.iter().enumerate() {
            let k = layout.own.len();
            let block = Block { k };
            let o = &o[layout.base..layout.base + block.len()];
            let parent = layout.parent.map(|p| kin[p]).unwrap_or(Kinematics {
                rot: IDENTITY,
                ..Kinematics::default()
            });
            if D == 3 {
                planar_node(o, &block, layout.relative, &parent, &mut kin[i], sw, i);
                continue;
            }
            spatial_node(o, &block, layout, &parent, &mut kin[i], sw, i);
        }
    }

    /// The applied loads, against the bias forces.
    fn loads<const D: usize>(&self, kin: &[Kinematics], sw: &mut Sweep<D>) {
        let o = self.out;
        for f in self.forces {
            let force = vec3(o, f.force);
            let moment = match f.arm {
                Some(at) => cross(mat_vec(&kin[f.node].rot, vec3(o, at)), force),
                None => [0.0; 3],
            };
            let load: [f64; D] = project(force, moment);
            for j in 0..D {
                sw.pa[f.node][j] -= load[j];
            }
            for j in 0..3 {
                sw.applied[f.node][j] -= force[j];
            }
        }
        for &(node, at) in self.moments {
            let load: [f64; D] = project([0.0; 3], vec3(o, at));
            for j in 0..D {
                sw.pa[node][j] -= load[j];
            }
        }
    }

    /// Inward: articulated inertias.
    fn inward<const D: usize>(&self, sw: &mut Sweep<D>) -> Result<(), NotPositiveDefinite> {
        for i in (0..self.nodes.len()).rev() {
            let layout = &self.nodes[i];
            let k = layout.own.len();
            let (c0, q0) = (sw.cols[i], sw.squares[i]);
            if k == 1 {
                // one own coordinate (most joints): D is a number
                let s = sw.s[c0];
                let u = mat_vec_d(&sw.ia[i], &s);
                let d = dot(&s, &u);
                if d.is_nan() || d <= 0.0 {
                    return Err(NotPositiveDefinite { negative: d < 0.0 });
                }
                let inv = 1.0 / d;
                let rhs = self.tau[layout.own[0]] - dot(&s, &sw.pa[i]);
                sw.u[c0] = u;
                sw.dinv[q0] = inv;
                sw.rhs[c0] = rhs;
                let Some(p) = layout.parent else {
                    continue;
                };
                let mut ia = sw.ia[i];
                for a in 0..D {
                    let ua = u[a] * inv;
                    for b in 0..D {
                        ia[a][b] -= ua * u[b];
                    }
                }
                let iac = mat_vec_d(&ia, &sw.c[i]);
                let mut pa = sw.pa[i];
                let du = rhs * inv;
                for a in 0..D {
                    pa[a] += iac[a] + u[a] * du;
                }
                let x = sw.x[i];
                x.add_congruence(&ia, &mut sw.ia[p]);
                let xp = x.transpose_apply(&pa);
                for a in 0..D {
                    sw.pa[p][a] += xp[a];
                }
                continue;
            }
            for col in 0..k {
                sw.u[c0 + col] = mat_vec_d(&sw.ia[i], &sw.s[c0 + col]);
                sw.rhs[c0 + col] = self.tau[layout.own[col]] - dot(&sw.s[c0 + col], &sw.pa[i]);
            }
            // D = Sᵀ U, inverted
            let (dm, rest) = sw.work.split_at_mut(k * k);
            for r in 0..k {
                for c in 0..k {
                    dm[r * k + c] = dot(&sw.s[c0 + r], &sw.u[c0 + c]);
                }
            }
            invert_spd(dm, k, &mut rest[..k * k + k], &mut sw.dinv[q0..q0 + k * k])?;
            let Some(p) = layout.parent else {
                continue;
            };
            // I^a = I^A − U D⁻¹ Uᵀ, p^a = p^A + I^a c + U D⁻¹ u
            let mut ia = sw.ia[i];
            let mut pa = sw.pa[i];
            for r in 0..k {
                for cc in 0..k {
                    let d = sw.dinv[q0 + r * k + cc];
                    let (ur, uc) = (sw.u[c0 + r], sw.u[c0 + cc]);
                    for a in 0..D {
                        for b in 0..D {
                            ia[a][b] -= ur[a] * d * uc[b];
                        }
                    }
                    let du = d * sw.rhs[c0 + cc];
                    for a in 0..D {
                        pa[a] += ur[a] * du;
                    }
                }
            }
            let iac = mat_vec_d(&ia, &sw.c[i]);
            for a in 0..D {
                pa[a] += iac[a];
            }
            // to the parent: Xᵀ I^a X and Xᵀ p^a
            let x = sw.x[i];
            x.add_congruence(&ia, &mut sw.ia[p]);
            let xp = x.transpose_apply(&pa);
            for a in 0..D {
                sw.pa[p][a] += xp[a];
            }
        }
        Ok(())
    }

    /// Outward again: the accelerations.
    fn accelerations<const D: usize>(&self, sw: &mut Sweep<D>, qdd: &mut [f64]) {
        for (i, layout) in self.nodes.iter().enumerate() {
            let k = layout.own.len();
            let (c0, q0) = (sw.cols[i], sw.squares[i]);
            let mut acc = match layout.parent {
                Some(p) => sw.x[i].apply(&sw.acc[p]),
                None => [0.0; D],
            };
            for a in 0..D {
                acc[a] += sw.c[i][a];
            }
            if k == 1 {
                let q = sw.dinv[q0] * (sw.rhs[c0] - dot(&sw.u[c0], &acc));
                qdd[layout.own[0]] = q;
                for a in 0..D {
                    acc[a] += sw.s[c0][a] * q;
                }
                sw.acc[i] = acc;
                continue;
            }
            let rhs = &mut sw.work[..k];
            for r in 0..k {
                rhs[r] = sw.rhs[c0 + r] - dot(&sw.u[c0 + r], &acc);
            }
            for r in 0..k {
                let mut q = 0.0;
                for cc in 0..k {
                    q += sw.dinv[q0 + r * k + cc] * rhs[cc];
                }
                qdd[layout.own[r]] = q;
                for a in 0..D {
                    acc[a] += sw.s[c0 + r][a] * q;
                }
            }
            sw.acc[i] = acc;
        }
    }

    /// Inward: Σ over each subtree of m a − F_applied, the force through each joint.
    fn joint_forces<const D: usize>(&self, sw: &mut Sweep<D>) {
        let o = self.out;
        for f in sw.force.iter_mut() {
            *f = [0.0; 3];
        }
        for i in (0..self.nodes.len()).rev() {
            let layout = &self.nodes[i];
            let mass = o[layout.base + Block::MASS];
            let a = sw.acc[i];
            let lin = if D == 3 {
                [a[0], a[1], 0.0]
            } else {
                [a[0], a[1], a[2]]
            };
            let own = add(scale(mass, lin), sw.applied[i]);
            sw.force[i] = add(sw.force[i], own);
            if let Some(p) = layout.parent {
                sw.force[p] = add(sw.force[p], sw.force[i]);
            }
        }
    }
}

/// The outward pass of one node of a spatial model.
fn spatial_node<const D: usize>(
    o: &[f64],
    block: &Block,
    layout: &NodeLayout,
    parent: &Kinematics,
    kin: &mut Kinematics,
    sw: &mut Sweep<D>,
    i: usize,
) {
    let k = layout.own.len();
    let [va, vb, vw] = [0, 1, 2].map(|w| block.vector(w));
    let (a, a_rate, a_bias) = (vec3(o, va), vec3(o, va + 3), vec3(o, va + 6));
    let (b, b_rate, b_bias) = (vec3(o, vb), vec3(o, vb + 3), vec3(o, vb + 6));
    let (w_local, w_bias) = (vec3(o, vw), vec3(o, vw + 3));
    let m = mat3(o, block.matrix());
    let pr = &parent.rot;
    let (rot, w, c_w) = if layout.relative {
        let wl = mat_vec(pr, w_local);
        (
            mat_mul(pr, &m),
            add(parent.w, wl),
            add(cross(parent.w, wl), mat_vec(pr, w_bias)),
        )
    } else {
        (m, w_local, w_bias)
    };
    let e1 = mat_vec(pr, a);
    let e2 = mat_vec(&rot, b);
    let a_dot = mat_vec(pr, a_rate);
    let b_dot = mat_vec(&rot, b_rate);
    let v = add(
        add(parent.v, cross(parent.w, e1)),
        add(a_dot, add(cross(w, e2), b_dot)),
    );
    *kin = Kinematics {
        r: add(parent.r, add(e1, e2)),
        rot,
        v,
        w,
    };
    let c_v = add(
        add(
            cross(parent.w, cross(parent.w, e1)),
            add(scale(2.0, cross(parent.w, a_dot)), mat_vec(pr, a_bias)),
        ),
        add(
            add(cross(c_w, e2), cross(w, cross(w, e2))),
            add(scale(2.0, cross(w, b_dot)), mat_vec(&rot, b_bias)),
        ),
    );
    sw.c[i] = project(c_v, c_w);
    // X: a = a_p + α_p × E, α = κ α_p
    let kappa = if layout.relative { 1.0 } else { 0.0 };
    sw.x[i] = Transfer {
        e: add(e1, scale(kappa, e2)),
        kappa,
    };
    // S, column by column
    for col in 0..k {
        let ja = vec3(o, va + 9 + 3 * col);
        let jb = vec3(o, vb + 9 + 3 * col);
        let jw = vec3(o, vw + 9 + 3 * col);
        let j = if layout.relative { mat_vec(pr, jw) } else { jw };
        let lin = add(add(mat_vec(pr, ja), mat_vec(&rot, jb)), cross(j, e2));
        sw.s[sw.cols[i] + col] = project(lin, j);
    }
    // the body's inertia at its mass centre, ground axes
    let mass = o[Block::MASS];
    let ia = &mut sw.ia[i];
    *ia = [[0.0; D]; D];
    let inertia = mat3(o, Block::INERTIA);
    let ig = mat_mul(&mat_mul(&rot, &inertia), &transpose(&rot));
    for r in 0..3 {
        ia[r][r] = mass;
        for c in 0..3 {
            ia[3 + r][3 + c] = ig[r][c];
        }
    }
    sw.pa[i] = project([0.0; 3], cross(w, mat_vec(&ig, w)));
}

/// The outward pass of one node of a planar model, in two dimensions: the same
/// as the general code with every z component and the rotations' off-plane
/// entries left out (vectors (x, y), angles about z, rotations as cos and sin).
fn planar_node<const D: usize>(
    o: &[f64],
    block: &Block,
    relative: bool,
    parent: &Kinematics,
    kin: &mut Kinematics,
    sw: &mut Sweep<D>,
    i: usize,
) {
    let [va, vb, vw] = [0, 1, 2].map(|w| block.vector(w));
    let v2 = |at: usize| [o[at], o[at + 1]];
    // rotation by the angle whose cosine and sine are (c, s)
    let turn = |(c, s): (f64, f64), v: [f64; 2]| [c * v[0] - s * v[1], s * v[0] + c * v[1]];
    // w ẑ × v
    let spin = |w: f64, v: [f64; 2]| [-w * v[1], w * v[0]];
    let add2 = |a: [f64; 2], b: [f64; 2]| [a[0] + b[0], a[1] + b[1]];
    let scale2 = |s: f64, a: [f64; 2]| [s * a[0], s * a[1]];
    let pr = (parent.rot[0][0], parent.rot[1][0]);
    let m0 = block.matrix();
    let local = (o[m0], o[m0 + 3]);
    let (w_local, w_bias) = (o[vw + 2], o[vw + 5]);
    let (rot, w, c_w) = if relative {
        // cos(θp + φ), sin(θp + φ)
        let c = pr.0 * local.0 - pr.1 * local.1;
        let sn = pr.1 * local.0 + pr.0 * local.1;
        ((c, sn), parent.w[2] + w_local, w_bias)
    } else {
        (local, w_local, w_bias)
    };
    let (a, a_rate, a_bias) = (v2(va), v2(va + 3), v2(va + 6));
    let (b, b_rate, b_bias) = (v2(vb), v2(vb + 3), v2(vb + 6));
    let wp = parent.w[2];
    let e1 = turn(pr, a);
    let e2 = turn(rot, b);
    let a_dot = turn(pr, a_rate);
    let b_dot = turn(rot, b_rate);
    let pv = [parent.v[0], parent.v[1]];
    let v = add2(
        add2(pv, spin(wp, e1)),
        add2(a_dot, add2(spin(w, e2), b_dot)),
    );
    let r = add2([parent.r[0], parent.r[1]], add2(e1, e2));
    *kin = Kinematics {
        r: [r[0], r[1], 0.0],
        rot: [[rot.0, -rot.1, 0.0], [rot.1, rot.0, 0.0], [0.0, 0.0, 1.0]],
        v: [v[0], v[1], 0.0],
        w: [0.0, 0.0, w],
    };
    let c_v = add2(
        add2(
            scale2(-wp * wp, e1),
            add2(scale2(2.0, spin(wp, a_dot)), turn(pr, a_bias)),
        ),
        add2(
            add2(spin(c_w, e2), scale2(-w * w, e2)),
            add2(scale2(2.0, spin(w, b_dot)), turn(rot, b_bias)),
        ),
    );
    let mut c = [0.0; D];
    c[0] = c_v[0];
    c[1] = c_v[1];
    c[2] = c_w;
    sw.c[i] = c;
    let kappa = if relative { 1.0 } else { 0.0 };
    let e = add2(e1, scale2(kappa, e2));
    sw.x[i] = Transfer {
        e: [e[0], e[1], 0.0],
        kappa,
    };
    for col in 0..block.k {
        let ja = v2(va + 9 + 3 * col);
        let jb = v2(vb + 9 + 3 * col);
        let j = o[vw + 9 + 3 * col + 2];
        let lin = add2(add2(turn(pr, ja), turn(rot, jb)), spin(j, e2));
        let mut sc = [0.0; D];
        sc[0] = lin[0];
        sc[1] = lin[1];
        sc[2] = j;
        sw.s[sw.cols[i] + col] = sc;
    }
    let ia = &mut sw.ia[i];
    *ia = [[0.0; D]; D];
    let mass = o[Block::MASS];
    ia[0][0] = mass;
    ia[1][1] = mass;
    // a turn about z keeps I_zz
    ia[2][2] = o[Block::INERTIA + 8];
    sw.pa[i] = [0.0; D];
}

/// `inv` = `m`⁻¹ for a symmetric positive definite k×k `m`, by Cholesky
/// (`work`: k² + k), for nodes of more than one own coordinate (the sweeps take
/// one without it). Fails on a pivot that is not clearly positive.
fn invert_spd(
    m: &[f64],
    k: usize,
    work: &mut [f64],
    inv: &mut [f64],
) -> Result<(), NotPositiveDefinite> {
    let scale = (0..k).fold(0.0f64, |s, i| s.max(m[i * k + i].abs()));
    let (l, y) = work.split_at_mut(k * k);
    for i in 0..k {
        for j in 0..=i {
            let mut s = m[i * k + j];
            for p in 0..j {
                s -= l[i * k + p] * l[j * k + p];
            }
            if i == j {
                if s.is_nan() || s <= 1e-14 * scale {
                    return Err(NotPositiveDefinite {
                        negative: s < -1e-14 * scale,
                    });
                }
                l[i * k + i] = s.sqrt();
            } else {
                l[i * k + j] = s / l[j * k + j];
            }
        }
    }
    for col in 0..k {
        // L y = e_col, then Lᵀ x = y
        for i in 0..k {
            let mut s = if i == col { 1.0 } else { 0.0 };
            for p in 0..i {
                s -= l[i * k + p] * y[p];
            }
            y[i] = s / l[i * k + i];
        }
        for i in (0..k).rev() {
            let mut s = y[i];
            for p in i + 1..k {
                s -= l[p * k + i] * inv[p * k + col];
            }
            inv[i * k + col] = s / l[i * k + i];
        }
    }
    Ok(())
}

fn transpose(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    [
        [m[0][0], m[1][0], m[2][0]],
        [m[0][1], m[1][1], m[2][1]],
        [m[0][2], m[1][2], m[2][2]],
    ]
}

const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn vec3(o: &[f64], at: usize) -> [f64; 3] {
    [o[at], o[at + 1], o[at + 2]]
}

fn mat3(o: &[f64], at: usize) -> [[f64; 3]; 3] {
    [vec3(o, at), vec3(o, at + 3), vec3(o, at + 6)]
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(s: f64, a: [f64; 3]) -> [f64; 3] {
    [s * a[0], s * a[1], s * a[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}
