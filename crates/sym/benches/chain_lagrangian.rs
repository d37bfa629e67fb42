//! Builds the Lagrangian of an N-link pendulum on a spring-mounted cart from sym
//! primitives and differentiates it into Lagrange's equations, for N = 1…20.
//! Prints wall time and arena node counts. Run with
//! `cargo bench -p lagrange-sym --bench chain_lagrangian` (add `-- 1 5 10 20` to
//! choose the N values).

use std::time::Instant;
use sym::{Context, Id, Rational};

struct Timing {
    build_s: f64,
    derive_s: f64,
    nodes: usize,
    equation_terms: usize,
}

fn chain(n: usize) -> Timing {
    let start = Instant::now();
    let mut cx = Context::new();
    let x = cx.coordinate("X");
    let thetas: Vec<Id> = (1..=n)
        .map(|i| cx.coordinate(&format!("theta{i}")))
        .collect();
    let big_m = cx.parameter("M");
    let k = cx.parameter("k");
    let g = cx.parameter("g");
    let half = cx.frac(1, 2);
    let xd = cx.time_derivative(x);
    let xd2 = cx.powi(xd, 2);
    let x2 = cx.powi(x, 2);
    let mut t_terms = vec![cx.mul(&[half, big_m, xd2])];
    let mut v_terms = vec![cx.mul(&[half, k, x2])];
    let (mut jx, mut jy) = (x, cx.zero());
    for (i, &th) in thetas.iter().enumerate() {
        let m = cx.parameter(&format!("m{}", i + 1));
        let l = cx.parameter(&format!("l{}", i + 1));
        let s = cx.sin(th);
        let c = cx.cos(th);
        let hl = cx.mul2(half, l);
        let dx = cx.mul2(hl, s);
        let dy = cx.mul2(hl, c);
        let gx = cx.add2(jx, dx);
        let gy = cx.sub(jy, dy);
        let vx = cx.time_derivative(gx);
        let vy = cx.time_derivative(gy);
        let vx2 = cx.powi(vx, 2);
        let vy2 = cx.powi(vy, 2);
        let v2 = cx.add2(vx2, vy2);
        t_terms.push(cx.mul(&[half, m, v2]));
        let l2 = cx.powi(l, 2);
        let w = cx.time_derivative(th);
        let w2 = cx.powi(w, 2);
        let inertia = cx.scale(Rational::new(1, 24), l2);
        t_terms.push(cx.mul(&[inertia, m, w2]));
        v_terms.push(cx.mul(&[m, g, gy]));
        let ldx = cx.mul2(l, s);
        let ldy = cx.mul2(l, c);
        jx = cx.add2(jx, ldx);
        jy = cx.sub(jy, ldy);
    }
    let t = cx.add(&t_terms);
    let v = cx.add(&v_terms);
    let lag = cx.sub(t, v);
    let lag = cx.simplify(lag);
    let build_s = start.elapsed().as_secs_f64();

    let start = Instant::now();
    let coords: Vec<Id> = std::iter::once(x).chain(thetas.iter().copied()).collect();
    let mut equation_terms = 0;
    for &q in &coords {
        let qs = cx.as_symbol(q).expect("coordinate symbol");
        let qd = cx.time_derivative(q);
        let qds = cx.as_symbol(qd).expect("velocity symbol");
        let p = cx.diff(lag, qds);
        let dp = cx.time_derivative(p);
        let dq = cx.diff(lag, qs);
        let eq = cx.sub(dp, dq);
        let eq = cx.simplify(eq);
        equation_terms += cx.children(eq).len();
    }
    Timing {
        build_s,
        derive_s: start.elapsed().as_secs_f64(),
        nodes: cx.node_count(),
        equation_terms,
    }
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let ns = if args.is_empty() {
        (1..=20).collect()
    } else {
        args
    };
    println!("| N | build L (ms) | Lagrange terms (ms) | total (ms) | arena nodes | terms in equations |");
    println!("|---|---|---|---|---|---|");
    for n in ns {
        let t = chain(n);
        println!(
            "| {n} | {:.2} | {:.2} | {:.2} | {} | {} |",
            t.build_s * 1e3,
            t.derive_s * 1e3,
            (t.build_s + t.derive_s) * 1e3,
            t.nodes,
            t.equation_terms
        );
    }
}
