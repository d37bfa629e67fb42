//! The contacts' modes and what happens at their events, each of which solves
//! the whole system: an impact (the velocity jump of Lagrange's equations in
//! impulsive form, M Δq̇ = Jᵀ Λ, with Newton's restitution and Coulomb's law on
//! the tangential impulse, every touching contact solved together), the choice
//! of the contacts that rest after it (the same complementarity problem at the
//! acceleration level: which push, which open, which stick or slide), lift-off,
//! slip and stick; the projection of the state back onto the resting contacts
//! after every step; and the end of an accumulation of impacts (Zeno).
//!
//! An impact's bounce that would last less than [`ZENO`] of the time (relative
//! to max(1, |t|)), or rise less than the gap's round-off, cannot be resolved:
//! the impact is made plastic there and the contact rests. A ball bouncing with restitution e < 1 has flights shrinking
//! by e each impact and accumulating at t∞; it comes to rest within
//! 2 ZENO·max(1, |t∞|)/(1 − e) of it, after about ln(ZENO)/ln e impacts.

use crate::compiled::CompiledSystem;
use crate::complementarity::{self, Allowed, Choice, NoMode, Problem, Solution, Touching};
use crate::contacts::ContactMode;
use crate::error::SimError;
use crate::events::{guard_step, EventKind};
use crate::linalg::lu_solve;
use crate::workspace::Workspace;

/// The shortest bounce resolved, relative to max(1, |t|).
pub(crate) const ZENO: f64 = 1e-11;

/// Contacts whose gaps close within this fraction of max(1, |t|) of each other
/// are hit together (a rod falling flat onto two supports).
const SIMULTANEOUS: f64 = 1e-9;

/// How far an open contact is put from its surface after an event, relative to
/// the size of its gap's terms: far above round-off, far below anything seen.
const CLEARANCE: f64 = 1e-13;

/// How far a resting contact may drift before it is projected back.
const PROJECTION: f64 = 1e-13;

/// At what level a mode problem is posed.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Level {
    /// An impact: unknowns Δq̇ and the impulses.
    Velocity,
    /// Resting contact: unknowns q̈ and the forces.
    Acceleration,
}

/// A mode problem to pose: the touching contacts `set`, at the velocity level
/// (an impact, `restitution` per contact: e, or 0 where the bounce is not
/// resolved) or the acceleration level (resting contact), with the choices
/// `allowed` each.
struct Ask<'a> {
    set: &'a [usize],
    level: Level,
    allowed: &'a [Allowed],
    restitution: &'a [f64],
}

/// One touching contact's numbers, held for a mode problem.
struct Row {
    normal: Vec<f64>,
    tangent: Option<Vec<f64>>,
    rn: f64,
    rt: f64,
    mu: f64,
    moving: bool,
}

impl Workspace {
    fn contact_names(c: &CompiledSystem, k: usize) -> String {
        c.contacts
            .as_ref()
            .map_or_else(String::new, |cc| cc.names[k].clone())
    }

    /// The contact state, which a system with contacts has.
    fn ks(&self) -> &crate::contacts::ContactState {
        self.contacts
            .as_ref()
            .unwrap_or_else(|| unreachable!("a contact guard belongs to a system with contacts"))
    }

    /// Guard of contact `k` (its tangential one with `tangential`) in its mode:
    /// positive while the mode holds — g while open, λ while resting, μλ − |λ_t|
    /// while stuck, s·v_t while sliding.
    pub(crate) fn contact_guard(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
        k: usize,
        tangential: bool,
    ) -> Result<f64, SimError> {
        let mode = self.ks().modes[k];
        match (mode, tangential) {
            (ContactMode::Open, false) => {
                self.load_state(c, t, y);
                self.eval_contacts(c);
                Ok(self.ks().gap(k))
            }
            (ContactMode::Open, true) => Ok(1.0),
            (ContactMode::Slide(s), true) => {
                self.load_state(c, t, y);
                self.eval_contacts(c);
                Ok(f64::from(s) * self.ks().tangential_velocity(k))
            }
            (_, false) => {
                self.accelerations(c, t, y)?;
                Ok(self.ks().force[k].0)
            }
            (ContactMode::Closed, true) => {
                self.accelerations(c, t, y)?;
                let ks = self.ks();
                let (ln, lt) = ks.force[k];
                Ok(ks.friction(k) * ln - lt.abs())
            }
        }
    }

