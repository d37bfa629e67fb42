//! Is M positive definite? Sampled numerically around the model's initial
//! state, where the model is meant to be used: a model may be defined only on part
//! of its configuration space (a square root of L² − q², a bar that must not
//! fold), and M is not checked where the model is undefined (a body's position
//! or an entry of M is not a finite number).

use crate::bind::Settings;
use crate::error::SetupError;
use crate::linalg::cholesky_solve;
use crate::system::System;
use mech::{Derivation, Model};

/// What [`definiteness`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct Definiteness {
    /// Sampled states at which M was finite and passed a Cholesky factorization.
    pub positive: usize,
    /// Sampled states at which M was finite (and so was checked).
    pub checked: usize,
    /// Sampled states at which M was undefined (not checked).
    pub undefined: usize,
    /// Each coordinate was sampled within ± this of its initial value.
    pub radius: f64,
    /// The initial configuration the samples were taken around.
    pub center: Vec<(String, f64)>,
}

impl Definiteness {
    /// Was M positive definite at every state where it is defined?
    pub fn holds(&self) -> bool {
        self.positive == self.checked && self.checked > 0
    }
}

/// A small deterministic generator (xorshift), so that checks and searches
/// are reproducible.
///
/// ```
/// let mut a = sim::Rng(7);
/// let mut b = sim::Rng(7);
/// let x = a.next();
/// assert!((0.0..1.0).contains(&x) && x == b.next());
/// ```
pub struct Rng(pub u64);

impl Rng {
    /// The next value, uniform in [0, 1).
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Samples M at `samples` configurations q₀ + δ, δᵢ uniform in [−r, r], starting
/// with r = 1 and halving r (up to ten times) while M is undefined at more than
/// half of the samples. Parameters without a value take fixed values in [0.5, 2];
/// inputs without a definition are 0.
///
/// ```
/// let mut f = model::read_model("p.lag", "parameter L = 1\ncoordinate q = 0.2\nparticle p mass 1 at (q, sqrt(L^2 - q^2))").unwrap();
/// let d = mech::derive(&mut f.model).unwrap();
/// let r = sim::definiteness(&mut f.model, &d, 32).unwrap();
/// assert!(r.holds());
/// assert!(r.undefined > 0); // beyond |q| = L the model is undefined: not checked there
/// ```
pub fn definiteness(
    model: &mut Model,
    d: &Derivation,
    samples: usize,
) -> Result<Definiteness, SetupError> {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let known = model.parameter_values(&[]);
    let mut settings = Settings {
        unconstrained_start: true,
        ..Settings::default()
    };
    for p in model.parameters.clone() {
        if !known.contains_key(&p.symbol) {
            let name = model.cx.symbol(p.symbol).name.clone();
            settings.parameters.push((name, 0.5 + 1.5 * rng.next()));
        }
    }
    for i in model.inputs.clone() {
        if i.definition.is_none() {
            let name = model.cx.symbol(i.symbol).name.clone();
            let zero = model.cx.zero();
            settings.inputs.push((name, zero));
        }
    }
    let mut sys = System::compile(model, d, &settings)?;
    let n = sys.n();
    let center: Vec<f64> = sys.initial()[..n].to_vec();
    let mut m = vec![0.0; n * n];
    let mut places = vec![0.0; 3 * sys.body_count()];
    let mut q = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    let samples = samples.max(1);
    let mut radius = 1.0;
    let mut result = None;
    for _ in 0..=10 {
        let (mut positive, mut checked, mut undefined) = (0, 0, 0);
        for _ in 0..samples {
            for (qi, c) in q.iter_mut().zip(&center) {
                *qi = c + radius * (2.0 * rng.next() - 1.0);
            }
            sys.mass_matrix(0.0, &q, &mut m);
            sys.body_positions(0.0, &q, &mut places);
            if m.iter().chain(&places).any(|v| !v.is_finite()) {
                undefined += 1;
                continue;
            }
            checked += 1;
            rhs.iter_mut().for_each(|v| *v = 1.0);
            if cholesky_solve(&mut m, n, &mut rhs).is_ok() {
                positive += 1;
            }
        }
        result = Some(Definiteness {
            positive,
            checked,
            undefined,
            radius,
            center: sys
                .coordinates()
                .iter()
                .cloned()
                .zip(center.iter().copied())
                .collect(),
        });
        if 2 * undefined <= samples {
            break;
        }
        radius /= 2.0;
    }
    Ok(result.unwrap_or_else(|| unreachable!("the loop runs at least once")))
}
