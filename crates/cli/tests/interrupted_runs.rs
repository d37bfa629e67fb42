//! Runs stopped by SIGINT or SIGTERM at random moments: `simulate` (CSV and
//! plot), `sweep`, `report` and `animate` must exit 0 (done before the signal),
//! 130 or 143, leave every output whole or absent, and leave no staging file
//! beside it nor anything in the temporary directory. (`codegen` and `fmu`
//! have their own such tests in `export_files.rs`.) CI runs 8 rounds per
//! command; `LAGRANGE_KILL_ROUNDS=50` runs the full campaign.

mod common;
use common::*;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Sends `signal` (`-INT`, `-TERM`) to `pid`.
fn kill(signal: &str, pid: u32) {
    let _ = Command::new("kill")
        .args([signal, &pid.to_string()])
        .status();
}

/// Is `path` absent or whole for its kind (by extension)?
fn whole_or_absent(path: &Path) -> Result<(), String> {
    let Ok(bytes) = std::fs::read(path) else {
        return Ok(());
    };
    let name = path.display();
    match path.extension().and_then(|e| e.to_str()) {
        Some("csv") => {
            let text = String::from_utf8(bytes).map_err(|_| format!("{name}: not UTF-8"))?;
            if text.is_empty() {
                return Ok(());
            }
            if !text.ends_with('\n') {
                return Err(format!("{name}: ends in a partial row"));
            }
            let mut lines = text.lines();
            let width = lines.next().map_or(0, |h| h.split(',').count());
            for (k, line) in lines.enumerate() {
                if line.split(',').count() != width {
                    return Err(format!("{name}: row {} has not {width} cells", k + 1));
                }
            }
            Ok(())
        }
        Some("png") => (bytes.len() >= 12 && &bytes[bytes.len() - 8..bytes.len() - 4] == b"IEND")
            .then_some(())
            .ok_or(format!("{name}: no IEND chunk at its end")),
        Some("html") => String::from_utf8_lossy(&bytes)
            .trim_end()
            .ends_with("</html>")
            .then_some(())
            .ok_or(format!("{name}: not a whole page")),
        Some("gif") => (bytes.last() == Some(&0x3b))
            .then_some(())
            .ok_or(format!("{name}: no GIF trailer")),
        _ => Ok(()),
    }
}

#[test]
fn runs_stopped_by_a_signal_leave_whole_outputs_and_nothing_else() {
    let rounds: usize = std::env::var("LAGRANGE_KILL_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(8);
    let root = Path::new(ROOT);
    let example = |name: &str| root.join("examples").join(name).display().to_string();
    type Outputs = &'static [&'static str];
    let commands: Vec<(Vec<String>, Outputs)> = vec![
        (
            vec![
                "simulate".into(),
                example("cart_pendulum.lag"),
                "--t-end".into(),
                "2e4".into(),
                "-o".into(),
                "run.csv".into(),
                "--plot".into(),
                "run.png".into(),
            ],
            &["run.csv", "run.png"],
        ),
        (
            vec![
                "sweep".into(),
                example("cart_pendulum_damped.lag"),
                "--grid".into(),
                "k=10:100/60".into(),
                "--grid".into(),
                "c=0:1/8".into(),
                "--t-end".into(),
                "40".into(),
                "-o".into(),
                "sweep.csv".into(),
            ],
            &["sweep.csv"],
        ),
        (
            vec![
                "report".into(),
                example("double_pendulum.lag"),
                "--t-end".into(),
                "300".into(),
                "-o".into(),
                "page.html".into(),
            ],
            &["page.html"],
        ),
        (
            vec![
                "animate".into(),
                example("double_pendulum.lag"),
                "--t-end".into(),
                "30".into(),
                "--fps".into(),
                "20".into(),
                "-o".into(),
                "motion.gif".into(),
            ],
            &["motion.gif"],
        ),
    ];
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut stopped = 0;
    for (args, outputs) in &commands {
        for round in 0..rounds {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            // from 20 ms to about 1.5 s: before, during and after the work
            let delay = Duration::from_millis(20 + seed % 1500);
            let signal = ["-INT", "-TERM"][round % 2];
            let dir = tempfile::tempdir().unwrap();
            let tmp = dir.path().join("tmp");
            std::fs::create_dir(&tmp).unwrap();
            let mut child = Command::new(env!("CARGO_BIN_EXE_lagrange"))
                .args(args)
                .current_dir(dir.path())
                .env("TMPDIR", &tmp)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap();
            std::thread::sleep(delay);
            kill(signal, child.id());
            let start = Instant::now();
            let status = loop {
                if let Some(s) = child.try_wait().unwrap() {
                    break s;
                }
                if start.elapsed() > Duration::from_secs(60) {
                    let _ = child.kill();
                    panic!("{} did not stop within 60 s of {signal}", args[0]);
                }
                std::thread::sleep(Duration::from_millis(5));
            };
            let expected = if signal == "-INT" { 130 } else { 143 };
            let code = status.code();
            assert!(
                code == Some(0) || code == Some(expected),
                "{} after {delay:?} and {signal}: {status}",
                args[0]
            );
            stopped += usize::from(code == Some(expected));
            for out in *outputs {
                if let Err(e) = whole_or_absent(&dir.path().join(out)) {
                    panic!("{} after {delay:?} and {signal} ({status}): {e}", args[0]);
                }
            }
            let left: Vec<String> = std::fs::read_dir(dir.path())
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with(".lagrange-"))
                .collect();
            assert!(left.is_empty(), "{} after {signal}: {left:?} left", args[0]);
            let in_tmp = std::fs::read_dir(&tmp).unwrap().count();
            assert_eq!(
                in_tmp, 0,
                "{} after {signal}: the temporary directory is not empty",
                args[0]
            );
        }
    }
    eprintln!(
        "{stopped} of {} runs were stopped by their signal",
        rounds * commands.len()
    );
    // most signals came while the work was going on
    assert!(
        stopped * 2 > rounds * commands.len(),
        "only {stopped} runs were stopped"
    );
}