    /// The contacts touching at (t, y): the resting ones, `also`, and every open
    /// one whose gap closes within [`SIMULTANEOUS`] of now.
    fn touching(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
        also: Option<usize>,
    ) -> Vec<usize> {
        self.load_state(c, t, y);
        self.eval_contacts(c);
        let window = SIMULTANEOUS * t.abs().max(1.0);
        let ks = self.ks();
        (0..ks.len())
            .filter(|&j| {
                let (g, v) = (ks.gap(j), ks.velocity(j));
                Some(j) == also
                    || ks.modes[j] != ContactMode::Open
                    || g <= window * (-v).max(0.0) + clearance(ks, j, y)
            })
            .collect()
    }

    /// Solves the mode problem `ask` at (t, y).
    fn mode_problem(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
        ask: Ask,
    ) -> Result<Solution, SimError> {
        let Ask {
            set,
            level,
            allowed,
            restitution,
        } = ask;
        let n = c.n();
        let mf = self.mass_and_forcing(c, t, y);
        self.load_state(c, t, y);
        self.eval_contacts(c);
        let (mut a, mut a_rhs) = (Vec::new(), Vec::new());
        if let (Some(set_c), Some(cs)) = (&c.constraints, &mut self.constraints) {
            set_c.eval(cs, &self.inputs);
            for k in 0..cs.len() {
                a.extend((0..n).map(|i| cs.a(k, i)));
                a_rhs.push(match level {
                    Level::Velocity => 0.0,
                    Level::Acceleration => -cs.c(k),
                });
            }
        }
        let ks = self.ks();
        let rows: Vec<Row> = set
            .iter()
            .zip(restitution)
            .map(|(&j, &e)| {
                let (rn, rt) = match level {
                    Level::Velocity => {
                        let v = ks.velocity(j);
                        let rn = if v < 0.0 { -(1.0 + e) * v } else { -v };
                        (rn, -ks.tangential_velocity(j))
                    }
                    Level::Acceleration => (-ks.acceleration_rest(j), -ks.tangential_rest(j)),
                };
                Row {
                    normal: ks.jacobian(j).to_vec(),
                    tangent: ks.tangent(j).map(<[f64]>::to_vec),
                    rn,
                    rt,
                    mu: ks.friction(j),
                    moving: level == Level::Acceleration && sliding_now(ks, j, y, n).is_some(),
                }
            })
            .collect();
        let touching: Vec<Touching> = rows
            .iter()
            .map(|r| Touching {
                normal: &r.normal,
                tangent: r.tangent.as_deref(),
                rn: r.rn,
                rt: r.rt,
                mu: r.mu,
                moving: r.moving,
            })
            .collect();
        let zeros = vec![0.0; n];
        let problem = Problem {
            n,
            mass: &mf[..n * n],
            rhs: match level {
                Level::Velocity => &zeros,
                Level::Acceleration => &mf[n * n..n * n + n],
            },
            constraints: (&a, &a_rhs),
            touching: &touching,
        };
        let scratch = self
            .mode_scratch
            .as_mut()
            .unwrap_or_else(|| unreachable!("a system with contacts has their scratch"));
        let first = set.first().copied().unwrap_or(0);
        complementarity::solve(&problem, allowed, scratch).map_err(|e| match e {
            NoMode::TooMany => SimError::TooManyContacts {
                contact: Self::contact_names(c, first),
                count: set.len(),
                limit: complementarity::MAX_TOUCHING,
                t,
            },
            NoMode::Inconsistent => SimError::InconsistentContact {
                contact: Self::contact_names(c, first),
                t,
            },
        })
    }

    /// The choices a touching contact may take at rest: a sliding one keeps its
    /// direction.
    fn allowed_at_rest(&self, c: &CompiledSystem, j: usize, y: &[f64]) -> Allowed {
        let frictional = c.contacts.as_ref().is_some_and(|cc| cc.frictional(j));
        if frictional {
            if let Some(s) = sliding_now(self.ks(), j, y, c.n()) {
                return Allowed(vec![Choice::Open, Choice::Slide(s)]);
            }
        }
        Allowed::all(frictional)
    }

