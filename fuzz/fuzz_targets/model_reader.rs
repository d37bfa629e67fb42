//! The model-file reader on arbitrary text: a model or an error with a place,
//! never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match model::read_model("fuzz.lag", text) {
        Ok(f) => assert!(!f.model.coordinates.is_empty()),
        Err(e) => {
            assert!(e.line >= 1 && e.column >= 1);
            let _ = e.one_line();
        }
    }
});
