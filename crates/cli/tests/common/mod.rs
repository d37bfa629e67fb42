//! What the command tests share: running the binary from the repository root.

use std::process::{Command, Output};

/// The repository root (examples/ lives there).
pub const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// Runs `lagrange ARGS` in the repository root.
pub fn lagrange(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lagrange"))
        .args(args)
        .current_dir(ROOT)
        .output()
        .expect("the lagrange binary runs")
}
