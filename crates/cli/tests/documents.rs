//! Every format of every command that writes a document (`derive`, `check`,
//! `check --given`, `linearize`, `equilibria`), for every shipped example and
//! the lecture's hand derivations, against the snapshots in
//! `tests/snapshots/documents/` byte for byte.
//!
//! The JSON is a contract (`docs/json-schema.md`): its snapshots are the output
//! of main at 5d9d3ee, before every format came from one `report::Document`,
//! and the Document-built JSON was diffed against them and found identical for
//! every file. Text, LaTeX and Markdown are pinned as they are now; against
//! 5d9d3ee their content is the same and their layout changed only where the
//! Document made the formats agree (the headings name the method in every
//! format; `check`'s Markdown and LaTeX list what its text lists; a finding in
//! the user's line is said once, in the underlined report; `equilibria` has
//! real LaTeX and Markdown). Regenerate the non-JSON snapshots after an
//! intended change with `LAGRANGE_UPDATE_SNAPSHOTS=1`, and diff them before
//! committing; JSON snapshots are never regenerated that way.

mod common;
use common::ROOT;
use std::path::PathBuf;
use std::process::Command;

const FORMATS: [&str; 4] = ["text", "latex", "markdown", "json"];

/// The lecture's printed derivations and the models they derive.
const HAND: [(&str, &str); 4] = [
    ("case_a", "cart_pendulum"),
    ("case_b", "cart_pendulum_forced"),
    ("case_c", "cart_pendulum_damped"),
    ("case_d", "cart_pendulum_coulomb"),
];

fn examples() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(format!("{ROOT}/examples"))
        .expect("examples/")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "lag"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Runs `lagrange ARGS` as a user's terminal would not: no colours, so that
/// the diagnostics in `check`'s text are the same everywhere.
fn run(args: &[&str]) -> (Option<i32>, Vec<u8>) {
    let o = Command::new(env!("CARGO_BIN_EXE_lagrange"))
        .args(args)
        .current_dir(ROOT)
        .env("NO_COLOR", "1")
        .env_remove("FORCE_COLOR")
        .env_remove("CLICOLOR_FORCE")
        .output()
        .expect("the lagrange binary runs");
    (o.status.code(), o.stdout)
}

fn snapshot_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots/documents")
}

/// Compares `got` with the snapshot `name` (or writes it, for formats other
/// than JSON, when asked to); returns a complaint when they differ.
fn compare(name: &str, got: &[u8]) -> Option<String> {
    let path = snapshot_dir().join(name);
    let update = std::env::var_os("LAGRANGE_UPDATE_SNAPSHOTS").is_some();
    if update && !name.ends_with(".json") {
        std::fs::write(&path, got).expect("writes the snapshot");
        return None;
    }
    let want = match std::fs::read(&path) {
        Ok(w) => w,
        Err(e) => return Some(format!("{name}: no snapshot ({e})")),
    };
    (want != got).then(|| {
        let (w, g) = (String::from_utf8_lossy(&want), String::from_utf8_lossy(got));
        let line = w
            .lines()
            .zip(g.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(w.lines().count().min(g.lines().count()));
        format!(
            "{name}: differs from its snapshot from line {}:\n  want: {:?}\n  got:  {:?}",
            line + 1,
            w.lines().nth(line).unwrap_or(""),
            g.lines().nth(line).unwrap_or("")
        )
    })
}

#[test]
fn every_format_of_every_command_matches_its_snapshot() {
    let mut complaints = Vec::new();
    let mut compared = 0;
    let mut check = |name: String, args: Vec<String>| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, out) = run(&args);
        // a model these commands refuse (friction, constraints) writes nothing
        if code == Some(2) {
            assert!(out.is_empty(), "{name}: output on a refusal");
            return;
        }
        compared += 1;
        complaints.extend(compare(&name, &out));
    };
    for ex in examples() {
        let model = format!("examples/{ex}.lag");
        for cmd in ["derive", "check", "linearize", "equilibria"] {
            for f in FORMATS {
                let args = [cmd, &model, "--format", f].map(String::from).to_vec();
                check(format!("{cmd}.{ex}.{f}"), args);
            }
        }
    }
    for (case, ex) in HAND {
        let model = format!("examples/{ex}.lag");
        let hand = format!("examples/lecture_as_printed/{case}.hand");
        for f in FORMATS {
            let args = ["check", &model, "--given", &hand, "--format", f]
                .map(String::from)
                .to_vec();
            check(format!("given.{case}.{f}"), args);
        }
    }
    // 17 examples: derive and check in every format, linearize and
    // equilibria where the model has neither friction nor constraints; the
    // four hand derivations
    assert!(compared >= 17 * 8 + 16, "only {compared} outputs compared");
    assert!(complaints.is_empty(), "{}", complaints.join("\n\n"));
}

#[test]
fn the_json_snapshots_are_the_schema_documents() {
    // every JSON snapshot parses, and a derivation's starts with its schema tag
    let mut n = 0;
    for e in std::fs::read_dir(snapshot_dir()).expect("snapshots") {
        let path = e.expect("an entry").path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if !name.ends_with(".json") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("reads");
        let v: serde_json::Value = serde_json::from_str(&text).expect("parses");
        if name.starts_with("derive.") {
            assert_eq!(v["schema"], "lagrange-derivation/1", "{name}");
        }
        assert!(text.ends_with("}\n"), "{name}");
        n += 1;
    }
    assert!(n >= 17 * 2 + 4, "{n} JSON snapshots");
}
