//! Output files, checked before any work is done: none may be an input file or
//! another output, every directory must exist, every extension must be known.

use crate::load::Failure;
use std::path::{Path, PathBuf};

/// What a path is for, to name it in messages.
pub struct Role<'a> {
    /// `the model`, `-o`, `--plot`.
    pub what: &'a str,
    /// The path as given.
    pub path: &'a str,
}

/// The path made absolute without requiring the file to exist: the parent
/// directory is canonicalized (resolving symbolic links and `..`), the name kept.
fn resolved(path: &str) -> Option<PathBuf> {
    let p = Path::new(path);
    if let Ok(c) = p.canonicalize() {
        return Some(c);
    }
    let name = p.file_name()?;
    let parent = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.canonicalize().ok()?,
        _ => std::env::current_dir().ok()?,
    };
    Some(parent.join(name))
}

/// [`check_distinct`] for a command with one output, `-o`: it must not be the model.
pub fn check_output(model: &str, out: &str) -> Result<(), Failure> {
    check_distinct(&[
        Role {
            what: "the model",
            path: model,
        },
        Role {
            what: "-o",
            path: out,
        },
    ])
}

/// Fails when two of `paths` name the same file (an output would overwrite the
/// model or another output), or when an output's directory does not exist. The
/// first entry is the input; the rest are outputs.
pub fn check_distinct(paths: &[Role]) -> Result<(), Failure> {
    for out in &paths[1..] {
        let p = Path::new(out.path);
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                return Err(Failure::Input(format!(
                    "{} `{}`: the directory `{}` does not exist",
                    out.what,
                    out.path,
                    dir.display()
                )));
            }
        }
        if p.is_dir() {
            return Err(Failure::Input(format!(
                "{} `{}` is a directory, not a file",
                out.what, out.path
            )));
        }
    }
    let resolved: Vec<Option<PathBuf>> = paths.iter().map(|r| resolved(r.path)).collect();
    for i in 0..paths.len() {
        for j in (i + 1)..paths.len() {
            if let (Some(a), Some(b)) = (&resolved[i], &resolved[j]) {
                if a == b {
                    return Err(Failure::Input(format!(
                        "{} `{}` is the same file as {} `{}`: refusing to overwrite it",
                        paths[j].what, paths[j].path, paths[i].what, paths[i].path
                    )));
                }
            }
        }
    }
    Ok(())
}

/// The plot format of a path, by its extension (any case).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotFormat {
    /// `.png`
    Png,
    /// `.svg`
    Svg,
}

/// The plot format of `path`, or an error naming the known extensions.
pub fn plot_format(path: &str) -> Result<PlotFormat, Failure> {
    let ext = Path::new(path)
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => Ok(PlotFormat::Png),
        Some("svg") => Ok(PlotFormat::Svg),
        _ => Err(Failure::Input(format!(
            "--plot `{path}`: a plot file ends in .png or .svg"
        ))),
    }
}
