//! Reading and deriving arbitrary models within a budget: equations, an error,
//! or a stop reason — never a panic, never past the budget.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::time::{Duration, Instant};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut f) = model::read_model("fuzz.lag", text) else {
        return;
    };
    f.model.cx.set_budget(sym::Budget {
        max_nodes: f.model.cx.node_count() + 300_000,
        max_time: Some(Duration::from_secs(2)),
    });
    let started = Instant::now();
    match mech::derive(&mut f.model) {
        Ok(d) => {
            let _ = mech::check(&mut f.model, &d, &Default::default());
        }
        Err(e) => {
            if let Some(d) = f.locate(&e) {
                assert!(d.line >= 1);
            }
        }
    }
    // the budget's clock is read every few thousand nodes: allow some slack
    assert!(started.elapsed() < Duration::from_secs(20), "ran past its budget");
});
