//! `bench/compare`: our side and the peers' side of the benchmarks in one run,
//! for the N-link pendulum on a spring-mounted cart; writes bench/RESULTS.md.
//! The peers: SymPy's KanesMethod (the strongest SymPy route) and
//! LagrangesMethod, lambdified for SciPy's `solve_ivp`; KanesMethod's M and f
//! jitted by numba and compiled by PyDy's Cython backend; a hand-written C
//! right-hand side of the chain, dense and O(N) recursive
//! (`bench/peer/chain_rhs.c`).
//!
//! cargo run --release -p lagrange-bench --bin compare -- [--sympy 1,2,4,8]
//!     [--ours 1,2,4,8,10,20,50,100] [--rounds 3] [--out bench/RESULTS.md]
//!     [--peer bench/peer] [--python python3] [--limit 600] [--no-sympy]
//!     [--lagrange target/release/lagrange]
//!
//! Both sides are repeated the same number of times in alternating rounds
//! (ours, then the peer, then ours again …) and reported as medians with their
//! range. The peer side is checked before anything runs, and RESULTS.md is
//! replaced only when both sides ran and agree: a missing peer, a Python without
//! SymPy, NumPy or SciPy, or a peer run that fails leaves it as it was and exits
//! non-zero.

use lagrange_bench::{
    hand_rhs_n1, live_bytes, peak_bytes, per_call, reset_peak, CountingAllocator,
};
use serde_json::Value;
use sim::{Method, Options, RhsChoice, Settings, System, VecSink};
use std::fmt::Write as _;
use std::process::Command;
use std::time::Instant;

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

/// Above this many links the dense symbolic derivation is not run (it takes
/// minutes); the recursive right-hand side needs none.
const DENSE_MAX: usize = 50;
/// Above this many links the dense program is not compiled to C (the C compile
/// alone takes tens of seconds).
const DENSE_NATIVE_MAX: usize = 20;

/// A median with the range of the values it came from.
#[derive(Clone, Copy, Debug)]
struct Stat {
    median: f64,
    min: f64,
    max: f64,
}

fn stat(mut v: Vec<f64>) -> Option<Stat> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(Stat {
        median: v[v.len() / 2],
        min: v[0],
        max: v[v.len() - 1],
    })
}

struct Ours {
    n: usize,
    derive: Vec<f64>,
    peak_mb: Option<f64>,
    cse_ops: Option<usize>,
    dense_ops: Option<usize>,
    recursive_ops: usize,
    compile_s: Option<f64>,
    dense_us: Option<f64>,
    dense_native_us: Option<f64>,
    dense_jit_us: Option<f64>,
    dense_jit_s: Option<f64>,
    recursive_us: f64,
    recursive_native_us: Option<f64>,
    /// The system C compiler's time for the dense and the recursive program.
    dense_cc_s: Option<f64>,
    recursive_cc_s: Option<f64>,
    auto_kind: Option<&'static str>,
    sim: Vec<f64>,
    sim_native_s: Option<f64>,
    sim_evals: Option<u64>,
    sim_steps: Option<u64>,
    qdd_at_y0: Vec<f64>,
    dense_vs_recursive: Option<f64>,
    end_to_end: Vec<f64>,
}

fn chain_text(n: usize) -> String {
    model::generate::chain(n)
}

/// One timed derivation to M and f, with the peak memory it took.
fn derive_once(text: &str) -> (f64, usize) {
    let base = live_bytes();
    reset_peak();
    let t0 = Instant::now();
    let mut f = model::read_model("chain.lag", text).expect("generated model reads");
    let d = mech::derive(&mut f.model).expect("derives");
    let s = t0.elapsed().as_secs_f64();
    let peak = peak_bytes().saturating_sub(base);
    drop((f, d));
    (s, peak)
}

fn timed_rhs(sys: &mut System, y0: &[f64]) -> f64 {
    per_call(
        || {
            sys.accelerations(0.3, y0).expect("evaluates");
            std::hint::black_box(sys.qdd());
        },
        0.2,
        5,
    ) * 1e6
}

fn simulate_opts() -> Options {
    Options {
        t_end: 10.0,
        dt_out: 10.0,
        rtol: 1e-8,
        atol: 1e-10,
        method: Method::DOPRI5,
        ..Options::default()
    }
}

