//! `bench/compare`: our side and SymPy + SciPy's side of the benchmarks in one
//! run, for the N-link pendulum on a spring-mounted cart; writes bench/RESULTS.md.
//!
//! cargo run --release -p lagrange-bench --bin compare -- [--sympy 1,2,4,6,8]
//!     [--ours 1,2,4,6,8,10,20,50] [--out bench/RESULTS.md] [--peer bench/peer]
//!     [--python python3] [--limit 300] [--no-sympy]
//!
//! The peer side is checked before anything runs, and RESULTS.md is replaced only
//! when both sides ran: a missing peer, a Python without SymPy, NumPy or SciPy,
//! or a peer run that fails leaves it as it was and exits non-zero.

use lagrange_bench::{
    hand_rhs_n1, live_bytes, peak_bytes, per_call, reset_peak, CountingAllocator,
};
use serde_json::Value;
use sim::{Method, Options, Settings, System, VecSink};
use std::fmt::Write as _;
use std::process::Command;
use std::time::Instant;

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

struct Ours {
    n: usize,
    derive_s: f64,
    peak_mb: f64,
    cse_ops: usize,
    program_ops: usize,
    compile_s: f64,
    rhs_us: f64,
    native_rhs_us: Option<f64>,
    native_sim_s: Option<f64>,
    sim_s: f64,
    sim_evals: u64,
    sim_steps: u64,
    qdd_at_y0: Vec<f64>,
}

