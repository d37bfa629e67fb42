//! Equilibria: the configurations where the system can rest (q̇ = 0, q̈ = 0,
//! inputs held constant), found by damped Newton iterations from many starting
//! points over the coordinates' ranges (an angle over one period), merged, each
//! classified by its linearization.

use crate::error::AnalysisError;
use crate::linearize::{linearizable, linearize, Linearization, Point};
use crate::modes::{modes, Modes, Stability};
use mech::{Derivation, Model};
use nalgebra::{DMatrix, DVector};
use sim::{Binding, Program};
use std::collections::HashMap;
use std::f64::consts::PI;
use sym::{Id, SymId};

/// How to search.
#[derive(Clone, Debug)]
pub struct Options {
    /// Search ranges by coordinate index (overriding the defaults).
    pub ranges: Vec<(usize, f64, f64)>,
    /// How many starting points at most, beside the initial configuration
    /// (0: from the initial configuration alone).
    pub starts: usize,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            ranges: Vec::new(),
            starts: 256,
        }
    }
}

/// One equilibrium.
#[derive(Clone, Debug)]
pub struct Equilibrium {
    /// q, numerically (angles in (−π, π]).
    pub q: Vec<f64>,
    /// q as exact expressions where a value is recognized (0, multiples of
    /// π/12, simple fractions), else the double's exact value.
    pub exact: Vec<Id>,
    /// The linearization there.
    pub linearization: Linearization,
    /// Its modes and stability.
    pub modes: Modes,
}

impl Equilibrium {
    /// Its stability.
    pub fn stability(&self) -> Stability {
        self.modes.stability
    }
}

/// Where each coordinate is searched: (low, high, periodic).
fn ranges(
    model: &mut Model,
    values: &HashMap<SymId, f64>,
    options: &Options,
) -> Vec<(f64, f64, bool)> {
    let initial = model.initial_values();
    model
        .coordinates
        .clone()
        .iter()
        .enumerate()
        .map(|(i, c)| {
            if let Some(&(_, lo, hi)) = options.ranges.iter().find(|r| r.0 == i) {
                return (lo, hi, false);
            }
            if c.dimension.is_some_and(|d| d.is_angle()) {
                return (-PI, PI, true);
            }
            // a length (or other): ten times the largest parameter of its
            // dimension, or of the initial value, around the initial value
            let q0 = initial.get(&c.symbol).copied().unwrap_or(0.0);
            let mut size = q0.abs().max(1e-3);
            if let Some(d) = c.dimension {
                for p in &model.parameters {
                    if p.dimension == Some(d) {
                        if let Some(v) = values.get(&p.symbol) {
                            size = size.max(v.abs());
                        }
                    }
                }
            } else {
                size = size.max(1.0);
            }
            (q0 - 10.0 * size, q0 + 10.0 * size, false)
        })
        .collect()
}

/// Recognizes 0, multiples of π/12 and fractions with small denominators.
fn exact_value(model: &mut Model, x: f64, periodic: bool) -> Id {
    if x.abs() < 1e-10 {
        return model.cx.zero();
    }
    if periodic {
        let k = x / (PI / 12.0);
        if (k - k.round()).abs() < 1e-8 {
            let pi = model.cx.lookup("pi").map(|s| model.cx.sym(s));
            if let Some(pi) = pi {
                let q = model.cx.frac(k.round() as i64, 12);
                return model.cx.mul2(q, pi);
            }
        }
    }
    for den in 1..=12i64 {
        let n = x * den as f64;
        if (n - n.round()).abs() < 1e-9 * (1.0 + x.abs()) {
            return model.cx.frac(n.round() as i64, den);
        }
    }
    let q = sym::Rational::from_f64(x).unwrap_or(sym::Rational::ZERO);
    model.cx.num(q)
}