    /// Sets the modes of the contacts `set` by the acceleration-level problem
    /// (`allowed` per contact), then projects the resting ones onto their
    /// surfaces and puts the open ones clear of theirs.
    fn settle(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &mut [f64],
        set: &[usize],
        allowed: &[Allowed],
    ) -> Result<(), SimError> {
        if set.is_empty() {
            return Ok(());
        }
        let none = vec![0.0; set.len()];
        let ask = Ask {
            set,
            level: Level::Acceleration,
            allowed,
            restitution: &none,
        };
        let sol = self.mode_problem(c, t, y, ask)?;
        let ks = self
            .contacts
            .as_mut()
            .unwrap_or_else(|| unreachable!("contacts"));
        for (&j, &choice) in set.iter().zip(&sol.choices) {
            ks.modes[j] = match choice {
                Choice::Open => ContactMode::Open,
                Choice::Closed => ContactMode::Closed,
                Choice::Slide(s) => ContactMode::Slide(s),
            };
        }
        self.project_contacts(c, t, y);
        self.clear_open(c, t, y, set);
        Ok(())
    }

    /// Moves the open contacts of `set` off their surfaces by [`CLEARANCE`]
    /// (along their gradients, the least change of q), so that a gap that
    /// closed to round-off does not close again at once.
    fn clear_open(&mut self, c: &CompiledSystem, t: f64, y: &mut [f64], set: &[usize]) {
        let n = c.n();
        for &j in set {
            self.load_state(c, t, y);
            self.eval_contacts(c);
            let ks = self.ks();
            if ks.modes[j] != ContactMode::Open {
                continue;
            }
            let (g, want) = (ks.gap(j), clearance(ks, j, y));
            let jac = ks.jacobian(j);
            let jj: f64 = jac.iter().map(|v| v * v).sum();
            if g < want && jj > 0.0 {
                let step = (want - g) / jj;
                let jac = jac.to_vec();
                for i in 0..n {
                    y[i] += step * jac[i];
                }
            }
        }
    }

    /// What happens when open contact `k`'s gap closes at (t, y): an impact of
    /// every contact touching then, solved together, when any approaches; then
    /// the modes of those that are at rest after it.
    fn arrive(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &mut [f64],
        k: usize,
    ) -> Result<EventKind, SimError> {
        let n = c.n();
        let set = self.touching(c, t, y, Some(k));
        let ks = self.ks();
        let approaching = set.iter().any(|&j| ks.velocity(j) < 0.0);
        let mut e: Vec<f64> = set.iter().map(|&j| ks.restitution(j)).collect();
        let kin_before = self.energies(c, t, y).0;
        let mut plastic_by_zeno = false;
        let mut after = y.to_vec();
        let mut impulses = vec![(0.0, 0.0); set.len()];
        if approaching {
            for _ in 0..=set.len() {
                let allowed: Vec<Allowed> = set
                    .iter()
                    .map(|&j| Allowed::all(c.contacts.as_ref().is_some_and(|cc| cc.frictional(j))))
                    .collect();
                let ask = Ask {
                    set: &set,
                    level: Level::Velocity,
                    allowed: &allowed,
                    restitution: &e,
                };
                let sol = self.mode_problem(c, t, y, ask)?;
                after.copy_from_slice(y);
                for i in 0..n {
                    after[n + i] += sol.x[i];
                }
                impulses.clone_from(&sol.force);
                // a bounce too short to resolve: that contact stops instead
                let short = self.unresolved_bounces(c, t, &after, &set, &e)?;
                if short.is_empty() {
                    break;
                }
                for p in short {
                    plastic_by_zeno |= set[p] == k;
                    e[p] = 0.0;
                }
            }
            let kin_after = self.energies(c, t, &after).0;
            // the impulses' work: the kinetic energy's jump (V does not jump)
            after[2 * n] += kin_after - kin_before;
            y.copy_from_slice(&after);
        }
        let resting = self.at_rest(c, t, y, &set)?;
        let allowed: Vec<Allowed> = resting
            .iter()
            .map(|&j| self.allowed_at_rest(c, j, y))
            .collect();
        {
            let ks = self
                .contacts
                .as_mut()
                .unwrap_or_else(|| unreachable!("contacts"));
            for (&j, &imp) in set.iter().zip(&impulses) {
                ks.impulse[j] = imp;
                if !resting.contains(&j) {
                    ks.modes[j] = ContactMode::Open;
                }
            }
        }
        // (a contact bouncing off leaves its surface by itself)
        self.settle(c, t, y, &resting, &allowed)?;
        let struck = impulses
            .iter()
            .zip(&set)
            .any(|(&(ln, _), &j)| j == k && ln > 0.0);
        let ks = self
            .contacts
            .as_mut()
            .unwrap_or_else(|| unreachable!("contacts"));
        let closed = ks.modes[k] != ContactMode::Open;
        let kind = match (struck, closed) {
            (true, true) if plastic_by_zeno && ks.impacts[k] >= 2 => {
                ks.notes.push(format!(
                    "contact `{}`: {} impacts accumulating at t = {t} (Zeno), ended in resting contact",
                    Self::contact_names(c, k),
                    ks.impacts[k] + 1
                ));
                EventKind::Zeno
            }
            (true, _) => EventKind::Impact,
            (false, true) => EventKind::Rest,
            (false, false) => EventKind::Touch,
        };
        ks.impacts[k] = if closed {
            0
        } else {
            ks.impacts[k] + usize::from(struck)
        };
        Ok(kind)
    }

