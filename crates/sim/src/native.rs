//! Native code for the hot program: the register program printed as C, compiled
//! with the system's C compiler (`cc`, or `$CC`) into a shared library and loaded.
//! Optional: when no compiler is found the interpreter is used, with the same
//! results up to rounding.

use crate::program::Program;
use std::ffi::CString;
use std::path::PathBuf;
use std::process::Command;

type Entry = unsafe extern "C" fn(*const f64, *mut f64);

/// A loaded native program.
pub struct NativeProgram {
    handle: *mut libc::c_void,
    first: Entry,
    all: Entry,
    /// The compiler command that built it.
    pub compiler: String,
}

// SAFETY: the loaded functions are pure (read `in`, write `out`, no globals).
unsafe impl Send for NativeProgram {}

impl Drop for NativeProgram {
    fn drop(&mut self) {
        // SAFETY: `handle` came from dlopen and is closed once.
        unsafe {
            libc::dlclose(self.handle);
        }
    }
}

fn hash(text: &str) -> u64 {
    // FNV-1a: a stable name for the cache file of this source
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

impl NativeProgram {
    /// Compiles and loads `program`. Errors say why (no compiler, compiler error,
    /// loading failed); callers fall back to the interpreter.
    pub fn build(program: &Program) -> Result<NativeProgram, String> {
        let source = program.to_c("lg");
        let dir: PathBuf = std::env::temp_dir().join("lagrange-native");
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        // one file pair per program and process: concurrent runs never share a file
        let stem = format!("m{:016x}-{}", hash(&source), std::process::id());
        let c_path = dir.join(format!("{stem}.c"));
        let so_path = dir.join(format!("{stem}.so"));
        std::fs::write(&c_path, &source)
            .map_err(|e| format!("cannot write {}: {e}", c_path.display()))?;
        let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
        // -O1 keeps compile times reasonable for programs of 10⁵ instructions
        let opt = if program.operation_count() > 20_000 {
            "-O1"
        } else {
            "-O2"
        };
        let out = Command::new(&cc)
            .args([opt, "-shared", "-fPIC", "-fno-math-errno", "-o"])
            .arg(&so_path)
            .arg(&c_path)
            .arg("-lm")
            .output()
            .map_err(|e| format!("cannot run the C compiler `{cc}`: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "the C compiler `{cc}` failed: {}",
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .take(5)
                    .collect::<Vec<_>>()
                    .join("\n")
            ));
        }
        let path = CString::new(so_path.to_string_lossy().as_bytes()).map_err(|e| e.to_string())?;
        // SAFETY: dlopen on a library we just built; symbols checked for null.
        unsafe {
            let handle = libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL);
            let _ = std::fs::remove_file(&so_path);
            let _ = std::fs::remove_file(&c_path);
            if handle.is_null() {
                return Err("cannot load the compiled library".into());
            }
            let sym = |name: &str| {
                let c = CString::new(name).expect("no NUL in symbol names");
                libc::dlsym(handle, c.as_ptr())
            };
            let (f, a) = (sym("lg_first"), sym("lg_all"));
            if f.is_null() || a.is_null() {
                libc::dlclose(handle);
                return Err("the compiled library lacks its entry points".into());
            }
            Ok(NativeProgram {
                handle,
                first: std::mem::transmute::<*mut libc::c_void, Entry>(f),
                all: std::mem::transmute::<*mut libc::c_void, Entry>(a),
                compiler: format!("{cc} {opt}"),
            })
        }
    }

    /// The first stage's outputs (see [`Program::eval_first`]).
    #[inline]
    pub fn eval_first(&self, inputs: &[f64], out: &mut [f64]) {
        // SAFETY: `out` is at least as long as the outputs written (checked by the
        // caller's buffer sizes, fixed at compile time), `inputs` holds every slot.
        unsafe { (self.first)(inputs.as_ptr(), out.as_mut_ptr()) }
    }

    /// Every output.
    #[inline]
    pub fn eval_all(&self, inputs: &[f64], out: &mut [f64]) {
        // SAFETY: as for `eval_first`.
        unsafe { (self.all)(inputs.as_ptr(), out.as_mut_ptr()) }
    }
}
