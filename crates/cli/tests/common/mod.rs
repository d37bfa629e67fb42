//! What the command tests share: running the binary from the repository root.

use std::process::{Command, Output};

/// The repository root (examples/ lives there).
#[allow(dead_code)]
pub const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// Runs `lagrange ARGS` in the repository root.
#[allow(dead_code)]
pub fn lagrange(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lagrange"))
        .args(args)
        .current_dir(ROOT)
        .output()
        .expect("the lagrange binary runs")
}

/// Runs `lagrange ARGS` in `dir` with extra environment variables.
#[allow(dead_code)]
pub fn lagrange_in(dir: &std::path::Path, env: &[(&str, &str)], args: &[&str]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lagrange"));
    c.args(args).current_dir(dir);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("the lagrange binary runs")
}

/// Standard error of a run, as text.
#[allow(dead_code)]
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