/// Our side of N links, except the derivation rounds and the end-to-end runs,
/// which alternate with the peers'.
fn ours(n: usize) -> Ours {
    let text = chain_text(n);
    let mut o = Ours {
        n,
        derive: Vec::new(),
        peak_mb: None,
        cse_ops: None,
        dense_ops: None,
        recursive_ops: 0,
        compile_s: None,
        dense_us: None,
        dense_native_us: None,
        dense_jit_us: None,
        dense_jit_s: None,
        recursive_us: 0.0,
        recursive_native_us: None,
        dense_cc_s: None,
        recursive_cc_s: None,
        auto_kind: None,
        sim: Vec::new(),
        sim_native_s: None,
        sim_evals: None,
        sim_steps: None,
        qdd_at_y0: Vec::new(),
        dense_vs_recursive: None,
        end_to_end: Vec::new(),
    };
    // the recursive right-hand side, straight from the model
    let mut f = model::read_model("chain.lag", &text).expect("reads");
    let mut rec = sim::Recursive::from_model(&mut f.model, &[]).expect("the chain is a tree");
    let mut scratch = rec.scratch();
    o.recursive_ops = rec.program().operation_count();
    let dof = n + 1;
    let mut inputs = vec![0.3];
    inputs.extend(chain_initial(n));
    let mut qdd = vec![0.0; dof];
    o.recursive_us = per_call(
        || {
            rec.accelerations(&mut scratch, &inputs, &mut qdd)
                .expect("evaluates");
            std::hint::black_box(&qdd);
        },
        0.2,
        5,
    ) * 1e6;
    rec.accelerations(&mut scratch, &inputs, &mut qdd)
        .expect("evaluates");
    o.qdd_at_y0 = qdd.clone();
    if let Ok((_, took)) = rec.use_native(&codegen::native_source, None) {
        o.recursive_cc_s = Some(took.as_secs_f64());
        o.recursive_native_us = Some(
            per_call(
                || {
                    rec.accelerations(&mut scratch, &inputs, &mut qdd)
                        .expect("evaluates");
                    std::hint::black_box(&qdd);
                },
                0.2,
                5,
            ) * 1e6,
        );
    }
    simulate_as_simulate_does(&text, &mut o);
    if n > DENSE_MAX {
        return o;
    }
    // the dense side, from the Lagrange derivation
    let (_, peak) = derive_once(&text);
    o.peak_mb = Some(peak as f64 / 1048576.0);
    let d = mech::derive(&mut f.model).expect("derives");
    let outputs: Vec<sym::Id> = d
        .mass_matrix
        .iter()
        .flatten()
        .chain(d.forcing.iter())
        .copied()
        .collect();
    let cse = f.model.cx.cse(&outputs);
    o.cse_ops = Some(f.model.cx.cse_operation_count(&cse));
    let dense_settings = Settings {
        rhs: RhsChoice::Dense,
        ..Settings::default()
    };
    let t0 = Instant::now();
    let mut dense = System::compile(&mut f.model, &d, &dense_settings).expect("compiles");
    o.compile_s = Some(t0.elapsed().as_secs_f64());
    o.dense_ops = Some(dense.operation_count());
    let mut y0 = dense.initial().to_vec();
    y0.push(0.0);
    o.dense_us = Some(timed_rhs(&mut dense, &y0));
    dense.accelerations(0.3, &y0).expect("evaluates");
    o.dense_vs_recursive = Some(
        dense
            .qdd()
            .iter()
            .zip(&o.qdd_at_y0)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max),
    );
    let mut jitted = System::compile(&mut f.model, &d, &dense_settings).expect("compiles");
    if let Ok(took) = jitted.use_jit() {
        o.dense_jit_s = Some(took.as_secs_f64());
        o.dense_jit_us = Some(timed_rhs(&mut jitted, &y0));
    }
    let built = (n <= DENSE_NATIVE_MAX)
        .then(|| dense.use_native(&codegen::native_source, None).ok())
        .flatten();
    if let Some((_, took)) = built {
        o.dense_cc_s = Some(took.as_secs_f64());
        o.dense_native_us = Some(timed_rhs(&mut dense, &y0));
    }
    o
}

