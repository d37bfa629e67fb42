//! The Python the tests run generated code and FMPy with: `LAGRANGE_PYTHON` if
//! set, else `python3` when it has the modules, else a virtual environment the
//! tests make once (under the target directory) and install them into from PyPI.
//! When none can be had the test says `SKIPPED <test>: <modules> not found` on
//! stderr, and fails under CI.

use std::path::PathBuf;
use std::process::Command;

fn has(python: &str, modules: &[&str]) -> bool {
    let imports = format!("import {}", modules.join(", "));
    Command::new(python)
        .args(["-c", &imports])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// A Python interpreter that imports every one of `modules` (PyPI names equal
/// to module names), or `None` after saying loudly that `test` is skipped
/// (failing under CI, which has Python and PyPI).
pub fn with(test: &str, modules: &[&str]) -> Option<String> {
    // the tests of one binary run in threads of one process: one installs at a time
    static INSTALLING: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let guard = INSTALLING.lock().unwrap_or_else(|e| e.into_inner());
    let found = find(modules);
    drop(guard);
    if let Err(e) = &found {
        // past the test harness's capture of eprintln!, so that it shows in every run
        use std::io::Write as _;
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED {test}: Python with {modules:?} not found ({e})"
        );
        assert!(
            std::env::var_os("CI").is_none(),
            "{test}: Python with {modules:?} is missing under CI: {e}"
        );
    }
    found.ok()
}

/// The interpreter, or what went wrong.
fn find(modules: &[&str]) -> Result<String, String> {
    if let Ok(p) = std::env::var("LAGRANGE_PYTHON") {
        return if has(&p, modules) {
            Ok(p)
        } else {
            Err(format!("LAGRANGE_PYTHON={p} lacks one of them"))
        };
    }
    if has("python3", modules) {
        return Ok("python3".into());
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/test-python");
    let python = root.join("bin/python");
    let python_text = python.to_string_lossy().into_owned();
    if has(&python_text, modules) {
        return Ok(python_text);
    }
    eprintln!(
        "NOTE: python3 lacks {modules:?}: installing them from PyPI into {}",
        root.display()
    );
    let ok = |status: std::io::Result<std::process::ExitStatus>, what: &str| match status {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => Err(format!("{what} failed ({s})")),
        Err(e) => Err(format!("{what}: {e}")),
    };
    // built aside and renamed into place, so that tests running at once don't collide
    let staging = root.with_extension(format!("staging-{}", std::process::id()));
    ok(
        Command::new("python3")
            .args(["-m", "venv", "--system-site-packages"])
            .arg(&staging)
            .status(),
        "python3 -m venv",
    )?;
    ok(
        // `python -m pip`: a venv's scripts name the path it was made at
        Command::new(staging.join("bin/python"))
            .args(["-m", "pip", "install", "--quiet"])
            .args(modules)
            .status(),
        "pip install",
    )?;
    if std::fs::rename(&staging, &root).is_err() {
        // another test got there first; its environment may lack a module of ours
        let _ = std::fs::remove_dir_all(&staging);
        ok(
            Command::new(root.join("bin/python"))
                .args(["-m", "pip", "install", "--quiet"])
                .args(modules)
                .status(),
            "pip install",
        )?;
    }
    if has(&python_text, modules) {
        Ok(python_text)
    } else {
        Err(format!("{python_text} lacks them after installing"))
    }
}
