//! Fuzz target `study_json`: `rover_io::untrusted::parse("study_json", data)` must return, never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = rover_io::untrusted::parse("study_json", data);
});