    /// The touching contacts (indices into `set`) that bounce off after an
    /// impact (state `after`) but would come back within [`ZENO`] of the time.
    fn unresolved_bounces(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        after: &[f64],
        set: &[usize],
        e: &[f64],
    ) -> Result<Vec<usize>, SimError> {
        let free = self.free_accelerations(c, t, after, set)?;
        let shortest = ZENO * t.abs().max(1.0);
        let ks = self.ks();
        Ok((0..set.len())
            .filter(|&p| {
                let (j, v, a) = (set[p], ks.velocity(set[p]), free[p]);
                e[p] > 0.0
                    && v > 0.0
                    && a < 0.0
                    && (2.0 * v / -a < shortest || v * v < -2.0 * a * resolution(ks, j, after))
            })
            .collect())
    }

    /// The normal accelerations of the contacts `set` at (t, y) with all of them
    /// open (the velocities evaluated there too).
    fn free_accelerations(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
        set: &[usize],
    ) -> Result<Vec<f64>, SimError> {
        let saved: Vec<ContactMode> = self.ks().modes.clone();
        {
            let ks = self
                .contacts
                .as_mut()
                .unwrap_or_else(|| unreachable!("contacts"));
            for &j in set {
                ks.modes[j] = ContactMode::Open;
            }
        }
        let solved = self.accelerations(c, t, y);
        self.load_state(c, t, y);
        self.eval_contacts(c);
        let qdd = self.qdd.clone();
        let ks = self
            .contacts
            .as_mut()
            .unwrap_or_else(|| unreachable!("contacts"));
        ks.modes = saved;
        solved?;
        Ok(set
            .iter()
            .map(|&j| {
                let jq: f64 = ks.jacobian(j).iter().zip(&qdd).map(|(a, b)| a * b).sum();
                jq + ks.acceleration_rest(j)
            })
            .collect())
    }

    /// The contacts of `set` at rest at (t, y) after an impact: those whose
    /// normal velocity is zero to round-off, or so small that they would come
    /// back within [`ZENO`] of the time.
    fn at_rest(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
        set: &[usize],
    ) -> Result<Vec<usize>, SimError> {
        let free = self.free_accelerations(c, t, y, set)?;
        let shortest = ZENO * t.abs().max(1.0);
        let n = c.n();
        let ks = self.ks();
        Ok(set
            .iter()
            .zip(&free)
            .filter(|&(&j, &a)| {
                let v = ks.velocity(j);
                let size: f64 = ks
                    .jacobian(j)
                    .iter()
                    .zip(&y[n..2 * n])
                    .map(|(a, b)| (a * b).abs())
                    .sum();
                v <= 1e-9 * size + 0.5 * (-a).max(0.0) * shortest
                    || (a < 0.0 && v * v < -2.0 * a * resolution(ks, j, y))
            })
            .map(|(&j, _)| j)
            .collect())
    }