/// The equilibria of `d` with the inputs held at `point.u` and time at `point.t`
/// (the configuration in `point` is ignored), sorted by configuration.
pub fn equilibria(
    model: &mut Model,
    d: &Derivation,
    point: &Point,
    values: &HashMap<SymId, f64>,
    options: &Options,
) -> Result<Vec<Equilibrium>, AnalysisError> {
    linearizable(d)?;
    let n = model.coordinates.len();
    let coords = model.coordinates.clone();
    // E(q, 0, 0, u₀, t₀) and its Jacobian ∂E/∂q, compiled in q
    let mut bind_values: HashMap<SymId, f64> = values.clone();
    for c in &coords {
        bind_values.insert(c.velocity, 0.0);
        bind_values.insert(c.acceleration, 0.0);
    }
    let inputs: Vec<SymId> = model.inputs.iter().map(|i| i.symbol).collect();
    for (k, &u) in inputs.iter().enumerate() {
        let v = point
            .u
            .get(k)
            .map(|&e| model.cx.eval(e, &|s| values.get(&s).copied()))
            .unwrap_or(0.0);
        bind_values.insert(u, v);
        if let Some(du) = model.cx.derivative_symbol_of(u) {
            bind_values.insert(du, 0.0);
        }
    }
    let t0 = model.cx.eval(point.t, &|s| values.get(&s).copied());
    bind_values.insert(model.cx.time(), t0);
    let e: Vec<Id> = d
        .equations
        .iter()
        .map(|&x| model.expand_definitions(x))
        .collect();
    let mut exprs = e.clone();
    for &ei in &e {
        for c in &coords {
            let j = model.cx.diff(ei, c.symbol);
            exprs.push(model.cx.simplify(j));
        }
    }
    let slots: HashMap<SymId, usize> = coords
        .iter()
        .enumerate()
        .map(|(i, c)| (c.symbol, i))
        .collect();
    let program = Program::compile(&model.cx, &exprs, &|s| {
        if let Some(&i) = slots.get(&s) {
            Some(Binding::Input(i))
        } else {
            bind_values.get(&s).map(|&v| Binding::Value(v))
        }
    })
    .map_err(|err| AnalysisError::Missing(format!("equilibria: {err}")))?;
    let mut regs = program.registers();
    let mut out = vec![0.0; program.output_count()];
    let mut evaluate = |q: &[f64], out: &mut Vec<f64>| -> (DVector<f64>, DMatrix<f64>) {
        program.eval(q, &mut regs, out);
        let r = DVector::from_fn(n, |i, _| out[i]);
        let j = DMatrix::from_fn(n, n, |i, k| out[n + i * n + k]);
        (r, j)
    };
    let ranges = ranges(model, values, options);
    // starting points: the initial configuration, then a grid (few coordinates)
    // or a scattering (many)
    let initial = model.initial_values();
    let mut starts: Vec<Vec<f64>> = vec![coords
        .iter()
        .map(|c| initial.get(&c.symbol).copied().unwrap_or(0.0))
        .collect()];
    let per = (options.starts as f64)
        .powf(1.0 / n as f64)
        .floor()
        .max(2.0) as usize;
    if options.starts == 0 {
        // only the initial configuration
    } else if per.pow(n as u32) <= options.starts.max(4) && n <= 8 {
        let total = per.pow(n as u32);
        for k in 0..total {
            let mut idx = k;
            let mut s = Vec::with_capacity(n);
            for &(lo, hi, _) in &ranges {
                let j = idx % per;
                idx /= per;
                s.push(lo + (hi - lo) * (j as f64 + 0.5) / per as f64);
            }
            starts.push(s);
        }
    } else {
        let mut rng = sim::Rng(0x9e37_79b9_7f4a_7c15);
        for _ in 0..options.starts {
            starts.push(
                ranges
                    .iter()
                    .map(|&(lo, hi, _)| lo + (hi - lo) * rng.next())
                    .collect(),
            );
        }
    }
    let mut found: Vec<Vec<f64>> = Vec::new();
    for s in starts {
        let Some(q) = newton(&mut evaluate, &mut out, s) else {
            continue;
        };
        let q: Vec<f64> = q
            .iter()
            .zip(&ranges)
            .map(|(&x, &(_, _, periodic))| if periodic { wrap(x) } else { x })
            .collect();
        let same = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .zip(&ranges)
                .all(|((x, y), &(_, _, periodic))| {
                    let d = if periodic {
                        wrap(x - y).abs()
                    } else {
                        (x - y).abs()
                    };
                    d <= 1e-7 * (1.0 + x.abs())
                })
        };
        if !found.iter().any(|f| same(f, &q)) {
            found.push(q);
        }
    }
    found.sort_by(|a, b| {
        a.iter()
            .zip(b)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut out_list = Vec::new();
    for q in found {
        let exact: Vec<Id> = q
            .iter()
            .zip(&ranges)
            .map(|(&x, &(_, _, periodic))| exact_value(model, x, periodic))
            .collect();
        let mut p = point.clone();
        p.q = exact.clone();
        let zero = model.cx.zero();
        p.qd = vec![zero; n];
        let lin = linearize(model, d, &p, &[], values)?;
        let m = modes(&lin);
        out_list.push(Equilibrium {
            q,
            exact,
            linearization: lin,
            modes: m,
        });
    }
    Ok(out_list)
}

/// x in (−π, π].
fn wrap(x: f64) -> f64 {
    let y = (x + PI).rem_euclid(2.0 * PI) - PI;
    if y <= -PI + 1e-12 {
        y + 2.0 * PI
    } else {
        y
    }
}

/// E(q) and ∂E/∂q at q (the scratch buffer is the program's outputs).
type Evaluate<'a> = dyn FnMut(&[f64], &mut Vec<f64>) -> (DVector<f64>, DMatrix<f64>) + 'a;

/// Damped Newton on E(q) = 0; `None` when it does not converge.
fn newton(evaluate: &mut Evaluate, out: &mut Vec<f64>, start: Vec<f64>) -> Option<Vec<f64>> {
    let mut q = DVector::from_vec(start);
    let (mut r, mut j) = evaluate(q.as_slice(), out);
    let scale = 1.0 + r.amax();
    for _ in 0..100 {
        if !r.iter().all(|v| v.is_finite()) {
            return None;
        }
        if r.amax() <= 1e-12 * scale {
            // a last step to round-off
            if let Some(step) = j.clone().lu().solve(&r) {
                let q2 = &q - step;
                let (r2, _) = evaluate(q2.as_slice(), out);
                if r2.amax() <= r.amax() {
                    q = q2;
                }
            }
            return Some(q.iter().copied().collect());
        }
        let step = j.clone().lu().solve(&r)?;
        let mut alpha = 1.0;
        let norm = r.norm();
        let mut accepted = false;
        for _ in 0..30 {
            let trial = &q - &step * alpha;
            let (rt, jt) = evaluate(trial.as_slice(), out);
            if rt.iter().all(|v| v.is_finite()) && rt.norm() < norm {
                q = trial;
                r = rt;
                j = jt;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            return None;
        }
    }
    None
}
