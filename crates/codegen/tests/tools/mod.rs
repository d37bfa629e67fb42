//! The tools a test of generated code needs (a C compiler, rustc, Octave,
//! Julia, Python modules): found, or skipped loudly — a line `SKIPPED <test>:
//! <tool> not found` on stderr — and a failure when `CI` is set (CI installs
//! every one of them: `.ci/run`).

#![allow(dead_code)]

use std::process::Command;

/// Whether `program args…` runs and succeeds.
pub fn runs(program: &str, args: &[&str]) -> bool {
    Command::new(program)
        .args(args)
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Writes `line` to stderr past the test harness's capture of `eprintln!`,
/// so that it shows in every run, not only in a failing one.
pub fn skipped(line: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// `found`, after saying so when it is false: `SKIPPED <test>: <tool> not
/// found` on stderr, and a panic under CI.
pub fn require(test: &str, tool: &str, found: bool) -> bool {
    if !found {
        skipped(&format!("SKIPPED {test}: {tool} not found"));
        assert!(
            std::env::var_os("CI").is_none(),
            "{test}: {tool} is missing under CI (.ci/run installs it)"
        );
    }
    found
}

/// The C compiler (`$CC`'s first word, or `cc`), when it runs.
pub fn cc(test: &str) -> Option<String> {
    let cc = std::env::var("CC")
        .ok()
        .and_then(|c| c.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "cc".into());
    let found = runs(&cc, &["--version"]);
    require(test, &format!("a C compiler (`{cc}`)"), found).then_some(cc)
}

/// rustc (`$RUSTC`, or `rustc`), when it runs.
pub fn rustc(test: &str) -> Option<String> {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let found = runs(&rustc, &["--version"]);
    require(test, &format!("rustc (`{rustc}`)"), found).then_some(rustc)
}

/// GNU Octave, when it runs.
pub fn octave(test: &str) -> Option<String> {
    require(test, "octave", runs("octave", &["--version"])).then(|| "octave".into())
}

/// Julia, when it runs. Unlike the other tools it is not an error under CI
/// when missing: no registry CI may reach (crates.io, PyPI, Debian, npm)
/// carries Julia — Debian dropped it, and juliaup downloads from
/// julialang.org — so CI skips these tests loudly instead. Setting
/// `LAGRANGE_REQUIRE_JULIA` makes a missing Julia a failure again.
pub fn julia(test: &str) -> Option<String> {
    if runs("julia", &["--version"]) {
        return Some("julia".into());
    }
    skipped(&format!(
        "SKIPPED {test}: julia not found (no package registry carries Julia; install it from julialang.org to run this test)"
    ));
    assert!(
        std::env::var_os("LAGRANGE_REQUIRE_JULIA").is_none(),
        "{test}: julia is missing and LAGRANGE_REQUIRE_JULIA is set"
    );
    None
}
