//! Unilateral contacts as a hybrid part of the system: each contact is open
//! (its gap g > 0, no force), closed (resting: g = 0 held by a force λ ≥ 0,
//! stuck too with friction) or, with friction, sliding either way. Its guards,
//! positive while its mode holds: the gap while open, the force while closed;
//! with friction also μ λ − |λ_t| while stuck and s·v_t while sliding.
//!
//! What is compiled ([`CompiledContacts`]: one program for every contact's gap,
//! its velocity and acceleration forms, its coefficients) is shared; the modes,
//! the forces and impulses and the evaluations ([`ContactState`]) are a run's.
//! The modes' logic — impacts, resting contact, lift-off, stick and slip — which
//! solves the whole system, is in [`crate::contact_modes`].

use crate::bind::Binder;
use crate::error::SetupError;
use crate::program::Program;
use mech::{Derivation, Model};
use sym::Id;

/// What a contact does now.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactMode {
    /// The gap is open: no force.
    Open,
    /// Resting contact: the gap held at zero by λ ≥ 0 (with friction, stuck).
    Closed,
    /// Resting contact sliding along ±t against friction.
    Slide(i8),
}

impl ContactMode {
    /// 0 open, 1 closed (stuck), ±2 sliding (the CSV's `mode_<contact>`).
    ///
    /// ```
    /// assert_eq!(sim::ContactMode::Closed.value(), 1.0);
    /// assert_eq!(sim::ContactMode::Slide(-1).value(), -2.0);
    /// ```
    pub fn value(self) -> f64 {
        match self {
            ContactMode::Open => 0.0,
            ContactMode::Closed => 1.0,
            ContactMode::Slide(s) => 2.0 * f64::from(s),
        }
    }
}

/// Where one contact's values are in the program's outputs.
#[derive(Clone, Copy, Debug)]
struct Layout {
    /// g, v, c, e, μ, then J (n); with friction v_t, c_t, then J_t (n).
    base: usize,
    frictional: bool,
}

/// The compiled contacts of a system.
pub(crate) struct CompiledContacts {
    /// Names, in the derivation's order.
    pub names: Vec<String>,
    /// Their statements.
    pub origins: Vec<Option<mech::Origin>>,
    /// The guards: per contact its normal guard, and with friction a tangential one.
    pub guards: Vec<(usize, bool)>,
    layout: Vec<Layout>,
    program: Program,
    n: usize,
    /// Do the equations depend on time itself? Only then can a resting
    /// contact's force change while its state stands still.
    pub time_dependent: bool,
}

impl CompiledContacts {
    /// The contacts of `d`, or `None` when it has none.
    pub fn compile(
        model: &mut Model,
        d: &Derivation,
        binder: &Binder,
    ) -> Result<Option<CompiledContacts>, SetupError> {
        if d.contacts.is_empty() {
            return Ok(None);
        }
        let zero = model.cx.zero();
        let mut exprs: Vec<Id> = Vec::new();
        let mut layout = Vec::new();
        let mut guards = Vec::new();
        for (k, c) in d.contacts.iter().enumerate() {
            layout.push(Layout {
                base: exprs.len(),
                frictional: c.tangent.is_some(),
            });
            exprs.extend([
                c.gap,
                c.velocity,
                c.acceleration_rest,
                c.restitution,
                c.friction.unwrap_or(zero),
            ]);
            exprs.extend(&c.jacobian);
            guards.push((k, false));
            if let Some(t) = &c.tangent {
                exprs.extend([t.velocity, t.acceleration_rest]);
                exprs.extend(&t.jacobian);
                guards.push((k, true));
            }
        }
        let program = binder.compile(model, "the contacts", exprs, vec![])?;
        let time = model.cx.time();
        let mut time_dependent = false;
        for &e in d.mass_matrix.iter().flatten().chain(&d.forcing) {
            let e = binder.prepare(model, e);
            time_dependent |= model.cx.depends_on(e, time);
        }
        Ok(Some(CompiledContacts {
            time_dependent,
            names: d.contacts.iter().map(|c| c.name.clone()).collect(),
            origins: d.contacts.iter().map(|c| c.origin).collect(),
            guards,
            layout,
            program,
            n: model.coordinates.len(),
        }))
    }

    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Does contact `k` have friction?
    pub fn frictional(&self, k: usize) -> bool {
        self.layout[k].frictional
    }

