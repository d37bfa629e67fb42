//! Machine code for the hot programs, behind cargo features (both on by
//! default): `native` compiles the program printed as C with the system C
//! compiler, `jit` compiles it in the process with Cranelift. Without either the
//! interpreter runs, with the same results.

pub mod compiler;

#[cfg(feature = "native")]
pub(crate) mod c;
#[cfg(feature = "jit")]
pub(crate) mod jit;

use crate::program::Program;
use std::sync::atomic::AtomicBool;

/// Machine code for a program: from the system C compiler or from the JIT.
pub(crate) enum MachineCode {
    #[cfg(feature = "native")]
    C(c::NativeProgram),
    #[cfg(feature = "jit")]
    Jit(Box<jit::JitProgram>),
}

impl MachineCode {
    /// Every output of the program at `inputs`.
    #[inline]
    pub(crate) fn eval_all(&self, inputs: &[f64], out: &mut [f64]) {
        match self {
            #[cfg(feature = "native")]
            MachineCode::C(c) => c.eval_all(inputs, out),
            #[cfg(feature = "jit")]
            MachineCode::Jit(j) => j.eval_all(inputs, out),
            #[cfg(not(any(feature = "native", feature = "jit")))]
            _ => {
                let _ = (inputs, out);
                unreachable!("no machine code without a back end")
            }
        }
    }

    /// `program` compiled with the system C compiler from its C text `print`
    /// gives; the compiler command and how long it took.
    pub(crate) fn native(
        program: &Program,
        print: &dyn Fn(&Program) -> String,
        interrupt: Option<&AtomicBool>,
    ) -> Result<(MachineCode, String, std::time::Duration), String> {
        #[cfg(feature = "native")]
        {
            let native = c::NativeProgram::build_source(&print(program), program, interrupt)?;
            let built = (native.compiler.clone(), native.compile_time);
            Ok((MachineCode::C(native), built.0, built.1))
        }
        #[cfg(not(feature = "native"))]
        {
            let _ = (program, print, interrupt);
            Err("this build of lagrange has no C back end (cargo feature `native`)".into())
        }
    }

    /// `program` compiled by the JIT; how long it took.
    pub(crate) fn jit(program: &Program) -> Result<(MachineCode, std::time::Duration), String> {
        #[cfg(feature = "jit")]
        {
            let jit = jit::JitProgram::build(program)?;
            let took = jit.compile_time;
            Ok((MachineCode::Jit(Box::new(jit)), took))
        }
        #[cfg(not(feature = "jit"))]
        {
            let _ = program;
            Err("this build of lagrange has no JIT (cargo feature `jit`)".into())
        }
    }
}
