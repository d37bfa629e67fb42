//! `check`: the Lagrange equations against the independent Newton–Euler ones, and
//! properties the mass matrix must have.

use crate::derive::Derivation;
use crate::model::Model;
use crate::newton_euler::newton_euler_equations;
use sym::{Id, SymId, SymbolKind};

/// The comparison of one equation.
#[derive(Clone, Debug)]
pub struct EquationCheck {
    /// The coordinate whose equation it is.
    pub coordinate: String,
    /// The Newton–Euler equation.
    pub newton_euler: Id,
    /// Lagrange − Newton–Euler, simplified (0 when they agree).
    pub difference: Id,
    /// Did the difference reduce to 0?
    pub agrees: bool,
}

/// Everything `check` found.
#[derive(Clone, Debug)]
pub struct CheckReport {
    /// One entry per coordinate.
    pub equations: Vec<EquationCheck>,
    /// Is M symmetric? (`None` when friction makes it non-symmetric by design.)
    pub symmetric: Option<bool>,
    /// Number of sampled states at which M was positive definite, out of how many
    /// (`None` when not required).
    pub positive_definite: Option<(usize, usize)>,
}

impl CheckReport {
    /// Do both derivations agree and does M have the properties it must?
    pub fn passed(&self) -> bool {
        self.equations.iter().all(|e| e.agrees)
            && self.symmetric.unwrap_or(true)
            && self.positive_definite.is_none_or(|(ok, n)| ok == n)
    }
}

/// Options of [`check`] (perturbations exist to test the checker itself).
#[derive(Clone, Debug, Default)]
pub struct CheckOptions {
    /// Replace bodies' inertias in the Newton–Euler path only.
    pub inertia_override: Vec<(usize, Id)>,
    /// Number of random states for the positive-definiteness test.
    pub samples: usize,
}

/// Compares `derivation` with an independent Newton–Euler derivation of `model`.
pub fn check(model: &mut Model, derivation: &Derivation, options: &CheckOptions) -> CheckReport {
    let ne = newton_euler_equations(model, derivation, &options.inertia_override);
    let equations = derivation
        .equations
        .iter()
        .zip(ne)
        .enumerate()
        .map(|(i, (&el, en))| {
            let d = model.cx.sub(el, en);
            let d = model.expand_definitions(d);
            let difference = model.cx.simplify(d);
            EquationCheck {
                coordinate: model.cx.symbol(model.coordinates[i].symbol).name.clone(),
                newton_euler: en,
                difference,
                agrees: model.cx.is_zero(difference),
            }
        })
        .collect();
    let friction = !derivation.frictions.is_empty();
    let symmetric = (!friction).then_some(derivation.symmetric);
    let positive_definite = (!friction).then(|| {
        let n = options.samples.max(1);
        (
            positive_definite_samples(model, &derivation.mass_matrix, n),
            n,
        )
    });
    CheckReport {
        equations,
        symmetric,
        positive_definite,
    }
}

/// A small deterministic generator (xorshift), so that checks are reproducible.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Numeric values of the parameters given in the model (definitions expanded).
pub fn parameter_values(model: &mut Model) -> Vec<(SymId, f64)> {
    let mut out: Vec<(SymId, f64)> = Vec::new();
    for p in model.parameters.clone() {
        if let Some(v) = p.value {
            let v = model.expand_definitions(v);
            let known = out.clone();
            let x = model
                .cx
                .eval(v, &|s| known.iter().find(|(k, _)| *k == s).map(|&(_, v)| v));
            out.push((p.symbol, x));
        }
    }
    out
}

/// At how many of `n` random configurations M passes a Cholesky factorization.
/// Parameters without a value get random values in [0.5, 2].
fn positive_definite_samples(model: &mut Model, mass: &[Vec<Id>], n: usize) -> usize {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let known = parameter_values(model);
    let expanded: Vec<Vec<Id>> = mass
        .iter()
        .map(|row| row.iter().map(|&e| model.expand_definitions(e)).collect())
        .collect();
    let mut ok = 0;
    for _ in 0..n {
        let mut values: Vec<f64> = vec![f64::NAN; model.cx.symbol_count()];
        for (s, sym) in model.cx.symbols() {
            values[s.index()] = match sym.kind {
                SymbolKind::Coordinate | SymbolKind::Time => -3.0 + 6.0 * rng.next(),
                _ => 0.5 + 1.5 * rng.next(),
            };
        }
        for &(s, v) in &known {
            values[s.index()] = v;
        }
        let m: Vec<Vec<f64>> = expanded
            .iter()
            .map(|row| {
                row.iter()
                    .map(|&e| model.cx.eval(e, &|s| Some(values[s.index()])))
                    .collect()
            })
            .collect();
        if cholesky_ok(&m) {
            ok += 1;
        }
    }
    ok
}

fn cholesky_ok(a: &[Vec<f64>]) -> bool {
    let n = a.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = a[i][i] - s;
                if d.is_nan() || d <= 0.0 {
                    return false;
                }
                l[i][i] = d.sqrt();
            } else {
                l[i][j] = (a[i][j] - s) / l[j][j];
            }
        }
    }
    true
}
