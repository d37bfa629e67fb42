//! The augmented solve for q̈ when the dense equations carry constraints or
//! stuck friction joints: unknowns (q̈, λ, τ),
//!
//! ```text
//! [ M   Aᵀ+L  −Jᵀ ] [q̈]   [   f    ]
//! [ A    0     0  ] [λ ] = [  −c    ]
//! [ J    0     0  ] [τ ]   [−c_lock ]
//! ```
//!
//! with A q̈ + c = 0 the constraints at the acceleration level, L the coupling of
//! friction to constraint forces, and J q̈ + c_lock = 0 a stuck joint's lock;
//! closed contacts add rows G q̈ + c_G = 0 with force columns −Hᵀ (H = G, or
//! G − μ s G_t for a contact sliding against friction), unknowns their forces.

use crate::constraints::ConstraintScratch;
use crate::linalg::{lu_solve, Singular};

/// Scratch of the augmented solve, sized for every row that can appear.
pub(crate) struct AugmentedScratch {
    matrix: Vec<f64>,
    rhs: Vec<f64>,
    perm: Vec<usize>,
}

impl AugmentedScratch {
    /// For n coordinates, `constraints` multipliers, `frictions` lockable joints
    /// and `contacts` contacts (two rows each at most).
    pub fn new(
        n: usize,
        constraints: usize,
        frictions: usize,
        contacts: usize,
    ) -> AugmentedScratch {
        let m = n + constraints + frictions + 2 * contacts;
        AugmentedScratch {
            matrix: vec![0.0; m * m],
            rhs: vec![0.0; m],
            perm: vec![0; m],
        }
    }
}

/// The locks of the stuck joints: per joint j its row J (n entries) at
/// `lock_out[j (n + 2)..]`, then the rest φ̈_rel(q̈ = 0).
pub(crate) struct Locks<'a> {
    pub lock_out: &'a [f64],
    pub modes: &'a [crate::friction::Mode],
}

impl Locks<'_> {
    /// The stuck joints, in order.
    fn stuck(&self) -> impl Iterator<Item = usize> + '_ {
        self.modes
            .iter()
            .enumerate()
            .filter(|(_, &m)| m == crate::friction::Mode::Stick)
            .map(|(j, _)| j)
    }
}

/// Closed contacts' rows: `count` rows G (n each, rows first), force columns H
/// and rests c_G; their forces come back in `out`.
pub(crate) struct Extra<'a> {
    pub rows: &'a [f64],
    pub cols: &'a [f64],
    pub rest: &'a [f64],
    pub count: usize,
    pub out: &'a mut [f64],
}

/// Solves the augmented system built from `mf` (M row by row, then f); q̈ into
/// `qdd`, λ into the constraints' scratch, the stuck joints' efforts into
/// `holding` (by joint), the closed contacts' forces into `extra.out`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve(
    s: &mut AugmentedScratch,
    n: usize,
    mf: &[f64],
    constraints: Option<&mut ConstraintScratch>,
    locks: &Locks,
    extra: Extra,
    qdd: &mut [f64],
    holding: &mut [f64],
) -> Result<(), Singular> {
    let mc = constraints.as_ref().map_or(0, |c| c.len());
    let stuck = locks.stuck().count();
    let m = n + mc + stuck + extra.count;
    let (a, rhs) = (&mut s.matrix[..m * m], &mut s.rhs[..m]);
    a.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..n {
        a[i * m..i * m + n].copy_from_slice(&mf[i * n..i * n + n]);
        rhs[i] = mf[n * n + i];
    }
    if let Some(cs) = &constraints {
        for kc in 0..mc {
            let row = n + kc;
            for i in 0..n {
                let ak = cs.a(kc, i);
                a[i * m + row] = ak + cs.coupling(i, kc);
                a[row * m + i] = ak;
            }
            rhs[row] = -cs.c(kc);
        }
    }
    for (row, j) in (n + mc..).zip(locks.stuck()) {
        let base = j * (n + 2);
        for i in 0..n {
            let jac = locks.lock_out[base + i];
            a[i * m + row] = -jac;
            a[row * m + i] = jac;
        }
        rhs[row] = -locks.lock_out[base + n];
    }
    for r in 0..extra.count {
        let row = n + mc + stuck + r;
        for i in 0..n {
            a[i * m + row] = -extra.cols[r * n + i];
            a[row * m + i] = extra.rows[r * n + i];
        }
        rhs[row] = -extra.rest[r];
    }
    lu_solve(a, m, rhs, &mut s.perm[..m])?;
    qdd.copy_from_slice(&rhs[..n]);
    if let Some(cs) = constraints {
        cs.lambda.copy_from_slice(&rhs[n..n + mc]);
    }
    for (row, j) in (n + mc..).zip(locks.stuck()) {
        holding[j] = rhs[row];
    }
    let from = n + mc + stuck;
    extra.out[..extra.count].copy_from_slice(&rhs[from..from + extra.count]);
    Ok(())
}
