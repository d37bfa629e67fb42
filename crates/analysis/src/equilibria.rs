//! Equilibria: the configurations where the system can rest (q̇ = 0, q̈ = 0,
//! inputs held constant), found by damped Newton iterations from many starting
//! points over the coordinates' ranges (an angle over one period), merged, each
//! classified by its linearization.

use crate::error::AnalysisError;
use crate::linear::{Linearization, Point};
use crate::linearize::{linearizable, linearize};
use crate::modes::{Modes, Stability};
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
    /// Its modes and stability (for a family, across it: the family's own
    /// neutral directions left out).
    pub modes: Modes,
    /// The coordinates it holds for any value of (a family: `θ = 0, X any`),
    /// by index; `q` and the linearization take them at their initial values.
    pub free: Vec<usize>,
    /// The model's cyclic coordinates (the equations do not depend on them), by
    /// index.
    pub cyclic: Vec<usize>,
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
    periodic: &[bool],
) -> Vec<(f64, f64, bool)> {
    let initial = model.initial_values();
    model
        .coordinates
        .clone()
        .iter()
        .enumerate()
        .map(|(i, c)| {
            if let Some(&(_, lo, hi)) = options.ranges.iter().find(|r| r.0 == i) {
                return (lo, hi, periodic[i]);
            }
            if periodic[i] {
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

/// What the equations at rest say about each coordinate.
struct Structure {
    /// E(q, 0, 0, u, t) per equation, with the definitions expanded.
    rest: Vec<Id>,
    /// The equations that are not identically 0 at rest.
    active: Vec<usize>,
    /// The coordinates the equations at rest depend on (solved for).
    solved: Vec<usize>,
    /// The coordinates they do not depend on: every equilibrium is a family in them.
    free: Vec<usize>,
    /// The coordinates no equation depends on.
    cyclic: Vec<usize>,
    /// Per coordinate: an angle (by its unit, or because it occurs only inside
    /// sin and cos of whole multiples of it), searched over one period and
    /// merged modulo 2π.
    periodic: Vec<bool>,
}

impl Structure {
    fn of(model: &mut Model, d: &Derivation) -> Structure {
        let coords = model.coordinates.clone();
        let e: Vec<Id> = d
            .equations
            .iter()
            .map(|&x| model.expand_definitions(x))
            .collect();
        let zero = model.cx.zero();
        let at_rest: Vec<(SymId, Id)> = coords
            .iter()
            .flat_map(|c| [(c.velocity, zero), (c.acceleration, zero)])
            .collect();
        let rest: Vec<Id> = e
            .iter()
            .map(|&x| {
                let x = model.cx.substitute(x, &at_rest);
                model.cx.simplify(x)
            })
            .collect();
        let active: Vec<usize> = (0..rest.len())
            .filter(|&i| !model.cx.is_zero(rest[i]))
            .collect();
        let in_any =
            |cx: &sym::Context, xs: &[Id], s: SymId| xs.iter().any(|&x| cx.depends_on(x, s));
        let active_rest: Vec<Id> = active.iter().map(|&i| rest[i]).collect();
        let (solved, free): (Vec<usize>, Vec<usize>) =
            (0..coords.len()).partition(|&i| in_any(&model.cx, &active_rest, coords[i].symbol));
        let cyclic = (0..coords.len())
            .filter(|&i| !in_any(&model.cx, &e, coords[i].symbol))
            .collect();
        let periodic = coords
            .iter()
            .map(|c| {
                c.dimension.is_some_and(|d| d.is_angle())
                    || (in_any(&model.cx, &e, c.symbol)
                        && e.iter()
                            .all(|&x| only_in_sin_cos(&mut model.cx, x, c.symbol)))
            })
            .collect();
        Structure {
            rest,
            active,
            solved,
            free,
            cyclic,
            periodic,
        }
    }

    /// Can the equations at rest be solved by Newton (as many as the
    /// coordinates they depend on)? Otherwise the full square system is.
    fn square(&self) -> bool {
        self.active.len() == self.solved.len()
    }
}

/// Does `s` occur in `e` only inside sin or cos of arguments that change by a
/// whole multiple of `s` (so that `e` has period 2π in `s`)?
fn only_in_sin_cos(cx: &mut sym::Context, e: Id, s: SymId) -> bool {
    let mut stack = vec![e];
    let mut seen = std::collections::HashSet::new();
    while let Some(x) = stack.pop() {
        if !seen.insert(x) || !cx.depends_on(x, s) {
            continue;
        }
        match cx.node(x).clone() {
            sym::Node::Sym(_) => return false,
            sym::Node::Fun(sym::Func::Sin | sym::Func::Cos, arg) => {
                let k = cx.diff(arg, s);
                let k = cx.simplify(k);
                let whole = cx.as_number(k).is_some_and(|q| q.to_i64().is_some());
                if !whole {
                    return false;
                }
            }
            _ => stack.extend(cx.children(x)),
        }
    }
    true
}

/// The equilibria of `d` with the inputs held at `point.u` and time at `point.t`
/// (the configuration in `point` is ignored), sorted by configuration. Where
/// the equations at rest do not depend on some coordinates (a free cart carrying
/// a pendulum: X), each equilibrium is a family in them, found in the others and
/// classified across the family; a family where the mass matrix is singular
/// (the coordinates are: a spherical pendulum at its bottom) is left out.
pub fn equilibria(
    model: &mut Model,
    d: &Derivation,
    point: &Point,
    values: &HashMap<SymId, f64>,
    options: &Options,
) -> Result<Vec<Equilibrium>, AnalysisError> {
    linearizable(d)?;
    if !d.constraints.is_empty() {
        return Err(AnalysisError::Constraints);
    }
    let n = model.coordinates.len();
    let coords = model.coordinates.clone();
    let st = Structure::of(model, d);
    let initial = model.initial_values();
    let q_initial: Vec<f64> = coords
        .iter()
        .map(|c| initial.get(&c.symbol).copied().unwrap_or(0.0))
        .collect();
    // the system solved: the equations at rest in the coordinates they depend on,
    // or (not square) all of them in every coordinate
    let (rows, unknowns, free): (Vec<usize>, Vec<usize>, Vec<usize>) = if st.square() {
        (st.active.clone(), st.solved.clone(), st.free.clone())
    } else {
        ((0..n).collect(), (0..n).collect(), Vec::new())
    };
    // E(q, 0, 0, u₀, t₀) and its Jacobian, compiled in the unknowns
    let mut bind_values: HashMap<SymId, f64> = values.clone();
    for &i in &free {
        bind_values.insert(coords[i].symbol, q_initial[i]);
    }
    for (k, u) in model.inputs.clone().iter().enumerate() {
        let v = point
            .u
            .get(k)
            .map(|&e| model.cx.eval(e, &|s| values.get(&s).copied()))
            .unwrap_or(0.0);
        bind_values.insert(u.symbol, v);
        if let Some(du) = model.cx.derivative_symbol_of(u.symbol) {
            bind_values.insert(du, 0.0);
        }
    }
    let t0 = model.cx.eval(point.t, &|s| values.get(&s).copied());
    bind_values.insert(model.cx.time(), t0);
    let mut exprs: Vec<Id> = rows.iter().map(|&i| st.rest[i]).collect();
    for &i in &rows {
        for &j in &unknowns {
            let jac = model.cx.diff(st.rest[i], coords[j].symbol);
            exprs.push(model.cx.simplify(jac));
        }
    }
    let slots: HashMap<SymId, usize> = unknowns
        .iter()
        .enumerate()
        .map(|(k, &i)| (coords[i].symbol, k))
        .collect();
    let program = Program::compile(&model.cx, &exprs, &|s| {
        if let Some(&i) = slots.get(&s) {
            Some(Binding::Input(i))
        } else {
            bind_values.get(&s).map(|&v| Binding::Value(v))
        }
    })
    .map_err(|err| AnalysisError::Missing(format!("equilibria: {err}")))?;
    let m = unknowns.len();
    let mut regs = program.registers();
    let mut out = vec![0.0; program.output_count()];
    let mut evaluate = |q: &[f64], out: &mut Vec<f64>| -> (DVector<f64>, DMatrix<f64>) {
        program.eval(q, &mut regs, out);
        let r = DVector::from_fn(m, |i, _| out[i]);
        let j = DMatrix::from_fn(m, m, |i, k| out[m + i * m + k]);
        (r, j)
    };
    let all_ranges = ranges(model, values, options, &st.periodic);
    let ranges: Vec<(f64, f64, bool)> = unknowns.iter().map(|&i| all_ranges[i]).collect();
    let initial_unknowns: Vec<f64> = unknowns.iter().map(|&i| q_initial[i]).collect();
    let found = if m == 0 {
        // nothing to solve: every configuration is at rest
        vec![Vec::new()]
    } else {
        search(
            &mut evaluate,
            &mut out,
            &ranges,
            initial_unknowns,
            options.starts,
        )
    };
    let mut out_list = Vec::new();
    for solved in found {
        let mut q = q_initial.clone();
        for (k, &i) in unknowns.iter().enumerate() {
            q[i] = solved[k];
        }
        let exact: Vec<Id> = (0..n)
            .map(|i| exact_value(model, q[i], all_ranges[i].2))
            .collect();
        let mut p = point.clone();
        p.q = exact.clone();
        let zero = model.cx.zero();
        p.qd = vec![zero; n];
        let lin = match linearize(model, d, &p, &[], values) {
            Ok(lin) => lin,
            // where the coordinates themselves are singular (a spherical
            // pendulum's bottom, every azimuth) there is no linearization in them
            Err(AnalysisError::SingularMass) if !free.is_empty() => continue,
            Err(e) => return Err(e),
        };
        let m = crate::modes::modes_across(&lin, free.len());
        out_list.push(Equilibrium {
            q,
            exact,
            linearization: lin,
            modes: m,
            free: free.clone(),
            cyclic: st.cyclic.clone(),
        });
    }
    Ok(out_list)
}

/// The roots of E from the initial configuration and from a grid (few unknowns)
/// or a scattering (many) over `ranges`, periodic ones wrapped and merged modulo
/// 2π, sorted.
fn search(
    evaluate: &mut Evaluate,
    out: &mut Vec<f64>,
    ranges: &[(f64, f64, bool)],
    initial: Vec<f64>,
    count: usize,
) -> Vec<Vec<f64>> {
    let n = ranges.len();
    let mut starts: Vec<Vec<f64>> = vec![initial];
    let per = (count as f64).powf(1.0 / n as f64).floor().max(2.0) as usize;
    if count == 0 {
        // only the initial configuration
    } else if per.pow(n as u32) <= count.max(4) && n <= 8 {
        let total = per.pow(n as u32);
        for k in 0..total {
            let mut idx = k;
            let mut s = Vec::with_capacity(n);
            for &(lo, hi, _) in ranges {
                let j = idx % per;
                idx /= per;
                s.push(lo + (hi - lo) * (j as f64 + 0.5) / per as f64);
            }
            starts.push(s);
        }
    } else {
        let mut rng = sim::Rng(0x9e37_79b9_7f4a_7c15);
        for _ in 0..count {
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
        let Some(q) = newton(evaluate, out, s) else {
            continue;
        };
        let q: Vec<f64> = q
            .iter()
            .zip(ranges)
            .map(|(&x, &(_, _, periodic))| if periodic { wrap(x) } else { x })
            .collect();
        let same = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .zip(ranges)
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
    found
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
    // each equation judged on its own scale: a far start (X = 1e12 with a
    // spring on X) must not loosen the test of the others
    let scale: Vec<f64> = r.iter().map(|v| 1.0 + v.abs()).collect();
    for _ in 0..100 {
        if !r.iter().all(|v| v.is_finite()) {
            return None;
        }
        if r.iter().zip(&scale).all(|(v, s)| v.abs() <= 1e-12 * s) {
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