fn ours(n: usize) -> Ours {
    let text = model::generate::chain(n);
    let reps = if n <= 10 {
        5
    } else if n <= 20 {
        3
    } else {
        1
    };
    let mut times = Vec::new();
    let mut peak = 0;
    for _ in 0..reps {
        let base = live_bytes();
        reset_peak();
        let t0 = Instant::now();
        let mut f = model::read_model("chain.lag", &text).expect("generated model reads");
        let d = mech::derive(&mut f.model).expect("derives");
        times.push(t0.elapsed().as_secs_f64());
        peak = peak.max(peak_bytes().saturating_sub(base));
        drop((f, d));
    }
    times.sort_by(f64::total_cmp);
    let derive_s = times[times.len() / 2];
    let mut f = model::read_model("chain.lag", &text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    let outputs: Vec<sym::Id> = d
        .mass_matrix
        .iter()
        .flatten()
        .chain(d.forcing.iter())
        .copied()
        .collect();
    let cse = f.model.cx.cse(&outputs);
    let cse_ops = f.model.cx.cse_operation_count(&cse);
    let t0 = Instant::now();
    let mut sys = System::compile(&mut f.model, &d, &Settings::default()).expect("compiles");
    let compile_s = t0.elapsed().as_secs_f64();
    let mut y0 = sys.initial.clone();
    y0.push(0.0);
    let rhs_s = per_call(
        || {
            sys.accelerations(0.3, &y0).expect("evaluates");
            std::hint::black_box(&sys.qdd);
        },
        0.2,
        5,
    );
    sys.accelerations(0.3, &y0).expect("evaluates");
    let qdd_at_y0 = sys.qdd.clone();
    let opts = Options {
        t_end: 10.0,
        dt_out: 10.0,
        rtol: 1e-8,
        atol: 1e-10,
        method: Method::Dopri5,
        ..Options::default()
    };
    let mut sims = Vec::new();
    let mut last = None;
    for _ in 0..if n <= 20 { 3 } else { 1 } {
        let mut sys = System::compile(&mut f.model, &d, &Settings::default()).expect("compiles");
        let mut sink = VecSink::default();
        let t0 = Instant::now();
        let s = sim::simulate(&mut sys, &opts, &mut sink).expect("simulates");
        sims.push(t0.elapsed().as_secs_f64());
        last = Some(s);
    }
    sims.sort_by(f64::total_cmp);
    let s = last.expect("ran");
    // the same with the M-and-f program compiled to machine code (system C compiler)
    let (mut native_rhs_us, mut native_sim_s) = (None, None);
    let mut nsys = System::compile(&mut f.model, &d, &Settings::default()).expect("compiles");
    if nsys.use_native().is_ok() {
        let per = per_call(
            || {
                nsys.accelerations(0.3, &y0).expect("evaluates");
                std::hint::black_box(&nsys.qdd);
            },
            0.2,
            5,
        );
        native_rhs_us = Some(per * 1e6);
        let mut runs = Vec::new();
        for _ in 0..if n <= 20 { 3 } else { 1 } {
            let mut sys =
                System::compile(&mut f.model, &d, &Settings::default()).expect("compiles");
            sys.use_native().expect("built once already");
            let mut sink = VecSink::default();
            let t0 = Instant::now();
            sim::simulate(&mut sys, &opts, &mut sink).expect("simulates");
            runs.push(t0.elapsed().as_secs_f64());
        }
        runs.sort_by(f64::total_cmp);
        native_sim_s = Some(runs[runs.len() / 2]);
    }
    Ours {
        n,
        derive_s,
        peak_mb: peak as f64 / 1048576.0,
        cse_ops,
        program_ops: sys.operation_count(),
        compile_s,
        rhs_us: rhs_s * 1e6,
        native_rhs_us,
        native_sim_s,
        sim_s: sims[sims.len() / 2],
        sim_evals: s.stats.evaluations,
        sim_steps: s.stats.steps,
        qdd_at_y0,
    }
}

/// Hand-written N = 1 right-hand side against ours, in alternating rounds:
/// (hand-written seconds per call, interpreted / hand, native / hand).
fn hand_comparison() -> (f64, f64, Option<f64>) {
    let text = model::generate::chain(1);
    let mut f = model::read_model("chain1.lag", &text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    let mut interp = System::compile(&mut f.model, &d, &Settings::default()).expect("compiles");
    let mut native = System::compile(&mut f.model, &d, &Settings::default()).expect("compiles");
    let has_native = native.use_native().is_ok();
    let mut y0 = interp.initial.clone();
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
                std::hint::black_box(&interp.qdd);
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
                    std::hint::black_box(&native.qdd);
                },
                0.05,
                3,
            );
            r2.push(b / h);
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let r2 = if has_native {
        Some(median(&mut r2))
    } else {
        None
    };
    (median(&mut hand), median(&mut r1), r2)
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

/// One peer run of SymPy's LagrangesMethod; `Err` when the run failed (a stage
/// that ran out of time is not a failure: its table cells show —).
fn sympy(python: &str, peer: &str, n: usize, limit: f64, raw_dir: &str) -> Result<Value, String> {
    let out = format!("{raw_dir}/lm_N{n}.json");
    eprintln!("  SymPy N = {n} …");
    let status = Command::new(python)
        .args([
            &format!("{peer}/bench_one.py"),
            "--mode",
            "lm",
            "--N",
            &n.to_string(),
            "--out",
            &out,
            "--limit",
            &limit.to_string(),
        ])
        .env("OPENBLAS_NUM_THREADS", "1")
        .env("OMP_NUM_THREADS", "1")
        .stdout(std::process::Stdio::null())
        .status()
        .map_err(|e| format!("cannot run the peer side: {e}"))?;
    let text = std::fs::read_to_string(&out)
        .map_err(|e| format!("SymPy N = {n} wrote no results ({status}): {e}"))?;
    let json: Value =
        serde_json::from_str(&text).map_err(|e| format!("SymPy N = {n}: bad JSON: {e}"))?;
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
        return Err(format!("SymPy N = {n} failed in {}", failed.join("; ")));
    }
    Ok(json)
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

fn ratio(a: Option<f64>, b: f64) -> String {
    match a {
        Some(a) if b > 0.0 => format!("{:.0}×", a / b),
        _ => "—".into(),
    }
}

fn main() {
    let mut sympy_ns: Vec<usize> = vec![1, 2, 4, 6, 8];
    let mut our_ns: Vec<usize> = vec![1, 2, 4, 6, 8, 10, 20, 50];
    let mut out = "bench/RESULTS.md".to_string();
    let mut peer = "bench/peer".to_string();
    let mut python = "python3".to_string();
    let mut limit = 300.0;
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
            "--out" => out = v,
            "--peer" => peer = v,
            "--python" => python = v,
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
    let raw_dir = "bench/raw";
    let _ = std::fs::create_dir_all(raw_dir);
    let started = Instant::now();
    let mut rows: Vec<(Ours, Option<Value>)> = Vec::new();
    for &n in &our_ns {
        eprintln!("lagrange N = {n} …");
        let o = ours(n);
        let peer_json = if with_sympy && sympy_ns.contains(&n) {
            match sympy(&python, &peer, n, limit, raw_dir) {
                Ok(j) => Some(j),
                Err(e) => {
                    eprintln!("error: {e}; {out} is left as it was");
                    std::process::exit(1);
                }
            }
        } else {
            None
        };
        rows.push((o, peer_json));
    }
    // the hand-written reference for one right-hand side of N = 1, timed in
    // alternating rounds with ours (interpreted and native), so that both see the
    // same machine: the ratio is the median of the rounds' ratios
    let (hand_s, hand_ratio, hand_native_ratio) = hand_comparison();

    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Benchmarks: lagrange against SymPy mechanics + SciPy\n"
    );
    let _ = writeln!(
        md,
        "Regenerated by `bench/compare` (one run, both sides on this machine: {} cores; SymPy {}, SciPy {}). System: the N-link pendulum on a spring-mounted, damped, driven cart (`lagrange example chain --links N`; the peer side is `bench/peer/`). Simulation: 10 s, Dormand–Prince 5(4) (`solve_ivp` RK45 for SciPy) at rtol 1e-8, atol 1e-10, our runs also integrating the work of the nonconservative forces. \"Interpreter\": the register program (the default); \"native\": the same program compiled by the system C compiler (`simulate --native`). Times are medians of repeated runs on our side, single runs on SymPy's (`bench/raw/`).\n",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        rows.iter().find_map(|r| r.1.as_ref()?.get("sympy")?.as_str().map(String::from)).unwrap_or_else(|| "—".into()),
        rows.iter().find_map(|r| r.1.as_ref()?.get("scipy")?.as_str().map(String::from)).unwrap_or_else(|| "—".into()),
    );
    let _ = writeln!(md, "## Derivation to M and f\n");
    let _ = writeln!(md, "| N | lagrange | SymPy (setup + Lagrange's equations + M, f) | ratio | our peak memory | our ops after CSE | SymPy ops after CSE |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|");
    for (o, j) in &rows {
        let sp = j.as_ref().and_then(|j| {
            let a = num(stage(j, "setup"), "wall_s")?;
            let b = num(stage(j, "derive"), "wall_s")?;
            let c = num(stage(j, "mass_forcing_full"), "wall_s").unwrap_or(0.0);
            Some(a + b + c)
        });
        let sp_ops = j.as_ref().and_then(|j| num(stage(j, "cse_mf"), "ops"));
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.1} MB | {} | {} |",
            o.n,
            fmt_s(o.derive_s),
            sp.map_or("—".into(), fmt_s),
            ratio(sp, o.derive_s),
            o.peak_mb,
            o.cse_ops,
            sp_ops.map_or("—".into(), |v| format!("{v:.0}")),
        );
    }
    let _ = writeln!(md, "\n## Simulation of 10 s\n");
    let _ = writeln!(md, "| N | lagrange (interpreter) | lagrange (native) | evaluations (steps) | SciPy | evaluations | ratio (interpreter) | ratio (native) | our compile | SymPy lambdify |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
    for (o, j) in &rows {
        let sim = j.as_ref().and_then(|j| stage(j, "sim_mf"));
        let sp = num(sim, "sim_wall_s");
        let nfev = num(sim, "nfev");
        let lamb = j
            .as_ref()
            .and_then(|j| num(stage(j, "lambdify_mf"), "wall_s"));
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} ({}) | {} | {} | {} | {} | {} | {} |",
            o.n,
            fmt_s(o.sim_s),
            o.native_sim_s.map_or("—".into(), fmt_s),
            o.sim_evals,
            o.sim_steps,
            sp.map_or("—".into(), fmt_s),
            nfev.map_or("—".into(), |v| format!("{v:.0}")),
            ratio(sp, o.sim_s),
            o.native_sim_s.map_or("—".into(), |x| ratio(sp, x)),
            fmt_s(o.compile_s),
            lamb.map_or("—".into(), fmt_s),
        );
    }
    let _ = writeln!(md, "\n## One right-hand side (M, f and the solve)\n");
    let _ = writeln!(
        md,
        "| N | lagrange (interpreter) | lagrange (native) | SymPy lambdify + numpy.linalg.solve | ratio (interpreter) | ratio (native) | our M,f program ops |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|");
    for (o, j) in &rows {
        let sp = j
            .as_ref()
            .and_then(|j| num(stage(j, "rhs_loop_mf"), "us_per_rhs"));
        let _ = writeln!(
            md,
            "| {} | {:.3} µs | {} | {} | {} | {} | {} |",
            o.n,
            o.rhs_us,
            o.native_rhs_us.map_or("—".into(), |v| format!("{v:.3} µs")),
            sp.map_or("—".into(), |v| format!("{v:.1} µs")),
            ratio(sp, o.rhs_us),
            o.native_rhs_us.map_or("—".into(), |x| ratio(sp, x)),
            o.program_ops
        );
    }
    let _ = writeln!(
        md,
        "\nN = 1 against a hand-written Rust right-hand side (closed-form M and f, Cramer's rule), timed in alternating rounds: {:.1} ns hand-written; ours {:.2}× that interpreted, {} native (medians of the rounds' ratios).",
        hand_s * 1e9,
        hand_ratio,
        hand_native_ratio.map_or("not measured (no C compiler)".to_string(), |r| format!("{r:.2}×"))
    );
    let _ = writeln!(md, "\n## Both sides compute the same thing\n");
    let _ = writeln!(
        md,
        "q̈ at t = 0.3 s and the initial state, ours against SymPy's (`rhs_at_y0`):\n"
    );
    let _ = writeln!(md, "| N | max abs difference | agree to 1e-9 |");
    let _ = writeln!(md, "|---|---|---|");
    let mut all_agree = true;
    for (o, j) in &rows {
        let Some(theirs) = j
            .as_ref()
            .and_then(|j| j.get("rhs_at_y0")?.as_array().cloned())
        else {
            continue;
        };
        let dof = o.n + 1;
        let diff = (0..dof)
            .map(|i| {
                (theirs
                    .get(dof + i)
                    .and_then(Value::as_f64)
                    .unwrap_or(f64::NAN)
                    - o.qdd_at_y0[i])
                    .abs()
            })
            .fold(0.0, f64::max);
        let ok = diff <= 1e-9;
        all_agree &= ok;
        let _ = writeln!(
            md,
            "| {} | {:.2e} | {} |",
            o.n,
            diff,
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
        eprintln!("the two sides disagree; {out} is left as it was");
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
