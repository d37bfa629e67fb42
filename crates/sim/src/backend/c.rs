//! Native code for the hot program: the register program printed as C (by the
//! caller: `codegen::native_source` is the printer, since `sim` cannot depend on
//! `codegen`), compiled with the system's C compiler (`cc`, or `$CC`, which may
//! carry arguments such as `gcc -m64`) into a shared library and loaded.
//! Optional: when no compiler is found the interpreter is used. Products are
//! never contracted into fused multiply–adds (`-ffp-contract=off`, whatever
//! `$CC` says), so that the same program gives the interpreter's results.
//!
//! The build happens in a fresh directory private to this run (mode 0700, a
//! random name, created exclusively), its files are created exclusively and
//! never through a symbolic link, and the directory is removed on every path —
//! success, compiler failure, or an interrupt (the caller's flag kills the
//! compiler) — so that no other local user can plant, swap or read the code this
//! process loads. The library installs no signal handler: its host owns them.

use crate::program::Program;
use std::ffi::CString;
use std::io::Write;
use std::os::unix::fs::{OpenOptionsExt, PermissionsExt};
use std::path::Path;
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

type Entry = unsafe extern "C" fn(*const f64, *mut f64);

/// A loaded native program.
pub struct NativeProgram {
    handle: *mut libc::c_void,
    first: Entry,
    all: Entry,
    inputs: usize,
    first_outputs: usize,
    outputs: usize,
    /// The compiler command that built it.
    pub compiler: String,
    /// How long the C compiler took.
    pub compile_time: Duration,
}

// SAFETY: the loaded functions are pure (read `in`, write `out`, no globals) and
// the handle is only closed on drop: threads may share and call them.
unsafe impl Send for NativeProgram {}
unsafe impl Sync for NativeProgram {}

impl Drop for NativeProgram {
    fn drop(&mut self) {
        // SAFETY: `handle` came from dlopen and is closed once.
        unsafe {
            libc::dlclose(self.handle);
        }
    }
}

/// A private build directory (mode 0700, a random name), removed when dropped —
/// on every path, an interrupted compile included (the compiler is killed first).
fn build_dir() -> Result<tempfile::TempDir, String> {
    tempfile::Builder::new()
        .prefix("lagrange-native-")
        .rand_bytes(12)
        .permissions(std::fs::Permissions::from_mode(0o700))
        .tempdir()
        .map_err(|e| format!("cannot create a private build directory: {e}"))
}

/// Writes `text` to a new file at `path`: created exclusively, mode 0600, never
/// through a symbolic link.
fn write_new(path: &Path, text: &str) -> Result<(), String> {
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .custom_flags(libc::O_NOFOLLOW)
        .open(path)
        .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    f.write_all(text.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The compiler and its leading arguments from `$CC` (`gcc -m64`), or `cc`.
fn compiler_command() -> (String, Vec<String>) {
    let cc = std::env::var("CC").unwrap_or_default();
    let mut words = cc.split_whitespace().map(str::to_string);
    match words.next() {
        Some(program) => (program, words.collect()),
        None => ("cc".to_string(), Vec::new()),
    }
}

impl NativeProgram {
    /// Compiles and loads `source`, the C text of `program` with its entry
    /// points `void lg_first(const double *in, double *out)` (the first stage's
    /// outputs) and `void lg_all(…)` (every output), as `codegen::native_source`
    /// prints them. Errors say why (no compiler, compiler error, loading
    /// failed); callers fall back to the interpreter.
    ///
    /// `interrupt`, once set, kills the compiler and ends the build with an error.
    pub fn build_source(
        source: &str,
        program: &Program,
        interrupt: Option<&AtomicBool>,
    ) -> Result<NativeProgram, String> {
        let dir = build_dir()?;
        let c_path = dir.path().join("program.c");
        let so_path = dir.path().join("program.so");
        write_new(&c_path, source)?;
        let (cc, cc_args) = compiler_command();
        // -O1 keeps compile times reasonable for programs of 10⁵ instructions
        let opt = if program.operation_count() > 20_000 {
            "-O1"
        } else {
            "-O2"
        };
        let started = Instant::now();
        let mut command = Command::new(&cc);
        command
            .args(&cc_args)
            .args([
                opt,
                "-shared",
                "-fPIC",
                "-fno-math-errno",
                "-ffp-contract=off",
                "-o",
            ])
            .arg(&so_path)
            .arg(&c_path)
            .arg("-lm");
        let out = super::compiler::run_compiler(&mut command, interrupt).map_err(|e| match e {
            super::compiler::CompilerRunError::Interrupted => "interrupted".to_string(),
            other => format!("cannot run the C compiler: {other}"),
        })?;
        let compile_time = started.elapsed();
        let shown = std::iter::once(cc.as_str())
            .chain(cc_args.iter().map(String::as_str))
            .collect::<Vec<_>>()
            .join(" ");
        if !out.status.success() {
            return Err(format!(
                "the C compiler `{shown}` failed: {}",
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .take(5)
                    .collect::<Vec<_>>()
                    .join("\n")
            ));
        }
        let path = CString::new(so_path.to_string_lossy().as_bytes()).map_err(|e| e.to_string())?;
        // SAFETY: dlopen on the library just built in our private directory;
        // symbols checked for null before use.
        let native = unsafe {
            let handle = libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL);
            if handle.is_null() {
                return Err("cannot load the compiled library".into());
            }
            let sym = |name: &str| {
                let c = CString::new(name).unwrap_or_default();
                libc::dlsym(handle, c.as_ptr())
            };
            let (f, a) = (sym("lg_first"), sym("lg_all"));
            if f.is_null() || a.is_null() {
                libc::dlclose(handle);
                return Err("the compiled library lacks its entry points".into());
            }
            NativeProgram {
                handle,
                first: std::mem::transmute::<*mut libc::c_void, Entry>(f),
                all: std::mem::transmute::<*mut libc::c_void, Entry>(a),
                inputs: program.input_count(),
                first_outputs: program.first_stage_output_count(),
                outputs: program.output_count(),
                compiler: format!("{shown} {opt}"),
                compile_time,
            }
        };
        // the loaded library no longer needs its files
        drop(dir);
        Ok(native)
    }

    /// The first stage's outputs (see [`Program::eval_first`]). Panics if `inputs`
    /// or `out` is shorter than the program's input slots or outputs.
    #[inline]
    pub fn eval_first(&self, inputs: &[f64], out: &mut [f64]) {
        assert!(inputs.len() >= self.inputs && out.len() >= self.first_outputs);
        // SAFETY: the compiled code reads `self.inputs` slots and writes
        // `self.first_outputs` values; both slices were checked to be long enough.
        unsafe { (self.first)(inputs.as_ptr(), out.as_mut_ptr()) }
    }

    /// Every output. Panics if `inputs` or `out` is too short (as above).
    #[inline]
    pub fn eval_all(&self, inputs: &[f64], out: &mut [f64]) {
        assert!(inputs.len() >= self.inputs && out.len() >= self.outputs);
        // SAFETY: as for `eval_first`, with every output.
        unsafe { (self.all)(inputs.as_ptr(), out.as_mut_ptr()) }
    }
}
