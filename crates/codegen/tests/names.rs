//! A model whose name (its file's stem) collides with a generated file, a
//! keyword or a library module, or is no identifier, still gives a module
//! whose files are distinct and build and run in every language whose tool is
//! here: the module takes a safe name instead, and the reason is given.

mod python;
mod tools;

use std::path::Path;
use std::process::Command;

/// A pendulum with a parameter and an input, so that every list is used.
const MODEL: &str = "parameter m = 1.5 unit kg\nparameter l = 0.8 unit m\n\
    input F = 0.1*t\ncoordinate th = 0.4 unit rad\n\
    particle p mass m at (l*sin(th), -l*cos(th))\ngravity 9.81\n\
    moment F on th\n";

/// The names issue 23 lists, a keyword of each language and names that are no
/// identifiers.
const STEMS: &[&str] = &[
    "example", "main", "fmi2", "fn", "struct", "self", "match", "lambda", "def", "None", "int",
    "double", "static", "end", "function", "begin", "switch", "numpy", "math", "Base", "Core",
    "Main", "string", "_", "2link", "café", "x-y",
];

fn system(stem: &str) -> codegen::System {
    let mut f = model::read_model(&format!("{stem}.lag"), MODEL).unwrap();
    assert_eq!(f.model.name, stem);
    let d = mech::derive(&mut f.model).unwrap();
    codegen::system(&mut f.model, &d).unwrap()
}

/// Writes `lang`'s files of the model called `stem` into a new directory,
/// checking that no two share a name.
fn written(stem: &str, lang: codegen::Language) -> (tempfile::TempDir, codegen::System) {
    let sys = system(stem);
    let files = codegen::emit(&sys, lang).unwrap();
    let mut names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
    names.sort();
    names.dedup();
    assert_eq!(
        names.len(),
        files.len(),
        "{stem} {lang:?}: files overwrite each other"
    );
    let dir = tempfile::tempdir().unwrap();
    for f in &files {
        std::fs::write(dir.path().join(&f.name), &f.text).unwrap();
    }
    (dir, sys)
}

/// Runs `cmd` in `dir`: it must succeed and print the example's six lines.
fn six_lines(what: &str, dir: &Path, cmd: &mut Command) {
    let out = cmd.current_dir(dir).output().unwrap();
    assert!(
        out.status.success(),
        "{what}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().count(), 6, "{what}: {text}");
}

#[test]
fn every_stem_gives_an_identifier_and_a_reason_when_it_changed() {
    for stem in STEMS {
        let sys = system(stem);
        let chosen = codegen::module_name(stem);
        assert_eq!(sys.name, chosen.name);
        assert_eq!(sys.model, *stem);
        assert_ne!(sys.name, *stem, "{stem} is kept");
        assert!(chosen.reason.unwrap().contains(&format!("`{}`", sys.name)));
    }
    assert_eq!(codegen::module_name("pendulum").reason, None);
}

#[test]
fn c_modules_of_awkward_names_build_and_run() {
    let test = "c_modules_of_awkward_names_build_and_run";
    let Some(cc) = tools::cc(test) else {
        return;
    };
    for stem in STEMS {
        let (dir, sys) = written(stem, codegen::Language::C);
        let status = Command::new(&cc)
            .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "example.c"])
            .arg(format!("{}.c", sys.name))
            .args(["-lm", "-o", "example"])
            .current_dir(dir.path())
            .status()
            .unwrap();
        assert!(status.success(), "{stem}: the C example builds");
        six_lines(
            stem,
            dir.path(),
            &mut Command::new(dir.path().join("example")),
        );
        // the FMU's sources: the interface and the module side by side
        let files = codegen::fmu_files(&sys).unwrap();
        let fmu = tempfile::tempdir().unwrap();
        std::fs::create_dir(fmu.path().join("sources")).unwrap();
        for f in files.iter().filter(|f| f.name.starts_with("sources/")) {
            std::fs::write(fmu.path().join(&f.name), &f.text).unwrap();
        }
        let status = Command::new(&cc)
            .args(["-shared", "-fPIC", "-std=c99", "sources/fmi2.c"])
            .arg(format!("sources/{}.c", sys.name))
            .args(["-lm", "-o", "fmu.so"])
            .current_dir(fmu.path())
            .status()
            .unwrap();
        assert!(status.success(), "{stem}: the FMU's sources build");
    }
}

#[test]
fn rust_modules_of_awkward_names_build_and_run() {
    let test = "rust_modules_of_awkward_names_build_and_run";
    let Some(rustc) = tools::rustc(test) else {
        return;
    };
    for stem in STEMS {
        let (dir, _) = written(stem, codegen::Language::Rust);
        let out = Command::new(&rustc)
            .args([
                "--edition",
                "2021",
                "-D",
                "warnings",
                "main.rs",
                "-o",
                "main",
            ])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{stem}: main.rs builds: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        six_lines(stem, dir.path(), &mut Command::new(dir.path().join("main")));
    }
}

#[test]
fn python_modules_of_awkward_names_import_and_run() {
    let test = "python_modules_of_awkward_names_import_and_run";
    let Some(py) = python::with(test, &["numpy"]) else {
        return;
    };
    for stem in STEMS {
        let (dir, _) = written(stem, codegen::Language::Python);
        six_lines(stem, dir.path(), Command::new(&py).arg("example.py"));
    }
}

#[test]
fn matlab_functions_of_awkward_names_run_under_octave() {
    let test = "matlab_functions_of_awkward_names_run_under_octave";
    let Some(octave) = tools::octave(test) else {
        return;
    };
    for stem in STEMS {
        let (dir, _) = written(stem, codegen::Language::Matlab);
        six_lines(
            stem,
            dir.path(),
            Command::new(&octave).args(["--no-gui", "--quiet", "example.m"]),
        );
    }
}

#[test]
fn julia_modules_of_awkward_names_run() {
    let test = "julia_modules_of_awkward_names_run";
    let Some(julia) = tools::julia(test) else {
        return;
    };
    for stem in STEMS {
        let (dir, _) = written(stem, codegen::Language::Julia);
        six_lines(stem, dir.path(), Command::new(&julia).arg("example.jl"));
    }
}