/// A 10 s run as `lagrange simulate` does it: a long chain straight to the
/// recursive right-hand side (no Lagrange derivation), a short one compiled from
/// its derivation with the right-hand side chosen by cost.
fn simulate_as_simulate_does(text: &str, o: &mut Ours) {
    let opts = simulate_opts();
    // through the pipeline, as `lagrange simulate` goes
    let compile = || {
        let mut f = pipeline::read("chain.lag", text).expect("reads");
        pipeline::system(&mut f, &Default::default())
            .expect("builds")
            .system
    };
    for _ in 0..if o.n <= 20 { 3 } else { 1 } {
        let mut sys = compile();
        o.auto_kind = Some(sys.rhs_kind().name());
        let mut sink = VecSink::default();
        let t0 = Instant::now();
        let s = sim::simulate(&mut sys, &opts, &mut sink).expect("simulates");
        o.sim.push(t0.elapsed().as_secs_f64());
        o.sim_evals = Some(s.stats.evaluations);
        o.sim_steps = Some(s.stats.steps);
    }
    let mut sys = compile();
    if (sys.rhs_kind() == sim::RhsKind::Recursive || o.n <= DENSE_NATIVE_MAX)
        && sys.use_native(&codegen::native_source, None).is_ok()
    {
        let mut sink = VecSink::default();
        let t0 = Instant::now();
        sim::simulate(&mut sys, &opts, &mut sink).expect("simulates");
        o.sim_native_s = Some(t0.elapsed().as_secs_f64());
    }
}

/// The benchmark's initial state: X = 0.1, θᵢ = 0.3 + 0.05(i − 1), θ̇₁ = 0.5.
fn chain_initial(n: usize) -> Vec<f64> {
    let mut y = vec![0.1];
    y.extend((0..n).map(|i| 0.3 + 0.05 * i as f64));
    y.push(0.0);
    y.push(0.5);
    y.extend(std::iter::repeat_n(0.0, n.saturating_sub(1)));
    y
}

/// Hand-written N = 1 right-hand side against ours, in alternating rounds:
/// (hand-written seconds per call, interpreted / hand, native / hand).
fn hand_comparison() -> (f64, f64, Option<f64>) {
    let text = chain_text(1);
    let mut f = model::read_model("chain1.lag", &text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    let mut interp = System::compile(&mut f.model, &d, &Settings::default()).expect("compiles");
    let mut native = System::compile(&mut f.model, &d, &Settings::default()).expect("compiles");
    let has_native = native.use_native(&codegen::native_source, None).is_ok();
    let mut y0 = interp.initial().to_vec();
    y0.push(0.0);
    let y = [y0[0], y0[1], y0[2], y0[3]];
    let mut acc = [0.0; 2];
    let (mut hand, mut r1, mut r2) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..9 {
        let h = per_call(
            || {
                hand_rhs_n1(0.3, std::hint::black_box(&y), &mut acc);
                std::hint::black_box(&acc);
            },
            0.05,
            3,
        );
        let a = per_call(
            || {
                interp.accelerations(0.3, &y0).expect("evaluates");
                std::hint::black_box(interp.qdd());
            },
            0.05,
            3,
        );
        hand.push(h);
        r1.push(a / h);
        if has_native {
            let b = per_call(
                || {
                    native.accelerations(0.3, &y0).expect("evaluates");
                    std::hint::black_box(native.qdd());
                },
                0.05,
                3,
            );
            r2.push(b / h);
        }
    }
    let m = |v: Vec<f64>| stat(v).map(|s| s.median);
    (
        m(hand).unwrap_or(f64::NAN),
        m(r1).unwrap_or(f64::NAN),
        if has_native { m(r2) } else { None },
    )
}

fn stage<'a>(j: &'a Value, name: &str) -> Option<&'a Value> {
    let s = j.get("stages")?.get(name)?;
    (s.get("status")?.as_str()? == "ok").then_some(s)
}

fn num(v: Option<&Value>, key: &str) -> Option<f64> {
    v?.get(key)?.as_f64()
}