    /// At a root of contact `k`'s guard at (t, y): switches the touching
    /// contacts' modes (and resets the state at an impact); returns what happened.
    pub(crate) fn contact_switch(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &mut [f64],
        k: usize,
        tangential: bool,
    ) -> Result<EventKind, SimError> {
        let mode = self.ks().modes[k];
        if let (ContactMode::Open, false) = (mode, tangential) {
            return self.arrive(c, t, y, k);
        }
        // the resting contacts and `k`: an open one approaching is left to its own event
        self.load_state(c, t, y);
        self.eval_contacts(c);
        let set: Vec<usize> = (0..self.ks().len())
            .filter(|&j| j == k || self.ks().modes[j] != ContactMode::Open)
            .collect();
        let mut allowed: Vec<Allowed> =
            set.iter().map(|&j| self.allowed_at_rest(c, j, y)).collect();
        let me = set.iter().position(|&j| j == k).unwrap_or(0);
        let kind = match (mode, tangential) {
            // its force would pull: it lets go
            (_, false) => {
                allowed[me] = Allowed(vec![Choice::Open]);
                EventKind::LiftOff
            }
            // its friction cannot hold it: it slides, opposite to what it held
            (ContactMode::Closed, true) => {
                let lt = self.ks().force[k].1;
                let s = if lt > 0.0 { -1 } else { 1 };
                allowed[me] = Allowed(vec![Choice::Slide(s), Choice::Slide(-s), Choice::Open]);
                EventKind::Slip
            }
            // its sliding stopped: it sticks or slides back
            (ContactMode::Slide(s), true) => {
                self.stop_sliding(c, t, y, k);
                allowed[me] = Allowed(vec![Choice::Closed, Choice::Slide(-s), Choice::Open]);
                EventKind::Stick
            }
            (ContactMode::Open, true) => {
                unreachable!("an open contact's tangential guard never fires")
            }
        };
        self.settle(c, t, y, &set, &allowed)?;
        let ks = self
            .contacts
            .as_mut()
            .unwrap_or_else(|| unreachable!("contacts"));
        if ks.modes[k] == ContactMode::Open {
            ks.impacts[k] = 0;
        }
        Ok(match (kind, ks.modes[k]) {
            (EventKind::Stick, ContactMode::Slide(_)) => EventKind::Reverse,
            (EventKind::Stick | EventKind::Slip, ContactMode::Open) => EventKind::LiftOff,
            (other, _) => other,
        })
    }

    /// Sets contact `k`'s tangential velocity exactly to zero (the least change
    /// of q̇ along J_t).
    fn stop_sliding(&mut self, c: &CompiledSystem, t: f64, y: &mut [f64], k: usize) {
        let n = c.n();
        self.load_state(c, t, y);
        self.eval_contacts(c);
        let ks = self.ks();
        let Some(jt) = ks.tangent(k) else { return };
        let jj: f64 = jt.iter().map(|v| v * v).sum();
        if jj > 0.0 {
            let step = ks.tangential_velocity(k) / jj;
            let jt = jt.to_vec();
            for i in 0..n {
                y[n + i] -= step * jt[i];
            }
        }
    }

    /// Chooses the contacts' modes at the start (t, y): those touching and not
    /// approaching settle by the acceleration-level problem; an approaching
    /// one stays open, and its impact is found at once.
    pub(crate) fn contact_start(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
    ) -> Result<(), SimError> {
        if self.contacts.is_none() {
            return Ok(());
        }
        let set: Vec<usize> = self
            .touching(c, t, y, None)
            .into_iter()
            .filter(|&j| {
                let ks = self.ks();
                ks.gap(j) <= clearance(ks, j, y) && ks.velocity(j) >= 0.0
            })
            .collect();
        let resting = self.at_rest(c, t, y, &set)?;
        let allowed: Vec<Allowed> = resting
            .iter()
            .map(|&j| self.allowed_at_rest(c, j, y))
            .collect();
        if resting.is_empty() {
            return Ok(());
        }
        let none = vec![0.0; resting.len()];
        let ask = Ask {
            set: &resting,
            level: Level::Acceleration,
            allowed: &allowed,
            restitution: &none,
        };
        let sol = self.mode_problem(c, t, y, ask)?;
        let ks = self
            .contacts
            .as_mut()
            .unwrap_or_else(|| unreachable!("contacts"));
        for (&j, &choice) in resting.iter().zip(&sol.choices) {
            ks.modes[j] = match choice {
                Choice::Open => ContactMode::Open,
                Choice::Closed => ContactMode::Closed,
                Choice::Slide(s) => ContactMode::Slide(s),
            };
        }
        Ok(())
    }