    /// A run's state: every contact open.
    pub fn state(&self, constraints: usize) -> ContactState {
        let k = self.len();
        let n = self.n;
        ContactState {
            modes: vec![ContactMode::Open; k],
            regs: self.program.registers(),
            out: vec![0.0; self.program.output_count()],
            layout: self.layout.clone(),
            n,
            force: vec![(0.0, 0.0); k],
            impulse: vec![(0.0, 0.0); k],
            impacts: vec![0; k],
            notes: Vec::new(),
            rows: vec![0.0; 2 * k * n],
            cols: vec![0.0; 2 * k * n],
            rest: vec![0.0; 2 * k],
            owner: vec![(0, false); 2 * k],
            proj_rows: vec![0.0; (constraints + 2 * k) * n],
            proj_res: vec![0.0; constraints + 2 * k],
            gram: vec![0.0; (constraints + 2 * k).pow(2)],
            perm: vec![0; constraints + 2 * k],
        }
    }

    /// Evaluates every contact at the program inputs `[t, q, q̇, …]`.
    pub fn eval(&self, s: &mut ContactState, inputs: &[f64]) {
        self.program.eval(inputs, &mut s.regs, &mut s.out);
    }
}

/// A run's contact numbers.
pub(crate) struct ContactState {
    /// Each contact's mode.
    pub modes: Vec<ContactMode>,
    regs: Vec<f64>,
    out: Vec<f64>,
    layout: Vec<Layout>,
    n: usize,
    /// (λ, λ_t) of the last solve (zero while open).
    pub force: Vec<(f64, f64)>,
    /// (Λ, Λ_t) of the last impact, for its row (then cleared).
    pub impulse: Vec<(f64, f64)>,
    /// Impacts of each contact since it last rested or lifted off.
    pub impacts: Vec<usize>,
    /// Messages for the run's record (a Zeno accumulation ended).
    pub notes: Vec<String>,
    /// The closed contacts' rows of the augmented solve, their force columns,
    /// their rests, and which contact (and whether its tangent) each row is.
    pub rows: Vec<f64>,
    pub cols: Vec<f64>,
    pub rest: Vec<f64>,
    pub owner: Vec<(usize, bool)>,
    /// Room for the projection: its rows, residuals, Gram matrix, pivots.
    pub proj_rows: Vec<f64>,
    pub proj_res: Vec<f64>,
    pub gram: Vec<f64>,
    pub perm: Vec<usize>,
}

