//! Mutants of every shipped example — characters, tokens and lines deleted,
//! duplicated and swapped; numbers replaced by extremes — read, derived, checked,
//! compiled and simulated briefly. Deterministic (a fixed seed). Each must give a
//! result or an error, never a panic or a signal, and never run past its budget.

mod common;
use common::ROOT;
use std::time::{Duration, Instant};

struct Rng(u64);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 % n.max(1) as u64) as usize
    }
}

/// Byte ranges of tokens: names, numbers, and single other characters.
fn tokens(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let start = i;
        if b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] == b'.' {
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] == b'.') {
                i += 1;
            }
        } else {
            i += text[i..].chars().next().map_or(1, char::len_utf8);
        }
        if !text[start..i].trim().is_empty() {
            out.push((start, i));
        }
    }
    out
}

const EXTREMES: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "1e-308",
    "1e309",
    "1e-320",
    "123456789012345678901234567890",
    "1e-12",
    "-1e300",
    "0.0000001",
    "99999",
    "-0",
];

fn mutants(text: &str, rng: &mut Rng) -> Vec<String> {
    let mut out = Vec::new();
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    for _ in 0..60 {
        let (i, c) = chars[rng.below(chars.len())];
        let end = i + c.len_utf8();
        out.push(format!("{}{}", &text[..i], &text[end..]));
        out.push(format!("{}{c}{}", &text[..end], &text[end..]));
        if let Some(&(j, d)) = chars.get(chars.iter().position(|&(k, _)| k == i).unwrap_or(0) + 1) {
            out.push(format!("{}{d}{c}{}", &text[..i], &text[j + d.len_utf8()..]));
        }
    }
    let toks = tokens(text);
    for _ in 0..50 {
        let k = rng.below(toks.len());
        let (a, b) = toks[k];
        out.push(format!("{}{}", &text[..a], &text[b..]));
        out.push(format!("{} {}", &text[..b], &text[a..]));
        if let Some(&(c, d)) = toks.get(k + 1) {
            out.push(format!(
                "{}{}{}{}{}",
                &text[..a],
                &text[c..d],
                &text[b..c],
                &text[a..b],
                &text[d..]
            ));
        }
    }
    let lines: Vec<&str> = text.lines().collect();
    for i in 0..lines.len() {
        let mut v = lines.clone();
        v.remove(i);
        out.push(v.join("\n"));
        let mut v = lines.clone();
        v.insert(i, lines[i]);
        out.push(v.join("\n"));
        if i + 1 < lines.len() {
            let mut v = lines.clone();
            v.swap(i, i + 1);
            out.push(v.join("\n"));
        }
    }
    let numbers: Vec<(usize, usize)> = toks
        .iter()
        .copied()
        .filter(|&(a, _)| text.as_bytes()[a].is_ascii_digit())
        .collect();
    for &(a, b) in &numbers {
        for x in EXTREMES {
            out.push(format!("{}{x}{}", &text[..a], &text[b..]));
        }
    }
    out
}

/// Everything a user can do with a model file, within a budget.
fn exercise(text: &str) {
    let Ok(mut f) = model::read_model("m.lag", text) else {
        return;
    };
    f.model.cx.set_budget(sym::Budget {
        max_nodes: f.model.cx.node_count() + 500_000,
        max_time: Some(Duration::from_secs(5)),
    });
    let Ok(d) = mech::derive(&mut f.model) else {
        return;
    };
    let _ = mech::check(&mut f.model, &d, &Default::default());
    let _ = sim::definiteness(&mut f.model, &d, 4);
    let Ok(mut sys) = sim::System::compile(&mut f.model, &d, &sim::Settings::default()) else {
        return;
    };
    let opts = sim::Options {
        t_end: 0.05,
        dt_out: 0.05,
        max_steps: Some(20_000),
        ..sim::Options::default()
    };
    let _ = sim::simulate(&mut sys, &opts, &mut sim::VecSink::default());
}

#[test]
fn mutants_of_every_example_never_crash() {
    let mut files: Vec<_> = std::fs::read_dir(format!("{ROOT}/examples"))
        .expect("examples/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "lag"))
        .collect();
    files.sort();
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut count = 0;
    let mut slowest = (Duration::ZERO, String::new());
    for path in &files {
        let text = std::fs::read_to_string(path).expect("reads");
        for m in mutants(&text, &mut rng) {
            let started = Instant::now();
            let outcome = std::panic::catch_unwind(|| exercise(&m));
            assert!(
                outcome.is_ok(),
                "panicked on a mutant of {}:\n{m}",
                path.display()
            );
            let took = started.elapsed();
            if took > slowest.0 {
                slowest = (took, m.clone());
            }
            count += 1;
        }
    }
    assert!(count > 1000, "{count} mutants");
    assert!(
        slowest.0 < Duration::from_secs(15),
        "a mutant ran {:?}, past its budget:\n{}",
        slowest.0,
        slowest.1
    );
    eprintln!("{count} mutants; slowest {:?}", slowest.0);
}
