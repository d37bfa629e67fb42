//! Output paths, checked before any work is done: none may be the input or
//! another output — the same file by device and inode, so that a hard link or
//! a symbolic link to the model is the model — none may be a directory, and
//! each one's directory must exist. The CLI and the Python package call this
//! one function.

use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// Why output paths were refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum OutputError {
    /// The directory an output would go in does not exist.
    #[error("{role} `{path}`: the directory `{dir}` does not exist")]
    MissingDirectory {
        /// What the path is for (`-o`, `path`).
        role: String,
        /// The path as given.
        path: String,
        /// Its directory.
        dir: String,
    },
    /// An output is a directory.
    #[error("{role} `{path}` is a directory, not a file")]
    Directory {
        /// What the path is for.
        role: String,
        /// The path as given.
        path: String,
    },
    /// A file's name lacks the extension its format needs.
    #[error("{role} `{path}`: {what}'s file name ends in {extension}")]
    Extension {
        /// What the path is for.
        role: String,
        /// The path as given.
        path: String,
        /// The format (`an FMU`).
        what: String,
        /// The extension (`.fmu`).
        extension: String,
    },
    /// Two paths are one file.
    #[error(
        "{role} `{path}` is the same file as {other} `{other_path}`: refusing to overwrite it"
    )]
    SameFile {
        /// What the later path is for.
        role: String,
        /// The later path as given.
        path: String,
        /// What the earlier one is for.
        other: String,
        /// The earlier path as given.
        other_path: String,
    },
}

/// What makes two paths one file.
#[derive(PartialEq, Eq)]
enum Identity {
    /// An existing file: its device and inode.
    Inode(u64, u64),
    /// A file to come: its directory resolved (links and `..`), then its name.
    Path(PathBuf),
}

fn identity(path: &Path) -> Option<Identity> {
    if let Ok(m) = std::fs::metadata(path) {
        return Some(Identity::Inode(m.dev(), m.ino()));
    }
    let name = path.file_name()?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.canonicalize().ok()?,
        _ => std::env::current_dir().ok()?,
    };
    Some(Identity::Path(dir.join(name)))
}

/// Fails when an output's directory does not exist, when an output is a
/// directory, or when two of `paths` are one file. `paths` are (what each is
/// for, the path); the first is the input, the rest outputs.
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let model = dir.path().join("m.lag");
/// std::fs::write(&model, "coordinate x = 0\n").unwrap();
/// let link = dir.path().join("m.fmu");
/// std::fs::hard_link(&model, &link).unwrap();
/// let e = codegen::check_distinct(&[("the model", &model), ("-o", &link)]).unwrap_err();
/// assert!(e.to_string().contains("is the same file as the model"));
/// let fresh = dir.path().join("out.fmu");
/// assert!(codegen::check_distinct(&[("the model", &model), ("-o", &fresh)]).is_ok());
/// ```
pub fn check_distinct(paths: &[(&str, &Path)]) -> Result<(), OutputError> {
    let shown = |p: &Path| p.display().to_string();
    for &(role, path) in paths.iter().skip(1) {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                return Err(OutputError::MissingDirectory {
                    role: role.into(),
                    path: shown(path),
                    dir: shown(dir),
                });
            }
        }
        if path.is_dir() {
            return Err(OutputError::Directory {
                role: role.into(),
                path: shown(path),
            });
        }
    }
    let ids: Vec<Option<Identity>> = paths.iter().map(|(_, p)| identity(p)).collect();
    for j in 1..paths.len() {
        for i in 0..j {
            if ids[i].is_some() && ids[i] == ids[j] {
                return Err(OutputError::SameFile {
                    role: paths[j].0.into(),
                    path: shown(paths[j].1),
                    other: paths[i].0.into(),
                    other_path: shown(paths[i].1),
                });
            }
        }
    }
    Ok(())
}

/// The checks of an FMU's path `out` (for `role`, `-o` or `path`) beside its
/// model file `model`: its name ends in `.fmu`, and [`check_distinct`].
///
/// ```
/// let e = codegen::check_fmu_path("m.lag".as_ref(), "-o", "m.zip".as_ref()).unwrap_err();
/// assert_eq!(e.to_string(), "-o `m.zip`: an FMU's file name ends in .fmu");
/// ```
pub fn check_fmu_path(model: &Path, role: &str, out: &Path) -> Result<(), OutputError> {
    if out.extension().is_none_or(|e| e != "fmu") {
        return Err(OutputError::Extension {
            role: role.into(),
            path: out.display().to_string(),
            what: "an FMU".into(),
            extension: ".fmu".into(),
        });
    }
    check_distinct(&[("the model", model), (role, out)])
}