/// Can the peer side run at all? Its script must exist and the interpreter must
/// import SymPy, NumPy and SciPy.
fn peer_ready(python: &str, peer: &str) -> Result<(), String> {
    let script = format!("{peer}/bench_one.py");
    if !std::path::Path::new(&script).is_file() {
        return Err(format!("the peer side `{script}` does not exist"));
    }
    let probe = Command::new(python)
        .args(["-c", "import sympy, numpy, scipy"])
        .output()
        .map_err(|e| format!("cannot run `{python}`: {e}"))?;
    if !probe.status.success() {
        return Err(format!(
            "`{python}` cannot import sympy, numpy and scipy (python3 -m pip install sympy numpy scipy): {}",
            String::from_utf8_lossy(&probe.stderr).lines().last().unwrap_or("")
        ));
    }
    Ok(())
}

/// The stages a repeated round of the peer runs: the derivation only.
const DERIVE_ONLY: &str = "cse_mf,lambdify_mf,rhs_loop_mf,sim_mf,numba_compile,rhs_loop_numba,sim_numba,pydy_compile,rhs_loop_pydy,sim_pydy";

struct Peer<'a> {
    python: &'a str,
    dir: &'a str,
    limit: f64,
    raw: &'a str,
}

impl Peer<'_> {
    /// One run of `bench_one.py`; `Err` when a stage failed (a stage that ran out
    /// of time is not a failure: its table cells show —).
    fn run(&self, mode: &str, n: usize, round: usize, skip: &str) -> Result<Value, String> {
        let out = format!("{}/{mode}_N{n}_r{round}.json", self.raw);
        eprintln!("  {mode} N = {n} (round {}) …", round + 1);
        let mut args = vec![
            format!("{}/bench_one.py", self.dir),
            "--mode".into(),
            mode.into(),
            "--N".into(),
            n.to_string(),
            "--out".into(),
            out.clone(),
            "--limit".into(),
            self.limit.to_string(),
        ];
        if !skip.is_empty() {
            args.extend(["--skip".into(), skip.into()]);
        }
        let status = Command::new(self.python)
            .args(&args)
            .env("OPENBLAS_NUM_THREADS", "1")
            .env("OMP_NUM_THREADS", "1")
            .stdout(std::process::Stdio::null())
            .status()
            .map_err(|e| format!("cannot run the peer side: {e}"))?;
        let text = std::fs::read_to_string(&out)
            .map_err(|e| format!("{mode} N = {n} wrote no results ({status}): {e}"))?;
        let json: Value =
            serde_json::from_str(&text).map_err(|e| format!("{mode} N = {n}: bad JSON: {e}"))?;
        let failed: Vec<String> = json
            .get("stages")
            .and_then(Value::as_object)
            .map(|stages| {
                stages
                    .iter()
                    .filter(|(_, s)| s.get("status").and_then(Value::as_str) == Some("error"))
                    .map(|(name, s)| {
                        let why = s.get("message").and_then(Value::as_str).unwrap_or("");
                        format!("{name}: {why}")
                    })
                    .collect()
            })
            .unwrap_or_default();
        if !failed.is_empty() {
            return Err(format!("{mode} N = {n} failed in {}", failed.join("; ")));
        }
        Ok(json)
    }

    /// The Python pipeline as a user runs it, timed from outside the process.
    fn end_to_end(&self, n: usize, rhs: &str) -> Option<f64> {
        let out = format!("{}/e2e_kane_{rhs}_N{n}.json", self.raw);
        let t0 = Instant::now();
        let status = Command::new(self.python)
            .args([
                &format!("{}/end_to_end.py", self.dir),
                "--mode",
                "kane",
                "--N",
                &n.to_string(),
                "--rhs",
                rhs,
                "--out",
                &out,
            ])
            .stdout(std::process::Stdio::null())
            .status()
            .ok()?;
        let s = t0.elapsed().as_secs_f64();
        status.success().then_some(s)
    }
}

/// The setup + derive + M, f time of a peer run.
fn peer_derive(j: &Value) -> Option<f64> {
    let a = num(stage(j, "setup"), "wall_s")?;
    let b = num(stage(j, "derive"), "wall_s")?;
    let c = num(stage(j, "mass_forcing_full"), "wall_s").unwrap_or(0.0);
    Some(a + b + c)
}

/// `lagrange simulate` of N links over 10 s to a CSV, as a user runs it.
fn our_end_to_end(lagrange: &str, n: usize, raw: &str) -> Option<f64> {
    let model = format!("{raw}/chain{n}.lag");
    std::fs::write(&model, chain_text(n)).ok()?;
    let t0 = Instant::now();
    let status = Command::new(lagrange)
        .args(["simulate", &model, "--t-end", "10", "-o"])
        .arg(format!("{raw}/chain{n}.csv"))
        .stderr(std::process::Stdio::null())
        .status()
        .ok()?;
    let s = t0.elapsed().as_secs_f64();
    status.success().then_some(s)
}

