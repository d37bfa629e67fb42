//! Running a compiler as a child process that an interrupt can stop: the child
//! is polled, and killed when the caller's flag is set (Ctrl-C in the command
//! line, KeyboardInterrupt in Python), so that a long compile never holds up a
//! user who asked to stop — and the caller's guards then remove what it wrote.

use std::io::Read;
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Why a compiler run did not complete.
#[derive(Debug, thiserror::Error)]
pub enum CompilerRunError {
    /// It could not be started.
    #[error("cannot run `{program}`: {error}")]
    Spawn {
        /// The program.
        program: String,
        /// The system's reason.
        error: std::io::Error,
    },
    /// The caller's interrupt flag was set: the child was killed.
    #[error("interrupted")]
    Interrupted,
}

/// Runs `cmd` to completion and returns its output, or kills it as soon as
/// `interrupt` is set.
///
/// ```
/// let out = sim::run_compiler(std::process::Command::new("true").arg("x"), None).unwrap();
/// assert!(out.status.success());
/// let stop = std::sync::atomic::AtomicBool::new(true);
/// let e = sim::run_compiler(&mut std::process::Command::new("sleep").arg("30"), Some(&stop));
/// assert!(matches!(e, Err(sim::CompilerRunError::Interrupted)));
/// ```
pub fn run_compiler(
    cmd: &mut Command,
    interrupt: Option<&AtomicBool>,
) -> Result<Output, CompilerRunError> {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|error| CompilerRunError::Spawn {
            program: cmd.get_program().to_string_lossy().into_owned(),
            error,
        })?;
    // the pipes drained on threads of their own, so that a talkative compiler
    // cannot block on a full pipe while it is polled
    let drain = |pipe: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            if let Some(mut p) = pipe {
                let _ = p.read_to_end(&mut bytes);
            }
            bytes
        })
    };
    let stdout = drain(
        child
            .stdout
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let stderr = drain(
        child
            .stderr
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let status = loop {
        if interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
            let _ = child.kill();
            let _ = child.wait();
            return Err(CompilerRunError::Interrupted);
        }
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) => std::thread::sleep(Duration::from_millis(10)),
            Err(error) => {
                let _ = child.kill();
                return Err(CompilerRunError::Spawn {
                    program: cmd.get_program().to_string_lossy().into_owned(),
                    error,
                });
            }
        }
    };
    Ok(Output {
        status,
        stdout: stdout.join().unwrap_or_default(),
        stderr: stderr.join().unwrap_or_default(),
    })
}