    /// Projects (t, y) back onto the resting contacts' surfaces (and the
    /// constraints) when it has drifted: positions by Gauss–Newton on their
    /// gaps and the holonomic constraints, then the rates onto their normal
    /// (and, stuck, tangential) velocities and the constraints' velocity forms,
    /// each by the least change. Returns whether it moved the state.
    pub(crate) fn project_contacts(&mut self, c: &CompiledSystem, t: f64, y: &mut [f64]) -> bool {
        let n = c.n();
        let mut moved = false;
        let scale = 1.0 + y[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for _ in 0..4 {
            let rows = self.projection_rows(c, t, y, false);
            let ks = self
                .contacts
                .as_mut()
                .unwrap_or_else(|| unreachable!("contacts"));
            if ks.proj_res[..rows]
                .iter()
                .all(|r| r.abs() <= PROJECTION * scale)
                || !ks.least_change(rows, n, &mut y[..n])
            {
                break;
            }
            moved = true;
        }
        let rows = self.projection_rows(c, t, y, true);
        let vscale = 1.0 + y[n..2 * n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let ks = self
            .contacts
            .as_mut()
            .unwrap_or_else(|| unreachable!("contacts"));
        if ks.proj_res[..rows]
            .iter()
            .any(|r| r.abs() > PROJECTION * vscale)
            && ks.least_change(rows, n, &mut y[n..2 * n])
        {
            moved = true;
        }
        moved
    }

    /// Loads the projection's rows and residuals at (t, y): positions (the
    /// holonomic constraints and the resting contacts' gaps) or `rates` (every
    /// constraint's velocity form, the resting contacts' normal velocities and
    /// the stuck ones' tangential ones); returns how many.
    fn projection_rows(&mut self, c: &CompiledSystem, t: f64, y: &[f64], rates: bool) -> usize {
        let n = c.n();
        self.load_state(c, t, y);
        self.eval_contacts(c);
        let mut r = 0;
        let ks = self
            .contacts
            .as_mut()
            .unwrap_or_else(|| unreachable!("contacts"));
        if let (Some(set), Some(cs)) = (&c.constraints, &mut self.constraints) {
            set.eval(cs, &self.inputs);
            for k in 0..cs.len() {
                let h = set.holonomic.iter().position(|&i| i == k);
                let res = match (rates, h) {
                    (true, _) => cs.velocity(k),
                    (false, Some(h)) => cs.position(h),
                    (false, None) => continue,
                };
                for i in 0..n {
                    ks.proj_rows[r * n + i] = cs.a(k, i);
                }
                ks.proj_res[r] = res;
                r += 1;
            }
        }
        for j in 0..ks.len() {
            if ks.modes[j] == ContactMode::Open {
                continue;
            }
            let res = if rates { ks.velocity(j) } else { ks.gap(j) };
            ks.set_projection_row(r, j, false, res);
            r += 1;
            if rates && ks.modes[j] == ContactMode::Closed && ks.tangent(j).is_some() {
                let vt = ks.tangential_velocity(j);
                ks.set_projection_row(r, j, true, vt);
                r += 1;
            }
        }
        r
    }

    /// The longest step from (t, y) that cannot step over a contact event the
    /// error estimate would not see: an open gap closing and opening again within
    /// one step (bounded by its rate and curvature), and, where the equations
    /// depend on time itself, a resting contact's force changing while its state
    /// stands still.
    pub(crate) fn contact_step_bound(
        &mut self,
        c: &CompiledSystem,
        t: f64,
        y: &[f64],
    ) -> Result<f64, SimError> {
        let Some(cc) = &c.contacts else {
            return Ok(f64::INFINITY);
        };
        let mut bound = f64::INFINITY;
        let ks = self.ks();
        if ks.modes.contains(&ContactMode::Open) {
            self.accelerations(c, t, y)?;
            self.load_state(c, t, y);
            self.eval_contacts(c);
            let ks = self.ks();
            for j in 0..ks.len() {
                if ks.modes[j] != ContactMode::Open {
                    continue;
                }
                let a: f64 = ks
                    .jacobian(j)
                    .iter()
                    .zip(&self.qdd)
                    .map(|(a, b)| a * b)
                    .sum::<f64>()
                    + ks.acceleration_rest(j);
                bound = bound.min(gap_step(ks.gap(j), ks.velocity(j), a));
            }
        }
        if cc.time_dependent {
            for &(j, tangential) in &cc.guards {
                if self.ks().modes[j] == ContactMode::Open {
                    continue;
                }
                let d = 1e-6 * (1.0 + t.abs());
                let g0 = self.contact_guard(c, t, y, j, tangential)?;
                let ahead = self.contact_guard(c, t + d, y, j, tangential)?;
                let behind = self.contact_guard(c, t - d, y, j, tangential)?;
                let slope = (ahead - behind) / (2.0 * d);
                let curvature = (ahead - 2.0 * g0 + behind) / (d * d);
                bound = bound.min(guard_step(g0, slope, curvature));
            }
        }
        Ok(bound)
    }
}

/// Twice the time in which a gap g with rate v and curvature a, extrapolated
/// as g + v τ + a τ²/2, first closes (∞ when it does not, or closes now: that
/// root is the event machinery's): the step reaches a little past the root, where
/// it is located, and cannot step over a gap that closes and opens again.
fn gap_step(g: f64, v: f64, a: f64) -> f64 {
    let g = g.max(0.0);
    let tau = if a < 0.0 {
        (v + (v * v - 2.0 * a * g).sqrt()) / -a
    } else if v >= 0.0 {
        f64::INFINITY
    } else if a == 0.0 {
        g / -v
    } else {
        let d = v * v - 2.0 * a * g;
        if d < 0.0 {
            f64::INFINITY
        } else {
            (-v - d.sqrt()) / a
        }
    };
    if tau > 0.0 {
        2.0 * tau
    } else {
        f64::INFINITY
    }
}

/// The direction contact `j` slides in at (…, q̇) = `y` (n coordinates), if
/// its tangential velocity is more than round-off of its terms; `None` at rest
/// or without friction.
fn sliding_now(ks: &crate::contacts::ContactState, j: usize, y: &[f64], n: usize) -> Option<i8> {
    let jt = ks.tangent(j)?;
    let vt = ks.tangential_velocity(j);
    let size: f64 = jt
        .iter()
        .zip(&y[n..2 * n])
        .map(|(a, b)| (a * b).abs())
        .sum();
    (vt.abs() > 1e-9 * size.max(f64::MIN_POSITIVE)).then_some(if vt > 0.0 { 1 } else { -1 })
}

/// How finely contact `j`'s gap is resolved at (q, …) = `y`: a few units of
/// round-off of its terms (16 ε Σ |J_i q_i|). A bounce that would rise less
/// than this cannot be told from the surface (its gap's sign is noise), so the
/// contact rests: a double pendulum's tip coming to rest on the floor.
fn resolution(ks: &crate::contacts::ContactState, j: usize, y: &[f64]) -> f64 {
    let size: f64 = ks
        .jacobian(j)
        .iter()
        .zip(y)
        .map(|(a, b)| (a * b).abs())
        .sum();
    16.0 * f64::EPSILON * size
}

/// The clearance of contact `j` at (q, …) = `y`: [`CLEARANCE`] times the size of
/// its gap's terms (1 + Σ |J_i q_i|).
fn clearance(ks: &crate::contacts::ContactState, j: usize, y: &[f64]) -> f64 {
    let size: f64 = ks
        .jacobian(j)
        .iter()
        .zip(y)
        .map(|(a, b)| (a * b).abs())
        .sum();
    CLEARANCE * (1.0 + size)
}

impl crate::contacts::ContactState {
    /// The least change Δx = −Bᵀ (B Bᵀ + εI)⁻¹ r of `x` (n entries) that zeroes
    /// the `rows` loaded residuals to first order; `false` when B is zero or the
    /// solve fails.
    pub(crate) fn least_change(&mut self, rows: usize, n: usize, x: &mut [f64]) -> bool {
        let mut largest = 0.0f64;
        for p in 0..rows {
            for q in 0..rows {
                let s: f64 = (0..n)
                    .map(|i| self.proj_rows[p * n + i] * self.proj_rows[q * n + i])
                    .sum();
                self.gram[p * rows + q] = s;
            }
            largest = largest.max(self.gram[p * rows + p]);
        }
        if !(largest.is_finite() && largest > 0.0) {
            return false;
        }
        for p in 0..rows {
            self.gram[p * rows + p] += 1e-12 * largest;
        }
        if lu_solve(
            &mut self.gram[..rows * rows],
            rows,
            &mut self.proj_res[..rows],
            &mut self.perm[..rows],
        )
        .is_err()
        {
            return false;
        }
        for (i, xi) in x.iter_mut().enumerate().take(n) {
            let d: f64 = (0..rows)
                .map(|p| self.proj_rows[p * n + i] * self.proj_res[p])
                .sum();
            *xi -= d;
        }
        true
    }
}