/// ns per right-hand side of the hand-written C chain, (dense, recursive).
fn c_reference(peer: &str, raw: &str, ns: &[usize]) -> Vec<Option<(f64, f64)>> {
    let exe = format!("{raw}/chain_rhs");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let built = Command::new(&cc)
        .args(["-O2", "-march=native", "-std=c99", "-o", &exe])
        .arg(format!("{peer}/chain_rhs.c"))
        .arg("-lm")
        .status()
        .is_ok_and(|s| s.success());
    if !built {
        eprintln!("note: no C compiler (`{cc}`): the C reference is not measured");
        return vec![None; ns.len()];
    }
    ns.iter()
        .map(|&n| {
            eprintln!("  C reference N = {n} …");
            let out = Command::new(&exe)
                .args(["bench", &n.to_string()])
                .output()
                .ok()?;
            let j: Value = serde_json::from_slice(&out.stdout).ok()?;
            Some((
                j.get("dense_ns_per_rhs")?.as_f64()?,
                j.get("recursive_ns_per_rhs")?.as_f64()?,
            ))
        })
        .collect()
}

fn fmt_s(s: f64) -> String {
    if s < 1e-3 {
        format!("{:.1} µs", s * 1e6)
    } else if s < 1.0 {
        format!("{:.2} ms", s * 1e3)
    } else {
        format!("{s:.2} s")
    }
}

fn fmt_stat(s: Option<Stat>) -> String {
    match s {
        Some(s) if s.max > s.min => {
            format!("{} ({}–{})", fmt_s(s.median), fmt_s(s.min), fmt_s(s.max))
        }
        Some(s) => fmt_s(s.median),
        None => "—".into(),
    }
}

fn fmt_us(v: Option<f64>) -> String {
    v.map_or("—".into(), |v| {
        if v < 10.0 {
            format!("{v:.3} µs")
        } else {
            format!("{v:.1} µs")
        }
    })
}

fn ratio(a: Option<f64>, b: Option<f64>) -> String {
    match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => {
            let r = a / b;
            if r >= 10.0 {
                format!("{r:.0}×")
            } else {
                format!("{r:.2}×")
            }
        }
        _ => "—".into(),
    }
}

fn min_opt(v: &[Option<f64>]) -> Option<f64> {
    v.iter().flatten().copied().reduce(f64::min)
}

