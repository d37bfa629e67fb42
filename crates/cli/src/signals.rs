//! Ctrl-C and SIGTERM belong to the command line, not to the libraries: a first
//! signal sets a flag that every long phase polls — the derivation, the C
//! compiler, each integration step, each sweep run — so that the command stops
//! at the next poll, keeps what it wrote (whole rows; files written whole or not
//! at all), removes its temporary files, and exits 130 (SIGINT) or 143
//! (SIGTERM). A second signal ends the process at once.

use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

struct Signals {
    flag: Arc<AtomicBool>,
    which: Arc<AtomicUsize>,
}

fn signals() -> &'static Signals {
    static SIGNALS: OnceLock<Signals> = OnceLock::new();
    SIGNALS.get_or_init(|| {
        let s = Signals {
            flag: Arc::new(AtomicBool::new(false)),
            which: Arc::new(AtomicUsize::new(0)),
        };
        for (sig, status) in [(SIGINT, 130), (SIGTERM, 143)] {
            // the shutdown first: it acts only once the flag below is set, on a
            // second signal
            let _ = signal_hook::flag::register_conditional_shutdown(sig, status, s.flag.clone());
            let _ = signal_hook::flag::register(sig, s.flag.clone());
            let _ = signal_hook::flag::register_usize(sig, s.which.clone(), sig as usize);
        }
        s
    })
}

/// Installs the handlers (once, at start).
pub fn install() {
    signals();
}

/// The flag a first signal sets, for the phases to poll.
pub fn flag() -> Arc<AtomicBool> {
    signals().flag.clone()
}

/// The exit status for the signal that arrived, if one did: 130 for SIGINT, 143
/// for SIGTERM.
pub fn exit_status() -> Option<u8> {
    let s = signals();
    if !s.flag.load(Ordering::Relaxed) {
        return None;
    }
    Some(if s.which.load(Ordering::Relaxed) == SIGTERM as usize {
        143
    } else {
        130
    })
}
