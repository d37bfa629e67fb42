//! The Python the tests run generated code and FMPy with: `LAGRANGE_PYTHON` if
//! set, else `python3` when it has the modules, else a virtual environment the
//! tests make once (under the target directory) and install them into from PyPI.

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
/// to module names); panics with what went wrong when none can be had.
pub fn with(modules: &[&str]) -> String {
    if let Ok(p) = std::env::var("LAGRANGE_PYTHON") {
        assert!(
            has(&p, modules),
            "LAGRANGE_PYTHON={p} lacks one of {modules:?}"
        );
        return p;
    }
    if has("python3", modules) {
        return "python3".into();
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/test-python");
    let python = root.join("bin/python");
    let python_text = python.to_string_lossy().into_owned();
    if has(&python_text, modules) {
        return python_text;
    }
    eprintln!(
        "NOTE: python3 lacks {modules:?}: installing them from PyPI into {}",
        root.display()
    );
    // built aside and renamed into place, so that tests running at once don't collide
    let staging = root.with_extension(format!("staging-{}", std::process::id()));
    let status = Command::new("python3")
        .args(["-m", "venv", "--system-site-packages"])
        .arg(&staging)
        .status()
        .expect("python3 runs");
    assert!(status.success(), "python3 -m venv failed");
    let status = Command::new(staging.join("bin/pip"))
        .args(["install", "--quiet"])
        .args(modules)
        .status()
        .expect("pip runs");
    assert!(status.success(), "pip install {modules:?} failed");
    if std::fs::rename(&staging, &root).is_err() {
        // another test got there first; its environment may lack a module of ours
        let _ = std::fs::remove_dir_all(&staging);
        let status = Command::new(root.join("bin/pip"))
            .args(["install", "--quiet"])
            .args(modules)
            .status()
            .expect("pip runs");
        assert!(status.success(), "pip install {modules:?} failed");
    }
    assert!(
        has(&python_text, modules),
        "{python_text} lacks {modules:?}"
    );
    python_text
}
