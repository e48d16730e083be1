//! The results-file reader on arbitrary bytes: it must return a value or an error naming the
//! file, never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = edhdp::results::parse(std::path::Path::new("fuzz.json"), data);
});