fn main() {
    let mut sympy_ns: Vec<usize> = vec![1, 2, 4, 8];
    let mut our_ns: Vec<usize> = vec![1, 2, 4, 8, 10, 20, 50, 100];
    let mut rounds = 3;
    let mut out = "bench/RESULTS.md".to_string();
    let mut peer = "bench/peer".to_string();
    let mut python = "python3".to_string();
    let mut lagrange = "target/release/lagrange".to_string();
    let mut limit = 600.0;
    let mut with_sympy = true;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let list = |s: &str| {
        s.split(',')
            .filter_map(|x| x.trim().parse().ok())
            .collect::<Vec<usize>>()
    };
    let mut i = 0;
    while i < args.len() {
        let v = args.get(i + 1).cloned().unwrap_or_default();
        match args[i].as_str() {
            "--sympy" => sympy_ns = list(&v),
            "--ours" => our_ns = list(&v),
            "--rounds" => rounds = v.parse().unwrap_or(rounds).max(1),
            "--out" => out = v,
            "--peer" => peer = v,
            "--python" => python = v,
            "--lagrange" => lagrange = v,
            "--limit" => limit = v.parse().unwrap_or(limit),
            "--no-sympy" => {
                with_sympy = false;
                i += 1;
                continue;
            }
            other => {
                eprintln!("unknown argument `{other}`");
                std::process::exit(2);
            }
        }
        i += 2;
    }
    if with_sympy {
        if let Err(e) = peer_ready(&python, &peer) {
            eprintln!("error: {e}; {out} is left as it was");
            std::process::exit(2);
        }
    }
    if !std::path::Path::new(&lagrange).is_file() {
        eprintln!("error: `{lagrange}` does not exist (cargo build --release -p lagrange-cli); {out} is left as it was");
        std::process::exit(2);
    }
    let raw_dir = "bench/raw";
    let _ = std::fs::create_dir_all(raw_dir);
    let peers = Peer {
        python: &python,
        dir: &peer,
        limit,
        raw: raw_dir,
    };
    let fail = |e: String| -> ! {
        eprintln!("error: {e}; {out} is left as it was");
        std::process::exit(1);
    };
    let started = Instant::now();
    // per N: ours, KanesMethod's rounds (the first one whole), LagrangesMethod's
    // single whole run, the end-to-end times of both sides
    struct Row {
        ours: Ours,
        kane: Vec<Value>,
        lm: Option<Value>,
        kane_e2e: Vec<f64>,
        numba_e2e: Option<f64>,
    }
    let mut rows: Vec<Row> = Vec::new();
    for &n in &our_ns {
        eprintln!("lagrange N = {n} …");
        let mut o = ours(n);
        let peered = with_sympy && sympy_ns.contains(&n);
        let (mut kane, mut lm, mut kane_e2e, mut numba_e2e) = (Vec::new(), None, Vec::new(), None);
        let text = chain_text(n);
        for r in 0..rounds {
            // our derivation (the median of a few, as it takes milliseconds) …
            if n <= DENSE_MAX {
                let mut v: Vec<f64> = (0..if n <= 20 { 5 } else { 1 })
                    .map(|_| derive_once(&text).0)
                    .collect();
                v.sort_by(f64::total_cmp);
                o.derive.push(v[v.len() / 2]);
            }
            // … then the peer's, the first round with every stage
            if peered {
                let skip = if r == 0 { "" } else { DERIVE_ONLY };
                kane.push(peers.run("kane", n, r, skip).unwrap_or_else(|e| fail(e)));
                if r == 0 {
                    lm = Some(peers.run("lm", n, r, "").unwrap_or_else(|e| fail(e)));
                }
            }
            // end to end, ours then theirs
            if let Some(s) = our_end_to_end(&lagrange, n, raw_dir) {
                o.end_to_end.push(s);
            }
            if peered {
                if let Some(s) = peers.end_to_end(n, "lambdify") {
                    kane_e2e.push(s);
                }
                if r == 0 {
                    numba_e2e = peers.end_to_end(n, "numba");
                }
            }
        }
        rows.push(Row {
            ours: o,
            kane,
            lm,
            kane_e2e,
            numba_e2e,
        });
    }
    let c_ref = c_reference(&peer, raw_dir, &our_ns);
    let (hand_s, hand_ratio, hand_native_ratio) = hand_comparison();

    let version = |key: &str| {
        rows.iter()
            .find_map(|r| r.kane.first()?.get(key)?.as_str().map(String::from))
            .unwrap_or_else(|| "—".into())
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Benchmarks: lagrange against SymPy mechanics, numba, PyDy and hand-written C\n"
    );
    let _ = writeln!(
        md,
        "Regenerated by `bench/compare` (one run, every side on this machine: {} cores; SymPy {}, SciPy {}, NumPy {}). System: the N-link pendulum on a spring-mounted, damped, driven cart (`lagrange example chain --links N`; the peer side is `bench/peer/`). Simulation: 10 s, Dormand–Prince 5(4) (`solve_ivp` RK45 for SciPy) at rtol 1e-8, atol 1e-10, our runs also integrating the work of the nonconservative forces. Ours and the peers' are repeated {rounds} times in alternating rounds where both are timed; a cell shows the median and, in brackets, the range. The strongest SymPy route is KanesMethod; numba and PyDy are its M and f compiled (numba's JIT, PyDy's Cython). Our \"dense\" right-hand side is M and f from the derivation and a Cholesky solve; \"recursive\" is the O(N) articulated-body sweep over the tree of joints, which needs no derivation; \"native\" is the same program compiled by the system C compiler (`simulate --native`). Raw peer results are in `bench/raw/`.\n",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        version("sympy"),
        version("scipy"),
        version("numpy"),
    );

    let _ = writeln!(md, "## Derivation to M and f\n");
    let _ = writeln!(md, "| N | lagrange | KanesMethod | ratio | LagrangesMethod | ratio | our peak memory | our ops after CSE | KanesMethod ops after CSE |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let o = &r.ours;
        let ours_d = stat(o.derive.clone());
        let kane_d = stat(r.kane.iter().filter_map(peer_derive).collect());
        let lm_d = r.lm.as_ref().and_then(peer_derive);
        let kane_ops = r.kane.first().and_then(|j| num(stage(j, "cse_mf"), "ops"));
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            o.n,
            if o.n > DENSE_MAX {
                "not run (minutes)".into()
            } else {
                fmt_stat(ours_d)
            },
            fmt_stat(kane_d),
            ratio(kane_d.map(|s| s.median), ours_d.map(|s| s.median)),
            lm_d.map_or("—".into(), fmt_s),
            ratio(lm_d, ours_d.map(|s| s.median)),
            o.peak_mb.map_or("—".into(), |v| format!("{v:.1} MB")),
            o.cse_ops.map_or("—".into(), |v| v.to_string()),
            kane_ops.map_or("—".into(), |v| format!("{v:.0}")),
        );
    }

    let _ = writeln!(md, "\n## One right-hand side (q̈ from the state)\n");
    let _ = writeln!(md, "| N | ours dense | ours dense native | ours dense JIT (its build) | ours recursive | ours recursive native | C dense | C recursive | ours best / C best | KanesMethod lambdify | numba | PyDy | strongest peer / ours best |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (r, c) in rows.iter().zip(&c_ref) {
        let o = &r.ours;
        let k = r.kane.first();
        let lamb = k.and_then(|j| num(stage(j, "rhs_loop_mf"), "us_per_rhs"));
        let numba = k.and_then(|j| num(stage(j, "rhs_loop_numba"), "us_per_rhs"));
        let pydy = k.and_then(|j| num(stage(j, "rhs_loop_pydy"), "us_per_rhs"));
        let ours_best = min_opt(&[
            o.dense_us,
            o.dense_native_us,
            o.dense_jit_us,
            Some(o.recursive_us),
            o.recursive_native_us,
        ]);
        let c_best = c.map(|(d, r)| d.min(r) / 1000.0);
        let peer_best = min_opt(&[lamb, numba, pydy]);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            o.n,
            fmt_us(o.dense_us),
            fmt_us(o.dense_native_us),
            match (o.dense_jit_us, o.dense_jit_s) {
                (Some(us), Some(s)) => format!("{} ({})", fmt_us(Some(us)), fmt_s(s)),
                _ => "—".into(),
            },
            fmt_us(Some(o.recursive_us)),
            fmt_us(o.recursive_native_us),
            fmt_us(c.map(|c| c.0 / 1000.0)),
            fmt_us(c.map(|c| c.1 / 1000.0)),
            ratio(ours_best, c_best),
            fmt_us(lamb),
            fmt_us(numba),
            fmt_us(pydy),
            ratio(peer_best, ours_best),
        );
    }
    let _ = writeln!(
        md,
        "\nN = 1 against a hand-written Rust right-hand side (closed-form M and f, Cramer's rule), timed in alternating rounds: {:.1} ns hand-written; ours {:.2}× that interpreted, {} native (medians of the rounds' ratios).",
        hand_s * 1e9,
        hand_ratio,
        hand_native_ratio.map_or("not measured (no C compiler)".to_string(), |r| format!("{r:.2}×"))
    );

    let _ = writeln!(md, "\n## Simulation of 10 s (integration only)\n");
    let _ = writeln!(md, "| N | ours (right-hand side chosen) | ours native | evaluations (steps) | KanesMethod lambdify | numba | PyDy | strongest peer / ours | our program build (dense) | our C compile (dense / recursive) | lambdify | numba compile | PyDy compile |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let o = &r.ours;
        let k = r.kane.first();
        let sim_of = |name: &str| k.and_then(|j| num(stage(j, name), "sim_wall_s"));
        let (lamb, numba, pydy) = (sim_of("sim_mf"), sim_of("sim_numba"), sim_of("sim_pydy"));
        let compile_of = |name: &str| k.and_then(|j| num(stage(j, name), "wall_s"));
        let ours_sim = stat(o.sim.clone());
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} / {} | {} | {} | {} |",
            o.n,
            match (ours_sim, o.auto_kind) {
                (Some(s), Some(kind)) => format!("{} {kind}", fmt_stat(Some(s))),
                _ => "—".into(),
            },
            o.sim_native_s.map_or("—".into(), fmt_s),
            match (o.sim_evals, o.sim_steps) {
                (Some(e), Some(s)) => format!("{e} ({s})"),
                _ => "—".into(),
            },
            lamb.map_or("—".into(), fmt_s),
            numba.map_or("—".into(), fmt_s),
            pydy.map_or("—".into(), fmt_s),
            ratio(min_opt(&[lamb, numba, pydy]), ours_sim.map(|s| s.median)),
            o.compile_s.map_or("—".into(), fmt_s),
            o.dense_cc_s.map_or("—".into(), fmt_s),
            o.recursive_cc_s.map_or("—".into(), fmt_s),
            compile_of("lambdify_mf").map_or("—".into(), fmt_s),
            compile_of("numba_compile").map_or("—".into(), fmt_s),
            compile_of("pydy_compile").map_or("—".into(), fmt_s),
        );
    }

    let _ = writeln!(
        md,
        "\n## End to end: a 10 s run to a CSV, as a user runs it\n"
    );
    let _ = writeln!(md, "`lagrange simulate chainN.lag --t-end 10 -o chainN.csv` (read, derive, compile, integrate, 1001 rows) against `python3 bench/peer/end_to_end.py --mode kane` (imports, KanesMethod, lambdify or numba, `solve_ivp`, the same 1001 rows), each timed from outside its process.\n");
    let _ = writeln!(md, "| N | lagrange simulate | KanesMethod + lambdify + solve_ivp | ratio | KanesMethod + numba + solve_ivp | ratio |");
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for r in &rows {
        let ours_e = stat(r.ours.end_to_end.clone());
        let kane_e = stat(r.kane_e2e.clone());
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} |",
            r.ours.n,
            fmt_stat(ours_e),
            fmt_stat(kane_e),
            ratio(kane_e.map(|s| s.median), ours_e.map(|s| s.median)),
            r.numba_e2e.map_or("—".into(), fmt_s),
            ratio(r.numba_e2e, ours_e.map(|s| s.median)),
        );
    }

    let _ = writeln!(md, "\n## Every side computes the same thing\n");
    let _ = writeln!(md, "q̈ at t = 0.3 s and the initial state: our recursive right-hand side against our dense one and against SymPy's (`rhs_at_y0`, KanesMethod):\n");
    let _ = writeln!(
        md,
        "| N | recursive − dense | recursive − KanesMethod | agree to 1e-9 |"
    );
    let _ = writeln!(md, "|---|---|---|---|");
    let mut all_agree = true;
    for r in &rows {
        let o = &r.ours;
        let theirs = r
            .kane
            .first()
            .and_then(|j| j.get("rhs_at_y0")?.as_array().cloned());
        let dof = o.n + 1;
        let vs_sympy = theirs.map(|theirs| {
            (0..dof)
                .map(|i| {
                    (theirs
                        .get(dof + i)
                        .and_then(Value::as_f64)
                        .unwrap_or(f64::NAN)
                        - o.qdd_at_y0[i])
                        .abs()
                })
                .fold(0.0, f64::max)
        });
        let ok = [o.dense_vs_recursive, vs_sympy]
            .iter()
            .flatten()
            .all(|&d| d <= 1e-9);
        all_agree &= ok;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |",
            o.n,
            o.dense_vs_recursive
                .map_or("—".into(), |d| format!("{d:.2e}")),
            vs_sympy.map_or("—".into(), |d| format!("{d:.2e}")),
            if ok { "yes" } else { "NO" }
        );
    }
    let _ = writeln!(
        md,
        "\nTotal benchmark wall time: {:.0} s.",
        started.elapsed().as_secs_f64()
    );
    print!("{md}");
    if !all_agree {
        eprintln!("the sides disagree; {out} is left as it was");
        std::process::exit(1);
    }
    // replaced in one step: a reader never sees half a file
    let tmp = format!("{out}.new");
    if let Err(e) = std::fs::write(&tmp, &md).and_then(|_| std::fs::rename(&tmp, &out)) {
        eprintln!("cannot write {out}: {e}");
        let _ = std::fs::remove_file(&tmp);
        std::process::exit(2);
    }
}