impl ContactState {
    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.modes.len()
    }

    /// Is any contact closed (or sliding)?
    pub fn any_closed(&self) -> bool {
        self.modes.iter().any(|&m| m != ContactMode::Open)
    }

    /// g of contact `k` (after [`CompiledContacts::eval`]).
    pub fn gap(&self, k: usize) -> f64 {
        self.out[self.layout[k].base]
    }

    /// ġ = J q̇ + b.
    pub fn velocity(&self, k: usize) -> f64 {
        self.out[self.layout[k].base + 1]
    }

    /// c in g̈ = J q̈ + c.
    pub fn acceleration_rest(&self, k: usize) -> f64 {
        self.out[self.layout[k].base + 2]
    }

    /// e.
    pub fn restitution(&self, k: usize) -> f64 {
        self.out[self.layout[k].base + 3]
    }

    /// μ (0 without friction).
    pub fn friction(&self, k: usize) -> f64 {
        self.out[self.layout[k].base + 4]
    }

    /// J (n entries).
    pub fn jacobian(&self, k: usize) -> &[f64] {
        let b = self.layout[k].base + 5;
        &self.out[b..b + self.n]
    }

    /// v_t, with friction (else 0).
    pub fn tangential_velocity(&self, k: usize) -> f64 {
        let l = self.layout[k];
        if l.frictional {
            self.out[l.base + 5 + self.n]
        } else {
            0.0
        }
    }

    /// c_t in v̇_t = J_t q̈ + c_t.
    pub fn tangential_rest(&self, k: usize) -> f64 {
        let l = self.layout[k];
        if l.frictional {
            self.out[l.base + 6 + self.n]
        } else {
            0.0
        }
    }

    /// J_t (n entries), with friction.
    pub fn tangent(&self, k: usize) -> Option<&[f64]> {
        let l = self.layout[k];
        l.frictional.then(|| {
            let b = l.base + 7 + self.n;
            &self.out[b..b + self.n]
        })
    }

    /// Puts contact `k`'s row J (with `tangent`, its J_t) in row `r` of the
    /// projection, with its residual (no allocation: it runs after every step).
    pub(crate) fn set_projection_row(&mut self, r: usize, k: usize, tangent: bool, residual: f64) {
        let (l, n) = (self.layout[k], self.n);
        let b = if tangent { l.base + 7 + n } else { l.base + 5 };
        self.proj_rows[r * n..(r + 1) * n].copy_from_slice(&self.out[b..b + n]);
        self.proj_res[r] = residual;
    }

    /// Lays out the closed contacts' rows for the augmented solve: for each, J
    /// with its rest c and its force column (J, or J − μ s J_t sliding), and for
    /// a stuck one J_t with c_t; returns how many rows.
    pub fn load_rows(&mut self) -> usize {
        let n = self.n;
        let mut r = 0;
        for k in 0..self.len() {
            let slide = match self.modes[k] {
                ContactMode::Open => continue,
                ContactMode::Closed => 0.0,
                ContactMode::Slide(s) => f64::from(s),
            };
            let mu = self.friction(k);
            for i in 0..n {
                let jn = self.jacobian(k)[i];
                let jt = self.tangent(k).map_or(0.0, |t| t[i]);
                self.rows[r * n + i] = jn;
                self.cols[r * n + i] = jn - mu * slide * jt;
            }
            self.rest[r] = self.acceleration_rest(k);
            self.owner[r] = (k, false);
            r += 1;
            if self.modes[k] == ContactMode::Closed && self.layout[k].frictional {
                for i in 0..n {
                    let jt = self.tangent(k).map_or(0.0, |t| t[i]);
                    self.rows[r * n + i] = jt;
                    self.cols[r * n + i] = jt;
                }
                self.rest[r] = self.tangential_rest(k);
                self.owner[r] = (k, true);
                r += 1;
            }
        }
        r
    }

    /// The forces from the augmented solve's values `z` of the `rows` rows.
    pub fn take_forces(&mut self, z: &[f64], rows: usize) {
        self.force.iter_mut().for_each(|f| *f = (0.0, 0.0));
        for (r, &v) in z.iter().enumerate().take(rows) {
            let (k, tangential) = self.owner[r];
            if tangential {
                self.force[k].1 = v;
            } else {
                self.force[k].0 = v;
                if let ContactMode::Slide(s) = self.modes[k] {
                    self.force[k].1 = -self.friction(k) * f64::from(s) * v;
                }
            }
        }
    }

    /// The power of the contact forces at the rates `qd`: Σ λ J q̇ + λ_t J_t q̇
    /// (zero on a surface at rest unless the contact slides).
    pub fn power(&self, qd: &[f64]) -> f64 {
        let mut p = 0.0;
        for k in 0..self.len() {
            if self.modes[k] == ContactMode::Open {
                continue;
            }
            let (ln, lt) = self.force[k];
            let jq: f64 = self.jacobian(k).iter().zip(qd).map(|(a, b)| a * b).sum();
            p += ln * jq;
            if let Some(jt) = self.tangent(k) {
                let tq: f64 = jt.iter().zip(qd).map(|(a, b)| a * b).sum();
                p += lt * tq;
            }
        }
        p
    }
}
