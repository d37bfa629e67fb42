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
            let same_path = matches!((&resolved[i], &resolved[j]), (Some(a), Some(b)) if a == b);
            if same_path || same_file(paths[i].path, paths[j].path) {
                return Err(Failure::Input(format!(
                    "{} `{}` is the same file as {} `{}`: refusing to overwrite it",
                    paths[j].what, paths[j].path, paths[i].what, paths[i].path
                )));
            }
        }
    }
    Ok(())
}

/// Do two existing paths name one file (a hard link, or a symbolic link to it)?
fn same_file(a: &str, b: &str) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

/// A file drawn under a temporary name beside its target (with the target's
/// extension, for writers that choose their format by it) and renamed over the
/// target once complete; dropped without [`Staged::commit`], it leaves nothing.
pub struct Staged {
    tmp: tempfile::TempPath,
    target: PathBuf,
}

impl Staged {
    /// A staging file for `target`.
    pub fn new(target: &str) -> Result<Staged, Failure> {
        let t = Path::new(target);
        let dir = match t.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let suffix = t
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        let tmp = tempfile::Builder::new()
            .prefix(".lagrange-")
            .suffix(&suffix)
            .tempfile_in(&dir)
            .map_err(|e| Failure::Io(format!("cannot create a file beside `{target}`: {e}")))?
            .into_temp_path();
        Ok(Staged {
            tmp,
            target: t.to_path_buf(),
        })
    }

    /// Where to write.
    pub fn path(&self) -> &str {
        self.tmp.to_str().unwrap_or_default()
    }

    /// Puts the complete file in its place.
    pub fn commit(self) -> Result<(), Failure> {
        let target = self.target.clone();
        self.tmp
            .persist(&target)
            .map_err(|e| Failure::Io(format!("cannot write `{}`: {}", target.display(), e.error)))
    }
}

/// Writes `bytes` to `path` whole or not at all: into a temporary file beside it,
/// renamed over it once complete (an interrupted or failed write leaves the old
/// file, or none, and no temporary file).
pub fn write_whole(path: &str, bytes: &[u8]) -> Result<(), Failure> {
    use std::io::Write;
    let target = Path::new(path);
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let fail = |e: std::io::Error| Failure::Io(format!("cannot write `{path}`: {e}"));
    let mut tmp = tempfile::Builder::new()
        .prefix(".lagrange-")
        .suffix(".part")
        .tempfile_in(&dir)
        .map_err(fail)?;
    tmp.write_all(bytes).map_err(fail)?;
    tmp.as_file().sync_all().map_err(fail)?;
    tmp.persist(target).map_err(|e| fail(e.error))?;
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

/// Writes `text` to `out` or to standard output.
pub fn write_output(out: Option<&str>, text: &str) -> Result<(), Failure> {
    match out {
        Some(path) => write_whole(path, text.as_bytes()),
        None => {
            use std::io::Write;
            let mut stdout = std::io::stdout().lock();
            stdout
                .write_all(text.as_bytes())
                .map_err(|e| Failure::Io(format!("cannot write to standard output: {e}")))
        }
    }
}
